//! Wall lines: the building's structure, read from the straight edges of its floor.
//!
//! A room that opens onto a corridor through a gap as wide as itself, or whose wall the scan
//! saw only in pieces (clutter in front of it, open doors, glass), has no narrowing at the
//! opening, so the watershed on clearance finds no saddle there. Its walls still lie on one
//! line. As ROSE² does (Luperto et al., RA-L 2022), this step reads the building's structure
//! before the watershed:
//!
//! 1. **Dominant direction.** The edge cells of the walls (the obstacle cells that may be wall,
//!    [`super::clutter::Floor::walls`], beside a floor cell) are projected on two
//!    perpendicular axes; the angle at which the projections are most peaked (the sum of
//!    squared counts of 1-cell bins) is the walls' direction.
//! 2. **Wall lines.** Along each axis, an offset whose count of edge cells is a local maximum
//!    is a candidate line; the edge cells within one cell of it are its wall. Pieces of wall
//!    on it joined across gaps of at most [`super::Params::wall_gap`] make a *chain*; a chain
//!    with at least [`MIN_WALL`] metres of wall, covering at least [`COVER`] of its length, is
//!    a wall line.
//! 3. **Virtual walls.** Each gap of a wall line is drawn as a virtual wall when the space
//!    beside it runs on along the wall on at least one side: a parallel line a little off the
//!    wall is free over the gap and [`MARGIN`] beyond each end, crossing no wall. That holds
//!    beside a door in a wall (both sides) and beside a room's open side (the corridor's
//!    side), and fails across a corridor between the walls of two rooms that face each other
//!    (both sides cross the corridor's walls), so corridors are not cut.
//!
//! The watershed treats virtual walls as obstacles; their cells are then given to a room
//! beside them ([`label_virtual`]), so they are labelled like any free cell. The lines also
//! grade the watershed's doors: a narrowing that no wall line passes (furniture against a
//! wall, a funnel-shaped room) must be narrower to separate two rooms
//! ([`super::Params::off_line_ratio`]).
//!
//! Clutter is taken out before (it is floor here), so furniture draws no lines.

/// Metres of wall that a wall line carries at least.
pub const MIN_WALL: f64 = 2.5;
/// Fraction of a wall line's length, from its first to its last wall cell, that is wall.
pub const COVER: f64 = 0.5;
/// Metres beside a gap, on each end, along which the space beside the wall must run on.
pub const MARGIN: f64 = 0.5;
/// Fraction of the parallel line beside a gap that must be free.
const BESIDE: f64 = 0.8;
/// Nearest and farthest offset, metres, of the parallel line beside a gap.
const BESIDE_OFFSETS: (f64, f64) = (0.15, 0.45);
/// Longest run of obstacle cells, metres, that the parallel line may cross (speckle, not a
/// wall).
const BESIDE_SPECKLE: f64 = 0.05;
/// Distance, metres, within which a wall line passes a narrowing.
pub const NEAR_LINE: f64 = 0.3;

/// Half-width, cells, of the band around a line in which edge cells count as on it.
const BAND: isize = 1;

/// The walls' dominant direction, the wall lines and the virtual walls drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct Structure {
    /// Dominant wall direction, radians in [0, π/2): walls run along it and across it.
    pub angle: f64,
    /// Cells turned from floor into virtual wall, row-major, ascending.
    pub virtual_walls: Vec<u32>,
    /// Per cell: on a wall line, from its first to its last wall cell. Empty when no line was
    /// read (`wall_gap` 0, or no floor).
    pub lines: Vec<bool>,
}

impl Structure {
    /// Whether a wall line passes within `r` cells of cell `(i, j)`; true when no lines were
    /// read, so that without them every narrowing is graded as before.
    pub fn near_line(&self, w: usize, i: usize, j: usize, r: usize) -> bool {
        if self.lines.is_empty() {
            return true;
        }
        let h = self.lines.len() / w;
        let (i0, i1) = (i.saturating_sub(r), (i + r).min(w - 1));
        let (j0, j1) = (j.saturating_sub(r), (j + r).min(h - 1));
        (j0..=j1).any(|y| self.lines[y * w + i0..=y * w + i1].contains(&true))
    }
}

/// A wall line: pieces of wall on one line, joined across their gaps.
struct Chain {
    /// The line's direction, radians.
    alpha: f64,
    /// Its offset, cells.
    offset: isize,
    /// Along-positions of its first and last wall cells.
    ends: (isize, isize),
    /// Its gaps: along-positions of the first free cell and of the next wall cell.
    gaps: Vec<(isize, isize)>,
}

