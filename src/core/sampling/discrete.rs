//! Discrete selection from cumulative weights: the one selection routine of batch SIR, the
//! scene's RIS and the explainer.

use super::reservoir::pow2;

/// The index k with cum[k−1] ≤ target < cum[k] among the prefix sums `cum` of non-negative
/// weights (so a zero weight is never chosen): the discrete selection of batch SIR. When
/// rounding makes target ≥ the total, the last candidate with positive weight.
#[inline]
pub fn select_cumulative(cum: &[f64], target: f64) -> usize {
    let n = cum.len();
    let mut k = cum.partition_point(|&c| c <= target);
    if k >= n {
        k = n - 1;
        while k > 0 && cum[k] == cum[k - 1] {
            k -= 1;
        }
    }
    k
}

/// Prefix sums of `weights` (finite, ≥ 0) into `cum` (cleared first), and their total as
/// (sum, scale), the true total being sum · scale: when the plain sum overflows, the weights
/// are summed divided by the largest one (so a selection by `cum` stays exact).
#[inline]
pub fn prefix_sums(weights: &[f64], cum: &mut Vec<f64>) -> (f64, f64) {
    cum.clear();
    let mut acc = 0.0;
    cum.extend(weights.iter().map(|w| {
        acc += w;
        acc
    }));
    if !acc.is_infinite() {
        return (acc, 1.0);
    }
    let wmax = weights.iter().cloned().fold(0.0f64, f64::max);
    let mut acc = 0.0;
    for (c, w) in cum.iter_mut().zip(weights) {
        acc += *w / wmax;
        *c = acc;
    }
    (acc, wmax)
}

/// (m, e) with v = m · 2^e and m ∈ [1, 2), for a positive normal v.
pub fn split_exponent(v: f64) -> (f64, i32) {
    let e = ((v.to_bits() >> 52) & 0x7ff) as i32 - 1023;
    (v * pow2(-e), e)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn selects_by_cumulative_weight_and_never_a_zero_one() {
        let mut cum = Vec::new();
        let total = prefix_sums(&[1.0, 0.0, 3.0, 0.0], &mut cum);
        assert_eq!(total, (4.0, 1.0));
        assert_eq!(cum, [1.0, 1.0, 4.0, 4.0]);
        assert_eq!(select_cumulative(&cum, 0.0), 0);
        assert_eq!(select_cumulative(&cum, 0.999), 0);
        assert_eq!(select_cumulative(&cum, 1.0), 2);
        assert_eq!(select_cumulative(&cum, 3.99), 2);
        // Rounded up to the total: the last candidate with positive weight, not a zero one.
        assert_eq!(select_cumulative(&cum, 4.0), 2);
        assert_eq!(split_exponent(12.0), (1.5, 3));
        // Beyond f64's range the sums are scaled by the largest weight.
        let (sum, scale) = prefix_sums(&[f64::MAX, 0.0, f64::MAX / 2.0], &mut cum);
        assert_eq!((sum, scale), (1.5, f64::MAX));
        assert_eq!(select_cumulative(&cum, 0.9), 0);
        assert_eq!(select_cumulative(&cum, 1.2), 2);
        assert_eq!(split_exponent(f64::MAX).1, 1023);
    }
}
