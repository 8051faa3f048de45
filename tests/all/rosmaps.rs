//! The three nav2 maps of `../shared/data/rosmaps`: the free / occupied / unknown counts of
//! its README, exactly; and every route-graph node on a free cell.

use stam::formats::rosmap::{Counts, counts, read};
use stam::space::UnknownPolicy;

#[test]
#[ignore = "reads ../shared/data"]
fn nav2_maps_have_the_readme_counts() {
    let dir = crate::shared_data().join("rosmaps");
    for (name, w, h, free, occupied, unknown) in [
        ("tb3_sandbox", 384, 384, 7903, 870, 138683),
        ("depot", 604, 307, 179481, 5947, 0),
        ("warehouse", 1006, 1674, 1422292, 30951, 230801),
    ] {
        let m = read(&dir.join(format!("{name}.yaml")), UnknownPolicy::Lethal).expect("map reads");
        assert_eq!(
            counts(&m.grid),
            Counts { width: w, height: h, free, scaled: 0, occupied, unknown },
            "{name}"
        );
    }
}

#[test]
#[ignore = "reads ../shared/data"]
fn stam_map_info_prints_the_counts() {
    let yaml = crate::shared_data().join("rosmaps/depot.yaml");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_stam"))
        .args(["map", "info", yaml.to_str().expect("path"), "--json"])
        .output()
        .expect("runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!((v["width"].as_u64(), v["height"].as_u64()), (Some(604), Some(307)));
    assert_eq!(
        (v["free"].as_u64(), v["occupied"].as_u64(), v["unknown"].as_u64()),
        (Some(179481), Some(5947), Some(0))
    );
    assert_eq!(v["resolution"].as_f64(), Some(0.05));
}

#[test]
#[ignore = "reads ../shared/data"]
fn turtlebot3_urdfs() {
    use stam::formats::urdf::read_footprint;
    let dir = crate::shared_data().join("urdf");
    // base_link: box 0.140 × 0.140 at x = −0.032 (the data README).
    let f = read_footprint(&dir.join("turtlebot3_burger.urdf"), None).expect("burger reads");
    // base_link's box and the links fixed to it (the caster, the lidar on top); the wheels turn.
    assert_eq!(f.links, ["base_link", "caster_back_link", "base_scan"]);
    assert!((f.inscribed_radius - 0.038).abs() < 1e-9, "{f:?}");
    assert!(f.circumscribed_radius >= 0.102f64.hypot(0.07) - 1e-9 && f.circumscribed_radius < 0.13, "{f:?}");
    // The namespaced one still holds xacro: rejected, never a silently wrong link name.
    let e = read_footprint(&dir.join("turtlebot3_burger_namespaced.urdf"), None).expect_err("xacro");
    assert!(e.line > 0 && e.message.contains("xacro"), "{e}");
    let e = read_footprint(&dir.join("turtlebot3_burger.urdf.xacro"), None).expect_err("xacro");
    assert!(e.message.contains("xacro"), "{e}");
}

/// The Husky is a 0.9874 × 0.5709 m rectangle: costmap_2d's radii of that polygon, not one circle.
#[test]
#[ignore = "reads ../shared/data"]
fn husky_footprint_is_its_rectangle() {
    let f = stam::formats::urdf::read_footprint(&crate::shared_data().join("urdf/husky.urdf"), None)
        .expect("husky");
    assert_eq!(f.polygon.len(), 4, "{f:?}");
    let (xs, ys): (Vec<f64>, Vec<f64>) = f.polygon.iter().map(|p| (p.x, p.y)).unzip();
    let span =
        |v: &[f64]| v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min);
    assert!((span(&xs) - 0.9874).abs() < 1e-9 && (span(&ys) - 0.5709).abs() < 1e-9, "{f:?}");
    assert!((f.inscribed_radius - 0.5709 / 2.0).abs() < 1e-9);
    assert!((f.circumscribed_radius - 0.4937f64.hypot(0.28545)).abs() < 1e-9);
    assert_eq!(f.links[0], "base_link");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_stam"))
        .args([
            "robot",
            "info",
            crate::shared_data().join("urdf/husky.urdf").to_str().expect("utf8"),
            "--json",
        ])
        .output()
        .expect("runs");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(v["footprint"].as_array().map(Vec::len), Some(4));
    assert!((v["inscribed_radius"].as_f64().expect("r") - 0.28545).abs() < 1e-9);
}

