//! The e-module over time: s_E(t) and τ(t) for any t.
//!
//! A [`Timeline`] holds the entities that stand still (their `pose`), the ones that move along
//! a [`Track`] (keyframes, from the world file or a CSV of tracked people, `csv.rs`), and the
//! tasks with their time windows ([`TaskWindow`]). [`Timeline::at`] gives the checked
//! [`WorldState`] at t: every entity present at t, posed and with its velocity from the track,
//! and the tasks whose window holds t and whose target is present.
//!
//! A track is linear in position between keyframes and turns along the shorter arc in heading;
//! a keyframe without a heading takes the direction of motion. Before its first and after its
//! last keyframe the entity is absent, unless the track says `hold` (then it stands at the
//! first or last keyframe).
//!
//! People seen from elsewhere (a tracker on the robot, a script) join the state through
//! [`Timeline::at_with`]; a [`PeopleTracker`] keeps them between reports, with their history
//! and a timeout. Every door (the CLI, the ROS 2 node, Python) builds s_E(t) this one way.

mod csv;
mod tracker;

pub use csv::{parse as parse_tracks_csv, read_tracks_csv};
pub use tracker::{MOVING, PeopleTracker, Sighting};

use crate::geom::{Point2, Pose2, angle_diff, wrap_angle};
use crate::state::{Entity, StateError, Task, WorldState};
use serde::Deserialize;

pub use crate::temporal::MAX_TIME;

/// Largest |x| or |y| of a keyframe or a CSV track row, metres (10 000 km: any map on Earth).
pub const MAX_COORDINATE: f64 = 1e7;

/// One keyframe of a track: where the entity is at time t.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Keyframe {
    /// Time, seconds.
    pub t: f64,
    /// Position x, metres.
    pub x: f64,
    /// Position y, metres.
    pub y: f64,
    /// Heading, radians; `None`: the direction of motion.
    #[serde(default)]
    pub heading: Option<f64>,
}

/// A checked track: keyframes with strictly increasing, finite times and finite numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    keys: Vec<Keyframe>,
    hold: bool,
}

/// Errors in tracks and task windows. The `index` fields are 0-based keyframe positions.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TimelineError {
    /// A track without keyframes.
    #[error("track of '{0}' has no keyframe")]
    Empty(String),
    /// A NaN or infinite number.
    #[error("track of '{id}': keyframe {index} has a {what} that is not finite")]
    NotFinite {
        /// The entity.
        id: String,
        /// Keyframe position.
        index: usize,
        /// Which number.
        what: &'static str,
    },
    /// Times that do not increase.
    #[error("track of '{id}': keyframe {index} at t = {t} does not come after the one before (t = {before})")]
    NotIncreasing {
        /// The entity.
        id: String,
        /// Keyframe position.
        index: usize,
        /// Its time.
        t: f64,
        /// The previous time.
        before: f64,
    },
    /// A keyframe time beyond ±[`MAX_TIME`].
    #[error("track of '{id}': keyframe {index} at t = {t} is beyond ±1e12 s")]
    TimeRange {
        /// The entity.
        id: String,
        /// Keyframe position.
        index: usize,
        /// Its time.
        t: f64,
    },
    /// A keyframe position beyond ±[`MAX_COORDINATE`].
    #[error("track of '{id}': keyframe {index} at ({x}, {y}) is beyond ±1e7 m")]
    PlaceRange {
        /// The entity.
        id: String,
        /// Keyframe position.
        index: usize,
        /// x.
        x: f64,
        /// y.
        y: f64,
    },
    /// A window whose end comes before its start, or with a non-finite bound.
    #[error(
        "task {index} ({target}): window from {from} to {to} is not an interval with from ≤ to within ±1e12 s"
    )]
    BadWindow {
        /// Task position.
        index: usize,
        /// Its target.
        target: String,
        /// Start.
        from: f64,
        /// End.
        to: f64,
    },
    /// A task whose target never exists during its window.
    #[error("task {index} names '{target}', which exists at no time in the task's window")]
    TargetAbsent {
        /// Task position.
        index: usize,
        /// The target.
        target: String,
    },
    /// The state at some t is invalid (duplicate ids, unknown targets).
    #[error("{0}")]
    State(#[from] StateError),
}

