//! Scenes built in code, for examples, tests and benchmarks.
//!
//! [`apartment`]: a 12 m × 8 m flat with five rooms, as an occupancy grid (5 cm cells, with
//! room labels) and as room outlines; a person to follow, another person, and a robot.
//!
//! ```text
//!  y=8 ┌──────────┬─────┬─────────┐
//!      │ bedroom  │bath │  hall   │      doors: bedroom–living, living–kitchen,
//!  y=5 ├──  ──────┴─────┼────  ───┤             bath–hall, hall–kitchen
//!      │   living   ·A  |kitchen B│      A: alice (followed), B: bob
//!  y=0 └────────────────┴─────────┘      R: robot, in the hall
//!     x=0              x=7       x=12
//! ```

use crate::Error;
use crate::geom::{Point2, Pose2};
use crate::space::{GridSpace, Occupancy, RoomOutline, SpaceError, UnknownPolicy};
use crate::state::{Entity, EntityKind, Task, TaskKind, WorldState};

/// A scene: a grid, room outlines over it, a state, a task and the robot's pose.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The occupancy grid, with room labels.
    pub grid: GridSpace,
    /// Room outlines drawn along the walls.
    pub rooms: Vec<RoomOutline>,
    /// The world state s_E(t).
    pub state: WorldState,
    /// The task τ.
    pub task: Task,
    /// The robot's pose.
    pub robot: Pose2,
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Point2> {
    vec![Point2::new(x0, y0), Point2::new(x1, y0), Point2::new(x1, y1), Point2::new(x0, y1)]
}

/// The apartment of the module docs, at `resolution` metres per cell (0.05 is the default
/// size, 240 × 160 cells).
pub fn apartment(resolution: f64) -> Result<Scene, Error> {
    if !(resolution.is_finite() && resolution > 0.0 && resolution <= 0.5) {
        return Err(SpaceError::BadResolution(resolution).into());
    }
    let (w, h) = ((12.0 / resolution).round() as usize, (8.0 / resolution).round() as usize);
    let mut cells = vec![Occupancy::Free; w * h];
    let half = 0.05_f64.max(0.5 * resolution);
    // Walls: (x0, y0, x1, y1) centre lines.
    let walls = [
        (0.0, 0.0, 12.0, 0.0),
        (0.0, 8.0, 12.0, 8.0),
        (0.0, 0.0, 0.0, 8.0),
        (12.0, 0.0, 12.0, 8.0),
        (7.0, 0.0, 7.0, 5.0),
        (0.0, 5.0, 12.0, 5.0),
        (6.0, 5.0, 6.0, 8.0),
        (9.0, 5.0, 9.0, 8.0),
    ];
    // Door openings: (x0, y0, x1, y1) stretches of wall left open.
    let doors = [(7.0, 1.5, 7.0, 3.1), (2.5, 5.0, 3.4, 5.0), (9.0, 6.0, 9.0, 6.9), (10.0, 5.0, 10.9, 5.0)];
    let furniture = [(1.0, 0.6, 2.2, 1.4), (0.3, 6.2, 2.3, 7.7), (10.8, 0.3, 11.7, 2.0)];
    let inside = |p: Point2, (x0, y0, x1, y1): (f64, f64, f64, f64), pad: f64| {
        p.x >= x0.min(x1) - pad
            && p.x <= x0.max(x1) + pad
            && p.y >= y0.min(y1) - pad
            && p.y <= y0.max(y1) + pad
    };
    for j in 0..h {
        for i in 0..w {
            let p = Point2::new((i as f64 + 0.5) * resolution, (j as f64 + 0.5) * resolution);
            let wall = walls.iter().any(|&r| inside(p, r, half))
                && !doors.iter().any(|&d| {
                    let (x0, y0, x1, y1) = d;
                    // Open across the wall's thickness, along the door's extent.
                    if x0 == x1 {
                        inside(p, (x0 - half, y0, x0 + half, y1), 0.0)
                    } else {
                        inside(p, (x0, y0 - half, x1, y0 + half), 0.0)
                    }
                });
            if wall || furniture.iter().any(|&f| inside(p, f, 0.0)) {
                cells[j * w + i] = Occupancy::Occupied;
            }
        }
    }
    let mut grid = GridSpace::new(w, h, resolution, Point2::default(), cells, UnknownPolicy::Lethal)?;
    let rooms = vec![
        RoomOutline { name: "living".into(), label: "living".into(), polygon: rect(0.0, 0.0, 7.0, 5.0) },
        RoomOutline { name: "kitchen".into(), label: "kitchen".into(), polygon: rect(7.0, 0.0, 12.0, 5.0) },
        RoomOutline { name: "bedroom".into(), label: "bedroom".into(), polygon: rect(0.0, 5.0, 6.0, 8.0) },
        RoomOutline { name: "bath".into(), label: "bathroom".into(), polygon: rect(6.0, 5.0, 9.0, 8.0) },
        RoomOutline { name: "hall".into(), label: "hall".into(), polygon: rect(9.0, 5.0, 12.0, 8.0) },
    ];
    for r in &rooms {
        grid.label_polygon(&r.polygon, &r.label)?;
    }
    let task = Task::new(TaskKind::Follow, "alice");
    let alice =
        Entity::new("alice", EntityKind::Person, Pose2::new(4.5, 2.6, 0.0)).moving(Point2::new(0.6, 0.0));
    let bob = Entity::new("bob", EntityKind::Person, Pose2::new(9.6, 3.2, std::f64::consts::PI));
    let state = WorldState::new(0.0, vec![alice, bob], vec![task.clone()]).map_err(|e| {
        SpaceError::OutOfRange { what: e.to_string(), expected: "a valid state", value: f64::NAN }
    })?;
    Ok(Scene { grid, rooms, state, task, robot: Pose2::new(10.5, 6.8, -std::f64::consts::FRAC_PI_2) })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::space::{Space, rooms_from_grid};

    #[test]
    fn apartment_has_its_rooms_and_doors() {
        let s = apartment(0.05).unwrap();
        assert_eq!((s.grid.width(), s.grid.height()), (240, 160));
        let rooms = rooms_from_grid(&s.grid, &s.rooms, 0.6).unwrap();
        let mut pairs: Vec<(String, String)> = rooms.doors().iter().map(|d| d.rooms.clone()).collect();
        pairs.sort();
        assert_eq!(
            pairs,
            vec![
                ("bath".to_string(), "hall".to_string()),
                ("kitchen".to_string(), "hall".to_string()),
                ("living".to_string(), "bedroom".to_string()),
                ("living".to_string(), "kitchen".to_string()),
            ]
        );
        let robot = s.grid.locate(s.robot.position()).unwrap();
        assert!(s.grid.passable(robot));
        assert_eq!(s.grid.label(robot), Some("hall"));
    }
}
