//! Monte Carlo estimators of ∫_a^b f(x) dx: uniform sampling, importance sampling with a
//! proposal p, and resampled importance sampling (RIS) with a target g in batch and
//! streaming form.
//!
//! All estimators run in reproducible chunks ([`parallel::run_chunks`]), so an estimate
//! depends only on the seed, never on the number of threads. Importance sampling consumes
//! random numbers exactly like a batch SIR draw with one candidate, so that RIS with M = 1
//! and IS produce the same samples and the same estimate for the same seed.

mod estimator;
mod support;

use crate::core::sampling::Moments;
use std::time::Instant;

use rand::RngExt;
use serde::Serialize;

use super::error::{CoreError, Result};
use super::limits;
use super::parallel::{self, Control, Ticker};
use super::sampling::ris_estimate;
use super::sampling::rng::Uniforms;
use super::sir::{self, Draw, Draws, Method, Sir};
use super::text::shorten;
use super::warning::{AbsentReason, Warning};

pub use estimator::{Estimator, IntegralProblem};
pub use support::{SupportGaps, support_gaps, support_warnings, support_warnings_for, unsampled};

/// The result of one estimator run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Estimate {
    /// The estimator that produced this result.
    pub estimator: Estimator,
    /// The estimate of the integral (mean of the N contributions).
    pub estimate: f64,
    /// Standard error of the estimate, √(variance / N).
    pub std_error: f64,
    /// Sample variance of one contribution (0 when N = 1).
    pub variance: f64,
    /// Number of outputs N.
    pub n: u64,
    /// Candidates per output (1 for uniform and IS).
    pub m: u64,
    /// Wall-clock time of the run.
    pub seconds: f64,
    /// Outputs for which every candidate had weight 0 (contribution 0).
    pub null_samples: u64,
    /// Conditions that make the estimate unreliable or biased.
    pub warnings: Vec<Warning>,
}

/// What one chunk of outputs yields.
#[derive(Debug, Clone, Copy, Default)]
struct ChunkResult {
    moments: Moments,
    nulls: u64,
}

/// Everything a chunk needs to evaluate contributions.
struct Context<'a> {
    problem: &'a IntegralProblem,
    sir: Option<Sir<'a>>,
}

impl Context<'_> {
    /// f(x), which must be finite.
    #[inline]
    fn f(&self, x: f64) -> Result<f64> {
        let v = self.problem.f.eval(x);
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.bad_f(x, v))
        }
    }

    #[cold]
    fn bad_f(&self, x: f64, value: f64) -> CoreError {
        CoreError::NonFinite {
            what: format!("f = {}", shorten(self.problem.f.text())),
            x,
            value,
        }
    }

    #[cold]
    fn overflow(&self, x: f64, value: f64) -> CoreError {
        CoreError::NonFinite {
            what: format!(
                "the weighted contribution of f = {} (f is finite but the weight overflows)",
                shorten(self.problem.f.text())
            ),
            x,
            value,
        }
    }

    /// The contribution of a resampled output: f(Y)/g(Y) · (1/M)Σw ([`ris_estimate`]).
    #[inline]
    fn resampled(&self, draw: &Draw) -> Result<Option<f64>> {
        let Some(y) = draw.y else {
            return Ok(None);
        };
        let p = self.problem.proposal.pdf(y);
        let g = draw.g_y;
        if !(g > 0.0 && p > 0.0) {
            // A selected point always has w = g/p > 0; this only guards the division.
            return Ok(Some(0.0));
        }
        let fy = self.f(y)?;
        // The same rounding as the selection's weights, so that w(Y) is the weight it used.
        let c = ris_estimate(fy, g, p, sir::weight(g, p), draw.mean_weight);
        if c.is_finite() {
            Ok(Some(c))
        } else {
            Err(self.overflow(y, c))
        }
    }

    fn run<R: Uniforms + ?Sized>(
        &self,
        estimator: Estimator,
        rng: &mut R,
        count: u64,
        control: &Control,
    ) -> Result<ChunkResult> {
        let mut out = ChunkResult::default();
        // Within a chunk of expensive outputs, look at the control every few outputs: stop
        // when cancelled (an error) or when the deadline has passed (with what is done).
        let mut ticker = Ticker::default();
        let mut stop = |i: u64| ticker.tick(control, i);
        let proposal = &self.problem.proposal;
        match (estimator, &self.sir) {
            (Estimator::Uniform, _) => {
                let (a, b) = (self.problem.domain.a(), self.problem.domain.b());
                let width = b - a;
                for i in 0..count {
                    if stop(i)? {
                        break;
                    }
                    let x = (a + width * rng.random::<f64>()).min(b);
                    let c = width * self.f(x)?;
                    if !c.is_finite() {
                        return Err(self.overflow(x, c));
                    }
                    out.moments.add(c);
                }
            }
            (Estimator::Is, _) => {
                for i in 0..count {
                    if stop(i)? {
                        break;
                    }
                    let x = proposal.inverse_cdf(rng.random::<f64>());
                    // The selection number of a one-candidate batch SIR draw: keeps the
                    // stream aligned with RIS at M = 1.
                    let _ = rng.random::<f64>();
                    let p = proposal.pdf(x);
                    let c = if p > 0.0 {
                        let c = self.f(x)? / p;
                        if !c.is_finite() {
                            return Err(self.overflow(x, c));
                        }
                        c
                    } else {
                        0.0
                    };
                    out.moments.add(c);
                }
            }
            (Estimator::Ris | Estimator::StreamingRis, Some(sir)) => {
                let mut draws = Draws::default();
                let method = estimator.resampling().unwrap_or(Method::Batch);
                for i in 0..count {
                    if stop(i)? {
                        break;
                    }
                    let draw = match draws.next(sir, method, rng, count - i) {
                        Ok(d) => d,
                        Err(CoreError::Deadline) => break,
                        Err(e) => return Err(e),
                    };
                    match self.resampled(&draw)? {
                        Some(c) => out.moments.add(c),
                        None => {
                            out.nulls += 1;
                            out.moments.add(0.0);
                        }
                    }
                }
            }
            (Estimator::Ris | Estimator::StreamingRis, None) => {
                return Err(CoreError::parameter("M", "RIS needs a resampler"));
            }
        }
        ticker.finish(control, out.moments.count);
        Ok(out)
    }
}

