//! A 2-D mixture's density over a regular grid, without an `exp` per cell and component.
//!
//! Along a row (y fixed) a Gaussian's exponent is a quadratic in x, so from one cell to the one
//! s further on the density is multiplied by a ratio that is itself multiplied by the constant
//! exp(−a s²) (a = the precision's xx entry): two multiplications a cell. Four such recurrences
//! run interleaved (s = 4 cells) so that they do not wait on one another. Each row starts at the
//! cell nearest the component's peak and walks outwards both ways, so the values only shrink,
//! and a walk stops once every value is below [`TAIL`] of the component's peak. The exact value is
//! recomputed every [`ANCHOR`] cells, which keeps the accumulated rounding below 1e-12 relative.

use super::LearnError;
use super::gmm::Gmm;
use rayon::prelude::*;

/// Cells between exact re-evaluations along a row.
pub const ANCHOR: usize = 256;

/// A walk stops where a component has fallen below this fraction of its own peak (Mahalanobis
/// distance > 8.8): what it leaves out is below 1e-17 of the component's peak in every cell,
/// and below 1e-11 of it summed over a million cells.
pub const TAIL: f64 = 1e-17;

/// A regular grid of cell centres: x = x_min + (col + ½)·cell, y = y_min + (row + ½)·cell,
/// values row-major (index = row · cols + col).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridSpec {
    /// Left edge.
    pub x_min: f64,
    /// Bottom edge.
    pub y_min: f64,
    /// Cell size.
    pub cell: f64,
    /// Columns.
    pub cols: usize,
    /// Rows.
    pub rows: usize,
}

struct Comp2 {
    mx: f64,
    my: f64,
    a: f64,
    b: f64,
    c: f64,
    /// ln of weight / (2π √det Σ).
    log_norm: f64,
    /// TAIL × the component's peak density.
    floor: f64,
}

impl Gmm {
    /// p(x, y) at every cell centre of `grid`, into `out` (length rows · cols), for a 2-D
    /// mixture. Rows are computed in parallel.
    pub fn density_grid(&self, grid: &GridSpec, out: &mut [f64]) -> Result<(), LearnError> {
        if self.dim() != 2 {
            return Err(LearnError::BadModel(format!(
                "density_grid needs a 2-D mixture, this one is {}-D",
                self.dim()
            )));
        }
        if out.len() != grid.rows * grid.cols || !(grid.cell.is_finite() && grid.cell > 0.0) {
            return Err(LearnError::BadParameter {
                what: "grid".into(),
                expected: "a positive cell size and rows · cols output values",
                value: out.len() as f64,
            });
        }
        let comps: Vec<Comp2> = (0..self.k())
            .filter(|&i| self.weights()[i] > 0.0)
            .map(|i| {
                let s = &self.covariances()[i];
                let det = s[0] * s[3] - s[1] * s[2];
                Comp2 {
                    mx: self.means()[i][0],
                    my: self.means()[i][1],
                    a: s[3] / det,
                    b: -s[1] / det,
                    c: s[0] / det,
                    log_norm: self.weights()[i].ln() - (2.0 * std::f64::consts::PI).ln() - 0.5 * det.ln(),
                    floor: 0.0,
                }
            })
            .map(|c: Comp2| Comp2 { floor: TAIL * c.log_norm.exp(), ..c })
            .collect();
        out.par_chunks_mut(grid.cols).enumerate().for_each(|(r, row)| {
            row.fill(0.0);
            let y = grid.y_min + (r as f64 + 0.5) * grid.cell;
            for c in &comps {
                add_row(c, grid, y - c.my, row);
            }
        });
        Ok(())
    }
}

/// Independent recurrences per walk: columns c, c+1, c+2, c+3 each step by `LANES` cells, so
/// the multiplications of one cell do not wait on the previous cell's.
const LANES: usize = 4;

fn add_row(c: &Comp2, g: &GridSpec, dy: f64, row: &mut [f64]) {
    let h = g.cell;
    // Peak of the row: dq/dx = 0 at dx = −b·dy/a.
    let peak_x = c.mx - c.b * dy / c.a;
    let start = ((peak_x - g.x_min) / h - 0.5).round().clamp(0.0, (g.cols - 1) as f64) as usize;
    // The row's largest value is at `start`: a row entirely in the tail adds nothing.
    let x = g.x_min + (start as f64 + 0.5) * h - c.mx;
    if c.log_norm - 0.5 * (c.a * x * x + 2.0 * c.b * x * dy + c.c * dy * dy) < c.floor.ln() {
        return;
    }
    walk(c, g, dy, row, start, true);
    if start > 0 {
        walk(c, g, dy, row, start - 1, false);
    }
}

