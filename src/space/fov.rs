//! Field of view on a grid: every cell seen from one point, in one sweep.
//!
//! [`Space::line_of_sight`](crate::space::Space::line_of_sight) walks one segment; asking it for every cell of a disc costs a
//! walk per cell, O(r³). [`GridSpace::field_of_view`] answers the same question for all cells
//! within a radius at once, O(r²), by shadowcasting (Bergström's recursive shadowcasting, kept
//! iterative here and with a continuous origin).
//!
//! **The rule.** A cell is visible from the origin O when the segment from O to the cell's
//! centre crosses no untraversable cell, as [`Space::line_of_sight`](crate::space::Space::line_of_sight) decides it, and both O's
//! cell and the cell itself are traversable. The plane around O is cut into four cones
//! (|dy| ≤ dx east, |dy| ≤ −dx west, |dx| < dy north, |dx| < −dy south); each is swept column by
//! column away from O, keeping the set of slopes still unblocked. A cell's centre is tested
//! against the slopes left by the columns before its own (a segment ending at a centre cannot
//! leave its cell within the last half column, its slope being at most 1), then the
//! untraversable cells of the column cast their shadows, closed intervals of slopes.
//!
//! **How far it agrees with `line_of_sight`.** Exactly, except on segments that pass exactly
//! through a cell corner or run along a cell edge (a set of origins of measure zero). There
//! `line_of_sight` applies its corner rule with a 10⁻⁹ tolerance and shadowcasting compares
//! slopes with a tolerance of its own. The module's tests hold the two to the same answer on
//! every cell of random maps from random origins, and count the cells that differ from origins
//! placed on cell centres, edges and corners (under 0.1 %). An origin on the edge of a wall
//! cell looks from the free cell beside it, as `line_of_sight` lets it.

use super::{AreaId, GridSpace};
use crate::geom::Point2;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// The cells visible from one point within a radius: a bit per cell of the square window
/// around the disc. Reuse one across ticks: [`GridSpace::field_of_view`] clears only the
/// window it writes.
///
/// A cell is visible when the segment from the origin to the cell's centre crosses no
/// untraversable cell, as [`Space::line_of_sight`](crate::space::Space::line_of_sight) decides
/// on a grid, and both the origin's cell and the cell itself are traversable. It is computed by
/// shadowcasting over four cones in O(r²), against O(r³) for a segment per cell. The two agree
/// exactly except on segments that pass exactly through a cell corner or along a cell edge, where
/// rounding decides either way (under 0.1 % of cells from origins placed on cell centres, edges
/// and corners; none from origins in general position, both tested). An origin on the edge of a
/// wall cell looks from the free cell beside it.
#[derive(Debug, Clone, Default)]
pub struct FieldOfView {
    /// Lowest column and row of the window.
    lo: (usize, usize),
    /// Window size in cells (columns, rows).
    size: (usize, usize),
    /// Grid width, to split ids.
    grid_width: usize,
    seen: Vec<bool>,
    intervals: Vec<(f64, f64)>,
    next: Vec<(f64, f64)>,
}

impl FieldOfView {
    /// An empty field of view (nothing visible).
    pub fn new() -> Self {
        Self::default()
    }

    /// Whether cell `a` (an id of the grid it was computed on) is visible.
    #[inline]
    pub fn visible(&self, a: AreaId) -> bool {
        if self.grid_width == 0 {
            return false;
        }
        let (i, j) = (a % self.grid_width, a / self.grid_width);
        let (di, dj) = (i.wrapping_sub(self.lo.0), j.wrapping_sub(self.lo.1));
        di < self.size.0 && dj < self.size.1 && self.seen[dj * self.size.0 + di]
    }

    /// Number of visible cells.
    pub fn count(&self) -> usize {
        self.seen.iter().filter(|&&s| s).count()
    }

