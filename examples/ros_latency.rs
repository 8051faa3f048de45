//! The live node's latency and CPU on nav2's warehouse map (1006 × 1674 cells at 3 cm), measured
//! by a ros2-client peer in the same run:
//!
//! - **latency**: the person jumps between two spots 6 m apart at every `/people` message
//!   (10 Hz), so every message makes a new β; the time from publishing the message to receiving
//!   the β it caused on `/goal_pose`, after 20 warm-up messages;
//! - **CPU**: the person walks at 0.8 m/s, reported at 10 Hz, for 20 s; the node's user + system
//!   time over that span (from `/proc/<pid>/stat`), as a fraction of one core.
//!
//! Opens DDS participants: run inside the loopback-only namespace, with the release binary
//! built with the feature:
//!
//! ```sh
//! cargo build --release --features ros2
//! ../shared/tools/loopback-netns.sh cargo run --release --features ros2 --example ros_latency
//! ```

use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{Context, ContextOptions, MessageTypeName, Name, NodeName, NodeOptions, QosProfile};
use stam::formats::msg;
use std::time::{Duration, Instant};

fn qos(latched: bool) -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(if latched { Durability::TransientLocal } else { Durability::Volatile })
        .history(History::KeepLast { depth: if latched { 1 } else { 10 } })
}

fn people(x: f64, y: f64, vy: f64) -> msg::People {
    msg::People {
        header: msg::Header { frame_id: "map".into(), ..Default::default() },
        people: vec![msg::Person {
            name: "alice".into(),
            position: msg::Point { x, y, z: 0.0 },
            velocity: msg::Point { x: 0.0, y: vy, z: 0.0 },
            reliability: 1.0,
            ..Default::default()
        }],
    }
}

/// User + system CPU seconds of a process.
fn cpu(pid: u32) -> f64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap_or_default();
    let after = stat.rsplit_once(')').map(|(_, r)| r).unwrap_or("");
    let f: Vec<&str> = after.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (ticks(11) + ticks(12)) / 100.0
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() { f64::NAN } else { v[v.len() / 2] }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let bin = std::env::var("STAM_BIN")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|_| root.join("target/release/stam"));
    let domain = 71u16;
    let mut child = std::process::Command::new(&bin)
        .args([
            "ros",
            "benches/worlds/warehouse.ron",
            "--domain",
            &domain.to_string(),
            "--goal-topic",
            "/goal_pose",
            "--duration",
            "75",
        ])
        .current_dir(&root)
        .stderr(std::process::Stdio::null())
        .spawn()?;
    let ctx = Context::with_options(ContextOptions::new().domain_id(domain))?;
    let mut node =
        ctx.new_node(NodeName::new("/", "latency_peer")?, NodeOptions::new().enable_rosout(false))?;
    let topic = |node: &mut ros2_client::Node, name: &str, pkg: &str, ty: &str, latched: bool| {
        node.create_topic(&Name::parse(name).expect("name"), MessageTypeName::new(pkg, ty), &qos(latched))
    };
    let tf_t = topic(&mut node, "/tf_static", "tf2_msgs", "TFMessage", true)?;
    let tf = node.create_publisher::<msg::TfMessage>(&tf_t, None)?;
    let people_t = topic(&mut node, "/people", "people_msgs", "People", false)?;
    let people_pub = node.create_publisher::<msg::People>(&people_t, None)?;
    let goal_t = topic(&mut node, "/goal_pose", "geometry_msgs", "PoseStamped", false)?;
    let goals = node.create_subscription::<msg::PoseStamped>(&goal_t, None)?;
    let t = |parent: &str, child: &str, x: f64, y: f64, yaw: f64| msg::TransformStamped {
        header: msg::Header { frame_id: parent.into(), ..Default::default() },
        child_frame_id: child.into(),
        transform: msg::Transform {
            translation: msg::Vector3 { x, y, z: 0.0 },
            rotation: msg::Quaternion::from_yaw(yaw),
        },
    };
    tf.publish(msg::TfMessage {
        transforms: vec![t("map", "odom", 0.0, 0.0, 0.0), t("odom", "base_link", 0.0, -10.0, 1.57)],
    })?;
    // The node loads the 1.7 M-cell map and its cost map first.
    std::thread::sleep(Duration::from_secs(8));
    while goals.take()?.is_some() {}

    // Latency: jumps between (0, 0) and (0, 6), each a new β near it.
    let spots = [(0.0, 0.0), (0.0, 6.0)];
    let mut latencies = Vec::new();
    let mut missed = 0;
    for k in 0..120 {
        let (x, y) = spots[k % 2];
        let sent = Instant::now();
        people_pub.publish(people(x, y, 0.0))?;
        let mut got = None;
        while sent.elapsed() < Duration::from_millis(100) {
            while let Some((g, _)) = goals.take()? {
                let p = g.pose.position;
                if (p.x - x).hypot(p.y - y) < 3.0 && got.is_none() {
                    got = Some(sent.elapsed().as_secs_f64() * 1e3);
                }
            }
            if got.is_some() {
                break;
            }
            std::thread::sleep(Duration::from_micros(200));
        }
        std::thread::sleep(Duration::from_millis(100).saturating_sub(sent.elapsed()));
        match got {
            Some(ms) if k >= 20 => latencies.push(ms),
            None if k >= 20 => {
                missed += 1;
                eprintln!("jump {k} to ({x}, {y}): no β within 100 ms");
            }
            _ => {}
        }
    }
    // CPU: a walk north at 0.8 m/s, at 10 Hz, for 20 s.
    let c0 = cpu(child.id());
    let t0 = Instant::now();
    let mut k = 0u32;
    while t0.elapsed() < Duration::from_secs(20) {
        let s = t0.elapsed().as_secs_f64();
        people_pub.publish(people(0.0, -4.0 + 0.8 * s, 0.8))?;
        while goals.take()?.is_some() {}
        k += 1;
        std::thread::sleep(
            Duration::from_millis(100).saturating_sub(t0.elapsed() - Duration::from_millis(100) * (k - 1)),
        );
    }
    let busy = (cpu(child.id()) - c0) / t0.elapsed().as_secs_f64();
    let _ = child.kill();
    let _ = child.wait();
    let n = latencies.len();
    let mut sorted = latencies.clone();
    let med = median(&mut sorted);
    let p90 = sorted.get(n * 9 / 10).copied().unwrap_or(f64::NAN);
    println!(
        "people → β on /goal_pose (warehouse, 1.7 M cells): median {med:.2} ms, p90 {p90:.2} ms over {n} jumps ({missed} without a β within 100 ms)"
    );
    println!(
        "node CPU with a person walking at 10 Hz: {:.1} % of one core over {:.1} s",
        100.0 * busy,
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
