//! One tick of a STAM: from s_E(t) and τ to a goal and a path.
//!
//! ```text
//! for each layer i:  A_E^i = f_i(E, s_E(t), τ_i)      (windowed where the support allows)
//! A_E  = φ(A_E^1 … A_E^a)
//! m    = λ(1 − cost) + (1 − λ)·A_E
//! crop = lethal cost, or any layer below its crop threshold
//! β    = select(B′ ⊂ areas of A_E ≥ threshold, reachable, not cropped)
//! path = A*(robot → β, maximising m, never entering crop)
//! ```
//!
//! Each layer is evaluated against its own task τ_i ([`Layer::task`]), or, unbound, against the
//! task the tick is for (the primary one: β is chosen for it). A set of tasks becomes one
//! configuration through [`crate::tasks`].
//!
//! The maps are kept in [`Maps`] (`maps.rs`; `positions.rs` finds an area in a list), which
//! recomputes only what a new state can change and only where A_E can be positive; [`Stam`]
//! starts them afresh at every call, the live loop ([`crate::live`]) keeps them from tick to
//! tick.

mod maps;
mod positions;

pub use maps::{Maps, UpdateStats};

use crate::affordance::Affordance;
use crate::compose::Phi;
use crate::error::Error;
use crate::gain::check_lambda;
use crate::geom::Pose2;
use crate::map::AreaMap;
use crate::plan::{AStar, Path, PlanRequest};
use crate::select::{Goal, NoGoal, SelectInput, SelectParams, Selector};
use crate::space::Space;
use crate::state::{Task, WorldState};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// One affordance of the STAM and what it constrains.
#[derive(Clone)]
pub struct Layer {
    /// Name, for reports and pictures.
    pub name: String,
    /// The STA function with its signature θ.
    pub affordance: Arc<dyn Affordance>,
    /// Areas where this layer is below the threshold are cropped out: never a goal, never on
    /// a path (a constraint affordance). `None`: the layer only scores.
    pub crop_below: Option<f32>,
    /// The task τ_i this layer is evaluated against (f^{τ_i}_{E,θ(i)}); `None`: the task the
    /// tick is for.
    pub task: Option<Task>,
}

impl Layer {
    /// A scoring layer.
    pub fn new(name: impl Into<String>, affordance: impl Affordance + 'static) -> Self {
        Self { name: name.into(), affordance: Arc::new(affordance), crop_below: None, task: None }
    }
    /// The same layer as a constraint, cropping where it is below `threshold`.
    pub fn crop_below(mut self, threshold: f32) -> Self {
        self.crop_below = Some(threshold);
        self
    }
    /// The same layer bound to `task`: evaluated against it whatever task the tick is for.
    pub fn for_task(mut self, task: Task) -> Self {
        self.task = Some(task);
        self
    }
    /// The task this layer is evaluated against when the tick is for `primary`.
    pub fn task_or<'a>(&'a self, primary: &'a Task) -> &'a Task {
        self.task.as_ref().unwrap_or(primary)
    }
}

/// Everything a tick needs besides E and s_E(t).
#[derive(Clone)]
pub struct Config {
    /// The affordances A_E^i.
    pub layers: Vec<Layer>,
    /// φ.
    pub phi: Phi,
    /// φ's value where no layer is known.
    pub unknown: f32,
    /// λ of the gain map, in [0, 1].
    pub lambda: f64,
    /// Goal selection.
    pub select: SelectParams,
    /// Weight w of lost gain in the planner (see [`crate::plan`]).
    pub gain_weight: f64,
}

impl Config {
    /// A configuration with the given layers, φ = product, λ = 0.3, threshold 0.5, top score,
    /// w = 2.
    pub fn new(layers: Vec<Layer>) -> Self {
        Self {
            layers,
            phi: Phi::Product,
            unknown: 0.0,
            lambda: 0.3,
            select: SelectParams::default(),
            gain_weight: 2.0,
        }
    }
    /// Checks φ, λ, the crop thresholds and the selection parameters.
    pub fn validate(&self) -> Result<(), Error> {
        self.phi.validate(self.layers.len())?;
        check_lambda(self.lambda)?;
        self.select.validate()?;
        for l in &self.layers {
            if let Some(c) = l.crop_below
                && !(0.0..=1.0).contains(&c)
            {
                return Err(Error::Parameter(format!(
                    "crop threshold of layer '{}' must be in [0, 1], got {c}",
                    l.name
                )));
            }
        }
        if !(self.gain_weight.is_finite() && self.gain_weight >= 0.0) {
            return Err(Error::Parameter(format!(
                "gain weight must be finite and ≥ 0, got {}",
                self.gain_weight
            )));
        }
        Ok(())
    }
}

/// The result of a tick.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// A_E^i over every area, by layer name.
    pub layers: Vec<(String, AreaMap)>,
    /// A_E.
    pub composed: AreaMap,
    /// The gain map m.
    pub gain: AreaMap,
    /// Cropped or lethal areas.
    pub blocked: Vec<bool>,
    /// β, or why there is none.
    pub goal: Result<Goal, NoGoal>,
    /// The path to β (none when there is no goal).
    pub path: Option<Path>,
    /// Time spent evaluating the layers and φ.
    pub affordance_time: Duration,
    /// Time spent in selection and planning.
    pub decision_time: Duration,
}

