//! Statistical tests of the integral estimators: unbiasedness and honest error bars.
//!
//! For three integrands with known integrals, every estimator (uniform MC, importance
//! sampling, batch RIS and streaming RIS with M = 32) is run with K = 1200 fixed seeds of
//! N = 1000 outputs each, and three checks are made on the K results:
//!
//! (a) **each** estimate lies within `Z_EACH` = 8 of its own reported standard errors of the
//!     exact value;
//! (b) the **pooled** mean of the K estimates lies within `Z_POOLED` = 6 pooled standard
//!     errors √(Σ se²)/K of the exact value;
//! (c) the **spread** of the K estimates matches the reported errors: the sample variance S²
//!     of the estimates against the mean reported se² with a two-sided χ²(K − 1) test at
//!     α = 4·10⁻⁸, and the ratio S² / mean(se²) within [0.75, 1.25].
//!
//! # False-failure budget (a correct implementation, seeds drawn at random)
//!
//! The whole file is budgeted at < 10⁻⁶ (union bound):
//!
//! * (a) makes 4 · 3 · 1200 = 14 400 checks. Under normality P(|z| > 8) = 1.2·10⁻¹⁵ each,
//!   1.8·10⁻¹¹ in all. The estimates are *studentised* means of N = 1000 skewed
//!   contributions, whose far tail is heavier than normal by a Cramér-type factor of about
//!   exp(|γ| z³ / (3√N)) (Jing, Shao & Wang 2003). The measured skewness γ of the
//!   contributions is at most 0.71 in absolute value for x2sinx and egsr2005-fig1 and 2.2 for
//!   the signed integrand (its IS contributions; 1.7 for its RIS). At z = 8, N = 1000 the
//!   worst factor is exp(2.2 · 512 / 94.9) ≈ 1.4·10⁵, i.e. ≈ 9·10⁻¹¹ per estimate, ≈ 10⁻⁷
//!   over that method's 1200 estimates; the signed integrand's two RIS forms (γ ≈ 1.7) add
//!   ≈ 1.2·10⁻⁸ and all the others < 10⁻¹⁰, ≈ 1.2·10⁻⁷ for (a) in all. Hence z = 8
//!   rather than the ≈ 6.3 a normal approximation would suggest.
//!   The "within 4 s.e." per estimate would fail with probability
//!   1 − (1 − 6.3·10⁻⁵)^14 400 ≈ 60 % per run at this many estimates (≈ 2 % already at
//!   ~300 estimates), so it cannot be used per estimate.
//! * (b) makes 12 checks on means of K·N = 1.2·10⁶ contributions (skew factor ≈ 1.15 at
//!   z = 6): 12 · 2Q(6) · 1.15 ≈ 2.7·10⁻⁸. 4σ on the pooled mean would cost
//!   12 · 6.3·10⁻⁵ ≈ 7.6·10⁻⁴, far over budget, so the pooled mean gets 6σ.
//! * (c) makes 12 χ² tests at α = 4·10⁻⁸ (two-sided): 4.8·10⁻⁷. The estimates are nearly
//!   normal (skewness ≤ 2.2/√1000 = 0.07, excess kurtosis ≤ 4.4/1000), and the mean of the
//!   1200 reported se² has a relative error of only ≈ 0.2 %, against the 4 % standard
//!   deviation of S²/σ², so the χ²(K − 1) law holds to well within these tolerances.
//!   The ratio window [0.75, 1.25] is what fixes K: for S²/σ² ~ χ²(K−1)/(K−1),
//!   P(outside [0.75, 1.25]) is 0.6 % at K = 250, ≈ 10⁻⁷ at K = 1000 and < 10⁻⁸ at
//!   K = 1200 (asserted exactly in `ratio_window_is_safe_at_k`). At K = 1200 the χ² test is
//!   in fact slightly stricter than the window, so the window adds no further risk.
//!   N = 1000 (rather than 2000) keeps the 14 400 runs within the time budget.
//! * The RIS-versus-IS variance test and the teeth tests are deterministic with margins of
//!   dozens of standard deviations (see each).
//!
//! * The signed integrand runs K = `K_SIGNED` = 1600 seeds (see Power): (a) gains
//!   4 · 400 estimates (≈ 4·10⁻⁸ more, its IS dominating), (c)'s window is safer still.
//! * The 1 % arms of (b) (below): 24 must-reject checks, each with a margin asserted
//!   ≥ `Z_POOLED` + 5.61 pooled s.e., so each fails by chance with probability ≤ 10⁻⁸
//!   (≤ 2.4·10⁻⁷ in all; in fact ≈ 6·10⁻⁹, only the signed integrand's margins, 12.0–12.9,
//!   being near the bound); the M = 100 off-by-one arm likewise.
//!
//! Total ≈ 6.4·10⁻⁷ + 2.5·10⁻⁷ < 10⁻⁶ (≈ 6.5·10⁻⁷ with the arms' actual margins).
//!
//! # Power: a bias of 1 % of the integral
//!
//! Check (b) detects a bias b with probability ≥ 0.99 when |b| ≥ (`Z_POOLED` + 2.33) pooled
//! s.e. ([`bias_99`]); `check_case` prints that reach as a fraction of |I| and asserts, for IS
//! and both RIS forms, that 1 % of |I| is at least `Z_POOLED` + 5.61 = 11.6 pooled s.e., i.e.
//! detected with probability ≥ 1 − 10⁻⁸. Measured 99 % reaches (fraction of |I|):
//!
//! | integrand | uniform | IS | RIS | streaming RIS |
//! |---|---|---|---|---|
//! | x2sinx | 0.73 % | 0.33 % | 0.22 % | 0.22 % |
//! | egsr2005-fig1 | 0.36 % | 0.36 % | 0.064 % | 0.064 % |
//! | two-peaks-mixture | 1.17 % | 0.11 % | 0.019 % | 0.019 % |
//! | signed (K = 1600) | 0.82 % | 0.69 % | 0.65 % | 0.65 % |
//!
//! Uniform sampling is the baseline, not a claim of the library: on the mixture its reach is
//! 1.17 %, and 1 % would need K·N ≈ 1.6·10⁶ there (≈ 60 s more of this, its slowest case).
//!
//! Shown, inside each test: the same K runs from an estimator 1 % wrong (every estimate and
//! s.e. × 1.01, and × 0.99: a normalisation off by 1 %, [`scaled`]) must be rejected by (b);
//! the pooled z of those arms is quoted in each test's doc comment. `checks_reject_wrong_ris`
//! adds a realistic 1 % bug: batch RIS normalised by 1/(M + 1) at M = 100 (exactly 1 % low).
//!
//! # Teeth
//!
//! The same check functions are shown to reject wrong estimators: RIS implemented here on
//! the library's own random streams (verified to reproduce the library's estimates), then
//! broken (no 1/M, an off-by-one 1/(M + 1), g taken from the wrong candidate), and library
//! results transformed to report wrong standard errors.