/// A line's frame: along `t` and offset `v` of cell `(x, y)` are `t = x cos α + y sin α`,
/// `v = −x sin α + y cos α`.
#[derive(Clone, Copy)]
struct Axis {
    sin: f64,
    cos: f64,
}

impl Axis {
    fn new(alpha: f64) -> Self {
        let (sin, cos) = alpha.sin_cos();
        Self { sin, cos }
    }
    /// The cell at along `t`, offset `v`, if on the `w` × `h` raster.
    fn cell(self, t: f64, v: f64, w: usize, h: usize) -> Option<usize> {
        // Rounded to the nearest cell (x + ½ truncated, once known to be ≥ 0).
        let (x, y) = (t * self.cos - v * self.sin + 0.5, t * self.sin + v * self.cos + 0.5);
        (x >= 0.0 && y >= 0.0 && x < w as f64 && y < h as f64).then(|| y as usize * w + x as usize)
    }
}

/// Edge cells: wall cells with a floor cell among their 4 neighbours.
fn edges(floor: &[bool], walls: &[bool], w: usize, h: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for j in 0..h {
        for i in 0..w {
            let a = j * w + i;
            if !walls[a] {
                continue;
            }
            let open = |b: usize| floor[b] && !walls[b];
            let touches = (i > 0 && open(a - 1))
                || (i + 1 < w && open(a + 1))
                || (j > 0 && open(a - w))
                || (j + 1 < h && open(a + w));
            if touches {
                out.push((i as f64, j as f64));
            }
        }
    }
    out
}

/// How sharply the edge cells line up along `angle` and across it: the sum of squared counts
/// of 1-cell bins of both projections.
fn alignment(edges: &[(f64, f64)], angle: f64, span: usize, hist: &mut Vec<u32>) -> u64 {
    let ax = Axis::new(angle);
    hist.clear();
    hist.resize(4 * span + 4, 0);
    // Shifted to be positive, then rounded by truncating x + ½.
    let off = span as f64 + 1.5;
    for &(x, y) in edges {
        let u = (x * ax.cos + y * ax.sin + off) as usize;
        let v = (-x * ax.sin + y * ax.cos + off) as usize + 2 * span + 2;
        hist[u] += 1;
        hist[v] += 1;
    }
    hist.iter().map(|&n| n as u64 * n as u64).sum()
}

/// The dominant wall direction in [0, π/2): a 1° scan over every fourth edge cell, refined to
/// 0.1° over all of them (ties to the smaller turn).
fn dominant_angle(edges: &[(f64, f64)], w: usize, h: usize) -> f64 {
    let span = w + h;
    let mut hist = Vec::new();
    let mut best_of = |edges: &[(f64, f64)], angles: &mut dyn Iterator<Item = f64>| {
        let mut best = (0u64, 0.0f64);
        for a in angles {
            let score = alignment(edges, a, span, &mut hist);
            if score > best.0 {
                best = (score, a);
            }
        }
        best.1
    };
    let deg = std::f64::consts::PI / 180.0;
    let sample: Vec<(f64, f64)> = edges.iter().step_by(4).copied().collect();
    let coarse = best_of(&sample, &mut (0..90).map(|k| k as f64 * deg));
    // Nearest the coarse angle first, so that ties (a small turn moves no edge to another
    // bin) keep it.
    let turn = |k: i32| ((k + 1) / 2 * if k % 2 == 1 { -1 } else { 1 }) as f64 * 0.1 * deg;
    let fine = best_of(edges, &mut (0..=20).map(|k| coarse + turn(k)));
    fine.rem_euclid(std::f64::consts::FRAC_PI_2)
}

