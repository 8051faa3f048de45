//! World files over the shared nav2 data: a ROS map with its route graph as two representations
//! of one warehouse-like depot. The world is written to a temporary folder beside links to the
//! shared files' absolute paths.

fn world(dir: &std::path::Path) -> String {
    let data = crate::shared_data().join("rosmaps");
    let data = data.canonicalize().expect("shared data");
    format!(
        r#"World(
    name: "depot",
    spaces: [
        RosMap(name: "map", yaml: "{0}/depot.yaml"),
        RouteGraph(name: "routes", file: "{0}/depot_graph.geojson", obstacles: Some("map")),
    ],
    robot: (radius: Some(0.2), pose: (x: 0.624, y: 12.88, heading: 0.0)),
    entities: [(id: "picker", kind: Person, pose: (x: 7.65, y: 7.9, heading: 0.0))],
    tasks: [(kind: Approach, target: "picker")],
    library: {{ "near": DistanceBand((min: 0.8, max: 2.5, soft: 2.0)) }},
    layers: [(signature: "near")],
    select: (threshold: 0.3, criterion: Nearest),
)"#,
        data.display()
    ) + &format!("\n// written for {}\n", dir.display())
}

#[test]
#[ignore = "reads ../shared/data"]
fn depot_map_and_route_graph_in_one_world() {
    let dir = std::env::temp_dir().join(format!("stam-depot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let file = dir.join("depot.ron");
    std::fs::write(&file, world(&dir)).expect("write");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_stam"))
        .args(["compare", file.to_str().expect("path"), "--json"])
        .output()
        .expect("runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let runs = v["runs"].as_array().expect("runs");
    assert_eq!(runs.len(), 2);
    for r in runs {
        assert!(r["goal"]["x"].is_number(), "{}: {}", r["space"], r["goal"]);
        let d = r["goal"]["distance_to_target"].as_f64().expect("distance");
        assert!(d <= 4.5, "{}: goal {d} m from the picker", r["space"]);
    }
    assert_eq!(runs[1]["areas"], 34);
    std::fs::remove_dir_all(&dir).ok();
}
