//! `stam ros` over DDS, with an in-process ros2-client peer: a map, TF and a walking person in;
//! β, the path, A_E and the keepout filter out; bad messages skipped. Opens DDS participants, so
//! it is `#[ignore]`d and `.ci/run` runs it inside `../shared/tools/loopback-netns.sh` (only
//! loopback: no packet leaves the machine).

use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{Context, ContextOptions, MessageTypeName, Name, Node, NodeName, NodeOptions, QosProfile};
use stam::formats::msg;
use std::time::{Duration, Instant};

fn latched() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(Durability::TransientLocal)
        .history(History::KeepLast { depth: 1 })
}

fn reliable() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
}

fn publisher<T: serde::Serialize>(
    node: &mut Node,
    topic: &str,
    ty: (&str, &str),
    qos: &QosProfile,
) -> ros2_client::Publisher<T> {
    let t = node
        .create_topic(&Name::parse(topic).expect("name"), MessageTypeName::new(ty.0, ty.1), qos)
        .expect("topic");
    node.create_publisher::<T>(&t, None).expect("publisher")
}

fn subscription<T: 'static>(
    node: &mut Node,
    topic: &str,
    ty: (&str, &str),
    qos: &QosProfile,
) -> ros2_client::Subscription<T> {
    let t = node
        .create_topic(&Name::parse(topic).expect("name"), MessageTypeName::new(ty.0, ty.1), qos)
        .expect("topic");
    node.create_subscription::<T>(&t, None).expect("subscription")
}

fn transform(parent: &str, child: &str, x: f64, y: f64, yaw: f64) -> msg::TransformStamped {
    msg::TransformStamped {
        header: msg::Header { frame_id: parent.into(), ..Default::default() },
        child_frame_id: child.into(),
        transform: msg::Transform {
            translation: msg::Vector3 { x, y, z: 0.0 },
            rotation: msg::Quaternion::from_yaw(yaw),
        },
    }
}

/// `stam ros ARGS` from the crate's folder, its output piped.
fn spawn_node(args: &[&str]) -> std::process::Child {
    std::process::Command::new(env!("CARGO_BIN_EXE_stam"))
        .arg("ros")
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("stam ros starts")
}

fn person(name: &str, x: f64, y: f64, vx: f64) -> msg::Person {
    msg::Person {
        name: name.into(),
        position: msg::Point { x, y, z: 0.0 },
        velocity: msg::Point { x: vx, y: 0.0, z: 0.0 },
        reliability: 1.0,
        ..Default::default()
    }
}

