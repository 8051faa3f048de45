//! `stam.World` and `stam.RunResult`: a world file, one tick of its set of tasks τ(t), and
//! what the tick gives (β, the path, every A_E^i, A_E and the gain map m as numpy arrays).

use crate::errors::{file_err, stam_err};
use crate::grid::Grid;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::{PyIndexError, PyKeyError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use stam::report::GoalReport;
use stam::world::Built;
use std::sync::Arc;

/// Refuses a world with a team of robots: teams are not in the Python API yet (`stam run` and
/// `stam play` run them).
pub(crate) fn one_robot(world: &stam::world::World) -> PyResult<()> {
    if world.team.len() > 1 {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "world '{}' has a team of {} robots: teams are not in the Python API yet (`stam run` and `stam play` run them)",
            world.name,
            world.team.len()
        )));
    }
    Ok(())
}

/// A serde_json value as the Python object `json.loads` makes of it (None, bool, int, float,
/// str, list, dict), built directly rather than through a JSON string.
pub fn to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use pyo3::IntoPyObjectExt;
    use serde_json::Value;
    match v {
        Value::Null => Ok(py.None().into_bound(py)),
        Value::Bool(b) => b.into_bound_py_any(py),
        Value::Number(n) => match (n.as_i64(), n.as_u64(), n.as_f64()) {
            (Some(i), ..) => i.into_bound_py_any(py),
            (None, Some(u), _) => u.into_bound_py_any(py),
            (.., Some(f)) => f.into_bound_py_any(py),
            _ => Err(stam_err(format!("a number Python cannot hold: {n}"))),
        },
        Value::String(s) => s.into_bound_py_any(py),
        Value::Array(a) => {
            let list = PyList::empty(py);
            for x in a {
                list.append(to_py(py, x)?)?;
            }
            Ok(list.into_any())
        }
        Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, to_py(py, x)?)?;
            }
            Ok(d.into_any())
        }
    }
}

/// A world loaded from its RON file: the spaces E, the entities and tasks of s_E(t) and τ(t)
/// over time, the robot, and the layers every task composes into A_E.
#[pyclass(module = "stam", frozen)]
pub struct World {
    /// The world.
    pub world: Arc<stam::world::World>,
}

/// The index of a space given by position or name.
pub fn space_index(w: &stam::world::World, space: Option<&Bound<'_, PyAny>>) -> PyResult<usize> {
    let Some(s) = space else { return Ok(0) };
    if let Ok(i) = s.extract::<usize>() {
        return if i < w.spaces.len() {
            Ok(i)
        } else {
            Err(PyIndexError::new_err(format!(
                "the world has {} spaces; there is no space {i}",
                w.spaces.len()
            )))
        };
    }
    let name: String = s.extract()?;
    w.spaces.iter().position(|(n, ..)| *n == name).ok_or_else(|| {
        let names: Vec<&str> = w.spaces.iter().map(|(n, ..)| n.as_str()).collect();
        PyKeyError::new_err(format!("no space is named '{name}'; the world has {}", names.join(", ")))
    })
}

/// One map over a space as numpy `float32`: (H, W) with row 0 at the bottom on a grid, (n,)
/// on a graph or rooms.
pub fn map_array<'py>(py: Python<'py>, built: &Built, values: &[f32]) -> PyResult<Bound<'py, PyAny>> {
    let flat = PyArray1::from_slice(py, values);
    match built {
        Built::Grid(g) => Ok(flat.reshape([g.height(), g.width()])?.into_any()),
        _ => Ok(flat.into_any()),
    }
}

#[pymethods]
impl World {
    /// Loads and checks a world file (RON). A mistake in it raises `stam.FileFormatError`
    /// with its `file`, `line` and `column`.
    #[staticmethod]
    fn load(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        let w = py.detach(|| stam::world::load(&path)).map_err(|e| file_err(py, &e))?;
        Ok(Self { world: Arc::new(w) })
    }

    /// The world at another time t: s_E(t) and τ(t) from its tracks and task windows.
    fn at(&self, time: f64) -> PyResult<Self> {
        let mut w = (*self.world).clone();
        w.set_time(crate::arrays::finite("time", time)?).map_err(stam_err)?;
        Ok(Self { world: Arc::new(w) })
    }

