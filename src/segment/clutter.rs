//! Clutter: obstacle blobs that are furniture or scan noise rather than walls.
//!
//! An obstacle blob (an 8-connected set of non-free cells) is clutter when it does not touch
//! the raster's border (the walls of a building are joined to the unknown space around it),
//! holds at most [`Params::clutter_area`] and is either small (its bounding box's diagonal is at
//! most 1 m: chairs, bins, speckle) or compact (it fills half its bounding box or more and the
//! box is at least 0.4 m wide each way: tables, cabinets, pillars). A free-standing wall is
//! long and thin, so it stays.

use super::{Params, Raster};

/// Diagonal, metres, below which a blob is clutter whatever its shape.
const SMALL_DIAGONAL: f64 = 1.0;
/// Narrowest side, metres, of a compact blob's bounding box.
const COMPACT_SIDE: f64 = 0.4;
/// Fraction of its bounding box that a compact blob fills.
const COMPACT_FILL: f64 = 0.5;

/// The floor for the analysis and the building's walls.
pub struct Floor {
    /// Per cell: free, or clutter standing on free floor.
    pub floor: Vec<bool>,
    /// Per cell: an obstacle that may be wall, where wall lines are read: a blob that touches
    /// the raster's border (the building's walls and the space around them, joined), or a
    /// speck (a wall seen only in pieces is a row of specks). Free-standing obstacles of any
    /// other size (shelves, boxes, tables, a free-standing wall) are not.
    pub walls: Vec<bool>,
}

/// Per cell: free, or clutter standing on free floor; and the obstacles that may be walls.
pub fn floor_without_clutter(raster: &Raster, resolution: f64, params: &Params) -> Floor {
    let (w, h) = (raster.width, raster.height);
    let mut floor = raster.free.clone();
    let blobs = super::runs::pieces(w, h, |a| u32::from(!raster.free[a]));
    let max_cells = params.clutter_area / (resolution * resolution);
    // Per blob: clutter, and a speck (which may be a piece of a wall seen in pieces).
    let kinds: Vec<(bool, bool)> = blobs
        .pieces
        .iter()
        .map(|b| {
            if b.border || b.cells as f64 > max_cells {
                return (false, false);
            }
            let bw = (b.i1 - b.i0 + 1) as f64 * resolution;
            let bh = (b.j1 - b.j0 + 1) as f64 * resolution;
            let small = bw.hypot(bh) <= SMALL_DIAGONAL;
            let fill = b.cells as f64 * resolution * resolution / (bw * bh);
            (small || (fill >= COMPACT_FILL && bw.min(bh) >= COMPACT_SIDE), small)
        })
        .collect();
    let mut walls = vec![false; w * h];
    for (j, runs) in blobs.runs.iter().enumerate() {
        for &(i0, i1, k) in runs {
            let cells = j * w + i0 as usize..j * w + i1 as usize;
            let (clutter, small) = kinds[k as usize];
            if small || blobs.pieces[k as usize].border {
                walls[cells.clone()].fill(true);
            }
            if clutter {
                floor[cells].fill(true);
            }
        }
    }
    debug_assert_eq!(floor.len(), w * h);
    Floor { floor, walls }
}