#[test]
#[ignore = "opens a DDS participant: run through ../shared/tools/loopback-netns.sh (.ci/run does)"]
fn the_node_follows_a_person_over_dds_and_skips_bad_input() {
    let domain: u16 = 57;
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let world = stam::world::load(&root.join("worlds/apartment.ron")).expect("world");
    let stam::world::Built::Grid(grid) = &world.spaces[0].1 else { panic!("a grid") };
    let child = spawn_node(&[
        "worlds/apartment.ron",
        "--duration",
        "12",
        "--domain",
        &domain.to_string(),
        "--goal-topic",
        "/goal_pose",
        "--json",
    ]);

    let ctx = Context::with_options(ContextOptions::new().domain_id(domain)).expect("context");
    let mut node = ctx
        .new_node(NodeName::new("/", "peer").expect("name"), NodeOptions::new().enable_rosout(false))
        .expect("node");
    let map_pub =
        publisher::<msg::OccupancyGrid>(&mut node, "/map", ("nav_msgs", "OccupancyGrid"), &latched());
    let tf_pub = publisher::<msg::TfMessage>(&mut node, "/tf", ("tf2_msgs", "TFMessage"), &reliable());
    let tf_static =
        publisher::<msg::TfMessage>(&mut node, "/tf_static", ("tf2_msgs", "TFMessage"), &latched());
    let people_pub = publisher::<msg::People>(&mut node, "/people", ("people_msgs", "People"), &reliable());
    let tasks_pub =
        publisher::<msg::StringMsg>(&mut node, "/stam/tasks", ("std_msgs", "String"), &reliable());
    let goal_sub = subscription::<msg::PoseStamped>(
        &mut node,
        "/goal_pose",
        ("geometry_msgs", "PoseStamped"),
        &reliable(),
    );
    let path_sub =
        subscription::<msg::Path>(&mut node, "/stam/follow_alice/path", ("nav_msgs", "Path"), &latched());
    let composed_sub = subscription::<msg::OccupancyGrid>(
        &mut node,
        "/stam/follow_alice/composed",
        ("nav_msgs", "OccupancyGrid"),
        &latched(),
    );
    let mask_sub = subscription::<msg::OccupancyGrid>(
        &mut node,
        "/stam/keepout_mask",
        ("nav_msgs", "OccupancyGrid"),
        &latched(),
    );
    let info_sub = subscription::<msg::CostmapFilterInfo>(
        &mut node,
        "/stam/costmap_filter_info",
        ("nav2_msgs", "CostmapFilterInfo"),
        &latched(),
    );

    // The apartment's own grid as a map (0 free, 100 occupied), then a broken one.
    let cells: Vec<f32> =
        grid.cells().iter().map(|c| if *c == stam::space::Occupancy::Occupied { 1.0 } else { 0.0 }).collect();
    let map = msg::occupancy_grid(grid, &cells, 0.0, "map");
    let mut broken = map.clone();
    broken.data.truncate(10);
    tf_static
        .publish(msg::TfMessage { transforms: vec![transform("map", "odom", 0.0, 0.0, 0.0)] })
        .expect("tf_static");
    let (mut goals, mut path, mut composed, mut mask, mut info) = (Vec::new(), None, None, None, None);
    let t0 = Instant::now();
    let mut k = 0u32;
    while t0.elapsed() < Duration::from_secs(10) {
        let t = t0.elapsed().as_secs_f64();
        if k == 10 {
            map_pub.publish(broken.clone()).expect("map");
        }
        if k == 15 {
            map_pub.publish(map.clone()).expect("map");
            tasks_pub.publish(msg::StringMsg { data: "[(kind: Follow, target: ".into() }).expect("tasks");
        }
        // The robot stands in the hall; alice walks east through the living room at 0.3 m/s.
        tf_pub
            .publish(msg::TfMessage { transforms: vec![transform("odom", "base_link", 10.5, 6.8, -1.57)] })
            .expect("tf");
        let alice = person("alice", 3.0 + 0.3 * t.min(6.0), 2.6, if t < 6.0 { 0.3 } else { 0.0 });
        let nan = person("ghost", f64::NAN, 0.0, 0.0);
        people_pub
            .publish(msg::People {
                header: msg::Header { frame_id: "map".into(), ..Default::default() },
                people: vec![alice, nan],
            })
            .expect("people");
        while let Ok(Some((g, _))) = goal_sub.take() {
            goals.push((t, g));
        }
        while let Ok(Some((p, _))) = path_sub.take() {
            path = Some(p);
        }
        while let Ok(Some((c, _))) = composed_sub.take() {
            composed = Some(c);
        }
        while let Ok(Some((m, _))) = mask_sub.take() {
            mask = Some(m);
        }
        while let Ok(Some((i, _))) = info_sub.take() {
            info = Some(i);
        }
        k += 1;
        std::thread::sleep(Duration::from_millis(100));
    }
    let out = child.wait_with_output().expect("stam ros ends");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "stam ros: {err}");
    // β: behind alice, at a following distance, in frame map, facing her.
    let (_, last) = goals.last().expect("β arrived on /goal_pose");
    assert_eq!(last.header.frame_id, "map");
    let g = last.pose.position;
    let alice = (3.0 + 0.3 * 6.0, 2.6);
    let d = (g.x - alice.0).hypot(g.y - alice.1);
    assert!((1.0..=2.2).contains(&d), "β {g:?} is {d} m from alice");
    assert!(g.x < alice.0, "β {g:?} is not behind alice");
    assert!(goals.len() < 40, "β is sent when it changes, not every tick ({} times)", goals.len());
    let composed = composed.expect("A_E arrived");
    assert_eq!((composed.info.width, composed.info.height), (map.info.width, map.info.height));
    let path = path.expect("a path arrived");
    let end = path.poses.last().expect("poses").pose;
    assert!((end.position.x - g.x).abs() < 1e-9 && (end.position.y - g.y).abs() < 1e-9, "the path ends at β");
    assert!((end.orientation.yaw() - last.pose.orientation.yaw()).abs() < 1e-6, "and faces as β");
    let info = info.expect("filter info arrived");
    assert_eq!(
        (info.filter_type, info.filter_mask_topic.as_str(), info.base, info.multiplier),
        (0, "/stam/keepout_mask", 0.0, 1.0)
    );
    assert_eq!(mask.expect("the mask arrived").data.len(), map.data.len());
    // Bad input was logged and skipped, never fatal.
    assert!(err.contains("has 10 values; map skipped"), "{err}");
    assert!(err.contains("'ghost': position or velocity not finite"), "{err}");
    assert!(err.contains("/stam/tasks") && err.contains("the previous tasks stay"), "{err}");
    let lines = String::from_utf8_lossy(&out.stdout).lines().count();
    assert!(lines > 20, "{lines} ticks");
}

