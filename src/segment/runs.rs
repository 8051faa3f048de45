//! 8-connected pieces of a raster by runs: the labelling that clutter detection, room
//! outlines and the benchmark's regions share.

/// One 8-connected piece of cells of one class.
#[derive(Debug, Clone, PartialEq)]
pub struct Piece {
    /// The class of its cells (non-zero).
    pub class: u32,
    /// Number of cells.
    pub cells: usize,
    /// Bounding box, columns `i0..=i1`, rows `j0..=j1`.
    pub i0: usize,
    /// See `i0`.
    pub i1: usize,
    /// See `i0`.
    pub j0: usize,
    /// See `i0`.
    pub j1: usize,
    /// Whether it touches the raster's border.
    pub border: bool,
    /// Its first cell in raster order.
    pub first: usize,
}

/// The pieces of a raster, and per row its runs as (first column, end column, piece).
#[derive(Debug, Clone)]
pub struct Pieces {
    /// Per row: runs of cells of one class, as (first column, end column exclusive, piece).
    pub runs: Vec<Vec<(u32, u32, u32)>>,
    /// The pieces, in order of their first cell.
    pub pieces: Vec<Piece>,
}

/// The root of `x` in the union-find forest `parent` (each entry its parent, a root its own),
/// halving the path on the way: shared by the labelling below, the watershed's basins and the
/// merging of small rooms.
pub(crate) fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        parent[x as usize] = parent[parent[x as usize] as usize];
        x = parent[x as usize];
    }
    x
}

/// Calls `f(a, b)` for every pair of 4-neighbour cells (a to the left of or below b) of a
/// `w`-wide raster whose values differ, neither being `none`.
pub(crate) fn for_each_border(values: &[u32], w: usize, none: u32, mut f: impl FnMut(usize, usize)) {
    let h = values.len().checked_div(w).unwrap_or(0);
    for j in 0..h {
        for i in 0..w {
            let a = j * w + i;
            let x = values[a];
            if x == none {
                continue;
            }
            if i + 1 < w && values[a + 1] != x && values[a + 1] != none {
                f(a, a + 1);
            }
            if j + 1 < h && values[a + w] != x && values[a + w] != none {
                f(a, a + w);
            }
        }
    }
}

/// The 8-connected pieces of equal non-zero `class(cell)` of a `w` × `h` raster (row-major).
/// Two passes over runs: each run joins the runs of the row below that touch it (diagonally
/// included) and have its class, through a union-find over runs. O(cells).
pub fn pieces(w: usize, h: usize, class: impl Fn(usize) -> u32) -> Pieces {
    pieces_by(w, h, 1, class)
}

/// The 4-connected pieces, as [`pieces`] finds the 8-connected ones: runs join the runs of
/// the row below that share a column with them. The complement of an 8-connected region falls
/// into 4-connected pieces (its holes and its outside).
pub fn pieces4(w: usize, h: usize, class: impl Fn(usize) -> u32) -> Pieces {
    pieces_by(w, h, 0, class)
}

/// Pieces whose runs join a run of the row below that reaches within `reach` columns of them
/// (1: 8-connected, 0: 4-connected).
fn pieces_by(w: usize, h: usize, reach: u32, class: impl Fn(usize) -> u32) -> Pieces {
    let mut runs: Vec<Vec<(u32, u32, u32)>> = Vec::with_capacity(h);
    let mut parent: Vec<u32> = Vec::new();
    let mut run_class: Vec<u32> = Vec::new();
    for j in 0..h {
        let mut here = Vec::new();
        let mut i = 0;
        while i < w {
            let c = class(j * w + i);
            if c == 0 {
                i += 1;
                continue;
            }
            let start = i;
            while i < w && class(j * w + i) == c {
                i += 1;
            }
            let id = parent.len() as u32;
            parent.push(id);
            run_class.push(c);
            here.push((start as u32, i as u32, id));
        }
        if let Some(below) = runs.last() {
            // Both lists are sorted by column: a merge-like sweep finds the touching pairs.
            let mut k = 0;
            for &(s, e, id) in &here {
                // Runs are [start, end): below touches when it ends at or after s − reach and
                // starts before e + reach.
                while k < below.len() && below[k].1 + reach <= s {
                    k += 1;
                }
                let mut m = k;
                while m < below.len() && below[m].0 < e + reach {
                    if run_class[below[m].2 as usize] == run_class[id as usize] {
                        let (a, b) = (find(&mut parent, id), find(&mut parent, below[m].2));
                        if a != b {
                            let (lo, hi) = if a < b { (a, b) } else { (b, a) };
                            parent[hi as usize] = lo;
                        }
                    }
                    m += 1;
                }
            }
        }
        runs.push(here);
    }
    let mut dense = vec![u32::MAX; parent.len()];
    let mut pieces: Vec<Piece> = Vec::new();
    for (j, row) in runs.iter_mut().enumerate() {
        for run in row.iter_mut() {
            let r = find(&mut parent, run.2) as usize;
            let (s, e) = (run.0 as usize, run.1 as usize);
            if dense[r] == u32::MAX {
                dense[r] = pieces.len() as u32;
                pieces.push(Piece {
                    class: run_class[r],
                    cells: 0,
                    i0: s,
                    i1: 0,
                    j0: j,
                    j1: j,
                    border: false,
                    first: j * w + s,
                });
            }
            let p = &mut pieces[dense[r] as usize];
            p.cells += e - s;
            (p.i0, p.i1, p.j1) = (p.i0.min(s), p.i1.max(e - 1), j);
            p.border |= s == 0 || e == w || j == 0 || j + 1 == h;
            run.2 = dense[r];
        }
    }
    Pieces { runs, pieces }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pieces_join_diagonally_and_keep_classes_apart() {
        // Row 0 at the bottom:
        //   1 . 2
        //   . 1 2
        //   1 . .
        let cls = [1, 0, 0, 0, 1, 2, 1, 0, 2];
        let p = pieces(3, 3, |a| cls[a]);
        assert_eq!(p.pieces.len(), 2);
        let ones = &p.pieces[0];
        assert_eq!((ones.class, ones.cells, ones.first, ones.border), (1, 3, 0, true));
        assert_eq!((ones.i0, ones.i1, ones.j0, ones.j1), (0, 1, 0, 2));
        assert_eq!((p.pieces[1].class, p.pieces[1].cells), (2, 2));
        // 4-connected, the ones fall apart.
        let p4 = pieces4(3, 3, |a| cls[a]);
        assert_eq!(p4.pieces.len(), 4);
        assert_eq!(p4.pieces.iter().filter(|p| p.class == 1).count(), 3);
    }
}
