//! The expert follower: a person on a joystick keeping the target between d_min and d_max,
//! mostly behind it and facing it.
//!
//! The expert reacts to where the target was `reaction` seconds ago. Their preferred spot is at a
//! distance drawn in [d_min, d_max] and a bearing near "behind" (both drift slowly, and are
//! redrawn now and then). They drive towards it with a proportional command, multiplied by
//! joystick noise; once close, they turn to face the target. Now and then they lag and stop
//! reacting for 0.5–1.5 s.
//!
//! With [`ExpertStyle::Situational`] the preferred spot depends on the situation, as people's
//! does (the rules are below, on [`ExpertStyle`]); [`ExpertStyle::Paper`] is the expert above.
//!
//! Too close (under d_min), they back away. They steer for the spot in a straight line when
//! their disc can drive it, else along stam's A* path over the floor's blocked cells, aiming at
//! the farthest of the next path cells they can reach in a straight line (pure pursuit).

use super::{Floor, SimConfig, Unicycle};
use crate::geom::{Point2, Pose2, angle_diff};
use crate::plan::{AStar, PlanRequest};
use crate::space::Space;
use rand::Rng;
use std::collections::VecDeque;
use std::f64::consts::PI;

/// How the expert chooses where to be.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ExpertStyle {
    /// The paper's setup: a distance in [d_min, d_max] and a bearing near straight behind, both
    /// drifting at random whatever the situation.
    #[default]
    Paper,
    /// The spot depends on the free space around the target and on whether it moves:
    /// - **openness** o ∈ [0, 1] from the target's clearance c (distance to the nearest wall):
    ///   0 for c ≤ 0.6 m (a corridor or doorway under 1.2 m wide), 1 for c ≥ 1.4 m, linear in
    ///   between;
    /// - **distance** d_min + o·(d_max − d_min): close in corridors, where a gap lets others cut
    ///   in and the target is soon lost round a corner, and at the far end of the band in open
    ///   rooms; 0.4 m more while the target stands still (slower than 0.1 m/s), to leave it its
    ///   personal space (Hall's personal zone ends at 1.2 m, the social one starts there: Hall,
    ///   *The Hidden Dimension*, 1966);
    /// - **bearing** straight behind in corridors, up to 0.8 rad to one side in the open
    ///   (o·0.8): people following someone walk behind them where the way is narrow and beside
    ///   and behind them where it is wide, keeping them in view (Gockley, Forlizzi & Simmons,
    ///   "Natural person-following behavior for social robots", HRI 2007, found following the
    ///   person's direction rather than their exact path the more natural). The side is drawn
    ///   per demonstration and again at each redraw.
    ///
    /// The joystick noise, the reaction delay, the lags and a slow drift (±0.15 m, ±0.15 rad)
    /// stay.
    Situational,
}

/// The simulated expert.
#[derive(Debug, Clone)]
pub struct Expert {
    /// The body.
    pub body: Unicycle,
    seen: VecDeque<Pose2>,
    distance: f64,
    bearing: f64,
    lag: f64,
    /// Situational style: the side (±1; 0 before the first draw) and the drift around the
    /// situation's spot.
    side: f64,
    drift: (f64, f64),
    planner: AStar,
}

/// Clearance at which a place counts as a corridor (openness 0), and as open (openness 1), m.
const NARROW: f64 = 0.6;
const OPEN: f64 = 1.4;
/// In a corridor the situational expert keeps this share of d_min, and backs away only when
/// the target comes closer than [`BACK_AWAY_SHARE`] of it.
const NARROW_SHARE: f64 = 0.75;
const BACK_AWAY_SHARE: f64 = 0.6;

