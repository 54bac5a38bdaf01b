//! Cases about the estimators: M = 1 is IS bit for bit, N = 1, a proposal that misses the
//! support, a signed integrand, singular expressions, and domains 10⁻¹² and 10¹² wide.

use crate::core::error::CoreError;
use crate::core::estimators::{Estimate, Estimator, estimate};
use crate::core::parallel::Control;
use crate::core::problem::ProblemSpec;
use crate::core::proposal::Proposal;
use crate::core::warning::{Warning, Zero, messages};

use super::stats::*;
use super::{Case, SEED, Z_MAX, finish, num, preset_problem, show, spec};

// ---------------------------------------------------------------------------------------------
// 3. m-equals-1
// ---------------------------------------------------------------------------------------------

/// The verdict of `m-equals-1`: the same estimate and variance to the bit.
pub fn bitwise_equal_verdict(is: &Estimate, ris: &Estimate) -> bool {
    is.estimate.to_bits() == ris.estimate.to_bits()
        && is.variance.to_bits() == ris.variance.to_bits()
        && ris.null_samples == 0
}

/// RIS with one candidate is importance sampling, bit for bit, for the same seed.
pub fn m_equals_1(control: &Control) -> Case {
    let n = 10_000;
    let expected = "x2sinx, N = 10^4, same seed: RIS with M = 1 gives the IS estimate and \
                    variance bit for bit, with no null samples"
        .to_string();
    let body = || {
        let (problem, _) = preset_problem("x2sinx")?;
        let ip = problem.integral_problem();
        let is = estimate(&ip, Estimator::Is, 1, n, SEED, control)?;
        let ris = estimate(&ip, Estimator::Ris, 1, n, SEED, control)?;
        let pass = bitwise_equal_verdict(&is, &ris);
        Ok((
            format!(
                "IS {:e} (bits {:016x}), RIS {:e} (bits {:016x}); variances {:e} / {:e}; RIS nulls {}",
                is.estimate,
                is.estimate.to_bits(),
                ris.estimate,
                ris.estimate.to_bits(),
                is.variance,
                ris.variance,
                ris.null_samples
            ),
            pass,
        ))
    };
    finish("m-equals-1", expected, body())
}

// ---------------------------------------------------------------------------------------------
// 5. n-equals-1
// ---------------------------------------------------------------------------------------------

/// The verdict for one estimate with N = 1: a finite estimate, and the missing standard
/// error said in a warning (or at least not a silent, unexplained number).
pub fn single_output_verdict(e: &Estimate) -> bool {
    let warned = e.warnings.contains(&Warning::NoStandardError);
    e.estimate.is_finite() && warned && !e.std_error.is_nan()
}

/// Every estimator with a single output.
pub fn n_equals_1(control: &Control) -> Case {
    let m = 8;
    let expected = "x2sinx, N = 1, M = 8, every estimator: a finite estimate, and a warning that \
                    the standard error cannot be estimated (not a silent NaN)"
        .to_string();
    let body = || {
        let (problem, _) = preset_problem("x2sinx")?;
        let ip = problem.integral_problem();
        let mut obs = Vec::new();
        let mut pass = true;
        let mut warning = String::new();
        for e in Estimator::ALL {
            let r = estimate(&ip, e, m, 1, SEED, control)?;
            pass &= single_output_verdict(&r);
            obs.push(format!(
                "{} {} (s.e. {}, {} warning(s))",
                e.name(),
                num(r.estimate),
                r.std_error,
                r.warnings.len()
            ));
            if let Some(w) = r.warnings.iter().find(|w| **w == Warning::NoStandardError) {
                warning = w.to_string();
            }
        }
        obs.push(format!("warning: \"{warning}\""));
        Ok((obs.join("; "), pass))
    };
    finish("n-equals-1", expected, body())
}

// ---------------------------------------------------------------------------------------------
// 8. proposal-misses-support
// ---------------------------------------------------------------------------------------------

