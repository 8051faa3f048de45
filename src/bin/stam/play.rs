//! `stam play`: the live loop over a world's timeline.

use crate::output;
use crate::{bad, bad_at};
use anyhow::Result;
use clap::Args;
use stam::formats::topics::TopicTree;
use stam::live::{MAX_RATE, MAX_TICKS, MIN_RATE, PlayOptions, Schedule, ScheduleError};
use stam::report::{SummaryLine, TickReport};
use stam::timeline::MAX_TIME;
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

/// Runs `stam play`: a loop over the library's player ([`stam::live::Player`]), its ticks
/// converted to JSON lines, a bag, an animation and a summary.
pub fn play(a: PlayArgs) -> Result<ExitCode> {
    let w = stam::world::load(&a.world).map_err(bad_at)?;
    let schedule = Schedule::over(&w.timeline, w.time, a.from, a.to, a.rate).map_err(schedule_error)?;
    let options = PlayOptions {
        switch_margin: a.margin,
        full: a.full,
        horizon: a.horizon,
        ..PlayOptions::driving(a.robot != "fixed", a.speed)
    };
    options.live_params().map_err(|e| match e {
        stam::Error::Param(p) if p.of == "horizon" => bad(format!("--horizon: {p}")),
        e => bad(e),
    })?;
    if w.team.len() > 1 {
        if a.bag.is_some() {
            return Err(bad("--bag records one robot; a world with a team of robots has no bag yet"));
        }
        let p = crate::team::Play { schedule, options, out: a.out.as_deref(), json: a.json };
        return crate::team::play(&w, &a.world, p);
    }
    let (space_name, built, cost) = &w.spaces[0];
    let space = built.space();
    let mut player = w.player(0, &options, schedule.dt()).map_err(bad)?;
    let ticks = schedule.ticks;
    let (stem, every, mut anim) = output::animation(a.out.as_deref(), &w.name, built, schedule.dt(), ticks)?;
    let grid = match built {
        stam::world::Built::Grid(g) => Some(g.as_ref()),
        _ => None,
    };
    let mut bag = match (&a.bag, grid) {
        (Some(p), Some(_)) => Some(stam::formats::bag::Bag::create(p).map_err(crate::bad_at)?),
        (Some(_), None) => {
            return Err(bad(format!("--bag writes OccupancyGrids: space '{space_name}' is not a grid")));
        }
        _ => None,
    };
    let mut tree = TopicTree::new("map", false);
    let bar = output::progress(ticks, a.json);
    let mut times = Vec::with_capacity(ticks);
    for k in 0..ticks {
        let t = schedule.time(k);
        let step = player.step(t)?;
        let tick = &step.tick;
        times.push((t, tick.times.total, player.switches() as f64));
        if a.json {
            say!("{}", serde_json::to_string(&TickReport::of(tick, space.len(), step.robot))?)?;
        }
        if let (Some(b), Some(g)) = (bag.as_mut(), grid) {
            if k == 0 {
                tree.map(b, t, g, cost)?;
            }
            tree.tick(b, g, &step.frame(player.live()))?;
        }
        if let Some(anim) = anim.as_mut()
            && k % every == 0
        {
            let path: Vec<usize> = tick.path.as_ref().map(|p| p.areas.clone()).unwrap_or_default();
            let overlay = stam::render::Overlay {
                state: Some(&step.state),
                robot: Some(step.robot),
                goal: tick.goal.as_ref().ok().map(|g| g.pose),
                path: &path,
                team: &[],
            };
            let set: Vec<String> = tick.tasks.iter().map(|t| t.id()).collect();
            let title = format!("{} — A_E of {{{}}} at t = {t:.1} s ({space_name})", w.name, set.join(", "));
            let panel = stam::render::Panel {
                title: &title,
                built,
                values: player.live().maps().composed(),
                cost: Some(cost),
                overlay: &overlay,
                legend: "A_E: 1 = the area affords the tasks",
            };
            anim.frame(&panel)?;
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
        output::timeline_chart(s, &times)?;
    }
    let figures = player.figures();
    if a.json {
        say!("{}", serde_json::to_string(&SummaryLine::new(&figures))?)?;
    } else {
        say!(
            "{}: {ticks} ticks from t = {} to {} s at {} Hz on '{space_name}': a goal in {}, {} goal switches, mean tick {:.2} ms",
            a.world.display(),
            schedule.from,
            schedule.to,
            a.rate,
            figures.ticks_with_goal,
            figures.goal_switches,
            player.mean_tick_ms()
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
        say!("{}", output::social_line(&figures.social))?;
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

/// A schedule's error in the words of the command line.
pub(crate) fn schedule_error(e: ScheduleError) -> anyhow::Error {
    bad(match e {
        ScheduleError::Rate(r) => {
            format!("--rate must be in [{MIN_RATE}, {MAX_RATE}] ticks per second, got {r}")
        }
        ScheduleError::NotFinite(from, to) => format!("--from and --to must be finite, got {from} and {to}"),
        ScheduleError::Range(from, to) => {
            format!("--from and --to must be within ±{MAX_TIME:e} s, got {from} and {to}")
        }
        ScheduleError::Reversed(from, to) => format!("--to ({to}) comes before --from ({from})"),
        ScheduleError::TooMany { from, to, rate, count } => format!(
            "--from {from} --to {to} at --rate {rate} makes {count:.0} ticks; at most {MAX_TICKS} (a shorter span or a lower rate)"
        ),
    })
}
