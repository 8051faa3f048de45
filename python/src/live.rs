//! `stam.Live`: the live loop stepped from a script, with people positions that come from
//! elsewhere (a tracker, a simulator, a dataset). Each tick gives the record `stam play --json`
//! prints; the GIL is released while it runs.

use crate::arrays;
use crate::errors::stam_err;
use crate::world::{World, map_array, space_index, to_py};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use stam::geom::Point2;
use stam::live::{PlayOptions, Schedule};
use stam::report::{TeamTickReport, TickReport};
use stam::timeline::Sighting;
use std::sync::Arc;

/// What the loop borrows: the world and which of its spaces it runs on.
struct Owner {
    world: Arc<stam::world::World>,
    index: usize,
}

/// The library's player of a world: its robot, or its team.
enum PlayerOf<'a> {
    One(Box<stam::live::Player<'a>>),
    Team(Box<stam::team::TeamPlayer<'a>>),
}

self_cell::self_cell!(
    /// The world and the player over one of its spaces, in one value.
    struct PlayerCell {
        owner: Owner,
        #[not_covariant]
        dependent: PlayerOf,
    }
);

/// The live loop over a world: A_E, β and the path kept up to date tick after tick, maps
/// re-evaluated only where the world changed. A loop over the library's player
/// ([`stam::live::Player`], or [`stam::team::TeamPlayer`] for a world with a team of robots),
/// as `stam play` and the ROS 2 node are.
#[pyclass(module = "stam")]
pub struct Live {
    cell: PlayerCell,
    schedule: Schedule,
    ticks: usize,
}

/// People as given to `tick`: `{"alice": (x, y, heading) or (x, y, heading, vx, vy)}`.
fn people(obj: &Bound<'_, PyAny>) -> PyResult<Vec<Sighting>> {
    let d = obj
        .cast::<PyDict>()
        .map_err(|_| PyTypeError::new_err("people must be a dict {id: (x, y, heading[, vx, vy])}"))?;
    let mut out = Vec::with_capacity(d.len());
    for (k, v) in d.iter() {
        let id: String =
            k.extract().map_err(|_| PyTypeError::new_err("people's keys must be strings (the ids)"))?;
        let (p, _) = arrays::floats(&v, &format!("people['{id}']"), 1)?;
        let (position, heading, velocity) = match p.as_slice() {
            [x, y, h] => (Point2::new(*x, *y), *h, Point2::default()),
            [x, y, h, vx, vy] => (Point2::new(*x, *y), *h, Point2::new(*vx, *vy)),
            _ => {
                return Err(PyValueError::new_err(format!(
                    "people['{id}'] must be (x, y, heading) or (x, y, heading, vx, vy), got {} values",
                    p.len()
                )));
            }
        };
        out.push(Sighting { id, position, velocity, heading: Some(heading), tags: Vec::new() });
    }
    Ok(out)
}

#[pymethods]
impl Live {
    /// A loop over `world` on one of its spaces (index or name). `rate` is ticks per second
    /// (the time step of `tick()` without a time, and of the driving robot); `robot` is
    /// "drive" (the robot drives along its path at `speed` m/s) or "fixed"; `margin` is δ, the
    /// gain by which a new goal must beat the current one; `horizon` is h, the seconds ahead a
    /// fresh β must stay admissible for while people walk (0: β for the present only; the
    /// default is `stam play`'s: a driving robot's β is where it would stay longest while β
    /// stays admissible, as in `stam play`); `full` recomputes every map at every tick. The
    /// first tick is at `start` (default: the world's time). On a world with a team of robots
    /// every robot drives (or stands) so, and each tick is a line of `stam play --json` on it.
    #[new]
    #[pyo3(signature = (world, rate = 10.0, robot = "drive", speed = 0.5, margin = 0.05, horizon = stam::live::PLAY_HORIZON, full = false, space = None, start = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        world: &World,
        rate: f64,
        robot: &str,
        speed: f64,
        margin: f32,
        horizon: f64,
        full: bool,
        space: Option<&Bound<'_, PyAny>>,
        start: Option<f64>,
    ) -> PyResult<Self> {
        Schedule::check_rate(rate).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let drive = match robot {
            "drive" => true,
            "fixed" => false,
            other => {
                return Err(PyValueError::new_err(format!(
                    "robot must be 'drive' or 'fixed', got '{other}'"
                )));
            }
        };
        let options =
            PlayOptions { switch_margin: margin, full, horizon, ..PlayOptions::driving(drive, speed) };
        options.live_params().map_err(stam_err)?;
        let index = space_index(&world.world, space)?;
        let from = arrays::finite("start", start.unwrap_or(world.world.time))?;
        let schedule = Schedule { from, to: from, rate, ticks: 0 };
        let owner = Owner { world: world.world.clone(), index };
        let cell = PlayerCell::try_new(owner, |o| {
            if o.world.team.len() > 1 {
                o.world.team_player(o.index, &options, schedule.dt()).map(|p| PlayerOf::Team(Box::new(p)))
            } else {
                o.world.player(o.index, &options, schedule.dt()).map(|p| PlayerOf::One(Box::new(p)))
            }
        })
        .map_err(stam_err)?;
        Ok(Self { cell, schedule, ticks: 0 })
    }

    /// One tick at time `t` (default: the start plus one step per tick so far). The state is
    /// the world's at t with `people` ({id: (x, y, heading[, vx, vy])}) replacing the world's
    /// entities of the same id or joining them; `robot` (x, y, heading) replaces the robot's
    /// pose. Returns the tick as one line of `stam play --json` (schema, t, task, tasks, goal,
    /// reason, goal_changed, path_length, replanned, …, robot, ms); with `maps=True` also
    /// "maps": {"composed": A_E, "gain": m} as float32 arrays.
    #[pyo3(signature = (t = None, people = None, robot = None, maps = false))]
    fn tick<'py>(
        &mut self,
        py: Python<'py>,
        t: Option<f64>,
        people: Option<&Bound<'py, PyAny>>,
        robot: Option<&Bound<'py, PyAny>>,
        maps: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        // As `stam play` steps: from + k·dt with dt = 1 / rate, to the last bit.
        let t = t.unwrap_or(self.schedule.time(self.ticks));
        if !(t.is_finite() && t.abs() <= stam::timeline::MAX_TIME) {
            return Err(PyValueError::new_err(format!("t must be finite and within ±1e12 s, got {t}")));
        }
        let robot = robot.map(|r| arrays::pose("robot", r)).transpose()?;
        let reported = match people {
            Some(p) => self::people(p)?,
            None => Vec::new(),
        };
        let team = self.cell.with_dependent(|_, p| matches!(p, PlayerOf::Team(_)));
        if team && (robot.is_some() || maps) {
            return Err(PyValueError::new_err(
                "a team's loop takes no robot pose and gives no maps: each robot drives itself",
            ));
        }
        let cell = &mut self.cell;
        let record = py.detach(|| {
            cell.with_dependent_mut(|o, player| {
                let areas = o.world.spaces[o.index].1.space().len();
                let json = |v: serde_json::Result<serde_json::Value>| v.map_err(|e| stam_err(e.to_string()));
                match player {
                    PlayerOf::One(player) => {
                        if let Some(r) = robot {
                            player.set_robot(r);
                        }
                        for s in reported {
                            player.report(s, t);
                        }
                        let step = player.step(t).map_err(stam_err)?;
                        json(serde_json::to_value(TickReport::of(&step.tick, areas, step.robot)))
                    }
                    PlayerOf::Team(player) => {
                        for s in reported {
                            player.report(s, t);
                        }
                        let step = player.step(t).map_err(stam_err)?;
                        let r = TeamTickReport::of(player.ids(), &step.tick, areas, &step.poses);
                        json(serde_json::to_value(r))
                    }
                }
            })
        })?;
        self.ticks += 1;
        let out = to_py(py, &record)?;
        if maps {
            // One copy each, from the loop's own maps into numpy.
            let d = self.cell.with_dependent(|o, player| -> PyResult<Bound<'py, PyDict>> {
                let PlayerOf::One(player) = player else {
                    return Err(PyValueError::new_err("a team's loop gives no maps"));
                };
                let built = &o.world.spaces[o.index].1;
                let d = PyDict::new(py);
                d.set_item("composed", map_array(py, built, player.live().maps().composed())?)?;
                d.set_item("gain", map_array(py, built, player.live().maps().gain())?)?;
                Ok(d)
            })?;
            out.set_item("maps", d)?;
        }
        Ok(out)
    }

    /// The robot's pose (x, y, heading): where the last tick left it (a team's first robot).
    #[getter]
    fn robot(&self) -> (f64, f64, f64) {
        let r = self.cell.with_dependent(|_, p| match p {
            PlayerOf::One(p) => p.robot(),
            PlayerOf::Team(p) => p.poses()[0],
        });
        (r.x, r.y, r.heading)
    }
    /// Every robot's pose (x, y, heading), in the world's order: one for a one-robot world.
    #[getter]
    fn robots(&self) -> Vec<(f64, f64, f64)> {
        let poses = self.cell.with_dependent(|_, p| match p {
            PlayerOf::One(p) => vec![p.robot()],
            PlayerOf::Team(p) => p.poses().to_vec(),
        });
        poses.into_iter().map(|r| (r.x, r.y, r.heading)).collect()
    }
    /// Ticks so far.
    #[getter]
    fn ticks(&self) -> usize {
        self.ticks
    }
    /// The run's figures so far, as the summary line of `stam play --json` gives them: goal
    /// switches, how long a β lasts, the band, and the social-navigation metrics under
    /// HuNavSim's names (`intimate_space_intrusions`, `minimum_distance_to_people`, …); a
    /// team's per robot (`robots`), with `reassignments` and `closest_goals_m`.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = self.cell.with_dependent(|_, p| match p {
            PlayerOf::One(p) => serde_json::to_value(p.figures()),
            PlayerOf::Team(p) => serde_json::to_value(p.figures()),
        });
        to_py(py, &v.map_err(|e| stam_err(e.to_string()))?)
    }
    fn __repr__(&self) -> String {
        let o = self.cell.borrow_owner();
        format!(
            "Live(world '{}', space '{}', {} Hz, {} ticks so far)",
            o.world.name, o.world.spaces[o.index].0, self.schedule.rate, self.ticks
        )
    }
}
