//! Small statistics for experiment tables.

/// Mean and sample standard deviation (n − 1 in the denominator; 0 for fewer than two values).
/// NaN for no values.
pub fn mean_std(values: &[f64]) -> (f64, f64) {
    let n = values.len();
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    if n < 2 {
        return (mean, 0.0);
    }
    let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1) as f64;
    (mean, var.sqrt())
}

/// A seed for one part of an experiment (a demonstration, a run), derived from the experiment's
/// seed and the part's indices by SplitMix64 steps: different parts get unrelated streams, and
/// the same part always the same one.
pub fn sub_seed(seed: u64, parts: &[u64]) -> u64 {
    let mix = |mut z: u64| {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    parts.iter().fold(mix(seed), |h, &p| mix(h ^ p))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_sample_std() {
        let (m, s) = mean_std(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]);
        assert!((m - 5.0).abs() < 1e-12);
        // Σ(x − 5)² = 32 over 7.
        assert!((s - (32.0f64 / 7.0).sqrt()).abs() < 1e-12);
        assert_eq!(mean_std(&[3.0]), (3.0, 0.0));
        assert!(mean_std(&[]).0.is_nan());
    }

    #[test]
    fn sub_seeds_differ_by_part_and_repeat() {
        assert_eq!(sub_seed(7, &[1, 2]), sub_seed(7, &[1, 2]));
        assert_ne!(sub_seed(7, &[1, 2]), sub_seed(7, &[2, 1]));
        assert_ne!(sub_seed(7, &[1]), sub_seed(8, &[1]));
        assert_ne!(sub_seed(0, &[0]), sub_seed(0, &[0, 0]));
    }
}
