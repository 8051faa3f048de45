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
use std::f64::consts::{FRAC_PI_2, PI};

/// How the expert chooses where to be.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ExpertStyle {
    /// The paper's setup: a distance in [d_min, d_max] and a bearing near straight behind, both
    /// drifting at random whatever the situation.
    #[default]
    Paper,
    /// The spot depends on the way the target is on and on its speed:
    /// - **openness** o ∈ [0, 1] from the width w of the way across the target's heading (how
    ///   far the floor runs to its left plus to its right, each out to 3 m:
    ///   [`GridSpace::way_across`](crate::space::GridSpace::way_across), the same function as
    ///   the `width` context feature): 0 for w ≤ 1.6 m (a doorway, a corridor), 1 for
    ///   w ≥ 4 m, linear in between;
    /// - **distance** near + o·(d_max − near) + T·v, near = 0.75·d_min and T = 1 s: close in
    ///   narrow ways, where a gap lets others cut in and the target is soon lost round a
    ///   corner, at the far end of the band in the open (Hall's personal zone ends at 1.2 m,
    ///   *The Hidden Dimension*, 1966), and a time headway on top, as followers keep a gap
    ///   that grows with speed (the s₀ + vT of car following: Treiber, Hennecke & Helbing,
    ///   Phys. Rev. E 62, 2000; people walking behind a leader match its speed: Rio, Rhea &
    ///   Warren, "Follow the leader", J. Vision 14, 2014);
    /// - **bearing** straight behind in narrow ways, up to 0.7 rad off it in the open (o·0.7),
    ///   on the side with more room, kept until the other side has 0.5 m more: people follow
    ///   behind where the way is narrow and behind and aside where it is wide, keeping the
    ///   leader in view (Gockley, Forlizzi & Simmons, "Natural person-following behavior for
    ///   social robots", HRI 2007).
    ///
    /// It drives like a walking follower: the target's pace as it is seen plus 0.9 × the
    /// range error, up to 1.2 m/s (comfortable walking is 1.3–1.5 m/s: Bohannon, Age and
    /// Ageing 26, 1997), heading for the spot while it lies ahead; when the target comes back
    /// towards it, it waits facing the target rather than turning round, and it backs away
    /// only under 0.6·d_min. The joystick noise, the reaction delay, the lags and a slow drift
    /// (±0.15 m, ±0.15 rad) stay.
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

/// Width of the way (across the target's heading) at which a place counts as narrow
/// (openness 0), and as open (openness 1), m.
const NARROW: f64 = 1.6;
const OPEN: f64 = 4.0;
/// In a narrow place the situational expert keeps this share of d_min, and backs away only
/// when the target comes closer than [`BACK_AWAY_SHARE`] of it.
const NARROW_SHARE: f64 = 0.75;
const BACK_AWAY_SHARE: f64 = 0.6;
/// The situational expert's time headway: metres more per m/s of the target's speed.
const HEADWAY: f64 = 1.0;
/// The situational expert's top speed, m/s: a person's comfortable walking speed is
/// 1.3–1.5 m/s (Bohannon, "Comfortable and maximum walking speed of adults aged 20–79 years",
/// Age and Ageing 1997); the paper's expert drives at up to 0.9 m/s.
const SITUATIONAL_TOP_SPEED: f64 = 1.2;
/// Largest bearing off straight behind in the open, rad.
const SIDE: f64 = 0.7;

/// Openness of a way `width` metres wide ([`ExpertStyle::Situational`]).
fn openness(width: f64) -> f64 {
    ((width - NARROW) / (OPEN - NARROW)).clamp(0.0, 1.0)
}