/// Reads the structure of `floor` from the edges of `walls` (the obstacle cells joined to the
/// building's outer mass: free-standing shelves and boxes draw no lines) and turns into virtual wall the floor cells of each gap of a
/// wall line that the space beside it allows (see the module docs); `floor` is changed in
/// place. `gap` is [`super::Params::wall_gap`], metres; 0 reads nothing.
pub fn close_openings(
    floor: &mut [bool],
    walls: &[bool],
    w: usize,
    h: usize,
    resolution: f64,
    gap: f64,
) -> Structure {
    let edges = edges(floor, walls, w, h);
    if edges.is_empty() || gap <= 0.0 {
        return Structure { angle: 0.0, virtual_walls: Vec::new(), lines: Vec::new() };
    }
    let cells = |m: f64| ((m / resolution).round() as isize).max(1);
    let angle = dominant_angle(&edges, w, h);
    let mut chains = Vec::new();
    for alpha in [angle, angle + std::f64::consts::FRAC_PI_2] {
        chains.extend(chains_along(w, h, &edges, alpha, cells(gap), cells(MIN_WALL)));
    }
    let mut lines = vec![false; w * h];
    for ch in &chains {
        band(Axis::new(ch.alpha), ch.offset, ch.ends.0, ch.ends.1, w, h, |a| lines[a] = true);
    }
    let beside = Beside {
        near: cells(BESIDE_OFFSETS.0),
        far: cells(BESIDE_OFFSETS.1),
        speckle: cells(BESIDE_SPECKLE),
    };
    let margin = cells(MARGIN);
    let mut marked = Vec::new();
    for ch in &chains {
        let ax = Axis::new(ch.alpha);
        for &(ga, gb) in &ch.gaps {
            if beside.runs_on(floor, w, h, ax, ch.offset, ga - margin, gb + margin) {
                band(ax, ch.offset, ga - 2, gb + 2, w, h, |a| {
                    if floor[a] {
                        marked.push(a as u32);
                    }
                });
            }
        }
    }
    marked.sort_unstable();
    marked.dedup();
    for &a in &marked {
        floor[a as usize] = false;
    }
    Structure { angle, virtual_walls: marked, lines }
}

/// The wall lines along direction `alpha`.
fn chains_along(
    w: usize,
    h: usize,
    edges: &[(f64, f64)],
    alpha: f64,
    gap: isize,
    min_wall: isize,
) -> Vec<Chain> {
    let ax = Axis::new(alpha);
    let span = (w + h) as isize + 2;
    // Along (t) of each edge cell, bucketed by offset (shifted to ≥ 0), both rounded to cells.
    let mut by_offset: Vec<Vec<isize>> = vec![Vec::new(); 2 * span as usize + 1];
    let shift = span as f64 + 0.5;
    for &(x, y) in edges {
        let t = (x * ax.cos + y * ax.sin + shift) as isize - span;
        let o = (-x * ax.sin + y * ax.cos + shift) as isize;
        by_offset[o as usize].push(t);
    }
    let count = |o: isize| by_offset.get(o as usize).map_or(0, Vec::len) as isize;
    let mut out = Vec::new();
    let mut covered: Vec<bool> = Vec::new();
    for o in 1..2 * span {
        let n = count(o);
        // A line is a local maximum of the edge count over offsets (the first of a plateau).
        if n < min_wall || n < count(o - 1) || n <= count(o + 1) {
            continue;
        }
        let band =
            (o - BAND..=o + BAND).flat_map(|k| by_offset.get(k as usize).into_iter().flatten().copied());
        let (t0, t1) = band.clone().fold((isize::MAX, isize::MIN), |(a, b), t| (a.min(t), b.max(t)));
        covered.clear();
        covered.resize((t1 - t0 + 1) as usize, false);
        for t in band {
            covered[(t - t0) as usize] = true;
        }
        let pieces = runs_of(&covered);
        let mut k = 0;
        while k < pieces.len() {
            let mut e = k;
            while e + 1 < pieces.len() && pieces[e + 1].0 - pieces[e].1 <= gap {
                e += 1;
            }
            let wall: isize = pieces[k..=e].iter().map(|p| p.1 - p.0).sum();
            let len = pieces[e].1 - pieces[k].0;
            if wall >= min_wall && wall as f64 >= COVER * len as f64 {
                out.push(Chain {
                    alpha,
                    offset: o - span,
                    ends: (t0 + pieces[k].0, t0 + pieces[e].1 - 1),
                    gaps: (k..e).map(|q| (t0 + pieces[q].1, t0 + pieces[q + 1].0)).collect(),
                });
            }
            k = e + 1;
        }
    }
    out
}

/// Calls `f` on each cell of the band of offsets `o ± BAND` from along `t0` to `t1`, sampled
/// every half cell so that the band has no diagonal leak.
fn band(ax: Axis, o: isize, t0: isize, t1: isize, w: usize, h: usize, mut f: impl FnMut(usize)) {
    for ht in 2 * t0..=2 * t1 {
        for hv in 2 * (o - BAND)..=2 * (o + BAND) {
            if let Some(a) = ax.cell(ht as f64 / 2.0, hv as f64 / 2.0, w, h) {
                f(a);
            }
        }
    }
}

/// The test of the space beside a gap (see the module docs), in cells.
struct Beside {
    near: isize,
    far: isize,
    speckle: isize,
}

