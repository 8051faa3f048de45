//! The social-navigation metrics reviewers ask for, as HuNavSim's evaluator computes them
//! (Pérez-Higueras et al., "HuNavSim: A ROS 2 Human Navigation Simulator for Benchmarking
//! Human-Aware Robot Navigation", RA-L 2023; `hunav_evaluator/hunav_metrics.py`), over the
//! ticks of a run, under the evaluator's names.
//!
//! At every tick, d is the distance from the robot's centre to a person's, less the robot's
//! radius (the evaluator's `robot.radius`); the closest person is the one of least d.
//!
//! | name | what |
//! | --- | --- |
//! | `intimate_space_intrusions` | % of the ticks whose closest person has d < 0.45 m |
//! | `personal_space_intrusions` | % of the ticks with 0.45 ≤ d < 1.2 m |
//! | `social_space_intrusions` | % of the ticks with 1.2 ≤ d < 3.6 m |
//! | `minimum_distance_to_people` | the least d over every tick and person, metres |
//! | `avg_closest_person` | Σ over the ticks with people of the closest d less the person's radius, ÷ every tick |
//! | `time_not_moving` | (run time ÷ ticks) × the ticks whose linear speed < 0.001 m/s and angular speed < 0.01 rad/s |
//! | `path_length` | Σ of the robot's steps, metres |
//! | `cumulative_heading_changes` | Σ of \|the heading change\| between ticks, radians |
//!
//! As the evaluator does: a tick with nobody counts in no space (but in the ticks divided by),
//! the angular speed is compared signed (its `abs(r.angular_vel < 0.01)` takes the absolute value
//! of the comparison), and people have radius 0 here (stam's people are points; the evaluator's
//! agents carry their own). The robot's speeds at a tick are those of the step that led to it
//! (0 at the first tick), from its poses, as the evaluator reads them from the robot's state.

use crate::geom::{Point2, Pose2, angle_diff};
use serde::Serialize;

/// HuNavSim's space bounds, metres: intimate, personal, social.
const SPACES: [f64; 3] = [0.45, 1.2, 3.6];

/// The metrics, accumulated tick by tick ([`Social::observe`]).
#[derive(Debug, Clone, Default)]
pub struct Social {
    radius: f64,
    ticks: usize,
    first: Option<f64>,
    last: Option<(f64, Pose2)>,
    in_space: [usize; 3],
    min_distance: Option<f64>,
    closest_sum: f64,
    still: usize,
    path_length: f64,
    heading_changes: f64,
}

/// The metrics of a run, under HuNavSim's names.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SocialFigures {
    /// % of the ticks with the closest person within 0.45 m of the robot's edge.
    pub intimate_space_intrusions: f64,
    /// % of the ticks with the closest person 0.45–1.2 m from it.
    pub personal_space_intrusions: f64,
    /// % of the ticks with the closest person 1.2–3.6 m from it.
    pub social_space_intrusions: f64,
    /// The least distance from the robot's edge to a person, metres (none: nobody was there).
    pub minimum_distance_to_people: Option<f64>,
    /// The closest person's distance, summed over the ticks with people, ÷ every tick, metres.
    pub avg_closest_person: f64,
    /// Seconds the robot stood (its speeds under 0.001 m/s and 0.01 rad/s).
    pub time_not_moving: f64,
    /// Metres the robot went.
    pub path_length: f64,
    /// Radians the robot turned, every turn counted positive.
    pub cumulative_heading_changes: f64,
}

impl Social {
    /// Nothing seen yet, for a robot of radius `radius` metres.
    pub fn new(radius: f64) -> Self {
        Self { radius: if radius.is_finite() { radius.max(0.0) } else { 0.0 }, ..Self::default() }
    }

