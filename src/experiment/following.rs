//! The paper's following experiment (section 5, Fig. 3 and Fig. 4).
//!
//! 1. **Demonstrations.** [`record_demonstrations`] runs the simulator ([`crate::sim`]) once per
//!    demonstration, each with its own seed: a target wandering at random, a simulated expert
//!    following it between d_min and d_max. The first `warmup` seconds of each are left out,
//!    and after them the steps until the expert is within d_max of the target: the expert may
//!    start far behind (10 m in the office world), and catching up is not following.
//! 2. **Runs.** For n = 1..=demos the data set is the union of the first n demonstrations. Each
//!    run shuffles it with its own seed and splits it: `train_fraction` of the samples train the
//!    signature θ, the rest test it. The shuffle is of single samples (the paper's reading), or
//!    of blocks of `block_seconds` of one demonstration: at 10 Hz a test sample otherwise has
//!    training samples 0.1 s before and after it, which flatters a model that memorises places.
//!    With `held_out`, every n is tested on one more demonstration that none trains on, so the
//!    test set stays the same as the training data grows.
//! 3. **Methods.** Each [`Method`] makes a STA from the training part: the designed signature
//!    (distance band × bearing sector behind, no learning), or a Gaussian mixture fitted by EM
//!    with k = 1..=k_max chosen by BIC, in the target's frame or in the paper's absolute one.
//! 4. **Choosing a pose.** For every test sample, s_E(t) holds the target's pose; the STAM
//!    evaluates A_E over the world's grid, forms the gain map m = λ(1 − cost) + (1 − λ)·A_E and
//!    picks β by top score among the areas with A_E ≥ threshold ([`crate::pipeline::Stam::decide`]).
//!    B′'s reachability is taken from the target's area, not from the expert's: a selection
//!    rule that prefers areas near the robot would otherwise be handed the expert's answer.
//! 5. **Errors**, against the expert's actual pose at that instant: the distance error
//!    |d(β, target) − d(expert, target)| in metres, and the orientation error: the bearing of
//!    β around the target (in the target's frame) minus the expert's, wrapped to (−π, π],
//!    in absolute value, radians. Each run's error is the mean over its test samples; the
//!    report gives the mean and the sample standard deviation of the run errors for each n
//!    (and, beside them, the standard deviation over all test samples of all runs).
//!
//! Every random step has a seed derived from [`FollowingSetup::seed`] and the step's indices;
//! the (n, run, method) jobs run in parallel and are gathered in order, so the report does not
//! depend on the number of threads.

use super::stats::{mean_std, sub_seed};
use crate::affordance::{BearingSector, DistanceBand, Learned};
use crate::compose::Phi;
use crate::error::Error;
use crate::geom::{Point2, Pose2, angle_diff};
use crate::learn::{
    ContextFeature, FitOptions, Frame, PoseFeatures, check_variance, context_values, feature_names,
    select_by_bic,
};
use crate::map::AreaMap;
use crate::pipeline::{Config, Layer, Stam};
use crate::select::{Criterion, SelectParams};
use crate::sim::{DemoRow, SimConfig, simulate, target_entity};
use crate::space::GridSpace;
use crate::state::{Entity, Task, TaskKind, WorldState};
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Where the experiment takes place.
#[derive(Debug, Clone)]
pub struct FollowingWorld {
    /// The occupancy grid the robots drive on and A_E is evaluated over.
    pub grid: GridSpace,
    /// Its normalised cost map ([`crate::costmap::costmap`]), for the gain map.
    pub cost: AreaMap,
    /// The target's start pose in every demonstration.
    pub target: Pose2,
    /// The expert follower's start pose in every demonstration.
    pub follower: Pose2,
}