/// `--robot-speed` and `--grid-rate` are checked before the node opens a participant: exit 2,
/// naming the parameter. Ignored as the DDS tests are, so that a regression that did open one
/// does so inside the loopback namespace (.ci/run).
#[test]
#[ignore = "may open a DDS participant if the check regresses: run through ../shared/tools/loopback-netns.sh (.ci/run does)"]
fn a_bad_robot_speed_is_refused_before_joining_the_graph() {
    let cases = [
        ("--robot-speed", ["0", "-1", "11", "nan"], "robot_speed", "(0, 10]"),
        ("--grid-rate", ["0", "-1", "nan", "1e9"], "grid rate must be", "(0, 1000]"),
    ];
    for (flag, values, what, range) in cases {
        for bad in values {
            let out = std::process::Command::new(env!("CARGO_BIN_EXE_stam"))
                .args(["ros", "worlds/apartment.ron", "--duration", "1", flag, bad])
                .current_dir(env!("CARGO_MANIFEST_DIR"))
                .output()
                .expect("stam ros runs");
            assert_eq!(out.status.code(), Some(2), "{flag} {bad}");
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(err.contains(what) && err.contains(range), "{flag} {bad}: {err}");
            assert!(!err.contains("joining domain"), "refused before joining: {err}");
        }
    }
}