/// The situational expert's spot, without its drift, as (distance, bearing in the target's
/// frame): for a target on a way `width` wide, moving at `speed`, the expert keeping to `side`
/// (+1 its left, −1 its right). The rules are on [`ExpertStyle::Situational`].
pub fn situational_spot(width: f64, speed: f64, side: f64, cfg: &SimConfig) -> (f64, f64) {
    let o = openness(width);
    let near = NARROW_SHARE * cfg.d_min;
    (near + o * (cfg.d_max - near) + HEADWAY * speed, PI - side * SIDE * o)
}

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

    /// The situational style's (distance, bearing) for a target seen at `perceived`, moving
    /// at `speed`: [`situational_spot`] with the expert's side and drift.
    fn situational(
        &mut self,
        floor: &Floor,
        perceived: Pose2,
        speed: f64,
        cfg: &SimConfig,
        rng: &mut impl Rng,
    ) -> (f64, f64) {
        if rng.random::<f64>() < cfg.dt / 15.0 {
            self.drift = (0.05 * normal(rng), 0.05 * normal(rng));
        }
        self.drift.0 = (self.drift.0 + 0.01 * normal(rng)).clamp(-0.15, 0.15);
        self.drift.1 = (self.drift.1 + 0.01 * normal(rng)).clamp(-0.15, 0.15);
        let way = floor.grid().way_across(perceived, crate::learn::WIDTH_REACH);
        // The side with more room, kept until the other has 0.5 m more.
        if self.side == 0.0 || (way.0 - way.1) * self.side < -0.5 {
            self.side = if way.0 >= way.1 { 1.0 } else { -1.0 };
        }
        let (distance, bearing) = situational_spot(way.0 + way.1, speed, self.side, cfg);
        ((distance + self.drift.0).max(NARROW_SHARE * cfg.d_min), bearing + self.drift.1)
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
        // The speed the expert sees the target move at (the situational expert matches it).
        let mut pace = 0.0;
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
                pace = match (self.seen.front(), self.seen.get(1)) {
                    (Some(a), Some(b)) => a.position().dist(b.position()) / cfg.dt,
                    _ => 0.0,
                };
                (self.distance, self.bearing) = self.situational(floor, perceived, pace, cfg, rng);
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
        let to = |p: Point2| angle_diff((p.y - here.y).atan2(p.x - here.x), self.body.pose.heading);
        let (v, w) = match cfg.expert {
            ExpertStyle::Paper => {
                if d_target < cfg.d_min {
                    // Too close: back away while facing the target.
                    (-0.3, (2.0 * facing).clamp(-1.5, 1.5))
                } else if spot.dist(here) > 0.25 {
                    // Arrived means at the spot itself, not at an intermediate aim on the way to it.
                    let bearing = to(aim);
                    let v = (0.9 * aim.dist(here).max(0.3)).min(0.9) * (1.0 - (bearing.abs() / 1.0).min(1.0));
                    (v, (2.5 * bearing).clamp(-2.0, 2.0))
                } else {
                    // At the spot: face the target.
                    (0.0, (2.0 * facing).clamp(-1.5, 1.5))
                }
            }
            ExpertStyle::Situational => {
                // Speed from the range error on top of the target's pace (a follower matches
                // the leader's speed and closes the gap: Rio, Rhea & Warren, "Follow the leader:
                // visual control of speed in pedestrian following", J. Vision 2014); heading
                // for the spot while it lies ahead.
                let range = perceived.position().dist(here);
                let bearing = to(aim);
                if d_target < BACK_AWAY_SHARE * cfg.d_min {
                    (-0.3, (2.0 * facing).clamp(-1.5, 1.5))
                } else if (aim == spot && bearing.abs() > FRAC_PI_2)
                    || (spot.dist(here) < 0.25 && pace < 0.05)
                {
                    // The spot is behind (the target came back) or reached: wait, facing it.
                    (0.0, (2.0 * facing).clamp(-1.5, 1.5))
                } else {
                    let v = (pace + 0.9 * (range - self.distance)).clamp(0.0, SITUATIONAL_TOP_SPEED);
                    let v = v.max(if spot.dist(here) > 0.25 { 0.9 * spot.dist(here).min(0.3) } else { 0.0 });
                    (v * (1.0 - (bearing.abs() / 1.2).min(1.0)), (2.5 * bearing).clamp(-2.0, 2.0))
                }
            }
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
