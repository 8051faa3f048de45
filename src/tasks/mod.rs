//! The set of tasks {τ(t)} and the affordances each is made of.
//!
//! Definition 1 of the paper: an STA takes the world state s_E(t) and *a set of tasks*
//! {τ(t)}, and outputs one A_E that scores how well each area affords the whole set. It is a
//! composition of functions f^{τ_i}_{E,θ(i)}, each with its own task τ_i and signature θ(i),
//! combined by φ:
//!
//! ```text
//! A_E = φ( f^{τ_0}_{E,θ(0)}(s_E(t)), …, f^{τ_{a−1}}_{E,θ(a−1)}(s_E(t)) )
//! ```
//!
//! A [`TaskLayers`] says which functions each task brings, and [`TaskLayers::config_for`]
//! turns the tasks active at t into one [`Config`]: every layer bound to its own task
//! ([`Layer::task`]), so that "follow alice while avoiding bob" is one map, one β and one
//! path. The goal β is chosen for the **primary** task (β faces its target; see
//! [`crate::state::Task::primary`]); the other tasks shape A_E and crop it.
//!
//! Where a task's layers come from, in order:
//! 1. its own layers ([`TaskLayers::own`]);
//! 2. for the primary task, the shared layers of the one-task form ([`TaskLayers::base`]'s
//!    layers: a world's `layers`);
//! 3. the defaults of its kind ([`default_layers`]), designed from the literature:
//!    - **Follow**: 1.2–2.0 m from the target (the preferred following distances of
//!      human–robot following studies), behind it (along its motion), out of other people's
//!      personal space (a constraint), with the target in sight;
//!    - **Approach**: 0.8–1.2 m from the target (the outer half of Hall's personal zone, where
//!      people let a robot stop to interact), in front of it (within ±0.6 rad of its heading,
//!      as people prefer a frontal approach), with the target in sight, out of other people's
//!      personal space; β faces the target;
//!    - **Avoid**: never within 1.2 m of the target (the edge of Hall's personal zone; cropped),
//!      better the farther up to 2.7 m (into the social zone), and out of its way (3 s of its
//!      walk ahead), as a constraint ([`KeepAway`]).
//!
//! With one task and a shared layer list, [`TaskLayers::config_for`] gives that list as it is:
//! a one-task world keeps its results to the bit.

mod defaults;

pub use defaults::{default_layers, following_config, following_library};

use crate::error::Error;
use crate::library::Signature;
use crate::pipeline::{Config, Layer};
use crate::state::{Task, primary_of};

/// One affordance a task is made of: a signature θ(i) with its φ weight and optional crop.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskLayer {
    /// Name (the signature's, in a world's library).
    pub name: String,
    /// The signature θ(i).
    pub signature: Signature,
    /// Its weight in a weighted φ (ignored by the others).
    pub weight: f64,
    /// A constraint: crop where the layer is below this.
    pub crop_below: Option<f32>,
}

impl TaskLayer {
    /// A scoring layer of weight 1.
    pub fn new(name: impl Into<String>, signature: Signature) -> Self {
        Self { name: name.into(), signature, weight: 1.0, crop_below: None }
    }
    /// The same layer with weight `w`.
    pub fn weight(mut self, w: f64) -> Self {
        self.weight = w;
        self
    }
    /// The same layer as a constraint.
    pub fn crop_below(mut self, threshold: f32) -> Self {
        self.crop_below = Some(threshold);
        self
    }
    /// The pipeline's layer, unbound (its weight goes into φ).
    pub fn layer(&self) -> Layer {
        let mut layer = Layer::new(self.name.clone(), self.signature.clone());
        layer.crop_below = self.crop_below;
        layer
    }
}

/// Which affordances each task of a set brings, and how they compose (φ, λ, selection).
#[derive(Clone)]
pub struct TaskLayers {
    /// The one-task form: its layers are the primary task's when it has none of its own (a
    /// world's `layers`; may be empty), and its φ, λ, selection and gain weight serve every
    /// set. A weighted φ's weights are those of these layers; the other layers bring their own.
    pub base: Config,
    /// Layers of particular tasks (matched by kind and target).
    pub own: Vec<(Task, Vec<TaskLayer>)>,
}

impl TaskLayers {
    /// Tasks made of their own layers or their kind's defaults, composed by `base`'s φ, λ and
    /// selection (its layers, if any, for the primary task).
    pub fn new(base: Config) -> Self {
        Self { base, own: Vec::new() }
    }

    /// Gives `task` its own layers.
    pub fn with_own(mut self, task: Task, layers: Vec<TaskLayer>) -> Self {
        self.own.push((task, layers));
        self
    }

    /// The layers `task` brings, with their weights; `primary` says whether β is for it.
    fn layers_of(&self, task: &Task, primary: bool) -> Vec<(Layer, f64)> {
        if let Some((_, own)) = self.own.iter().find(|(t, _)| t.same(task)) {
            return own.iter().map(|l| (l.layer(), l.weight)).collect();
        }
        if primary && !self.base.layers.is_empty() {
            return self
                .base
                .layers
                .iter()
                .enumerate()
                .map(|(i, l)| (l.clone(), self.base.phi.weight(i).unwrap_or(1.0)))
                .collect();
        }
        default_layers(task.kind).iter().map(|l| (l.layer(), l.weight)).collect()
    }