impl Beside {
    /// Whether, on at least one side of line offset `o`, a parallel line between `near` and
    /// `far` cells off is free over [`BESIDE`] of `t0..=t1` and crosses no run of obstacle
    /// longer than `speckle`.
    #[allow(clippy::too_many_arguments)]
    fn runs_on(&self, floor: &[bool], w: usize, h: usize, ax: Axis, o: isize, t0: isize, t1: isize) -> bool {
        let need = (BESIDE * (t1 - t0 + 1) as f64).ceil() as isize;
        let clear = |v: isize| {
            let (mut free, mut run) = (0, 0);
            for t in t0..=t1 {
                if ax.cell(t as f64, v as f64, w, h).is_some_and(|a| floor[a]) {
                    free += 1;
                    run = 0;
                } else {
                    run += 1;
                    if run > self.speckle {
                        return false;
                    }
                }
            }
            free >= need
        };
        [-1, 1].iter().any(|&side| (BAND + self.near..=BAND + self.far).any(|d| clear(o + side * d)))
    }
}

/// Maximal runs of `true`, as (start, end exclusive).
fn runs_of(covered: &[bool]) -> Vec<(isize, isize)> {
    let mut out = Vec::new();
    let mut k = 0;
    while k < covered.len() {
        if !covered[k] {
            k += 1;
            continue;
        }
        let s = k;
        while k < covered.len() && covered[k] {
            k += 1;
        }
        out.push((s as isize, k as isize));
    }
    out
}

/// Gives each virtual-wall cell the basin of a 4-neighbour, spreading from the floor into the
/// walls until every cell that touches a basin has one (`u32::MAX` is no basin).
pub fn label_virtual(basin: &mut [u32], w: usize, h: usize, virtual_walls: &[u32]) {
    let mut left: Vec<u32> = virtual_walls.to_vec();
    loop {
        let mut next = Vec::new();
        let mut given = Vec::new();
        for &a in &left {
            let a = a as usize;
            let (i, j) = (a % w, a / w);
            let near = [
                (i > 0).then(|| a - 1),
                (i + 1 < w).then(|| a + 1),
                (j > 0).then(|| a - w),
                (j + 1 < h).then(|| a + w),
            ];
            match near.into_iter().flatten().map(|b| basin[b]).find(|&b| b != u32::MAX) {
                Some(b) => given.push((a, b)),
                None => next.push(a as u32),
            }
        }
        if given.is_empty() {
            return;
        }
        for (a, b) in given {
            basin[a] = b;
        }
        left = next;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_dominant_direction_of_a_rotated_outline_is_found() {
        // The outline of a 300 × 200 cell rectangle and a partition, rotated by each angle.
        for deg in [0.0f64, 7.0, 17.3, 33.0, 45.0, 61.4, 89.0] {
            let a = deg.to_radians();
            let (s, c) = a.sin_cos();
            let mut pts = Vec::new();
            let mut side = |x0: f64, y0: f64, x1: f64, y1: f64| {
                let n = (x1 - x0).hypot(y1 - y0) as usize;
                for k in 0..=n {
                    let f = k as f64 / n as f64;
                    let (x, y) = (x0 + f * (x1 - x0), y0 + f * (y1 - y0));
                    pts.push(((400.0 + x * c - y * s).round(), (400.0 + x * s + y * c).round()));
                }
            };
            side(0.0, 0.0, 300.0, 0.0);
            side(300.0, 0.0, 300.0, 200.0);
            side(300.0, 200.0, 0.0, 200.0);
            side(0.0, 200.0, 0.0, 0.0);
            side(120.0, 0.0, 120.0, 200.0);
            let got = dominant_angle(&pts, 900, 900).to_degrees();
            let want = deg.rem_euclid(90.0);
            let err = (got - want).rem_euclid(90.0).min((want - got).rem_euclid(90.0));
            assert!(err <= 0.3, "{deg}°: found {got}°");
        }
    }

    #[test]
    fn virtual_walls_take_the_basin_beside_them() {
        // A 5 × 3 raster: basins 0 and 1 in the left and right columns, a virtual wall in the
        // middle three columns of the middle row and an unreachable cell nowhere near.
        let (w, h) = (5, 3);
        let mut basin = vec![u32::MAX; w * h];
        for j in 0..h {
            basin[j * w] = 0;
            basin[j * w + 4] = 1;
        }
        let virt = [w + 1, w + 2, w + 3].map(|a| a as u32);
        label_virtual(&mut basin, w, h, &virt);
        assert_eq!(basin[w + 1], 0);
        assert_eq!(basin[w + 3], 1);
        assert!(basin[w + 2] == 0 || basin[w + 2] == 1);
        assert_eq!(basin[2], u32::MAX, "not a virtual wall: untouched");
    }
}
