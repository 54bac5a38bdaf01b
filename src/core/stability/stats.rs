//! The statistics the stability cases (and the tests) judge by: standard-error and binomial
//! checks, and the support gaps a result's warnings report.

use crate::core::warning::{Warning, Zero};

/// Whether `est` is finite, its standard error positive and finite, and
/// |est − exact| ≤ k·se.
pub fn within_se(est: f64, se: f64, exact: f64, k: f64) -> bool {
    est.is_finite() && se.is_finite() && se > 0.0 && (est - exact).abs() <= k * se
}

/// |est − exact| / se (∞ when se = 0 and est ≠ exact, NaN for NaN input).
pub fn z_score(est: f64, se: f64, exact: f64) -> f64 {
    (est - exact).abs() / se
}

/// The binomial z statistic of `k` successes in `n` trials of probability `p`.
pub fn binomial_z(k: u64, n: u64, p: f64) -> f64 {
    let n = n as f64;
    (k as f64 - n * p) / (n * p * (1.0 - p)).sqrt()
}

/// |a − b| / |b|.
pub fn relative_error(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// Whether `warnings` report a support gap where `zero` is 0, with a range within `tol` of
/// `want`.
pub fn reports_gap(warnings: &[Warning], zero: Zero, want: (f64, f64), tol: f64) -> bool {
    warnings.iter().any(|w| match w {
        Warning::SupportGap {
            zero: z, ranges, ..
        } => {
            *z == zero
                && ranges
                    .iter()
                    .any(|&(lo, hi)| (lo - want.0).abs() <= tol && (hi - want.1).abs() <= tol)
        }
        _ => false,
    })
}