    fn mark(&mut self, i: usize, j: usize) {
        let (di, dj) = (i.wrapping_sub(self.lo.0), j.wrapping_sub(self.lo.1));
        if di < self.size.0 && dj < self.size.1 {
            self.seen[dj * self.size.0 + di] = true;
        }
    }
}

/// One of the four cones: the major axis (x, or y when `swap`), its direction, and whether
/// cells exactly on the diagonal belong to it (they belong to the east and west cones).
#[derive(Clone, Copy)]
struct Cone {
    swap: bool,
    forward: bool,
    diagonal: bool,
}

/// Slopes this close to a shadow's edge count as inside it: a segment through a cell corner
/// is blocked when either cell beside the corner is, as in [`Space::line_of_sight`](crate::space::Space::line_of_sight), whose
/// corner test has the same relative tolerance.
const EPS: f64 = 1e-9;

/// `v / u` for u ≥ 0, with ±∞ at u = 0 and 0 for 0/0 (a corner at the origin itself).
#[inline]
fn slope(v: f64, u: f64) -> f64 {
    if u > 0.0 {
        v / u
    } else if v > 0.0 {
        f64::INFINITY
    } else if v < 0.0 {
        f64::NEG_INFINITY
    } else {
        0.0
    }
}

impl GridSpace {
    /// The cells visible from `origin` whose centres lie within `radius` metres (a cell more is
    /// kept at the rim, so that a caller testing the distance itself loses nothing), written
    /// into `fov`. See [`FieldOfView`] for the rule and how it agrees with
    /// [`Space::line_of_sight`](crate::space::Space::line_of_sight). Nothing is visible from off the map or from an
    /// untraversable cell.
    pub fn field_of_view(&self, origin: Point2, radius: f64, fov: &mut FieldOfView) {
        self.field_of_view_towards(origin, radius, None, fov);
    }

    /// [`GridSpace::field_of_view`] for a caller that asks only about the cells whose centres
    /// lie in the disc `towards` = (centre, radius): those get the same answer, others may be
    /// left unmarked. Seen from outside the disc, only the wedge of directions that holds it
    /// is swept, a fraction of the whole circle.
    pub fn field_of_view_towards(
        &self,
        origin: Point2,
        radius: f64,
        towards: Option<(Point2, f64)>,
        fov: &mut FieldOfView,
    ) {
        let res = self.resolution();
        let r = if radius.is_finite() { (radius / res).max(0.0) + 1.0 } else { 0.0 };
        fov.grid_width = self.width();
        let Some((i0, j0)) = self.cell_of(origin) else {
            fov.size = (0, 0);
            return;
        };
        let o = self.aligned(origin);
        let mut ox = (o.x - self.origin().x) / res;
        let mut oy = (o.y - self.origin().y) / res;
        let (mut i0, mut j0) = (i0, j0);
        if !self.passable(self.id(i0, j0))
            && let Some((i, j, x, y)) = self.free_side(i0, j0, ox, oy)
        {
            // An origin on the edge of a wall cell, where `line_of_sight` takes it to be in the
            // free cell beside it: look from there.
            (i0, j0, ox, oy) = (i, j, x, y);
        }
        let span = r.ceil() as usize + 1;
        fov.lo = (i0.saturating_sub(span), j0.saturating_sub(span));
        let hi = ((i0 + span).min(self.width() - 1), (j0 + span).min(self.height() - 1));
        fov.size = (hi.0 - fov.lo.0 + 1, hi.1 - fov.lo.1 + 1);
        fov.seen.clear();
        fov.seen.resize(fov.size.0 * fov.size.1, false);
        if !self.passable(self.id(i0, j0)) {
            return;
        }
        fov.mark(i0, j0);
        // The disc in cells from the origin: its distance and bearing, and its angular radius.
        let disc = towards.and_then(|(c, rho)| {
            let (dx, dy) = ((c.x - self.origin().x) / res - ox, (c.y - self.origin().y) / res - oy);
            let (d, rho) = (dx.hypot(dy), rho / res + 1.0);
            (d.is_finite() && rho.is_finite() && d > rho).then(|| (dy.atan2(dx), (rho / d).asin()))
        });
        for (cone, axis, sign) in [
            (Cone { swap: false, forward: true, diagonal: true }, 0.0, 1.0),
            (Cone { swap: false, forward: false, diagonal: true }, PI, -1.0),
            (Cone { swap: true, forward: true, diagonal: false }, FRAC_PI_2, -1.0),
            (Cone { swap: true, forward: false, diagonal: false }, -FRAC_PI_2, 1.0),
        ] {
            // A hair wider than the cone, so that centres exactly on its diagonals are tested.
            let mut slopes = (-1.0 - 1e-6, 1.0 + 1e-6);
            if let Some((bearing, half)) = disc {
                // The disc's directions relative to the cone's axis, within the cone.
                let mid = (bearing - axis + PI).rem_euclid(2.0 * PI) - PI;
                let (lo, hi) = ((mid - half).max(-FRAC_PI_4), (mid + half).min(FRAC_PI_4));
                if lo > hi + 1e-6 {
                    continue;
                }
                let (a, b) = if sign > 0.0 { (lo.tan(), hi.tan()) } else { (-hi.tan(), -lo.tan()) };
                slopes = ((a - 1e-6).max(slopes.0), (b + 1e-6).min(slopes.1));
            }
            self.sweep(cone, ox, oy, r, slopes, fov);
        }
    }

