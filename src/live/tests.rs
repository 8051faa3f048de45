use super::*;
use crate::affordance::{Affordance, AffordanceError, Context, Evaluator};
use crate::compose::Phi;
use crate::costmap::{Inflation, costmap};
use crate::geom::Point2;
use crate::pipeline::Layer;
use crate::prelude::*;
use crate::select::Criterion;
use crate::timeline::{Actor, Keyframe, TaskWindow, Timeline, Track};
use proptest::prelude::*;

/// A 12 m × 8 m room at 0.1 m with a wall segment and a pillar.
fn room() -> GridSpace {
    let mut rows: Vec<String> = Vec::new();
    for r in 0..80 {
        let row: String = (0..120)
            .map(|c| {
                let wall = r == 0 || r == 79 || c == 0 || c == 119;
                let segment = c == 60 && (10..50).contains(&r);
                let pillar = (30..34).contains(&c) && (55..59).contains(&r);
                if wall || segment || pillar { '#' } else { '.' }
            })
            .collect();
        rows.push(row);
    }
    let refs: Vec<&str> = rows.iter().map(String::as_str).collect();
    GridSpace::from_ascii(&refs, 0.1, Point2::default(), ".", "").unwrap()
}

fn following(phi: Phi) -> Config {
    let mut c = Config::new(vec![
        Layer::new("band", DistanceBand::new(1.0, 2.0, 0.5).unwrap()),
        Layer::new("behind", BearingSector { use_motion: true, ..BearingSector::behind(0.7, 1.0).unwrap() }),
        Layer::new("personal", PersonalSpace { exclude_target: true, ..Default::default() }).crop_below(0.3),
        Layer::new("visible", Visibility { max_range: 6.0, soft: 1.0 }),
    ]);
    c.phi = phi;
    c.select.criterion = Criterion::Nearest;
    c
}

fn walker(id: &str, keys: &[(f64, f64, f64)]) -> Actor {
    let keys: Vec<Keyframe> = keys.iter().map(|&(t, x, y)| Keyframe { t, x, y, heading: None }).collect();
    Actor {
        entity: Entity::new(id, EntityKind::Person, Pose2::default()),
        track: Some(Track::new(id, keys, true).unwrap()),
    }
}

fn same_bits(a: &[f32], b: &[f32]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]
    /// Over random tracks, with a robot that drives or waits, the incremental loop and one that
    /// recomputes everything at every tick give the same maps bit for bit, the same β and the
    /// same path.
    #[test]
    fn incremental_ticks_equal_full_recomputes(
        alice in proptest::collection::vec((1.5f64..10.5, 1.5f64..6.5), 2..5),
        bob in proptest::collection::vec((1.5f64..10.5, 1.5f64..6.5), 2..4),
        robot in (1.0f64..11.0, 1.0f64..7.0),
        product in proptest::bool::ANY,
        fixed in proptest::bool::ANY,
        avoid_bob in proptest::bool::ANY,
    ) {
        let g = room();
        let cost = costmap(&g, &Inflation::new(0.15, 0.5, 8.0).unwrap());
        let keys = |pts: &[(f64, f64)], dt: f64| -> Vec<(f64, f64, f64)> {
            pts.iter().enumerate().map(|(k, &(x, y))| (k as f64 * dt, x, y)).collect()
        };
        let actors = vec![walker("alice", &keys(&alice, 2.0)), walker("bob", &keys(&bob, 3.0))];
        let mut tasks = vec![TaskWindow { task: Task::new(TaskKind::Follow, "alice"), from: None, to: None }];
        if avoid_bob {
            // The set changes at 3 s: from then on, follow alice while avoiding bob.
            tasks.push(TaskWindow { task: Task::new(TaskKind::Avoid, "bob"), from: Some(3.0), to: None });
        }
        let timeline = Timeline::new(actors, tasks).unwrap();
        let phi = if product { Phi::Product } else { Phi::WeightedGeometricMean(vec![1.0, 0.5, 1.0, 1.0]) };
        let config = following(phi);
        let full_params = LiveParams { full: true, ..LiveParams::default() };
        let (mut inc, mut full) = if avoid_bob {
            let tl = crate::tasks::TaskLayers::new(config);
            (
                Live::with_tasks(&g, &cost, tl.clone(), LiveParams::default()).unwrap(),
                Live::with_tasks(&g, &cost, tl, full_params).unwrap(),
            )
        } else {
            (Live::new(&g, &cost, config.clone(), LiveParams::default()).unwrap(), Live::new(&g, &cost, config, full_params).unwrap())
        };
        let mut pose = Pose2::new(robot.0, robot.1, 0.0);
        if g.locate(pose.position()).is_some_and(|a| !g.passable(a)) {
            pose = Pose2::new(5.0, 6.5, 0.0);
        }
        let drive = Drive::default();
        let mut partial = 0;
        for k in 0..25 {
            let s = timeline.at(k as f64 * 0.4).unwrap();
            let a = inc.tick(&s, pose).unwrap();
            let b = full.tick(&s, pose).unwrap();
            prop_assert!(same_bits(inc.maps().composed(), full.maps().composed()), "A_E at tick {}", k);
            prop_assert!(same_bits(inc.maps().gain(), full.maps().gain()), "gain at tick {}", k);
            prop_assert_eq!(inc.maps().blocked(), full.maps().blocked());
            prop_assert_eq!(a.goal.as_ref().ok().map(|g| g.area), b.goal.as_ref().ok().map(|g| g.area));
            prop_assert_eq!(a.path.as_ref().map(|p| &p.areas), b.path.as_ref().map(|p| &p.areas));
            prop_assert_eq!(a.replanned, b.replanned);
            if a.stats.recomposed < g.len() {
                partial += 1;
            }
            // A robot that waits keeps its start, and the loop its search (LPA*).
            if let (Some(p), Ok(goal), false) = (&a.path, &a.goal, fixed) {
                pose = drive.advance(&g, p, pose, goal.pose.heading, 0.4);
            }
        }
        prop_assert!(partial > 10, "most ticks are incremental ({partial} of 25)");
    }
}

