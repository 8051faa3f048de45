//! The target: it picks a random reachable free cell, plans a path there with stam's A*, follows
//! it by pure pursuit, then stops for a while and picks again.

use super::{Floor, SimConfig, Unicycle};
use crate::geom::{Point2, angle_diff};
use crate::plan::{AStar, PlanRequest};
use crate::space::Space;
use rand::Rng;

/// The randomly navigating target.
#[derive(Debug, Clone)]
pub struct Wanderer {
    /// The body.
    pub body: Unicycle,
    path: Vec<Point2>,
    next: usize,
    pause: f64,
    planner: AStar,
}

impl Wanderer {
    /// A target at rest.
    pub fn new(body: Unicycle) -> Self {
        Self { body, path: Vec::new(), next: 0, pause: 0.0, planner: AStar::new() }
    }

    fn new_goal(&mut self, floor: &Floor, rng: &mut impl Rng) {
        let (grid, blocked) = (floor.grid(), floor.blocked());
        let Some(start) = grid.locate(self.body.pose.position()) else { return };
        for _ in 0..50 {
            let g = rng.random_range(0..grid.len());
            if blocked[g] || grid.centre(g).dist(self.body.pose.position()) < 2.0 {
                continue;
            }
            let req = PlanRequest { blocked: Some(blocked), ..PlanRequest::shortest(start, g) };
            if let Ok(Some(p)) = self.planner.plan(grid, &req) {
                // Every 4th cell is enough for pure pursuit.
                let mut pts: Vec<Point2> = p.areas.iter().step_by(4).map(|&a| grid.centre(a)).collect();
                pts.push(grid.centre(g));
                self.path = pts;
                self.next = 0;
                return;
            }
        }
    }

    /// One step: pause, turn and drive along the current path.
    pub fn step(&mut self, floor: &Floor, cfg: &SimConfig, rng: &mut impl Rng) {
        if self.pause > 0.0 {
            self.pause -= cfg.dt;
            self.body.step(floor, 0.0, 0.0, cfg.dt);
            return;
        }
        if self.next >= self.path.len() {
            self.new_goal(floor, rng);
            if self.path.is_empty() {
                self.body.step(floor, 0.0, 0.0, cfg.dt);
                return;
            }
        }
        let here = self.body.pose.position();
        while self.next + 1 < self.path.len() && self.path[self.next].dist(here) < 0.5 {
            self.next += 1;
        }
        let aim = self.path[self.next];
        if aim.dist(here) < 0.15 {
            self.next += 1;
            if self.next >= self.path.len() {
                // Arrived: stop for 0–3 s.
                self.pause = rng.random_range(0.0..3.0);
                self.path.clear();
            }
            return;
        }
        let bearing = angle_diff((aim.y - here.y).atan2(aim.x - here.x), self.body.pose.heading);
        let w = (2.0 * bearing).clamp(-1.5, 1.5);
        // Turn on the spot when the aim is well off the heading.
        let v = if bearing.abs() > 0.8 { 0.0 } else { cfg.target_speed * (1.0 - bearing.abs() / 0.8) };
        if !self.body.step(floor, v, w, cfg.dt) {
            // Blocked (the follower or a corner): try again elsewhere.
            self.path.clear();
        }
    }
}
