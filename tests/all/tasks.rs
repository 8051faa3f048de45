//! The set of tasks {τ(t)}: several tasks composed into one A_E, one β for the primary task.

use proptest::prelude::*;
use stam::prelude::*;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// A 12 m × 8 m walled room at 0.1 m.
fn room() -> GridSpace {
    let rows: Vec<String> = (0..80)
        .map(|r| (0..120).map(|c| if r == 0 || r == 79 || c == 0 || c == 119 { '#' } else { '.' }).collect())
        .collect();
    let refs: Vec<&str> = rows.iter().map(String::as_str).collect();
    GridSpace::from_ascii(&refs, 0.1, Point2::default(), ".", "").expect("room")
}

/// The tasks' defaults, composed by a weighted geometric mean.
fn defaults() -> TaskLayers {
    let mut base = Config::new(Vec::new());
    base.phi = Phi::WeightedGeometricMean(Vec::new());
    TaskLayers::new(base)
}

/// β for `tasks` (the first primary) with alice and bob where given.
fn goal_for(
    g: &GridSpace,
    cost: &[f32],
    people: &[Entity],
    tasks: Vec<Task>,
    robot: Pose2,
) -> Option<stam::select::Goal> {
    let state = WorldState::new(0.0, people.to_vec(), tasks).expect("state");
    let config = defaults().config_for(state.tasks()).expect("config");
    let primary = state.primary().expect("a task").clone();
    let out = Stam::new(config).expect("stam").tick(g, cost, &state, &primary, robot).expect("tick");
    out.goal.ok()
}

/// The bearing of `p` seen from `from`, relative to `heading`, in [0, π].
fn off_heading(from: Pose2, heading: f64, p: Point2) -> f64 {
    let a = (p.y - from.y).atan2(p.x - from.x) - heading;
    a.sin().atan2(a.cos()).abs()
}

fn cost(g: &GridSpace) -> Vec<f32> {
    costmap(g, &Inflation::new(0.15, 0.5, 8.0).expect("inflation")).to_vec()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    /// Follow alice while avoiding bob: β is behind alice at a following distance and beyond
    /// bob's keep-away distance; with bob standing where the robot would have stood, β moves.
    #[test]
    fn follow_alice_avoid_bob_goes_behind_alice_and_away_from_bob(
        ax in 4.0f64..8.0, ay in 3.0f64..5.0, heading in -PI..PI,
        bx in 1.0f64..11.0, by in 1.0f64..7.0,
    ) {
        let g = room();
        let c = cost(&g);
        let robot = Pose2::new(1.0, 1.0, 0.0);
        let alice = Entity::new("alice", EntityKind::Person, Pose2::new(ax, ay, heading));
        let follow = Task::new(TaskKind::Follow, "alice");
        let avoid = Task::new(TaskKind::Avoid, "bob");
        let bob_at = |x: f64, y: f64| Entity::new("bob", EntityKind::Person, Pose2::new(x, y, 0.0));
        let check = |goal: &stam::select::Goal, bob: Point2| -> Result<(), TestCaseError> {
            let p = goal.pose.position();
            let d = p.dist(alice.pose.position());
            prop_assert!(p.dist(bob) > 1.2, "β {:?} is {} m from bob at {:?}", p, p.dist(bob), bob);
            prop_assert!((1.2 - 0.6..=2.0 + 0.6).contains(&d), "β {} m from alice", d);
            // Inside the behind sector with its soft edge (±(0.6 + 1.2) rad of behind).
            prop_assert!(off_heading(alice.pose, heading, p) > PI - 1.8, "β {:?} is not behind alice", p);
            Ok(())
        };
        let people = [alice.clone(), bob_at(bx, by)];
        if let Some(goal) = goal_for(&g, &c, &people, vec![follow.clone().primary(), avoid.clone()], robot) {
            check(&goal, Point2::new(bx, by))?;
        }
        // Where the robot goes with bob far away; then bob steps there.
        let far = [alice.clone(), bob_at(0.6, 7.4)];
        let alone = goal_for(&g, &c, &far, vec![follow.clone().primary(), avoid.clone()], robot);
        prop_assume!(alone.is_some());
        let spot = alone.map(|g| g.pose.position()).unwrap_or_default();
        let near = [alice.clone(), bob_at(spot.x, spot.y)];
        if let Some(moved) = goal_for(&g, &c, &near, vec![follow.primary(), avoid], robot) {
            prop_assert!(moved.pose.position().dist(spot) > 1.2, "β stayed at bob's feet");
            check(&moved, spot)?;
        }
    }

    /// An avoid task alone never chooses a goal within its keep-away distance.
    #[test]
    fn avoid_alone_never_goes_near(bx in 1.0f64..11.0, by in 1.0f64..7.0, rx in 1.0f64..11.0, ry in 1.0f64..7.0) {
        let g = room();
        let c = cost(&g);
        let bob = Entity::new("bob", EntityKind::Person, Pose2::new(bx, by, 0.0));
        let goal = goal_for(&g, &c, &[bob], vec![Task::new(TaskKind::Avoid, "bob")], Pose2::new(rx, ry, 0.0));
        if let Some(goal) = goal {
            prop_assert!(goal.pose.position().dist(Point2::new(bx, by)) > 1.2, "{:?}", goal);
        }
    }
}

