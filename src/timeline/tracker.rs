//! People reported from outside the world file: a tracker on the robot, a script, a recording.
//!
//! A [`PeopleTracker`] takes [`Sighting`]s (an id, a position and a velocity, maybe a
//! heading) as they come, and gives the people present at any later time as [`Entity`]s, with
//! their positions of the last [`ContextFeature::HORIZON`](crate::learn::ContextFeature::HORIZON)
//! seconds as their [`Entity::history`]. Fed to [`Timeline::at_with`](super::Timeline::at_with),
//! they replace the world's entities of the same id, so that every door (the ROS 2 node, the
//! Python `Live`, `stam play`) builds s_E(t) the same way: places as task targets, fixed
//! sensors, history and the world's own tracks included.
//!
//! A sighting without a heading takes the direction of motion while the person walks faster
//! than [`MOVING`], else the last heading known of them: from an earlier sighting, or from the
//! world's entity of the same id ([`PeopleTracker::seeded`]), else 0.

use crate::geom::{Point2, Pose2};
use crate::state::{Entity, EntityKind};
use std::collections::BTreeMap;

/// Slowest speed, m/s, that gives a person without a reported heading the heading of its
/// motion (a tracker's velocity of a standing person is noise).
pub const MOVING: f64 = 0.05;

/// How far back a person's positions are kept, seconds (the learned context's horizon).
const HORIZON: f64 = crate::learn::ContextFeature::HORIZON;

/// One report of one person.
#[derive(Debug, Clone, PartialEq)]
pub struct Sighting {
    /// The person's id (a tracker's track id or name).
    pub id: String,
    /// Where the person is, in the world's frame, metres.
    pub position: Point2,
    /// The person's velocity in the world's frame, m/s.
    pub velocity: Point2,
    /// The person's heading, radians, when the source knows it (`people_msgs` does not).
    pub heading: Option<f64>,
    /// Free tags (`people_msgs/Person` carries `tagnames` and `tags`: "name=value").
    pub tags: Vec<String>,
}

/// One person as last reported.
#[derive(Debug, Clone)]
struct Tracked {
    entity: Entity,
    /// When the person was last reported.
    last: f64,
    /// Earlier reports: (time, position), oldest first, within [`HORIZON`] of the last.
    trail: Vec<(f64, Point2)>,
}

/// The people a tracker reported, with when each was last seen and where they were before.
#[derive(Debug, Clone)]
pub struct PeopleTracker {
    seen: BTreeMap<String, Tracked>,
    /// Headings to start from, for people first reported standing.
    known: BTreeMap<String, f64>,
    /// A person not reported for longer than this (seconds) is absent; 0: only the people
    /// reported at the very time asked for are present.
    pub timeout: f64,
}

impl PeopleTracker {
    /// No one seen yet; people are absent `timeout` seconds after their last report.
    pub fn new(timeout: f64) -> Self {
        Self { seen: BTreeMap::new(), known: BTreeMap::new(), timeout }
    }

    /// [`PeopleTracker::new`], with the headings of `entities` (a world's) for the people
    /// first reported standing under the same id.
    pub fn seeded(timeout: f64, entities: &[Entity]) -> Self {
        let mut t = Self::new(timeout);
        t.known = entities.iter().map(|e| (e.id.clone(), e.pose.heading)).collect();
        t
    }

    /// Takes one sighting at time `now`. A report at a time before the person's last one is
    /// ignored (returns false): time does not go backwards for a person.
    pub fn report(&mut self, s: Sighting, now: f64) -> bool {
        let prev = self.seen.get(&s.id);
        if prev.is_some_and(|p| now < p.last) {
            return false;
        }
        let heading = match s.heading {
            Some(h) => h,
            None if s.velocity.norm() > MOVING => s.velocity.y.atan2(s.velocity.x),
            None => {
                prev.map(|p| p.entity.pose.heading).or_else(|| self.known.get(&s.id).copied()).unwrap_or(0.0)
            }
        };
        let mut trail = prev.map(|p| p.trail.clone()).unwrap_or_default();
        if let Some(p) = prev
            && p.last < now
        {
            trail.push((p.last, p.entity.pose.position()));
        }
        trail.retain(|(then, _)| now - *then <= HORIZON);
        let pose = Pose2::new(s.position.x, s.position.y, heading);
        let mut entity = Entity::new(s.id.clone(), EntityKind::Person, pose).moving(s.velocity);
        entity.tags = s.tags;
        self.seen.insert(s.id, Tracked { entity, last: now, trail });
        true
    }

    /// The people seen within the timeout before `now` (and not after it), by id, each with
    /// its positions of the last [`HORIZON`] seconds before its last report as its history.
    pub fn present(&self, now: f64) -> Vec<Entity> {
        self.seen
            .values()
            .filter(|p| p.last <= now && now - p.last <= self.timeout)
            .map(|p| {
                let mut e = p.entity.clone();
                e.history = p.trail.iter().copied().filter(|(then, _)| now - *then <= HORIZON).collect();
                e
            })
            .collect()
    }

    /// Forgets the people not reported within the timeout before `now` (their history too).
    pub fn prune(&mut self, now: f64) {
        let timeout = self.timeout;
        self.seen.retain(|_, p| now - p.last <= timeout.max(HORIZON));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(id: &str, x: f64, vx: f64) -> Sighting {
        Sighting {
            id: id.into(),
            position: Point2::new(x, 0.0),
            velocity: Point2::new(vx, 0.0),
            heading: None,
            tags: Vec::new(),
        }
    }

    #[test]
    fn people_time_out_keep_their_past_and_their_last_heading() {
        let bob = Entity::new("bob", EntityKind::Person, Pose2::new(0.0, 0.0, 3.0));
        let mut t = PeopleTracker::seeded(1.0, &[bob]);
        assert!(t.report(at("bob", 0.0, 0.0), 0.0));
        assert_eq!(t.present(0.0)[0].pose.heading, 3.0, "standing: the world's heading");
        assert!(t.report(at("alice", 1.0, 0.5), 0.0));
        assert!(t.report(at("alice", 1.5, 0.0), 1.0));
        let alice = t.present(1.0).into_iter().find(|e| e.id == "alice").unwrap();
        assert_eq!(alice.pose.heading, 0.0, "standing after walking east: east");
        assert_eq!(alice.history, vec![(0.0, Point2::new(1.0, 0.0))]);
        assert!(t.report(at("alice", 1.0, -1.0), 2.0));
        let alice = t.present(2.0).into_iter().find(|e| e.id == "alice").unwrap();
        assert!((alice.pose.heading - std::f64::consts::PI).abs() < 1e-12, "walking west");
        assert_eq!(alice.history.len(), 2);
        assert!(!t.report(at("alice", 0.0, 0.0), 1.5), "a report from the past is ignored");
        let ids: Vec<String> = t.present(2.5).into_iter().map(|e| e.id).collect();
        assert_eq!(ids, ["alice"], "bob timed out");
        assert!(t.present(1.9).iter().all(|e| e.id != "alice"), "not before her last report");
        assert!(t.report(at("alice", 1.0, 0.0), 20.0));
        assert!(t.present(20.0)[0].history.is_empty(), "a past older than the horizon is gone");
        t.prune(100.0);
        assert!(t.present(100.0).is_empty());
        let mut exact = PeopleTracker::new(0.0);
        exact.report(at("carol", 0.0, 0.0), 5.0);
        assert_eq!((exact.present(5.0).len(), exact.present(5.1).len()), (1, 0));
    }
}
