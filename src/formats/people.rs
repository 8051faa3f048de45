//! People from `people_msgs/msg/People`, as a tracker publishes them: one [`Sighting`] per
//! person, in the global frame.
//!
//! The header's frame is joined to the global frame through TF ([`TfBuffer`]); a frame named
//! with or without a leading slash is the same frame, and an empty frame is the global one.
//! `people_msgs/Person` carries no orientation: the sightings have no heading, and the
//! [`PeopleTracker`](crate::timeline::PeopleTracker) gives them the direction of motion.

use crate::formats::msg::People;
use crate::formats::tf::TfBuffer;
use crate::geom::{Point2, Pose2};
use crate::timeline::Sighting;

/// The people of `m` in frame `global`, and what was skipped and why (no name, NaN, a frame
/// TF does not join to `global`).
pub fn sightings(m: &People, tf: &TfBuffer, global: &str) -> (Vec<Sighting>, Vec<String>) {
    let mut skipped = Vec::new();
    let frame = m.header.frame_id.trim_start_matches('/');
    let to_global = if frame.is_empty() || frame == global.trim_start_matches('/') {
        Ok(Pose2::default())
    } else {
        tf.lookup(global, frame)
    };
    let to_global = match to_global {
        Ok(p) => p,
        Err(e) => {
            skipped.push(format!("people in frame '{frame}': {e}"));
            return (Vec::new(), skipped);
        }
    };
    let turn = Pose2::new(0.0, 0.0, to_global.heading);
    let mut out = Vec::with_capacity(m.people.len());
    for p in &m.people {
        let (pos, vel) = (p.position, p.velocity);
        if p.name.is_empty() {
            skipped.push("a person without a name".into());
            continue;
        }
        if ![pos.x, pos.y, vel.x, vel.y].iter().all(|v| v.is_finite()) {
            skipped.push(format!("person '{}': position or velocity not finite", p.name));
            continue;
        }
        out.push(Sighting {
            id: p.name.clone(),
            position: to_global.to_world(Point2::new(pos.x, pos.y)),
            velocity: turn.to_world(Point2::new(vel.x, vel.y)),
            heading: None,
            tags: p.tagnames.iter().zip(&p.tags).map(|(n, t)| format!("{n}={t}")).collect(),
        });
    }
    (out, skipped)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::msg::{
        Header, Person, Point, Quaternion, TfMessage, Transform, TransformStamped, Vector3,
    };

    fn person(name: &str, x: f64, y: f64, vx: f64) -> Person {
        Person {
            name: name.into(),
            position: Point { x, y, z: 0.0 },
            velocity: Point { x: vx, y: 0.0, z: 0.0 },
            reliability: 1.0,
            ..Default::default()
        }
    }

    #[test]
    fn people_come_in_the_global_frame_and_bad_ones_are_skipped() {
        let mut tf = TfBuffer::new();
        let m = People {
            header: Header { frame_id: "/map".into(), ..Default::default() },
            people: vec![
                person("alice", 1.0, 2.0, 0.5),
                person("", 0.0, 0.0, 0.0),
                person("bob", f64::NAN, 0.0, 0.0),
            ],
        };
        let (seen, skipped) = sightings(&m, &tf, "map");
        assert_eq!(skipped.len(), 2, "{skipped:?}");
        assert_eq!(
            (seen.len(), seen[0].position, seen[0].velocity),
            (1, Point2::new(1.0, 2.0), Point2::new(0.5, 0.0))
        );
        // In the robot's frame, turned a quarter on the map: 1 m ahead is 1 m along map y.
        let half = std::f64::consts::FRAC_PI_2;
        tf.insert(&TfMessage {
            transforms: vec![TransformStamped {
                header: Header { frame_id: "map".into(), ..Default::default() },
                child_frame_id: "base_link".into(),
                transform: Transform {
                    translation: Vector3 { x: 5.0, y: 5.0, z: 0.0 },
                    rotation: Quaternion::from_yaw(half),
                },
            }],
        });
        let m = People {
            header: Header { frame_id: "base_link".into(), ..Default::default() },
            people: vec![person("carol", 1.0, 0.0, 1.0)],
        };
        let (seen, skipped) = sightings(&m, &tf, "map");
        assert!(skipped.is_empty());
        let c = &seen[0];
        assert!((c.position.x - 5.0).abs() < 1e-12 && (c.position.y - 6.0).abs() < 1e-12, "{c:?}");
        assert!(c.velocity.x.abs() < 1e-12 && (c.velocity.y - 1.0).abs() < 1e-12, "{c:?}");
        let m = People {
            header: Header { frame_id: "camera".into(), ..Default::default() },
            people: vec![person("dan", 0.0, 0.0, 0.0)],
        };
        assert!(sightings(&m, &tf, "map").1[0].contains("no transform"));
    }
}
