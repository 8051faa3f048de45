//! A 2-D mixture's density over a regular grid, without an `exp` per cell and component.
//!
//! Along a row (y fixed) a Gaussian's exponent is a quadratic in x, so from one cell to the next
//! the density is multiplied by a ratio that is itself multiplied by the constant exp(−a h²)
//! (a = the precision's xx entry, h = the cell size): two multiplications a cell. Each row starts
//! at the cell nearest the component's peak and walks outwards both ways, so the values only
//! shrink, and a walk stops once the value underflows. The exact value is recomputed every
//! [`ANCHOR`] cells, which keeps the accumulated rounding below 1e-12 relative.

use super::LearnError;
use super::gmm::Gmm;
use rayon::prelude::*;

/// Cells between exact re-evaluations along a row.
pub const ANCHOR: usize = 64;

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
                }
            })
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

fn add_row(c: &Comp2, g: &GridSpec, dy: f64, row: &mut [f64]) {
    let h = g.cell;
    let x_at = |col: usize| g.x_min + (col as f64 + 0.5) * h;
    let q = |dx: f64| c.a * dx * dx + 2.0 * c.b * dx * dy + c.c * dy * dy;
    let exact = |col: usize| (c.log_norm - 0.5 * q(x_at(col) - c.mx)).exp();
    // Peak of the row: dq/dx = 0 at dx = −b·dy/a.
    let peak_x = c.mx - c.b * dy / c.a;
    let start = ((peak_x - g.x_min) / h - 0.5).round().clamp(0.0, (g.cols - 1) as f64) as usize;
    let t = (-c.a * h * h).exp();
    // Rightwards: v(col+1) = v(col)·r, r(col+1) = r(col)·t.
    let ratio_right = |col: usize| {
        let dx = x_at(col) - c.mx;
        (-0.5 * (2.0 * c.a * h * dx + c.a * h * h + 2.0 * c.b * dy * h)).exp()
    };
    let ratio_left = |col: usize| {
        let dx = x_at(col) - c.mx;
        (-0.5 * (-2.0 * c.a * h * dx + c.a * h * h - 2.0 * c.b * dy * h)).exp()
    };
    let (mut v, mut r) = (exact(start), ratio_right(start));
    let mut col = start;
    loop {
        row[col] += v;
        col += 1;
        if col >= g.cols || v == 0.0 {
            break;
        }
        if (col - start).is_multiple_of(ANCHOR) {
            v = exact(col);
            r = ratio_right(col);
        } else {
            v *= r;
            r *= t;
        }
    }
    if start == 0 {
        return;
    }
    let (mut v, mut r) = (exact(start) * ratio_left(start), ratio_left(start) * t);
    let mut col = start - 1;
    loop {
        row[col] += v;
        if col == 0 || v == 0.0 {
            break;
        }
        col -= 1;
        if (start - col).is_multiple_of(ANCHOR) {
            v = exact(col);
            r = ratio_left(col);
        } else {
            v *= r;
            r *= t;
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
        let spec = GridSpec { x_min: -1.0, y_min: -0.5, cell: 0.037, cols: 150, rows: 90 };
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
            assert!((f - d).abs() <= 1e-12 * d.max(1e-300) + 1e-300, "{f} vs {d}");
        }
    }
}