/// An approach task's defaults: within reach, in front of the person, facing her.
#[test]
fn approach_goes_in_front_within_reach_facing_the_person() {
    let g = room();
    let c = cost(&g);
    for heading in [0.0, 1.0, -2.5, PI] {
        let carol = Entity::new("carol", EntityKind::Person, Pose2::new(6.0, 4.0, heading));
        let goal = goal_for(
            &g,
            &c,
            std::slice::from_ref(&carol),
            vec![Task::new(TaskKind::Approach, "carol")],
            Pose2::new(1.0, 1.0, 0.0),
        )
        .expect("a goal");
        let p = goal.pose.position();
        let d = p.dist(carol.pose.position());
        assert!((0.8 - 0.5..=1.2 + 0.5).contains(&d), "heading {heading}: {d} m");
        assert!(off_heading(carol.pose, heading, p) < 0.6 + 0.9, "heading {heading}: β {p:?} not in front");
        let facing = (carol.pose.y - p.y).atan2(carol.pose.x - p.x);
        assert!((goal.pose.heading - facing).abs() < 1e-9, "β faces carol");
    }
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The apartment with its tasks replaced by `tasks`.
fn apartment_with(tasks: &str) -> stam::world::World {
    let path = root().join("worlds/apartment.ron");
    let text = std::fs::read_to_string(&path).expect("apartment");
    let text = text.replace(r#"tasks: [(kind: Follow, target: "alice")],"#, tasks);
    stam::world::parse(&text, &path).expect("world")
}

/// The issue's case, as a new user writes it: following alice while avoiding bob is one map,
/// one β behind alice and away from bob; avoiding alice alone does not go to her.
#[test]
fn the_apartment_composes_follow_alice_and_avoid_bob() {
    let alone = apartment_with(r#"tasks: [(kind: Follow, target: "alice")],"#).tick(0).expect("tick");
    let w = apartment_with(
        r#"tasks: [(kind: Follow, target: "alice", primary: true), (kind: Avoid, target: "bob")],"#,
    );
    assert_eq!(w.config.layers.len(), 5, "the world's four for alice, the keep-away for bob");
    let o = w.tick(0).expect("tick");
    let pos = |id: &str| w.state.entity(id).expect("entity").pose.position();
    let goal = o.goal.expect("a goal");
    assert!(goal.pose.x < pos("alice").x, "behind alice: {goal:?}");
    assert!(goal.pose.position().dist(pos("bob")) > 1.2);
    // Bob's keep-away layer scores near him 0, and the set's A_E too.
    let bob_area = w.spaces[0].1.space().locate(pos("bob")).expect("bob's cell");
    assert_eq!(o.layers[4].1[bob_area], 0.0);
    assert_eq!(o.composed[bob_area], 0.0);
    assert!(o.blocked[bob_area], "the keep-away zone is cropped");
    // The follow layers alone were not changed by the set.
    for (a, b) in alone.layers.iter().zip(&o.layers) {
        assert!(
            a.1.iter().zip(b.1.iter()).all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()))
        );
    }
}

/// Avoiding alice with the world's following layers would go to her: the world is refused at
/// the task, with what to do instead; with a keep-away layer of its own it stays away.
#[test]
fn an_avoid_task_made_of_a_distance_band_is_refused() {
    let path = root().join("worlds/apartment.ron");
    let text = std::fs::read_to_string(&path).expect("apartment");
    let avoid = text.replace(
        r#"tasks: [(kind: Follow, target: "alice")],"#,
        r#"tasks: [(kind: Avoid, target: "alice")],"#,
    );
    let e = stam::world::parse(&avoid, &path).err().expect("refused");
    assert!(e.to_string().contains("avoid task made of it goes to the person"), "{e}");
    assert!(e.line > 0, "{e}");
    let own = avoid.replace(
        r#"tasks: [(kind: Avoid, target: "alice")],"#,
        r#"tasks: [(kind: Avoid, target: "alice", layers: Some([(signature: "away", crop_below: Some(0.01))]))],"#,
    ).replace(r#"library: {"#, r#"library: { "away": KeepAway((distance: 1.5, soft: 1.0)),"#);
    let w = stam::world::parse(&own, &path).expect("world");
    let g = w.tick(0).expect("tick").goal.expect("a goal");
    let alice = w.state.entity("alice").expect("alice").pose.position();
    assert!(g.pose.position().dist(alice) > 1.5, "avoid alice went to her: {g:?}");
}

/// In the hospital, approaching the patient (from t = 30 s) scores the corridor place in front
/// of her, not behind her.
#[test]
fn the_hospital_approaches_the_patient_from_the_front() {
    let mut w = stam::world::load(&root().join("worlds/hospital.ron")).expect("hospital");
    w.set_time(40.0).expect("time");
    assert_eq!(w.state.tasks().len(), 1);
    assert_eq!(w.state.primary().map(|t| t.kind), Some(TaskKind::Approach));
    let o = w.tick(0).expect("tick");
    let patient = w.state.entity("patient").expect("patient").pose;
    let goal = o.goal.expect("a goal");
    assert!(off_heading(patient, patient.heading, goal.pose.position()) < PI / 2.0, "{goal:?}");
    assert_eq!(w.spaces[0].1.space().label(goal.area), Some("corridor"));
}

/// `stam check` names each task's layers and where they come from; `stam run` reports the set.
#[test]
fn check_and_run_report_the_set() {
    let dir = std::env::temp_dir().join(format!("stam-tasks-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let text = std::fs::read_to_string(root().join("worlds/apartment.ron")).expect("apartment").replace(
        r#"tasks: [(kind: Follow, target: "alice")],"#,
        r#"tasks: [(kind: Follow, target: "alice", primary: true), (kind: Avoid, target: "bob")],"#,
    );
    let file = dir.join("apartment-two.ron");
    std::fs::write(&file, text).expect("write");
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_stam"))
            .args(args)
            .current_dir(Path::new(&root()))
            .output()
            .expect("runs")
    };
    let f = file.to_str().expect("utf8");
    let out = run(&["check", f]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(text.contains("task follow-alice (always, primary): 4 layers from the shared layers"), "{text}");
    assert!(text.contains("task avoid-bob (always): 1 layer from the defaults of Avoid"), "{text}");
    let out = run(&["run", f, "--json", "--out", dir.to_str().expect("utf8")]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(v["runs"].as_array().map(Vec::len), Some(1), "one run for the set");
    assert_eq!(v["tasks"][1]["id"], "avoid-bob");
    assert_eq!(v["tasks"][1]["layers"][0], "keep-away");
    assert!(v["goal"]["distance_to_task_targets"]["avoid-bob"].as_f64().is_some_and(|d| d > 1.2));
    assert!(dir.join("apartment-alice-grid-avoid-bob.keep-away.png").exists());
    // The path ends at β, facing the way β faces.
    let poses = v["path"]["poses"].as_array().expect("poses");
    let last = poses.last().expect("a pose");
    assert!(
        (last[2].as_f64().expect("heading") - v["goal"]["heading"].as_f64().expect("heading")).abs() < 1e-12
    );
    std::fs::remove_dir_all(&dir).ok();
}
