//! `stam learn fit` and `stam learn query`: signatures learned from demonstrations.

use crate::bad;
use anyhow::Result;
use clap::Subcommand;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Subcommand)]
pub enum LearnCommand {
    /// Fits mixtures of 1..=k-max components and keeps the one of lowest BIC.
    Fit {
        /// The CSV file (a header row, then numbers).
        data: PathBuf,
        /// Columns to fit, comma-separated (default: all). Not with --frame.
        #[arg(long, value_delimiter = ',')]
        columns: Option<Vec<String>>,
        /// Learn a pose signature from demonstration columns (target_x, …, follower_heading):
        /// `target` (the follower in the target's frame), `polar` (the same in range and
        /// bearing) or `absolute` (the paper's six raw values).
        #[arg(long, value_parser = parse_frame)]
        frame: Option<stam::learn::Frame>,
        /// Context features the signature conditions on, comma-separated (speed, clearance,
        /// width, trail_2s, trail_4s, trail_6s, from_2s_x, from_2s_y, from_4s_x, from_4s_y):
        /// columns of the CSV as `stam simulate` writes them, fitted before the pose and given
        /// by the situation at query time. With --frame target or polar.
        #[arg(long)]
        features: Option<String>,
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
        "polar" => Ok(stam::learn::Frame::Polar),
        other => Err(format!("expected 'target', 'polar' or 'absolute', got '{other}'")),
    }
}

pub fn learn(command: LearnCommand) -> Result<ExitCode> {
    use stam::affordance::Learned;
    use stam::learn::{
        ContextFeature, FitOptions, demo_context_features, feature_names, read_csv, select_by_bic,
    };
    use stam::library::{Library, Signature};
    match command {
        LearnCommand::Fit {
            data,
            columns,
            frame,
            features,
            k_max,
            n_init,
            seed,
            tol,
            reg_covar,
            out,
            name,
            json,
        } => {
            let file = data.display().to_string();
            let context = match &features {
                Some(list) => {
                    ContextFeature::parse_list(list).map_err(|e| bad(format!("--features: {e}")))?
                }
                None => Vec::new(),
            };
            if !context.is_empty()
                && !matches!(frame, Some(stam::learn::Frame::Target | stam::learn::Frame::Polar))
            {
                return Err(bad("--features needs --frame target or --frame polar"));
            }
            let table = read_csv(&data).map_err(bad)?;
            let (x, names) = match (frame, columns) {
                (Some(_), Some(_)) => return Err(bad("--frame and --columns do not go together")),
                (Some(f), None) => {
                    let mut names: Vec<String> = context.iter().map(|c| c.name().to_string()).collect();
                    names.extend(feature_names(f));
                    (demo_context_features(&table, f, &context, &file).map_err(bad)?, names)
                }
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
                lib.insert(
                    name,
                    Signature::Learned(Learned { frame, columns: names, model: sel.model, context }),
                );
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