/// Following a still alice while avoiding a walking bob: after the first tick only the layers
/// that read bob (his keep-away zone, and the personal space of everyone but alice) are
/// evaluated again, and β stays out of bob's zone.
#[test]
fn a_moving_bob_recomputes_only_the_layers_that_read_him() {
    let g = room();
    let cost = costmap(&g, &Inflation::new(0.15, 0.5, 8.0).unwrap());
    let alice =
        Actor { entity: Entity::new("alice", EntityKind::Person, Pose2::new(3.0, 4.0, 0.0)), track: None };
    let actors = vec![alice, walker("bob", &[(0.0, 9.0, 2.0), (10.0, 9.0, 6.0)])];
    let tasks = vec![
        TaskWindow { task: Task::new(TaskKind::Follow, "alice"), from: None, to: None },
        TaskWindow { task: Task::new(TaskKind::Avoid, "bob"), from: None, to: None },
    ];
    let timeline = Timeline::new(actors, tasks).unwrap();
    let tl = crate::tasks::TaskLayers::new(following(Phi::Product));
    let mut live = Live::with_tasks(&g, &cost, tl, LiveParams::default()).unwrap();
    let robot = Pose2::new(1.0, 1.0, 0.0);
    let first = live.tick(&timeline.at(0.0).unwrap(), robot).unwrap();
    assert_eq!(first.stats.layers_changed, 5, "every layer on the first tick");
    assert_eq!(first.tasks.len(), 2);
    for k in 1..10 {
        let s = timeline.at(k as f64).unwrap();
        let tick = live.tick(&s, robot).unwrap();
        assert_eq!(tick.stats.layers_changed, 2, "tick {k}: bob's keep-away and the personal space");
        let bob = s.entity("bob").unwrap().pose.position();
        let goal = tick.goal.expect("a goal");
        assert!(goal.pose.position().dist(bob) > 1.2, "tick {k}: β {goal:?} inside bob's zone");
    }
}

/// Two spots whose likelihoods take turns being higher by 0.02.
struct Seesaw {
    left: Point2,
    right: Point2,
}

struct SeesawEval {
    left: Point2,
    right: Point2,
    sign: f32,
}

impl Evaluator for SeesawEval {
    fn value(&self, _a: AreaId, at: Point2) -> f32 {
        if at.dist(self.left) < 0.25 {
            0.9 + 0.01 * self.sign
        } else if at.dist(self.right) < 0.25 {
            0.9 - 0.01 * self.sign
        } else {
            0.0
        }
    }
}

