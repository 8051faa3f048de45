//! Where the warehouse tick's time goes: the scene of `cargo bench --bench live`
//! (`benches/worlds/warehouse.ron`, which reads nav2's map from `../shared/data`), ticked with
//! both people 0.1 m forward and back again, as the bench's `moved-0.1m` does.
//!
//! `cargo run --release --example live_stages [-- TICKS]` prints the median time of each stage
//! of `Live::tick` (maps, selection, planning, total) and the range of cells the planner
//! expanded on the ticks that replanned.

use stam::geom::Pose2;
use stam::live::{Live, LiveParams};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let ticks: usize = std::env::args().nth(1).map(|s| s.parse()).transpose()?.unwrap_or(400);
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/worlds/warehouse.ron");
    let world = stam::world::load(&path)?;
    let (_, built, cost) = world.spaces.first().ok_or("the world has no space")?;
    let mut live = Live::new(built.space(), cost, world.config.clone(), LiveParams::default())?;
    live.tick(&world.state, world.robot)?;
    let (mut stages, mut expanded) = (Vec::new(), Vec::new());
    for k in 1..=ticks {
        let mut state = world.state.clone();
        let dy = if k % 2 == 0 { 0.1 } else { 0.0 };
        for e in world.state.entities().iter().filter(|e| e.kind == stam::state::EntityKind::Person) {
            let p = Pose2::new(e.pose.x, e.pose.y + dy, e.pose.heading);
            state.update(world.state.time(), &e.id, p, e.velocity)?;
        }
        let tick = live.tick(&state, world.robot)?;
        stages.push(tick.times);
        if let (true, Some(p)) = (tick.replanned, &tick.path) {
            expanded.push(p.expanded);
        }
    }
    let median = |f: fn(&stam::live::StageTimes) -> f64| {
        let mut v: Vec<f64> = stages.iter().map(f).collect();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    println!(
        "{ticks} ticks, medians: maps {:.2} ms, selection {:.2} ms, planning {:.2} ms, total {:.2} ms",
        median(|t| t.maps),
        median(|t| t.select),
        median(|t| t.plan),
        median(|t| t.total)
    );
    if let (Some(lo), Some(hi)) = (expanded.iter().min(), expanded.iter().max()) {
        println!("{} replans, {lo}–{hi} cells expanded", expanded.len());
    }
    Ok(())
}
