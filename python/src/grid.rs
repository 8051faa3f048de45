//! `stam.Grid`: an occupancy grid from numpy (the ROS `OccupancyGrid` values, or a grey map
//! image) or from a map_server YAML, so a user's own map needs no files.

use crate::arrays;
use crate::errors::{file_err, stam_err};
use numpy::{PyArray2, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use stam::formats::rosmap;
use stam::geom::{Point2, Pose2};
use stam::space::{GridSpace, Occupancy, Space, UnknownPolicy};
use std::sync::Arc;

/// An occupancy grid in the ROS conventions: H × W cells, row 0 at the bottom, cell (0, 0)'s
/// lower-left corner at `origin`, `resolution` metres per cell.
#[pyclass(module = "stam", frozen)]
#[derive(Clone)]
pub struct Grid {
    /// The grid.
    pub grid: Arc<GridSpace>,
}

/// `unknown` as given: "lethal", "free", or a cost in [0, 1).
fn unknown_policy(obj: Option<&Bound<'_, PyAny>>) -> PyResult<UnknownPolicy> {
    let Some(obj) = obj else { return Ok(UnknownPolicy::Lethal) };
    if let Ok(s) = obj.extract::<String>() {
        return match s.as_str() {
            "lethal" => Ok(UnknownPolicy::Lethal),
            "free" => Ok(UnknownPolicy::Free),
            other => Err(PyValueError::new_err(format!(
                "unknown must be 'lethal', 'free' or a cost in [0, 1), got '{other}'"
            ))),
        };
    }
    let c: f64 = obj.extract().map_err(|_| {
        PyValueError::new_err("unknown must be 'lethal', 'free' or a cost in [0, 1)".to_string())
    })?;
    if !(0.0..1.0).contains(&c) {
        return Err(PyValueError::new_err(format!("unknown's cost must be in [0, 1), got {c}")));
    }
    Ok(UnknownPolicy::Cost(c as f32))
}

/// `v` if it is a resolution stam takes (metres per cell, in map_server's checked range).
pub fn resolution(v: f64) -> PyResult<f64> {
    let (lo, hi) = (rosmap::MIN_RESOLUTION, rosmap::MAX_RESOLUTION);
    if !(lo..=hi).contains(&v) {
        return Err(PyValueError::new_err(format!(
            "resolution must be in [{lo}, {hi}] metres per cell, got {v}"
        )));
    }
    Ok(v)
}

fn too_big(h: usize, w: usize) -> PyResult<()> {
    if h.saturating_mul(w) > rosmap::MAX_PIXELS {
        return Err(PyValueError::new_err(format!(
            "a grid of {h} × {w} cells is larger than the {} cells stam takes",
            rosmap::MAX_PIXELS
        )));
    }
    Ok(())
}

#[pymethods]
impl Grid {
    /// A grid from occupancy values as `nav_msgs/OccupancyGrid` holds them: an `int8` array of
    /// shape (H, W), row 0 at the bottom; 0 free, 100 occupied, −1 unknown (≥ 65 occupied,
    /// 1–64 free with that cost ÷ 100). `origin` is (x, y, yaw) of cell (0, 0)'s lower-left
    /// corner; `unknown` is "lethal" (the default), "free" or a cost in [0, 1).
    #[new]
    #[pyo3(signature = (occupancy, resolution, origin = None, unknown = None))]
    fn new(
        occupancy: &Bound<'_, PyAny>,
        resolution: f64,
        origin: Option<&Bound<'_, PyAny>>,
        unknown: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (data, shape) = arrays::exact::<i8>(occupancy, "occupancy", "int8", 2)?;
        too_big(shape[0], shape[1])?;
        let res = self::resolution(resolution)?;
        let origin = match origin {
            Some(o) => arrays::pose("origin", o)?,
            None => Pose2::default(),
        };
        let g = stam::formats::occupancy::grid_from_values(
            shape[1],
            shape[0],
            &data,
            res,
            origin,
            unknown_policy(unknown)?,
        )
        .map_err(stam_err)?;
        Ok(Self { grid: Arc::new(g) })
    }

    /// A grid from a grey map image as numpy holds it (`uint8`, shape (H, W), row 0 at the
    /// *top*, 0 black = occupied, 255 white = free), read as nav2's map_server reads a
    /// `trinary` map: occupied where (255 − v) / 255 > `occupied_thresh`, free where it is
    /// < `free_thresh`, unknown between (with `negate`, white is occupied).
    #[staticmethod]
    #[pyo3(signature = (image, resolution, origin = None, occupied_thresh = 0.65, free_thresh = 0.196, negate = false, unknown = None))]
    fn from_image(
        image: &Bound<'_, PyAny>,
        resolution: f64,
        origin: Option<&Bound<'_, PyAny>>,
        occupied_thresh: f64,
        free_thresh: f64,
        negate: bool,
        unknown: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let py = image.py();
        let (data, shape) = arrays::exact::<u8>(image, "image", "uint8", 2)?;
        too_big(shape[0], shape[1])?;
        let origin = match origin {
            Some(o) => arrays::pose("origin", o)?,
            None => Pose2::default(),
        };
        let yaml = rosmap::MapYaml {
            image: "<array>".into(),
            resolution,
            origin: vec![origin.x, origin.y, origin.heading],
            negate: rosmap::Negate::Bool(negate),
            occupied_thresh,
            free_thresh,
            mode: None,
        };
        let levels: Vec<u16> = data.iter().map(|&v| v as u16).collect();
        let g = rosmap::grid_from_levels(
            &yaml,
            shape[1],
            shape[0],
            &levels,
            255,
            "image",
            unknown_policy(unknown)?,
        )
        .map_err(|e| file_err(py, &e))?;
        Ok(Self { grid: Arc::new(g) })
    }

    /// A map_server map: its YAML file and the image it names.
    #[staticmethod]
    #[pyo3(signature = (path, unknown = None))]
    fn load(py: Python<'_>, path: std::path::PathBuf, unknown: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let policy = unknown_policy(unknown)?;
        let m = py.detach(|| rosmap::read(&path, policy)).map_err(|e| file_err(py, &e))?;
        Ok(Self { grid: Arc::new(m.grid) })
    }

    /// Columns W.
    #[getter]
    fn width(&self) -> usize {
        self.grid.width()
    }
    /// Rows H.
    #[getter]
    fn height(&self) -> usize {
        self.grid.height()
    }
    /// (H, W), as numpy gives an array's shape.
    #[getter]
    fn shape(&self) -> (usize, usize) {
        (self.grid.height(), self.grid.width())
    }
    /// Metres per cell.
    #[getter]
    fn resolution(&self) -> f64 {
        self.grid.resolution()
    }
    /// (x, y, yaw) of cell (0, 0)'s lower-left corner.
    #[getter]
    fn origin(&self) -> (f64, f64, f64) {
        let o = self.grid.origin();
        (o.x, o.y, self.grid.yaw())
    }
    /// The cells as `int8` occupancy, shape (H, W), row 0 at the bottom: 0 free, 100
    /// occupied, −1 unknown.
    #[getter]
    fn occupancy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i8>>> {
        let v: Vec<i8> = self
            .grid
            .cells()
            .iter()
            .map(|c| match c {
                Occupancy::Free => 0,
                Occupancy::Occupied => 100,
                Occupancy::Unknown => -1,
            })
            .collect();
        numpy::PyArray1::from_vec(py, v).reshape([self.grid.height(), self.grid.width()])
    }
    /// The cell (row, column) holding the world point (x, y), or None off the grid.
    fn cell_at(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        let a = self.grid.locate(Point2::new(x, y))?;
        Some((a / self.grid.width(), a % self.grid.width()))
    }
    fn __repr__(&self) -> String {
        let o = self.grid.origin();
        format!(
            "Grid({} × {} cells, resolution {} m, origin ({}, {}, {}))",
            self.grid.height(),
            self.grid.width(),
            self.grid.resolution(),
            o.x,
            o.y,
            self.grid.yaw()
        )
    }
}
