//! `stam run` and `stam compare`: one tick of every task, on one space or all of them.

use crate::{bad, bad_at};
use anyhow::Result;
use std::process::ExitCode;

/// One tick's maps, goal and path into the bag, through the topic tree that `stam play` and
/// the node write ([`stam::formats::topics`]), with every layer under its own task.
pub(crate) fn write_bag(
    b: &mut stam::formats::bag::Bag,
    w: &stam::world::World,
    g: &stam::space::GridSpace,
    primary: &stam::state::Task,
    o: &stam::pipeline::Outcome,
) -> Result<()> {
    use stam::formats::topics::{Changes, Frame, MapsOf, TopicTree};
    let t = w.state.time();
    let mut tree = TopicTree::new("map", true);
    tree.map(b, t, g, &w.spaces[0].2)?;
    let frame = Frame {
        t,
        task: Some(primary),
        robot: w.robot,
        goal: o.goal.as_ref().ok().map(|g| g.pose),
        path: o.path.as_ref().map(|p| p.areas.as_slice()),
        config: &w.config,
        maps: MapsOf::Once(o),
        changes: Changes::ALL,
    };
    tree.tick(b, g, &frame)?;
    Ok(())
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
    if w.team.len() > 1 {
        if all_spaces || bag.is_some() {
            return Err(bad(
                "a world with a team of robots runs on its first space, without --bag: use `stam run` without them",
            ));
        }
        return crate::team::run(&w, path, out_dir, json);
    }
    let indices: Vec<usize> = if all_spaces { (0..w.spaces.len()).collect() } else { vec![0] };
    let mut reports = Vec::new();
    if let Some(dir) = out_dir {
        crate::out_dir(dir)?;
    }
    let Some(primary) = w.state.primary().cloned() else {
        return Err(bad(format!("no task is active at t = {} s", w.time)));
    };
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
    {
        let task = &primary;
        let mut outcomes = Vec::new();
        for &i in &indices {
            let (v, outcome) = stam::report::run(&w, i, task)?;
            if let (Some(b), 0, stam::world::Built::Grid(g)) = (bag.as_mut(), i, &w.spaces[i].1) {
                write_bag(b, &w, g, task, &outcome)?;
            }
            if let Some(dir) = out_dir {
                let (space_name, built, cost) = &w.spaces[i];
                let stem = format!("{}-{}-{}", w.name, task.target, space_name);
                let goal = outcome.goal.as_ref().ok().map(|g| g.pose);
                let path_areas = outcome.path.as_ref().map(|p| p.areas.clone()).unwrap_or_default();
                let overlay = stam::render::Overlay {
                    state: Some(&w.state),
                    robot: Some(w.robot),
                    goal,
                    path: &path_areas,
                    team: &[],
                };
                // (file name part, what it is, values)
                let mut maps: Vec<(String, String, Vec<f32>)> = Vec::new();
                if !all_spaces {
                    for (k, (_, m)) in outcome.layers.iter().enumerate() {
                        let (lt, n) = stam::report::layer_task(&w, k, task);
                        let (file, what) =
                            if w.config.layers.iter().any(|l| l.task.as_ref().is_some_and(|t| !t.same(task)))
                            {
                                (format!("{}.{n}", lt.id()), format!("A_E^{k} {n}, for {}", lt.id()))
                            } else {
                                (n.to_string(), format!("A_E^{k} {n}, for {}", lt.id()))
                            };
                        maps.push((file, what, m.to_vec()));
                    }
                    maps.push(("cost".into(), "cost".into(), cost.to_vec()));
                }
                let set: Vec<String> = w.state.tasks().iter().map(|t| t.id()).collect();
                maps.push((
                    "composed".into(),
                    format!("A_E of {{{}}}", set.join(", ")),
                    outcome.composed.to_vec(),
                ));
                maps.push(("gain".into(), "gain m".into(), outcome.gain.to_vec()));
                for (n, what, values) in &maps {
                    let title = format!("{} — {what} ({}, {})", w.name, space_name, built.space().kind());
                    let legend = match n.as_str() {
                        "cost" => "cost: 1 = lethal, not to be entered",
                        "gain" => "gain m = λ(1 − cost) + (1 − λ)·A_E",
                        "composed" => "A_E: 1 = the area affords the tasks",
                        _ => "A_E^i: 1 = the area affords its task",
                    };
                    stam::render::draw_map(
                        &dir.join(format!("{stem}-{n}.png")),
                        &title,
                        legend,
                        built,
                        values,
                        Some(cost),
                        &overlay,
                    )?;
                    if let stam::world::Built::Grid(grid) = built {
                        use stam::formats::rosmap::MapValues;
                        let meaning = if n == "cost" { MapValues::Cost } else { MapValues::Likelihood };
                        stam::formats::rosmap::write(
                            &dir.join(format!("{stem}-{n}.yaml")),
                            grid,
                            values,
                            meaning,
                        )?;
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
                    team: &[],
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
                    legend: "A_E: 1 = the area affords the tasks",
                })
                .collect();
            stam::render::draw_panels(&dir.join(format!("{}-{}-compare.png", w.name, task.target)), &panels)?;
        }
    }
    if json {
        let v = stam::report::WorldRunReport::new(&w, reports.clone());
        say!("{}", serde_json::to_string_pretty(&v)?)?;
    } else {
        say!("world '{}' ({})", w.name, path.display())?;
        let tasks: Vec<String> = w
            .state
            .tasks()
            .iter()
            .map(|t| {
                let p = t.same(&primary);
                let role = if p { "primary: the goal is for it; " } else { "" };
                format!("{} ({role}{})", t.id(), w.task_layers.source(t, p))
            })
            .collect();
        say!("tasks at t = {} s: {}", w.time, tasks.join(", "))?;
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
        use stam::report::GoalReport;
        let num = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.2}"));
        for r in &reports {
            let (goal, to_target) = match &r.goal {
                GoalReport::None { none } => (format!("none: {none}"), None),
                GoalReport::Found { x, y, heading, distance_to_target, .. } => {
                    (format!("({x:.2}, {y:.2}, {heading:.2})"), *distance_to_target)
                }
            };
            say!(
                "{:<10} {:<12} {:>7} {:>18} {:>10} {:>10} {:>10} {:>9.2}",
                r.space,
                r.kind,
                r.areas,
                goal,
                num(to_target),
                num(r.path.as_ref().map(|p| p.length)),
                num(r.path.as_ref().map(|p| p.mean_gain)),
                r.ms
            )?;
        }
        if w.state.tasks().len() > 1
            && let GoalReport::Found { distance_to_task_targets: d, .. } = &reports[0].goal
        {
            let parts: Vec<String> = w
                .state
                .tasks()
                .iter()
                .filter_map(|t| d.get(&t.id()).map(|v| format!("{v:.2} m from {} ({})", t.target, t.id())))
                .collect();
            say!("β on '{}' is {}", reports[0].space, parts.join(", "))?;
        }
        if let Some(dir) = out_dir {
            say!(
                "pictures written to {} (PNG; grids also as map_server YAML + PGM: mode scale, the cost as occupancy, likelihoods as 1 − occupancy)",
                dir.display()
            )?;
        }
    }
    if let Some(b) = bag {
        b.finish().map_err(bad_at)?;
    }
    Ok(ExitCode::SUCCESS)
}
