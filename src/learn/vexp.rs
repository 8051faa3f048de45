//! exp(x) for the EM's log-domain normalisation, in straight-line arithmetic that the compiler
//! vectorises (glibc's `exp` is a call per value, a quarter of a fit's time).
//!
//! The classic reduction: x = n ln 2 + r with n = round(x / ln 2) and |r| ≤ ½ ln 2 (ln 2 split
//! in two parts, so n ln 2 is exact to 2⁻¹⁰⁶), exp(r) by its Taylor series to r¹³ (the
//! remainder is below 4·10⁻¹⁸), and 2ⁿ written straight into the exponent bits. Every
//! multiply-add is fused ([`f64::mul_add`], one rounding), so the result is the same bits with
//! and without FMA instructions, on every CPU; it is within 1 ulp of the correctly rounded
//! value (`tests::within_one_ulp_of_std`).

/// 1.5 · 2⁵²: adding it rounds a value below 2⁵¹ in magnitude to an integer, found in the
/// low bits of the sum.
const SHIFT: f64 = 6_755_399_441_055_744.0;
const LOG2_E: f64 = std::f64::consts::LOG2_E;
/// ln 2 = LN2_HI + LN2_LO, LN2_HI with 11 trailing zero bits (n·LN2_HI is exact for |n| < 2¹¹).
const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000);
const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76);
/// Below ln(f64::MIN_POSITIVE) the true value is subnormal; this gives 0 there.
const MIN_X: f64 = -708.396_418_532_264_1;
/// Above this 2ⁿ leaves the exponent range; this gives +∞ there.
const MAX_X: f64 = 709.0;

/// exp(x): within 1 ulp for x ∈ [−708.39, 709]; 0 below (exp(−∞) = 0), +∞ above, NaN for NaN.
#[inline(always)]
pub(crate) fn exp(x: f64) -> f64 {
    // NaN stays NaN through the clamp and flows through to a NaN result.
    let xc = x.clamp(MIN_X, MAX_X);
    let t = xc.mul_add(LOG2_E, SHIFT);
    let n = t - SHIFT;
    let r = n.mul_add(-LN2_LO, n.mul_add(-LN2_HI, xc));
    // exp(r) − 1 − r = r² Σ_{j ≥ 2} r^{j−2} / j!, by Horner.
    let mut q: f64 = 1.0 / 6_227_020_800.0;
    for c in [
        1.0 / 479_001_600.0,
        1.0 / 39_916_800.0,
        1.0 / 3_628_800.0,
        1.0 / 362_880.0,
        1.0 / 40_320.0,
        1.0 / 5_040.0,
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        0.5,
    ] {
        q = q.mul_add(r, c);
    }
    let e = 1.0 + (r * r).mul_add(q, r);
    // n + 1023 into the exponent field: the low bits of t hold n (two's complement).
    let biased = t.to_bits().wrapping_sub(SHIFT.to_bits()).wrapping_add(1023);
    let y = e * f64::from_bits(biased << 52);
    if x < MIN_X {
        0.0
    } else if x > MAX_X {
        f64::INFINITY
    } else {
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Distance in units in the last place between two finite positives.
    fn ulps(a: f64, b: f64) -> u64 {
        a.to_bits().abs_diff(b.to_bits())
    }

    #[test]
    fn within_one_ulp_of_std() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut worst = (0, 0.0);
        for i in 0..400_000 {
            // Uniform over the whole range, and dense over the EM's usual [−50, 0].
            let x = if i % 2 == 0 { rng.random_range(MIN_X..MAX_X) } else { rng.random_range(-50.0..0.0) };
            let u = ulps(exp(x), x.exp());
            if u > worst.0 {
                worst = (u, x);
            }
        }
        assert!(worst.0 <= 1, "{} ulp at x = {}", worst.0, worst.1);
        for x in [0.0, -0.0, 1.0, -1.0, 1e-300, -1e-300, 0.5 * std::f64::consts::LN_2, -700.0, 700.0] {
            assert!(ulps(exp(x), x.exp()) <= 1, "x = {x}");
        }
        assert_eq!(exp(0.0), 1.0);
    }

    #[test]
    fn edges() {
        assert_eq!(exp(f64::NEG_INFINITY), 0.0);
        assert_eq!(exp(-1000.0), 0.0);
        assert_eq!(exp(f64::INFINITY), f64::INFINITY);
        assert_eq!(exp(710.0), f64::INFINITY);
        assert!(exp(f64::NAN).is_nan());
        assert!(exp(MIN_X) > 0.0 && exp(MIN_X) < 2.3e-308);
    }
}
