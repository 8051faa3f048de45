//! k-means: k-means++ seeding (greedy, as scikit-learn: 2 + ⌊ln k⌋ candidates a step) and Lloyd
//! iterations until the centres move less than `tol` × the mean per-dimension variance.

use rand::Rng;

/// Squared distance between two points.
#[inline]
pub(crate) fn dist2(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// Labels of `n` samples of dimension `d` (row-major `x`) in `k` clusters.
pub fn kmeans_labels(
    x: &[f64],
    d: usize,
    k: usize,
    rng: &mut impl Rng,
    max_iter: usize,
    tol: f64,
) -> Vec<usize> {
    let n = x.len() / d;
    let row = |i: usize| &x[i * d..(i + 1) * d];
    let mut centres = seed_plus_plus(x, d, k, rng);
    let var: f64 = (0..d)
        .map(|j| {
            let m = (0..n).map(|i| x[i * d + j]).sum::<f64>() / n as f64;
            (0..n).map(|i| (x[i * d + j] - m).powi(2)).sum::<f64>() / n as f64
        })
        .sum::<f64>()
        / d as f64;
    let threshold = tol * var;
    let mut labels = vec![0usize; n];
    for _ in 0..max_iter {
        let mut far = (0usize, -1.0f64);
        for (i, l) in labels.iter_mut().enumerate() {
            let (best, bd) = nearest(row(i), &centres, d);
            *l = best;
            if bd > far.1 {
                far = (i, bd);
            }
        }
        let mut sums = vec![0.0; k * d];
        let mut counts = vec![0usize; k];
        for (i, &l) in labels.iter().enumerate() {
            counts[l] += 1;
            for j in 0..d {
                sums[l * d + j] += x[i * d + j];
            }
        }
        let mut shift = 0.0;
        for c in 0..k {
            let new: Vec<f64> = if counts[c] == 0 {
                // An empty cluster takes the sample farthest from its centre.
                row(far.0).to_vec()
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
    for (i, l) in labels.iter_mut().enumerate() {
        *l = nearest(row(i), &centres, d).0;
    }
    labels
}

fn nearest(p: &[f64], centres: &[f64], d: usize) -> (usize, f64) {
    let mut best = (0, f64::INFINITY);
    for (c, centre) in centres.chunks_exact(d).enumerate() {
        let dd = dist2(p, centre);
        if dd < best.1 {
            best = (c, dd);
        }
    }
    best
}

/// Greedy k-means++: each new centre is the best of several candidates drawn with probability
/// ∝ squared distance to the nearest centre so far.
fn seed_plus_plus(x: &[f64], d: usize, k: usize, rng: &mut impl Rng) -> Vec<f64> {
    let n = x.len() / d;
    let row = |i: usize| &x[i * d..(i + 1) * d];
    let trials = 2 + (k as f64).ln().floor() as usize;
    let mut centres = Vec::with_capacity(k * d);
    let first = rng.random_range(0..n);
    centres.extend_from_slice(row(first));
    let mut closest: Vec<f64> = (0..n).map(|i| dist2(row(i), row(first))).collect();
    let mut pot: f64 = closest.iter().sum();
    for _ in 1..k {
        let mut best: Option<(usize, f64, Vec<f64>)> = None;
        for _ in 0..trials {
            let cand = if pot > 0.0 {
                let r = rng.random::<f64>() * pot;
                let mut acc = 0.0;
                let mut pick = n - 1;
                for (i, &c) in closest.iter().enumerate() {
                    acc += c;
                    if acc >= r {
                        pick = i;
                        break;
                    }
                }
                pick
            } else {
                rng.random_range(0..n)
            };
            let new_closest: Vec<f64> = (0..n).map(|i| closest[i].min(dist2(row(i), row(cand)))).collect();
            let new_pot: f64 = new_closest.iter().sum();
            if best.as_ref().is_none_or(|b| new_pot < b.1) {
                best = Some((cand, new_pot, new_closest));
            }
        }
        if let Some((c, p, cl)) = best {
            centres.extend_from_slice(row(c));
            pot = p;
            closest = cl;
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