impl Affordance for Seesaw {
    fn prepare<'a>(&'a self, ctx: &Context<'a>) -> Result<Box<dyn Evaluator + 'a>, AffordanceError> {
        let sign = if (ctx.state.time() as i64) % 2 == 0 { 1.0 } else { -1.0 };
        Ok(Box::new(SeesawEval { left: self.left, right: self.right, sign }))
    }
}

fn seesaw(margin: f32) -> usize {
    let g = room();
    let cost = costmap(&g, &Inflation::none());
    let mut c = Config::new(vec![Layer::new(
        "seesaw",
        Seesaw { left: Point2::new(3.0, 6.0), right: Point2::new(9.0, 6.0) },
    )]);
    c.lambda = 0.0;
    let params = LiveParams { switch_margin: margin, ..LiveParams::default() };
    let mut live = Live::new(&g, &cost, c, params).unwrap();
    let tasks = vec![Task::new(TaskKind::Approach, "x")];
    let x = Entity::new("x", EntityKind::Object, Pose2::new(6.0, 7.0, 0.0));
    let mut switches = 0;
    for k in 0..10 {
        let s = WorldState::new(k as f64, vec![x.clone()], tasks.clone()).unwrap();
        let tick = live.tick(&s, Pose2::new(6.0, 2.0, 0.0)).unwrap();
        assert!(tick.goal.is_ok());
        switches += usize::from(tick.goal_changed && k > 0);
    }
    switches
}

#[test]
fn goals_within_the_margin_do_not_flicker() {
    assert_eq!(seesaw(0.0), 9, "without a margin β follows every swap");
    assert_eq!(seesaw(0.05), 0, "with δ = 0.05 > 0.02 β stays");
}

#[test]
fn no_task_no_goal_and_bad_parameters_are_refused() {
    let g = room();
    let cost = costmap(&g, &Inflation::none());
    let mut live = Live::new(&g, &cost, following(Phi::Product), LiveParams::default()).unwrap();
    let s = WorldState::new(0.0, vec![], vec![]).unwrap();
    let tick = live.tick(&s, Pose2::new(2.0, 2.0, 0.0)).unwrap();
    assert!(tick.goal.is_err() && tick.task.is_none());
    let bad = LiveParams { switch_margin: -0.1, ..LiveParams::default() };
    assert!(Live::new(&g, &cost, following(Phi::Product), bad).is_err());
    assert!(Live::new(&g, &cost[..10], following(Phi::Product), LiveParams::default()).is_err());
}

/// `tick_with` hands β over before planning: the same β the tick returns, and whether it changed.
#[test]
fn tick_with_hands_over_the_goal_it_returns() {
    let g = room();
    let cost = costmap(&g, &Inflation::new(0.15, 0.5, 8.0).unwrap());
    let alice =
        Actor { entity: Entity::new("alice", EntityKind::Person, Pose2::new(6.0, 4.0, 0.0)), track: None };
    let tasks = vec![TaskWindow { task: Task::new(TaskKind::Follow, "alice"), from: None, to: None }];
    let timeline = Timeline::new(vec![alice], tasks).unwrap();
    let mut live = Live::new(&g, &cost, following(Phi::Product), LiveParams::default()).unwrap();
    let mut seen = Vec::new();
    for k in 0..3 {
        let s = timeline.at(k as f64).unwrap();
        let tick = live
            .tick_with(&s, Pose2::new(1.0, 1.0, 0.0), &mut |goal, changed| {
                seen.push((goal.as_ref().ok().map(|g| g.area), changed))
            })
            .unwrap();
        assert_eq!(seen[k], (tick.goal.as_ref().ok().map(|g| g.area), tick.goal_changed));
    }
    assert_eq!(seen.iter().map(|s| s.1).collect::<Vec<_>>(), [true, false, false]);
}