use std::f64::consts::{FRAC_PI_2, PI};

use rand::RngExt;
use rayon::prelude::*;
use ris_lab::core::estimators::{Estimate, Estimator, IntegralProblem, estimate};
use ris_lab::core::parallel::{CHUNK, Control};
use ris_lab::core::sampling::rng::chunk_rng;
use ris_lab::core::{Domain, Func, Presets, Proposal};
use statrs::distribution::{ChiSquared, ContinuousCDF};

// ---------------------------------------------------------------------------------------------
// Parameters
// ---------------------------------------------------------------------------------------------

/// Seeds per (estimator, integrand).
const K: u64 = 1200;
/// Seeds for the signed integrand: its integral (0.20) is smaller than ∫|f| (0.27), so
/// a bias of 1 % of it needs K·N = 1.6·10⁶ contributions to stand ≥ 11.6 pooled s.e. out
/// (at K = 1200 it is 10.4 for IS and 11.2 for RIS).
const K_SIGNED: u64 = 1600;
/// Outputs per estimate.
const N: u64 = 1000;
/// Candidates per output for RIS.
const M: u64 = 32;
/// Seeds for the teeth tests (the wrong estimators are wrong by dozens of σ).
const K_TEETH: u64 = 300;

// One estimate is one chunk, i.e. one random stream (see `ris_here`).
const _: () = assert!(N <= CHUNK);

/// (a) Bound on |estimate − exact| / reported se for every single estimate.
const Z_EACH: f64 = 8.0;
/// (b) Bound on |pooled mean − exact| / pooled se.
const Z_POOLED: f64 = 6.0;
/// (c) Two-sided significance of the χ²(K − 1) test of the spread.
const ALPHA_SPREAD: f64 = 4e-8;
/// (c) Allowed range of S² / mean(se²).
const RATIO_RANGE: (f64, f64) = (0.75, 1.25);