/// `stam play --json` at 10 Hz over `span` seconds from the world's time: every tick's line.
fn play_lines(root: &std::path::Path, world: &str, span: f64) -> Vec<stam::report::TickReport> {
    let w = stam::world::load(&root.join(world)).expect("world");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_stam"))
        .args(["play", world, "--json", "--rate", "10", "--to", &(w.time + span).to_string()])
        .current_dir(root)
        .output()
        .expect("stam play runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    text.lines()
        .filter(|l| !l.contains("\"summary\""))
        .map(|l| serde_json::from_str(l).expect("a tick"))
        .collect()
}

/// One door, one answer: the node, fed over DDS the robot's poses that `stam play` drove and the
/// world's people, and stepped on `/clock` at `stam play`'s tick times, gives the same β at every
/// tick, on every bundled world whose first space is a grid (the patrol among them: places as
/// task targets and fixed sensors reach the node as they reach `stam play`). People who walk a
/// track stay the world's, in both: `people_msgs/Person` carries no heading, so a track's own
/// headings could not go over the wire; people at rest, or moving with a velocity, go over DDS
/// and replace the world's in the node.
#[test]
#[ignore = "opens a DDS participant: run through ../shared/tools/loopback-netns.sh (.ci/run does)"]
fn the_node_on_sim_time_gives_stam_plays_goal_at_every_tick() {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let worlds =
        ["apartment.ron", "apartment-map.ron", "office.ron", "office-day.ron", "patrol.ron", "aruba.ron"];
    for (n, world) in worlds.iter().enumerate() {
        let want = play_lines(&root, &format!("worlds/{world}"), 3.0);
        let w = stam::world::load(&root.join("worlds").join(world)).expect("world");
        let domain = 60 + n as u16;
        let mut child = spawn_node(&[
            &format!("worlds/{world}"),
            "--use-sim-time",
            "--rate",
            "10",
            "--robot-speed",
            "0.5",
            "--duration",
            "60",
            "--domain",
            &domain.to_string(),
            "--json",
        ]);
        let stdout = child.stdout.take().expect("stdout");
        let (tx, rx) = std::sync::mpsc::channel::<stam::report::TickReport>();
        std::thread::spawn(move || {
            use std::io::BufRead;
            for line in std::io::BufReader::new(stdout).lines().map_while(Result::ok) {
                if let Ok(r) = serde_json::from_str(&line) {
                    let _ = tx.send(r);
                }
            }
        });
        let ctx = Context::with_options(ContextOptions::new().domain_id(domain)).expect("context");
        let mut node = ctx
            .new_node(NodeName::new("/", "peer").expect("name"), NodeOptions::new().enable_rosout(false))
            .expect("node");
        let tf_pub = publisher::<msg::TfMessage>(&mut node, "/tf", ("tf2_msgs", "TFMessage"), &reliable());
        let tf_static =
            publisher::<msg::TfMessage>(&mut node, "/tf_static", ("tf2_msgs", "TFMessage"), &latched());
        let people_pub =
            publisher::<msg::People>(&mut node, "/people", ("people_msgs", "People"), &reliable());
        let clock_pub = publisher::<msg::Clock>(&mut node, "/clock", ("rosgraph_msgs", "Clock"), &reliable());
        let cost_sub = subscription::<msg::OccupancyGrid>(
            &mut node,
            "/stam/cost",
            ("nav_msgs", "OccupancyGrid"),
            &latched(),
        );
        tf_static
            .publish(msg::TfMessage { transforms: vec![transform("map", "odom", 0.0, 0.0, 0.0)] })
            .expect("tf_static");
        // What goes over the wire at tick k: the robot where `stam play` had it, and the people
        // of the world that walk no track.
        let send = |k: usize| {
            let r = want[k].robot;
            tf_pub
                .publish(msg::TfMessage {
                    transforms: vec![transform("odom", "base_link", r.x, r.y, r.heading)],
                })
                .expect("tf");
            let state = w.timeline.at(want[k].t).expect("state");
            let walking: Vec<&str> = w
                .timeline
                .actors()
                .iter()
                .filter(|a| a.track.is_some())
                .map(|a| a.entity.id.as_str())
                .collect();
            let people = state
                .entities()
                .iter()
                .filter(|e| e.kind == stam::state::EntityKind::Person && !walking.contains(&e.id.as_str()))
                .map(|e| msg::Person {
                    name: e.id.clone(),
                    position: msg::Point { x: e.pose.x, y: e.pose.y, z: 0.0 },
                    velocity: msg::Point { x: e.velocity.x, y: e.velocity.y, z: 0.0 },
                    reliability: 1.0,
                    ..Default::default()
                })
                .collect();
            people_pub
                .publish(msg::People {
                    header: msg::Header { frame_id: "map".into(), ..Default::default() },
                    people,
                })
                .expect("people");
        };
        // The node is up once its latched cost map arrives; a second more of inputs lets every
        // endpoint match before the first tick.
        let t0 = Instant::now();
        while cost_sub.take().ok().flatten().is_none() {
            assert!(t0.elapsed() < Duration::from_secs(20), "{world}: the node's /stam/cost never came");
            std::thread::sleep(Duration::from_millis(50));
        }
        for _ in 0..10 {
            send(0);
            std::thread::sleep(Duration::from_millis(100));
        }
        let mut got = Vec::new();
        for (k, line) in want.iter().enumerate() {
            send(k);
            std::thread::sleep(Duration::from_millis(60));
            let clock = msg::Clock { clock: msg::Time::from_seconds(line.t) };
            // Sent again until the node ticks (the first one may meet no matched reader).
            let tick = loop {
                clock_pub.publish(clock).expect("clock");
                match rx.recv_timeout(Duration::from_millis(500)) {
                    Ok(r) => break r,
                    Err(_) => assert!(
                        got.len() == k && t0.elapsed() < Duration::from_secs(60),
                        "{world}: no tick at t = {}",
                        line.t
                    ),
                }
            };
            got.push(tick);
        }
        // The clock jumps back to the first tick (a looped bag): the node starts afresh, so its
        // β there is `stam play`'s first again.
        if n == 0 {
            send(0);
            std::thread::sleep(Duration::from_millis(60));
            clock_pub.publish(msg::Clock { clock: msg::Time::from_seconds(want[0].t) }).expect("clock");
            let again = rx.recv_timeout(Duration::from_secs(5)).expect("a tick after the clock jumped back");
            assert!((again.t - want[0].t).abs() < 1e-6 && again.goal == want[0].goal, "{again:?}");
        }
        let _ = child.kill();
        let out = child.wait_with_output().expect("stam ros ends");
        let err = String::from_utf8_lossy(&out.stderr);
        if n == 0 {
            assert!(err.contains("/clock jumped back"), "{err}");
        }
        for (a, b) in want.iter().zip(&got) {
            assert!((a.t - b.t).abs() < 1e-6, "{world}: tick at t = {} met t = {}\n{err}", a.t, b.t);
            let same = match (a.goal, b.goal) {
                (Some(p), Some(q)) => {
                    (p.x - q.x).abs() < 1e-9
                        && (p.y - q.y).abs() < 1e-9
                        && (p.heading - q.heading).abs() < 1e-6
                }
                (None, None) => true,
                _ => false,
            };
            assert!(
                same,
                "{world} at t = {}: stam play β {:?}, the node β {:?} ({:?})\n{err}",
                a.t, a.goal, b.goal, b.reason
            );
        }
        assert!(got.iter().all(|r| r.goal.is_some()), "{world}: a tick without β");
    }
}
