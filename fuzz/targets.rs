//! One entry point per parser a user feeds, shared by the cargo-fuzz targets
//! (`fuzz/fuzz_targets/*.rs`, nightly) and the stable byte-level harness
//! (`tests/all/fuzz.rs`, which also replays every file in `fuzz/regressions/<target>/`).
//!
//! Each takes arbitrary bytes and must return without panicking, whatever they hold: a parser
//! answers with a value or an error, never a crash.

use std::path::Path;

fn text(data: &[u8]) -> std::borrow::Cow<'_, str> {
    String::from_utf8_lossy(data)
}

/// A world file (RON). Files it names are looked for in a folder that does not exist.
pub fn world_ron(data: &[u8]) {
    let _ = stam::world::parse(&text(data), Path::new("/nonexistent-stam-fuzz/world.ron"));
}

/// A map_server YAML.
pub fn map_yaml(data: &[u8]) {
    let _ = stam::formats::rosmap::parse_yaml(&text(data), "fuzz.yaml");
}

/// A map image (PGM, PNG, BMP, JPEG) under a fixed YAML; the first byte picks the mode.
pub fn map_image(data: &[u8]) {
    let Some((&first, image)) = data.split_first() else { return };
    let mode = ["trinary", "scale", "raw"][first as usize % 3];
    let yaml = format!(
        "image: m.png\nresolution: 0.05\norigin: [0.0, 0.0, 0.3]\nnegate: {}\noccupied_thresh: 0.65\nfree_thresh: 0.196\nmode: {mode}\n",
        (first / 3) % 2
    );
    if let Ok(y) = stam::formats::rosmap::parse_yaml(&yaml, "fuzz.yaml") {
        let _ =
            stam::formats::rosmap::grid_from_image(&y, image, "fuzz.img", stam::space::UnknownPolicy::Lethal);
    }
}

/// A URDF, its footprint from the base link.
pub fn urdf(data: &[u8]) {
    let _ = stam::formats::urdf::footprint_from_str(&text(data), "fuzz.urdf", None);
}

/// A MovingAI `.map`.
pub fn movingai_map(data: &[u8]) {
    let _ = stam::movingai::parse_map(&text(data), Path::new("fuzz.map"));
}

/// A MovingAI `.scen` over a small fixed map.
pub fn movingai_scen(data: &[u8]) {
    let map = "type octile\nheight 4\nwidth 4\nmap\n....\n.@@.\n....\n....\n";
    if let Ok(m) = stam::movingai::parse_map(map, Path::new("fuzz.map")) {
        let _ = stam::movingai::parse_scenarios(&text(data), Path::new("fuzz.scen"), &m);
    }
}

/// A demonstration CSV (a header, then numbers).
pub fn demo_csv(data: &[u8]) {
    let _ = stam::learn::read_csv_str(&text(data), "fuzz.csv");
}

/// A tmap2 topological map (YAML).
pub fn tmap2(data: &[u8]) {
    let _ = stam::formats::tmap::parse_tmap2(&text(data), "fuzz.tmap2");
}

/// A GeoJSON route graph.
pub fn geojson(data: &[u8]) {
    let _ = stam::formats::geojson::parse_route_graph(&text(data), "fuzz.geojson");
}

/// A CSV of tracked people.
pub fn tracks_csv(data: &[u8]) {
    let _ = stam::timeline::parse_tracks_csv(&text(data), "fuzz.csv");
}

/// A temporal observation file.
pub fn temporal_obs(data: &[u8]) {
    let _ = stam::temporal::parse_observations(&text(data), "fuzz.txt");
}

/// A temporal model file (RON).
pub fn temporal_models(data: &[u8]) {
    if let Ok(set) = stam::temporal::ModelSet::parse(&text(data), "fuzz.ron") {
        for m in set.models.values() {
            let _ = m.predict(1.0e9);
        }
    }
}

/// A signature library (RON).
pub fn library(data: &[u8]) {
    let _ = stam::library::Library::parse(&text(data), "fuzz.ron");
}

/// What a ROS 2 node receives on the wire (the first byte picks the type): a map, people or
/// transforms in CDR, through the conversions `stam ros` applies to them.
pub fn ros_wire(data: &[u8]) {
    use stam::formats::msg;
    use stam::formats::{occupancy::grid_from_msg, people::sightings, tf::TfBuffer};
    use stam::timeline::PeopleTracker;
    let Some((&first, bytes)) = data.split_first() else { return };
    let mut tf = TfBuffer::new();
    match first % 3 {
        0 => {
            if let Ok(m) = msg::from_cdr::<msg::OccupancyGrid>(bytes)
                && m.data.len() <= 1 << 16
            {
                let _ = grid_from_msg(&m, stam::space::UnknownPolicy::Lethal);
            }
        }
        1 => {
            if let Ok(m) = msg::from_cdr::<msg::People>(bytes) {
                let mut people = PeopleTracker::new(1.0);
                for s in sightings(&m, &tf, "map").0 {
                    people.report(s, 0.0);
                }
                let _ = people.present(0.5);
            }
        }
        _ => {
            if let Ok(m) = msg::from_cdr::<msg::TfMessage>(bytes) {
                let _ = tf.insert(&m);
                let _ = tf.lookup("map", "base_link");
            }
        }
    }
}

/// A task list as `/stam/tasks` carries it, composed with a bundled world's library.
pub fn task_list(data: &[u8]) {
    thread_local! {
        static WORLD: Option<stam::world::World> =
            stam::world::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../worlds/office.ron"))
                .or_else(|_| stam::world::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/office.ron")))
                .ok();
    }
    WORLD.with(|w| {
        if let Some(w) = w
            && let Ok((windows, layers)) = w.parse_tasks(&text(data), "fuzz-tasks")
        {
            let tasks: Vec<_> = windows.into_iter().map(|w| w.task).collect();
            let _ = layers.config_for(&tasks);
        }
    });
}

/// A fuzz target: bytes in, no panic.
pub type Target = fn(&[u8]);

/// Every target by name (the names of `fuzz/fuzz_targets/*.rs`).
pub const ALL: &[(&str, Target)] = &[
    ("world_ron", world_ron),
    ("map_yaml", map_yaml),
    ("map_image", map_image),
    ("urdf", urdf),
    ("movingai_map", movingai_map),
    ("movingai_scen", movingai_scen),
    ("demo_csv", demo_csv),
    ("tmap2", tmap2),
    ("geojson", geojson),
    ("tracks_csv", tracks_csv),
    ("temporal_obs", temporal_obs),
    ("temporal_models", temporal_models),
    ("library", library),
    ("ros_wire", ros_wire),
    ("task_list", task_list),
];
