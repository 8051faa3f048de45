//! `stam play`: the live loop over a world's timeline.

use crate::{bad, bad_at};
use anyhow::Result;
use clap::Args;
use stam::live::{Drive, Live, LiveParams, RobotMode};
use std::path::PathBuf;
use std::process::ExitCode;

/// Options of `stam play`.
#[derive(Args)]
pub struct PlayArgs {
    /// The world (RON).
    pub(crate) world: PathBuf,
    /// First tick's time, seconds (default: the world's `time`; within ±1e12). At most
    /// 1 000 000 ticks from --from to --to.
    #[arg(long)]
    pub(crate) from: Option<f64>,
    /// Last tick's time, seconds (default: the end of the last track or task window, else
    /// 10 s after --from).
    #[arg(long)]
    pub(crate) to: Option<f64>,
    /// Ticks per second, in [0.001, 1000].
    #[arg(long, default_value_t = 10.0)]
    pub(crate) rate: f64,
    /// `drive`: the robot drives along its path; `fixed`: it stays where it starts.
    #[arg(long, default_value = "drive", value_parser = ["drive", "fixed"])]
    pub(crate) robot: String,
    /// Cruise speed of a driving robot, m/s.
    #[arg(long, default_value_t = 0.5)]
    pub(crate) speed: f64,
    /// δ: a new goal replaces the current one only when its gain is higher by more than this.
    #[arg(long, default_value_t = 0.05)]
    pub(crate) margin: f32,
    /// Recompute every map at every tick (same results, for comparison).
    #[arg(long)]
    pub(crate) full: bool,
    /// h: choose β for [t, t + h] seconds, people predicted at constant velocity: a fresh β
    /// is one where the robot, driving at --speed, would stay longest while it stays
    /// admissible (with `--robot fixed`: the one that stays admissible longest;
    /// docs/concepts.md); in [0, 30], 0 for β at t only.
    #[arg(long, default_value_t = stam::live::PLAY_HORIZON)]
    pub(crate) horizon: f64,
    /// Write an animated GIF of A_E over time and a PNG timeline of tick times and goal
    /// switches here.
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Write every tick to this MCAP file as rosbag2 records it: A_E, the gain and the cost as
    /// nav_msgs/OccupancyGrid, β and the robot as PoseStamped, the path as a Path, under
    /// /stam/<task>/… (the world's first space must be a grid).
    #[arg(long)]
    pub(crate) bag: Option<PathBuf>,
    /// One JSON line per tick on stdout.
    #[arg(long)]
    pub(crate) json: bool,
}

/// Slowest and fastest `--rate`, ticks per second.
const MIN_RATE: f64 = 1e-3;
const MAX_RATE: f64 = 1e3;
/// Most ticks one run makes.
const MAX_TICKS: usize = 1_000_000;
use stam::timeline::MAX_TIME;

