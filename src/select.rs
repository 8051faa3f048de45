//! Goal selection: β ∈ B′, the set of good poses.
//!
//! B′ is the set of areas whose likelihood in A_E is at least a threshold, that are not blocked
//! (lethal or cropped) and that the robot can reach (by a Dijkstra over unblocked areas from
//! its own area). Among them the goal is chosen by a [`Criterion`]: the top gain, the nearest by
//! path length (not straight line), the best area of the biggest connected region of B′ (by
//! total extent), or a weighted mix of the three. The goal pose faces the target when there is
//! one.

use crate::error::ParamError;
use crate::geom::{Point2, Pose2};
use crate::plan::AStar;
use crate::space::{AreaId, Space, Step};
use serde::{Deserialize, Serialize};

/// How to pick the goal among the admissible areas.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub enum Criterion {
    /// Highest gain (ties: nearest).
    #[default]
    TopScore,
    /// Shortest path from the robot.
    Nearest,
    /// Best gain within the connected admissible region of largest total extent.
    BiggestRegion,
    /// Weighted sum of normalised gain, nearness (1 − d/d_max) and region extent
    /// (extent / largest extent).
    Weighted {
        /// Weight of the gain.
        score: f64,
        /// Weight of nearness.
        nearness: f64,
        /// Weight of the region's extent.
        region: f64,
    },
}

/// Selection parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SelectParams {
    /// Smallest likelihood of an admissible area, in [0, 1].
    pub threshold: f32,
    /// How to choose.
    pub criterion: Criterion,
}

impl Default for SelectParams {
    fn default() -> Self {
        Self { threshold: 0.5, criterion: Criterion::TopScore }
    }
}

impl SelectParams {
    /// Checks the threshold and the weights.
    pub fn validate(&self) -> Result<(), ParamError> {
        let check = |what, ok, expected, value| ParamError::check("selection", what, ok, expected, value);
        check("threshold", (0.0..=1.0).contains(&self.threshold), "in [0, 1]", self.threshold as f64)?;
        if let Criterion::Weighted { score, nearness, region } = self.criterion {
            for (what, v) in
                [("weighted.score", score), ("weighted.nearness", nearness), ("weighted.region", region)]
            {
                check(what, v.is_finite() && v >= 0.0, "finite and ≥ 0", v)?;
            }
            check("weighted", score + nearness + region > 0.0, "weights not all 0", 0.0)?;
        }
        Ok(())
    }
}

/// The chosen goal β.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Goal {
    /// The goal area.
    pub area: AreaId,
    /// The goal pose: the area's centre, facing the target if there is one.
    pub pose: Pose2,
    /// Its gain.
    pub gain: f32,
    /// Its likelihood in A_E.
    pub likelihood: f32,
    /// Path length from the robot, metres.
    pub path_distance: f64,
    /// Total extent of its admissible region, m².
    pub region_extent: f64,
    /// Number of admissible areas |B′|.
    pub admissible: usize,
}

/// Why no goal could be chosen.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NoGoal {
    /// The robot's position is in no area of the space.
    #[error("the robot at ({x:.2}, {y:.2}) is outside the map")]
    RobotOutside {
        /// Robot x.
        x: f64,
        /// Robot y.
        y: f64,
    },
    /// No area reaches the likelihood threshold.
    #[error("no area has likelihood ≥ {threshold} (the best is {best})")]
    BelowThreshold {
        /// The threshold.
        threshold: f32,
        /// The highest likelihood found.
        best: f32,
    },
    /// Every area above the threshold is lethal or cropped.
    #[error("all {candidates} areas above the threshold are lethal or cropped")]
    AllBlocked {
        /// Areas above the threshold.
        candidates: usize,
    },
    /// None of the remaining areas can be reached from the robot.
    #[error("none of the {candidates} admissible areas is reachable from the robot")]
    Unreachable {
        /// Unblocked areas above the threshold.
        candidates: usize,
    },
    /// Inputs of the wrong length or bad parameters.
    #[error("{0}")]
    Invalid(String),
}

/// What selection looks at.
#[derive(Debug, Clone, Copy)]
pub struct SelectInput<'a> {
    /// A_E.
    pub likelihood: &'a [f32],
    /// The gain map m.
    pub gain: &'a [f32],
    /// Areas the robot may not enter (lethal or cropped).
    pub blocked: &'a [bool],
    /// The robot's pose.
    pub robot: Pose2,
    /// The task's target position, to face.
    pub target: Option<Point2>,
}