    /// The tick at `t`: the robot at `robot`, the people at `people`.
    pub fn observe(&mut self, t: f64, robot: Pose2, people: impl IntoIterator<Item = Point2>) {
        self.ticks += 1;
        self.first.get_or_insert(t);
        let here = robot.position();
        let closest = people
            .into_iter()
            .map(|p| p.dist(here) - self.radius)
            .fold(None, |m: Option<f64>, d| Some(m.map_or(d, |m| m.min(d))));
        if let Some(d) = closest {
            if let Some(k) = (0..3).find(|&k| d < SPACES[k] && (k == 0 || d >= SPACES[k - 1])) {
                self.in_space[k] += 1;
            }
            self.min_distance = Some(self.min_distance.map_or(d, |m| m.min(d)));
            self.closest_sum += d;
        }
        let (linear, angular) = match self.last {
            Some((then, prev)) => {
                let step = prev.position().dist(here);
                let turn = angle_diff(robot.heading, prev.heading);
                self.path_length += step;
                self.heading_changes += turn.abs();
                let dt = t - then;
                if dt > 0.0 { (step / dt, turn / dt) } else { (0.0, 0.0) }
            }
            None => (0.0, 0.0),
        };
        self.still += usize::from(linear < 0.001 && angular < 0.01);
        self.last = Some((t, robot));
    }

    /// The figures so far.
    pub fn figures(&self) -> SocialFigures {
        let n = self.ticks.max(1) as f64;
        let share = |k: usize| 100.0 * self.in_space[k] as f64 / n;
        let total = match (self.first, self.last) {
            (Some(a), Some((b, _))) => b - a,
            _ => 0.0,
        };
        SocialFigures {
            intimate_space_intrusions: share(0),
            personal_space_intrusions: share(1),
            social_space_intrusions: share(2),
            minimum_distance_to_people: self.min_distance,
            avg_closest_person: self.closest_sum / n,
            time_not_moving: total / n * self.still as f64,
            path_length: self.path_length,
            cumulative_heading_changes: self.heading_changes,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hand-worked case. A robot of radius 0.2 m at t = 0, 1, 2, 3 s: at (0, 0) facing +x,
    /// then (1, 0), then turning there to face +y, then standing; a person stands at (2, 0).
    ///
    /// - d = distance − 0.2: 1.8 (social), then 0.8 three times (personal): intimate 0 %,
    ///   personal 3/4 = 75 %, social 1/4 = 25 %; the least d 0.8; the closest person on
    ///   average (1.8 + 0.8 + 0.8 + 0.8) / 4 = 1.05 m.
    /// - The speeds of the steps that led to each tick: (0, 0) at the first, (1 m/s, 0), (0,
    ///   π/2 rad/s), (0, 0): the first and the last stand; a tick is 3 s / 4 ticks = 0.75 s, so
    ///   the robot stood 1.5 s.
    /// - It went 1 m and turned π/2.
    #[test]
    fn the_metrics_of_a_hand_worked_run() {
        let mut s = Social::new(0.2);
        let person = [Point2::new(2.0, 0.0)];
        let half = std::f64::consts::FRAC_PI_2;
        for (t, pose) in [
            (0.0, Pose2::new(0.0, 0.0, 0.0)),
            (1.0, Pose2::new(1.0, 0.0, 0.0)),
            (2.0, Pose2::new(1.0, 0.0, half)),
            (3.0, Pose2::new(1.0, 0.0, half)),
        ] {
            s.observe(t, pose, person);
        }
        let f = s.figures();
        let near = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(near(f.intimate_space_intrusions, 0.0), "{f:?}");
        assert!(near(f.personal_space_intrusions, 75.0) && near(f.social_space_intrusions, 25.0), "{f:?}");
        assert!(f.minimum_distance_to_people.is_some_and(|d| near(d, 0.8)), "{f:?}");
        assert!(near(f.avg_closest_person, 1.05), "{f:?}");
        assert!(near(f.time_not_moving, 1.5), "{f:?}");
        assert!(near(f.path_length, 1.0) && near(f.cumulative_heading_changes, half), "{f:?}");
        // Nobody there: no intrusion, no least distance, and the ticks still count.
        let mut alone = Social::new(0.2);
        alone.observe(0.0, Pose2::default(), []);
        alone.observe(1.0, Pose2::new(0.0, 0.0, -1.0), []);
        let f = alone.figures();
        assert_eq!((f.minimum_distance_to_people, f.avg_closest_person), (None, 0.0));
        // Turning clockwise in place is "not moving" to the evaluator (its signed comparison).
        assert!(near(f.time_not_moving, 1.0), "{f:?}");
        assert!(near(f.personal_space_intrusions + f.social_space_intrusions, 0.0));
    }
}
