//! One behaviour through every door: the command line is a loop over the library's players
//! (the same ticks, line for line, on every bundled world), and `stam run --bag` and
//! `stam play --bag` write the topic tree the library's `TopicTree` writes (the ROS 2 node is
//! its other sink: tests/all/ros2.rs; Python: python/tests/test_world.py).

use stam::formats::topics::{Changes, Frame, MapsOf, TopicTree, Topics};
use stam::live::{PlayOptions, Schedule};
use stam::report::{SummaryLine, TeamTickReport, TickReport};
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn stam(args: &[&str]) -> String {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_stam"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("stam runs");
    assert!(out.status.success(), "stam {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn stam_json(args: &[&str]) -> Vec<serde_json::Value> {
    stam(args).lines().map(|l| serde_json::from_str(l).expect("JSON")).collect()
}

/// Whether two records agree: the same keys and values, numbers within 1e-9 (the command line
/// and this test build the library with other optimisation levels, which may round a driven
/// robot's heading in the last bit).
fn agree(a: &serde_json::Value, b: &serde_json::Value) -> bool {
    use serde_json::Value;
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => match (x.as_f64(), y.as_f64()) {
            (Some(x), Some(y)) => (x - y).abs() <= 1e-9 * x.abs().max(1.0),
            _ => x == y,
        },
        (Value::Object(x), Value::Object(y)) => {
            x.len() == y.len() && x.iter().all(|(k, v)| y.get(k).is_some_and(|w| agree(v, w)))
        }
        (Value::Array(x), Value::Array(y)) => x.len() == y.len() && x.iter().zip(y).all(|(v, w)| agree(v, w)),
        _ => a == b,
    }
}

/// A record without its wall-clock fields.
fn untimed(mut v: serde_json::Value) -> serde_json::Value {
    match &mut v {
        serde_json::Value::Object(m) => {
            m.remove("ms");
            m.remove("stages_ms");
            for x in m.values_mut() {
                *x = untimed(x.take());
            }
        }
        serde_json::Value::Array(a) => {
            for x in a.iter_mut() {
                *x = untimed(x.take());
            }
        }
        _ => {}
    }
    v
}

#[test]
fn stam_play_is_the_librarys_player_line_for_line_on_every_bundled_world() {
    let mut worlds: Vec<PathBuf> = std::fs::read_dir(root().join("worlds"))
        .expect("worlds/")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    worlds.sort();
    assert!(worlds.len() >= 8, "{worlds:?}");
    for path in &worlds {
        let w = stam::world::load(path).expect("world");
        let to = (w.time + 2.0).to_string();
        let file = path.to_string_lossy().into_owned();
        let lines = stam_json(&["play", &file, "--json", "--rate", "10", "--to", &to]);
        let schedule = Schedule::over(&w.timeline, w.time, None, Some(w.time + 2.0), 10.0).expect("schedule");
        let options = PlayOptions::default();
        let areas = w.spaces[0].1.space().len();
        let mut want = Vec::new();
        if w.team.len() > 1 {
            let mut p = w.team_player(0, &options, schedule.dt()).expect("team player");
            for k in 0..schedule.ticks {
                let step = p.step(schedule.time(k)).expect("step");
                let r = TeamTickReport::of(p.ids(), &step.tick, areas, &step.poses);
                want.push(serde_json::to_value(r).expect("JSON"));
            }
            want.push(serde_json::to_value(SummaryLine::new(p.figures())).expect("JSON"));
        } else {
            let mut p = w.player(0, &options, schedule.dt()).expect("player");
            for k in 0..schedule.ticks {
                let step = p.step(schedule.time(k)).expect("step");
                want.push(serde_json::to_value(TickReport::of(&step.tick, areas, step.robot)).expect("JSON"));
            }
            want.push(serde_json::to_value(SummaryLine::new(p.figures())).expect("JSON"));
        }
        assert_eq!(lines.len(), want.len(), "{file}");
        for (k, (got, want)) in lines.into_iter().zip(want).enumerate() {
            let (got, want) = (untimed(got), untimed(want));
            assert!(agree(&got, &want), "{file}, line {k}:\n{got}\n{want}");
        }
    }
}