/// Following alice walking the length of the room and back: β chosen for 2.5 s ahead changes
/// far less often than β chosen for the present, every β is admissible when it is β, and the
/// robot (driving at 1 m/s) stays as near the band, nearer when the loop knows its speed.
#[test]
fn goals_chosen_ahead_switch_less_and_stay_admissible() {
    let g = room();
    let cost = costmap(&g, &Inflation::new(0.15, 0.5, 8.0).unwrap());
    let alice = walker("alice", &[(0.0, 2.0, 6.0), (12.0, 10.0, 6.5), (14.0, 10.0, 6.5), (26.0, 2.0, 6.0)]);
    let tasks = vec![TaskWindow { task: Task::new(TaskKind::Follow, "alice"), from: None, to: None }];
    let timeline = Timeline::new(vec![alice], tasks).unwrap();
    let mut config = following(Phi::Product);
    config.select.criterion = Criterion::TopScore;
    let band = super::band_of(&config, &Task::new(TaskKind::Follow, "alice"));
    assert_eq!(band, Some((1.0, 2.0)));
    let run = |horizon: Horizon| {
        let params = LiveParams { horizon, ..LiveParams::default() };
        let mut live = Live::new(&g, &cost, config.clone(), params).unwrap();
        let drive = Drive { speed: 1.0, ..Drive::default() };
        let mut pose = Pose2::new(1.0, 6.0, 0.0);
        let mut summary = super::RunSummary::new();
        for k in 0..=260 {
            let s = timeline.at(k as f64 * 0.1).unwrap();
            let tick = live.tick(&s, pose).unwrap();
            if let Ok(goal) = &tick.goal {
                assert!(goal.likelihood >= config.select.threshold, "β admissible at tick {k}");
                assert!(!live.maps().blocked()[goal.area]);
            }
            summary.observe(&tick, &s, pose, band);
            if let (Some(p), Ok(goal)) = (&tick.path, &tick.goal) {
                pose = drive.advance(&g, p, pose, goal.pose.heading, 0.1);
            }
        }
        summary.figures(band)
    };
    let now = run(Horizon::default());
    let ahead = run(Horizon::ahead(2.5));
    assert!(now.goal_switches > 10, "{now:?}");
    assert!((ahead.goal_switches as f64) <= 0.5 * now.goal_switches as f64, "{ahead:?} against {now:?}");
    assert!(ahead.mean_goal_lifetime_s > 1.5 * now.mean_goal_lifetime_s);
    assert_eq!(ahead.ticks_with_goal, now.ticks_with_goal);
    assert!(ahead.lowest_goal_likelihood >= Some(config.select.threshold as f64));
    let (r_now, r_ahead) = (now.robot_band_error_m.unwrap(), ahead.robot_band_error_m.unwrap());
    assert!(r_ahead <= r_now + 0.1, "robot {r_ahead} against {r_now}");
    // Knowing the robot's speed (as `stam play` does): as few switches, the robot no farther
    // from the band than without a horizon.
    let timed = run(Horizon { robot_speed: Some(1.0), ..Horizon::ahead(2.5) });
    // The figures of docs/benchmarks.md (`cargo test --release --lib goals_chosen_ahead --
    // --nocapture`).
    for (rule, f) in [("no horizon", &now), ("longest lasting", &ahead), ("time at β", &timed)] {
        eprintln!(
            "{rule}: {} switches, robot {:?} m outside the band",
            f.goal_switches, f.robot_band_error_m
        );
    }
    assert!((timed.goal_switches as f64) <= 0.5 * now.goal_switches as f64, "{timed:?}");
    assert!(timed.robot_band_error_m.unwrap() <= r_now, "{timed:?} against {now:?}");
    assert!(timed.lowest_goal_likelihood >= Some(config.select.threshold as f64));
    // Off is the loop without a horizon: the same β, tick for tick, as before horizons existed
    // (the defaults of LiveParams).
    assert!(!LiveParams::default().horizon.is_on());
}

