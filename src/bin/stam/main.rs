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
        /// Largest accepted |length − optimal|.
        #[arg(long, default_value_t = 1e-4)]
        tolerance: f64,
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
        /// The CSV to write (t, target pose, follower pose), replaced atomically.
        #[arg(long)]
        out: PathBuf,
    },
    /// Reproducible experiments of the paper.
    Experiment {
        #[command(subcommand)]
        command: experiment::ExperimentCommand,
    },
    /// Occupancy maps in the ROS map_server format.
    Map {
        #[command(subcommand)]
        command: MapCommand,
    },
    /// Learns signatures from demonstrations (Gaussian mixtures by EM, k by BIC, GMR queries).
    Learn {
        #[command(subcommand)]
        command: LearnCommand,
    },
}

#[derive(Subcommand)]
enum MapCommand {
    /// Size, resolution and free / occupied / unknown counts of a map_server YAML + image.
    Info {
        /// The map's YAML file.
        map: PathBuf,
        /// Print as JSON.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Subcommand)]
enum LearnCommand {
    /// Fits mixtures of 1..=k-max components and keeps the one of lowest BIC.
    Fit {
        /// The CSV file (a header row, then numbers).
        data: PathBuf,
        /// Columns to fit, comma-separated (default: all). Not with --frame.
        #[arg(long, value_delimiter = ',')]
        columns: Option<Vec<String>>,
        /// Learn a pose signature from demonstration columns (target_x, …, follower_heading):
        /// `target` (the follower in the target's frame) or `absolute` (the paper's six raw
        /// values).
        #[arg(long, value_parser = parse_frame)]
        frame: Option<stam::learn::Frame>,
        /// Largest number of components.
        #[arg(long, default_value_t = 8)]
        k_max: usize,
        /// EM restarts per k.
        #[arg(long, default_value_t = 5)]
        n_init: usize,
        /// Seed of the k-means initialisations.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Convergence threshold on the mean log-likelihood per sample.
        #[arg(long, default_value_t = 1e-3)]
        tol: f64,
        /// Added to every covariance's diagonal.
        #[arg(long, default_value_t = 1e-6)]
        reg_covar: f64,
        /// Write the chosen model into this library file (RON), replacing it atomically.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Name of the signature in the library.
        #[arg(long, default_value = "learned")]
        name: String,
        /// Print the candidates as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Conditions a learned model on given values (GMR) and prints the conditional mean and
    /// covariance of the other columns.
    Query {
        /// The library file written by `stam learn fit --out`.
        model: PathBuf,
        /// Given values, `column=value` comma-separated.
        #[arg(long, value_delimiter = ',', required = true)]
        given: Vec<String>,
        /// Which signature of the library (default: the only learned one).
        #[arg(long)]
        name: Option<String>,
        /// Print as JSON.
        #[arg(long)]
        json: bool,
    },
}

fn parse_frame(s: &str) -> Result<stam::learn::Frame, String> {
    match s {
        "target" => Ok(stam::learn::Frame::Target),
        "absolute" => Ok(stam::learn::Frame::Absolute),
        other => Err(format!("expected 'target' or 'absolute', got '{other}'")),
    }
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

fn bad(e: impl std::fmt::Display) -> anyhow::Error {
    BadInput(e.to_string()).into()
}

/// A bad input in a file: the message, then the offending line with a caret under the column.
fn bad_at(e: stam::formats::FormatError) -> anyhow::Error {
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            if e.downcast_ref::<BadInput>().is_some() { ExitCode::from(2) } else { ExitCode::from(1) }
        }
    }
}

fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Movingai { map, scen, tolerance, repeat, json } => {
            if !(tolerance.is_finite() && tolerance >= 0.0) {
                return Err(bad(format!("--tolerance must be a finite number ≥ 0, got {tolerance}")));
            }
            if repeat == 0 {
                return Err(bad("--repeat must be at least 1"));
            }
            let grid = stam::movingai::read_map(&map).map_err(bad)?;
            let problems = stam::movingai::read_scenarios(&scen, &grid).map_err(bad)?;
            let report = stam::movingai::run_repeated(&grid, &problems, tolerance, repeat);
            if json {
                say!("{}", serde_json::to_string_pretty(&report)?)?;
            } else {
                say!("map        {}  ({}×{})", map.display(), grid.width(), grid.height())?;
                say!("problems   {}", report.problems)?;
                say!("matched    {} (|error| ≤ {})", report.matched, report.tolerance)?;
                say!("max error  {:.3e}", report.max_abs_error)?;
                say!(
                    "total      {:.1} ms   median {:.1} µs/problem   {} expansions",
                    report.total_ms,
                    report.median_us,
                    report.expanded
                )?;
                if report.repeats > 1 {
                    say!(
                        "timing     fastest of {} repeats per problem; {:.1} ms summed",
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
        Command::Learn { command } => learn(command),
        Command::Experiment { command } => experiment::run(command),
        Command::Check { world } => {
            let w = stam::world::load(&world).map_err(bad_at)?;
            let spaces: Vec<String> = w
                .spaces
                .iter()
                .map(|(n, b, _)| format!("{n} ({}, {} areas)", b.space().kind(), b.space().len()))
                .collect();
            say!(
                "{}: world '{}' is valid: {}; {} entities, {} tasks, {} layers",
                world.display(),
                w.name,
                spaces.join(", "),
                w.state.entities().len(),
                w.tasks.len(),
                w.config.layers.len()
            )?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Run { world, out, json } => run_world(&world, out.as_deref(), json, false),
        Command::Compare { world, out, json } => run_world(&world, out.as_deref(), json, true),
        Command::Simulate { world, steps, seed, d_min, d_max, out } => {
            let w = stam::world::load(&world).map_err(bad_at)?;
            let (fw, radius) = stam::experiment::FollowingWorld::from_world(&w).map_err(bad)?;
            let cfg = stam::sim::SimConfig { steps, seed, d_min, d_max, radius, ..Default::default() };
            let rows = stam::sim::simulate(&fw.grid, fw.target, fw.follower, &cfg).map_err(bad)?;
            stam::formats::write_atomically(&out, stam::sim::to_csv(&rows).as_bytes())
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
        Command::Map { command: MapCommand::Info { map, json } } => {
            let m = stam::formats::rosmap::read(&map, stam::space::UnknownPolicy::Lethal).map_err(bad_at)?;
            let c = stam::formats::rosmap::counts(&m.grid);
            let (res, o) = (m.grid.resolution(), m.grid.origin());
            if json {
                let v = serde_json::json!({
                    "map": map.display().to_string(), "image": m.image.display().to_string(),
                    "width": c.width, "height": c.height, "resolution": res, "origin": [o.x, o.y],
                    "free": c.free, "occupied": c.occupied, "unknown": c.unknown,
                });
                say!("{}", serde_json::to_string_pretty(&v)?)?;
            } else {
                say!(
                    "{}: {}×{} cells at {res} m ({:.2} m × {:.2} m), origin ({}, {})",
                    map.display(),
                    c.width,
                    c.height,
                    c.width as f64 * res,
                    c.height as f64 * res,
                    o.x,
                    o.y
                )?;
                say!("free {}   occupied {}   unknown {}", c.free, c.occupied, c.unknown)?;
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// One task on one space, as reported.
fn report(
    w: &stam::world::World,
    index: usize,
    task: &stam::state::Task,
) -> Result<(serde_json::Value, stam::pipeline::Outcome)> {
    let t0 = std::time::Instant::now();
    let out = w.tick(index, task)?;
    let ms = t0.elapsed().as_secs_f64() * 1e3;
    let (name, built, _) = &w.spaces[index];
    let space = built.space();
    let affordances: Vec<serde_json::Value> = out
        .layers
        .iter()
        .map(|(n, m)| {
            let s = m.summary();
            serde_json::json!({ "name": n, "min": s.min, "max": s.max, "mean": s.mean })
        })
        .chain(std::iter::once({
            let s = out.composed.summary();
            serde_json::json!({ "name": "composed", "min": s.min, "max": s.max, "mean": s.mean })
        }))
        .collect();
    let target = w.state.entity(&task.target).map(|e| e.pose.position());
    let goal = match &out.goal {
        Ok(g) => serde_json::json!({
            "x": g.pose.x, "y": g.pose.y, "heading": g.pose.heading, "area": g.area,
            "gain": g.gain, "likelihood": g.likelihood, "admissible": g.admissible,
            "distance_to_target": target.map(|t| t.dist(g.pose.position())),
        }),
        Err(why) => serde_json::json!({ "none": why.to_string() }),
    };
    let path = out.path.as_ref().map(
        |p| serde_json::json!({ "length": p.length, "mean_gain": p.mean_gain(&out.gain), "areas": p.areas }),
    );
    let v = serde_json::json!({
        "space": name, "kind": space.kind(), "areas": space.len(),
        "task": { "kind": format!("{:?}", task.kind), "target": task.target },
        "goal": goal, "path": path, "affordances": affordances, "ms": ms,
    });
    Ok((v, out))
}

fn run_world(
    path: &std::path::Path,
    out_dir: Option<&std::path::Path>,
    json: bool,
    all_spaces: bool,
) -> Result<ExitCode> {
    let w = stam::world::load(path).map_err(bad_at)?;
    let indices: Vec<usize> = if all_spaces { (0..w.spaces.len()).collect() } else { vec![0] };
    let mut reports = Vec::new();
    for task in &w.tasks {
        let mut outcomes = Vec::new();
        for &i in &indices {
            let (v, outcome) = report(&w, i, task)?;
            if let Some(dir) = out_dir {
                std::fs::create_dir_all(dir)?;
                let (space_name, built, cost) = &w.spaces[i];
                let stem = format!("{}-{}-{}", w.name, task.target, space_name);
                let goal = outcome.goal.as_ref().ok().map(|g| g.pose);
                let path_areas = outcome.path.as_ref().map(|p| p.areas.clone()).unwrap_or_default();
                let overlay = stam::render::Overlay {
                    state: Some(&w.state),
                    robot: Some(w.robot),
                    goal,
                    path: &path_areas,
                };
                let mut maps: Vec<(String, Vec<f32>)> = Vec::new();
                if !all_spaces {
                    maps.extend(outcome.layers.iter().map(|(n, m)| (n.clone(), m.to_vec())));
                    maps.push(("cost".into(), cost.to_vec()));
                }
                maps.push(("composed".into(), outcome.composed.to_vec()));
                maps.push(("gain".into(), outcome.gain.to_vec()));
                for (n, values) in &maps {
                    let title = format!("{} — {n} ({}, {})", w.name, space_name, built.space().kind());
                    stam::render::draw_map(
                        &dir.join(format!("{stem}-{n}.png")),
                        &title,
                        built,
                        values,
                        Some(cost),
                        &overlay,
                    )?;
                    if let stam::world::Built::Grid(grid) = built {
                        stam::formats::rosmap::write(&dir.join(format!("{stem}-{n}.yaml")), grid, values)?;
                    }
                }
            }
            reports.push(v);
            outcomes.push(outcome);
        }
        if let (Some(dir), true) = (out_dir, all_spaces) {
            // One picture with the composed A_E of every space side by side.
            let titles: Vec<String> = w
                .spaces
                .iter()
                .map(|(n, b, _)| {
                    format!("{} — A_E on {n} ({}, {} areas)", w.name, b.space().kind(), b.space().len())
                })
                .collect();
            let paths: Vec<Vec<usize>> = outcomes
                .iter()
                .map(|o| o.path.as_ref().map(|p| p.areas.clone()).unwrap_or_default())
                .collect();
            let overlays: Vec<stam::render::Overlay> = outcomes
                .iter()
                .zip(&paths)
                .map(|(o, p)| stam::render::Overlay {
                    state: Some(&w.state),
                    robot: Some(w.robot),
                    goal: o.goal.as_ref().ok().map(|g| g.pose),
                    path: p,
                })
                .collect();
            let panels: Vec<stam::render::Panel> = w
                .spaces
                .iter()
                .zip(&outcomes)
                .zip(&titles)
                .zip(&overlays)
                .map(|((((_, built, cost), o), title), overlay)| stam::render::Panel {
                    title,
                    built,
                    values: &o.composed,
                    cost: Some(cost),
                    overlay,
                })
                .collect();
            stam::render::draw_panels(&dir.join(format!("{}-{}-compare.png", w.name, task.target)), &panels)?;
        }
    }
    if json {
        let first = &reports[0];
        let v = serde_json::json!({ "world": w.name, "goal": first["goal"], "path": first["path"], "affordances": first["affordances"], "runs": reports });
        say!("{}", serde_json::to_string_pretty(&v)?)?;
    } else {
        say!("world '{}' ({})", w.name, path.display())?;
        say!(
            "{:<10} {:<12} {:>7} {:>18} {:>10} {:>10} {:>10} {:>9}",
            "space",
            "kind",
            "areas",
            "goal (x, y, θ)",
            "to target",
            "path (m)",
            "mean gain",
            "ms"
        )?;
        for r in &reports {
            let g = &r["goal"];
            let goal = if g["none"].is_string() {
                format!("none: {}", g["none"].as_str().unwrap_or_default())
            } else {
                format!(
                    "({:.2}, {:.2}, {:.2})",
                    g["x"].as_f64().unwrap_or(f64::NAN),
                    g["y"].as_f64().unwrap_or(f64::NAN),
                    g["heading"].as_f64().unwrap_or(f64::NAN)
                )
            };
            let num = |v: &serde_json::Value| v.as_f64().map_or("-".to_string(), |x| format!("{x:.2}"));
            say!(
                "{:<10} {:<12} {:>7} {:>18} {:>10} {:>10} {:>10} {:>9.2}",
                r["space"].as_str().unwrap_or_default(),
                r["kind"].as_str().unwrap_or_default(),
                r["areas"].as_u64().unwrap_or(0),
                goal,
                num(&g["distance_to_target"]),
                num(&r["path"]["length"]),
                num(&r["path"]["mean_gain"]),
                r["ms"].as_f64().unwrap_or(0.0)
            )?;
        }
        if let Some(dir) = out_dir {
            say!(
                "pictures written to {} (PNG; grids also as map_server YAML + PGM, white = 1)",
                dir.display()
            )?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn learn(command: LearnCommand) -> Result<ExitCode> {
    use stam::affordance::Learned;
    use stam::learn::{FitOptions, demo_features, feature_names, read_csv, select_by_bic};
    use stam::library::{Library, Signature};
    match command {
        LearnCommand::Fit { data, columns, frame, k_max, n_init, seed, tol, reg_covar, out, name, json } => {
            let file = data.display().to_string();
            let table = read_csv(&data).map_err(bad)?;
            let (x, names) = match (frame, columns) {
                (Some(_), Some(_)) => return Err(bad("--frame and --columns do not go together")),
                (Some(f), None) => (demo_features(&table, f, &file).map_err(bad)?, feature_names(f)),
                (None, Some(c)) => (table.select(&c, &file).map_err(bad)?.values, c),
                (None, None) => (table.values.clone(), table.columns.clone()),
            };
            let opts = FitOptions { n_init, seed, tol, reg_covar, ..FitOptions::new(1) };
            let t0 = std::time::Instant::now();
            let sel = select_by_bic(&x, names.len(), k_max, &opts).map_err(bad)?;
            let secs = t0.elapsed().as_secs_f64();
            if json {
                let v = serde_json::json!({
                    "file": file, "samples": x.len() / names.len(), "columns": names,
                    "candidates": sel.candidates, "chosen_k": sel.chosen_k, "seconds": secs,
                });
                say!("{}", serde_json::to_string_pretty(&v)?)?;
            } else {
                say!(
                    "{file}: {} samples of {} ({}), {:.2} s",
                    x.len() / names.len(),
                    names.len(),
                    names.join(", "),
                    secs
                )?;
                say!(
                    "{:>3} {:>14} {:>14} {:>12} {:>6} {:>10}",
                    "k",
                    "BIC",
                    "AIC",
                    "mean ln L",
                    "iter",
                    "converged"
                )?;
                for c in &sel.candidates {
                    let mark = if c.k == sel.chosen_k { " ← BIC" } else { "" };
                    say!(
                        "{:>3} {:>14.3} {:>14.3} {:>12.5} {:>6} {:>10}{mark}",
                        c.k,
                        c.bic,
                        c.aic,
                        c.mean_log_likelihood,
                        c.iterations,
                        c.converged
                    )?;
                }
            }
            if let Some(path) = out {
                let mut lib =
                    if path.exists() { Library::load(&path).map_err(bad)? } else { Library::default() };
                lib.insert(name, Signature::Learned(Learned { frame, columns: names, model: sel.model }));
                lib.save(&path)?;
                if !json {
                    say!("wrote {}", path.display())?;
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        LearnCommand::Query { model, given, name, json } => {
            let lib = Library::load(&model).map_err(bad)?;
            let learned: Vec<(&String, &Learned)> = lib
                .signatures
                .iter()
                .filter_map(|(n, s)| match s {
                    Signature::Learned(l) if name.as_ref().is_none_or(|want| want == n) => Some((n, l)),
                    _ => None,
                })
                .collect();
            let (sig, l) = match learned.as_slice() {
                [one] => *one,
                [] => {
                    return Err(bad(format!(
                        "{}: no learned signature{}",
                        model.display(),
                        name.map(|n| format!(" named '{n}'")).unwrap_or_default()
                    )));
                }
                _ => {
                    return Err(bad(format!(
                        "{}: several learned signatures; choose one with --name",
                        model.display()
                    )));
                }
            };
            let mut idx = Vec::new();
            let mut vals = Vec::new();
            for g in &given {
                let (col, v) =
                    g.split_once('=').ok_or_else(|| bad(format!("--given '{g}': expected column=value")))?;
                let i = l.columns.iter().position(|c| c == col.trim()).ok_or_else(|| {
                    bad(format!(
                        "--given '{g}': no column '{col}' in '{sig}' (it has: {})",
                        l.columns.join(", ")
                    ))
                })?;
                let v: f64 = v
                    .trim()
                    .parse()
                    .ok()
                    .filter(|v: &f64| v.is_finite())
                    .ok_or_else(|| bad(format!("--given '{g}': '{v}' is not a finite number")))?;
                idx.push(i);
                vals.push(v);
            }
            let cond = l.model.condition(&idx, &vals).map_err(bad)?;
            let out_cols: Vec<&String> =
                (0..l.columns.len()).filter(|i| !idx.contains(i)).map(|i| &l.columns[i]).collect();
            let (mean, cov) = (cond.mean(), cond.covariance());
            if json {
                let v = serde_json::json!({ "signature": sig, "columns": out_cols, "mean": mean, "covariance": cov, "components": cond.k() });
                say!("{}", serde_json::to_string_pretty(&v)?)?;
            } else {
                let m = out_cols.len();
                say!(
                    "{sig}: conditional of {} given {}",
                    out_cols.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", "),
                    given.join(", ")
                )?;
                for (r, c) in out_cols.iter().enumerate() {
                    let row: Vec<String> = (0..m).map(|s| format!("{:>11.5}", cov[r * m + s])).collect();
                    say!("  {c:>16}  mean {:>11.5}   cov {}", mean[r], row.join(" "))?;
                }
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}
