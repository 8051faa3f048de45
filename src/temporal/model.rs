//! A fitted temporal model of one area, its order, and the model file.

use super::{DailyHistogram, Fremen, PeriodGrid, TemporalError};
use crate::formats::FormatError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// The share of the training observations (the latest ones) held out to choose the order.
pub const VALIDATION_TAIL: f64 = 0.2;
/// The largest order the automatic choice tries.
pub const MAX_AUTO_ORDER: usize = 5;

/// How many periodic components a model predicts with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Order {
    /// This many.
    Fixed(usize),
    /// The m in 0..=5 with the smallest squared error on the validation tail: FreMEn is fitted
    /// on the first 80 % of the observations (in time) and scored on the last 20 %; the model
    /// kept is then fitted on all of them with that m. No test data is looked at.
    Auto,
}

/// The record of an automatic order choice.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrderSelection {
    /// The first held-out time: observations from it on were the validation tail.
    pub split_time: f64,
    /// Observations in the tail.
    pub validation: usize,
    /// Squared error on the tail for m = 0, 1, ….
    pub mse: Vec<f64>,
    /// The m chosen.
    pub chosen: usize,
}

/// FreMEn and its two baselines (the static mean p0, the daily histogram), fitted on the same
/// observations of one area.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TemporalModel {
    /// The FreMEn model; its `order` is the one used.
    pub fremen: Fremen,
    /// The 24-bin daily histogram.
    pub histogram: DailyHistogram,
    /// Time of the first and last observation, seconds.
    pub span: (f64, f64),
    /// How the order was chosen, when it was chosen automatically.
    #[serde(default)]
    pub selection: Option<OrderSelection>,
}

impl TemporalModel {
    /// Fits the models to `obs` (times increasing, states in [0, 1]).
    pub fn fit(grid: PeriodGrid, order: Order, obs: &[(f64, f64)]) -> Result<Self, TemporalError> {
        if obs.is_empty() {
            return Err(TemporalError::Parameter("no observation to fit".into()));
        }
        if let Some(w) = obs.windows(2).position(|w| w[1].0 <= w[0].0) {
            return Err(TemporalError::Parameter(format!(
                "observation times must increase: {} after {}",
                obs[w + 1].0,
                obs[w].0
            )));
        }
        let histogram = DailyHistogram::fit(24, grid.epoch, obs)?;
        let span = (obs[0].0, obs[obs.len() - 1].0);
        let (fremen, selection) = match order {
            Order::Fixed(m) => (Fremen::fit(grid, m, obs)?, None),
            Order::Auto => {
                let head = ((obs.len() as f64 * (1.0 - VALIDATION_TAIL)).ceil() as usize).clamp(1, obs.len());
                let (train, tail) = obs.split_at(head);
                let mut f = Fremen::fit(grid, 0, train)?;
                let errors = tail_errors(&f, tail);
                let chosen = if tail.is_empty() {
                    0
                } else {
                    (0..errors.len()).fold(0, |best, m| if errors[m] < errors[best] { m } else { best })
                };
                // The sums are incremental: adding the tail gives the model of all observations.
                f.add(tail)?;
                f.order = chosen;
                let split_time = tail.first().map_or(span.1, |o| o.0);
                (f, Some(OrderSelection { split_time, validation: tail.len(), mse: errors, chosen }))
            }
        };
        Ok(Self { fremen, histogram, span, selection })
    }