/// Chooses β ∈ B′.
pub fn select(space: &dyn Space, input: &SelectInput, params: &SelectParams) -> Result<Goal, NoGoal> {
    params.validate().map_err(|e| NoGoal::Invalid(e.to_string()))?;
    let n = space.len();
    if input.likelihood.len() != n || input.gain.len() != n || input.blocked.len() != n {
        return Err(NoGoal::Invalid(format!("selection maps must have {n} values")));
    }
    let p = input.robot.position();
    let start = space.locate(p).ok_or(NoGoal::RobotOutside { x: p.x, y: p.y })?;
    let above: Vec<AreaId> = (0..n).filter(|&a| input.likelihood[a] >= params.threshold).collect();
    if above.is_empty() {
        let best = input.likelihood.iter().copied().filter(|v| !v.is_nan()).fold(0.0, f32::max);
        return Err(NoGoal::BelowThreshold { threshold: params.threshold, best });
    }
    let unblocked: Vec<AreaId> = above.iter().copied().filter(|&a| !input.blocked[a]).collect();
    if unblocked.is_empty() {
        return Err(NoGoal::AllBlocked { candidates: above.len() });
    }
    // Reachability is a flood fill; path lengths come from a Dijkstra that stops at the first
    // area that settles the choice, except for the weighted mix, which needs them all.
    let mut reach = vec![UNSEEN; n];
    flood(space, start, &mut reach, 0, |b| !input.blocked[b]);
    let admissible: Vec<AreaId> = unblocked.iter().copied().filter(|&a| reach[a] == 0).collect();
    if admissible.is_empty() {
        return Err(NoGoal::Unreachable { candidates: unblocked.len() });
    }
    let regions = regions(space, &admissible);
    let region_extent = |a: AreaId| regions.extent[regions.of[a] as usize];
    let gain = |a: AreaId| input.gain[a] as f64;
    let mut planner = AStar::new();
    let mut nearest_of = |wanted: &dyn Fn(AreaId) -> bool| {
        planner
            .distances_until(space, start, Some(input.blocked), wanted)
            .map_err(|e| NoGoal::Invalid(e.to_string()))
    };
    let (area, dist) = match params.criterion {
        Criterion::TopScore | Criterion::BiggestRegion => {
            // The best gain (in the biggest region, for that criterion); ties go to the nearest.
            let biggest = regions.biggest();
            let eligible =
                |a: AreaId| params.criterion == Criterion::TopScore || regions.of[a] as usize == biggest;
            let best = admissible.iter().filter(|&&a| eligible(a)).map(|&a| gain(a)).fold(f64::MIN, f64::max);
            let (dist, hit) = nearest_of(&|a| {
                reach[a] == 0
                    && !input.blocked[a]
                    && input.likelihood[a] >= params.threshold
                    && eligible(a)
                    && gain(a) == best
            })?;
            (hit.unwrap_or(admissible[0]), dist)
        }
        Criterion::Nearest => {
            let (dist, hit) = nearest_of(&|a| !input.blocked[a] && input.likelihood[a] >= params.threshold)?;
            (hit.unwrap_or(admissible[0]), dist)
        }
        Criterion::Weighted { score, nearness, region } => {
            let (dist, _) = nearest_of(&|_| false)?;
            let gmax = admissible.iter().map(|&a| gain(a)).fold(0.0, f64::max).max(1e-12);
            let dmax = admissible.iter().map(|&a| dist[a]).fold(0.0, f64::max).max(1e-12);
            let emax = regions.extent.iter().copied().fold(0.0, f64::max).max(1e-12);
            let key = |a: AreaId| {
                score * gain(a) / gmax + nearness * (1.0 - dist[a] / dmax) + region * region_extent(a) / emax
            };
            let area = admissible
                .iter()
                .copied()
                .max_by(|&a, &b| key(a).total_cmp(&key(b)).then_with(|| dist[b].total_cmp(&dist[a])))
                .unwrap_or(admissible[0]);
            (area, dist)
        }
    };
    let c = space.centre(area);
    let heading = match input.target {
        Some(t) if t.dist(c) > 1e-9 => (t.y - c.y).atan2(t.x - c.x),
        _ => input.robot.heading,
    };
    Ok(Goal {
        area,
        pose: Pose2::new(c.x, c.y, heading),
        gain: input.gain[area],
        likelihood: input.likelihood[area],
        path_distance: dist[area],
        region_extent: region_extent(area),
        admissible: admissible.len(),
    })
}

