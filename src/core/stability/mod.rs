//! A battery of extreme cases: zero pdfs, all-zero weights, M = 1 and M = 10⁶, N = 1,
//! weights near the ends of f64's range, signed integrands, singular expressions, tiny and
//! huge domains, and the drift of a single-precision weight sum.
//!
//! Each case runs the real code with a fixed seed, states what a correct implementation
//! must do, reports what happened with numbers, and decides pass or fail on those numbers.
//! A case never panics: an error where none is expected is a failure with the error shown.

//!
//! The cases live in [`sampling`] (what SIR outputs and weights must do) and [`estimates`]
//! (what the estimators must do); the statistics they judge by, in [`stats`], are shared
//! with the tests.

mod estimates;
mod sampling;
pub mod stats;

use serde::Serialize;

use crate::core::error::{CoreError, Result};
use crate::core::estimators::Estimate;
use crate::core::parallel::Control;
use crate::core::preset::Presets;
use crate::core::problem::{Problem, ProblemSpec};
use crate::core::sample::SampleConfig;
use crate::core::sampling::rng::chunk_rng;
use crate::core::sir::{Method, Scratch, Sir};

pub use estimates::*;
pub use sampling::*;
pub use stats::*;

/// The outcome of one extreme case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Case {
    /// Identifier, e.g. `pdf-zero-candidate`.
    pub name: &'static str,
    /// What a correct implementation must do.
    pub expected: String,
    /// What happened, with numbers.
    pub observed: String,
    /// Whether the observation meets the expectation.
    pub pass: bool,
}

/// Seed of every case (each case uses its own chunk streams under it).
pub const SEED: u64 = 2005;

/// |z| beyond which a statistical check fails; a correct implementation passes a 5σ
/// check with probability 1 − 5.7·10⁻⁷ (and deterministically, with the fixed seed).
pub const Z_MAX: f64 = 5.0;

type CaseFn = fn(&Control) -> Case;

/// Every case, in the order they run.
const CASES: [(&str, CaseFn); 13] = [
    ("pdf-zero-candidate", pdf_zero_candidate),
    ("all-weights-zero", all_weights_zero),
    ("m-equals-1", m_equals_1),
    ("m-1e6", m_1e6),
    ("n-equals-1", n_equals_1),
    ("huge-tiny-weights", huge_tiny_weights),
    ("target-zero-on-half", target_zero_on_half),
    ("proposal-misses-support", proposal_misses_support),
    ("signed-integrand", signed_integrand),
    ("nan-at-isolated-point", nan_at_isolated_point),
    ("domain-width-1e-12", domain_width_1e_minus_12),
    ("domain-width-1e12", domain_width_1e12),
    ("f32-weight-sum", f32_weight_sum),
];

/// The names of every case, in run order.
pub fn names() -> Vec<&'static str> {
    CASES.iter().map(|(n, _)| *n).collect()
}

/// Runs every case in order.
pub fn run_all(control: &Control) -> Vec<Case> {
    CASES.iter().map(|(_, f)| f(control)).collect()
}

/// Runs the case called `name`, or fails naming the known cases.
pub fn run_one(name: &str, control: &Control) -> Result<Case> {
    let key = name.trim();
    CASES
        .iter()
        .find(|(n, _)| *n == key)
        .map(|(_, f)| f(control))
        .ok_or_else(|| {
            CoreError::parameter(
                "case",
                format!(
                    "unknown case `{}` (known: {})",
                    crate::core::text::shorten(key),
                    names().join(", ")
                ),
            )
        })
}

// ---------------------------------------------------------------------------------------------
// What the cases share
// ---------------------------------------------------------------------------------------------

/// A number in a readable width: fixed for moderate magnitudes, scientific otherwise.
pub(super) fn num(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-3..1e6).contains(&a) {
        format!("{v:.6}")
    } else {
        format!("{v:.4e}")
    }
}

/// `name est ± se (z)` for an estimate against an exact value.
pub(super) fn show(e: &Estimate, exact: f64) -> String {
    format!(
        "{} {} ± {} (|z| {:.2})",
        e.estimator.name(),
        num(e.estimate),
        num(e.std_error),
        z_score(e.estimate, e.std_error, exact)
    )
}

