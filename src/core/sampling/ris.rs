//! The RIS estimate of one resampled output, written once for the estimators and the
//! explainer. (The scene's samples know f/g = V ∈ {0, 1} exactly, so their estimate is
//! V · (1/M) Σw with no division: see `scene::render`.)

/// The RIS estimate f(Y)/g(Y) · (1/M) Σw of an output Y, from f(Y), g(Y), p(Y), the weight
/// w(Y) = g/p the selection used and the mean weight (1/M) Σw.
///
/// It is evaluated as f(Y)/p(Y) · ((1/M) Σw / w(Y)), the same quantity: with M = 1 the
/// ratio is exactly 1, so the estimate is bit for bit the IS contribution f/p of the same
/// sample. Where that form overflows (a weight near f64::MAX), f/g · (1/M) Σw. A sample
/// with g = 0 or p = 0 (never selected: its weight is 0) contributes 0. The result is not
/// finite only when the estimate itself is beyond f64 (the caller reports it).
#[inline]
pub fn ris_estimate(f_y: f64, g_y: f64, p_y: f64, w_y: f64, mean_weight: f64) -> f64 {
    if !(g_y > 0.0 && p_y > 0.0) {
        return 0.0;
    }
    let c = (f_y / p_y) * (mean_weight / w_y);
    if c.is_finite() {
        c
    } else {
        (f_y / g_y) * mean_weight
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_candidate_is_importance_sampling_bit_for_bit() {
        for (f, g, p) in [(0.3, 0.7, 0.11), (1e-300, 2.0, 3.0), (-2.5, 1e-3, 7.0)] {
            let w = g / p;
            assert_eq!(ris_estimate(f, g, p, w, w), f / p);
        }
        // The estimate is f/g · mean weight, also where f/p · mean/w overflows.
        let (f, g, p) = (1e300, 1e300, 1e-300);
        let e = ris_estimate(f, g, p, f64::MAX, 2.0);
        assert!((e - 2.0).abs() < 1e-12, "{e}");
        assert_eq!(ris_estimate(1.0, 0.0, 1.0, 0.0, 1.0), 0.0);
        assert!(!ris_estimate(f64::MAX, 1e-300, 1.0, 1e-300, 1e10).is_finite());
    }
}