#[test]
fn a_patrol_goes_only_where_no_camera_watches_and_sees_it_all() {
    // A 10 m × 6 m room, a camera in the west half looking west: the patrol's goals are all in
    // the part it does not watch, and the robot sees all of that part.
    let row = ".".repeat(100);
    let rows: Vec<&str> = (0..60).map(|_| row.as_str()).collect();
    let g = GridSpace::from_ascii(&rows, 0.1, Point2::new(0.0, 0.0), ".", "").unwrap();
    let cost = costmap(&g, &Inflation::new(0.1, 0.3, 10.0).unwrap()).to_vec();
    let cam = crate::state::Sensor {
        id: "cam".into(),
        pose: Pose2::new(5.0, 3.0, std::f64::consts::PI),
        fov: std::f64::consts::PI,
        range: 20.0,
    };
    let task = Task::new(TaskKind::Patrol, "room");
    let mut base = Config::new(Vec::new());
    base.phi = crate::compose::Phi::WeightedGeometricMean(Vec::new());
    let mut live =
        Live::with_tasks(&g, &cost, crate::tasks::TaskLayers::new(base), LiveParams::default()).unwrap();
    let drive = crate::live::Drive::default();
    let mut robot = Pose2::new(9.0, 3.0, 0.0);
    let mut goals = 0;
    for k in 0..600 {
        let state = WorldState::new(k as f64 * 0.1, vec![], vec![task.clone()])
            .unwrap()
            .with_sensors(vec![cam.clone()].into());
        let tick = live.tick(&state, robot).unwrap();
        if let Ok(goal) = &tick.goal {
            goals += 1;
            assert!(goal.pose.x > 5.0 - 1e-9, "β at {:?} is watched", goal.pose);
            if let Some(p) = &tick.path {
                robot = drive.advance(&g, p, robot, goal.pose.heading, 0.1);
            }
        }
    }
    assert!(goals > 100, "{goals} ticks with a goal");
    let sight = live.sight().expect("a patrol keeps what it saw");
    let east: Vec<usize> = (0..g.len()).filter(|&a| g.centre(a).x > 5.05).collect();
    let seen = east.iter().filter(|&&a| sight.ever(a)).count();
    assert!(seen as f64 > 0.99 * east.len() as f64, "{seen} of {}", east.len());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    /// A first tick composes only where the layers wrote (the region of interest and the
    /// constraints' supports): its maps equal, bit for bit, the definition evaluated at every
    /// area: A_E = φ(A_E^1 … A_E^n), m = λ(1 − cost) + (1 − λ)·A_E, blocked where lethal or
    /// cropped.
    #[test]
    fn a_first_tick_equals_the_maps_evaluated_everywhere(
        alice in (1.5f64..10.5, 1.5f64..6.5, -3.1f64..3.1),
        bob in (1.5f64..10.5, 1.5f64..6.5),
        product in proptest::bool::ANY,
    ) {
        let g = room();
        let cost = costmap(&g, &Inflation::new(0.15, 0.5, 8.0).unwrap());
        let phi = if product { Phi::Product } else { Phi::WeightedGeometricMean(vec![1.0, 0.5, 1.0, 1.0]) };
        let config = following(phi);
        let people = vec![
            Entity::new("alice", EntityKind::Person, Pose2::new(alice.0, alice.1, alice.2)),
            Entity::new("bob", EntityKind::Person, Pose2::new(bob.0, bob.1, 0.0)),
        ];
        let state = WorldState::new(0.0, people, vec![Task::new(TaskKind::Follow, "alice")]).unwrap();
        let mut live = Live::new(&g, &cost, config.clone(), LiveParams::default()).unwrap();
        live.tick(&state, Pose2::new(5.0, 6.5, 0.0)).unwrap();
        let task = state.primary().unwrap().clone();
        let layers: Vec<_> = config
            .layers
            .iter()
            .map(|l| {
                let ctx = Context { space: &g, state: &state, task: l.task_or(&task) };
                crate::affordance::evaluate(&*l.affordance, &ctx).unwrap()
            })
            .collect();
        let maps = live.maps();
        let lambda = config.lambda as f32;
        for a in 0..g.len() {
            let values: Vec<f32> = layers.iter().map(|m| m[a]).collect();
            let composed = config.phi.combine(&values, config.unknown);
            let cropped = config.layers.iter().zip(&values).any(|(l, &v)| l.crop_below.is_some_and(|c| v < c));
            prop_assert_eq!(maps.composed()[a].to_bits(), composed.to_bits(), "A_E at {}", a);
            prop_assert_eq!(maps.gain()[a].to_bits(), crate::gain::gain_at(cost[a], composed, lambda).to_bits(), "m at {}", a);
            prop_assert_eq!(maps.blocked()[a], crate::space::is_lethal(cost[a]) || cropped, "blocked at {}", a);
        }
    }
}