/// Adds the component's density to `row` from column `from` outwards (rightwards or leftwards).
fn walk(c: &Comp2, g: &GridSpec, dy: f64, row: &mut [f64], from: usize, right: bool) {
    let h = g.cell;
    let s = if right { LANES as f64 * h } else { -(LANES as f64) * h };
    let x_at = |col: usize| g.x_min + (col as f64 + 0.5) * h;
    let q = |dx: f64| c.a * dx * dx + 2.0 * c.b * dx * dy + c.c * dy * dy;
    let exact = |col: usize| (c.log_norm - 0.5 * q(x_at(col) - c.mx)).exp();
    // v(x + s) / v(x) = exp(−½(2a·s·dx + a·s² + 2b·dy·s)); that ratio itself changes by exp(−a·s²).
    let ratio = |col: usize| {
        let dx = x_at(col) - c.mx;
        (-0.5 * (2.0 * c.a * s * dx + c.a * s * s + 2.0 * c.b * dy * s)).exp()
    };
    let t = (-c.a * s * s).exp();
    let col_of = |i: usize| if right { from + i } else { from - i };
    // The cells in walking order, block by block of ANCHOR cells.
    let (v, r) = (&mut [0.0; LANES], &mut [0.0; LANES]);
    let anchor = |i: usize, n: usize, v: &mut [f64; LANES], r: &mut [f64; LANES]| {
        for l in 0..LANES.min(n) {
            v[l] = exact(col_of(i + l));
            r[l] = ratio(col_of(i + l));
        }
        v.iter().any(|&x| x >= c.floor)
    };
    let spent = |v: &[f64; LANES]| v.iter().all(|&x| x < c.floor);
    if right {
        for (b, block) in row[from..].chunks_mut(ANCHOR).enumerate() {
            if !anchor(b * ANCHOR, block.len(), v, r) {
                return;
            }
            for chunk in block.chunks_mut(LANES) {
                for (l, cell) in chunk.iter_mut().enumerate() {
                    *cell += v[l];
                    v[l] *= r[l];
                    r[l] *= t;
                }
                if spent(v) {
                    return;
                }
            }
        }
    } else {
        for (b, block) in row[..=from].rchunks_mut(ANCHOR).enumerate() {
            if !anchor(b * ANCHOR, block.len(), v, r) {
                return;
            }
            for chunk in block.rchunks_mut(LANES) {
                for (l, cell) in chunk.iter_mut().rev().enumerate() {
                    *cell += v[l];
                    v[l] *= r[l];
                    r[l] *= t;
                }
                if spent(v) {
                    return;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_direct_evaluation() {
        let g = Gmm::new(
            vec![0.3, 0.7],
            vec![vec![1.0, 2.0], vec![3.0, 1.5]],
            vec![vec![0.4, 0.15, 0.15, 0.2], vec![1.1, -0.5, -0.5, 0.6]],
        )
        .unwrap();
        for cols in [1, 2, 3, 5, 67, 150] {
            check(&g, GridSpec { x_min: -1.0, y_min: -0.5, cell: 0.037, cols, rows: 90 });
        }
    }

    fn check(g: &Gmm, spec: GridSpec) {
        let mut fast = vec![0.0; spec.rows * spec.cols];
        g.density_grid(&spec, &mut fast).unwrap();
        let pts: Vec<f64> = (0..spec.rows)
            .flat_map(|r| {
                (0..spec.cols)
                    .flat_map(move |c| [-1.0 + (c as f64 + 0.5) * 0.037, -0.5 + (r as f64 + 0.5) * 0.037])
            })
            .collect();
        let direct = g.score_samples(&pts).unwrap();
        for (f, d) in fast.iter().zip(&direct) {
            let d = d.exp();
            // Exact to 1e-12, up to the tail cut-off (TAIL of the largest peak).
            assert!((f - d).abs() <= 1e-12 * d + 2.0 * TAIL, "{f} vs {d}");
        }
    }
}
