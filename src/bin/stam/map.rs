//! `stam map`: occupancy maps in the ROS map_server format, and the rooms in them.

use crate::{bad, bad_at};
use anyhow::Result;
use clap::Subcommand;
use stam::formats::rosmap;
use stam::segment::{Params, Segmentation};
use stam::space::{GridSpace, UnknownPolicy};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Subcommand)]
pub enum MapCommand {
    /// Size, resolution and free / occupied / unknown counts of a map_server YAML + image.
    Info {
        /// The map's YAML file.
        map: PathBuf,
        /// Print as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Rooms and doors found in a map (watershed on the clearance with persistence merging).
    Rooms {
        /// A map_server YAML (read as map_server reads it: unknown space is never a room), or a
        /// bare image (PGM, PNG, BMP, JPEG: then `--resolution` is needed, the origin is (0, 0),
        /// and pixels are read as ipa_room_segmentation and the room-segmentation benchmark read
        /// them: grey ≥ 250 free, everything else, unknown grey included, occupied).
        map: PathBuf,
        /// Metres per pixel of a bare image, in [0.0001, 100].
        #[arg(long)]
        resolution: Option<f64>,
        /// Folder for `rooms.png` (the rooms in colours, doors in red, the room graph in black)
        /// and `rooms.ron` (a `Rooms` space to paste into a world's `spaces`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// A 16-bit grey PNG of the map's size, top row first: each pixel its room's id
        /// (1, 2, …), 0 for none.
        #[arg(long)]
        labels_out: Option<PathBuf>,
        /// Rooms with less floor than this (m²) join a neighbour.
        #[arg(long, default_value_t = Params::default().min_room_area)]
        min_room_area: f64,
        /// Narrowest opening listed as a door, metres.
        #[arg(long, default_value_t = Params::default().door_width.0)]
        door_min: f64,
        /// Widest opening that separates two rooms, metres.
        #[arg(long, default_value_t = Params::default().door_width.1)]
        door_max: f64,
        /// Widest gap, metres, across which a wall line is extended as a virtual wall; 0 reads
        /// no wall lines (clearance alone).
        #[arg(long, default_value_t = Params::default().wall_gap)]
        wall_gap: f64,
        /// Print the rooms and doors as JSON.
        #[arg(long)]
        json: bool,
    },
}

pub fn run(command: MapCommand) -> Result<ExitCode> {
    match command {
        MapCommand::Info { map, json } => info(&map, json),
        MapCommand::Rooms {
            map,
            resolution,
            out,
            labels_out,
            min_room_area,
            door_min,
            door_max,
            wall_gap,
            json,
        } => {
            let params =
                Params { min_room_area, door_width: (door_min, door_max), wall_gap, ..Params::default() };
            params.validate().map_err(bad)?;
            if let Some(dir) = &out {
                crate::out_dir(dir)?;
            }
            let grid = load(&map, resolution)?;
            let seg = stam::segment::segment_grid(&grid, &params).map_err(bad)?;
            if let Some(dir) = &out {
                write_out(dir, &grid, &seg)?;
            }
            if let Some(path) = &labels_out {
                stam::formats::labels::write_label_png(path, seg.width, seg.height, &seg.labels)
                    .map_err(bad_at)?;
            }
            report(&map, &seg, json)
        }
    }
}

/// A map_server YAML, or a bare image with `resolution`.
fn load(map: &Path, resolution: Option<f64>) -> Result<GridSpace> {
    let is_yaml =
        map.extension().is_some_and(|e| e.eq_ignore_ascii_case("yaml") || e.eq_ignore_ascii_case("yml"));
    if is_yaml {
        if resolution.is_some() {
            return Err(bad(format!(
                "{}: --resolution is for a bare image; a map_server YAML gives its own",
                map.display()
            )));
        }
        return Ok(rosmap::read(map, UnknownPolicy::Lethal).map_err(bad_at)?.grid);
    }
    let Some(res) = resolution else {
        return Err(bad(format!(
            "{}: a bare image needs --resolution (metres per pixel); or give the map_server YAML",
            map.display()
        )));
    };
    let (lo, hi) = (rosmap::MIN_RESOLUTION, rosmap::MAX_RESOLUTION);
    if !(lo..=hi).contains(&res) {
        return Err(bad(format!("--resolution must be in [{lo}, {hi}] metres per pixel, got {res}")));
    }
    let img = rosmap::GreyImage::read(map).map_err(bad_at)?;
    stam::segment::grid_of_image(&img, res, stam::geom::Point2::new(0.0, 0.0))
        .map_err(|e| bad(format!("{}: {e}", map.display())))
}

fn write_out(dir: &Path, grid: &GridSpace, seg: &Segmentation) -> Result<()> {
    let labels = vec!["room".to_string(); seg.rooms.len()];
    let ron = stam::segment::export::rooms_block(seg, "rooms", &labels)?;
    let path = dir.join("rooms.ron");
    stam::formats::write_atomically(&path, ron.as_bytes())
        .map_err(|e| bad(format!("{}: cannot write: {e}", path.display())))?;
    stam::render::draw_rooms(&dir.join("rooms.png"), seg, &stam::render::grid_shades(grid))?;
    Ok(())
}

fn report(map: &Path, seg: &Segmentation, json: bool) -> Result<ExitCode> {
    if json {
        let rooms: Vec<_> = seg
            .rooms
            .iter()
            .map(|r| {
                serde_json::json!({"id": r.id, "area_m2": r.area, "centroid": [r.centroid.x, r.centroid.y],
                    "anchor": [r.anchor.x, r.anchor.y], "label": "room"})
            })
            .collect();
        let doors: Vec<_> = seg
            .doors
            .iter()
            .map(|d| {
                serde_json::json!({"x": d.position.x, "y": d.position.y, "width": d.width,
                    "rooms": [d.rooms.0, d.rooms.1]})
            })
            .collect();
        let v = serde_json::json!({"map": map.display().to_string(), "width": seg.width, "height": seg.height,
            "resolution": seg.frame.resolution, "rooms": rooms, "doors": doors});
        say!("{}", serde_json::to_string_pretty(&v)?)?;
        return Ok(ExitCode::SUCCESS);
    }
    let (r, d) = (seg.rooms.len(), seg.doors.len());
    say!(
        "{}: {r} room{}, {d} door{}",
        map.display(),
        if r == 1 { "" } else { "s" },
        if d == 1 { "" } else { "s" }
    )?;
    for r in &seg.rooms {
        say!("  room {:>3}  {:>8.2} m²  centroid ({:.2}, {:.2})", r.id, r.area, r.centroid.x, r.centroid.y)?;
    }
    for d in &seg.doors {
        say!(
            "  door  {:>3} ↔ {:<3} at ({:.2}, {:.2}), {:.2} m wide",
            d.rooms.0,
            d.rooms.1,
            d.position.x,
            d.position.y,
            d.width
        )?;
    }
    Ok(ExitCode::SUCCESS)
}

fn info(map: &Path, json: bool) -> Result<ExitCode> {
    let m = rosmap::read(map, UnknownPolicy::Lethal).map_err(bad_at)?;
    let c = rosmap::counts(&m.grid);
    let (res, o) = (m.grid.resolution(), m.grid.origin());
    if json {
        let v = serde_json::json!({
            "map": map.display().to_string(), "image": m.image.display().to_string(),
            "width": c.width, "height": c.height, "resolution": res, "origin": [o.x, o.y, m.grid.yaw()],
            "mode": m.yaml.mode.clone().unwrap_or_else(|| "trinary".into()),
            "free": c.free, "scaled": c.scaled, "occupied": c.occupied, "unknown": c.unknown,
        });
        say!("{}", serde_json::to_string_pretty(&v)?)?;
    } else {
        say!(
            "{}: {}×{} cells at {res} m ({:.2} m × {:.2} m), origin ({}, {}, yaw {})",
            map.display(),
            c.width,
            c.height,
            c.width as f64 * res,
            c.height as f64 * res,
            o.x,
            o.y,
            m.grid.yaw()
        )?;
        say!("free {}   scaled cost {}   occupied {}   unknown {}", c.free, c.scaled, c.occupied, c.unknown)?;
    }
    Ok(ExitCode::SUCCESS)
}
