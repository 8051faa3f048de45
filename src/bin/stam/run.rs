//! `stam run` and `stam compare`: one tick of every task, on one space or all of them.

use crate::{bad, bad_at};
use anyhow::Result;
use std::process::ExitCode;

/// One task on one space, as reported.
fn report(
    w: &stam::world::World,
    index: usize,
    task: &stam::state::Task,
) -> Result<(serde_json::Value, stam::pipeline::Outcome)> {
    let t0 = std::time::Instant::now();
    let out = w.tick(index, task)?;
    let ms = t0.elapsed().as_secs_f64() * 1e3;
    let (name, built, _) = &w.spaces[index];
    let space = built.space();
    let affordances: Vec<serde_json::Value> = out
        .layers
        .iter()
        .map(|(n, m)| {
            let s = m.summary();
            serde_json::json!({ "name": n, "min": s.min, "max": s.max, "mean": s.mean })
        })
        .chain(std::iter::once({
            let s = out.composed.summary();
            serde_json::json!({ "name": "composed", "min": s.min, "max": s.max, "mean": s.mean })
        }))
        .collect();
    let target = w.state.entity(&task.target).map(|e| e.pose.position());
    let goal = match &out.goal {
        Ok(g) => serde_json::json!({
            "x": g.pose.x, "y": g.pose.y, "heading": g.pose.heading, "area": g.area,
            "gain": g.gain, "likelihood": g.likelihood, "admissible": g.admissible,
            "distance_to_target": target.map(|t| t.dist(g.pose.position())),
        }),
        Err(why) => serde_json::json!({ "none": why.to_string() }),
    };
    let path = out.path.as_ref().map(
        |p| serde_json::json!({ "length": p.length, "mean_gain": p.mean_gain(&out.gain), "areas": p.areas }),
    );
    let v = serde_json::json!({
        "space": name, "kind": space.kind(), "areas": space.len(),
        "task": { "kind": format!("{:?}", task.kind), "target": task.target },
        "goal": goal, "path": path, "affordances": affordances, "ms": ms,
    });
    Ok((v, out))
}

/// One tick's maps, goal and path into the bag, under `/stam/<kind>_<target>/…`.
pub(crate) fn write_bag(
    b: &mut stam::formats::bag::Bag,
    w: &stam::world::World,
    g: &stam::space::GridSpace,
    task: &stam::state::Task,
    o: &stam::pipeline::Outcome,
) -> Result<()> {
    use stam::formats::bag::topic_part;
    let t = w.state.time();
    let root = format!("/stam/{}_{}", topic_part(&format!("{:?}", task.kind)), topic_part(&task.target));
    for (name, m) in &o.layers {
        b.grid(&format!("{root}/affordance/{}", topic_part(name)), t, g, m)?;
    }
    b.grid(&format!("{root}/composed"), t, g, &o.composed)?;
    b.grid(&format!("{root}/cost"), t, g, &w.spaces[0].2)?;
    b.grid(&format!("{root}/gain"), t, g, &o.gain)?;
    if let Ok(goal) = &o.goal {
        b.pose(&format!("{root}/goal"), t, goal.pose)?;
    }
    if let Some(p) = &o.path {
        b.path(&format!("{root}/path"), t, &path_poses(g, &p.areas))?;
    }
    Ok(())
}

/// The path's cells as poses, each facing the next cell.
pub(crate) fn path_poses(space: &dyn stam::space::Space, areas: &[usize]) -> Vec<stam::geom::Pose2> {
    let pts: Vec<_> = areas.iter().map(|&a| space.centre(a)).collect();
    pts.iter()
        .enumerate()
        .map(|(k, p)| {
            let (a, b) = if k + 1 < pts.len() {
                (*p, pts[k + 1])
            } else if k > 0 {
                (pts[k - 1], *p)
            } else {
                (*p, *p)
            };
            stam::geom::Pose2::new(p.x, p.y, (b.y - a.y).atan2(b.x - a.x))
        })
        .collect()
}