    /// The same entities, tasks, robot and layers over your own map: `grid` becomes the
    /// world's one space (named `name`), its cost map made with the world's robot footprint.
    #[pyo3(signature = (grid, name = "grid"))]
    fn with_grid(&self, grid: &Grid, name: &str) -> PyResult<Self> {
        let w = self.world.with_grid(name, (*grid.grid).clone()).map_err(stam_err)?;
        Ok(Self { world: Arc::new(w) })
    }

    /// The world's name.
    #[getter]
    fn name(&self) -> &str {
        &self.world.name
    }
    /// The file it came from.
    #[getter]
    fn path(&self) -> std::path::PathBuf {
        self.world.path.clone()
    }
    /// The time t of s_E(t), seconds.
    #[getter]
    fn time(&self) -> f64 {
        self.world.time
    }
    /// The spaces, in file order: (name, kind, number of areas); kind is "grid", "topological"
    /// or "rooms".
    #[getter]
    fn spaces(&self) -> Vec<(String, &'static str, usize)> {
        self.world.spaces.iter().map(|(n, b, _)| (n.clone(), b.space().kind(), b.space().len())).collect()
    }
    /// The robot's start pose (x, y, heading).
    #[getter]
    fn robot(&self) -> (f64, f64, f64) {
        let r = self.world.robot;
        (r.x, r.y, r.heading)
    }
    /// The entities of s_E(t): dicts with id, kind, x, y, heading, vx, vy, tags.
    #[getter]
    fn entities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for e in self.world.state.entities() {
            let d = PyDict::new(py);
            d.set_item("id", &e.id)?;
            d.set_item("kind", format!("{:?}", e.kind).to_lowercase())?;
            d.set_item("x", e.pose.x)?;
            d.set_item("y", e.pose.y)?;
            d.set_item("heading", e.pose.heading)?;
            d.set_item("vx", e.velocity.x)?;
            d.set_item("vy", e.velocity.y)?;
            d.set_item("tags", e.tags.clone())?;
            list.append(d)?;
        }
        Ok(list)
    }
    /// The set of tasks τ(t) active at `time`, as `stam run --json` lists them (id, kind,
    /// target, primary, layers, layers_from).
    #[getter]
    fn tasks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let tasks = match self.world.state.primary() {
            Some(p) => stam::report::tasks(&self.world, p),
            None => Vec::new(),
        };
        to_py(py, &serde_json::to_value(tasks).map_err(|e| stam_err(e.to_string()))?)
    }

    /// One tick of the whole set τ(t) at `time` (default: the world's) on one space (index or
    /// name; default the first): A_E = φ(A_E^1, …), β for the primary task, and the path to it.
    #[pyo3(signature = (time = None, space = None))]
    fn run(
        &self,
        py: Python<'_>,
        time: Option<f64>,
        space: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<RunResult> {
        let world = match time {
            Some(t) => self.at(t)?.world,
            None => self.world.clone(),
        };
        one_robot(&world)?;
        let index = space_index(&world, space)?;
        let Some(primary) = world.state.primary().cloned() else {
            return Err(stam_err(format!("no task is active at t = {} s", world.time)));
        };
        let w = world.clone();
        let (report, outcome) =
            py.detach(move || stam::report::run(&w, index, &primary)).map_err(stam_err)?;
        Ok(RunResult { world, index, report, outcome })
    }

    fn __repr__(&self) -> String {
        let tasks: Vec<String> = self.world.state.tasks().iter().map(|t| t.id()).collect();
        format!(
            "World('{}', t = {} s, {} spaces, {} entities, tasks {{{}}})",
            self.world.name,
            self.world.time,
            self.world.spaces.len(),
            self.world.state.entities().len(),
            tasks.join(", ")
        )
    }
}

/// What one tick of a world gives: β (`goal`), the path, and the maps.
#[pyclass(module = "stam", frozen)]
pub struct RunResult {
    world: Arc<stam::world::World>,
    index: usize,
    report: stam::report::RunReport,
    outcome: stam::pipeline::Outcome,
}