impl Track {
    /// A checked track for entity `id`.
    pub fn new(id: &str, keys: Vec<Keyframe>, hold: bool) -> Result<Self, TimelineError> {
        if keys.is_empty() {
            return Err(TimelineError::Empty(id.into()));
        }
        for (index, k) in keys.iter().enumerate() {
            let bad = |what| TimelineError::NotFinite { id: id.into(), index, what };
            for (what, v) in [("time", k.t), ("x", k.x), ("y", k.y)] {
                if !v.is_finite() {
                    return Err(bad(what));
                }
            }
            if k.t.abs() > MAX_TIME {
                return Err(TimelineError::TimeRange { id: id.into(), index, t: k.t });
            }
            if k.x.abs() > MAX_COORDINATE || k.y.abs() > MAX_COORDINATE {
                return Err(TimelineError::PlaceRange { id: id.into(), index, x: k.x, y: k.y });
            }
            if k.heading.is_some_and(|h| !h.is_finite()) {
                return Err(bad("heading"));
            }
            if index > 0 && k.t <= keys[index - 1].t {
                return Err(TimelineError::NotIncreasing {
                    id: id.into(),
                    index,
                    t: k.t,
                    before: keys[index - 1].t,
                });
            }
        }
        Ok(Self { keys, hold })
    }

    /// The keyframes.
    pub fn keyframes(&self) -> &[Keyframe] {
        &self.keys
    }
    /// Time of the first and the last keyframe.
    pub fn span(&self) -> (f64, f64) {
        (self.keys[0].t, self.keys[self.keys.len() - 1].t)
    }
    /// Whether the entity exists at some time in [from, to].
    pub fn present_during(&self, from: f64, to: f64) -> bool {
        let (a, b) = self.span();
        self.hold || (from <= b && to >= a)
    }

    /// Heading at keyframe k: its own, else the direction of the motion through it.
    fn heading_at(&self, k: usize) -> f64 {
        if let Some(h) = self.keys[k].heading {
            return h;
        }
        let (a, b) = match (k.checked_sub(1), self.keys.get(k + 1)) {
            (_, Some(_)) => (k, k + 1),
            (Some(p), None) => (p, k),
            (None, None) => return 0.0,
        };
        let (p, q) = (self.keys[a], self.keys[b]);
        if (q.x - p.x).hypot(q.y - p.y) < 1e-9 { 0.0 } else { (q.y - p.y).atan2(q.x - p.x) }
    }

    /// Pose and velocity at t; `None` when the entity is absent then.
    pub fn at(&self, t: f64) -> Option<(Pose2, Point2)> {
        let (first, last) = self.span();
        let n = self.keys.len();
        let still = |k: usize| {
            let p = self.keys[k];
            Some((Pose2::new(p.x, p.y, wrap_angle(self.heading_at(k))), Point2::default()))
        };
        if t < first {
            return if self.hold { still(0) } else { None };
        }
        if t > last {
            return if self.hold { still(n - 1) } else { None };
        }
        // The segment [k, k + 1] holding t (the last keyframe itself at t = last).
        let k = self.keys.partition_point(|p| p.t <= t).saturating_sub(1).min(n.saturating_sub(2));
        if n == 1 {
            return still(0);
        }
        let (p, q) = (self.keys[k], self.keys[k + 1]);
        let s = ((t - p.t) / (q.t - p.t)).clamp(0.0, 1.0);
        let dt = q.t - p.t;
        let velocity = Point2::new((q.x - p.x) / dt, (q.y - p.y) / dt);
        let (h0, h1) = (self.heading_at(k), self.heading_at(k + 1));
        let heading = match (p.heading, q.heading) {
            // Moving with no heading given: face the motion.
            (None, None) if velocity.norm() > 1e-9 => velocity.y.atan2(velocity.x),
            _ => h0 + s * angle_diff(h1, h0),
        };
        let pose = Pose2::new(p.x + s * (q.x - p.x), p.y + s * (q.y - p.y), wrap_angle(heading));
        Some((pose, velocity))
    }
}

/// A task τ with the time window in which it holds.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskWindow {
    /// The task.
    pub task: Task,
    /// Start, seconds (`None`: always before).
    pub from: Option<f64>,
    /// End, seconds (`None`: forever after).
    pub to: Option<f64>,
}

impl TaskWindow {
    /// Whether the window holds t: from ≤ t < to, so that one task's window can end where the
    /// next one's begins without the two being active together.
    pub fn active(&self, t: f64) -> bool {
        self.from.is_none_or(|a| t >= a) && self.to.is_none_or(|b| t < b)
    }
}

/// One entity of the timeline: still (its own pose) or moving along a track.
#[derive(Debug, Clone, PartialEq)]
pub struct Actor {
    /// The entity; its pose is the still pose, or replaced by the track's at each t.
    pub entity: Entity,
    /// Its track, if it moves.
    pub track: Option<Track>,
}