impl FollowingWorld {
    /// The experiment's setting in a loaded world: its first grid space with its cost map, the
    /// first task's entity as the target, the world's robot as the expert follower. Also
    /// returns the robot's inscribed radius, the bodies' radius in the simulator.
    pub fn from_world(world: &crate::world::World) -> Result<(Self, f64), Error> {
        let file = world.path.display();
        let (grid, cost) = world
            .spaces
            .iter()
            .find_map(|(_, b, c)| match b {
                crate::world::Built::Grid(g) => Some(((**g).clone(), c.clone())),
                _ => None,
            })
            .ok_or_else(|| {
                Error::Parameter(format!(
                    "{file}: the simulator needs a world with a grid space (Grid or RosMap)"
                ))
            })?;
        let target =
            world.tasks.first().and_then(|t| world.state.entity(&t.target)).map(|e| e.pose).ok_or_else(
                || Error::Parameter(format!("{file}: the world needs a task naming the target")),
            )?;
        Ok((Self { grid, cost, target, follower: world.robot }, world.inflation.inscribed_radius))
    }
}

/// A way of making the following STA from training data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// No learning: a distance band [d_min, d_max] (0.6 m soft edges) times a sector behind the
    /// target (±0.6 rad, 1.2 rad soft edges), the library's `follow-distance` and
    /// `follow-behind` with the experiment's band, combined by φ = product.
    Designed,
    /// A mixture over [x, y, cos α, sin α] of the follower in the target's frame.
    LearnedTarget,
    /// A mixture over [c₁ … c_m, r, cos β, sin β, cos α, sin α]: the setup's context features
    /// of the target ([`FollowingSetup::features`], by default [`ContextFeature::DEFAULT`])
    /// before the polar-frame pose, conditioned on the test sample's features by GMR.
    LearnedContext,
    /// The paper's mixture over [x_T, y_T, α_T, x_F, y_F, α_F], queried by GMR.
    LearnedAbsolute,
    /// No map, no situation: one pose in the target's frame, at the training samples' median
    /// distance and circular-mean bearing (a ±5 cm band × a ±0.05 rad sector with 1 m and
    /// 1.5 rad soft edges, chosen through the same gain map and selection as the others). The simplest answer a
    /// learned signature has to beat.
    Constant,
    /// The same constant taken from the test samples themselves: the floor of any answer that
    /// ignores the situation (it knows the test set).
    OracleConstant,
}

impl Method {
    /// All methods, in report order.
    pub const ALL: [Method; 6] = [
        Method::Constant,
        Method::OracleConstant,
        Method::Designed,
        Method::LearnedTarget,
        Method::LearnedContext,
        Method::LearnedAbsolute,
    ];

    /// A short label for tables and figures.
    pub fn label(self) -> &'static str {
        match self {
            Method::Designed => "designed (band × behind)",
            Method::LearnedTarget => "learned, target frame",
            Method::LearnedContext => "learned, polar frame + context",
            Method::LearnedAbsolute => "learned, absolute (paper)",
            Method::Constant => "constant (training median)",
            Method::OracleConstant => "oracle constant (test set's)",
        }
    }

    /// The learning frame, `None` for the designed signature.
    pub fn frame(self) -> Option<Frame> {
        match self {
            Method::Designed | Method::Constant | Method::OracleConstant => None,
            Method::LearnedTarget => Some(Frame::Target),
            Method::LearnedContext => Some(Frame::Polar),
            Method::LearnedAbsolute => Some(Frame::Absolute),
        }
    }
}