// ---------------------------------------------------------------------------------------------
// Integrands
// ---------------------------------------------------------------------------------------------

struct Case {
    name: &'static str,
    problem: IntegralProblem,
    exact: f64,
}

fn preset_case(name: &'static str) -> Case {
    let problem = Presets::builtin()
        .unwrap()
        .get(name)
        .unwrap()
        .spec
        .build()
        .unwrap();
    Case {
        name,
        exact: problem.exact.expect("the preset has an exact value"),
        problem: problem.integral_problem(),
    }
}

/// x² sin x on [0, 2], p = linear, g = x sin x: 4 sin 2 − 2 cos 2 − 2.
fn x2sinx() -> Case {
    let c = preset_case("x2sinx");
    assert_eq!(c.exact, 4.0 * 2f64.sin() - 2.0 * 2f64.cos() - 2.0);
    c
}

/// f = g = cos x + sin⁴ 6x on [0, π/2], uniform p: 1 + 3π/16.
fn fig1() -> Case {
    let c = preset_case("egsr2005-fig1");
    assert!((c.exact - (1.0 + 3.0 * PI / 16.0)).abs() < 1e-15);
    c
}

/// f = x e^(−x) − 0.2 on [0, 3] (negative near both ends), g = |f| + 0.05, p = N(1, 1)
/// truncated to [0, 3]. ∫_0^3 x e^(−x) dx = 1 − 4e^(−3), so ∫f = 0.4 − 4e^(−3).
///
/// f and g are Rust closures rather than parsed expressions only for speed (the interpreter
/// would triple this file's run time); the expression path is covered by the CLI tests.
fn signed() -> Case {
    let f = |x: f64| x * (-x).exp() - 0.2;
    let domain = Domain::new(0.0, 3.0).unwrap();
    Case {
        name: "signed x·exp(-x) - 0.2",
        problem: IntegralProblem::new(
            Func::from_fn("x*exp(-x)-0.2", f),
            Func::from_fn("abs(x*exp(-x)-0.2)+0.05", move |x| f(x).abs() + 0.05),
            Proposal::parse("gauss:1,1", domain).unwrap(),
        ),
        exact: 0.4 - 4.0 * (-3f64).exp(),
    }
}

/// Composite Simpson rule with `panels` (even) panels.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, panels: usize) -> f64 {
    assert!(panels.is_multiple_of(2));
    let h = (b - a) / panels as f64;
    let inner: f64 = (1..panels)
        .map(|i| f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
        .sum();
    (f(a) + f(b) + inner) * h / 3.0
}

#[test]
fn exact_values_are_right() {
    for c in [x2sinx(), fig1(), signed()] {
        let (a, b) = (c.problem.domain.a(), c.problem.domain.b());
        let q = simpson(|x| c.problem.f.eval(x), a, b, 20_000);
        assert!(
            (q - c.exact).abs() < 1e-12,
            "{}: {q} vs {}",
            c.name,
            c.exact
        );
    }
    assert!((x2sinx().exact - 2.469_483_4).abs() < 1e-7);
    assert!((fig1().problem.domain.b() - FRAC_PI_2).abs() < 1e-15);
    // The signed integrand does change sign.
    let s = signed();
    assert!(s.problem.f.eval(0.1) < 0.0 && s.problem.f.eval(1.0) > 0.0);
    assert!(s.problem.f.eval(2.9) < 0.0);
}

// ---------------------------------------------------------------------------------------------
// The checks
// ---------------------------------------------------------------------------------------------

/// What the checks need from one run.
#[derive(Debug, Clone, Copy)]
struct Run {
    estimate: f64,
    std_error: f64,
}

impl From<&Estimate> for Run {
    fn from(e: &Estimate) -> Run {
        Run {
            estimate: e.estimate,
            std_error: e.std_error,
        }
    }
}

/// (a) The largest |estimate − exact| / se over the runs.
fn max_abs_z(runs: &[Run], exact: f64) -> f64 {
    runs.iter()
        .map(|r| {
            let z = (r.estimate - exact).abs() / r.std_error;
            if z.is_nan() { f64::INFINITY } else { z }
        })
        .fold(0.0, f64::max)
}

/// (b) (mean of the estimates − exact) / (√(Σ se²) / K).
fn pooled_z(runs: &[Run], exact: f64) -> f64 {
    let k = runs.len() as f64;
    let mean = runs.iter().map(|r| r.estimate).sum::<f64>() / k;
    let se = runs.iter().map(|r| r.std_error.powi(2)).sum::<f64>().sqrt() / k;
    (mean - exact) / se
}