    /// Where the layers of `task` come from, in words ("its own", "the world's layers",
    /// "the defaults of Follow"), for reports.
    pub fn source(&self, task: &Task, primary: bool) -> String {
        if self.own.iter().any(|(t, _)| t.same(task)) {
            "its own layers".into()
        } else if primary && !self.base.layers.is_empty() {
            "the shared layers".into()
        } else {
            format!("the defaults of {:?}", task.kind)
        }
    }

    /// Checks that no task has an empty layer list and that each own list composes.
    pub fn validate(&self) -> Result<(), Error> {
        for (t, own) in &self.own {
            if own.is_empty() {
                return Err(Error::Parameter(format!("task '{}' has no layers", t.id())));
            }
            for l in own {
                if !(l.weight.is_finite() && l.weight >= 0.0) {
                    return Err(Error::Parameter(format!(
                        "task '{}': layer '{}' has weight {}, expected finite and ≥ 0",
                        t.id(),
                        l.name,
                        l.weight
                    )));
                }
            }
        }
        self.base.validate()
    }

    /// The configuration for the set `tasks` (τ(t)): the primary task's layers first, then
    /// each other task's, every layer bound to its task; with several tasks, a layer is named
    /// `<task id>/<layer>`. With no task, the base configuration.
    pub fn config_for(&self, tasks: &[Task]) -> Result<Config, Error> {
        let Some(primary) = primary_of(tasks) else {
            return Ok(self.base.clone());
        };
        // One task of the one-task form: the base as it is.
        if tasks.len() == 1 && !self.base.layers.is_empty() && !self.own.iter().any(|(t, _)| t.same(primary))
        {
            return Ok(self.base.clone());
        }
        let order = std::iter::once(primary).chain(tasks.iter().filter(|t| !std::ptr::eq(*t, primary)));
        let (mut layers, mut weights) = (Vec::new(), Vec::new());
        for task in order {
            for (mut l, w) in self.layers_of(task, std::ptr::eq(task, primary)) {
                if tasks.len() > 1 {
                    l.name = format!("{}/{}", task.id(), l.name);
                }
                layers.push(l.for_task(task.clone()));
                weights.push(w);
            }
        }
        let config = Config { layers, phi: self.base.phi.reweighted(weights), ..self.base.clone() };
        config.validate()?;
        Ok(config)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::affordance::DistanceBand;
    use crate::compose::Phi;
    use crate::state::TaskKind;

    fn base() -> Config {
        let mut c = Config::new(Vec::new());
        c.phi = Phi::WeightedGeometricMean(Vec::new());
        c
    }

    #[test]
    fn a_set_binds_each_layer_to_its_task_primary_first() {
        let follow = Task::new(TaskKind::Follow, "alice");
        let avoid = Task::new(TaskKind::Avoid, "bob").primary();
        let c = TaskLayers::new(base()).config_for(&[follow.clone(), avoid.clone()]).unwrap();
        let names: Vec<&str> = c.layers.iter().map(|l| l.name.as_str()).collect();
        assert_eq!(names[0], "avoid-bob/keep-away");
        assert_eq!(
            &names[1..],
            [
                "follow-alice/follow-behind",
                "follow-alice/follow-distance",
                "follow-alice/personal-space",
                "follow-alice/target-visible"
            ]
        );
        assert!(c.layers[0].task.as_ref().is_some_and(|t| t.same(&avoid)));
        assert!(c.layers[1..].iter().all(|l| l.task.as_ref().is_some_and(|t| t.same(&follow))));
        assert_eq!(c.phi, Phi::WeightedGeometricMean(vec![1.0, 0.5, 1.0, 1.0, 1.0]));
    }

    #[test]
    fn the_one_task_form_is_kept_as_it_is() {
        let base = following_config();
        let tl = TaskLayers::new(base.clone());
        let follow = Task::new(TaskKind::Follow, "alice");
        let c = tl.config_for(std::slice::from_ref(&follow)).unwrap();
        assert_eq!(c.phi, base.phi);
        assert!(c.layers.iter().zip(&base.layers).all(|(a, b)| a.name == b.name && a.task.is_none()));
        // A second task brings its defaults; the shared layers stay the primary task's.
        let c = tl.config_for(&[follow, Task::new(TaskKind::Avoid, "bob")]).unwrap();
        assert_eq!(c.layers.len(), base.layers.len() + 1);
        assert_eq!(c.layers.last().map(|l| l.name.as_str()), Some("avoid-bob/keep-away"));
    }

    #[test]
    fn own_layers_replace_the_defaults_and_empty_ones_are_refused() {
        let t = Task::new(TaskKind::Approach, "patient");
        let own = vec![TaskLayer::new(
            "near",
            Signature::DistanceBand(DistanceBand { min: 1.0, max: 2.0, soft: 0.0 }),
        )];
        let tl = TaskLayers::new(base()).with_own(t.clone(), own);
        let c = tl.config_for(std::slice::from_ref(&t)).unwrap();
        assert_eq!(c.layers.len(), 1);
        assert_eq!(tl.source(&t, true), "its own layers");
        let e = TaskLayers::new(base()).with_own(t.clone(), Vec::new()).validate().unwrap_err();
        assert!(e.to_string().contains("has no layers"), "{e}");
    }
}