#[test]
#[ignore = "reads ../shared/data"]
fn lcas_tmap2_maps() {
    use stam::formats::tmap::read_tmap2;
    use stam::space::Space;
    let dir = crate::shared_data().join("tmap");
    let (name, t) = read_tmap2(&dir.join("test.tmap2")).expect("test.tmap2 (with anchors) reads");
    assert_eq!(name.as_deref(), Some("new_map"));
    assert_eq!((t.len(), t.edge_count()), (2, 2));
    let w2 = t.id_of("WayPoint2").expect("WayPoint2");
    assert_eq!((t.centre(w2).x, t.centre(w2).y), (10.0, 10.0));
    let (_, t) = read_tmap2(&dir.join("network_autogen.tmap2.yaml")).expect("field map reads");
    assert_eq!((t.len(), t.edge_count()), (190, 437));
    let mut actions = std::collections::BTreeMap::new();
    let mut obstacle_free = 0;
    for (_, _, _, l) in t.links() {
        *actions.entry(l.action.clone().unwrap_or_default()).or_insert(0) += 1;
        obstacle_free += usize::from(
            l.properties.get("restrictions_runtime").map(String::as_str) == Some("obstacleFree_1"),
        );
    }
    assert_eq!(actions.get("row_traversal"), Some(&296));
    assert_eq!(actions.get("NavigateToPose"), Some(&89));
    assert_eq!(actions.get("row_change"), Some(&52));
    assert_eq!(obstacle_free, 324);
    // The influence polygon locates points near a node to that node.
    let n = 17;
    let c = t.centre(n);
    assert_eq!(t.locate(stam::geom::Point2::new(c.x + 0.05, c.y)), Some(n));
}

#[test]
#[ignore = "reads ../shared/data"]
fn nav2_route_graphs_sit_on_free_cells() {
    use stam::formats::geojson::read_route_graph;
    use stam::formats::rosmap::read;
    use stam::space::Space;
    let dir = crate::shared_data().join("rosmaps");
    for (name, nodes, edges) in [("depot", 34, 78), ("warehouse", 96, 172)] {
        let g = read_route_graph(&dir.join(format!("{name}_graph.geojson"))).expect("graph reads");
        assert_eq!((g.len(), g.edge_count()), (nodes, edges), "{name}");
        let map = read(&dir.join(format!("{name}.yaml")), UnknownPolicy::Lethal).expect("map");
        for a in 0..g.len() {
            let cell = map.grid.locate(g.centre(a)).expect("on the map");
            assert!(map.grid.passable(cell), "{name}: node {} not on a free cell", g.place(a).name);
        }
        // Routing works on it.
        let mut astar = stam::plan::AStar::new();
        let path = astar.plan(&g, &stam::plan::PlanRequest::shortest(0, g.len() - 1)).expect("plans");
        assert!(path.is_some(), "{name}: first and last node connected");
    }
}

/// nav2's own test map: a PNG with an origin yaw of 1 rad. nav2's test expects 71 free and 29
/// occupied cells (`nav2_map_server/test/test_constants.cpp`).
#[test]
#[ignore = "reads ../shared/data"]
fn nav2_testmap_png_with_a_yaw() {
    use stam::formats::rosmap::{Counts, counts, read};
    use stam::space::Space;
    let m = read(&crate::shared_data().join("rosmaps/nav2/testmap.yaml"), stam::space::UnknownPolicy::Lethal)
        .expect("testmap");
    assert_eq!(
        counts(&m.grid),
        Counts { width: 10, height: 10, free: 71, scaled: 0, occupied: 29, unknown: 0 }
    );
    assert_eq!(m.grid.yaw(), 1.0);
    // Cell (0, 0)'s centre is the origin plus R(1 rad)·(0.05, 0.05).
    let c = m.grid.centre(0);
    let (s, co) = 1.0f64.sin_cos();
    assert!(
        (c.x - (2.0 + 0.05 * co - 0.05 * s)).abs() < 1e-12
            && (c.y - (3.0 + 0.05 * s + 0.05 * co)).abs() < 1e-12
    );
    assert_eq!(m.grid.locate(c), Some(0));
    // The speed mask (mode: scale) keeps its costs apart from free cells.
    let mask =
        read(&crate::shared_data().join("rosmaps/nav2/speed_mask.yaml"), stam::space::UnknownPolicy::Lethal)
            .expect("mask");
    let k = counts(&mask.grid);
    assert!(k.scaled > 0 && k.free > 0 && k.free + k.scaled + k.occupied + k.unknown == 384 * 384, "{k:?}");
}