/// The experiment's parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct FollowingSetup {
    /// Demonstrations, n = 1..=demos (at least 1).
    pub demos: usize,
    /// Random splits per n (at least 1).
    pub runs: usize,
    /// The seed every other one is derived from.
    pub seed: u64,
    /// The simulator: steps per demonstration, d_min, d_max, the expert; its `seed` is replaced
    /// by each demonstration's own.
    pub sim: SimConfig,
    /// Seconds left out at the start of each demonstration; after them, the steps until the
    /// expert is within d_max of the target are left out too.
    pub warmup: f64,
    /// Share of the samples that trains, in (0, 1); the rest tests.
    pub train_fraction: f64,
    /// Test samples per run at most (the first ones of the shuffled test part); `None`: all.
    pub max_test: Option<usize>,
    /// What the random split shuffles: single samples (the paper's reading), or blocks of this
    /// many seconds of one demonstration, so that no test sample has a training sample 0.1 s
    /// away. `None`: samples.
    pub block_seconds: Option<f64>,
    /// Test every n on one more demonstration that no n trains on, instead of on the rest of
    /// the split: the test set then stays the same while the training data grows.
    pub held_out: bool,
    /// λ of the gain map.
    pub lambda: f64,
    /// Smallest A_E of an admissible pose.
    pub threshold: f32,
    /// Largest number of mixture components tried by BIC.
    pub k_max: usize,
    /// EM restarts per number of components.
    pub n_init: usize,
    /// The methods compared.
    pub methods: Vec<Method>,
    /// The context features [`Method::LearnedContext`] conditions on.
    pub features: Vec<ContextFeature>,
}

impl FollowingSetup {
    /// The paper's experiment: 3 demonstrations of 100 s at 10 Hz, 20 runs, a 70 / 30 split,
    /// λ = 0.3, threshold 0.5, k ≤ 8 by BIC with 2 EM starts each, 5 s of warm-up, all methods.
    pub fn new(demos: usize, runs: usize, seed: u64) -> Self {
        Self {
            demos,
            runs,
            seed,
            sim: SimConfig::default(),
            warmup: 5.0,
            train_fraction: 0.7,
            max_test: None,
            block_seconds: None,
            held_out: false,
            lambda: 0.3,
            threshold: 0.5,
            k_max: 8,
            n_init: 2,
            methods: Method::ALL.to_vec(),
            features: ContextFeature::DEFAULT.to_vec(),
        }
    }

    /// Checks every parameter, the simulator's included.
    pub fn validate(&self) -> Result<(), Error> {
        let bad = |what: &str, expected: &str, value: f64| {
            Err(Error::Parameter(format!("{what} must be {expected}, got {value}")))
        };
        if self.demos == 0 {
            return bad("demos", "at least 1", 0.0);
        }
        if self.runs == 0 {
            return bad("runs", "at least 1", 0.0);
        }
        if !(self.warmup.is_finite() && self.warmup >= 0.0) {
            return bad("warmup", "finite and ≥ 0 seconds", self.warmup);
        }
        if !(self.train_fraction > 0.0 && self.train_fraction < 1.0) {
            return bad("train_fraction", "in (0, 1)", self.train_fraction);
        }
        if let Some(b) = self.block_seconds
            && !(b.is_finite() && b > 0.0)
        {
            return bad("block_seconds", "finite and > 0", b);
        }
        if self.max_test == Some(0) {
            return bad("max_test", "at least 1", 0.0);
        }
        crate::gain::check_lambda(self.lambda)?;
        SelectParams { threshold: self.threshold, criterion: Criterion::TopScore }.validate()?;
        if self.k_max == 0 {
            return bad("k_max", "at least 1", 0.0);
        }
        if self.n_init == 0 {
            return bad("n_init", "at least 1", 0.0);
        }
        if self.methods.is_empty() {
            return Err(Error::Parameter("the experiment needs at least one method".into()));
        }
        if self.methods.contains(&Method::LearnedContext) && self.features.is_empty() {
            return Err(Error::Parameter("learned_context needs at least one context feature".into()));
        }
        self.sim.validate()?;
        let kept = self.sim.steps as f64 - (self.warmup / self.sim.dt).ceil();
        let test = kept * (1.0 - self.train_fraction);
        if kept * self.train_fraction < self.k_max as f64 * 10.0 || test < 1.0 {
            return Err(Error::Parameter(format!(
                "{} steps with {} s of warm-up leave {kept:.0} samples per demonstration: too few to \
                 train {} components and test (need at least {} training samples)",
                self.sim.steps,
                self.warmup,
                self.k_max,
                self.k_max * 10
            )));
        }
        Ok(())
    }
}

