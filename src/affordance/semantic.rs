//! Semantic labels: how well each kind of place affords the task.

use super::{Affordance, AffordanceError, Context, Evaluator, check};
use crate::geom::Point2;
use crate::space::{AreaId, Space};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// θ = (label → likelihood, default, unlabelled, keep-out labels). A keep-out label scores 0
/// (use it with a crop threshold to forbid the area, like a nav2 keepout mask).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SemanticLabels {
    /// Likelihood per label, each in [0, 1].
    #[serde(default)]
    pub likelihood: BTreeMap<String, f32>,
    /// Likelihood of a label not in the table.
    #[serde(default = "half")]
    pub default: f32,
    /// Likelihood of an area with no label.
    #[serde(default = "half")]
    pub unlabelled: f32,
    /// Labels that must not be entered: likelihood 0.
    #[serde(default)]
    pub keepout: Vec<String>,
}

fn half() -> f32 {
    0.5
}

impl SemanticLabels {
    /// Checks that every likelihood is in [0, 1].
    pub fn validate(&self) -> Result<(), AffordanceError> {
        let unit = |v: f64| (0.0..=1.0).contains(&v);
        for (l, &v) in &self.likelihood {
            check(&format!("semantic.likelihood[{l}]"), v as f64, unit, "in [0, 1]")?;
        }
        check("semantic.default", self.default as f64, unit, "in [0, 1]")?;
        check("semantic.unlabelled", self.unlabelled as f64, unit, "in [0, 1]")
    }
    fn score(&self, label: Option<&str>) -> f32 {
        match label {
            None => self.unlabelled,
            Some(l) if self.keepout.iter().any(|k| k == l) => 0.0,
            Some(l) => self.likelihood.get(l).copied().unwrap_or(self.default),
        }
    }
}

struct Eval<'a> {
    s: &'a SemanticLabels,
    space: &'a dyn Space,
}

impl Evaluator for Eval<'_> {
    fn value(&self, a: AreaId, _at: Point2) -> f32 {
        self.s.score(self.space.label(a))
    }
    /// Labels are part of E, not of s_E(t): the map never changes.
    fn inputs(&self) -> Option<Vec<f64>> {
        Some(Vec::new())
    }
}

impl Affordance for SemanticLabels {
    fn prepare<'a>(&'a self, ctx: &Context<'a>) -> Result<Box<dyn Evaluator + 'a>, AffordanceError> {
        self.validate()?;
        Ok(Box::new(Eval { s: self, space: ctx.space }))
    }
}

#[cfg(test)]
mod tests {
    use super::super::testutil::*;
    use super::super::{Context, evaluate};
    use super::*;

    #[test]
    fn labels_map_to_likelihoods() {
        let mut g = open_grid();
        let sq = |x0: f64| {
            vec![
                Point2::new(x0, -5.0),
                Point2::new(x0 + 2.0, -5.0),
                Point2::new(x0 + 2.0, 5.0),
                Point2::new(x0, 5.0),
            ]
        };
        g.label_polygon(&sq(-5.0), "kitchen").unwrap();
        g.label_polygon(&sq(-3.0), "stairs").unwrap();
        g.label_polygon(&sq(-1.0), "hall").unwrap();
        let (s, t) = alice();
        let sem = SemanticLabels {
            likelihood: [("kitchen".to_string(), 0.9)].into(),
            default: 0.4,
            unlabelled: 0.2,
            keepout: vec!["stairs".into()],
        };
        let m = evaluate(&sem, &Context { space: &g, state: &s, task: &t }).unwrap();
        let at = |x: f64| m[g.locate(Point2::new(x, 0.0)).unwrap_or(0)];
        assert_eq!((at(-4.0), at(-2.0), at(0.0), at(3.0)), (0.9, 0.0, 0.4, 0.2));
        let bad = SemanticLabels { default: 1.5, ..Default::default() };
        assert!(bad.validate().is_err());
    }
}