/// (c) The spread of the estimates against the reported errors.
#[derive(Debug, Clone, Copy)]
struct Spread {
    /// Sample variance of the estimates over the mean reported se².
    ratio: f64,
    /// Two-sided p-value of (K − 1)·ratio under χ²(K − 1).
    p_value: f64,
}

fn spread(runs: &[Run]) -> Spread {
    let k = runs.len() as f64;
    let mean = runs.iter().map(|r| r.estimate).sum::<f64>() / k;
    let s2 = runs
        .iter()
        .map(|r| (r.estimate - mean).powi(2))
        .sum::<f64>()
        / (k - 1.0);
    let se2 = runs.iter().map(|r| r.std_error.powi(2)).sum::<f64>() / k;
    let ratio = s2 / se2;
    let chi2 = ChiSquared::new(k - 1.0).unwrap();
    let stat = (k - 1.0) * ratio;
    let p_value = if stat.is_finite() {
        (2.0 * chi2.cdf(stat).min(chi2.sf(stat))).min(1.0)
    } else {
        0.0
    };
    Spread { ratio, p_value }
}

/// All three checks on one set of runs.
#[derive(Debug, Clone, Copy)]
struct Verdict {
    max_z: f64,
    pooled_z: f64,
    spread: Spread,
}

impl Verdict {
    fn of(runs: &[Run], exact: f64) -> Verdict {
        Verdict {
            max_z: max_abs_z(runs, exact),
            pooled_z: pooled_z(runs, exact),
            spread: spread(runs),
        }
    }

    /// (a) every estimate within `Z_EACH` se.
    fn each_ok(&self) -> bool {
        self.max_z <= Z_EACH
    }

    /// (b) the pooled mean within `Z_POOLED` pooled se.
    fn pooled_ok(&self) -> bool {
        self.pooled_z.abs() <= Z_POOLED
    }

    /// (c) the χ² test of the spread does not reject.
    fn chi2_ok(&self) -> bool {
        self.spread.p_value >= ALPHA_SPREAD
    }

    /// (c) the spread matches within 25 %.
    fn ratio_ok(&self) -> bool {
        (RATIO_RANGE.0..=RATIO_RANGE.1).contains(&self.spread.ratio)
    }

    fn all_ok(&self) -> bool {
        self.each_ok() && self.pooled_ok() && self.chi2_ok() && self.ratio_ok()
    }
}

// ---------------------------------------------------------------------------------------------
// Runs
// ---------------------------------------------------------------------------------------------

/// `run(seed)` for seeds 1..=k, in parallel, in seed order.
fn over_seeds(k: u64, run: impl Fn(u64) -> Run + Sync + Send) -> Vec<Run> {
    (1..=k).into_par_iter().map(run).collect()
}

fn library_run(problem: &IntegralProblem, e: Estimator, m: u64, n: u64, seed: u64) -> Estimate {
    let r = estimate(problem, e, m, n, seed, &Control::new()).unwrap();
    assert!(r.warnings.is_empty(), "{e}: {:?}", r.warnings);
    assert_eq!(r.null_samples, 0, "{e}");
    assert_eq!(r.n, n);
    r
}

fn library_runs(problem: &IntegralProblem, e: Estimator, k: u64) -> Vec<Run> {
    over_seeds(k, |seed| (&library_run(problem, e, M, N, seed)).into())
}

/// (b)'s reach: the bias the pooled check detects with probability ≥ 0.99,
/// (`Z_POOLED` + 2.326) pooled standard errors.
fn bias_99(runs: &[Run]) -> f64 {
    let k = runs.len() as f64;
    (Z_POOLED + 2.326_347_874) * runs.iter().map(|r| r.std_error.powi(2)).sum::<f64>().sqrt() / k
}

/// The same runs from an estimator 1 % wrong: every estimate and its s.e. times 1 + `rel`
/// (a normalisation constant off by 1 %, the bias 1 % of the integral).
fn scaled(runs: &[Run], rel: f64) -> Vec<Run> {
    runs.iter()
        .map(|r| Run {
            estimate: r.estimate * (1.0 + rel),
            std_error: r.std_error * (1.0 + rel),
        })
        .collect()
}

