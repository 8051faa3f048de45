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
        /// Print the report as JSON.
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

fn bad(e: impl std::fmt::Display) -> anyhow::Error {
    BadInput(e.to_string()).into()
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
        Command::Movingai { map, scen, tolerance, json } => {
            if !(tolerance.is_finite() && tolerance >= 0.0) {
                return Err(bad(format!("--tolerance must be a finite number ≥ 0, got {tolerance}")));
            }
            let grid = stam::movingai::read_map(&map).map_err(bad)?;
            let problems = stam::movingai::read_scenarios(&scen, &grid).map_err(bad)?;
            let report = stam::movingai::run(&grid, &problems, tolerance);
            if json {
                println!("{}", serde_json::to_string_pretty(&report)?);
            } else {
                println!("map        {}  ({}×{})", map.display(), grid.width(), grid.height());
                println!("problems   {}", report.problems);
                println!("matched    {} (|error| ≤ {})", report.matched, report.tolerance);
                println!("max error  {:.3e}", report.max_abs_error);
                println!(
                    "total      {:.1} ms   median {:.1} µs/problem   {} expansions",
                    report.total_ms, report.median_us, report.expanded
                );
                for m in &report.mismatches {
                    println!("  line {}: found {} expected {}", m.line, m.length, m.optimal);
                }
            }
            Ok(if report.matched == report.problems { ExitCode::SUCCESS } else { ExitCode::from(1) })
        }
    }
}