/// The verdict of `proposal-misses-support` for one estimate: biased by more than 10 s.e.
/// *and* a warning names the missed range `gap` (to 1e-3).
pub fn bias_reported_verdict(e: &Estimate, exact: f64, gap: (f64, f64)) -> bool {
    let biased = e.estimate.is_finite()
        && e.std_error.is_finite()
        && (e.estimate - exact).abs() > 10.0 * e.std_error;
    let reported = reports_gap(&e.warnings, Zero::Proposal, gap, 1e-3);
    biased && reported
}

/// The missing-support preset: the bias cannot be avoided, but it must be reported.
pub fn proposal_misses_support(control: &Control) -> Case {
    let n = 10_000;
    let gap = (0.6, 1.0);
    let expected =
        "missing-support (p uniform on [0, 0.6], g = f on [0, 1], exact 1.5), N = 10^4: \
                    IS and RIS differ from exact by > 10 s.e. AND warn naming [0.6, 1] \
                    (pass = the bias is reported, not hidden)"
            .to_string();
    let body = || {
        let (problem, m) = preset_problem("missing-support")?;
        let exact = problem.exact.unwrap_or(1.5);
        let ip = problem.integral_problem();
        let mut obs = Vec::new();
        let mut pass = true;
        let mut warning = String::new();
        for e in [Estimator::Is, Estimator::Ris, Estimator::StreamingRis] {
            let r = estimate(&ip, e, m, n, SEED, control)?;
            pass &= bias_reported_verdict(&r, exact, gap);
            obs.push(show(&r, exact));
            if let Some(w) = r.warnings.first() {
                warning = w.to_string();
            }
        }
        obs.push(format!("warning: \"{warning}\""));
        Ok((obs.join("; "), pass))
    };
    finish("proposal-misses-support", expected, body())
}

// ---------------------------------------------------------------------------------------------
// 9. signed-integrand
// ---------------------------------------------------------------------------------------------

/// f = x − 1 on [0, 2] with g = |f|, which is zero exactly where f is.
pub fn signed_integrand(control: &Control) -> Case {
    let (m, n) = (8, 10_000);
    let expected = "f = x−1 on [0, 2], g = |x−1| (g = 0 only where f = 0), uniform, M = 8, \
                    N = 10^4: every estimator within 5 s.e. of 0, and no support warning"
        .to_string();
    let body = || {
        let problem = spec("abs(x-1)", Some("x-1"), "uniform", ["0", "2"]).build()?;
        let ip = problem.integral_problem();
        let mut obs = Vec::new();
        let mut pass = true;
        for e in Estimator::ALL {
            let r = estimate(&ip, e, m, n, SEED, control)?;
            pass &= within_se(r.estimate, r.std_error, 0.0, Z_MAX) && r.warnings.is_empty();
            let mut s = show(&r, 0.0);
            if !r.warnings.is_empty() {
                s.push_str(&format!(" warnings {:?}", messages(&r.warnings)));
            }
            obs.push(s);
        }
        Ok((obs.join("; "), pass))
    };
    finish("signed-integrand", expected, body())
}

// ---------------------------------------------------------------------------------------------
// 10. nan-at-isolated-point
// ---------------------------------------------------------------------------------------------

/// Whether building `spec` failed with a non-finite error at exactly `x` about `what`;
/// returns the verdict and the message.
fn rejected_at(spec: &ProblemSpec, x_want: f64, what_want: &str) -> (bool, String) {
    match spec.build() {
        Ok(_) => (
            false,
            "built without error (an estimate could be run)".into(),
        ),
        Err(e) => {
            let ok = matches!(&e, CoreError::NonFinite { what, x, .. }
                if *x == x_want && what.contains(what_want))
                && e.to_string().contains(&format!("x = {x_want}"));
            (ok, format!("error \"{e}\""))
        }
    }
}