/// Runs every estimator on `case` and asserts all checks; for IS and both RIS forms also
/// that the pooled check (b) detects a bias of 1 % of the integral with probability
/// ≥ 1 − 10⁻⁸ (so that the arm below cannot fail by chance either: the 1 % must be
/// ≥ `Z_POOLED` + 5.61 pooled s.e.), and that the estimator 1 % high and 1 % low
/// ([`scaled`]) is rejected by it (the arm).
fn check_case(case: &Case, k: u64) {
    let mut report = Vec::new();
    let mut failed = false;
    for e in Estimator::ALL {
        let runs = library_runs(&case.problem, e, k);
        let v = Verdict::of(&runs, case.exact);
        let reach = bias_99(&runs) / case.exact.abs();
        let (high, low) = (
            Verdict::of(&scaled(&runs, 0.01), case.exact),
            Verdict::of(&scaled(&runs, -0.01), case.exact),
        );
        let pooled_se = bias_99(&runs) / (Z_POOLED + 2.326_347_874);
        let margin = 0.01 * case.exact.abs() / pooled_se;
        report.push(format!(
            "{:<14} 99 % reach {:.3} % of |I|; 1 % = {margin:.1} pooled se; 1 % high: pooled z \
             {:+.2}, 1 % low: {:+.2}",
            e.name(),
            100.0 * reach,
            high.pooled_z,
            low.pooled_z
        ));
        if e != Estimator::Uniform {
            failed |= margin < Z_POOLED + 5.612 || high.pooled_ok() || low.pooled_ok();
        }
        report.push(format!(
            "{:<14} max|z| {:.2}  pooled z {:+.2}  S²/se² {:.3} (p = {:.2e})  [{}{}{}{}]",
            e.name(),
            v.max_z,
            v.pooled_z,
            v.spread.ratio,
            v.spread.p_value,
            if v.each_ok() { "" } else { " each" },
            if v.pooled_ok() { "" } else { " pooled" },
            if v.chi2_ok() { "" } else { " chi2" },
            if v.ratio_ok() { "" } else { " ratio" },
        ));
        failed |= !v.all_ok();
    }
    let report = report.join("\n");
    println!("{}:\n{report}", case.name);
    assert!(!failed, "{}: checks failed:\n{report}", case.name);
}

/// x2sinx: 1 % arms (pooled z, high / low): IS +25.1 / −25.8, RIS +37.1 / −37.7, streaming
/// RIS +37.3 / −37.4, against ±6 (the correct estimators: −0.09, +0.10, +0.32).
#[test]
fn x2sinx_unbiased_with_honest_errors() {
    check_case(&x2sinx(), K);
}

/// egsr2005-fig1: 1 % arms (pooled z, high / low): IS +23.2 / −22.9, RIS +128 / −133,
/// streaming RIS +129 / −132, against ±6 (the correct estimators: +0.35, −1.01, −0.06).
#[test]
fn egsr2005_fig1_unbiased_with_honest_errors() {
    check_case(&fig1(), K);
}

/// g = sin¹⁶(2πx) + 0.01 on [0, 1] from `mix:` two Gaussians and a uniform: 12870/65536 + 0.01.
/// 1 % arms (pooled z, high / low): IS +76.3 / −75.1, RIS +423 / −433, streaming RIS +424 /
/// −432, against ±6 (the correct estimators: +1.36, −0.69, +0.16).
#[test]
fn mixture_proposal_unbiased_with_honest_errors() {
    let c = preset_case("two-peaks-mixture");
    assert!((c.exact - (12870.0 / 65536.0 + 0.01)).abs() < 1e-15);
    check_case(&c, K);
}

/// The signed integrand, K = 1600: 1 % arms (pooled z, high / low): IS +12.8 / −11.3, RIS
/// +9.8 / −16.0, streaming RIS +12.4 / −13.4, against ±6 (the correct estimators: +0.88,
/// −2.94, −0.35).
#[test]
fn signed_integrand_unbiased_with_honest_errors() {
    check_case(&signed(), K_SIGNED);
}