/// What [`Stam::decide`] found: A_E, m, the cropped areas and β.
#[derive(Debug, Clone)]
pub struct Decision {
    /// A_E.
    pub composed: AreaMap,
    /// The gain map m.
    pub gain: AreaMap,
    /// Cropped or lethal areas.
    pub blocked: Vec<bool>,
    /// β, or why there is none.
    pub goal: Result<Goal, NoGoal>,
    /// Time spent evaluating the layers and φ.
    pub affordance_time: Duration,
    /// Time spent in selection.
    pub select_time: Duration,
}

/// A STAM: the configuration plus its scratch space (maps, selection and planner).
pub struct Stam {
    config: Config,
    maps: Maps,
    selector: Selector,
    planner: AStar,
}

impl Stam {
    /// A STAM with a checked configuration.
    pub fn new(config: Config) -> Result<Self, Error> {
        config.validate()?;
        Ok(Self { config, maps: Maps::new(), selector: Selector::new(), planner: AStar::new() })
    }

    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// A_E, the gain map and β for `task` with the robot at `robot`, without planning the path:
    /// the first half of [`Stam::tick`]. `cost` is the normalised cost map of `space`
    /// ([`crate::costmap::costmap`]).
    pub fn decide(
        &mut self,
        space: &dyn Space,
        cost: &[f32],
        state: &WorldState,
        task: &Task,
        robot: Pose2,
    ) -> Result<Decision, Error> {
        let t0 = Instant::now();
        self.maps.update(&self.config, space, cost, state, task, true)?;
        let affordance_time = t0.elapsed();
        let t1 = Instant::now();
        let goal = choose(&mut self.selector, &self.config, &self.maps, space, state, task, robot);
        // The next call starts afresh anyway: hand the maps over instead of copying them.
        let (composed, gain, blocked) = self.maps.take_outputs();
        Ok(Decision { composed, gain, blocked, goal, affordance_time, select_time: t1.elapsed() })
    }

    /// The maps A_E^i of the last [`Stam::decide`] or [`Stam::tick`], by layer name (NaN
    /// where a layer was not evaluated: see [`Maps`]).
    pub fn layer_maps(&self) -> impl Iterator<Item = (&str, std::borrow::Cow<'_, AreaMap>)> {
        self.config
            .layers
            .iter()
            .enumerate()
            .filter_map(|(i, l)| self.maps.layer(i).map(|m| (l.name.as_str(), m)))
    }

    /// Runs one tick over `space`, whose normalised cost map is `cost`
    /// ([`crate::costmap::costmap`]), for task `task` with the robot at `robot`: [`Stam::decide`],
    /// then the path to β through the gain map.
    pub fn tick(
        &mut self,
        space: &dyn Space,
        cost: &[f32],
        state: &WorldState,
        task: &Task,
        robot: Pose2,
    ) -> Result<Outcome, Error> {
        let d = self.decide(space, cost, state, task, robot)?;
        let t1 = Instant::now();
        let path = match &d.goal {
            Ok(g) => {
                // decide() located the robot, so this cannot fail.
                let start = space.locate(robot.position()).unwrap_or(g.area);
                let req = PlanRequest {
                    start,
                    goal: g.area,
                    gain: Some(&d.gain),
                    blocked: Some(&d.blocked),
                    gain_weight: self.config.gain_weight,
                    gain_bound: self.maps.gain_bound(&self.config),
                };
                self.planner.plan_in(space, &req)?
            }
            Err(_) => None,
        };
        // Every A_E^i in full: the maps kept only what φ needed.
        let mut layers = Vec::with_capacity(self.config.layers.len());
        for (i, layer) in self.config.layers.iter().enumerate() {
            let full = match self.maps.complete_layer(i) {
                Some(m) => m.into_owned(),
                None => {
                    let ctx = crate::affordance::Context { space, state, task: layer.task_or(task) };
                    crate::affordance::evaluate(&*layer.affordance, &ctx)?
                }
            };
            layers.push((layer.name.clone(), full));
        }
        Ok(Outcome {
            layers,
            composed: d.composed,
            gain: d.gain,
            blocked: d.blocked,
            goal: d.goal,
            path,
            affordance_time: d.affordance_time,
            decision_time: d.select_time + t1.elapsed(),
        })
    }
}

/// β from maps brought up to date: candidates only in the region of interest when the
/// threshold keeps every other area out.
pub(crate) fn choose(
    selector: &mut Selector,
    config: &Config,
    maps: &Maps,
    space: &dyn Space,
    state: &WorldState,
    task: &Task,
    robot: Pose2,
) -> Result<Goal, NoGoal> {
    let target = state.entity(&task.target).map(|e| e.pose.position());
    let input = SelectInput {
        likelihood: maps.composed(),
        gain: maps.gain(),
        blocked: maps.blocked(),
        robot,
        target,
    };
    let candidates = if config.select.threshold > 0.0 { maps.region() } else { None };
    selector.select(space, &input, &config.select, candidates)
}
