//! `stam run` and `stam play` for a world with a team of robots ([`stam::team`]).

use crate::bad;
use anyhow::Result;
use stam::geom::Pose2;
use stam::live::{PlayOptions, Schedule};
use stam::report::{PathReport, SummaryLine, TeamRunReport, TeamTickReport};
use stam::team::{TeamParams, TeamTick, closest_goals};
use stam::world::World;
use std::path::Path;
use std::process::ExitCode;

/// The team's panel, handed to `f`: the largest A_E over the robots' sets, every robot with
/// its β and path in its own colour.
fn with_panel(
    w: &World,
    team: &stam::team::Team,
    tick: &TeamTick,
    state: &stam::state::WorldState,
    poses: &[Pose2],
    title: &str,
    f: impl FnOnce(&stam::render::Panel) -> Result<()>,
) -> Result<()> {
    let (_, built, cost) = &w.spaces[0];
    let mut best = vec![0.0f32; built.space().len()];
    for r in (0..poses.len()).filter(|&r| tick.assignment[r].is_some()) {
        if let Some(live) = team.live(r) {
            for (b, v) in best.iter_mut().zip(live.maps().composed().iter()) {
                *b = b.max(*v);
            }
        }
    }
    let paths: Vec<Vec<usize>> =
        tick.robots.iter().map(|t| t.path.as_ref().map(|p| p.areas.clone()).unwrap_or_default()).collect();
    let marks: Vec<stam::render::TeamMark> = (0..poses.len())
        .map(|r| stam::render::TeamMark {
            id: &w.team[r].id,
            robot: poses[r],
            goal: tick.robots[r].goal.as_ref().ok().map(|g| g.pose),
            path: &paths[r],
        })
        .collect();
    let overlay = stam::render::Overlay { state: Some(state), team: &marks, ..Default::default() };
    f(&stam::render::Panel {
        title,
        built,
        values: &best,
        cost: Some(cost),
        overlay: &overlay,
        legend: "the largest A_E over the robots: 1 = affords a robot's tasks",
    })
}

/// `stam run` on a team world: one tick of the team on the world's first space.
pub fn run(w: &World, path: &Path, out_dir: Option<&Path>, json: bool) -> Result<ExitCode> {
    let mut team = w.team(0, TeamParams::default()).map_err(bad)?;
    let poses = w.robot_poses();
    let t0 = std::time::Instant::now();
    let tick = team.tick(&w.state, &poses).map_err(bad)?;
    let ms = t0.elapsed().as_secs_f64() * 1e3;
    let (space_name, built, _) = &w.spaces[0];
    if let Some(dir) = out_dir {
        crate::out_dir(dir)?;
        let title = format!("{} — a team of {} at t = {} s ({space_name})", w.name, w.team.len(), w.time);
        let file = dir.join(format!("{}-team.png", w.name));
        with_panel(w, &team, &tick, &w.state, &poses, &title, |panel| {
            Ok(stam::render::draw_panels(&file, &[*panel])?)
        })?;
    }
    if json {
        let ids: Vec<String> = w.team.iter().map(|m| m.id.clone()).collect();
        let mut report = TeamTickReport::of(&ids, &tick, built.space().len(), &poses);
        // Every robot's path, as a one-robot run gives it.
        for (r, robot) in report.robots.iter_mut().enumerate() {
            if let (Some(p), Some(live)) = (&tick.robots[r].path, team.live(r)) {
                let heading = tick.robots[r].goal.as_ref().ok().map(|g| g.pose.heading);
                robot.path = Some(PathReport::of(built.space(), p, live.maps().gain(), heading));
            }
        }
        let v = TeamRunReport { world: w.name.clone(), space: space_name.clone(), ms, tick: report };
        say!("{}", serde_json::to_string_pretty(&v)?)?;
        return Ok(ExitCode::SUCCESS);
    }
    say!(
        "world '{}' ({}): a team of {} robots at t = {} s on '{space_name}'",
        w.name,
        path.display(),
        w.team.len(),
        w.time
    )?;
    say!("{:<8} {:<18} {:>8} {:>22} {:>10}", "robot", "serves", "value", "goal (x, y, θ)", "path (m)")?;
    for (r, t) in tick.robots.iter().enumerate() {
        let slot = tick.assignment[r];
        let serves = slot.map_or("-".to_string(), |k| tick.slots[k].task.id());
        let value = slot.and_then(|k| tick.values[r][k]).map_or("-".to_string(), |v| format!("{v:.3}"));
        let goal = match &t.goal {
            Ok(g) => format!("({:.2}, {:.2}, {:.2})", g.pose.x, g.pose.y, g.pose.heading),
            Err(e) => format!("none: {e}"),
        };
        let length = t.path.as_ref().map_or("-".to_string(), |p| format!("{:.2}", p.length));
        say!("{:<8} {:<18} {:>8} {:>22} {:>10}", w.team[r].id, serves, value, goal, length)?;
    }
    if let Some(d) = closest_goals(&tick) {
        say!("closest two goals: {d:.2} m apart; {ms:.1} ms")?;
    }
    if let Some(dir) = out_dir {
        say!("picture written to {}", dir.join(format!("{}-team.png", w.name)).display())?;
    }
    Ok(ExitCode::SUCCESS)
}

