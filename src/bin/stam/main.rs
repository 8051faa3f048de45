//! The `stam` command: a thin layer over the library.
//!
//! Exit codes: 0 success, 2 bad input (the message says what and where), 1 internal failure
//! (including a benchmark run that does not match its stored optima).

use anyhow::Result;
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "stam",
    version,
    about = "Spatio-temporal affordance maps: where can the robot do the task, right now?"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Runs the planner on a MovingAI benchmark and checks every optimal length.
    Movingai {
        /// The `.map` file.
        map: PathBuf,
        /// The `.map.scen` file.
        scen: PathBuf,
        /// Largest accepted |length − optimal| for every problem (default: half a unit of the
        /// last decimal each optimum is printed with, at least 1e-4).
        #[arg(long)]
        tolerance: Option<f64>,
        /// Solve each problem N times in a row and report its fastest time (for timing on a
        /// busy machine).
        #[arg(long, value_name = "N", default_value_t = 1)]
        repeat: usize,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Checks a world file: syntax, fields, numbers and references.
    Check {
        /// The world (RON).
        world: PathBuf,
    },
    /// Evaluates the world's tasks on its first space: goal, path, affordance maps.
    Run {
        /// The world (RON).
        world: PathBuf,
        /// Write every map of the run here: PNG pictures, and map_server YAML + PGM for grids.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Evaluate at this world time, seconds, instead of the world's `time` (the state from
        /// the tracks, the tasks active then, temporal models at that time).
        #[arg(long)]
        time: Option<f64>,
        /// Write the run to this MCAP file as rosbag2 records it (every map as a
        /// nav_msgs/OccupancyGrid, β as a PoseStamped, the path as a Path, under
        /// /stam/<task>/…), for `ros2 bag play`, RViz and Foxglove.
        #[arg(long)]
        bag: Option<PathBuf>,
        /// Print as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Evaluates the world's tasks on every space of the world, side by side.
    Compare {
        /// The world (RON).
        world: PathBuf,
        /// Write the composed A_E and the gain map of every space here, as PNG.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Evaluate at this world time, seconds, instead of the world's `time` (the state from
        /// the tracks, the tasks active then, temporal models at that time).
        #[arg(long)]
        time: Option<f64>,
        /// Print as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Records a simulated following demonstration on the world's grid: the world's first task's
    /// entity is the target, which wanders; the robot is the expert follower.
    Simulate {
        /// The world (RON); it needs a grid space.
        world: PathBuf,
        /// Steps of 0.1 s.
        #[arg(long, default_value_t = 1000)]
        steps: usize,
        /// Seed of every random choice.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Closest following distance, metres.
        #[arg(long, default_value_t = 1.2)]
        d_min: f64,
        /// Farthest following distance, metres.
        #[arg(long, default_value_t = 2.0)]
        d_max: f64,
        /// The simulated expert: `paper` or `situational` (see `stam experiment following
        /// --help`).
        #[arg(long, value_enum, default_value_t = experiment::ExpertArg::Paper)]
        expert: experiment::ExpertArg,
        /// The CSV to write (t, target pose, follower pose, the target's context features),
        /// replaced atomically.
        #[arg(long)]
        out: PathBuf,
    },
    /// Reproducible experiments of the paper.
    Experiment {
        #[command(subcommand)]
        command: experiment::ExperimentCommand,
    },
    /// Robot descriptions (URDF).
    Robot {
        #[command(subcommand)]
        command: RobotCommand,
    },
    /// Occupancy maps in the ROS map_server format.
    Map {
        #[command(subcommand)]
        command: MapCommand,
    },
    /// Plays a world over time: the live loop, a tick per 1/rate seconds, with stable goals.
    Play(play::PlayArgs),
    /// A live ROS 2 node: map, people and TF in; A_E, β, the path and a nav2 keepout mask out.
    #[cfg(feature = "ros2")]
    Ros(ros::RosArgs),
    /// Models of *when* states hold (FreMEn), from long-term observations.
    Temporal {
        #[command(subcommand)]
        command: temporal::TemporalCommand,
    },
    /// Learns signatures from demonstrations (Gaussian mixtures by EM, k by BIC, GMR queries).
    Learn {
        #[command(subcommand)]
        command: LearnCommand,
    },
}

#[derive(Subcommand)]
enum RobotCommand {
    /// The footprint polygon (collision geometry of the base link and the links fixed to it,
    /// projected on the floor) and its inscribed and circumscribed radii, as costmap_2d derives
    /// them.
    Info {
        /// The URDF file (xacro expanded).
        urdf: PathBuf,
        /// The base link (default: base_link, else base_footprint).
        #[arg(long)]
        link: Option<String>,
        /// Print as JSON.
        #[arg(long)]
        json: bool,
    },
}

/// A failure caused by the user's input: exit code 2.
#[derive(Debug)]
struct BadInput(String);

impl std::fmt::Display for BadInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for BadInput {}

/// `println!` that returns the write error instead of panicking (a closed pipe, as in
/// `stam … | head`, then ends the program quietly).
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($t)*)
    }};
}

