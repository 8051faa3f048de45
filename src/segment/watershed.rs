//! The watershed on the clearance with persistence merging (see the module docs of
//! [`super`]).

use super::Params;
use super::walls::Structure;

/// Basins of the flood, per cell of the unpadded raster.
pub struct Basins {
    /// Per cell: its basin (dense, `0..count`), `u32::MAX` off the floor.
    pub basin: Vec<u32>,
    /// Number of basins.
    pub count: usize,
    /// Squared clearance, cells² (from a cell's centre to the nearest obstacle cell's centre,
    /// the raster's outside counting as obstacle), over the floor's bounding box padded by one
    /// cell, in the high half of each value: see [`Basins::clearance2`].
    cell: Vec<u64>,
    /// The padded box: its width and the raster cell at its (1, 1).
    pad_w: usize,
    corner: (usize, usize),
}

impl Basins {
    /// Squared clearance of raster cell `(i, j)`, cells²; 0 off the floor.
    pub fn clearance2(&self, i: usize, j: usize) -> u32 {
        let (i0, j0) = self.corner;
        if i < i0 || j < j0 {
            return 0;
        }
        self.cell.get((j - j0 + 1) * self.pad_w + (i - i0 + 1)).map_or(0, |&c| (c >> 32) as u32)
    }
}

struct Forest {
    parent: Vec<u32>,
    /// Cells flooded into the basin so far (at a root).
    size: Vec<u32>,
    /// Squared clearance of the basin's peak, cells².
    peak: Vec<u32>,
}

impl Forest {
    fn find(&mut self, a: u32) -> u32 {
        super::runs::find(&mut self.parent, a)
    }
}