/// s_E(t) and τ(t) for every t.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Timeline {
    actors: Vec<Actor>,
    tasks: Vec<TaskWindow>,
    sensors: std::sync::Arc<[crate::state::Sensor]>,
}

impl Timeline {
    /// A checked timeline: unique ids, valid windows, and every task's target present at some
    /// time in its window.
    pub fn new(actors: Vec<Actor>, tasks: Vec<TaskWindow>) -> Result<Self, TimelineError> {
        let mut seen = std::collections::HashSet::new();
        for a in &actors {
            if !seen.insert(a.entity.id.as_str()) {
                return Err(StateError::DuplicateId(a.entity.id.clone()).into());
            }
        }
        for (index, w) in tasks.iter().enumerate() {
            let (from, to) = check_window(index, w)?;
            if !w.task.kind.has_entity_target() {
                continue;
            }
            let present = actors.iter().find(|a| a.entity.id == w.task.target).map(|a| match &a.track {
                None => true,
                Some(t) => t.present_during(from, to),
            });
            match present {
                Some(true) => {}
                Some(false) => {
                    return Err(TimelineError::TargetAbsent { index, target: w.task.target.clone() });
                }
                None => {
                    return Err(StateError::UnknownEntity {
                        index,
                        kind: w.task.kind,
                        target: w.task.target.clone(),
                    }
                    .into());
                }
            }
        }
        Ok(Self { actors, tasks, sensors: std::sync::Arc::from([]) })
    }

    /// The same timeline with the world's fixed sensors, in every state it gives.
    pub fn with_sensors(mut self, sensors: Vec<crate::state::Sensor>) -> Self {
        self.sensors = sensors.into();
        self
    }
    /// The fixed sensors.
    pub fn sensors(&self) -> &[crate::state::Sensor] {
        &self.sensors
    }

    /// The entities that stand still (no track), as the world file poses them.
    pub fn entities_at_rest(&self) -> Vec<Entity> {
        self.actors.iter().filter(|a| a.track.is_none()).map(|a| a.entity.clone()).collect()
    }

    /// Replaces the tasks and their windows (a node's `/stam/tasks`). Each window is checked;
    /// a target need not be in the timeline (people reported to [`Timeline::at_with`] count),
    /// and a task is active only while its target is present.
    pub fn set_tasks(&mut self, tasks: Vec<TaskWindow>) -> Result<(), TimelineError> {
        for (index, w) in tasks.iter().enumerate() {
            check_window(index, w)?;
        }
        self.tasks = tasks;
        Ok(())
    }

    /// The entities.
    pub fn actors(&self) -> &[Actor] {
        &self.actors
    }
    /// The tasks with their windows.
    pub fn tasks(&self) -> &[TaskWindow] {
        &self.tasks
    }
    /// Whether anything moves.
    pub fn has_tracks(&self) -> bool {
        self.actors.iter().any(|a| a.track.is_some())
    }
    /// The times at which something starts, stops or changes: first and last keyframes and
    /// window bounds, sorted.
    pub fn span(&self) -> Option<(f64, f64)> {
        let times = self
            .actors
            .iter()
            .filter_map(|a| a.track.as_ref().map(Track::span))
            .flat_map(|(a, b)| [a, b])
            .chain(self.tasks.iter().flat_map(|w| w.from.into_iter().chain(w.to)));
        times.fold(None, |acc, t| match acc {
            None => Some((t, t)),
            Some((a, b)) => Some((f64::min(a, t), f64::max(b, t))),
        })
    }

    /// s_E(t) with τ(t): the entities present at t and the tasks active at t whose target is
    /// present. An entity on a track carries its positions of the last
    /// [`ContextFeature::HORIZON`](crate::learn::ContextFeature::HORIZON) seconds, every 0.5 s,
    /// as its [`Entity::history`](crate::state::Entity::history).
    pub fn at(&self, t: f64) -> Result<WorldState, TimelineError> {
        self.at_with(t, &[])
    }

