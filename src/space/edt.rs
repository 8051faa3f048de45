//! Exact Euclidean distance transform over a raster (Felzenszwalb & Huttenlocher, "Distance
//! transforms of sampled functions", 2012), shared by the grid's inflation and the room
//! segmentation.

/// Squared Euclidean distance, in cells², from every cell of a `width` × `height` raster (row
/// major) to the nearest cell where `obstacle` holds. Cells off the raster do not count as
/// obstacles; `f64::INFINITY` everywhere when there is no obstacle. O(cells).
pub fn squared_distance_transform(width: usize, height: usize, obstacle: impl Fn(usize) -> bool) -> Vec<f64> {
    squared_distance_transform_u32(width, height, obstacle)
        .into_iter()
        .map(|d| if d == NONE { f64::INFINITY } else { d as f64 })
        .collect()
}

/// No obstacle anywhere, in [`squared_distance_transform_u32`].
pub const NONE: u32 = u32::MAX;

/// [`squared_distance_transform`] in integers: [`NONE`] where there is no obstacle, and
/// squared distances above `u32::MAX − 1` saturate there (rasters over 46 000 cells across).
///
/// The first pass (the distance to the nearest obstacle in the same column) is two sweeps over
/// whole rows, down and up, as in Meijster et al. ("A general algorithm for computing distance
/// transforms in linear time", 2000): the rows are read in memory order and each step is a
/// row-wide minimum. The second (the lower envelope of parabolas along each row, Meijster's
/// integer form) runs on the rows in parallel. The result is the same on any number of threads.
pub fn squared_distance_transform_u32(
    width: usize,
    height: usize,
    obstacle: impl Fn(usize) -> bool,
) -> Vec<u32> {
    use rayon::prelude::*;
    let (w, h) = (width, height);
    // Column distances in cells, u32::MAX for "no obstacle in this column".
    let mut g: Vec<u32> = vec![u32::MAX; w * h];
    for j in 0..h {
        let (done, rest) = g.split_at_mut(j * w);
        let row = &mut rest[..w];
        let below = if j > 0 { Some(&done[(j - 1) * w..]) } else { None };
        for (i, v) in row.iter_mut().enumerate() {
            *v = if obstacle(j * w + i) { 0 } else { below.map_or(u32::MAX, |b| b[i].saturating_add(1)) };
        }
    }
    for j in (0..h.saturating_sub(1)).rev() {
        let (head, tail) = g.split_at_mut((j + 1) * w);
        let row = &mut head[j * w..];
        for (v, &above) in row.iter_mut().zip(&tail[..w]) {
            *v = (*v).min(above.saturating_add(1));
        }
    }
    if w == 0 {
        return g;
    }
    // A column without obstacle stands for one farther than any distance on the raster. Each
    // row's column distances are copied out and the row is overwritten with its result.
    let far = (w + h + 1) as i64;
    g.par_chunks_mut(w).for_each_init(
        || (vec![0i64; w], vec![0usize; w], vec![0usize; w]),
        |(gi, s, t), row| {
            for (x, &c) in gi.iter_mut().zip(row.iter()) {
                *x = if c == u32::MAX { far } else { c as i64 };
            }
            envelope(gi, row, s, t, far);
        },
    );
    g
}

/// Meijster's second phase on one row: `out[x]` = min over i of (x − i)² + g(i)².
fn envelope(g: &[i64], out: &mut [u32], s: &mut [usize], t: &mut [usize], far: i64) {
    let m = g.len();
    let f = |x: usize, i: usize| {
        let dx = x as i64 - i as i64;
        dx * dx + g[i] * g[i]
    };
    let sep = |i: usize, u: usize| {
        let (i2, u2) = ((i * i) as i64, (u * u) as i64);
        (u2 - i2 + g[u] * g[u] - g[i] * g[i]).div_euclid(2 * (u as i64 - i as i64))
    };
    let mut q: isize = 0;
    s[0] = 0;
    t[0] = 0;
    for u in 1..m {
        while q >= 0 && f(t[q as usize], s[q as usize]) > f(t[q as usize], u) {
            q -= 1;
        }
        if q < 0 {
            q = 0;
            s[0] = u;
        } else {
            let x = 1 + sep(s[q as usize], u);
            if x >= 0 && (x as usize) < m {
                q += 1;
                s[q as usize] = u;
                t[q as usize] = x as usize;
            }
        }
    }
    for u in (0..m).rev() {
        let v = f(u, s[q as usize]);
        out[u] = if g[s[q as usize]] >= far { NONE } else { v.min(NONE as i64 - 1) as u32 };
        if u == t[q as usize] {
            q -= 1;
        }
    }
}