/// Turns a case body's outcome into a [`Case`]; an error is a failure.
pub(super) fn finish(
    name: &'static str,
    expected: String,
    outcome: Result<(String, bool)>,
) -> Case {
    match outcome {
        Ok((observed, pass)) => Case {
            name,
            expected,
            observed,
            pass,
        },
        Err(e) => Case {
            name,
            expected,
            observed: format!("error: {e}"),
            pass: false,
        },
    }
}

/// A shipped preset, built.
pub(super) fn preset_problem(name: &str) -> Result<(Problem, u64)> {
    let presets = Presets::builtin()?;
    let p = presets.get(name)?;
    Ok((p.spec.build()?, p.m))
}

/// A problem from text on [a, b] with f = g unless `integrand` is given.
pub(super) fn spec(
    target: &str,
    integrand: Option<&str>,
    proposal: &str,
    domain: [&str; 2],
) -> ProblemSpec {
    ProblemSpec {
        target: target.into(),
        integrand: integrand.map(Into::into),
        proposal: proposal.into(),
        domain: [domain[0].into(), domain[1].into()],
        exact: None,
    }
}

pub(super) fn sample_config(
    m: u64,
    n: u64,
    seed: u64,
    method: Method,
    bins: usize,
) -> SampleConfig {
    SampleConfig {
        m,
        n,
        seed,
        method,
        bins,
    }
}

