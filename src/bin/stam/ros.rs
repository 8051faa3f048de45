//! `stam ros`: the live ROS 2 node (feature `ros2`).

use crate::{bad, bad_at};
use anyhow::Result;
use clap::Args;
use stam::live::{PlayOptions, RobotMode};
use stam::report::TickReport;
use stam::ros::node::{NodeParams, RosError};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Options of `stam ros`.
#[derive(Args)]
pub struct RosArgs {
    /// The world (RON): robot, a-module, layers, φ, λ, selection and the initial tasks; its
    /// first space, if a grid, serves until a map arrives.
    world: PathBuf,
    /// Ticks per second when no people arrive (people trigger a tick, at most twice as often).
    #[arg(long, default_value_t = 10.0)]
    rate: f64,
    /// DDS domain (default: $ROS_DOMAIN_ID, else 0).
    #[arg(long)]
    domain: Option<u16>,
    /// The map topic (nav_msgs/OccupancyGrid, reliable + transient local as map_server).
    #[arg(long, default_value = "/map")]
    map_topic: String,
    /// The people topic (people_msgs/People).
    #[arg(long, default_value = "/people")]
    people_topic: String,
    /// The frame of the map and of everything published.
    #[arg(long, default_value = "map")]
    global_frame: String,
    /// The robot's frame (its pose: global frame → … → base frame through TF).
    #[arg(long, default_value = "base_link")]
    base_frame: String,
    /// Publish β here when it changes (e.g. /goal_pose for nav2's bt_navigator); off by default.
    #[arg(long)]
    goal_topic: Option<String>,
    /// Exit (code 0) after this many seconds.
    #[arg(long)]
    duration: Option<f64>,
    /// Take the time from /clock (rosgraph_msgs/Clock).
    #[arg(long)]
    use_sim_time: bool,
    /// A person not reported for this long is absent, seconds.
    #[arg(long, default_value_t = 1.0)]
    person_timeout: f64,
    /// Also publish every A_E^i, under its task (one grid per layer and change).
    #[arg(long)]
    layers: bool,
    /// The full-size maps (A_E, the gain, each A_E^i) go out when they change, at most this
    /// many times per second, in (0, 1000]; β, the path, the robot and the keepout mask follow
    /// every tick.
    #[arg(long, default_value_t = 1.0)]
    grid_rate: f64,
    /// δ: a new goal replaces the current one only when its gain is higher by more than this.
    #[arg(long, default_value_t = 0.05)]
    margin: f32,
    /// h: choose β for [t, t + h] seconds, people predicted at constant velocity (as `stam
    /// play --horizon`): a fresh β is one that stays admissible longest while they walk, so
    /// nav2 is re-goaled less often; in [0, 30], 0 for β at t only.
    #[arg(long, default_value_t = stam::live::PLAY_HORIZON)]
    horizon: f64,
    /// v, the robot's speed, m/s, in (0, 10]: with it a fresh β is one where the robot would
    /// stay longest while β stays admissible (as `stam play` with its --speed); without it,
    /// the one that stays admissible longest.
    #[arg(long)]
    robot_speed: Option<f64>,
    /// The node's name.
    #[arg(long, default_value = "stam")]
    name: String,
    /// One JSON line per tick on stdout (as `stam play --json`).
    #[arg(long)]
    json: bool,
}

/// Runs the node.
pub fn ros(a: RosArgs) -> Result<ExitCode> {
    let w = stam::world::load(&a.world).map_err(bad_at)?;
    let domain = match a.domain {
        Some(d) => d,
        None => match std::env::var("ROS_DOMAIN_ID") {
            Ok(v) if !v.trim().is_empty() => v
                .trim()
                .parse()
                .map_err(|_| bad(format!("ROS_DOMAIN_ID must be a number in 0..=232, got '{v}'")))?,
            _ => 0,
        },
    };
    let p = NodeParams {
        name: a.name.clone(),
        rate: a.rate,
        domain,
        map_topic: a.map_topic,
        people_topic: a.people_topic,
        global_frame: a.global_frame,
        base_frame: a.base_frame,
        goal_topic: a.goal_topic,
        duration: a.duration,
        use_sim_time: a.use_sim_time,
        person_timeout: a.person_timeout,
        layers: a.layers,
        grid_rate: a.grid_rate,
        play: PlayOptions {
            mode: RobotMode::Fixed,
            switch_margin: a.margin,
            full: false,
            horizon: a.horizon,
            robot_speed: a.robot_speed,
        },
    };
    p.validate().map_err(bad)?;
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed))
        .map_err(|e| anyhow::anyhow!("cannot handle Ctrl-C: {e}"))?;
    let name = a.name;
    let mut log = |line: &str| eprintln!("[{name}] {line}");
    log(&format!("joining domain {domain} with world '{}' ({} Hz)", w.name, p.rate));
    let areas = w.spaces[0].1.space().len();
    let mut out_err = None;
    let mut on_tick = |step: &stam::live::Step| {
        if a.json && out_err.is_none() {
            use std::io::Write as _;
            let line = serde_json::to_string(&TickReport::of(&step.tick, areas, step.robot));
            let written =
                line.map_err(std::io::Error::other).and_then(|l| writeln!(std::io::stdout().lock(), "{l}"));
            if let Err(e) = written {
                out_err = Some(e);
            }
        }
    };
    let summary = match stam::ros::node::run(&w, &p, &stop, &mut on_tick, &mut log) {
        Ok(s) => s,
        Err(RosError::Parameter(m)) => return Err(bad(m)),
        Err(e) => return Err(e.into()),
    };
    eprintln!(
        "[{name}] {} ticks, a goal in {}, {} goal changes, {} maps received, {} bad messages skipped",
        summary.ticks, summary.goals, summary.goal_changes, summary.maps, summary.skipped
    );
    Ok(ExitCode::SUCCESS)
}
