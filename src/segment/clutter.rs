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

/// Per cell: free, or clutter standing on free floor.
pub fn floor_without_clutter(raster: &Raster, resolution: f64, params: &Params) -> Vec<bool> {
    let (w, h) = (raster.width, raster.height);
    let mut floor = raster.free.clone();
    let blobs = super::runs::pieces(w, h, |a| u32::from(!raster.free[a]));
    let max_cells = params.clutter_area / (resolution * resolution);
    let clutter: Vec<bool> = blobs
        .pieces
        .iter()
        .map(|b| {
            if b.border || b.cells as f64 > max_cells {
                return false;
            }
            let bw = (b.i1 - b.i0 + 1) as f64 * resolution;
            let bh = (b.j1 - b.j0 + 1) as f64 * resolution;
            let small = bw.hypot(bh) <= SMALL_DIAGONAL;
            let fill = b.cells as f64 * resolution * resolution / (bw * bh);
            small || (fill >= COMPACT_FILL && bw.min(bh) >= COMPACT_SIDE)
        })
        .collect();
    for (j, runs) in blobs.runs.iter().enumerate() {
        for &(i0, i1, k) in runs {
            if clutter[k as usize] {
                floor[j * w + i0 as usize..j * w + i1 as usize].fill(true);
            }
        }
    }
    debug_assert_eq!(floor.len(), w * h);
    floor
}