/// The ratio window of check (c) is safe at K: P(χ²(K−1)/(K−1) ∉ [0.75, 1.25]) < 10⁻⁸,
/// and at K = 1200 the two-sided χ² test at `ALPHA_SPREAD` is the stricter of the two.
#[test]
fn ratio_window_is_safe_at_k() {
    let dof = (K - 1) as f64;
    let chi2 = ChiSquared::new(dof).unwrap();
    let outside = chi2.cdf(RATIO_RANGE.0 * dof) + chi2.sf(RATIO_RANGE.1 * dof);
    assert!(outside < 1e-8, "P(outside) = {outside:e}");
    let lo = chi2.inverse_cdf(ALPHA_SPREAD / 2.0) / dof;
    let hi = chi2.inverse_cdf(1.0 - ALPHA_SPREAD / 2.0) / dof;
    assert!(
        RATIO_RANGE.0 < lo && hi < RATIO_RANGE.1,
        "χ² accepts [{lo}, {hi}]"
    );
    // With the seeds the issue suggested (K ≈ 250) the window alone would fail ~0.6 % of runs.
    let small = ChiSquared::new(249.0).unwrap();
    let p250 = small.cdf(0.75 * 249.0) + small.sf(1.25 * 249.0);
    assert!(p250 > 1e-3, "{p250}");
    let k1000 = ChiSquared::new(999.0).unwrap();
    let p1000 = k1000.cdf(0.75 * 999.0) + k1000.sf(1.25 * 999.0);
    println!(
        "P(ratio outside the window): K = 250 {p250:.2e}, 1000 {p1000:.2e}, {K} {outside:.2e}"
    );
    println!("χ² acceptance region of the ratio at K = {K}: [{lo:.4}, {hi:.4}]");
}

// ---------------------------------------------------------------------------------------------
// RIS against IS
// ---------------------------------------------------------------------------------------------

/// Outputs of the large runs comparing RIS and IS variances.
const N_BIG: u64 = 64 * CHUNK;

/// Largest allowed RIS(M = 100) / IS variance-per-sample ratio on x2sinx.
///
/// The exact values (from RIS's exact variance A + B/M, computed by quadrature below) are
/// V_IS ≈ 1.14 and V_RIS(100) ≈ 0.51, a ratio of ≈ 0.45. Both contributions are bounded with
/// excess kurtosis < 0 (measured −0.74 and −0.37), so each sample variance at N = 2¹⁸ has a
/// relative standard deviation below √(2/N) = 0.28 %; the ratio's is below 0.4 %. A bound
/// of 0.5 is then ≥ 25 σ above the truth (p ≪ 10⁻⁶), while an RIS no better than IS
/// (ratio 1) fails it by ≥ 100 σ.
const MAX_VARIANCE_RATIO: f64 = 0.5;

fn ris_beats_is(is: &Estimate, ris: &Estimate) -> bool {
    ris.variance < MAX_VARIANCE_RATIO * is.variance
}

/// Exact variance per sample of batch RIS with M candidates: the second moment of
/// f(Y)/g(Y)·(1/M)Σw is exactly ∫g·∫f²/g + (∫f²/p − ∫g·∫f²/g)/M, so
/// V(M) = A + B/M with A = ∫g·∫f²/g − I², B = ∫f²/p − ∫g·∫f²/g; V(1) is the IS variance.
fn exact_ris_variance(c: &Case, m: f64) -> f64 {
    let p = &c.problem;
    let (a, b) = (p.domain.a(), p.domain.b());
    let q = |h: &dyn Fn(f64) -> f64| simpson(h, a, b, 20_000);
    let safe = |v: f64| if v.is_finite() { v } else { 0.0 };
    let int_g = q(&|x| p.g.eval(x));
    let int_f2_g = q(&|x| safe(p.f.eval(x).powi(2) / p.g.eval(x)));
    let int_f2_p = q(&|x| safe(p.f.eval(x).powi(2) / p.proposal.pdf(x)));
    let big_a = int_g * int_f2_g - c.exact * c.exact;
    let big_b = int_f2_p - int_g * int_f2_g;
    big_a + big_b / m
}

#[test]
fn ris_m100_has_lower_variance_than_is_on_x2sinx() {
    let c = x2sinx();
    let p = &c.problem;
    let is = library_run(p, Estimator::Is, 1, N_BIG, 11);
    let ris = library_run(p, Estimator::Ris, 100, N_BIG, 12);
    let (v_is, v_ris) = (exact_ris_variance(&c, 1.0), exact_ris_variance(&c, 100.0));
    println!(
        "IS variance {} (exact {v_is}), RIS(100) {} (exact {v_ris}), ratio {}",
        is.variance,
        ris.variance,
        ris.variance / is.variance
    );
    assert!(v_ris / v_is < 0.46, "exact ratio {}", v_ris / v_is);
    // Each measured variance within 8 relative standard deviations (√(2/N) each) of exact.
    let tol = 8.0 * (2.0 / N_BIG as f64).sqrt();
    assert!(
        (is.variance / v_is - 1.0).abs() < tol,
        "{} vs {v_is}",
        is.variance
    );
    assert!(
        (ris.variance / v_ris - 1.0).abs() < tol,
        "{} vs {v_ris}",
        ris.variance
    );
    assert!(ris_beats_is(&is, &ris));
    // Teeth: RIS with M = 1 is IS (same variance in distribution) and must fail.
    let ris1 = library_run(p, Estimator::Ris, 1, N_BIG, 12);
    assert!(
        !ris_beats_is(&is, &ris1),
        "{} vs {}",
        ris1.variance,
        is.variance
    );
}

