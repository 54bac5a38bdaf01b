//! A battery of extreme cases: zero pdfs, all-zero weights, M = 1 and M = 10⁶, N = 1,
//! weights near the ends of f64's range, signed integrands, singular expressions, tiny and
//! huge domains, and the drift of a single-precision weight sum.
//!
//! Each case runs the real code with a fixed seed, states what a correct implementation
//! must do, reports what happened with numbers, and decides pass or fail on those numbers.
//! A case never panics: an error where none is expected is a failure with the error shown.

use rand::RngExt;
use serde::Serialize;

use super::density::ExactDensity;
use super::domain::Domain;
use super::error::{CoreError, Result};
use super::estimators::{Estimate, Estimator, IntegralProblem, estimate};
use super::function::Func;
use super::parallel::{Control, chunk_rng};
use super::preset::Presets;
use super::problem::{Problem, ProblemSpec};
use super::proposal::Proposal;
use super::sample::{SampleConfig, sample};
use super::sampling::Reservoir;
use super::sir::{Method, Scratch, Sir};
use super::warning::{Warning, Zero, messages};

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
                format!("unknown case `{key}` (known: {})", names().join(", ")),
            )
        })
}

// ---------------------------------------------------------------------------------------------
// Shared predicates and formatting
// ---------------------------------------------------------------------------------------------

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

/// A number in a readable width: fixed for moderate magnitudes, scientific otherwise.
fn num(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-3..1e6).contains(&a) {
        format!("{v:.6}")
    } else {
        format!("{v:.4e}")
    }
}

/// `name est ± se (z)` for an estimate against an exact value.
fn show(e: &Estimate, exact: f64) -> String {
    format!(
        "{} {} ± {} (|z| {:.2})",
        e.estimator.name(),
        num(e.estimate),
        num(e.std_error),
        z_score(e.estimate, e.std_error, exact)
    )
}

/// Turns a case body's outcome into a [`Case`]; an error is a failure.
fn finish(name: &'static str, expected: String, outcome: Result<(String, bool)>) -> Case {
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
fn preset_problem(name: &str) -> Result<(Problem, u64)> {
    let presets = Presets::builtin()?;
    let p = presets.get(name)?;
    Ok((p.spec.build()?, p.m))
}

/// A problem from text on [a, b] with f = g unless `integrand` is given.
fn spec(target: &str, integrand: Option<&str>, proposal: &str, domain: [&str; 2]) -> ProblemSpec {
    ProblemSpec {
        target: target.into(),
        integrand: integrand.map(Into::into),
        proposal: proposal.into(),
        domain: [domain[0].into(), domain[1].into()],
        exact: None,
    }
}

fn sample_config(m: u64, n: u64, seed: u64, method: Method, bins: usize) -> SampleConfig {
    SampleConfig {
        m,
        n,
        seed,
        method,
        bins,
    }
}

fn method_name(m: Method) -> &'static str {
    match m {
        Method::Batch => "batch",
        Method::Streaming => "streaming",
    }
}

