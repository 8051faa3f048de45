//! The fuzz targets of `fuzz/targets.rs` on stable: random bytes and random mutations of real
//! inputs through every parser (proptest), and every input the fuzzers found that once crashed
//! (`fuzz/regressions/<target>/`), replayed. cargo-fuzz runs the same targets on nightly; see
//! `docs/fuzzing.md`.

#[path = "../../fuzz/targets.rs"]
mod targets;

use proptest::prelude::*;
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A real input per target to mutate (bundled files and small inline ones).
fn seed(target: &str) -> Vec<u8> {
    let file = |p: &str| std::fs::read(root().join(p)).unwrap_or_default();
    match target {
        "world_ron" => file("worlds/office.ron"),
        "library" | "temporal_models" => file("worlds/aruba/presence.ron")[..4096.min(file("worlds/aruba/presence.ron").len())].to_vec(),
        "map_yaml" => b"image: m.pgm\nresolution: 0.05\norigin: [-1.0, 2.0, 0.5]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\nmode: scale\n".to_vec(),
        "map_image" => [b"\x01P5\n4 2\n255\n".as_slice(), &[0, 254, 205, 128, 10, 250, 255, 0]].concat(),
        "urdf" => br#"<robot name="r"><link name="base_link"><collision><origin xyz="0.1 0 0" rpy="0 0 0.3"/><geometry><box size="0.6 0.4 0.2"/></geometry></collision></link><joint name="j" type="fixed"><parent link="base_link"/><child link="l"/></joint><link name="l"><collision><geometry><cylinder radius="0.1" length="0.1"/></geometry></collision></link></robot>"#.to_vec(),
        "movingai_map" => b"type octile\nheight 3\nwidth 4\nmap\n....\n.@T.\n....\n".to_vec(),
        "movingai_scen" => b"version 1\n0\tfuzz.map\t4\t4\t0\t0\t3\t3\t4.24264069\n".to_vec(),
        "demo_csv" => b"t,target_x,target_y\n0,1.5,2\n0.1,1.6,2.1\n".to_vec(),
        "tmap2" => b"meta:\n  pointset: p\nnodes:\n- node:\n    name: a\n    pose: {position: {x: 0, y: 0, z: 0}, orientation: {x: 0, y: 0, z: 0, w: 1}}\n    edges: []\n".to_vec(),
        "geojson" => br#"{"type":"FeatureCollection","features":[{"type":"Feature","id":1,"geometry":{"type":"Point","coordinates":[0,0]},"properties":{}}]}"#.to_vec(),
        "tracks_csv" => b"t,id,x,y,heading\n0,bob,1,2,0\n1,bob,2,2,0\n".to_vec(),
        "temporal_obs" => b"0,kitchen,1\n60,kitchen,0\n0,hall,0.5\n".to_vec(),
        "ros_wire" => {
            use stam::formats::msg;
            let p = msg::Person { name: "bob".into(), position: msg::Point { x: 1.0, y: 2.0, z: 0.0 }, ..Default::default() };
            let m = msg::People { header: msg::Header { frame_id: "map".into(), ..Default::default() }, people: vec![p] };
            [vec![1u8], msg::to_cdr(&m).unwrap_or_default()].concat()
        }
        "task_list" => br#"[(kind: Follow, target: "visitor", primary: true), (kind: Avoid, target: "visitor", from: Some(3.0))]"#.to_vec(),
        _ => Vec::new(),
    }
}

fn run(name: &str, data: &[u8]) {
    let (_, f) = targets::ALL.iter().find(|(n, _)| *n == name).expect("target");
    f(data);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(k in 0..targets::ALL.len(), bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        run(targets::ALL[k].0, &bytes);
    }

    #[test]
    fn mutated_real_inputs_never_panic(
        k in 0..targets::ALL.len(),
        edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>(), 0u8..3), 1..12),
    ) {
        let (name, _) = targets::ALL[k];
        let mut data = seed(name);
        for (at, byte, op) in edits {
            if data.is_empty() {
                data.push(byte);
                continue;
            }
            let i = at.index(data.len());
            match op {
                0 => data[i] = byte,
                1 => data.insert(i, byte),
                _ => { data.remove(i); }
            }
        }
        run(name, &data);
    }
}

#[test]
fn every_target_has_a_fuzz_binary_and_its_seed_parses() {
    for (name, _) in targets::ALL {
        assert!(root().join(format!("fuzz/fuzz_targets/{name}.rs")).exists(), "{name}");
        run(name, &seed(name));
    }
}

/// Inputs that once made a parser panic, kept as files named after what they broke.
#[test]
fn fuzz_regressions_replay() {
    let mut n = 0;
    for (name, f) in targets::ALL {
        let dir = root().join("fuzz/regressions").join(name);
        let Ok(entries) = std::fs::read_dir(&dir) else { continue };
        for e in entries.filter_map(Result::ok) {
            let bytes = std::fs::read(e.path()).expect("read");
            f(&bytes);
            n += 1;
        }
    }
    assert!(n > 0, "no regression input found under fuzz/regressions");
}