// ---------------------------------------------------------------------------------------------
// Teeth: the checks reject wrong estimators
// ---------------------------------------------------------------------------------------------

/// Ways to get batch RIS right or wrong.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Ris {
    /// f(Y)/g(Y) · (1/M)Σw.
    Correct,
    /// f(Y)/g(Y) · Σw: forgets the 1/M.
    NoOneOverM,
    /// f(Y)/g(Y) · Σw/(M + 1): an off-by-one normalisation (3 % low at M = 32).
    OffByOne,
    /// f(Y)/g(Y') · (1/M)Σw with Y' the candidate after the selected one.
    WrongCandidateG,
}

/// The library's selection (`sampling::Total`), written out: the weights summed in 8
/// interleaved lanes (lane l: the weights j ≡ l mod 8, in order), the lanes in order; the
/// target u·Σw found among the lanes, then among the weights of its lane. Returns the
/// chosen index and Σw.
fn lane_pick(ws: &[f64], u: f64) -> (usize, f64) {
    let mut lanes = [0.0f64; 8];
    for (j, w) in ws.iter().enumerate() {
        lanes[j % 8] += w;
    }
    let sum = lanes.iter().fold(0.0, |a, b| a + b);
    let target = u * sum;
    let (mut acc, mut lane) = (0.0, 0);
    for (l, s) in lanes.iter().enumerate() {
        if *s > 0.0 {
            lane = l;
            if target < acc + s {
                break;
            }
            acc += s;
        }
    }
    let mut k = lane;
    for j in (lane..ws.len()).step_by(8) {
        if ws[j] > 0.0 {
            acc += ws[j];
            k = j;
            if target < acc {
                break;
            }
        }
    }
    (k, sum)
}

/// Batch RIS of N outputs implemented here on the library's random stream (one chunk, so
/// `chunk_rng(seed, 0)`), consuming random numbers exactly as `Sir::draw_batch` does.
fn ris_here(p: &IntegralProblem, m: usize, seed: u64, variant: Ris) -> Run {
    let mut rng = chunk_rng(seed, 0);
    let (mut xs, mut gs, mut ws) = (Vec::new(), Vec::new(), Vec::new());
    let contributions: Vec<f64> = (0..N)
        .map(|_| {
            xs.clear();
            gs.clear();
            ws.clear();
            for _ in 0..m {
                let x = p.proposal.inverse_cdf(rng.random::<f64>());
                let g = p.g.eval(x);
                xs.push(x);
                gs.push(g);
                ws.push(g / p.proposal.pdf(x));
            }
            let u = rng.random::<f64>();
            let (k, sum) = lane_pick(&ws, u);
            let y = xs[k];
            let w_y = gs[k] / p.proposal.pdf(y);
            let mean_w = sum / m as f64;
            let fy = p.f.eval(y);
            match variant {
                // The library's evaluation order, f(Y)/p(Y) · ((1/M)Σw / w(Y)).
                Ris::Correct => (fy / p.proposal.pdf(y)) * (mean_w / w_y),
                Ris::NoOneOverM => fy / gs[k] * sum,
                Ris::OffByOne => fy / gs[k] * (sum / (m + 1) as f64),
                Ris::WrongCandidateG => fy / gs[(k + 1) % m] * mean_w,
            }
        })
        .collect();
    let n = N as f64;
    let mean = contributions.iter().sum::<f64>() / n;
    let var = contributions
        .iter()
        .map(|c| (c - mean).powi(2))
        .sum::<f64>()
        / (n - 1.0);
    Run {
        estimate: mean,
        std_error: (var / n).sqrt(),
    }
}