/// Estimates ∫ f over the problem's domain with `n` outputs (`m` candidates each for RIS)
/// on the current rayon pool. The result depends only on the seed, not on the thread
/// count; `control` can cancel the run and reports progress. When the control's deadline
/// passes, the estimate is of the outputs done by then (its `n` says how many), and
/// [`CoreError::Deadline`] if that is none.
pub fn estimate(
    problem: &IntegralProblem,
    estimator: Estimator,
    m: u64,
    n: u64,
    seed: u64,
    control: &Control,
) -> Result<Estimate> {
    estimate_within(problem, estimator, m, n, seed, control, None)
}

/// As [`estimate`], sampling for at most `budget` (counted from when sampling starts, after
/// the support is probed): the estimate is of the outputs done by then.
pub fn estimate_within(
    problem: &IntegralProblem,
    estimator: Estimator,
    m: u64,
    n: u64,
    seed: u64,
    control: &Control,
    budget: Option<std::time::Duration>,
) -> Result<Estimate> {
    limits::N.check(n)?;
    limits::M.check(m)?;
    if problem.proposal.domain() != problem.domain {
        let (pd, d) = (problem.proposal.domain(), problem.domain);
        return Err(CoreError::parameter(
            "proposal",
            format!(
                "the proposal `{}` lives on [{}, {}] but the integral is over [{}, {}]",
                problem.proposal.spec(),
                pd.a(),
                pd.b(),
                d.a(),
                d.b()
            ),
        ));
    }
    let start = Instant::now();
    let sir = match estimator.resampling() {
        Some(_) => Some(Sir::new(&problem.g, &problem.proposal, m)?.with_control(control)),
        None => None,
    };
    let m_used = if sir.is_some() { m } else { 1 };
    let mut warnings = support_warnings_for(problem, estimator);
    let ctx = Context { problem, sir };
    let mut total = ChunkResult::default();
    let run = |total: &mut ChunkResult| {
        parallel::run_chunks(
            n,
            seed,
            control,
            total,
            |rng, _chunk, count| ctx.run(estimator, rng, count, control),
            |acc: &mut ChunkResult, r: ChunkResult| {
                acc.moments.merge(&r.moments);
                acc.nulls += r.nulls;
            },
            |_, _| {},
        )
    };
    match budget {
        Some(b) => control.within(b, || run(&mut total))?,
        None => run(&mut total)?,
    }
    // Fewer than n when the control's deadline stopped the run; none at all is no estimate.
    let n = total.moments.count;
    if n == 0 {
        return Err(CoreError::Deadline);
    }
    let variance = total.moments.variance();
    if n == 1 {
        warnings.push(Warning::NoStandardError);
    }
    // Every contribution is finite, but their mean or the sum of their squared deviations
    // may not be (contributions near 1e200): say so rather than show an empty number.
    let what = match ctx.sir {
        Some(_) => format!("{estimator} at M = {m}"),
        None => estimator.to_string(),
    };
    if !total.moments.mean.is_finite() {
        warnings.push(Warning::Absent {
            quantity: format!("the estimate of {what}"),
            reason: AbsentReason::Overflow,
        });
    }
    if !variance.is_finite() {
        warnings.push(Warning::Absent {
            quantity: format!("the variance (and with it the standard error) of {what}"),
            reason: AbsentReason::Overflow,
        });
    }
    if ctx.sir.is_some() && total.nulls == n {
        warnings.push(Warning::AllNull { outputs: n });
    }
    if estimator.uses_proposal()
        && let Some(w) = unsampled(
            &problem.f,
            &problem.proposal,
            problem.domain,
            n.saturating_mul(m_used),
        )
    {
        warnings.push(w);
    }
    Ok(Estimate {
        estimator,
        estimate: total.moments.mean,
        std_error: (variance / n as f64).sqrt(),
        variance,
        n,
        m: m_used,
        seconds: start.elapsed().as_secs_f64(),
        null_samples: total.nulls,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::warning::Zero;
    use crate::core::{Domain, Func, Proposal};

    fn classic() -> IntegralProblem {
        let d = Domain::new(0.0, 2.0).unwrap();
        IntegralProblem::new(
            Func::parse("x^2*sin(x)").unwrap(),
            Func::parse("x*sin(x)").unwrap(),
            Proposal::parse("linear", d).unwrap(),
        )
    }

    fn exact_classic() -> f64 {
        4.0 * 2f64.sin() - 2.0 * 2f64.cos() - 2.0
    }

    fn run(p: &IntegralProblem, e: Estimator, m: u64, n: u64, seed: u64) -> Estimate {
        estimate(p, e, m, n, seed, &Control::new()).unwrap()
    }

    // The statistical checks of this module (fixed seeds; the rates are for random ones):
    // each accepts |estimate − exact| < `Z` s.e., two-sided p = 2·10⁻⁹ per check under
    // normality (N ≥ 3000 means of bounded contributions; the skew correction at 6σ is
    // below 2×), 11 such checks, ≈ 2·10⁻⁸, plus the 6 must-reject 1 % arms of
    // `classic_problem_all_estimators` (each ≥ 11.6 s.e. out, asserted: ≤ 10⁻⁸ each), in all
    // < 10⁻⁷ for the file. A check detects a bias of
    // (`Z` + 2.33) s.e. with probability ≥ 0.99; each test's doc says what that is for it.
    // The 1 %-level claim for every estimator is tests/it/integration_stats.rs; here
    // `classic_problem_all_estimators` reaches it for IS and both RIS forms.

    /// |z| bound of the checks.
    const Z: f64 = 6.0;

    /// Whether `r` is within `Z` of its s.e. of `exact`.
    fn within(r: &Estimate, exact: f64) -> bool {
        (r.estimate - exact).abs() < Z * r.std_error
    }

    #[test]
    fn names_round_trip() {
        for e in Estimator::ALL {
            assert_eq!(e.name().parse::<Estimator>().unwrap(), e);
            assert_eq!(
                serde_json::to_string(&e).unwrap(),
                format!("\"{}\"", e.name())
            );
        }
        assert!(matches!(
            "nope".parse::<Estimator>(),
            Err(CoreError::Parameter { .. })
        ));
    }

    /// Every estimator on x2sinx, N = 3·10⁵, M = 8: within 6 s.e. of 4 sin 2 − 2 cos 2 − 2.
    /// Reach (bias detected with probability ≥ 0.99, 8.33 s.e.): IS 0.66 % of the integral,
    /// batch and streaming RIS 0.47 %, uniform sampling 1.5 % (its contributions vary most;
    /// see integration_stats.rs for 0.73 %). Shown: for IS and both RIS forms the estimate
    /// and s.e. × 1.01 and × 0.99 (an estimator 1 % off) are rejected, with 1 % of the
    /// integral asserted ≥ 11.6 s.e. so that they cannot pass by chance (measured: 1 % is
    /// 12.7 s.e. for IS, 17.7 for both RIS forms; z of the arms ±12.2 … ±19.6).
    #[test]
    fn classic_problem_all_estimators() {
        const N: u64 = 300_000;
        let p = classic();
        let exact = exact_classic();
        assert!((exact - 2.469_483_4).abs() < 1e-6);
        assert!(
            support_warnings(&p).is_empty(),
            "{:?}",
            support_warnings(&p)
        );
        for e in Estimator::ALL {
            let r = run(&p, e, 8, N, 42);
            println!(
                "{e}: z = {:+.2}, 1 % = {:.1} s.e.",
                (r.estimate - exact) / r.std_error,
                0.01 * exact / r.std_error
            );
            assert!(within(&r, exact), "{e}: {} ± {}", r.estimate, r.std_error);
            if e != Estimator::Uniform {
                assert!(0.01 * exact >= (Z + 5.61) * r.std_error, "{e}: {r:?}");
                for f in [1.01, 0.99] {
                    let wrong = Estimate {
                        estimate: r.estimate * f,
                        std_error: r.std_error * f,
                        ..r.clone()
                    };
                    println!(
                        "{e} × {f}: z = {:+.2}",
                        (wrong.estimate - exact) / wrong.std_error
                    );
                    assert!(!within(&wrong, exact), "{e} × {f} passes");
                }
            }
            assert!(r.std_error > 0.0);
            assert_eq!(r.n, N);
            assert_eq!(r.m, if e.resampling().is_some() { 8 } else { 1 });
            assert!(r.warnings.is_empty(), "{e}: {:?}", r.warnings);
        }
    }

    /// RIS with M = 1 is IS bit for bit; streaming RIS with M = 1 (other random numbers)
    /// agrees with IS within 6 s.e. of the difference, N = 3·10⁴ each: reach 8.33 s.e. of
    /// the difference, 2.9 % of the integral.
    #[test]
    fn ris_with_one_candidate_is_importance_sampling() {
        let p = classic();
        let is = run(&p, Estimator::Is, 1, 30_000, 7);
        let ris = run(&p, Estimator::Ris, 1, 30_000, 7);
        assert_eq!(is.estimate.to_bits(), ris.estimate.to_bits());
        assert_eq!(is.variance.to_bits(), ris.variance.to_bits());
        assert_eq!(ris.null_samples, 0);
        // Streaming with M = 1 uses other random numbers: agreement in distribution only.
        let st = run(&p, Estimator::StreamingRis, 1, 30_000, 7);
        let se = (is.std_error.powi(2) + st.std_error.powi(2)).sqrt();
        assert!((st.estimate - is.estimate).abs() < Z * se);
    }

    /// RIS at M = 32 has a lower variance than IS (exactly 0.46 of it; the sample variances
    /// at N = 3·10⁴ have relative s.d. below 1 %), and its estimate is within 6 s.e. (reach
    /// 8.33 s.e. = 1.4 % of the integral).
    #[test]
    fn ris_reduces_variance() {
        let p = classic();
        let is = run(&p, Estimator::Is, 1, 30_000, 3);
        let ris = run(&p, Estimator::Ris, 32, 30_000, 3);
        assert!(
            ris.variance < is.variance,
            "{} vs {}",
            ris.variance,
            is.variance
        );
        assert!(within(&ris, exact_classic()));
    }

    #[test]
    fn reproducible_across_thread_counts() {
        let p = classic();
        let n = 3 * parallel::CHUNK + 5;
        let on = |threads: usize, e: Estimator| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| run(&p, e, 4, n, 11))
        };
        for e in Estimator::ALL {
            let (a, b) = (on(1, e), on(2, e));
            assert_eq!(a.estimate.to_bits(), b.estimate.to_bits(), "{e}");
            assert_eq!(a.variance.to_bits(), b.variance.to_bits(), "{e}");
            assert_eq!(a.null_samples, b.null_samples);
        }
    }

    /// A proposal on [0, 1] of [0, 2] is warned about, and IS then estimates ∫_0^1 f (within
    /// 6 s.e. at N = 3000: reach 8.33 s.e. = 16 % of ∫_0^1 f, ample for a warning test whose
    /// wrong answer, ∫_0^2 f, is 11 times as large).
    #[test]
    fn partial_proposal_warns() {
        let d = Domain::new(0.0, 2.0).unwrap();
        let p = IntegralProblem::new(
            Func::parse("x^2*sin(x)").unwrap(),
            Func::parse("x*sin(x)").unwrap(),
            Proposal::parse("uniform:0,1", d).unwrap(),
        );
        let w = support_warnings(&p);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].to_string().contains("[1.0000, 2.0000]"), "{w:?}");
        let is = run(&p, Estimator::Is, 1, 3000, 1);
        assert_eq!(is.warnings, w);
        let ris = run(&p, Estimator::Ris, 4, 2000, 1);
        assert_eq!(ris.warnings, w);
        assert!(run(&p, Estimator::Uniform, 1, 2000, 1).warnings.is_empty());
        // The biased estimate is ∫_0^1 f.
        let exact01 = 2.0 * 1f64.sin() + 1f64.cos() - 2.0;
        println!(
            "∫_0^1 f: z = {:+.2}, s.e. {:.2e}",
            (is.estimate - exact01) / is.std_error,
            is.std_error
        );
        assert!(within(&is, exact01));
    }

    /// A Gaussian on one of two peaks never sees the other (half of ∫f, p's mass there
    /// ~1e-7): IS and RIS say so, with the range and the share; the mixture over both peaks,
    /// the uniform proposal, and uniform sampling do not.
    #[test]
    fn a_proposal_that_misses_a_peak_warns() {
        let d = Domain::new(0.0, 1.0).unwrap();
        let g = Func::parse("sin(2*pi*x)^16+0.01").unwrap();
        let problem = |spec: &str| {
            IntegralProblem::new(g.clone(), g.clone(), Proposal::parse(spec, d).unwrap())
        };
        let narrow = problem("gauss:0.25,0.04");
        for (e, m) in [(Estimator::Is, 1), (Estimator::Ris, 8)] {
            let r = run(&narrow, e, m, 10_000, 3);
            let w = r
                .warnings
                .iter()
                .find_map(|w| match w {
                    Warning::Unsampled {
                        ranges,
                        share,
                        mass,
                        candidates,
                        ..
                    } => Some((ranges.clone(), *share, *mass, *candidates)),
                    _ => None,
                })
                .unwrap_or_else(|| panic!("{e}: no warning in {:?}", r.warnings));
            assert!((0.45..0.55).contains(&w.1), "{e}: share {}", w.1);
            assert!(w.2 * 10_000.0 * m as f64 <= 0.01, "{e}: mass {}", w.2);
            assert_eq!(w.3, 10_000 * m);
            assert!(w.0.iter().any(|(lo, hi)| *lo < 0.75 && *hi > 0.75), "{w:?}");
            // The estimate is half the integral, with a small standard error: the lie the
            // warning is for.
            assert!(r.estimate < 0.11 && r.std_error < 0.01, "{r:?}");
        }
        let nothing = |p: &IntegralProblem, e: Estimator, m: u64, n: u64| {
            let r = run(p, e, m, n, 3);
            assert!(
                !r.warnings
                    .iter()
                    .any(|w| matches!(w, Warning::Unsampled { .. })),
                "{e}: {:?}",
                r.warnings
            );
        };
        let mix = problem("mix:0.45*gauss:0.25,0.04,0.45*gauss:0.75,0.04,0.1*uniform");
        nothing(&mix, Estimator::Is, 1, 10_000);
        nothing(&mix, Estimator::Ris, 8, 1000);
        // |f|/p stays below 4.9 × its mean under the uniform: no warning from 5 candidates on.
        nothing(&problem("uniform"), Estimator::Is, 1, 6);
        nothing(&narrow, Estimator::Uniform, 1, 10_000);
    }

    #[test]
    fn target_gap_warns_only_ris() {
        let d = Domain::new(0.0, 2.0).unwrap();
        let p = IntegralProblem::new(
            Func::parse("1").unwrap(),
            Func::parse("max(x-1,0)").unwrap(),
            Proposal::parse("uniform", d).unwrap(),
        );
        assert!(support_warnings_for(&p, Estimator::Is).is_empty());
        let w = support_warnings_for(&p, Estimator::StreamingRis);
        assert_eq!(w.len(), 1, "{w:?}");
        let text = w[0].to_string();
        assert!(
            text.starts_with("g = 0") && text.contains("[0.0000, 1.0002]"),
            "{w:?}"
        );
        // An isolated zero of p (linear at x = 0) does not bias and is not reported.
        let q = IntegralProblem::new(
            Func::parse("1").unwrap(),
            Func::parse("1").unwrap(),
            Proposal::parse("linear", d).unwrap(),
        );
        assert!(support_warnings(&q).is_empty());
    }

    /// f = x − 1 on [0, 2], g = |f| + 0.1, uniform: every estimator within 6 s.e. of 0 at
    /// N = 1.2·10⁴ (reach 8.33 s.e. = 0.078–0.088, i.e. 8–9 % of ∫|f| = 1).
    #[test]
    fn signed_integrand() {
        let d = Domain::new(0.0, 2.0).unwrap();
        let p = IntegralProblem::new(
            Func::parse("x-1").unwrap(),
            Func::parse("abs(x-1)+0.1").unwrap(),
            Proposal::parse("uniform", d).unwrap(),
        );
        assert!(support_warnings(&p).is_empty());
        for e in Estimator::ALL {
            let r = run(&p, e, 8, 12_000, 5);
            println!(
                "{e}: z = {:+.2}, reach {:.2e}",
                r.estimate / r.std_error,
                8.33 * r.std_error
            );
            assert!(within(&r, 0.0), "{e}: {} ± {}", r.estimate, r.std_error);
        }
    }

    #[test]
    fn zero_target_gives_null_samples() {
        let d = Domain::new(0.0, 2.0).unwrap();
        let p = IntegralProblem::new(
            Func::parse("x^2*sin(x)").unwrap(),
            Func::parse("0").unwrap(),
            Proposal::parse("linear", d).unwrap(),
        );
        for e in [Estimator::Ris, Estimator::StreamingRis] {
            let r = run(&p, e, 4, 5000, 2);
            assert_eq!(r.null_samples, 5000);
            assert_eq!(r.estimate, 0.0);
            assert_eq!(r.variance, 0.0);
            assert!(
                r.warnings.iter().any(|w| matches!(
                    w,
                    Warning::SupportGap {
                        zero: Zero::Target,
                        ..
                    }
                )),
                "{:?}",
                r.warnings
            );
        }
    }

    #[test]
    fn bad_parameters_rejected() {
        let p = classic();
        let c = Control::new();
        for e in Estimator::ALL {
            assert!(matches!(
                estimate(&p, e, 4, 0, 1, &c),
                Err(CoreError::OutOfRange { .. })
            ));
            assert!(matches!(
                estimate(&p, e, 0, 10, 1, &c),
                Err(CoreError::OutOfRange { .. })
            ));
        }
        let mut other = classic();
        other.domain = Domain::new(0.0, 3.0).unwrap();
        assert!(matches!(
            estimate(&other, Estimator::Is, 1, 10, 1, &c),
            Err(CoreError::Parameter { .. })
        ));
    }

    #[test]
    fn non_finite_f_is_an_error() {
        let d = Domain::new(0.0, 1.0).unwrap();
        let p = IntegralProblem::new(
            Func::from_fn("nan above 0.5", |x| if x > 0.5 { f64::NAN } else { 1.0 }),
            Func::parse("1").unwrap(),
            Proposal::parse("uniform", d).unwrap(),
        );
        for e in Estimator::ALL {
            match estimate(&p, e, 4, 1000, 1, &Control::new()) {
                Err(CoreError::NonFinite { what, x, .. }) => {
                    assert_eq!(what, "f = nan above 0.5");
                    assert!(x > 0.5);
                }
                other => panic!("{e}: {other:?}"),
            }
        }
    }

    #[test]
    fn cancelled_run_stops() {
        let c = Control::new();
        c.cancel();
        assert_eq!(
            estimate(&classic(), Estimator::Ris, 4, 1000, 1, &c),
            Err(CoreError::Cancelled)
        );
    }

    #[test]
    fn moments_merge_matches_sequential() {
        let xs: Vec<f64> = (0..1000)
            .map(|i| ((i * 37) % 101) as f64 * 0.1 + 1e6)
            .collect();
        let mut all = Moments::default();
        xs.iter().for_each(|&x| all.add(x));
        let mut merged = Moments::default();
        for part in xs.chunks(77) {
            let mut m = Moments::default();
            part.iter().for_each(|&x| m.add(x));
            merged.merge(&m);
        }
        assert_eq!(merged.count, all.count);
        assert!((merged.mean - all.mean).abs() < 1e-9);
        assert!((merged.variance() - all.variance()).abs() < 1e-9 * all.variance());
    }
}