/// One method's errors for one n.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MethodResult {
    /// The method.
    pub method: Method,
    /// Mean over the runs of each run's mean distance error, metres.
    pub distance_error_mean: f64,
    /// Sample standard deviation over the runs of the run distance errors, metres.
    pub distance_error_std: f64,
    /// Mean over the runs of each run's mean orientation error, radians.
    pub orientation_error_mean: f64,
    /// Sample standard deviation over the runs of the run orientation errors, radians.
    pub orientation_error_std: f64,
    /// Standard deviation of the distance error over all test samples of all runs, metres.
    pub distance_error_sample_std: f64,
    /// Standard deviation of the orientation error over all test samples of all runs, radians.
    pub orientation_error_sample_std: f64,
    /// Mean number of mixture components chosen by BIC (`None` for the designed signature).
    pub components_mean: Option<f64>,
    /// Test samples for which no admissible pose was found (left out of the errors).
    pub no_goal: usize,
}

/// The results for one n.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ByDemos {
    /// n, the demonstrations in the data set.
    pub demos: usize,
    /// Training samples per run.
    pub train_samples: usize,
    /// Test samples per run.
    pub test_samples: usize,
    /// One entry per method, in the setup's order.
    pub methods: Vec<MethodResult>,
}

/// What the experiment found.
#[derive(Debug, Clone)]
pub struct Report {
    /// One entry per n = 1..=demos.
    pub by_demos: Vec<ByDemos>,
    /// The target-frame signature learned in the first run for each n (Fig. 3); empty when
    /// that method is not in the setup.
    pub target_frame_models: Vec<Learned>,
    /// Mean expert–target distance of each demonstration, metres.
    pub demo_mean_distance: Vec<f64>,
}

/// Records the demonstrations (one more when `held_out`): demonstration i (0-based) is a
/// simulation with seed `sub_seed(setup.seed, [0, i])`.
pub fn record_demonstrations(
    world: &FollowingWorld,
    setup: &FollowingSetup,
) -> Result<Vec<Vec<DemoRow>>, Error> {
    setup.validate()?;
    (0..setup.demos + usize::from(setup.held_out))
        .into_par_iter()
        .map(|i| {
            let cfg = SimConfig { seed: sub_seed(setup.seed, &[0, i as u64]), ..setup.sim.clone() };
            let rows = simulate(&world.grid, world.target, world.follower, &cfg)?;
            // The demonstration starts once the warm-up is over and the expert has caught up.
            let caught_up = rows
                .iter()
                .position(|r| {
                    r.t >= setup.warmup && r.target.position().dist(r.follower.position()) <= cfg.d_max
                })
                .unwrap_or(0);
            Ok(rows.into_iter().skip(caught_up).filter(|r| r.t >= setup.warmup).collect())
        })
        .collect()
}

/// The errors of one (n, run, method) job.
struct JobResult {
    distance: Vec<f64>,
    orientation: Vec<f64>,
    components: Option<usize>,
    no_goal: usize,
    model: Option<Learned>,
}