    /// Checks a model read from a file: FreMEn's sums, an order within its periods, a 24-bin
    /// histogram of means in [0, 1], a span of finite times in order, and an order choice whose
    /// record agrees with the order used.
    pub fn validate(&self) -> Result<(), TemporalError> {
        let bad = |m: String| Err(TemporalError::Parameter(m));
        self.fremen.validate()?;
        if self.fremen.order > self.fremen.grid.periods {
            return bad(format!(
                "order {} is more than the model's {} periods",
                self.fremen.order, self.fremen.grid.periods
            ));
        }
        let h = &self.histogram;
        if h.values.len() != 24 || !h.values.iter().all(|v| (0.0..=1.0).contains(v)) {
            return bad(format!(
                "the daily histogram needs 24 means in [0, 1], got {} ({})",
                h.values.len(),
                if h.values.iter().all(|v| (0.0..=1.0).contains(v)) {
                    "in range"
                } else {
                    "some outside [0, 1] or NaN"
                }
            ));
        }
        if !(h.epoch.is_finite() && h.epoch.abs() <= super::MAX_TIME) {
            return bad(format!("the histogram's epoch must be within ±1e12 s, got {}", h.epoch));
        }
        let (a, b) = self.span;
        if !(a.is_finite() && b.is_finite() && a <= b) {
            return bad(format!(
                "the span must be two finite times, the first not after the second, got ({a}, {b})"
            ));
        }
        if let Some(sel) = &self.selection {
            let ok = sel.chosen <= MAX_AUTO_ORDER
                && sel.chosen < sel.mse.len()
                && sel.mse.len() <= MAX_AUTO_ORDER + 1
                && sel.mse.iter().all(|e| e.is_finite() && *e >= 0.0)
                && sel.chosen == self.fremen.order
                && sel.split_time.is_finite();
            if !ok {
                return bad(format!(
                    "the order choice must pick the model's order ({}) among its ≤ {} finite errors, got chosen {} of {}",
                    self.fremen.order,
                    MAX_AUTO_ORDER + 1,
                    sel.chosen,
                    sel.mse.len()
                ));
            }
        }
        Ok(())
    }

    /// p(t) by FreMEn at its order.
    pub fn predict(&self, t: f64) -> f64 {
        self.fremen.predict(t)
    }
}

/// Squared error on `tail` of FreMEn at every order m = 0..=MAX_AUTO_ORDER: the components are
/// evaluated once per time and summed order by order.
fn tail_errors(f: &Fremen, tail: &[(f64, f64)]) -> Vec<f64> {
    let p = f.predictor(MAX_AUTO_ORDER);
    let mut sq = [0.0; MAX_AUTO_ORDER + 1];
    for &(t, s) in tail {
        let mut acc = p.mean;
        let e = acc.clamp(super::P_MIN, super::P_MAX) - s;
        sq[0] += e * e;
        for (m, c) in p.components.iter().enumerate() {
            acc += c.term(p.reduce(t));
            let e = acc.clamp(super::P_MIN, super::P_MAX) - s;
            sq[m + 1] += e * e;
        }
    }
    // Fewer components than orders (a short grid): the higher orders repeat the last.
    for m in p.components.len() + 1..sq.len() {
        sq[m] = sq[p.components.len()];
    }
    sq.iter().map(|e| e / tail.len().max(1) as f64).collect()
}

/// A map whose keys appear once each (serde's own keeps the last of a repeated key).
fn unique_keys<'de, D, V>(d: D) -> Result<BTreeMap<String, V>, D::Error>
where
    D: serde::Deserializer<'de>,
    V: Deserialize<'de>,
{
    struct Unique<V>(std::marker::PhantomData<V>);
    impl<'de, V: Deserialize<'de>> serde::de::Visitor<'de> for Unique<V> {
        type Value = BTreeMap<String, V>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a map of area names to models")
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
            let mut out = BTreeMap::new();
            while let Some((k, v)) = map.next_entry::<String, V>()? {
                if out.contains_key(&k) {
                    return Err(serde::de::Error::custom(format!("the area '{k}' has two models")));
                }
                out.insert(k, v);
            }
            Ok(out)
        }
    }
    d.deserialize_map(Unique(std::marker::PhantomData))
}

/// Version of the model file written by [`ModelSet::save`].
pub const MODELS_VERSION: u32 = 1;