    /// [`Timeline::at`] with entities reported from elsewhere (a tracker, a script): each
    /// replaces the pose, velocity and history of the world's entity of the same id (its kind
    /// stays, and its tags unless the report has some), or joins the state when no entity has
    /// it; a task whose target is reported is active in its window like any other.
    pub fn at_with(&self, t: f64, reported: &[Entity]) -> Result<WorldState, TimelineError> {
        let mut entities = Vec::with_capacity(self.actors.len() + reported.len());
        for a in self.actors.iter().filter(|a| !reported.iter().any(|r| r.id == a.entity.id)) {
            match &a.track {
                None => entities.push(a.entity.clone()),
                Some(track) => {
                    if let Some((pose, velocity)) = track.at(t) {
                        let mut e = a.entity.clone();
                        e.pose = pose;
                        e.velocity = velocity;
                        e.history = track_history(track, t);
                        entities.push(e);
                    }
                }
            }
        }
        for r in reported {
            let mut e = r.clone();
            if let Some(a) = self.actors.iter().find(|a| a.entity.id == r.id) {
                e.kind = a.entity.kind;
                if e.tags.is_empty() {
                    e.tags = a.entity.tags.clone();
                }
            }
            entities.push(e);
        }
        let tasks: Vec<Task> = self
            .tasks
            .iter()
            .filter(|w| {
                w.active(t)
                    && (!w.task.kind.has_entity_target() || entities.iter().any(|e| e.id == w.task.target))
            })
            .map(|w| w.task.clone())
            .collect();
        Ok(WorldState::new(t, entities, tasks)?.with_sensors(self.sensors.clone()))
    }
}

/// The bounds of a task window (±∞ where open), checked: finite where given, within
/// ±[`MAX_TIME`], from ≤ to.
fn check_window(index: usize, w: &TaskWindow) -> Result<(f64, f64), TimelineError> {
    let (from, to) = (w.from.unwrap_or(f64::NEG_INFINITY), w.to.unwrap_or(f64::INFINITY));
    let sane = |v: f64| v.is_finite() && v.abs() <= MAX_TIME;
    let finite = w.from.is_none_or(sane) && w.to.is_none_or(sane);
    if !finite || from > to {
        return Err(TimelineError::BadWindow { index, target: w.task.target.clone(), from, to });
    }
    Ok((from, to))
}