/// Floods `floor` (row-major, `w` × `h`) from its clearance maxima down. A narrowing that no
/// wall line of `structure` passes separates two basins only under
/// [`Params::off_line_ratio`], and only when the smaller already holds
/// [`Params::off_line_area`] of floor.
pub fn flood(
    w: usize,
    h: usize,
    floor: &[bool],
    structure: &Structure,
    resolution: f64,
    params: &Params,
) -> Basins {
    let mut basin = vec![u32::MAX; w * h];
    // Work on the floor's bounding box (maps carry wide margins of unknown space), padded by
    // one obstacle cell on every side: rooms that touch the border end there, and the
    // neighbours of a cell are always in bounds.
    let rows: Vec<usize> = (0..h).filter(|&j| floor[j * w..(j + 1) * w].contains(&true)).collect();
    let (Some(&j0), Some(&j1)) = (rows.first(), rows.last()) else {
        return Basins { basin, count: 0, cell: Vec::new(), pad_w: 0, corner: (0, 0) };
    };
    let i0 = (j0..=j1).filter_map(|j| floor[j * w..(j + 1) * w].iter().position(|&x| x)).min().unwrap_or(0);
    let i1 = (j0..=j1).filter_map(|j| floor[j * w..(j + 1) * w].iter().rposition(|&x| x)).max().unwrap_or(0);
    let (bw, bh) = (i1 - i0 + 1, j1 - j0 + 1);
    let (pw, ph) = (bw + 2, bh + 2);
    let mut inside = vec![false; pw * ph];
    for j in 0..bh {
        let src = (j + j0) * w + i0;
        inside[(j + 1) * pw + 1..(j + 1) * pw + 1 + bw].copy_from_slice(&floor[src..src + bw]);
    }
    let key = crate::space::edt::squared_distance_transform_u32(pw, ph, |a| !inside[a]);
    drop(inside);
    // Floor cells by decreasing squared clearance (exact: squared distances between cell
    // centres are integers), ties by index: a counting sort.
    let top = key.iter().copied().max().unwrap_or(0) as usize;
    let mut start = vec![0u32; top + 2];
    for &k in &key {
        if k > 0 {
            start[top - k as usize + 1] += 1;
        }
    }
    for k in 1..start.len() {
        start[k] += start[k - 1];
    }
    let mut order = vec![0u32; start[top + 1] as usize];
    for (a, &k) in key.iter().enumerate() {
        if k > 0 {
            let slot = &mut start[top - k as usize];
            order[*slot as usize] = a as u32;
            *slot += 1;
        }
    }
    drop(start);
    let door_max = params.door_width.1 / resolution;
    let ratio = params.saddle_ratio;
    let off_line = params.off_line_ratio.min(ratio);
    let near = (super::walls::NEAR_LINE / resolution).round() as usize;
    let off_size = (params.off_line_area / (resolution * resolution)).ceil() as u32;
    let depth = params.min_depth / resolution;
    // Per padded cell, its squared clearance (high half) and its basin (low half, `NONE` until
    // flooded): the neighbours of a cell are read with one load each.
    const NONE: u64 = u32::MAX as u64;
    let mut cell: Vec<u64> = key.iter().map(|&k| (k as u64) << 32 | NONE).collect();
    drop(key);
    let mut f = Forest { parent: Vec::new(), size: Vec::new(), peak: Vec::new() };
    let pwi = pw as isize;
    let offsets = [-pwi - 1, -pwi, -pwi + 1, -1, 1, pwi - 1, pwi, pwi + 1];
    let mut roots: Vec<u32> = Vec::with_capacity(8);
    for &a in &order {
        let a = a as usize;
        // The neighbour of greatest clearance (steepest ascent) gives the cell its basin; the
        // first found wins ties. Most cells see one basin only and skip the rest.
        let mut up: u64 = NONE;
        let mut single = true;
        for &o in &offsets {
            let c = cell[(a as isize + o) as usize];
            if c & NONE == NONE {
                continue;
            }
            if up == NONE {
                up = c;
            } else {
                single &= (c as u32) == (up as u32);
                if c >> 32 > up >> 32 {
                    up = c;
                }
            }
        }
        let k = (cell[a] >> 32) as u32;
        if up == NONE {
            let id = f.parent.len() as u32;
            f.parent.push(id);
            f.size.push(1);
            f.peak.push(k);
            cell[a] = (k as u64) << 32 | id as u64;
            continue;
        }
        let r0 = f.find(up as u32);
        cell[a] = (k as u64) << 32 | r0 as u64;
        f.size[r0 as usize] += 1;
        if single {
            continue;
        }
        roots.clear();
        for &o in &offsets {
            let l = cell[(a as isize + o) as usize] as u32;
            if l != u32::MAX {
                let r = f.find(l);
                if r != r0 && !roots.contains(&r) {
                    roots.push(r);
                }
            }
        }
        // The other basins met here merge into it unless the cell is a door between them.
        let s = (k as f64).sqrt();
        for &r in &roots {
            let r0 = f.find(r0);
            let lo = (f.peak[r as usize].min(f.peak[r0 as usize]) as f64).sqrt();
            let door = 2.0 * s <= door_max + 1.0
                && s <= ratio * lo
                && lo - s >= depth
                && ((s <= off_line * lo && f.size[r as usize].min(f.size[r0 as usize]) >= off_size) || {
                    // The padded cell's raster cell.
                    let (pi, pj) = (a % pw, a / pw);
                    structure.near_line(w, pi - 1 + i0, pj - 1 + j0, near)
                });
            if !door {
                // The merged basin keeps the higher peak's root.
                let (hi, lo) = if f.peak[r as usize] > f.peak[r0 as usize] { (r, r0) } else { (r0, r) };
                f.parent[lo as usize] = hi;
                f.size[hi as usize] += f.size[lo as usize];
            }
        }
    }
    // Dense basin ids, in order of first cell.
    let mut dense = vec![u32::MAX; f.parent.len()];
    let mut count = 0u32;
    for j in 0..bh {
        for i in 0..bw {
            let a = (j + 1) * pw + i + 1;
            let l = cell[a] as u32;
            if l == u32::MAX {
                continue;
            }
            let r = f.find(l) as usize;
            if dense[r] == u32::MAX {
                dense[r] = count;
                count += 1;
            }
            let c = (j + j0) * w + i + i0;
            basin[c] = dense[r];
        }
    }
    Basins { basin, count: count as usize, cell, pad_w: pw, corner: (i0, j0) }
}
