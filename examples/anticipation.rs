//! β for the present against β for 2.5 s ahead, on the bundled office floor: the live loop
//! follows bob as he walks (the robot at 1 m/s), once with each, and draws the goal switches
//! so far and the robot's distance to bob against time, with the band of the following
//! signature (docs/concepts.md, "Goals that anticipate people").
//!
//! `cargo run --release --example anticipation` → `docs/images/office-day-horizon.png`

use stam::live::{Drive, Horizon, Live, LiveParams, RunSummary, band_of};
use stam::render::{Chart, Series, draw_charts};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let w = stam::world::load(&root.join("worlds/office-day.ron"))?;
    let (_, built, cost) = &w.spaces[0];
    let space = built.space();
    let drive = Drive { speed: 1.0, ..Drive::default() };
    let (from, to, dt) = (10.0, 75.0, 0.1);
    let mut switches = Vec::new();
    let mut distance = Vec::new();
    let mut band = None;
    // As `stam play`: the horizon knows the driving robot's speed.
    let ahead = Horizon { robot_speed: Some(drive.speed), ..Horizon::ahead(2.5) };
    for (label, horizon) in [("β for t", Horizon::default()), ("β for [t, t + 2.5 s]", ahead)] {
        let params = LiveParams { horizon, ..LiveParams::default() };
        let mut live = Live::with_tasks(space, cost, w.task_layers.clone(), params)?;
        let mut robot = w.robot;
        let mut summary = RunSummary::new();
        let (mut n, mut s_pts, mut d_pts) = (0usize, Vec::new(), Vec::new());
        let ticks = ((to - from) / dt) as usize;
        for k in 0..=ticks {
            let t = from + k as f64 * dt;
            let state = w.timeline.at(t)?;
            let tick = live.tick(&state, robot)?;
            if let Some(task) = &tick.task {
                band = band_of(live.config(), task).or(band);
                if let Some(e) = state.entity(&task.target) {
                    d_pts.push((t, e.pose.position().dist(robot.position()), 0.0));
                }
            }
            summary.observe(&tick, &state, robot, band);
            n += usize::from(tick.goal_changed && k > 0);
            s_pts.push((t, n as f64, 0.0));
            if let (Some(p), Ok(g)) = (&tick.path, &tick.goal) {
                robot = drive.advance(space, p, robot, g.pose.heading, dt);
            }
        }
        let f = summary.figures(band);
        let label = format!("{label}: {:.1} switches/min", f.switches_per_minute);
        println!(
            "{label}, β lasts {:.2} s, robot {:.2} m outside the band",
            f.mean_goal_lifetime_s,
            f.robot_band_error_m.unwrap_or(f64::NAN)
        );
        switches.push(Series { label: label.clone(), points: s_pts });
        distance.push(Series { label, points: d_pts });
    }
    if let Some((lo, hi)) = band {
        for (v, name) in [(lo, "band, near edge"), (hi, "band, far edge")] {
            distance.push(Series {
                label: format!("{name} ({v} m)"),
                points: vec![(from, v, 0.0), (to, v, 0.0)],
            });
        }
    }
    let out = root.join("docs/images/office-day-horizon.png");
    draw_charts(
        &out,
        &[
            Chart {
                title: "office-day: goal switches so far".into(),
                x_label: "t (s)".into(),
                y_label: "switches".into(),
                series: switches,
            },
            Chart {
                title: "office-day: the robot's distance to bob".into(),
                x_label: "t (s)".into(),
                y_label: "distance (m)".into(),
                series: distance,
            },
        ],
    )?;
    println!("wrote {}", out.display());
    Ok(())
}