pub fn run_world(
    path: &std::path::Path,
    out_dir: Option<&std::path::Path>,
    time: Option<f64>,
    bag: Option<&std::path::Path>,
    json: bool,
    all_spaces: bool,
) -> Result<ExitCode> {
    let mut w = stam::world::load(path).map_err(bad_at)?;
    if let Some(t) = time {
        w.set_time(t).map_err(|e| bad(format!("--time {t}: {e}")))?;
    }
    let indices: Vec<usize> = if all_spaces { (0..w.spaces.len()).collect() } else { vec![0] };
    let mut reports = Vec::new();
    let active = w.state.tasks().to_vec();
    if active.is_empty() {
        return Err(bad(format!("no task is active at t = {} s", w.time)));
    }
    let mut bag = match bag {
        Some(p) => {
            if !matches!(w.spaces[0].1, stam::world::Built::Grid(_)) {
                return Err(bad(format!(
                    "--bag writes OccupancyGrids: the world's first space '{}' is not a grid",
                    w.spaces[0].0
                )));
            }
            Some(stam::formats::bag::Bag::create(p).map_err(bad_at)?)
        }
        None => None,
    };
    for task in &active {
        let mut outcomes = Vec::new();
        for &i in &indices {
            let (v, outcome) = report(&w, i, task)?;
            if let (Some(b), 0, stam::world::Built::Grid(g)) = (bag.as_mut(), i, &w.spaces[i].1) {
                write_bag(b, &w, g, task, &outcome)?;
            }
            if let Some(dir) = out_dir {
                std::fs::create_dir_all(dir)?;
                let (space_name, built, cost) = &w.spaces[i];
                let stem = format!("{}-{}-{}", w.name, task.target, space_name);
                let goal = outcome.goal.as_ref().ok().map(|g| g.pose);
                let path_areas = outcome.path.as_ref().map(|p| p.areas.clone()).unwrap_or_default();
                let overlay = stam::render::Overlay {
                    state: Some(&w.state),
                    robot: Some(w.robot),
                    goal,
                    path: &path_areas,
                };
                let mut maps: Vec<(String, Vec<f32>)> = Vec::new();
                if !all_spaces {
                    maps.extend(outcome.layers.iter().map(|(n, m)| (n.clone(), m.to_vec())));
                    maps.push(("cost".into(), cost.to_vec()));
                }
                maps.push(("composed".into(), outcome.composed.to_vec()));
                maps.push(("gain".into(), outcome.gain.to_vec()));
                for (n, values) in &maps {
                    let title = format!("{} — {n} ({}, {})", w.name, space_name, built.space().kind());
                    stam::render::draw_map(
                        &dir.join(format!("{stem}-{n}.png")),
                        &title,
                        built,
                        values,
                        Some(cost),
                        &overlay,
                    )?;
                    if let stam::world::Built::Grid(grid) = built {
                        stam::formats::rosmap::write(&dir.join(format!("{stem}-{n}.yaml")), grid, values)?;
                    }
                }
            }
            reports.push(v);
            outcomes.push(outcome);
        }
        if let (Some(dir), true) = (out_dir, all_spaces) {
            // One picture with the composed A_E of every space side by side.
            let titles: Vec<String> = w
                .spaces
                .iter()
                .map(|(n, b, _)| {
                    format!("{} — A_E on {n} ({}, {} areas)", w.name, b.space().kind(), b.space().len())
                })
                .collect();
            let paths: Vec<Vec<usize>> = outcomes
                .iter()
                .map(|o| o.path.as_ref().map(|p| p.areas.clone()).unwrap_or_default())
                .collect();
            let overlays: Vec<stam::render::Overlay> = outcomes
                .iter()
                .zip(&paths)
                .map(|(o, p)| stam::render::Overlay {
                    state: Some(&w.state),
                    robot: Some(w.robot),
                    goal: o.goal.as_ref().ok().map(|g| g.pose),
                    path: p,
                })
                .collect();
            let panels: Vec<stam::render::Panel> = w
                .spaces
                .iter()
                .zip(&outcomes)
                .zip(&titles)
                .zip(&overlays)
                .map(|((((_, built, cost), o), title), overlay)| stam::render::Panel {
                    title,
                    built,
                    values: &o.composed,
                    cost: Some(cost),
                    overlay,
                })
                .collect();
            stam::render::draw_panels(&dir.join(format!("{}-{}-compare.png", w.name, task.target)), &panels)?;
        }
    }
    if json {
        let first = &reports[0];
        let v = serde_json::json!({ "world": w.name, "goal": first["goal"], "path": first["path"], "affordances": first["affordances"], "runs": reports });
        say!("{}", serde_json::to_string_pretty(&v)?)?;
    } else {
        say!("world '{}' ({})", w.name, path.display())?;
        say!(
            "{:<10} {:<12} {:>7} {:>18} {:>10} {:>10} {:>10} {:>9}",
            "space",
            "kind",
            "areas",
            "goal (x, y, θ)",
            "to target",
            "path (m)",
            "mean gain",
            "ms"
        )?;
        for r in &reports {
            let g = &r["goal"];
            let goal = if g["none"].is_string() {
                format!("none: {}", g["none"].as_str().unwrap_or_default())
            } else {
                format!(
                    "({:.2}, {:.2}, {:.2})",
                    g["x"].as_f64().unwrap_or(f64::NAN),
                    g["y"].as_f64().unwrap_or(f64::NAN),
                    g["heading"].as_f64().unwrap_or(f64::NAN)
                )
            };
            let num = |v: &serde_json::Value| v.as_f64().map_or("-".to_string(), |x| format!("{x:.2}"));
            say!(
                "{:<10} {:<12} {:>7} {:>18} {:>10} {:>10} {:>10} {:>9.2}",
                r["space"].as_str().unwrap_or_default(),
                r["kind"].as_str().unwrap_or_default(),
                r["areas"].as_u64().unwrap_or(0),
                goal,
                num(&g["distance_to_target"]),
                num(&r["path"]["length"]),
                num(&r["path"]["mean_gain"]),
                r["ms"].as_f64().unwrap_or(0.0)
            )?;
        }
        if let Some(dir) = out_dir {
            say!(
                "pictures written to {} (PNG; grids also as map_server YAML + PGM, white = 1)",
                dir.display()
            )?;
        }
    }
    if let Some(b) = bag {
        b.finish().map_err(bad_at)?;
    }
    Ok(ExitCode::SUCCESS)
}
