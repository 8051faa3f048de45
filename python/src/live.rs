//! `stam.Live`: the live loop stepped from a script, with people positions that come from
//! elsewhere (a tracker, a simulator, a dataset). Each tick gives the record `stam play --json`
//! prints; the GIL is released while it runs.

use crate::arrays;
use crate::errors::stam_err;
use crate::world::{World, map_array, space_index, to_py};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use stam::geom::{Point2, Pose2};
use stam::live::{Drive, LiveParams, RobotMode};
use stam::state::{Entity, EntityKind};
use std::collections::HashMap;
use std::sync::Arc;

/// What the loop borrows: the world and which of its spaces it runs on.
struct Owner {
    world: Arc<stam::world::World>,
    index: usize,
}

type LiveOf<'a> = stam::live::Live<'a>;

self_cell::self_cell!(
    /// The world and the live loop over one of its spaces, in one value.
    struct LiveCell {
        owner: Owner,
        #[not_covariant]
        dependent: LiveOf,
    }
);

/// The live loop over a world: A_E, β and the path kept up to date tick after tick, maps
/// re-evaluated only where the world changed.
#[pyclass(module = "stam")]
pub struct Live {
    cell: LiveCell,
    rate: f64,
    from: f64,
    ticks: usize,
    robot: Pose2,
    mode: RobotMode,
    /// Positions of people reported to `tick`, the last [`HORIZON`] seconds, oldest first.
    history: HashMap<String, Vec<(f64, Point2)>>,
}

/// How far back a reported person's positions are kept (the learned context's horizon).
const HORIZON: f64 = stam::learn::ContextFeature::HORIZON;

/// People as given to `tick`: `{"alice": (x, y, heading) or (x, y, heading, vx, vy)}`.
fn people(obj: &Bound<'_, PyAny>) -> PyResult<Vec<Entity>> {
    let d = obj
        .cast::<PyDict>()
        .map_err(|_| PyTypeError::new_err("people must be a dict {id: (x, y, heading[, vx, vy])}"))?;
    let mut out = Vec::with_capacity(d.len());
    for (k, v) in d.iter() {
        let id: String =
            k.extract().map_err(|_| PyTypeError::new_err("people's keys must be strings (the ids)"))?;
        let (p, _) = arrays::floats(&v, &format!("people['{id}']"), 1)?;
        let (pose, vel) = match p.as_slice() {
            [x, y, h] => (Pose2::new(*x, *y, *h), Point2::default()),
            [x, y, h, vx, vy] => (Pose2::new(*x, *y, *h), Point2::new(*vx, *vy)),
            _ => {
                return Err(PyValueError::new_err(format!(
                    "people['{id}'] must be (x, y, heading) or (x, y, heading, vx, vy), got {} values",
                    p.len()
                )));
            }
        };
        out.push(Entity::new(id, EntityKind::Person, pose).moving(vel));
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
    /// first tick is at `start` (default: the world's time).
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
        crate::world::one_robot(&world.world)?;
        if !(1e-3..=1e3).contains(&rate) {
            return Err(PyValueError::new_err(format!(
                "rate must be in [0.001, 1000] ticks per second, got {rate}"
            )));
        }
        let drive = Drive { speed, ..Drive::default() };
        drive.validate().map_err(stam_err)?;
        let mode = match robot {
            "drive" => RobotMode::Drive(drive),
            "fixed" => RobotMode::Fixed,
            other => {
                return Err(PyValueError::new_err(format!(
                    "robot must be 'drive' or 'fixed', got '{other}'"
                )));
            }
        };
        let robot_speed = matches!(mode, RobotMode::Drive(_)).then_some(speed);
        let horizon = stam::live::Horizon { seconds: horizon, robot_speed, ..Default::default() };
        let params = LiveParams { switch_margin: margin, full, horizon, ..LiveParams::default() };
        params.validate().map_err(stam_err)?;
        let index = space_index(&world.world, space)?;
        let from = arrays::finite("start", start.unwrap_or(world.world.time))?;
        let owner = Owner { world: world.world.clone(), index };
        let cell = LiveCell::try_new(owner, |o| {
            let (_, built, cost) = &o.world.spaces[o.index];
            stam::live::Live::with_tasks(built.space(), cost, o.world.task_layers.clone(), params)
        })
        .map_err(stam_err)?;
        Ok(Self { cell, rate, from, ticks: 0, robot: world.world.robot, mode, history: HashMap::new() })
    }

    /// One tick at time `t` (default: the start plus one step per tick so far). The state is
    /// the world's at t with `people` ({id: (x, y, heading[, vx, vy])}) replacing the world's
    /// entities of the same id or joining them; `robot` (x, y, heading) replaces the robot's
    /// pose. Returns the tick as one line of `stam play --json` (t, task, tasks, goal, reason,
    /// goal_changed, path_length, replanned, …, ms); with `maps=True` also "maps": {"composed":
    /// A_E, "gain": m} as float32 arrays.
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
        let t = t.unwrap_or(self.from + self.ticks as f64 * (1.0 / self.rate));
        if !(t.is_finite() && t.abs() <= stam::timeline::MAX_TIME) {
            return Err(PyValueError::new_err(format!("t must be finite and within ±1e12 s, got {t}")));
        }
        if let Some(r) = robot {
            let p = arrays::pose("robot", r)?;
            self.robot = p;
        }
        let mut reported = match people {
            Some(p) => self::people(p)?,
            None => Vec::new(),
        };
        for e in &mut reported {
            let h = self.history.entry(e.id.clone()).or_default();
            h.retain(|(then, _)| *then < t && t - *then <= HORIZON);
            e.history = h.clone();
            h.push((t, e.pose.position()));
        }
        let robot = self.robot;
        let (mode, dt) = (self.mode, 1.0 / self.rate);
        let cell = &mut self.cell;
        let (record, next) = py.detach(|| {
            cell.with_dependent_mut(|owner, live| {
                let state = owner.world.timeline.at_with(t, &reported).map_err(stam_err)?;
                let space = owner.world.spaces[owner.index].1.space();
                let tick = live.tick(&state, robot).map_err(stam_err)?;
                let record = stam::report::tick(&tick, space.len());
                let next = match (mode, &tick.path, &tick.goal) {
                    (RobotMode::Drive(d), Some(p), Ok(g)) => d.advance(space, p, robot, g.pose.heading, dt),
                    _ => robot,
                };
                Ok::<_, PyErr>((record, next))
            })
        })?;
        self.robot = next;
        self.ticks += 1;
        let out = to_py(py, &record)?;
        if maps {
            // One copy each, from the loop's own maps into numpy.
            let d = self.cell.with_dependent(|o, live| -> PyResult<Bound<'py, PyDict>> {
                let built = &o.world.spaces[o.index].1;
                let d = PyDict::new(py);
                d.set_item("composed", map_array(py, built, live.maps().composed())?)?;
                d.set_item("gain", map_array(py, built, live.maps().gain())?)?;
                Ok(d)
            })?;
            out.set_item("maps", d)?;
        }
        Ok(out)
    }

    /// The robot's pose (x, y, heading): where the last tick left it.
    #[getter]
    fn robot(&self) -> (f64, f64, f64) {
        (self.robot.x, self.robot.y, self.robot.heading)
    }
    /// Ticks so far.
    #[getter]
    fn ticks(&self) -> usize {
        self.ticks
    }
    fn __repr__(&self) -> String {
        let o = self.cell.borrow_owner();
        format!(
            "Live(world '{}', space '{}', {} Hz, {} ticks so far)",
            o.world.name, o.world.spaces[o.index].0, self.rate, self.ticks
        )
    }
}