#[test]
fn checks_reject_wrong_ris() {
    let c = x2sinx();
    let p = &c.problem;
    let m = M as usize;
    let verdict = |variant| {
        let runs = over_seeds(K_TEETH, |seed| ris_here(p, m, seed, variant));
        let v = Verdict::of(&runs, c.exact);
        println!("{variant:?}: {v:?}");
        (runs, v)
    };

    // Control: the implementation here reproduces the library's batch RIS seed by seed, so
    // the wrong variants below differ from it only by their bug.
    let (right, _) = verdict(Ris::Correct);
    let lib = library_runs(p, Estimator::Ris, K_TEETH);
    for (seed, (a, b)) in right.iter().zip(&lib).enumerate() {
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * y.abs();
        assert!(
            close(a.estimate, b.estimate) && close(a.std_error, b.std_error),
            "seed {}: here {a:?}, library {b:?}",
            seed + 1
        );
    }

    // Forgetting 1/M multiplies every estimate by 32: each and pooled reject by a mile
    // (z ≈ 100 per estimate). The spread is scale-free and does not see it.
    let (_, v) = verdict(Ris::NoOneOverM);
    assert!(!v.each_ok() && v.max_z > 4.0 * Z_EACH, "{v:?}");
    assert!(
        !v.pooled_ok() && v.pooled_z.abs() > 10.0 * Z_POOLED,
        "{v:?}"
    );

    // 1/(M + 1) is 3 % low: ≈ 3 se per estimate, invisible to (a), but ≈ 57 pooled se.
    let (_, v) = verdict(Ris::OffByOne);
    assert!(v.each_ok(), "{v:?}");
    assert!(!v.pooled_ok() && v.pooled_z < -5.0 * Z_POOLED, "{v:?}");

    // The realistic 1 % bug: 1/(M + 1) at M = 100 is exactly 1 % low. (b) rejects it, with
    // a margin (1 % of I in pooled s.e.) asserted ≥ Z_POOLED + 5.61, so that it cannot pass
    // by chance (measured: pooled z −16.1, margin 19.1).
    let off = over_seeds(K_TEETH, |seed| ris_here(p, 100, seed, Ris::OffByOne));
    let v = Verdict::of(&off, c.exact);
    let margin = 0.01 * c.exact / (bias_99(&off) / (Z_POOLED + 2.326_347_874));
    println!("1/(M + 1) at M = 100: {v:?}, 1 % = {margin:.1} pooled se");
    assert!(margin >= Z_POOLED + 5.612, "margin {margin}");
    assert!(!v.pooled_ok() && v.pooled_z < -Z_POOLED, "{v:?}");

    // g from the wrong candidate biases the estimate (by ≈ 12 pooled se with these seeds).
    let (_, v) = verdict(Ris::WrongCandidateG);
    assert!(!v.pooled_ok() && v.pooled_z.abs() > 1.5 * Z_POOLED, "{v:?}");
    assert!(!v.all_ok());
}

#[test]
fn checks_reject_wrong_error_bars() {
    let c = x2sinx();
    let runs = library_runs(&c.problem, Estimator::Ris, K_TEETH);
    let with_se = |scale: f64| -> Vec<Run> {
        runs.iter()
            .map(|r| Run {
                estimate: r.estimate,
                std_error: r.std_error * scale,
            })
            .collect()
    };

    // Reported se half the true one: S²/se² ≈ 4, rejected by both parts of (c).
    let v = Verdict::of(&with_se(0.5), c.exact);
    println!("se/2: {v:?}");
    assert!(!v.chi2_ok() && v.spread.p_value < 1e-30, "{v:?}");
    assert!(!v.ratio_ok() && v.spread.ratio > 3.0, "{v:?}");
    assert!(!v.all_ok());

    // Over-cautious se (1.5×): S²/se² ≈ 0.44, also rejected.
    let v = Verdict::of(&with_se(1.5), c.exact);
    println!("se·1.5: {v:?}");
    assert!(
        !v.chi2_ok() && !v.ratio_ok() && v.spread.ratio < 0.6,
        "{v:?}"
    );

    // The se of a single contribution (forgetting the 1/√N): ratio ≈ 1/N.
    let v = Verdict::of(&with_se(N as f64), c.exact);
    assert!(!v.ratio_ok() && v.spread.ratio < 0.01, "{v:?}");

    // se 20 % too small (S²/se² ≈ 1.56): rejected by both parts of (c).
    let v = Verdict::of(&with_se(0.8), c.exact);
    assert!(!v.chi2_ok() && !v.ratio_ok(), "{v:?}");

    // And the untouched results pass (deterministic for these seeds).
    let v = Verdict::of(&runs, c.exact);
    assert!(v.each_ok() && v.pooled_ok(), "{v:?}");
}