/// Connected components of a subset of areas (through the space's neighbours).
struct Regions {
    /// Region index of each area (u32::MAX outside the subset).
    of: Vec<u32>,
    /// Total extent per region.
    extent: Vec<f64>,
}

impl Regions {
    fn biggest(&self) -> usize {
        (0..self.extent.len()).max_by(|&a, &b| self.extent[a].total_cmp(&self.extent[b])).unwrap_or(0)
    }
}

const OUT: u32 = u32::MAX;
const UNSEEN: u32 = u32::MAX - 1;

/// Gives `label` to `seed` and to every area reachable from it through areas that are still
/// [`UNSEEN`] in `of` and for which `inside` holds; returns their total extent.
fn flood(
    space: &dyn Space,
    seed: AreaId,
    of: &mut [u32],
    label: u32,
    inside: impl Fn(AreaId) -> bool,
) -> f64 {
    let mut stack = vec![seed];
    let mut steps: Vec<Step> = Vec::new();
    let mut total = 0.0;
    of[seed] = label;
    while let Some(a) = stack.pop() {
        total += space.extent(a);
        space.neighbours(a, &mut steps);
        for s in &steps {
            if of[s.to] == UNSEEN && inside(s.to) {
                of[s.to] = label;
                stack.push(s.to);
            }
        }
    }
    total
}