/// What `stam play` asks of a team run.
pub struct Play<'a> {
    pub schedule: Schedule,
    pub options: PlayOptions,
    pub out: Option<&'a Path>,
    pub json: bool,
}

/// `stam play` on a team world: a loop over the library's team player
/// ([`stam::team::TeamPlayer`]); every robot drives along its own path.
pub fn play(w: &World, world_path: &Path, p: Play) -> Result<ExitCode> {
    let s = p.schedule;
    let mut player = w.team_player(0, &p.options, s.dt()).map_err(bad)?;
    let (space_name, built, _) = &w.spaces[0];
    let space = built.space();
    let (stem, every, mut anim) = crate::output::animation(p.out, &w.name, built, s.dt(), s.ticks)?;
    for k in 0..s.ticks {
        let t = s.time(k);
        let step = player.step(t)?;
        if p.json {
            say!(
                "{}",
                serde_json::to_string(&TeamTickReport::of(
                    player.ids(),
                    &step.tick,
                    space.len(),
                    &step.poses
                ))?
            )?;
        }
        if let Some(anim) = anim.as_mut()
            && k % every == 0
        {
            let title = format!("{} — a team of {} at t = {t:.1} s ({space_name})", w.name, step.poses.len());
            with_panel(w, player.team(), &step.tick, &step.state, &step.poses, &title, |panel| {
                Ok(anim.frame(panel)?)
            })?;
        }
    }
    if let Some(anim) = anim {
        anim.finish()?;
    }
    let figures = player.figures();
    if p.json {
        say!("{}", serde_json::to_string(&SummaryLine::new(&figures))?)?;
        return Ok(ExitCode::SUCCESS);
    }
    say!(
        "{}: {} ticks from t = {} s at {} Hz on '{space_name}', a team of {}: {} reassignments, mean tick {:.2} ms per robot",
        world_path.display(),
        s.ticks,
        s.from,
        s.rate,
        w.team.len(),
        figures.reassignments,
        player.mean_tick_ms()
    )?;
    for r in &figures.robots {
        let f = &r.figures;
        let band = match (f.band, f.robot_band_error_m) {
            (Some((lo, hi)), Some(e)) => format!("; band {lo}–{hi} m: {e:.2} m outside it on average"),
            _ => String::new(),
        };
        say!(
            "  {}: a goal in {} ticks, {:.1} goal switches per minute, a β lasts {:.2} s{band}",
            r.id,
            f.ticks_with_goal,
            f.switches_per_minute,
            f.mean_goal_lifetime_s
        )?;
        say!("    {}", crate::output::social_line(&f.social))?;
    }
    if let Some(closest) = figures.closest_goals_m {
        say!("closest two goals over the run: {closest:.2} m apart")?;
    }
    if let Some(s) = &stem {
        say!("wrote {}", s.with_extension("gif").display())?;
    }
    Ok(ExitCode::SUCCESS)
}