/// Expressions that are NaN or ∞ at a single point of the domain.
pub fn nan_at_isolated_point(_control: &Control) -> Case {
    let expected = "g = sin(x)/x on [0, 1]: building fails with a NonFinite error naming x = 0; \
                    f = 1/(x−0.5) on [0, 1]: fails naming x = 0.5; no estimate is produced"
        .to_string();
    let body = || {
        let (a, ea) = rejected_at(
            &spec("sin(x)/x", None, "uniform", ["0", "1"]),
            0.0,
            "target g",
        );
        let (b, eb) = rejected_at(
            &spec("1", Some("1/(x-0.5)"), "uniform", ["0", "1"]),
            0.5,
            "integrand f",
        );
        Ok((format!("sin(x)/x: {ea}; 1/(x-0.5): {eb}"), a && b))
    };
    finish("nan-at-isolated-point", expected, body())
}

// ---------------------------------------------------------------------------------------------
// 11. domain-width-1e-12
// ---------------------------------------------------------------------------------------------

/// A domain 10⁻¹² wide at x = 1, where the width is only ~4500 ulps of 1.
pub fn domain_width_1e_minus_12(control: &Control) -> Case {
    let (m, n) = (8, 10_000);
    let (a, b) = (1.0f64, 1.0f64 + 1e-12);
    let w = b - a;
    let exact = w * (1.0 + 0.5 * w);
    let nominal = 1e-12 * (1.0 + 5e-13);
    let expected = format!(
        "[1, 1+1e-12], f = g = x, uniform, M = 8, N = 10^4: every estimator within relative 1e-9 \
         of ∫x = w(1 + w/2) = {exact:.10e} with w = b − a = {w:.10e}, the f64 width (1+1e-12 \
         rounds to 4504 ulps; the nominal 1e-12·(1+5e-13) is {:.1e} away in relative terms)",
        relative_error(nominal, exact)
    );
    let body = || {
        let problem = spec("x", None, "uniform", ["1", "1+1e-12"]).build()?;
        let (da, db) = (problem.domain.a(), problem.domain.b());
        let ip = problem.integral_problem();
        let mut obs = vec![format!("domain [{da}, {db}], width {:.10e}", db - da)];
        let mut pass = da == a && db == b;
        for e in Estimator::ALL {
            let r = estimate(&ip, e, m, n, SEED, control)?;
            let rel = relative_error(r.estimate, exact);
            pass &= r.estimate.is_finite() && rel < 1e-9;
            obs.push(format!(
                "{} {:.12e} (rel {rel:.1e}, s.e. {:.1e})",
                e.name(),
                r.estimate,
                r.std_error
            ));
        }
        Ok((obs.join("; "), pass))
    };
    finish("domain-width-1e-12", expected, body())
}

// ---------------------------------------------------------------------------------------------
// 12. domain-width-1e12
// ---------------------------------------------------------------------------------------------

/// A domain 10¹² wide with a decaying integrand.
pub fn domain_width_1e12(control: &Control) -> Case {
    let (m, n) = (8, 10_000);
    let exact = -1e11 * (-10f64).exp_m1();
    let expected = format!(
        "[0, 1e12], f = g = exp(−x/1e11), M = 8, N = 10^4: every estimator with a uniform \
         proposal, and IS and RIS with gauss:0,2e11, within 5 s.e. of 1e11·(1 − e^−10) = \
         {exact:.6e}"
    );
    let body = || {
        let problem = spec("exp(-x/1e11)", None, "uniform", ["0", "1e12"]).build()?;
        let ip = problem.integral_problem();
        let mut gauss = ip.clone();
        gauss.proposal = Proposal::parse("gauss:0,2e11", problem.domain)?;
        let mut obs = Vec::new();
        let mut pass = true;
        let runs = Estimator::ALL
            .map(|e| (&ip, e, "uniform"))
            .into_iter()
            .chain([
                (&gauss, Estimator::Is, "gauss"),
                (&gauss, Estimator::Ris, "gauss"),
            ]);
        for (p, e, label) in runs {
            let r = estimate(p, e, m, n, SEED, control)?;
            pass &= within_se(r.estimate, r.std_error, exact, Z_MAX);
            obs.push(format!(
                "{} [{label}] {:.6e} ± {:.2e} (|z| {:.2})",
                e.name(),
                r.estimate,
                r.std_error,
                z_score(r.estimate, r.std_error, exact)
            ));
        }
        Ok((obs.join("; "), pass))
    };
    finish("domain-width-1e12", expected, body())
}