fn regions(space: &dyn Space, members: &[AreaId]) -> Regions {
    let mut of = vec![OUT; space.len()];
    for &a in members {
        of[a] = UNSEEN;
    }
    let mut extent = Vec::new();
    for &seed in members {
        if of[seed] == UNSEEN {
            let r = extent.len() as u32;
            extent.push(flood(space, seed, &mut of, r, |_| true));
        }
    }
    Regions { of, extent }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::space::GridSpace;

    /// Two admissible patches: a small one near the robot with the top gain, a big one far off.
    fn scene() -> (GridSpace, Vec<f32>, Vec<f32>) {
        let g = GridSpace::from_ascii(
            &["...............", "...............", "..............."],
            1.0,
            Point2::default(),
            ".",
            "",
        )
        .unwrap();
        let mut l = vec![0.0f32; g.len()];
        let mut gain = vec![0.2f32; g.len()];
        l[g.id(2, 1)] = 0.9;
        gain[g.id(2, 1)] = 0.95;
        for i in 8..15 {
            for j in 0..3 {
                l[g.id(i, j)] = 0.8;
                gain[g.id(i, j)] = 0.5 + 0.01 * i as f32;
            }
        }
        (g, l, gain)
    }

    fn pick(c: Criterion) -> Result<Goal, NoGoal> {
        let (g, l, gain) = scene();
        let blocked = vec![false; g.len()];
        let input = SelectInput {
            likelihood: &l,
            gain: &gain,
            blocked: &blocked,
            robot: Pose2::new(0.5, 1.5, 0.0),
            target: Some(Point2::new(5.0, 1.5)),
        };
        select(&g, &input, &SelectParams { threshold: 0.5, criterion: c })
    }

    #[test]
    fn criteria_choose_differently() {
        let (g, ..) = scene();
        let top = pick(Criterion::TopScore).unwrap();
        assert_eq!(top.area, g.id(2, 1));
        assert_eq!(top.admissible, 22);
        let near = pick(Criterion::Nearest).unwrap();
        assert_eq!(near.area, g.id(2, 1));
        let big = pick(Criterion::BiggestRegion).unwrap();
        assert_eq!(g.cell(big.area).0, 14, "best gain of the big patch");
        assert_eq!(big.region_extent, 21.0);
        let mix = pick(Criterion::Weighted { score: 0.0, nearness: 0.0, region: 1.0 }).unwrap();
        assert!(g.cell(mix.area).0 >= 8);
        // Facing the target at (5, 1.5).
        assert!(top.pose.heading.abs() < 1e-9);
        assert!((near.path_distance - 2.0).abs() < 1e-9);
    }

    #[test]
    fn no_goal_says_why() {
        let (g, l, gain) = scene();
        let mut blocked = vec![false; g.len()];
        let input = |b: &[bool], l: &[f32]| -> Result<Goal, NoGoal> {
            let i = SelectInput {
                likelihood: l,
                gain: &gain,
                blocked: b,
                robot: Pose2::new(0.5, 1.5, 0.0),
                target: None,
            };
            select(&g, &i, &SelectParams::default())
        };
        assert!(matches!(input(&blocked, &vec![0.1; g.len()]), Err(NoGoal::BelowThreshold { .. })));
        for (a, &v) in l.iter().enumerate() {
            blocked[a] = v >= 0.5;
        }
        assert!(matches!(input(&blocked, &l), Err(NoGoal::AllBlocked { candidates: 22 })));
        let mut wall = vec![false; g.len()];
        for j in 0..3 {
            wall[g.id(1, j)] = true;
        }
        assert!(matches!(input(&wall, &l), Err(NoGoal::Unreachable { .. })));
        let i = SelectInput {
            likelihood: &l,
            gain: &gain,
            blocked: &wall,
            robot: Pose2::new(-3.0, 0.0, 0.0),
            target: None,
        };
        assert!(matches!(select(&g, &i, &SelectParams::default()), Err(NoGoal::RobotOutside { .. })));
        let bad = SelectParams { threshold: f32::NAN, ..Default::default() };
        assert!(matches!(select(&g, &i, &bad), Err(NoGoal::Invalid(_))));
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        /// The early-stopping selection agrees with choosing over a full Dijkstra: the same best
        /// gain (in the biggest region for that criterion), at the smallest path length among
        /// the areas that tie with it; the nearest admissible area for `Nearest`.
        #[test]
        fn early_stop_agrees_with_a_full_search(
            walls in proptest::collection::vec(proptest::bool::weighted(0.2), 144),
            blocked in proptest::collection::vec(proptest::bool::weighted(0.1), 144),
            levels in proptest::collection::vec(0u8..4, 144),
            robot in 0usize..144,
        ) {
            let rows: Vec<String> = (0..12)
                .map(|r| (0..12).map(|c| if walls[r * 12 + c] { '#' } else { '.' }).collect())
                .collect();
            let rows: Vec<&str> = rows.iter().map(String::as_str).collect();
            let g = GridSpace::from_ascii(&rows, 1.0, Point2::default(), ".", "").unwrap();
            let l: Vec<f32> = levels.iter().map(|&v| v as f32 / 3.0).collect();
            let gain: Vec<f32> = levels.iter().map(|&v| 0.25 * v as f32).collect();
            let c = g.centre(robot);
            let input = SelectInput { likelihood: &l, gain: &gain, blocked: &blocked, robot: Pose2::new(c.x, c.y, 0.0), target: None };
            let dist = AStar::new().distances(&g, robot, Some(&blocked)).unwrap();
            let admissible: Vec<AreaId> =
                (0..g.len()).filter(|&a| l[a] >= 0.5 && !blocked[a] && dist[a].is_finite()).collect();
            for criterion in [Criterion::TopScore, Criterion::Nearest, Criterion::BiggestRegion] {
                let got = select(&g, &input, &SelectParams { threshold: 0.5, criterion });
                if admissible.is_empty() {
                    proptest::prop_assert!(got.is_err());
                    continue;
                }
                let goal = got.unwrap();
                proptest::prop_assert!((goal.path_distance - dist[goal.area]).abs() < 1e-9);
                let pool: Vec<AreaId> = match criterion {
                    Criterion::BiggestRegion => {
                        let r = regions(&g, &admissible);
                        let b = r.biggest();
                        admissible.iter().copied().filter(|&a| r.of[a] as usize == b).collect()
                    }
                    _ => admissible.clone(),
                };
                let want_gain = pool.iter().map(|&a| gain[a]).fold(f32::MIN, f32::max);
                let tied: Vec<AreaId> = match criterion {
                    Criterion::Nearest => admissible.clone(),
                    _ => pool.iter().copied().filter(|&a| gain[a] == want_gain).collect(),
                };
                let want_dist = tied.iter().map(|&a| dist[a]).fold(f64::INFINITY, f64::min);
                proptest::prop_assert!(tied.contains(&goal.area), "{criterion:?}: {} not among the best", goal.area);
                proptest::prop_assert!((goal.path_distance - want_dist).abs() < 1e-9, "{criterion:?}");
            }
        }
    }
}
