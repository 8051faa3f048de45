//! k-means: k-means++ seeding (greedy, as scikit-learn: 2 + ⌊ln k⌋ candidates a step) and Lloyd
//! iterations until the centres move less than `tol` × the mean per-dimension variance.

use super::columns::Columns;
use rand::Rng;

/// Squared distance between two points.
#[inline]
pub(crate) fn dist2(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// Labels of `n` samples of dimension `d` (row-major `x`) in `k` clusters.
///
/// The distances run over the samples by columns, in vector registers where the CPU has them
/// (AVX2, chosen at run time); each distance is still summed over dimensions in order, so the
/// labels are the same on every CPU.
pub fn kmeans_labels(
    x: &[f64],
    d: usize,
    k: usize,
    rng: &mut impl Rng,
    max_iter: usize,
    tol: f64,
) -> Vec<usize> {
    struct Op<'a, R>(&'a [f64], usize, usize, &'a mut R, usize, f64);
    impl<R: Rng> pulp::WithSimd for Op<'_, R> {
        type Output = Vec<usize>;
        #[inline(always)]
        fn with_simd<S: pulp::Simd>(self, _: S) -> Vec<usize> {
            let Op(x, d, k, rng, max_iter, tol) = self;
            kmeans_kernel(x, d, k, rng, max_iter, tol)
        }
    }
    pulp::Arch::new().dispatch(Op(x, d, k, rng, max_iter, tol))
}

/// Samples per block of the assignment step: a block's distances stay in the L1 cache.
const BLOCK: usize = 256;

/// [`kmeans_labels`]'s body, inlined into each instruction set's version.
#[inline(always)]
fn kmeans_kernel(x: &[f64], d: usize, k: usize, rng: &mut impl Rng, max_iter: usize, tol: f64) -> Vec<usize> {
    let n = x.len() / d;
    let cols = Columns::new(x, d);
    let row = |i: usize| &x[i * d..(i + 1) * d];
    let mut centres = seed_plus_plus(x, &cols, k, rng);
    let mut var = 0.0;
    for j in 0..d {
        let col = cols.col(j);
        let mut m = 0.0;
        for &v in col {
            m += v;
        }
        m /= n as f64;
        let mut s = 0.0;
        for &v in col {
            s += (v - m).powi(2);
        }
        var += s / n as f64;
    }
    var /= d as f64;
    let threshold = tol * var;
    let mut labels = vec![0usize; n];
    let mut best = vec![0.0; BLOCK];
    let mut dist = vec![0.0; BLOCK];
    for _ in 0..max_iter {
        let far = assign(&cols, &centres, &mut labels, &mut best, &mut dist);
        let mut sums = vec![0.0; k * d];
        let mut counts = vec![0usize; k];
        for (row, &l) in x.chunks_exact(d).zip(labels.iter()) {
            counts[l] += 1;
            for (s, &v) in sums[l * d..(l + 1) * d].iter_mut().zip(row) {
                *s += v;
            }
        }
        let mut shift = 0.0;
        for c in 0..k {
            let new: Vec<f64> = if counts[c] == 0 {
                // An empty cluster takes the sample farthest from its centre.
                row(far).to_vec()
            } else {
                (0..d).map(|j| sums[c * d + j] / counts[c] as f64).collect()
            };
            shift += dist2(&new, &centres[c * d..(c + 1) * d]);
            centres[c * d..(c + 1) * d].copy_from_slice(&new);
        }
        if shift <= threshold {
            break;
        }
    }
    assign(&cols, &centres, &mut labels, &mut best, &mut dist);
    labels
}

/// ‖x_s − c‖² for the samples `s0..s0 + out.len()`, summed over dimensions in order (as
/// [`dist2`]).
#[inline(always)]
fn sq_dists(cols: &Columns, centre: &[f64], s0: usize, out: &mut [f64]) {
    let len = out.len();
    for (j, &c) in centre.iter().enumerate() {
        let col = &cols.col(j)[s0..s0 + len];
        if j == 0 {
            for (o, &v) in out.iter_mut().zip(col) {
                *o = (v - c) * (v - c);
            }
        } else {
            for (o, &v) in out.iter_mut().zip(col) {
                *o += (v - c) * (v - c);
            }
        }
    }
}