/// Runs `stam play`.
pub fn play(a: PlayArgs) -> Result<ExitCode> {
    let w = stam::world::load(&a.world).map_err(bad_at)?;
    if !(MIN_RATE..=MAX_RATE).contains(&a.rate) {
        return Err(bad(format!(
            "--rate must be in [{MIN_RATE}, {MAX_RATE}] ticks per second, got {}",
            a.rate
        )));
    }
    let from = a.from.unwrap_or(w.time);
    let end = w.timeline.span().map(|(_, b)| b).filter(|&b| b > from).unwrap_or(from + 10.0);
    let to = a.to.unwrap_or(end);
    if !(from.is_finite() && to.is_finite()) {
        return Err(bad(format!("--from and --to must be finite, got {from} and {to}")));
    }
    if from.abs() > MAX_TIME || to.abs() > MAX_TIME {
        return Err(bad(format!("--from and --to must be within ±{MAX_TIME:e} s, got {from} and {to}")));
    }
    if to < from {
        return Err(bad(format!("--to ({to}) comes before --from ({from})")));
    }
    // The count of ticks, checked before anything is allocated for them.
    let count = (to - from) * a.rate + 1.0;
    if count > MAX_TICKS as f64 {
        return Err(bad(format!(
            "--from {from} --to {to} at --rate {} makes {count:.0} ticks; at most {MAX_TICKS} (a shorter span or a lower rate)",
            a.rate
        )));
    }
    let drive = Drive { speed: a.speed, ..Drive::default() };
    drive.validate().map_err(bad)?;
    let mode = if a.robot == "fixed" { RobotMode::Fixed } else { RobotMode::Drive(drive) };
    let robot_speed = matches!(mode, RobotMode::Drive(_)).then_some(a.speed);
    let horizon = stam::live::Horizon { seconds: a.horizon, robot_speed, ..Default::default() };
    horizon.validate().map_err(|e| bad(format!("--horizon: {e}")))?;
    let params = LiveParams { switch_margin: a.margin, full: a.full, horizon, ..LiveParams::default() };
    params.validate().map_err(bad)?;
    if w.team.len() > 1 {
        if a.bag.is_some() {
            return Err(bad("--bag records one robot; a world with a team of robots has no bag yet"));
        }
        let ticks = ((to - from) * a.rate + 1e-9).floor() as usize + 1;
        let p = crate::team::Play {
            from,
            rate: a.rate,
            ticks,
            params,
            mode,
            out: a.out.as_deref(),
            json: a.json,
        };
        return crate::team::play(&w, &a.world, p);
    }
    let (space_name, built, cost) = &w.spaces[0];
    let space = built.space();
    let mut live = Live::with_tasks(space, cost, w.task_layers.clone(), params).map_err(bad)?;
    let dt = 1.0 / a.rate;
    let ticks = ((to - from) * a.rate + 1e-9).floor() as usize + 1;
    let (stem, every, mut anim) = animation(a.out.as_deref(), &w.name, built, dt, ticks)?;
    let grid = match built {
        stam::world::Built::Grid(g) => Some(g.clone()),
        _ => None,
    };
    let mut bag = match (&a.bag, &grid) {
        (Some(p), Some(_)) => Some(stam::formats::bag::Bag::create(p).map_err(crate::bad_at)?),
        (Some(_), None) => {
            return Err(bad(format!("--bag writes OccupancyGrids: space '{space_name}' is not a grid")));
        }
        _ => None,
    };
    let bar = indicatif::ProgressBar::new(ticks as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} ticks, {elapsed} ({eta} left)")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    if a.json {
        bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
    }
    let mut robot = w.robot;
    let (mut switches, mut times) = (0usize, Vec::with_capacity(ticks));
    let mut summary = (0.0f64, 0usize);
    let mut run = stam::live::RunSummary::new();
    let mut band = None;
    for k in 0..ticks {
        let t = from + k as f64 * dt;
        let state = w.timeline.at(t).map_err(bad)?;
        let tick = live.tick(&state, robot)?;
        switches += usize::from(tick.goal_changed && k > 0);
        times.push((t, tick.times.total, switches as f64));
        summary.0 += tick.times.total;
        summary.1 += usize::from(tick.goal.is_ok());
        if let Some(task) = &tick.task {
            band = stam::live::band_of(live.config(), task).or(band);
        }
        run.observe(&tick, &state, robot, band);
        if a.json {
            say!("{}", stam::report::tick(&tick, space.len()))?;
        }
        if let (Some(b), Some(g)) = (bag.as_mut(), &grid) {
            let root = match &tick.task {
                Some(task) => stam::ros::task_topic(task),
                None => "/stam/idle".to_string(),
            };
            if k == 0 {
                b.grid("/stam/cost", t, g, cost)?;
            }
            b.grid(&format!("{root}/composed"), t, g, live.maps().composed())?;
            b.grid(&format!("{root}/gain"), t, g, live.maps().gain())?;
            b.pose("/stam/robot", t, robot)?;
            if let Ok(goal) = &tick.goal {
                b.pose(&format!("{root}/goal"), t, goal.pose)?;
            }
            if let Some(p) = &tick.path {
                let heading = tick.goal.as_ref().ok().map(|g| g.pose.heading);
                b.path(&format!("{root}/path"), t, &stam::ros::path_poses(space, &p.areas, heading))?;
            }
        }
        if let Some(anim) = anim.as_mut()
            && k % every == 0
        {
            let path: Vec<usize> = tick.path.as_ref().map(|p| p.areas.clone()).unwrap_or_default();
            let overlay = stam::render::Overlay {
                state: Some(&state),
                robot: Some(robot),
                goal: tick.goal.as_ref().ok().map(|g| g.pose),
                path: &path,
                team: &[],
            };
            let set: Vec<String> = tick.tasks.iter().map(|t| t.id()).collect();
            let title = format!("{} — A_E of {{{}}} at t = {t:.1} s ({space_name})", w.name, set.join(", "));
            let panel = stam::render::Panel {
                title: &title,
                built,
                values: live.maps().composed(),
                cost: Some(cost),
                overlay: &overlay,
                legend: "A_E: 1 = the area affords the tasks",
            };
            anim.frame(&panel)?;
        }
        if let (RobotMode::Drive(d), Some(p), Ok(g)) = (mode, &tick.path, &tick.goal) {
            robot = d.advance(space, p, robot, g.pose.heading, dt);
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    if let Some(b) = bag {
        b.finish().map_err(crate::bad_at)?;
    }
    if let Some(anim) = anim {
        if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
            eprintln!("encoding the animation …");
        }
        anim.finish()?;
    }
    if let Some(s) = &stem {
        let chart = |title: &str, y: &str, pts: Vec<(f64, f64, f64)>| stam::render::Chart {
            title: title.into(),
            x_label: "t (s)".into(),
            y_label: y.into(),
            series: vec![stam::render::Series { label: title.into(), points: pts }],
        };
        stam::render::draw_charts(
            &s.with_extension("timeline.png"),
            &[
                chart("tick time", "ms", times.iter().map(|&(t, ms, _)| (t, ms, 0.0)).collect()),
                chart(
                    "goal switches",
                    "switches so far",
                    times.iter().map(|&(t, _, n)| (t, n, 0.0)).collect(),
                ),
            ],
        )?;
    }
    let figures = run.figures(band);
    if a.json {
        say!("{}", serde_json::json!({ "summary": figures }))?;
    } else {
        say!(
            "{}: {ticks} ticks from t = {from} to {to} s at {} Hz on '{space_name}': a goal in {}, {switches} goal switches, mean tick {:.2} ms",
            a.world.display(),
            a.rate,
            summary.1,
            summary.0 / ticks as f64
        )?;
        let band_text = match (figures.band, figures.robot_band_error_m, figures.goal_band_error_m) {
            (Some((lo, hi)), Some(r), Some(g)) => {
                format!("; band {lo}–{hi} m: the robot {r:.2} m outside it on average, β {g:.2} m")
            }
            _ => String::new(),
        };
        let ahead =
            if a.horizon > 0.0 { format!(" (β chosen for {} s ahead)", a.horizon) } else { String::new() };
        say!(
            "{:.1} goal switches per minute{ahead}, a β lasts {:.2} s on average{band_text}",
            figures.switches_per_minute,
            figures.mean_goal_lifetime_s
        )?;
        if let Some(s) = &stem {
            say!(
                "wrote {} and {}",
                s.with_extension("gif").display(),
                s.with_extension("timeline.png").display()
            )?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Where `--out` puts a run's files (`<out>/<world>-play`), which ticks the animation draws
/// (every k-th), and the animation, when there is an `--out`.
pub(crate) fn animation(
    out: Option<&std::path::Path>,
    world: &str,
    built: &stam::world::Built,
    dt: f64,
    ticks: usize,
) -> Result<(Option<PathBuf>, usize, Option<stam::render::Animation>)> {
    if let Some(dir) = out {
        crate::out_dir(dir)?;
    }
    let stem = out.map(|d| d.join(format!("{world}-play")));
    let every = frame_every(ticks);
    let anim = match &stem {
        Some(s) => Some(stam::render::Animation::create(
            &s.with_extension("gif"),
            built,
            (1000.0 * dt * every as f64) as u32,
        )?),
        None => None,
    };
    Ok((stem, every, anim))
}

/// Draw every k-th tick, for at most about 150 frames.
fn frame_every(ticks: usize) -> usize {
    ticks.div_ceil(150).max(1)
}