/// Temporal models by area name: the file `stam temporal fit` writes (RON).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ModelSet {
    /// The file format's version.
    pub version: u32,
    /// Where the observations came from, in words.
    #[serde(default)]
    pub source: String,
    /// The model of each area (a room, a place, a label, a door); a file naming an area twice
    /// is refused.
    #[serde(deserialize_with = "unique_keys")]
    pub models: BTreeMap<String, TemporalModel>,
}

impl ModelSet {
    /// A set of models, at the current version.
    pub fn new(source: impl Into<String>, models: BTreeMap<String, TemporalModel>) -> Self {
        Self { version: MODELS_VERSION, source: source.into(), models }
    }

    /// Reads a model file.
    pub fn load(path: &Path) -> Result<Self, FormatError> {
        let file = path.display().to_string();
        let text = crate::formats::read_text(path, "a temporal model file (RON)")?;
        Self::parse(&text, &file)
    }

    /// Parses model RON text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self, FormatError> {
        let set: ModelSet = ron::from_str(text).map_err(|e| FormatError {
            file: file.into(),
            line: e.position.line,
            column: e.position.col,
            message: e.code.to_string(),
        })?;
        if set.version > MODELS_VERSION {
            return Err(FormatError::new(
                file,
                format!(
                    "model file version {} is not supported (this build reads {MODELS_VERSION})",
                    set.version
                ),
            ));
        }
        let at = |needle: &str, message: String| {
            let (line, column) = text
                .lines()
                .enumerate()
                .find_map(|(i, l)| l.find(needle).map(|c| (i + 1, l[..c].chars().count() + 1)))
                .unwrap_or((0, 0));
            FormatError { file: file.into(), line, column, message }
        };
        if set.models.is_empty() {
            return Err(at("models", "the file holds no model".into()));
        }
        for (name, m) in &set.models {
            m.validate().map_err(|e| at(&format!("\"{name}\""), format!("model '{name}': {e}")))?;
        }
        Ok(set)
    }

    /// Writes the file atomically.
    pub fn save(&self, path: &Path) -> Result<(), FormatError> {
        let file = path.display().to_string();
        let text = ron::ser::to_string_pretty(self, ron::ser::PrettyConfig::default().depth_limit(3))
            .map_err(|e| FormatError::new(&file, e.to_string()))?;
        crate::formats::write_atomically(path, text.as_bytes())
            .map_err(|e| FormatError::new(&file, format!("cannot write: {e}")))
    }

    /// The model of `area`; with `None`, the only model of a one-model set.
    pub fn get(&self, area: Option<&str>) -> Result<(&str, &TemporalModel), String> {
        match area {
            Some(a) => self
                .models
                .get_key_value(a)
                .map(|(k, m)| (k.as_str(), m))
                .ok_or_else(|| format!("no model of '{a}' (the file has: {})", self.names())),
            None if self.models.len() == 1 => {
                self.models.iter().next().map(|(k, m)| (k.as_str(), m)).ok_or_else(String::new)
            }
            None => Err(format!(
                "the file holds {} models; name one with --area ({})",
                self.models.len(),
                self.names()
            )),
        }
    }

    fn names(&self) -> String {
        self.models.keys().cloned().collect::<Vec<_>>().join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    fn daily(days: usize) -> Vec<(f64, f64)> {
        (0..days * 1440)
            .map(|i| {
                let t = i as f64 * 60.0;
                (t, 0.4 + 0.3 * (TAU * t / 86_400.0).cos() + 0.1 * (TAU * t / 43_200.0 - 0.5).cos())
            })
            .collect()
    }

    #[test]
    fn auto_order_picks_the_components_that_help_on_the_tail() {
        let m = TemporalModel::fit(PeriodGrid::default(), Order::Auto, &daily(10)).unwrap();
        let s = m.selection.as_ref().unwrap();
        // Two real components: m = 2 explains the tail (the first 8 days hold whole days, so the
        // daily and half-daily terms are estimated exactly); m = 1 leaves the half-daily one.
        assert_eq!(s.chosen, 2, "{s:?}");
        assert!(s.mse[2] < 1e-8 && s.mse[1] > 1e-3 && s.mse[0] > s.mse[1], "{s:?}");
        assert_eq!(m.fremen.order, 2);
        assert_eq!(m.fremen.count, 10 * 1440);
        // The kept model is the model of all observations.
        let all = Fremen::fit(PeriodGrid::default(), 2, &daily(10)).unwrap();
        assert!((all.predict(1e5) - m.predict(1e5)).abs() < 1e-12);
    }

    #[test]
    fn model_files_round_trip_and_refuse_bad_sums() {
        let m = TemporalModel::fit(PeriodGrid::default(), Order::Fixed(3), &daily(2)).unwrap();
        let set = ModelSet::new("test", [("kitchen".to_string(), m)].into());
        let dir = std::env::temp_dir().join(format!("stam-models-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("m.ron");
        set.save(&path).unwrap();
        let back = ModelSet::load(&path).unwrap();
        assert_eq!(back.models.len(), 1);
        let (name, k) = back.get(None).unwrap();
        assert_eq!(name, "kitchen");
        assert!((k.predict(5000.0) - set.models["kitchen"].predict(5000.0)).abs() < 1e-12);
        assert!(back.get(Some("hall")).is_err());
        let text = std::fs::read_to_string(&path).unwrap();
        let e = ModelSet::parse(&text.replacen("periods: 84", "periods: 83", 1), "m.ron").unwrap_err();
        assert!(e.message.contains("83 periods"), "{e}");
        let e = ModelSet::parse(&text.replacen("version: 1", "version: 7", 1), "m.ron").unwrap_err();
        assert!(e.message.contains("version 7"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Model files that load but mean nothing are refused, each with what was expected.
    #[test]
    fn model_files_that_mean_nothing_are_refused() {
        let good =
            TemporalModel::fit(PeriodGrid { periods: 8, ..Default::default() }, Order::Auto, &daily(3))
                .unwrap();
        assert!(good.validate().is_ok());
        type Breakage = Box<dyn Fn(&mut TemporalModel)>;
        let broken: Vec<(&str, Breakage)> = vec![
            (
                "24 means",
                Box::new(|m| {
                    m.histogram.values.pop();
                }),
            ),
            ("24 means", Box::new(|m| m.histogram.values[3] = f64::NAN)),
            ("24 means", Box::new(|m| m.histogram.values[3] = 1e308)),
            ("24 means", Box::new(|m| m.histogram.values.clear())),
            ("span", Box::new(|m| m.span = (m.span.1 + 1.0, m.span.0))),
            ("span", Box::new(|m| m.span.0 = f64::NAN)),
            (
                "order choice",
                Box::new(|m| {
                    if let Some(s) = m.selection.as_mut() {
                        s.chosen = 99
                    }
                }),
            ),
            ("more than the model's 8 periods", Box::new(|m| m.fremen.order = 100)),
            ("longest period", Box::new(|m| m.fremen.grid.period_max = 1e-300)),
        ];
        for (want, f) in broken {
            let mut m = good.clone();
            f(&mut m);
            let e = m.validate().unwrap_err();
            assert!(e.to_string().contains(want), "{want}: {e}");
        }
        // Two models of one area, or none at all, in a file.
        let set =
            ModelSet::new("t", [("kitchen".to_string(), good.clone()), ("hall".to_string(), good)].into());
        let text = ron::ser::to_string_pretty(&set, ron::ser::PrettyConfig::default()).unwrap();
        let e = ModelSet::parse(&text.replace("\"hall\"", "\"kitchen\""), "m.ron").unwrap_err();
        assert!(e.message.contains("two models") && e.line > 0, "{e}");
        let e = ModelSet::parse("(version: 1, models: {})", "m.ron").unwrap_err();
        assert!(e.message.contains("no model"), "{e}");
    }
}