/// Runs the experiment on `demos` (from [`record_demonstrations`]); `progress(done, total)` is
/// called as jobs finish, from any thread.
pub fn run_following(
    world: &FollowingWorld,
    setup: &FollowingSetup,
    demos: &[Vec<DemoRow>],
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Report, Error> {
    setup.validate()?;
    let needed = setup.demos + usize::from(setup.held_out);
    if demos.len() < needed {
        return Err(Error::Parameter(format!(
            "{} demonstrations given, the setup needs {needed}",
            demos.len()
        )));
    }
    let samples: Vec<Vec<Sample>> = demos[..needed].par_iter().map(|d| Sample::of(d)).collect();
    let jobs: Vec<(usize, usize, Method)> = (1..=setup.demos)
        .flat_map(|n| (0..setup.runs).flat_map(move |r| setup.methods.iter().map(move |&m| (n, r, m))))
        .collect();
    let done = AtomicUsize::new(0);
    let total = jobs.len();
    let results: Vec<JobResult> = jobs
        .par_iter()
        .map(|&(n, run, method)| {
            let out = job(world, setup, &samples, n, run, method);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            out
        })
        .collect::<Result<_, Error>>()?;

    let mut by_demos = Vec::new();
    let mut target_frame_models = Vec::new();
    let per_n = setup.runs * setup.methods.len();
    for n in 1..=setup.demos {
        let chunk = &results[(n - 1) * per_n..n * per_n];
        let (train, test) = split_sizes(demos, n, setup);
        let mut methods = Vec::new();
        for (mi, &method) in setup.methods.iter().enumerate() {
            let runs: Vec<&JobResult> = chunk.iter().skip(mi).step_by(setup.methods.len()).collect();
            let run_mean = |f: fn(&JobResult) -> &Vec<f64>| -> Vec<f64> {
                runs.iter().map(|r| mean_std(f(r)).0).filter(|v| v.is_finite()).collect()
            };
            let pooled = |f: fn(&JobResult) -> &Vec<f64>| -> f64 {
                let all: Vec<f64> = runs.iter().flat_map(|r| f(r).iter().copied()).collect();
                mean_std(&all).1
            };
            let (dm, ds) = mean_std(&run_mean(|r| &r.distance));
            let (om, os) = mean_std(&run_mean(|r| &r.orientation));
            let ks: Vec<f64> = runs.iter().filter_map(|r| r.components.map(|k| k as f64)).collect();
            methods.push(MethodResult {
                method,
                distance_error_mean: dm,
                distance_error_std: ds,
                orientation_error_mean: om,
                orientation_error_std: os,
                distance_error_sample_std: pooled(|r| &r.distance),
                orientation_error_sample_std: pooled(|r| &r.orientation),
                components_mean: (!ks.is_empty()).then(|| mean_std(&ks).0),
                no_goal: runs.iter().map(|r| r.no_goal).sum(),
            });
            if method == Method::LearnedTarget
                && let Some(m) = runs.first().and_then(|r| r.model.clone())
            {
                target_frame_models.push(m);
            }
        }
        by_demos.push(ByDemos { demos: n, train_samples: train, test_samples: test, methods });
    }
    let demo_mean_distance = demos
        .iter()
        .take(needed)
        .map(|d| {
            mean_std(&d.iter().map(|r| r.target.position().dist(r.follower.position())).collect::<Vec<_>>()).0
        })
        .collect();
    Ok(Report { by_demos, target_frame_models, demo_mean_distance })
}

/// Training and test samples per run for n demonstrations.
fn split_sizes<T>(demos: &[Vec<T>], n: usize, setup: &FollowingSetup) -> (usize, usize) {
    let total: usize = demos[..n].iter().map(Vec::len).sum();
    let train = ((total as f64 * setup.train_fraction).round() as usize).clamp(1, total.saturating_sub(1));
    let test = if setup.held_out { demos[setup.demos].len() } else { total - train };
    (train, setup.max_test.map_or(test, |m| test.min(m)))
}

/// What [`make_layer`] made: the layers, the learned signature, BIC's number of components.
type Made = (Vec<Layer>, Option<Learned>, Option<usize>);

/// The STA layers `method` makes from `train` (composed by φ = product), with the learned
/// signature and the number of components BIC chose.
fn make_layer(
    world: &FollowingWorld,
    method: Method,
    setup: &FollowingSetup,
    train: &[&Sample],
    test: &[&Sample],
    seed: u64,
) -> Result<Made, Error> {
    if let Method::Constant | Method::OracleConstant = method {
        let rows = if method == Method::Constant { train } else { test };
        let (d, b) = constant_pose(rows);
        // Soft edges wide enough that a pose near the constant one is admissible when walls
        // take the constant pose itself: top score still prefers the nearest to it.
        let band = DistanceBand::new((d - 0.05).max(0.0), d + 0.05, 1.0)?;
        let sector = BearingSector::new(b, 0.05, 1.5)?;
        return Ok((vec![Layer::new("distance", band), Layer::new("bearing", sector)], None, None));
    }
    let Some(frame) = method.frame() else {
        let band = DistanceBand::new(setup.sim.d_min, setup.sim.d_max, 0.6)?;
        let behind = BearingSector { use_motion: false, ..BearingSector::behind(0.6, 1.2)? };
        return Ok((vec![Layer::new("distance", band), Layer::new("behind", behind)], None, None));
    };
    let context: Vec<ContextFeature> =
        if method == Method::LearnedContext { setup.features.clone() } else { Vec::new() };
    let x: Vec<f64> = train
        .iter()
        .flat_map(|s| {
            let mut row = context_values(&context, &world.grid, &s.target, s.row.t);
            row.extend(frame.features(s.row.target, s.row.follower));
            row
        })
        .collect();
    let d = context.len() + frame.dim();
    check_variance(&x, d, &context)?;
    let opts = FitOptions { n_init: setup.n_init, seed, ..FitOptions::new(1) };
    let sel = select_by_bic(&x, d, setup.k_max, &opts)?;
    let mut columns: Vec<String> = context.iter().map(|f| f.name().to_string()).collect();
    columns.extend(feature_names(frame));
    let learned = Learned { frame: Some(frame), columns, model: sel.model, context };
    Ok((vec![Layer::new("learned", learned.clone())], Some(learned), Some(sel.chosen_k)))
}

/// A demonstration step with its target as s_E(t) has it (pose, velocity, recent positions).
struct Sample {
    row: DemoRow,
    target: Entity,
}

impl Sample {
    /// The samples of one demonstration.
    fn of(demo: &[DemoRow]) -> Vec<Sample> {
        (0..demo.len())
            .map(|k| Sample { row: demo[k], target: target_entity(demo, k, ContextFeature::HORIZON) })
            .collect()
    }
}

/// One (n, run, method) job: split, learn, choose a pose for every test sample, measure.
fn job(
    world: &FollowingWorld,
    setup: &FollowingSetup,
    demos: &[Vec<Sample>],
    n: usize,
    run: usize,
    method: Method,
) -> Result<JobResult, Error> {
    // The split depends on (n, run) only: every method sees the same one.
    let mut rng = ChaCha8Rng::seed_from_u64(sub_seed(setup.seed, &[1, n as u64, run as u64]));
    let rows: Vec<&Sample> = match setup.block_seconds {
        None => {
            let mut rows: Vec<&Sample> = demos[..n].iter().flatten().collect();
            rows.shuffle(&mut rng);
            rows
        }
        Some(b) => {
            let mut blocks: Vec<&[Sample]> = demos[..n]
                .iter()
                .flat_map(|d| d.chunk_by(|p, q| (p.row.t / b).floor() == (q.row.t / b).floor()))
                .collect();
            blocks.shuffle(&mut rng);
            blocks.into_iter().flatten().collect()
        }
    };
    let (train, test) = split_sizes(demos, n, setup);
    let held_out: Vec<&Sample> = if setup.held_out {
        let mut t: Vec<&Sample> = demos[setup.demos].iter().collect();
        t.shuffle(&mut rng);
        t.truncate(test);
        t
    } else {
        Vec::new()
    };
    let train_rows = &rows[..train];
    let test_rows = if setup.held_out { &held_out[..] } else { &rows[train..train + test] };
    let fit_seed = sub_seed(setup.seed, &[2, n as u64, run as u64, method as u64]);
    let (layers, model, components) = make_layer(world, method, setup, train_rows, test_rows, fit_seed)?;
    let mut config = Config::new(layers);
    config.phi = Phi::Product;
    config.lambda = setup.lambda;
    config.select = SelectParams { threshold: setup.threshold, criterion: Criterion::TopScore };
    let mut stam = Stam::new(config)?;
    let task = Task::new(TaskKind::Follow, "target");
    let mut out = JobResult {
        distance: Vec::with_capacity(test),
        orientation: Vec::with_capacity(test),
        components,
        no_goal: 0,
        model: if run == 0 { model } else { None },
    };
    for sample in test_rows {
        let r = &sample.row;
        let state = WorldState::new(r.t, vec![sample.target.clone()], vec![task.clone()])?;
        let from = Pose2::new(r.target.x, r.target.y, r.target.heading);
        let decision = stam.decide(&world.grid, &world.cost, &state, &task, from)?;
        let Ok(goal) = decision.goal else {
            out.no_goal += 1;
            continue;
        };
        let (chosen, expert) = (goal.pose.position(), r.follower.position());
        let t = r.target.position();
        out.distance.push((chosen.dist(t) - expert.dist(t)).abs());
        out.orientation.push(angle_diff(bearing(r.target, chosen), bearing(r.target, expert)).abs());
    }
    Ok(out)
}

/// The follower's median distance from the target and its circular-mean bearing around it (in
/// the target's frame) over `rows`.
fn constant_pose(rows: &[&Sample]) -> (f64, f64) {
    let rows: Vec<&DemoRow> = rows.iter().map(|s| &s.row).collect();
    let mut d: Vec<f64> = rows.iter().map(|r| r.follower.position().dist(r.target.position())).collect();
    d.sort_by(f64::total_cmp);
    let median = match d.len() {
        0 => 0.0,
        n if n % 2 == 1 => d[n / 2],
        n => 0.5 * (d[n / 2 - 1] + d[n / 2]),
    };
    let (s, c) = rows.iter().fold((0.0, 0.0), |(s, c), r| {
        let b = bearing(r.target, r.follower.position());
        (s + b.sin(), c + b.cos())
    });
    (median, s.atan2(c))
}

/// The bearing of `p` seen from `target`, relative to the target's heading.
fn bearing(target: Pose2, p: Point2) -> f64 {
    let l = target.to_local(p);
    l.y.atan2(l.x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::costmap::{Inflation, costmap};

    fn world() -> FollowingWorld {
        let scene = crate::scenes::apartment(0.1).unwrap();
        let cost = costmap(&scene.grid, &Inflation::new(0.18, 0.5, 10.0).unwrap());
        FollowingWorld {
            grid: scene.grid,
            cost,
            target: Pose2::new(3.0, 2.5, 0.0),
            follower: Pose2::new(1.3, 2.5, 0.0),
        }
    }

    fn small(seed: u64) -> FollowingSetup {
        let mut s = FollowingSetup::new(2, 2, seed);
        s.sim.steps = 500;
        s.max_test = Some(40);
        s.k_max = 4;
        s
    }

    #[test]
    fn the_constant_pose_is_the_median_distance_and_the_circular_mean_bearing() {
        let target = Pose2::new(0.0, 0.0, 0.0);
        let row = |x: f64, y: f64| DemoRow {
            t: 0.0,
            target,
            follower: Pose2::new(x, y, 0.0),
            target_velocity: Point2::default(),
        };
        // Behind the target at 1, 2 and 4 m, bearings just either side of ±π.
        let rows = Sample::of(&[row(-1.0, 0.1), row(-2.0, -0.2), row(-4.0, 0.05)]);
        let refs: Vec<&Sample> = rows.iter().collect();
        let (d, b) = constant_pose(&refs);
        assert!((d - (4.0f64 + 0.04).sqrt()).abs() < 1e-12, "median {d}");
        assert!(b.abs() > 3.0, "the mean of bearings near ±π is near π, not 0: {b}");
    }

    #[test]
    fn learned_following_beats_chance_and_repeats_exactly() {
        let w = world();
        let setup = small(3);
        let demos = record_demonstrations(&w, &setup).unwrap();
        let r = run_following(&w, &setup, &demos, &|_, _| {}).unwrap();
        assert_eq!(r.by_demos.len(), 2);
        for b in &r.by_demos {
            assert_eq!(b.methods.len(), Method::ALL.len());
            assert_eq!(b.test_samples, 40);
            for m in &b.methods {
                // A pose at a uniformly random bearing around the target would be off by π/2
                // (1.57 rad) on average; the signatures must do clearly better, and keep the
                // distance within a metre of the expert's.
                assert!(m.orientation_error_mean < 1.3, "{m:?}");
                assert!(m.distance_error_mean < 1.0, "{m:?}");
                assert!(m.no_goal <= 8, "{m:?}");
            }
            let learned = b.methods.iter().find(|m| m.method == Method::LearnedTarget).unwrap();
            assert!(learned.components_mean.is_some_and(|k| (1.0..=4.0).contains(&k)));
            // The constants learn no mixture.
            let constant = b.methods.iter().find(|m| m.method == Method::Constant).unwrap();
            assert!(constant.components_mean.is_none());
        }
        assert_eq!(r.target_frame_models.len(), 2);
        // Blocks of 5 s split differently, and repeat too.
        let blocks = FollowingSetup { block_seconds: Some(5.0), ..setup.clone() };
        let b1 = run_following(&w, &blocks, &demos, &|_, _| {}).unwrap();
        assert_ne!(b1.by_demos, r.by_demos);
        assert_eq!(b1.by_demos, run_following(&w, &blocks, &demos, &|_, _| {}).unwrap().by_demos);
        // A held-out demonstration tests every n on the same samples.
        let held = FollowingSetup { held_out: true, ..setup.clone() };
        let demos3 = record_demonstrations(&w, &held).unwrap();
        assert_eq!(demos3.len(), 3);
        let h = run_following(&w, &held, &demos3, &|_, _| {}).unwrap();
        assert!(h.by_demos.iter().all(|b| b.test_samples == 40));
        for b in &h.by_demos {
            // On an expert the model has not seen, the learned distance beats the designed band's.
            let by = |m: Method| b.methods.iter().find(|r| r.method == m).unwrap();
            let (designed, learned) = (by(Method::Designed), by(Method::LearnedTarget));
            assert!(learned.distance_error_mean < 1.0, "{learned:?}");
            assert!(learned.distance_error_mean < designed.distance_error_mean, "{learned:?} {designed:?}");
        }
        assert_eq!(h.demo_mean_distance.len(), 3);
        assert!(run_following(&w, &held, &demos, &|_, _| {}).is_err(), "the held-out one is missing");
        let again = run_following(&w, &setup, &demos, &|_, _| {}).unwrap();
        assert_eq!(r.by_demos, again.by_demos);
        // On one thread the same.
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let one = pool.install(|| run_following(&w, &setup, &demos, &|_, _| {}).unwrap());
        assert_eq!(r.by_demos, one.by_demos);
    }

    #[test]
    fn bad_setups_are_errors() {
        let w = world();
        let mut s = small(0);
        s.runs = 0;
        assert!(record_demonstrations(&w, &s).is_err());
        let mut s = small(0);
        s.sim.d_min = 3.0;
        assert!(s.validate().is_err());
        let mut s = small(0);
        s.sim.steps = 60;
        assert!(s.validate().is_err(), "too few samples to train");
        let mut s = small(0);
        s.train_fraction = 1.0;
        assert!(s.validate().is_err());
        let mut s = small(0);
        s.block_seconds = Some(0.0);
        assert!(s.validate().is_err());
    }
}