    /// For an origin within 10⁻⁹ cells of an edge of its cell (i, j): a traversable cell across
    /// that edge, and the origin moved just inside it.
    fn free_side(&self, i: usize, j: usize, ox: f64, oy: f64) -> Option<(usize, usize, f64, f64)> {
        const TOL: f64 = 1e-9;
        const IN: f64 = 1e-7;
        let (fx, fy) = (ox - i as f64, oy - j as f64);
        let xs: &[isize] = match (fx < TOL, fx > 1.0 - TOL) {
            (true, _) => &[0, -1],
            (_, true) => &[0, 1],
            _ => &[0],
        };
        let ys: &[isize] = match (fy < TOL, fy > 1.0 - TOL) {
            (true, _) => &[0, -1],
            (_, true) => &[0, 1],
            _ => &[0],
        };
        for &di in xs {
            for &dj in ys {
                let (ni, nj) = (i.wrapping_add_signed(di), j.wrapping_add_signed(dj));
                if (di, dj) == (0, 0)
                    || ni >= self.width()
                    || nj >= self.height()
                    || !self.passable(self.id(ni, nj))
                {
                    continue;
                }
                let x = if di < 0 {
                    i as f64 - IN
                } else if di > 0 {
                    ni as f64 + IN
                } else {
                    ox
                };
                let y = if dj < 0 {
                    j as f64 - IN
                } else if dj > 0 {
                    nj as f64 + IN
                } else {
                    oy
                };
                return Some((ni, nj, x, y));
            }
        }
        None
    }