mod experiment;
mod learn;
mod map;
mod output;
mod play;
#[cfg(feature = "ros2")]
mod ros;
mod run;
mod team;
mod temporal;

use learn::LearnCommand;
use map::MapCommand;
use run::run_world;

/// An output folder (`--out`), checked before any work: made if missing, refused (exit 2, with
/// its path) when a file stands there or it cannot be made.
pub(crate) fn out_dir(dir: &std::path::Path) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(bad(format!(
            "{}: --out must be a folder, and a file of that name exists",
            dir.display()
        )));
    }
    std::fs::create_dir_all(dir).map_err(|e| bad(format!("{}: cannot create the folder: {e}", dir.display())))
}

pub(crate) fn bad(e: impl std::fmt::Display) -> anyhow::Error {
    BadInput(e.to_string()).into()
}

/// A bad input in a file: the message, then the offending line with a caret under the column.
pub(crate) fn bad_at(e: stam::formats::FormatError) -> anyhow::Error {
    let mut msg = e.to_string();
    if e.line > 0
        && let Ok(text) = std::fs::read_to_string(&e.file)
        && let Some(line) = text.lines().nth(e.line - 1)
    {
        let shown: String = line.chars().take(160).collect();
        let col = e.column.max(1).min(shown.chars().count() + 1);
        msg += &format!("\n{:>5} | {shown}\n      | {}^", e.line, " ".repeat(col - 1));
    }
    BadInput(msg).into()
}

/// Every option and argument that takes a value accepts a negative number (`--rate -1` is then
/// refused by its own check, saying what is allowed, not by the parser's "unexpected argument").
fn negatives(cmd: clap::Command) -> clap::Command {
    cmd.mut_args(|a| if a.get_action().takes_values() { a.allow_negative_numbers(true) } else { a })
        .mut_subcommands(negatives)
}

/// Whether the error is a closed stdout (as in `stam play --json | head -1`).
fn broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>().is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

fn main() -> ExitCode {
    use clap::{CommandFactory, FromArgMatches};
    let matches = negatives(Cli::command()).get_matches();
    let cli = match Cli::from_arg_matches(&matches) {
        Ok(c) => c,
        Err(e) => e.exit(),
    };
    match run(cli) {
        Ok(code) => code,
        // The reader went away: nothing more to say, and nothing went wrong.
        Err(e) if broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            if e.downcast_ref::<BadInput>().is_some() { ExitCode::from(2) } else { ExitCode::from(1) }
        }
    }
}

fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Movingai { map, scen, tolerance, repeat, json } => {
            if let Some(t) = tolerance
                && !(t.is_finite() && t >= 0.0)
            {
                return Err(bad(format!("--tolerance must be a finite number ≥ 0, got {t}")));
            }
            if repeat == 0 {
                return Err(bad("--repeat must be at least 1"));
            }
            let grid = stam::movingai::read_map(&map).map_err(bad)?;
            let problems = stam::movingai::read_scenarios(&scen, &grid).map_err(bad)?;
            if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
                eprintln!(
                    "solving {} problems × {repeat} on {} threads …",
                    problems.len(),
                    rayon::current_num_threads()
                );
            }
            let report = stam::movingai::run_repeated(&grid, &problems, tolerance, repeat);
            if json {
                say!("{}", serde_json::to_string_pretty(&report)?)?;
            } else {
                say!("map        {}  ({}×{})", map.display(), grid.width(), grid.height())?;
                say!("problems   {}", report.problems)?;
                let within = report.tolerance.map_or("the printed precision".to_string(), |t| t.to_string());
                say!("matched    {} (|error| ≤ {within})", report.matched)?;
                say!("max error  {:.3e}", report.max_abs_error)?;
                say!(
                    "total      {:.1} ms wall clock   median {:.1} µs/problem   {} expansions",
                    report.total_ms,
                    report.median_us,
                    report.expanded
                )?;
                if report.repeats > 1 {
                    say!(
                        "timing     fastest of {} repeats per problem; {:.1} ms of search summed over the problems (CPU time, on every thread)",
                        report.repeats,
                        report.search_ms
                    )?;
                }
                for m in &report.mismatches {
                    say!("  line {}: found {} expected {}", m.line, m.length, m.optimal)?;
                }
            }
            Ok(if report.matched == report.problems { ExitCode::SUCCESS } else { ExitCode::from(1) })
        }
        Command::Robot { command: RobotCommand::Info { urdf, link, json } } => {
            let f = stam::formats::urdf::read_footprint(&urdf, link.as_deref()).map_err(bad_at)?;
            if json {
                let polygon: Vec<[f64; 2]> = f.polygon.iter().map(|p| [p.x, p.y]).collect();
                let v = serde_json::json!({
                    "file": urdf, "footprint": polygon, "inscribed_radius": f.inscribed_radius,
                    "circumscribed_radius": f.circumscribed_radius, "links": f.links,
                });
                say!("{}", serde_json::to_string_pretty(&v)?)?;
            } else {
                let pts: Vec<String> =
                    f.polygon.iter().map(|p| format!("[{:.4}, {:.4}]", p.x, p.y)).collect();
                say!("links                 {}", f.links.join(", "))?;
                say!("footprint             [{}]", pts.join(", "))?;
                say!("inscribed_radius      {:.4} m", f.inscribed_radius)?;
                say!("circumscribed_radius  {:.4} m", f.circumscribed_radius)?;
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Learn { command } => learn::learn(command),
        Command::Temporal { command } => temporal::run(command),
        Command::Play(args) => play::play(args),
        #[cfg(feature = "ros2")]
        Command::Ros(args) => ros::ros(args),
        Command::Experiment { command } => experiment::run(command),
        Command::Check { world } => {
            let w = stam::world::load(&world).map_err(bad_at)?;
            let spaces: Vec<String> = w
                .spaces
                .iter()
                .map(|(n, b, _)| format!("{n} ({}, {} areas)", b.space().kind(), b.space().len()))
                .collect();
            let plural = |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
            say!(
                "{}: world '{}' is valid: {}; {}, {}",
                world.display(),
                w.name,
                spaces.join(", "),
                plural(w.state.entities().len(), "entity", "entities"),
                plural(w.tasks.len(), "task", "tasks"),
            )?;
            if w.team.len() > 1 {
                let robots: Vec<String> = w
                    .team
                    .iter()
                    .map(|m| format!("{} (radius {:.2} m)", m.id, m.footprint.circumscribed_radius))
                    .collect();
                say!("  a team of {}: {}", w.team.len(), robots.join(", "))?;
                for d in &w.duties {
                    let who =
                        d.robot.as_ref().map_or(format!("{} robots", d.robots), |r| format!("robot {r}"));
                    say!("  task {} is served by {who}", d.task.id())?;
                }
            }
            for window in w.timeline.tasks() {
                let t = &window.task;
                // The layers it brings, in the set of tasks active with it at its start.
                let at = window.from.unwrap_or(w.time);
                let active = w.timeline.at(at).map(|s| s.tasks().to_vec()).unwrap_or_default();
                let set = if active.iter().any(|a| a.same(t)) { active } else { vec![t.clone()] };
                let primary = stam::state::primary_of(&set).is_some_and(|p| p.same(t));
                let config = w.task_layers.config_for(&set).map_err(bad)?;
                let names: Vec<&str> = config
                    .layers
                    .iter()
                    .filter(|l| l.task.as_ref().is_none_or(|lt| lt.same(t)))
                    .map(|l| l.name.strip_prefix(&format!("{}/", t.id())).unwrap_or(&l.name))
                    .collect();
                let window = match (window.from, window.to) {
                    (None, None) => "always".to_string(),
                    (a, b) => format!(
                        "from {} to {}",
                        a.map_or("the start".into(), |v| format!("{v} s")),
                        b.map_or("the end".into(), |v| format!("{v} s"))
                    ),
                };
                let role = if primary && set.len() > 1 { ", primary" } else { "" };
                say!(
                    "  task {} ({window}{role}): {} from {}",
                    t.id(),
                    plural(names.len(), "layer", "layers"),
                    w.task_layers.source(t, primary)
                )?;
                say!("    {}", names.join(", "))?;
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Run { world, out, time, bag, json } => {
            run_world(&world, out.as_deref(), time, bag.as_deref(), json, false)
        }
        Command::Compare { world, out, time, json } => {
            run_world(&world, out.as_deref(), time, None, json, true)
        }
        Command::Simulate { world, steps, seed, d_min, d_max, expert, out } => {
            let w = stam::world::load(&world).map_err(bad_at)?;
            let (fw, radius) = stam::experiment::FollowingWorld::from_world(&w).map_err(bad)?;
            let cfg = stam::sim::SimConfig {
                steps,
                seed,
                d_min,
                d_max,
                radius,
                expert: expert.into(),
                ..Default::default()
            };
            let rows = stam::sim::simulate(&fw.grid, fw.target, fw.follower, &cfg).map_err(bad)?;
            stam::formats::write_atomically(&out, stam::sim::to_csv(&rows, &fw.grid).as_bytes())
                .map_err(|e| anyhow::anyhow!("{}: {e}", out.display()))?;
            let mean_d = rows.iter().map(|r| r.target.position().dist(r.follower.position())).sum::<f64>()
                / rows.len() as f64;
            say!(
                "{}: {} steps ({:.0} s), mean following distance {mean_d:.2} m → {}",
                world.display(),
                rows.len(),
                rows.len() as f64 * cfg.dt,
                out.display()
            )?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Map { command } => map::run(command),
    }
}
