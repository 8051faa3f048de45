//! `stam temporal …`: FreMEn models of when states hold, fitted from long-term observations.

use crate::{bad, bad_at};
use anyhow::Result;
use clap::{Args, Subcommand};
use stam::temporal::{
    HeldOut, ModelSet, Order, PeriodGrid, TemporalModel, evaluate, read_column, read_locations,
    read_observations,
};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Subcommand)]
pub enum TemporalCommand {
    /// Fits a FreMEn model (and its baselines) per area from an observation file: lines of
    /// `t state`, `t,state` or `t,area,state` (seconds, state in [0, 1]).
    Fit {
        /// The observation file.
        obs: PathBuf,
        #[command(flatten)]
        fit: FitArgs,
    },
    /// Scores a model on held-out sets (`--times` and `--states` files, given in pairs; repeat
    /// for several sets) against the static mean and the 24-bin daily histogram.
    Eval {
        /// The model file.
        model: PathBuf,
        /// A file of times, one per line (repeat for several sets).
        #[arg(long, required = true)]
        times: Vec<PathBuf>,
        /// The states at those times, one per line (as many as --times).
        #[arg(long, required = true)]
        states: Vec<PathBuf>,
        /// Which area's model (default: the only one).
        #[arg(long)]
        area: Option<String>,
        /// Print as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Predicts p(t): at one time, or a series from --from to --to by --step.
    Predict {
        /// The model file.
        model: PathBuf,
        /// The time, seconds.
        #[arg(long, conflicts_with_all = ["from", "to", "step"])]
        at: Option<f64>,
        /// First time of a series, seconds.
        #[arg(long, requires_all = ["to", "step"])]
        from: Option<f64>,
        /// Last time of the series, seconds (included).
        #[arg(long)]
        to: Option<f64>,
        /// Step of the series, seconds.
        #[arg(long)]
        step: Option<f64>,
        /// Which area's model (default: every area).
        #[arg(long)]
        area: Option<String>,
        /// Print as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Per-room presence models from a location-per-sample file (CASAS `location.min`): value v
    /// on a line means the room on line v of --names.
    Rooms {
        /// The location file, one integer per line.
        locations: PathBuf,
        /// The room names, one per line.
        #[arg(long)]
        names: PathBuf,
        /// Minutes between two lines of the location file.
        #[arg(long, default_value_t = 1.0)]
        minutes_per_sample: f64,
        #[command(flatten)]
        fit: FitArgs,
    },
}

#[derive(Args)]
pub struct FitArgs {
    /// Number K of candidate periods T/1 … T/K, in 1..=10080.
    #[arg(long, default_value_t = 84)]
    periods: usize,
    /// The longest period T, seconds.
    #[arg(long, default_value_t = 604_800.0)]
    period_max: f64,
    /// The time phases are measured from, seconds (0: Unix time).
    #[arg(long, default_value_t = 0.0)]
    epoch: f64,
    /// Components used to predict: a number, or `auto` (chosen on the last 20 % of the
    /// observations, no test data).
    #[arg(long, default_value = "auto", value_parser = parse_order)]
    order: Order,
    /// Hold out the last N days of every area's observations: fit on the rest (the model
    /// written), and score FreMEn, the static mean and the histogram on the held-out days.
    #[arg(long, value_name = "N")]
    hold_out_days: Option<f64>,
    /// The model file to write (RON), replaced atomically.
    #[arg(long)]
    out: PathBuf,
    /// Print the fitted models as JSON.
    #[arg(long)]
    json: bool,
}

fn parse_order(s: &str) -> Result<Order, String> {
    if s == "auto" {
        return Ok(Order::Auto);
    }
    s.parse().map(Order::Fixed).map_err(|_| format!("expected a number of components or `auto`, got '{s}'"))
}

fn fit_all(series: BTreeMap<String, Vec<(f64, f64)>>, f: &FitArgs, source: String) -> Result<ExitCode> {
    let grid = PeriodGrid { period_max: f.period_max, periods: f.periods, epoch: f.epoch };
    grid.validate().map_err(bad)?;
    if let Order::Fixed(m) = f.order
        && m > f.periods
    {
        return Err(bad(format!("--order {m} is more than the {} periods of the grid", f.periods)));
    }
    if let Some(d) = f.hold_out_days
        && !(d.is_finite() && d > 0.0)
    {
        return Err(bad(format!("--hold-out-days must be a positive number of days, got {d}")));
    }
    let mut models = BTreeMap::new();
    let mut held_out = Vec::new();
    for (area, obs) in series {
        let (train, test) = match f.hold_out_days {
            Some(days) => {
                let last = obs.last().map_or(0.0, |o| o.0);
                let cut = obs.partition_point(|o| o.0 <= last - days * 86_400.0);
                if cut == 0 {
                    return Err(bad(format!(
                        "{source}: area '{area}': --hold-out-days {days} leaves nothing to fit"
                    )));
                }
                obs.split_at(cut)
            }
            None => (&obs[..], &obs[..0]),
        };
        let m = TemporalModel::fit(grid, f.order, train)
            .map_err(|e| bad(format!("{source}: area '{area}': {e}")))?;
        if !test.is_empty() {
            let (times, states) = test.iter().copied().unzip();
            let e = evaluate(&m, &[HeldOut { name: area.clone(), times, states }]);
            held_out.push((area.clone(), test.len(), e));
        }
        models.insert(area, m);
    }
    let set = ModelSet::new(source, models);
    set.save(&f.out).map_err(|e| anyhow::anyhow!(e))?;
    let summary: Vec<_> = set
        .models
        .iter()
        .map(|(area, m)| {
            serde_json::json!({
                "area": area,
                "observations": m.fremen.count,
                "mean": m.fremen.mean(),
                "order": m.fremen.order,
                "validation_mse": m.selection.as_ref().map(|s| s.mse.clone()),
                "strongest": m.fremen.spectrum().iter().take(m.fremen.order.max(3)).map(|c| serde_json::json!({
                    "period_h": c.period / 3600.0, "amplitude": c.amplitude, "phase": c.phase,
                })).collect::<Vec<_>>(),
            })
        })
        .collect();
    if f.json {
        let held: Vec<_> = held_out
            .iter()
            .map(|(area, n, e)| {
                serde_json::json!({"area": area, "observations": n, "fremen": e.fremen,
                    "static_mean": e.static_mean, "histogram": e.histogram})
            })
            .collect();
        let v = serde_json::json!({"out": f.out, "models": summary, "held_out": held});
        say!("{}", serde_json::to_string_pretty(&v)?)?;
    } else {
        for (area, m) in &set.models {
            let periods: Vec<String> = m
                .fremen
                .spectrum()
                .iter()
                .take(m.fremen.order)
                .map(|c| format!("{:.1} h", c.period / 3600.0))
                .collect();
            let how = if m.selection.is_some() { "auto" } else { "given" };
            say!(
                "{area:<20} {:>7} obs  p0 {:.4}  order {} ({how})  periods [{}]",
                m.fremen.count,
                m.fremen.mean(),
                m.fremen.order,
                periods.join(", ")
            )?;
        }
        if !held_out.is_empty() {
            say!("held out: the last {} days of every area", f.hold_out_days.unwrap_or_default())?;
            say!(
                "{:<20} {:>8} {:>16} {:>16} {:>16}",
                "area",
                "obs",
                "FreMEn mse/auc",
                "mean mse/auc",
                "hist. mse/auc"
            )?;
            let fmt = |s: stam::temporal::Scores| {
                format!("{:.4}/{}", s.mse, s.auc.map_or("  –  ".into(), |a| format!("{a:.3}")))
            };
            for (area, n, e) in &held_out {
                say!(
                    "{area:<20} {n:>8} {:>16} {:>16} {:>16}",
                    fmt(e.fremen),
                    fmt(e.static_mean),
                    fmt(e.histogram)
                )?;
            }
        }
        say!("wrote {}", f.out.display())?;
    }
    Ok(ExitCode::SUCCESS)
}

fn load(path: &Path) -> Result<ModelSet> {
    ModelSet::load(path).map_err(bad_at)
}

/// Most times `predict` evaluates in one series.
const MAX_SERIES: usize = 10_000_000;
use stam::timeline::MAX_TIME;

pub fn run(cmd: TemporalCommand) -> Result<ExitCode> {
    match cmd {
        TemporalCommand::Fit { obs, fit } => {
            let series = read_observations(&obs).map_err(bad_at)?;
            fit_all(series, &fit, obs.display().to_string())
        }
        TemporalCommand::Rooms { locations, names, minutes_per_sample, fit } => {
            if !(minutes_per_sample.is_finite() && minutes_per_sample > 0.0) {
                return Err(bad(format!(
                    "--minutes-per-sample must be a positive number, got {minutes_per_sample}"
                )));
            }
            let series = read_locations(&locations, &names, minutes_per_sample * 60.0).map_err(bad_at)?;
            fit_all(series, &fit, format!("{} ({})", locations.display(), names.display()))
        }
        TemporalCommand::Eval { model, times, states, area, json } => {
            if times.len() != states.len() {
                return Err(bad(format!(
                    "--times and --states come in pairs: got {} and {}",
                    times.len(),
                    states.len()
                )));
            }
            let set = load(&model)?;
            let (name, m) = set.get(area.as_deref()).map_err(|e| bad(format!("{}: {e}", model.display())))?;
            let mut sets = Vec::new();
            for (tf, sf) in times.iter().zip(&states) {
                let t = read_column(tf, "time").map_err(bad_at)?;
                let s = read_column(sf, "state").map_err(bad_at)?;
                if t.len() != s.len() {
                    return Err(bad(format!(
                        "{} has {} times but {} has {} states",
                        tf.display(),
                        t.len(),
                        sf.display(),
                        s.len()
                    )));
                }
                sets.push(HeldOut { name: tf.display().to_string(), times: t, states: s });
            }
            let e = evaluate(m, &sets);
            if json {
                let mut v = serde_json::to_value(&e)?;
                v["area"] = serde_json::json!(name);
                say!("{}", serde_json::to_string_pretty(&v)?)?;
            } else {
                let auc = |a: Option<f64>| a.map_or("   –  ".into(), |a| format!("{a:.4}"));
                say!("area '{name}', {} held-out set(s); means over the sets:", sets.len())?;
                say!("{:<26} {:>9} {:>9} {:>7}", "model", "mse", "rmse", "auc")?;
                for (label, s) in [
                    (format!("FreMEn, order {}", e.order), e.fremen),
                    ("static mean".into(), e.static_mean),
                    ("24-bin daily histogram".into(), e.histogram),
                ] {
                    say!("{label:<26} {:>9.5} {:>9.5} {:>7}", s.mse, s.rmse, auc(s.auc))?;
                }
                say!("FreMEn by order:")?;
                for o in &e.orders {
                    say!("  m = {}   mse {:.5}   auc {}", o.order, o.mse, auc(o.auc))?;
                }
                say!(
                    "best order on these sets: {} (optimistic: chosen on the test data itself)",
                    e.optimistic_order
                )?;
                let p: Vec<String> = e.strongest_periods_h.iter().map(|h| format!("{h:.1} h")).collect();
                say!("strongest periods: {}", p.join(", "))?;
            }
            Ok(ExitCode::SUCCESS)
        }
        TemporalCommand::Predict { model, at, from, to, step, area, json } => {
            let set = load(&model)?;
            let times: Vec<f64> = match (at, from, to, step) {
                (Some(t), ..) if t.is_finite() && t.abs() <= MAX_TIME => vec![t],
                (Some(t), ..) => return Err(bad(format!("--at must be within ±1e12 s, got {t}"))),
                (None, Some(a), Some(b), Some(s)) => {
                    let sane = |t: f64| t.is_finite() && t.abs() <= MAX_TIME;
                    if !(sane(a) && sane(b) && s.is_finite() && s > 0.0 && b >= a) {
                        return Err(bad(format!(
                            "--from {a} --to {b} --step {s}: need times within ±1e12 s, --to ≥ --from and a positive step"
                        )));
                    }
                    // Counted in f64 first: a tiny step makes the count overflow an integer.
                    let n = ((b - a) / s).floor() + 1.0;
                    if !n.is_finite() || n > MAX_SERIES as f64 {
                        return Err(bad(format!(
                            "--from {a} --to {b} --step {s} makes {n:e} times; at most {MAX_SERIES} (a larger --step)"
                        )));
                    }
                    (0..n as usize).map(|i| a + i as f64 * s).collect()
                }
                _ => return Err(bad("give --at T, or --from T0 --to T1 --step S (finite numbers)")),
            };
            let areas: Vec<(&str, &TemporalModel)> = match &area {
                Some(_) => {
                    vec![set.get(area.as_deref()).map_err(|e| bad(format!("{}: {e}", model.display())))?]
                }
                None => set.models.iter().map(|(k, m)| (k.as_str(), m)).collect(),
            };
            let predictors: Vec<_> = areas.iter().map(|(_, m)| m.fremen.predictor(m.fremen.order)).collect();
            if json {
                let rows: Vec<_> = times
                    .iter()
                    .map(|&t| {
                        let p: serde_json::Map<String, serde_json::Value> = areas
                            .iter()
                            .zip(&predictors)
                            .map(|((a, _), p)| (a.to_string(), p.at(t).into()))
                            .collect();
                        serde_json::json!({"t": t, "p": p})
                    })
                    .collect();
                say!("{}", serde_json::to_string_pretty(&rows)?)?;
            } else {
                let head: Vec<String> = areas.iter().map(|(a, _)| format!("{a:>12}")).collect();
                say!("{:>14} {}", "t", head.join(" "))?;
                for &t in &times {
                    let row: Vec<String> = predictors.iter().map(|p| format!("{:>12.4}", p.at(t))).collect();
                    say!("{t:>14.1} {}", row.join(" "))?;
                }
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}