    /// Shadowcasting over one cone, in local coordinates: u along the major axis (away from
    /// the origin), v along the minor one.
    fn sweep(&self, cone: Cone, ox: f64, oy: f64, r: f64, slopes: (f64, f64), fov: &mut FieldOfView) {
        let (om, on) = if cone.swap { (oy, ox) } else { (ox, oy) };
        let (len_m, len_n) =
            if cone.swap { (self.height(), self.width()) } else { (self.width(), self.height()) };
        let cell = |m: usize, n: usize| if cone.swap { (n, m) } else { (m, n) };
        let m0 = om.floor() as isize;
        let mut intervals = std::mem::take(&mut fov.intervals);
        let mut next = std::mem::take(&mut fov.next);
        intervals.clear();
        intervals.push(slopes);
        let r2 = r * r;
        for c in 0isize.. {
            let m = if cone.forward { m0 + c } else { m0 - c };
            if m < 0 || m as usize >= len_m {
                break;
            }
            let mf = m as f64;
            // This column's extent along u (clipped to the origin's side) and its centre.
            let (ua, ub, uc) = if cone.forward {
                ((mf - om).max(0.0), mf + 1.0 - om, mf + 0.5 - om)
            } else {
                ((om - mf - 1.0).max(0.0), om - mf, om - mf - 0.5)
            };
            if ua > r {
                break;
            }
            let m = m as usize;
            next.clear();
            for &(lo, hi) in &intervals {
                let vmin = (lo * ua).min(lo * ub);
                let vmax = (hi * ua).max(hi * ub);
                let n_lo = (on + vmin).floor().max(0.0) as usize;
                let n_hi = ((on + vmax).floor().max(0.0) as usize).min(len_n - 1);
                // The centres, against the slopes the earlier columns left open.
                if uc > 0.0 {
                    for n in n_lo..=n_hi {
                        let vc = n as f64 + 0.5 - on;
                        let inside = if cone.diagonal { vc.abs() <= uc } else { vc.abs() < uc };
                        let s = vc / uc;
                        let (i, j) = cell(m, n);
                        if inside
                            && s > lo + EPS
                            && s < hi - EPS
                            && uc * uc + vc * vc <= r2
                            && self.passable(self.id(i, j))
                        {
                            fov.mark(i, j);
                        }
                    }
                }
                // The shadows this column casts on the next ones.
                let mut open = lo;
                for n in n_lo..=n_hi {
                    let (i, j) = cell(m, n);
                    if self.passable(self.id(i, j)) {
                        continue;
                    }
                    let (va, vb) = (n as f64 - on, n as f64 + 1.0 - on);
                    let s_min = slope(va, ua).min(slope(va, ub));
                    let s_max = slope(vb, ua).max(slope(vb, ub));
                    if s_min > open {
                        next.push((open, s_min.min(hi)));
                    }
                    open = open.max(s_max);
                    if open >= hi {
                        break;
                    }
                }
                if open < hi {
                    next.push((open, hi));
                }
            }
            std::mem::swap(&mut intervals, &mut next);
            if intervals.is_empty() {
                break;
            }
        }
        fov.intervals = intervals;
        fov.next = next;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::space::{Occupancy, Space, UnknownPolicy};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_grid(rng: &mut ChaCha8Rng, w: usize, h: usize, walls: f64) -> GridSpace {
        let cells = (0..w * h)
            .map(|_| if rng.random_bool(walls) { Occupancy::Occupied } else { Occupancy::Free })
            .collect();
        GridSpace::new(w, h, 0.1, Point2::new(-1.0, 2.0), cells, UnknownPolicy::Lethal).unwrap()
    }

    /// Towards a disc, the wedge sweep answers as the whole sweep on every cell whose centre
    /// lies in the disc, from random origins (inside and outside it) on random maps.
    #[test]
    fn towards_a_disc_agrees_with_the_whole_sweep_inside_it() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let (mut whole, mut wedge) = (FieldOfView::new(), FieldOfView::new());
        let mut compared = 0;
        for _ in 0..200 {
            let g = random_grid(&mut rng, 40, 30, 0.15);
            let o = Point2::new(rng.random_range(-1.0..3.0), rng.random_range(2.0..5.0));
            let c = Point2::new(rng.random_range(-1.0..3.0), rng.random_range(2.0..5.0));
            let rho = rng.random_range(0.05..1.2);
            let radius = rng.random_range(0.5..4.0);
            g.field_of_view(o, radius, &mut whole);
            g.field_of_view_towards(o, radius, Some((c, rho)), &mut wedge);
            for a in 0..g.len() {
                if g.centre(a).dist(c) <= rho {
                    assert_eq!(
                        whole.visible(a),
                        wedge.visible(a),
                        "cell {a} from {o:?} towards {c:?} r {rho}"
                    );
                    compared += 1;
                }
            }
        }
        assert!(compared > 10_000, "{compared}");
    }