/// The topics of a bag, with their types and message counts.
fn bag_topics(path: &std::path::Path) -> Vec<(String, String, usize)> {
    stam::formats::bag::topics(&std::fs::read(path).expect("the bag")).expect("an MCAP file")
}

#[test]
fn run_and_play_bags_hold_the_topic_tree() {
    let dir = std::env::temp_dir().join(format!("stam-doors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a folder");
    let (run_bag, play_bag) = (dir.join("run.mcap"), dir.join("play.mcap"));
    let world = "worlds/apartment.ron";
    stam(&["run", world, "--bag", &run_bag.to_string_lossy()]);
    stam(&["play", world, "--to", "1", "--rate", "10", "--bag", &play_bag.to_string_lossy()]);
    let w = stam::world::load(&root().join(world)).expect("world");
    let stam::world::Built::Grid(grid) = &w.spaces[0].1 else { panic!("a grid") };
    let cost = &w.spaces[0].2;
    // `stam run`: one tick, every layer too.
    let out = w.tick(0).expect("a tick");
    let primary = w.state.primary().expect("a task");
    let mut tree = TopicTree::new("map", true);
    let mut sink = Topics::default();
    tree.map(&mut sink, w.time, grid, cost).expect("no error");
    let frame = Frame {
        t: w.time,
        task: Some(primary),
        robot: w.robot,
        goal: out.goal.as_ref().ok().map(|g| g.pose),
        path: out.path.as_ref().map(|p| p.areas.as_slice()),
        config: &w.config,
        maps: MapsOf::Once(&out),
        changes: Changes::ALL,
    };
    tree.tick(&mut sink, grid, &frame).expect("no error");
    let got: Vec<String> = bag_topics(&run_bag).into_iter().map(|(t, ..)| t).collect();
    assert_eq!(got, sink.0, "stam run --bag writes the tree");
    for t in ["/stam/cost", "/stam/costmap_filter_info", "/stam/robot", "/stam/keepout_mask"] {
        assert!(got.iter().any(|g| g == t), "{t} in {got:?}");
    }
    assert!(got.iter().any(|g| g == "/stam/follow_alice/affordance/follow_distance"), "{got:?}");
    // `stam play`: the player's steps, what changed.
    let schedule = Schedule::new(w.time, 1.0, 10.0).expect("schedule");
    let mut player = w.player(0, &PlayOptions::default(), schedule.dt()).expect("player");
    let mut tree = TopicTree::new("map", false);
    let mut sink = Topics::default();
    for k in 0..schedule.ticks {
        let step = player.step(schedule.time(k)).expect("step");
        if k == 0 {
            tree.map(&mut sink, step.tick.t, grid, cost).expect("no error");
        }
        tree.tick(&mut sink, grid, &step.frame(player.live())).expect("no error");
    }
    let mut counts: Vec<(String, usize)> = Vec::new();
    for t in &sink.0 {
        match counts.iter_mut().find(|(n, _)| n == t) {
            Some(c) => c.1 += 1,
            None => counts.push((t.clone(), 1)),
        }
    }
    let play = bag_topics(&play_bag);
    let got: Vec<(String, usize)> = play.iter().map(|(t, _, n)| (t.clone(), *n)).collect();
    assert_eq!(got, counts, "stam play --bag writes the tree, on the same changes");
    assert!(counts.iter().any(|(t, n)| t == "/stam/robot" && *n == schedule.ticks), "the robot every tick");
    let types: Vec<(&str, &str)> = play.iter().map(|(t, ty, _)| (t.as_str(), ty.as_str())).collect();
    assert!(types.contains(&("/stam/costmap_filter_info", "nav2_msgs/msg/CostmapFilterInfo")), "{types:?}");
    assert!(types.contains(&("/stam/follow_alice/path", "nav_msgs/msg/Path")), "{types:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