/// The smallest selected point and the number of null samples in `draws` direct SIR draws
/// with each method.
fn direct_draws(sir: &Sir, draws: u64, seed: u64) -> Result<(f64, u64)> {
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

// ---------------------------------------------------------------------------------------------
// 1. pdf-zero-candidate
// ---------------------------------------------------------------------------------------------

/// The verdict of `pdf-zero-candidate`: weight(0) is exactly (0, 0) and the RIS estimate is
/// finite and within 5 s.e. of `exact`.
pub fn pdf_zero_verdict(weight_at_zero: (f64, f64), ris: &Estimate, exact: f64) -> bool {
    weight_at_zero == (0.0, 0.0) && within_se(ris.estimate, ris.std_error, exact, Z_MAX)
}

/// x2sinx (p = x/2, so p(0) = 0 and g(0) = 0): a candidate at 0 must get weight 0, not 0/0.
pub fn pdf_zero_candidate(control: &Control) -> Case {
    let exact = 4.0 * 2f64.sin() - 2.0 * 2f64.cos() - 2.0;
    let n = 10_000;
    let expected = format!(
        "x2sinx (p = x/2, p(0) = 0): Sir::weight(0) = (0, 0), not NaN; RIS with the preset's M, \
         N = 10^4, finite and within 5 s.e. of 4 sin 2 − 2 cos 2 − 2 = {exact:.7}"
    );
    let body = || {
        let (problem, m) = preset_problem("x2sinx")?;
        let sir = Sir::new(&problem.target, &problem.proposal, m)?;
        let w0 = sir.weight(0.0)?;
        let ris = estimate(
            &problem.integral_problem(),
            Estimator::Ris,
            m,
            n,
            SEED,
            control,
        )?;
        let pass = pdf_zero_verdict(w0, &ris, exact);
        Ok((
            format!(
                "p(0) = {}, weight(0) = (w {}, g {}); M = {m}: {}",
                problem.proposal.pdf(0.0),
                w0.0,
                w0.1,
                show(&ris, exact)
            ),
            pass,
        ))
    };
    finish("pdf-zero-candidate", expected, body())
}

// ---------------------------------------------------------------------------------------------
// 2. all-weights-zero
// ---------------------------------------------------------------------------------------------

/// f = g = max(x − 0.9, 0), uniform, M = 2: 81 % of draws have only zero weights.
pub fn all_weights_zero(control: &Control) -> Case {
    let (m, n) = (2, 100_000);
    let p_null = 0.81;
    let exact = 0.005;
    let expected = format!(
        "f = g = max(x−0.9, 0) on [0, 1], uniform, M = 2, N = 10^5: null fraction 0.9² = 0.81 \
         (binomial |z| < {Z_MAX}); RIS within 5 s.e. of {exact} (nulls contribute 0, unbiased); \
         sample() and direct draws never give an output ≤ 0.9"
    );
    let body = || {
        let problem = spec("max(x-0.9,0)", None, "uniform", ["0", "1"]).build()?;
        let ip = problem.integral_problem();
        let mut obs = Vec::new();
        let mut pass = true;
        for e in [Estimator::Ris, Estimator::StreamingRis] {
            let r = estimate(&ip, e, m, n, SEED, control)?;
            let z = binomial_z(r.null_samples, n, p_null);
            let ok = within_se(r.estimate, r.std_error, exact, Z_MAX) && z.abs() < Z_MAX;
            pass &= ok;
            obs.push(format!(
                "{}, nulls {:.4} (z {z:+.2})",
                show(&r, exact),
                r.null_samples as f64 / n as f64
            ));
        }
        for (k, method) in [Method::Batch, Method::Streaming].into_iter().enumerate() {
            let cfg = sample_config(m, n, SEED + 1 + k as u64, method, 10);
            let s = sample(&problem, &cfg, control, |_| {})?;
            let below: u64 = s.hist.counts()[..9].iter().sum();
            let z = binomial_z(s.null_samples, n, p_null);
            pass &= below == 0 && z.abs() < Z_MAX && s.hist.total() + s.null_samples == n;
            obs.push(format!(
                "sample() {}: {below} outputs below 0.9, nulls {:.4} (z {z:+.2})",
                method_name(method),
                s.null_samples as f64 / n as f64
            ));
        }
        let sir = Sir::new(&problem.target, &problem.proposal, m)?;
        let (min, nulls) = direct_draws(&sir, 20_000, SEED)?;
        pass &= min > 0.9;
        obs.push(format!(
            "direct draws: smallest output {min:.6} ({nulls} of 40000 null)"
        ));
        Ok((obs.join("; "), pass))
    };
    finish("all-weights-zero", expected, body())
}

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
// 4. m-1e6
// ---------------------------------------------------------------------------------------------

/// Streaming RIS with a million candidates per output and four outputs.
pub fn m_1e6(control: &Control) -> Case {
    let (m, n) = (1_000_000, 4);
    let exact = 1.0 + 3.0 * std::f64::consts::PI / 16.0;
    let expected = format!(
        "egsr2005-fig1, streaming RIS, M = 10^6, N = 4: finite and within 5 s.e. (or relative \
         1e-2) of 1 + 3π/16 = {exact:.7}"
    );
    let body = || {
        let (problem, _) = preset_problem("egsr2005-fig1")?;
        let r = estimate(
            &problem.integral_problem(),
            Estimator::StreamingRis,
            m,
            n,
            SEED,
            control,
        )?;
        let rel = relative_error(r.estimate, exact);
        let pass = r.estimate.is_finite()
            && (within_se(r.estimate, r.std_error, exact, Z_MAX) || rel < 1e-2);
        Ok((
            format!(
                "{}, relative error {rel:.2e}, {} candidates in {:.3} s",
                show(&r, exact),
                m * n,
                r.seconds
            ),
            pass,
        ))
    };
    finish("m-1e6", expected, body())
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
// 6. huge-tiny-weights
// ---------------------------------------------------------------------------------------------

/// Weights of 1e300 next to 1e-300, and weights whose sum overflows f64.
pub fn huge_tiny_weights(control: &Control) -> Case {
    let (m, n, draws) = (64, 10_000, 2_000);
    let exact = 0.5 * 1e300 + 0.5 * 1e-300;
    let big_value = f64::MAX / 4.0;
    let big_exact = 0.5 * big_value;
    let expected = format!(
        "g = f = 1e300 on [0, 0.5), 1e-300 on [0.5, 1], uniform, M = 64: every SIR output < 0.5; \
         RIS ≈ 5e299 (relative 1e-2), finite. With f64::MAX/4 on [0, 0.5): Σw overflows \
         (Reservoir::weight_sum = ∞) but selection still lands < 0.5, mean_weight is finite and \
         RIS ≈ f64::MAX/8 = {big_exact:.4e} (relative 1e-2)"
    );
    let body = || {
        let d = Domain::new(0.0, 1.0)?;
        let p = Proposal::parse("uniform", d)?;
        let mut obs = Vec::new();
        let mut pass = true;
        let cases = [
            (
                Func::from_fn("1e300 on [0,0.5), 1e-300 on [0.5,1]", |x| {
                    if x < 0.5 { 1e300 } else { 1e-300 }
                }),
                exact,
                "1e300",
            ),
            (
                Func::from_fn("f64::MAX/4 on [0,0.5), 1e-300 on [0.5,1]", move |x| {
                    if x < 0.5 { big_value } else { 1e-300 }
                }),
                big_exact,
                "MAX/4",
            ),
        ];
        for (i, (g, exact, label)) in cases.into_iter().enumerate() {
            let sir = Sir::new(&g, &p, m)?;
            let mut scratch = Scratch::default();
            let (mut upper, mut bad_mean) = (0u64, 0u64);
            for (k, method) in [Method::Batch, Method::Streaming].into_iter().enumerate() {
                let mut rng = chunk_rng(SEED, 10 * i as u64 + k as u64);
                for _ in 0..draws {
                    let dr = sir.draw(method, &mut rng, &mut scratch)?;
                    if !dr.y.is_some_and(|y| y < 0.5) {
                        upper += 1;
                    }
                    if !(dr.mean_weight.is_finite() && dr.mean_weight > 0.0) {
                        bad_mean += 1;
                    }
                }
            }
            pass &= upper == 0 && bad_mean == 0;
            let mut line = format!(
                "{label}: {upper} of {} draws not < 0.5, {bad_mean} bad mean weights",
                2 * draws
            );
            let ip = IntegralProblem::new(g.clone(), g.clone(), p.clone());
            for e in [Estimator::Ris, Estimator::StreamingRis] {
                let r = estimate(&ip, e, m, n, SEED, control)?;
                let rel = relative_error(r.estimate, exact);
                pass &= r.estimate.is_finite() && rel < 1e-2;
                line.push_str(&format!(
                    "; {} {:.4e} (rel {rel:.1e}, s.e. {:.2e})",
                    e.name(),
                    r.estimate,
                    r.std_error
                ));
            }
            obs.push(line);
        }
        // A reservoir fed the overflowing weights directly.
        let big = Func::from_fn(
            "MAX/4 step",
            move |x| {
                if x < 0.5 { big_value } else { 1e-300 }
            },
        );
        let sir = Sir::new(&big, &p, m)?;
        let mut rng = chunk_rng(SEED, 99);
        let (reservoirs, mut overflowed, mut wrong) = (200, 0, 0);
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for _ in 0..reservoirs {
            let mut r = Reservoir::new();
            for _ in 0..m {
                let x = p.inverse_cdf(rng.random::<f64>());
                let (w, _) = sir.weight(x)?;
                r.add(x, w, rng.random::<f64>());
            }
            if r.weight_sum().is_infinite() {
                overflowed += 1;
            }
            let mw = r.mean_weight();
            lo = lo.min(mw);
            hi = hi.max(mw);
            if !(r.sample().is_some_and(|&y| y < 0.5) && mw.is_finite() && mw > 0.0) {
                wrong += 1;
            }
        }
        pass &= wrong == 0 && overflowed == reservoirs;
        obs.push(format!(
            "Reservoir: weight_sum = ∞ in {overflowed} of {reservoirs}, {wrong} wrong selections, \
             mean_weight in [{lo:.3e}, {hi:.3e}]"
        ));
        Ok((obs.join("; "), pass))
    };
    finish("huge-tiny-weights", expected, body())
}

// ---------------------------------------------------------------------------------------------
// 7. target-zero-on-half
// ---------------------------------------------------------------------------------------------

/// g = max(x − 0.5, 0): half the candidates have weight zero.
pub fn target_zero_on_half(control: &Control) -> Case {
    let (m, n) = (4, 100_000);
    let p_null = 0.5f64.powi(4);
    let expected = format!(
        "g = max(x−0.5, 0) on [0, 1], uniform, M = 4, N = 10^5: no output below 0.5; \
         ExactDensity::mass = 1 − 2^-4 = {} (±1e-9); null fraction 1/16 (binomial |z| < {Z_MAX})",
        1.0 - p_null
    );
    let body = || {
        let problem = spec("max(x-0.5,0)", None, "uniform", ["0", "1"]).build()?;
        let mut obs = Vec::new();
        let mut pass = true;
        for (k, method) in [Method::Batch, Method::Streaming].into_iter().enumerate() {
            let cfg = sample_config(m, n, SEED + k as u64, method, 2);
            let s = sample(&problem, &cfg, control, |_| {})?;
            let below = s.hist.counts()[0];
            let z = binomial_z(s.null_samples, n, p_null);
            pass &= below == 0 && z.abs() < Z_MAX && s.hist.total() + s.null_samples == n;
            obs.push(format!(
                "sample() {}: {below} below 0.5, nulls {:.5} (z {z:+.2})",
                method_name(method),
                s.null_samples as f64 / n as f64
            ));
        }
        let sir = Sir::new(&problem.target, &problem.proposal, m)?;
        let (min, _) = direct_draws(&sir, 20_000, SEED + 7)?;
        pass &= min > 0.5;
        let exact = ExactDensity::new(&problem.target, &problem.proposal, m)?;
        let mass = exact.mass();
        pass &= (mass - (1.0 - p_null)).abs() < 1e-9;
        obs.push(format!(
            "direct draws: smallest output {min:.6}; ExactDensity mass {mass:.12} (error {:.1e})",
            mass - (1.0 - p_null)
        ));
        Ok((obs.join("; "), pass))
    };
    finish("target-zero-on-half", expected, body())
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

// ---------------------------------------------------------------------------------------------
// 13. f32-weight-sum
// ---------------------------------------------------------------------------------------------

/// Sums of the same weights in three ways.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightSums {
    /// Sequential sum in f32, as a GPU reservoir would keep it.
    pub f32_sum: f32,
    /// Sequential sum in f64.
    pub f64_sum: f64,
    /// Neumaier-compensated sum in f64 (the reference).
    pub reference: f64,
    /// Number of weights.
    pub count: u64,
}

impl WeightSums {
    /// Relative error of the f32 sum against the reference.
    pub fn f32_error(&self) -> f64 {
        relative_error(self.f32_sum as f64, self.reference)
    }

    /// Relative error of the f64 sum against the reference.
    pub fn f64_error(&self) -> f64 {
        relative_error(self.f64_sum, self.reference)
    }
}

/// The weights g/p of `count` uniform candidates of egsr2005-fig1 from the stream of
/// chunk 0 under `seed`, summed in f32, f64 and compensated f64.
pub fn fig1_weight_sums(count: u64, seed: u64) -> Result<WeightSums> {
    let (problem, _) = preset_problem("egsr2005-fig1")?;
    let sir = Sir::new(&problem.target, &problem.proposal, 1)?;
    let mut rng = chunk_rng(seed, 0);
    let (mut s32, mut s64) = (0f32, 0f64);
    let (mut s, mut c) = (0f64, 0f64);
    for _ in 0..count {
        let x = problem.proposal.inverse_cdf(rng.random::<f64>());
        let (w, _) = sir.weight(x)?;
        s32 += w as f32;
        s64 += w;
        let t = s + w;
        c += if s.abs() >= w.abs() {
            (s - t) + w
        } else {
            (w - t) + s
        };
        s = t;
    }
    Ok(WeightSums {
        f32_sum: s32,
        f64_sum: s64,
        reference: s + c,
        count,
    })
}

/// The verdict of `f32-weight-sum`: the f64 sum's relative error is below 1e-12.
pub fn f64_sum_verdict(relative_error: f64) -> bool {
    relative_error < 1e-12
}

/// How far a single-precision weight sum drifts over 10⁶ candidates.
pub fn f32_weight_sum(_control: &Control) -> Case {
    let count = 1_000_000;
    let expected = "10^6 weights g/p of egsr2005-fig1 (uniform candidates, fixed stream), summed \
                    sequentially in f32 and in f64, against a Neumaier-compensated f64 sum: f64's \
                    relative error < 1e-12 (f32's drift is reported)"
        .to_string();
    let body = || {
        let sums = fig1_weight_sums(count, SEED)?;
        let pass = f64_sum_verdict(sums.f64_error());
        let mean = sums.reference / count as f64;
        Ok((
            format!(
                "reference Σw = {:.10} (mean {mean:.6}, ∫g = {:.6}); f64 {:.10} (rel {:.1e}); \
                 f32 {:.3} (rel {:.2e})",
                sums.reference,
                1.0 + 3.0 * std::f64::consts::PI / 16.0,
                sums.f64_sum,
                sums.f64_error(),
                sums.f32_sum,
                sums.f32_error()
            ),
            pass,
        ))
    };
    finish("f32-weight-sum", expected, body())
}

#[cfg(test)]
mod tests {
    use super::*;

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
