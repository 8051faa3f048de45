//! `stam.segment_rooms`: the rooms and doors of a map, as a label array and lists.

use crate::errors::stam_err;
use crate::grid::Grid;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use stam::segment::{Params, segment_grid};

/// Rooms and doors found in a map.
#[pyclass(module = "stam", frozen)]
pub struct Rooms {
    seg: stam::segment::Segmentation,
    /// Labels in image order (row 0 at the top) rather than the grid's.
    top_down: bool,
}

/// Segments a map into rooms and doors (watershed on the clearance, merged by persistence).
/// `map` is a `stam.Grid` (its free cells are floor; unknown ones never are), or a grey
/// `uint8` image (row 0 at the top; then `resolution` in metres per pixel is needed, and
/// pixels are read as ipa_room_segmentation and the room-segmentation benchmark read them:
/// grey ≥ 250 free, everything else occupied).
/// `min_room_area` (m²): smaller rooms join a neighbour; `door_width` (metres): the narrowest
/// opening listed as a door and the widest that separates two rooms.
#[pyfunction]
#[pyo3(signature = (map, resolution = None, min_room_area = 2.5, door_width = (0.5, 2.0)))]
pub fn segment_rooms(
    py: Python<'_>,
    map: &Bound<'_, PyAny>,
    resolution: Option<f64>,
    min_room_area: f64,
    door_width: (f64, f64),
) -> PyResult<Rooms> {
    let (grid, top_down) = match map.cast::<Grid>() {
        Ok(g) => {
            if resolution.is_some() {
                return Err(PyValueError::new_err("resolution is for an image; a Grid has its own"));
            }
            (g.get().grid.clone(), false)
        }
        Err(_) => {
            let Some(res) = resolution else {
                return Err(PyValueError::new_err(
                    "an image needs resolution= (metres per pixel); or pass a stam.Grid",
                ));
            };
            let res = crate::grid::resolution(res)?;
            let (data, shape) = crate::arrays::exact::<u8>(map, "map", "uint8", 2)?;
            let img = stam::formats::rosmap::GreyImage {
                width: shape[1],
                height: shape[0],
                grey: data.iter().map(|&v| v as f64 / 255.0).collect(),
            };
            let g = stam::segment::grid_of_image(&img, res, stam::geom::Point2::new(0.0, 0.0))
                .map_err(stam_err)?;
            (std::sync::Arc::new(g), true)
        }
    };
    let params = Params { min_room_area, door_width, ..Params::default() };
    params.validate().map_err(stam_err)?;
    let seg = py.detach(|| segment_grid(&grid, &params)).map_err(stam_err)?;
    Ok(Rooms { seg, top_down })
}

#[pymethods]
impl Rooms {
    /// Per cell, the room id (1, 2, …; 0 for none), uint32 of the map's shape (H, W): row 0
    /// at the top for an image, at the bottom for a Grid (each in its input's order).
    #[getter]
    fn labels<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<u32>>> {
        let (w, h) = (self.seg.width, self.seg.height);
        let v: Vec<u32> = if self.top_down {
            (0..h).rev().flat_map(|j| self.seg.labels[j * w..(j + 1) * w].iter().copied()).collect()
        } else {
            self.seg.labels.clone()
        };
        PyArray1::from_vec(py, v).reshape([h, w])
    }
    /// The rooms: dicts with id, cells, area (m²), centroid (x, y), anchor (x, y: the point of
    /// greatest clearance), outline (an (N, 2) array, metres, counter-clockwise) and holes (a
    /// list of such arrays, clockwise: a ring corridor's inner rooms).
    #[getter]
    fn rooms<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.seg
            .rooms
            .iter()
            .map(|r| {
                let d = PyDict::new(py);
                d.set_item("id", r.id)?;
                d.set_item("cells", r.cells)?;
                d.set_item("area", r.area)?;
                d.set_item("centroid", (r.centroid.x, r.centroid.y))?;
                d.set_item("anchor", (r.anchor.x, r.anchor.y))?;
                let xy: Vec<f64> = r.outline.iter().flat_map(|p| [p.x, p.y]).collect();
                d.set_item("outline", PyArray1::from_vec(py, xy).reshape([r.outline.len(), 2])?)?;
                let holes = r
                    .holes
                    .iter()
                    .map(|h| {
                        let xy: Vec<f64> = h.iter().flat_map(|p| [p.x, p.y]).collect();
                        PyArray1::from_vec(py, xy).reshape([h.len(), 2])
                    })
                    .collect::<PyResult<Vec<_>>>()?;
                d.set_item("holes", holes)?;
                Ok(d)
            })
            .collect()
    }
    /// The doors: dicts with position (x, y), width (m) and rooms (id, id).
    #[getter]
    fn doors<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.seg
            .doors
            .iter()
            .map(|door| {
                let d = PyDict::new(py);
                d.set_item("position", (door.position.x, door.position.y))?;
                d.set_item("width", door.width)?;
                d.set_item("rooms", door.rooms)?;
                Ok(d)
            })
            .collect()
    }
    /// The room holding the world point (x, y), or None.
    fn room_at(&self, x: f64, y: f64) -> Option<u32> {
        self.seg.room_at(stam::geom::Point2::new(x, y))
    }
    fn __len__(&self) -> usize {
        self.seg.rooms.len()
    }
    fn __repr__(&self) -> String {
        format!(
            "Rooms({} rooms, {} doors, on {} × {} cells)",
            self.seg.rooms.len(),
            self.seg.doors.len(),
            self.seg.height,
            self.seg.width
        )
    }
}