    /// Every cell within the radius, from random origins on random maps: the sweep gives the
    /// answer of `line_of_sight` from the cell's centre to the origin.
    #[test]
    fn agrees_with_line_of_sight_on_random_maps() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut fov = FieldOfView::new();
        let mut checked = 0;
        for trial in 0..60 {
            let walls = [0.05, 0.2, 0.4][trial % 3];
            let g = random_grid(&mut rng, 37, 29, walls);
            let (lo, hi) = g.bounds();
            let o = Point2::new(rng.random_range(lo.x..hi.x), rng.random_range(lo.y..hi.y));
            let radius = rng.random_range(0.3..2.5);
            g.field_of_view(o, radius, &mut fov);
            let mut cells = Vec::new();
            g.areas_within(o, radius, &mut cells);
            for &a in &cells {
                let want = g.line_of_sight(g.centre(a), o);
                assert_eq!(fov.visible(a), want, "trial {trial}: cell {:?} from {o:?}", g.cell(a));
                checked += 1;
            }
        }
        assert!(checked > 10_000, "{checked}");
    }

    /// Origins on cell centres, edges and corners, where segments run along edges and through
    /// corners: the cases where the two can differ (rounding decides either way there).
    /// Counted, and held below 0.1 % of the cells (14 of 36 000 when written).
    #[test]
    fn agrees_with_line_of_sight_from_aligned_origins() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut fov = FieldOfView::new();
        let (mut differ, mut total) = (Vec::new(), 0usize);
        for trial in 0..60 {
            let g = random_grid(&mut rng, 23, 19, [0.1, 0.3][trial % 2]);
            let (i, j) = (rng.random_range(2..21), rng.random_range(2..17));
            let (fx, fy) = [(0.5, 0.5), (0.0, 0.0), (0.0, 0.5), (0.5, 0.0), (0.25, 0.5)][trial % 5];
            let o = Point2::new(-1.0 + (i as f64 + fx) * 0.1, 2.0 + (j as f64 + fy) * 0.1);
            g.field_of_view(o, 1.5, &mut fov);
            let mut cells = Vec::new();
            g.areas_within(o, 1.5, &mut cells);
            total += cells.len();
            for &a in &cells {
                if fov.visible(a) != g.line_of_sight(g.centre(a), o) {
                    differ.push((trial, g.cell(a), o));
                }
            }
        }
        assert!(total > 20_000, "{total}");
        assert!(differ.len() * 1000 < total, "{} of {total} cells differ: {:?}", differ.len(), &differ[..10]);
    }

    #[test]
    fn walls_cast_shadows_and_the_origin_cell_must_be_free() {
        let rows = ["..........", "....#.....", "....#.....", "....#.....", ".........."];
        let g = GridSpace::from_ascii(&rows, 1.0, Point2::default(), ".", "").unwrap();
        let mut fov = FieldOfView::new();
        g.field_of_view(Point2::new(7.5, 2.5), 20.0, &mut fov);
        assert!(!fov.visible(g.id(2, 2)), "behind the wall");
        assert!(fov.visible(g.id(6, 3)));
        assert!(!fov.visible(g.id(4, 2)), "the wall itself");
        assert!(fov.visible(g.id(4, 0)), "below the wall's end");
        assert_eq!(fov.visible(g.id(0, 0)), g.line_of_sight(g.centre(g.id(0, 0)), Point2::new(7.5, 2.5)));
        g.field_of_view(Point2::new(4.5, 2.5), 20.0, &mut fov);
        assert_eq!(fov.count(), 0, "from inside a wall nothing is seen");
        g.field_of_view(Point2::new(-3.0, 2.5), 20.0, &mut fov);
        assert_eq!(fov.count(), 0, "from off the map nothing is seen");
        assert!(!fov.visible(g.id(0, 0)));
    }
}