fn normal(rng: &mut impl Rng) -> f64 {
    let u1: f64 = rng.random::<f64>().max(f64::MIN_POSITIVE);
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

impl Expert {
    /// An expert at rest in `body`.
    pub fn new(body: Unicycle, cfg: &SimConfig, rng: &mut impl Rng) -> Self {
        Self {
            body,
            seen: VecDeque::new(),
            distance: rng.random_range(cfg.d_min..=cfg.d_max),
            bearing: PI + 0.25 * normal(rng),
            lag: 0.0,
            side: 0.0,
            drift: (0.0, 0.0),
            planner: AStar::new(),
        }
    }

    /// How open the place at `p` is: 0 in a corridor, 1 in a room (see [`ExpertStyle`]).
    pub fn openness(floor: &Floor, p: Point2) -> f64 {
        ((floor.clearance(p, OPEN) - NARROW) / (OPEN - NARROW)).clamp(0.0, 1.0)
    }

    /// The situational style's (distance, bearing) for a target seen at `perceived`, moving
    /// at `speed`.
    fn situational(&mut self, floor: &Floor, perceived: Pose2, speed: f64, cfg: &SimConfig, rng: &mut impl Rng) -> (f64, f64) {
        if self.side == 0.0 || rng.random::<f64>() < cfg.dt / 15.0 {
            self.side = if rng.random::<bool>() { 1.0 } else { -1.0 };
            self.drift = (0.05 * normal(rng), 0.05 * normal(rng));
        }
        self.drift.0 = (self.drift.0 + 0.01 * normal(rng)).clamp(-0.15, 0.15);
        self.drift.1 = (self.drift.1 + 0.01 * normal(rng)).clamp(-0.15, 0.15);
        let o = Self::openness(floor, perceived.position());
        let stopped = if speed < 0.1 { 0.4 } else { 0.0 };
        let (near, far) = (NARROW_SHARE * cfg.d_min, cfg.d_max);
        let distance = near + o * (far - near) + stopped + self.drift.0;
        (distance.max(near), PI + self.side * 0.8 * o + self.drift.1)
    }

    /// One step, seeing the target at `target` now.
    pub fn step(&mut self, floor: &Floor, target: Pose2, cfg: &SimConfig, rng: &mut impl Rng) {
        self.seen.push_back(target);
        let delay = (cfg.reaction / cfg.dt).round() as usize;
        while self.seen.len() > delay + 1 {
            self.seen.pop_front();
        }
        let Some(&perceived) = self.seen.front() else { return };
        // Lags: the joystick is left where it was, the body coasts.
        if self.lag > 0.0 {
            self.lag -= cfg.dt;
            let v = 0.8 * self.body.v;
            self.body.step(floor, v, 0.0, cfg.dt);
            return;
        }
        if rng.random::<f64>() < cfg.lag_rate * cfg.dt {
            self.lag = rng.random_range(0.5..1.5);
        }
        match cfg.expert {
            ExpertStyle::Paper => {
                // The preferred spot drifts, and is redrawn about every 15 s.
                self.distance = (self.distance + 0.02 * normal(rng)).clamp(cfg.d_min, cfg.d_max);
                self.bearing = PI + angle_diff(self.bearing + 0.01 * normal(rng), PI).clamp(-0.6, 0.6);
                if rng.random::<f64>() < cfg.dt / 15.0 {
                    self.distance = rng.random_range(cfg.d_min..=cfg.d_max);
                    self.bearing = PI + 0.25 * normal(rng);
                }
            }
            ExpertStyle::Situational => {
                let speed = match (self.seen.front(), self.seen.get(1)) {
                    (Some(a), Some(b)) => a.position().dist(b.position()) / cfg.dt,
                    _ => 0.0,
                };
                (self.distance, self.bearing) = self.situational(floor, perceived, speed, cfg, rng);
            }
        }
        let grid = floor.grid();
        let mut spot = perceived
            .to_world(Point2::new(self.distance * self.bearing.cos(), self.distance * self.bearing.sin()));
        let here = self.body.pose.position();
        // A spot in (or too close to) a wall moves to the nearest open cell within 1.5 m.
        if !floor.plannable(spot) {
            let mut near = Vec::new();
            grid.areas_within(spot, 1.5, &mut near);
            if let Some(c) = near
                .iter()
                .filter(|&&a| !floor.blocked()[a])
                .map(|&a| grid.centre(a))
                .min_by(|a, b| a.dist2(spot).total_cmp(&b.dist2(spot)))
            {
                spot = c;
            }
        }
        let aim = self.aim(floor, here, spot);
        let d_target = target.position().dist(here);
        let jitter = 1.0 + cfg.noise * normal(rng);
        let t = target.position();
        let facing = angle_diff((t.y - here.y).atan2(t.x - here.x), self.body.pose.heading);
        let too_close = match cfg.expert {
            ExpertStyle::Paper => cfg.d_min,
            ExpertStyle::Situational => BACK_AWAY_SHARE * cfg.d_min,
        };
        let (v, w) = if d_target < too_close {
            // Too close: back away while facing the target.
            (-0.3, (2.0 * facing).clamp(-1.5, 1.5))
        } else if spot.dist(here) > 0.25 {
            // Arrived means at the spot itself, not at an intermediate aim on the way to it.
            let bearing = angle_diff((aim.y - here.y).atan2(aim.x - here.x), self.body.pose.heading);
            let v = (0.9 * aim.dist(here).max(0.3)).min(0.9) * (1.0 - (bearing.abs() / 1.0).min(1.0));
            (v, (2.5 * bearing).clamp(-2.0, 2.0))
        } else {
            // At the spot: face the target.
            (0.0, (2.0 * facing).clamp(-1.5, 1.5))
        };
        self.body.step(floor, v * jitter, w * jitter, cfg.dt);
    }

    /// Where to steer for `spot`: the spot itself when the way is clear, else the farthest of the
    /// next planned cells reachable in a straight line, else the middle of the body's cell.
    fn aim(&mut self, floor: &Floor, here: Point2, spot: Point2) -> Point2 {
        if floor.clear_segment(here, spot) {
            return spot;
        }
        let grid = floor.grid();
        let (Some(s), Some(g)) = (grid.locate(here), grid.locate(spot)) else { return spot };
        let req = PlanRequest { blocked: Some(floor.blocked()), ..PlanRequest::shortest(s, g) };
        let Ok(Some(p)) = self.planner.plan(grid, &req) else { return spot };
        p.areas[1.min(p.areas.len() - 1)..p.areas.len().min(16)]
            .iter()
            .rev()
            .map(|&a| grid.centre(a))
            .find(|&c| floor.clear_segment(here, c))
            .unwrap_or_else(|| grid.centre(s))
    }
}