/// The smallest selected point and the number of null samples in `draws` direct SIR draws
/// with each method.
pub(super) fn direct_draws(sir: &Sir, draws: u64, seed: u64) -> Result<(f64, u64)> {
    let mut min = f64::INFINITY;
    let mut nulls = 0;
    let mut scratch = Scratch::default();
    for (k, method) in [Method::Batch, Method::Streaming].into_iter().enumerate() {
        let mut rng = chunk_rng(seed, 1000 + k as u64);
        for _ in 0..draws {
            match sir.draw(method, &mut rng, &mut scratch)?.y {
                Some(y) => min = min.min(y),
                None => nulls += 1,
            }
        }
    }
    Ok((min, nulls))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::estimators::Estimator;
    use crate::core::warning::{Warning, Zero};

    fn fake(estimate: f64, std_error: f64, warnings: Vec<Warning>) -> Estimate {
        Estimate {
            estimator: Estimator::Ris,
            estimate,
            std_error,
            variance: std_error * std_error,
            n: 1,
            m: 1,
            seconds: 0.0,
            null_samples: 0,
            warnings,
        }
    }

    #[test]
    fn names_are_unique_and_runnable() {
        let n = names();
        assert_eq!(n.len(), 13);
        for (i, a) in n.iter().enumerate() {
            assert!(!n[..i].contains(a), "{a} twice");
        }
        assert!(matches!(
            run_one("nope", &Control::new()),
            Err(CoreError::Parameter { .. })
        ));
        let c = run_one("nan-at-isolated-point", &Control::new()).unwrap();
        assert_eq!(c.name, "nan-at-isolated-point");
    }

    #[test]
    fn within_se_rejects_non_finite() {
        assert!(within_se(1.0, 0.1, 1.2, 5.0));
        assert!(!within_se(1.0, 0.1, 1.6, 5.0));
        assert!(!within_se(f64::NAN, 0.1, 1.0, 5.0));
        assert!(!within_se(1.0, f64::NAN, 1.0, 5.0));
        assert!(!within_se(1.0, f64::INFINITY, 1.0, 5.0));
        assert!(!within_se(f64::INFINITY, 1.0, 1.0, 5.0));
        assert!(!within_se(1.0, 0.0, 1.0, 5.0));
    }

    fn gap(zero: Zero, ranges: Vec<(f64, f64)>) -> Warning {
        Warning::SupportGap {
            zero,
            ranges,
            decimals: 4,
        }
    }

    #[test]
    fn gaps_are_matched_by_value() {
        let w = vec![gap(Zero::Proposal, vec![(0.6, 1.0), (2.0, 3.0)])];
        assert!(reports_gap(&w, Zero::Proposal, (0.6, 1.0), 1e-3));
        assert!(reports_gap(&w, Zero::Proposal, (2.0, 3.0), 1e-3));
        assert!(!reports_gap(&w, Zero::Proposal, (0.5, 1.0), 1e-3));
        assert!(!reports_gap(&w, Zero::Target, (0.6, 1.0), 1e-3));
        assert!(!reports_gap(
            &[Warning::NoStandardError],
            Zero::Proposal,
            (0.6, 1.0),
            1e-3
        ));
    }

    /// Teeth of `pdf-zero-candidate`: the real observation passes, a NaN estimate, an
    /// infinite one, a far one or a NaN weight fails.
    #[test]
    fn pdf_zero_verdict_has_teeth() {
        let exact = 4.0 * 2f64.sin() - 2.0 * 2f64.cos() - 2.0;
        let real = pdf_zero_candidate(&Control::new());
        assert!(real.pass, "{}", real.observed);
        let good = fake(exact + 0.001, 0.002, vec![]);
        assert!(pdf_zero_verdict((0.0, 0.0), &good, exact));
        assert!(!pdf_zero_verdict(
            (0.0, 0.0),
            &fake(f64::NAN, 0.002, vec![]),
            exact
        ));
        assert!(!pdf_zero_verdict(
            (0.0, 0.0),
            &fake(f64::NAN, f64::NAN, vec![]),
            exact
        ));
        assert!(!pdf_zero_verdict(
            (0.0, 0.0),
            &fake(f64::INFINITY, 0.002, vec![]),
            exact
        ));
        assert!(!pdf_zero_verdict(
            (0.0, 0.0),
            &fake(exact + 0.1, 0.002, vec![]),
            exact
        ));
        assert!(!pdf_zero_verdict((f64::NAN, 0.0), &good, exact));
        assert!(!pdf_zero_verdict((0.0, f64::NAN), &good, exact));
    }

    /// Teeth of `f32-weight-sum`: the same data summed in f32 fails the f64 check.
    #[test]
    fn f64_sum_verdict_has_teeth() {
        let sums = fig1_weight_sums(1_000_000, SEED).unwrap();
        assert!(f64_sum_verdict(sums.f64_error()), "{sums:?}");
        assert!(sums.f32_error() > 1e-7, "{sums:?}");
        assert!(!f64_sum_verdict(sums.f32_error()), "{sums:?}");
        assert!(!f64_sum_verdict(f64::NAN));
    }

    /// Teeth of `m-equals-1`: one ulp of difference fails.
    #[test]
    fn bitwise_verdict_has_teeth() {
        let a = fake(2.5, 0.01, vec![]);
        let mut b = a.clone();
        assert!(bitwise_equal_verdict(&a, &b));
        b.estimate = f64::from_bits(a.estimate.to_bits() + 1);
        assert!(!bitwise_equal_verdict(&a, &b));
    }

    /// Teeth of `proposal-misses-support`: a hidden bias or an unbiased-looking estimate
    /// fails.
    #[test]
    fn bias_verdict_has_teeth() {
        let w = gap(Zero::Proposal, vec![(0.6, 1.0)]);
        let missed = (0.6, 1.0);
        assert!(bias_reported_verdict(
            &fake(1.2, 0.005, vec![w.clone()]),
            1.5,
            missed
        ));
        // Bias not reported.
        assert!(!bias_reported_verdict(
            &fake(1.2, 0.005, vec![]),
            1.5,
            missed
        ));
        // Wrong range reported.
        let other = gap(Zero::Proposal, vec![(0.7, 1.0)]);
        assert!(!bias_reported_verdict(
            &fake(1.2, 0.005, vec![other]),
            1.5,
            missed
        ));
        // Not measurably biased.
        assert!(!bias_reported_verdict(
            &fake(1.49, 0.005, vec![w]),
            1.5,
            missed
        ));
    }

    /// Teeth of `n-equals-1`: a silent NaN or a missing warning fails.
    #[test]
    fn single_output_verdict_has_teeth() {
        let w = Warning::NoStandardError;
        assert!(single_output_verdict(&fake(2.0, 0.0, vec![w.clone()])));
        assert!(!single_output_verdict(&fake(2.0, 0.0, vec![])));
        assert!(!single_output_verdict(&fake(2.0, f64::NAN, vec![])));
        assert!(!single_output_verdict(&fake(f64::NAN, 0.0, vec![w])));
    }

    #[test]
    fn binomial_z_is_centred() {
        assert_eq!(binomial_z(50, 100, 0.5), 0.0);
        assert!((binomial_z(60, 100, 0.5) - 2.0).abs() < 1e-12);
    }
}