#[pymethods]
impl RunResult {
    /// β as a dict (x, y, heading, area, gain, likelihood, admissible, distance_to_target,
    /// distance_to_task_targets), or None when no area affords the task (see `reason`).
    #[getter]
    fn goal<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        match &self.report.goal {
            GoalReport::None { .. } => Ok(None),
            g => to_py(py, &serde_json::to_value(g).map_err(|e| stam_err(e.to_string()))?).map(Some),
        }
    }
    /// Why there is no goal, or None.
    #[getter]
    fn reason(&self) -> Option<String> {
        match &self.report.goal {
            GoalReport::None { none } => Some(none.clone()),
            GoalReport::Found { .. } => None,
        }
    }
    /// The path to β: an (N, 2) float64 array of area centres in metres, or None.
    #[getter]
    fn path<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        let Some(p) = &self.outcome.path else { return Ok(None) };
        let space = self.world.spaces[self.index].1.space();
        let xy: Vec<f64> = p
            .areas
            .iter()
            .flat_map(|&a| {
                let c = space.centre(a);
                [c.x, c.y]
            })
            .collect();
        Ok(Some(PyArray1::from_vec(py, xy).reshape([p.areas.len(), 2])?))
    }
    /// The path's area ids (int64), or None.
    #[getter]
    fn path_areas<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<i64>>> {
        let p = self.outcome.path.as_ref()?;
        Some(PyArray1::from_iter(py, p.areas.iter().map(|&a| a as i64)))
    }
    /// The maps as float32 arrays, by name: each layer A_E^i (named `<task id>/<layer>` when
    /// the set has several tasks), "composed" (A_E), "gain" (m) and "cost". (H, W) with row 0
    /// at the bottom on a grid, (n,) on a graph or rooms.
    #[getter]
    fn maps<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (_, built, cost) = &self.world.spaces[self.index];
        let d = PyDict::new(py);
        for (name, m) in &self.outcome.layers {
            d.set_item(name, map_array(py, built, m)?)?;
        }
        d.set_item("composed", map_array(py, built, &self.outcome.composed)?)?;
        d.set_item("gain", map_array(py, built, &self.outcome.gain)?)?;
        d.set_item("cost", map_array(py, built, cost)?)?;
        Ok(d)
    }
    /// A_E alone, as in `maps["composed"]`.
    #[getter]
    fn composed<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        map_array(py, &self.world.spaces[self.index].1, &self.outcome.composed)
    }
    /// Metres per cell on a grid, else None.
    #[getter]
    fn resolution(&self) -> Option<f64> {
        match &self.world.spaces[self.index].1 {
            Built::Grid(g) => Some(g.resolution()),
            _ => None,
        }
    }
    /// (x, y, yaw) of cell (0, 0)'s lower-left corner on a grid, else None.
    #[getter]
    fn origin(&self) -> Option<(f64, f64, f64)> {
        match &self.world.spaces[self.index].1 {
            Built::Grid(g) => Some((g.origin().x, g.origin().y, g.yaw())),
            _ => None,
        }
    }
    /// (x, y, x + W·res, y + H·res): the grid's extent for `matplotlib.pyplot.imshow(…,
    /// origin="lower", extent=…)` (unrotated grids), else None.
    #[getter]
    fn extent(&self) -> Option<(f64, f64, f64, f64)> {
        match &self.world.spaces[self.index].1 {
            Built::Grid(g) => {
                let o = g.origin();
                let r = g.resolution();
                Some((o.x, o.x + g.width() as f64 * r, o.y, o.y + g.height() as f64 * r))
            }
            _ => None,
        }
    }
    /// The areas' positions, (n, 2) metres: cell centres, places, room anchors.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let space = self.world.spaces[self.index].1.space();
        let xy: Vec<f64> = (0..space.len())
            .flat_map(|a| {
                let c = space.centre(a);
                [c.x, c.y]
            })
            .collect();
        PyArray1::from_vec(py, xy).reshape([space.len(), 2])
    }
    /// The tick as `stam run --json` reports it for this space (one entry of its `runs`).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &serde_json::to_value(&self.report).map_err(|e| stam_err(e.to_string()))?)
    }
    fn __repr__(&self) -> String {
        let goal = match &self.report.goal {
            GoalReport::Found { x, y, .. } => format!("goal ({x:.2}, {y:.2})"),
            GoalReport::None { none } => format!("no goal: {none}"),
        };
        format!(
            "RunResult(world '{}', space '{}', t = {} s, {goal}, {} maps)",
            self.world.name,
            self.world.spaces[self.index].0,
            self.world.time,
            self.outcome.layers.len() + 3
        )
    }
}