/// Every sample's nearest centre (the first of equal distances) into `labels`; returns the
/// sample farthest from its centre (the first of equal distances).
#[inline(always)]
fn assign(
    cols: &Columns,
    centres: &[f64],
    labels: &mut [usize],
    best: &mut [f64],
    dist: &mut [f64],
) -> usize {
    let (n, d) = (labels.len(), cols.d());
    let mut far = (0usize, -1.0f64);
    for s0 in (0..n).step_by(BLOCK) {
        let len = BLOCK.min(n - s0);
        let (best, dist) = (&mut best[..len], &mut dist[..len]);
        best.fill(f64::INFINITY);
        let lab = &mut labels[s0..s0 + len];
        lab.fill(0);
        for (c, centre) in centres.chunks_exact(d).enumerate() {
            sq_dists(cols, centre, s0, dist);
            // Selects, not branches, so that the loop runs in vector registers.
            for ((b, l), &dd) in best.iter_mut().zip(lab.iter_mut()).zip(dist.iter()) {
                let nearer = dd < *b;
                *b = if nearer { dd } else { *b };
                *l = if nearer { c } else { *l };
            }
        }
        for (i, &bd) in best.iter().enumerate() {
            if bd > far.1 {
                far = (s0 + i, bd);
            }
        }
    }
    far.0
}

/// Greedy k-means++: each new centre is the best of several candidates drawn with probability
/// ∝ squared distance to the nearest centre so far.
#[inline(always)]
fn seed_plus_plus(x: &[f64], cols: &Columns, k: usize, rng: &mut impl Rng) -> Vec<f64> {
    let (n, d) = (cols.n(), cols.d());
    let row = |i: usize| &x[i * d..(i + 1) * d];
    let trials = 2 + (k as f64).ln().floor() as usize;
    let mut centres = Vec::with_capacity(k * d);
    let first = rng.random_range(0..n);
    centres.extend_from_slice(row(first));
    let mut closest = vec![0.0; n];
    sq_dists(cols, row(first), 0, &mut closest);
    let mut pot = 0.0;
    for &c in &closest {
        pot += c;
    }
    let mut cand_closest = vec![0.0; n];
    let mut best_closest = vec![0.0; n];
    let mut cumulative = vec![0.0; n];
    for _ in 1..k {
        let mut best: Option<(usize, f64)> = None;
        // The running sums of the squared distances, once for all trials: the candidate is the
        // first sample whose running sum reaches r (non-decreasing, so a binary search).
        let mut acc = 0.0;
        for (cu, &c) in cumulative.iter_mut().zip(&closest) {
            acc += c;
            *cu = acc;
        }
        for _ in 0..trials {
            let cand = if pot > 0.0 {
                let r = rng.random::<f64>() * pot;
                cumulative.partition_point(|&cu| cu < r).min(n - 1)
            } else {
                rng.random_range(0..n)
            };
            sq_dists(cols, row(cand), 0, &mut cand_closest);
            let mut new_pot = 0.0;
            for (nc, &c) in cand_closest.iter_mut().zip(&closest) {
                *nc = c.min(*nc);
                new_pot += *nc;
            }
            if best.is_none_or(|b| new_pot < b.1) {
                best = Some((cand, new_pot));
                std::mem::swap(&mut best_closest, &mut cand_closest);
            }
        }
        if let Some((c, p)) = best {
            centres.extend_from_slice(row(c));
            pot = p;
            std::mem::swap(&mut closest, &mut best_closest);
        }
    }
    centres
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn column_distances_match_the_row_by_row_ones() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let d = 5;
        let x: Vec<f64> = (0..613 * d).map(|_| rng.random::<f64>() * 10.0 - 5.0).collect();
        let centres: Vec<f64> = x[..4 * d].iter().map(|v| v + 0.25).collect();
        let cols = Columns::new(&x, d);
        let mut labels = vec![0; 613];
        let (mut best, mut dist) = (vec![0.0; BLOCK], vec![0.0; BLOCK]);
        let far = assign(&cols, &centres, &mut labels, &mut best, &mut dist);
        let mut want_far = (0, -1.0);
        for (i, row) in x.chunks_exact(d).enumerate() {
            let mut want = (0, f64::INFINITY);
            for (c, centre) in centres.chunks_exact(d).enumerate() {
                let dd = dist2(row, centre);
                if dd < want.1 {
                    want = (c, dd);
                }
            }
            assert_eq!(labels[i], want.0, "sample {i}");
            if want.1 > want_far.1 {
                want_far = (i, want.1);
            }
            let mut one = [0.0];
            sq_dists(&cols, &centres[..d], i, &mut one);
            assert_eq!(one[0].to_bits(), dist2(row, &centres[..d]).to_bits());
        }
        assert_eq!(far, want_far.0);
    }

    #[test]
    fn separates_three_blobs() {
        let mut x = Vec::new();
        for (cx, cy) in [(0.0, 0.0), (10.0, 0.0), (0.0, 10.0)] {
            for i in 0..30 {
                let t = i as f64 * 0.21;
                x.extend_from_slice(&[cx + t.sin(), cy + t.cos()]);
            }
        }
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let l = kmeans_labels(&x, 2, 3, &mut rng, 300, 1e-4);
        for b in 0..3 {
            let first = l[b * 30];
            assert!(l[b * 30..(b + 1) * 30].iter().all(|&v| v == first));
        }
        assert!(l[0] != l[30] && l[30] != l[60] && l[0] != l[60]);
    }
}