/// Where an entity on `track` was over the last [`ContextFeature::HORIZON`] seconds before `t`,
/// every 0.5 s, oldest first (the times it was absent left out).
///
/// [`ContextFeature::HORIZON`]: crate::learn::ContextFeature::HORIZON
fn track_history(track: &Track, t: f64) -> Vec<(f64, Point2)> {
    let steps = (crate::learn::ContextFeature::HORIZON / 0.5).round() as usize;
    (1..=steps)
        .rev()
        .filter_map(|k| {
            let then = t - 0.5 * k as f64;
            track.at(then).map(|(p, _)| (then, p.position()))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::{EntityKind, TaskKind};

    fn key(t: f64, x: f64, y: f64, heading: Option<f64>) -> Keyframe {
        Keyframe { t, x, y, heading }
    }

    #[test]
    fn tracks_interpolate_position_and_the_shorter_arc() {
        let tr = Track::new("a", vec![key(0.0, 0.0, 0.0, Some(3.0)), key(2.0, 2.0, 4.0, Some(-3.0))], false)
            .unwrap();
        let (p, v) = tr.at(1.0).unwrap();
        assert_eq!((p.x, p.y), (1.0, 2.0));
        assert_eq!((v.x, v.y), (1.0, 2.0));
        // From 3 to −3 rad the short way is through π, not through 0.
        assert!((p.heading.abs() - std::f64::consts::PI).abs() < 1e-9, "{}", p.heading);
        assert!(tr.at(-0.1).is_none() && tr.at(2.1).is_none(), "absent outside its keyframes");
        let held = Track::new("a", tr.keyframes().to_vec(), true).unwrap();
        assert_eq!(held.at(9.0).map(|(p, v)| (p.x, v.x)), Some((2.0, 0.0)));
        // No heading: the direction of motion.
        let tr = Track::new("b", vec![key(0.0, 0.0, 0.0, None), key(1.0, 0.0, 1.0, None)], false).unwrap();
        assert!((tr.at(0.5).unwrap().0.heading - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }

    #[test]
    fn bad_tracks_and_windows_are_refused() {
        let e = Track::new("a", vec![key(1.0, 0.0, 0.0, None), key(1.0, 1.0, 0.0, None)], false);
        assert!(matches!(e, Err(TimelineError::NotIncreasing { index: 1, .. })));
        let e = Track::new("a", vec![key(0.0, f64::NAN, 0.0, None)], false);
        assert!(matches!(e, Err(TimelineError::NotFinite { what: "x", .. })));
        assert!(matches!(Track::new("a", vec![], false), Err(TimelineError::Empty(_))));
        let walker = Actor {
            entity: Entity::new("bob", EntityKind::Person, Pose2::default()),
            track: Some(
                Track::new("bob", vec![key(0.0, 0.0, 0.0, None), key(5.0, 5.0, 0.0, None)], false).unwrap(),
            ),
        };
        let window = |from, to| TaskWindow { task: Task::new(TaskKind::Follow, "bob"), from, to };
        assert!(Timeline::new(vec![walker.clone()], vec![window(Some(1.0), Some(2.0))]).is_ok());
        let e = Timeline::new(vec![walker.clone()], vec![window(Some(6.0), Some(9.0))]);
        assert!(matches!(e, Err(TimelineError::TargetAbsent { .. })));
        let e = Timeline::new(vec![walker.clone()], vec![window(Some(3.0), Some(2.0))]);
        assert!(matches!(e, Err(TimelineError::BadWindow { .. })));
        let e = Timeline::new(vec![walker.clone(), walker], vec![]);
        assert!(matches!(e, Err(TimelineError::State(StateError::DuplicateId(_)))));
    }

    #[test]
    fn reported_entities_replace_or_join_the_worlds() {
        let walker = Actor {
            entity: Entity::new("bob", EntityKind::Person, Pose2::default()),
            track: Some(
                Track::new("bob", vec![key(0.0, 0.0, 0.0, None), key(5.0, 5.0, 0.0, None)], false).unwrap(),
            ),
        };
        let tl = Timeline::new(
            vec![walker],
            vec![TaskWindow { task: Task::new(TaskKind::Follow, "bob"), from: Some(1.0), to: None }],
        )
        .unwrap();
        let report = Entity::new("bob", EntityKind::Person, Pose2::new(9.0, 9.0, 1.0));
        let zoe = Entity::new("zoe", EntityKind::Person, Pose2::new(1.0, 2.0, 0.0));
        let s = tl.at_with(2.0, &[report, zoe]).unwrap();
        assert_eq!(s.entities().len(), 2);
        assert_eq!(s.entity("bob").map(|e| (e.pose.x, e.history.len())), Some((9.0, 0)));
        assert_eq!(s.entity("zoe").map(|e| e.pose.y), Some(2.0));
        assert_eq!(s.tasks().len(), 1);
        // Nothing reported: the world's own state.
        assert_eq!(tl.at_with(2.0, &[]).unwrap(), tl.at(2.0).unwrap());
        assert_eq!(tl.at(2.0).unwrap().entity("bob").map(|e| e.pose.x), Some(2.0));
    }

    #[test]
    fn the_state_at_t_holds_present_entities_and_active_tasks() {
        let bob = Actor {
            entity: Entity::new("bob", EntityKind::Person, Pose2::default()),
            track: Some(
                Track::new("bob", vec![key(10.0, 0.0, 0.0, None), key(20.0, 10.0, 0.0, None)], false)
                    .unwrap(),
            ),
        };
        let alice = Actor {
            entity: Entity::new("alice", EntityKind::Person, Pose2::new(1.0, 1.0, 0.0)),
            track: None,
        };
        let tasks = vec![
            TaskWindow { task: Task::new(TaskKind::Follow, "bob"), from: Some(10.0), to: Some(60.0) },
            TaskWindow { task: Task::new(TaskKind::Approach, "alice"), from: Some(60.0), to: None },
        ];
        let tl = Timeline::new(vec![bob, alice], tasks).unwrap();
        let s = tl.at(5.0).unwrap();
        assert_eq!(s.entities().len(), 1, "bob has not come yet");
        assert!(s.tasks().is_empty());
        let s = tl.at(15.0).unwrap();
        assert_eq!(s.entity("bob").map(|e| (e.pose.x, e.velocity.x)), Some((5.0, 1.0)));
        // Its recent positions come from the track: 4 s back it was 4 m behind, and 6 s back
        // it had not come yet (the oldest known position is at 10 s).
        let bob = s.entity("bob").unwrap();
        assert_eq!(bob.history.first().map(|h| h.0), Some(10.0));
        assert!((bob.trail(15.0, 4.0) - 4.0).abs() < 1e-9 && (bob.trail(15.0, 6.0) - 5.0).abs() < 1e-9);
        assert_eq!(s.tasks(), &[Task::new(TaskKind::Follow, "bob")]);
        let s = tl.at(70.0).unwrap();
        assert_eq!(s.tasks(), &[Task::new(TaskKind::Approach, "alice")]);
        assert_eq!(tl.span(), Some((10.0, 60.0)));
    }
}
