//! Cases about SIR's outputs and weights: zero pdfs, all-zero weights, a million
//! candidates, weights at the ends of f64's range, a target zero on half the domain, and the
//! drift of a single-precision weight sum.

use rand::RngExt;

use crate::core::density::ExactDensity;
use crate::core::domain::Domain;
use crate::core::error::Result;
use crate::core::estimators::{Estimate, Estimator, IntegralProblem, estimate};
use crate::core::function::Func;
use crate::core::parallel::Control;
use crate::core::proposal::Proposal;
use crate::core::quadrature;
use crate::core::sample::sample;
use crate::core::sampling::Reservoir;
use crate::core::sampling::rng::chunk_rng;
use crate::core::sir::{Method, Scratch, Sir};

use super::stats::*;
use super::{Case, SEED, Z_MAX, direct_draws, finish, preset_problem, sample_config, show, spec};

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
                method.name(),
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
// 4. m-1e6
// ---------------------------------------------------------------------------------------------

/// Streaming RIS with a million candidates per output and four outputs.
///
/// Judged against the exact standard deviation, not the reported one: from N = 4 outputs
/// the reported s.e. is a 3-degree-of-freedom estimate (P(|t₃| > 5) = 1.5 %), which is why a
/// sound check cannot use it. Here f = g, so each output's estimate is (1/M)Σw, a mean of
/// M = 10⁶ independent weights w = g/p, and the estimate over N outputs has the exact
/// variance Var_p(w)/(M·N) with Var_p(w) = ∫g²/p − (∫g)² (quadrature, independent of the
/// sampler). A mean of 4·10⁶ bounded weights is normal to far better than needed, so
/// |z| < `Z_MAX` = 5 fails a correct sampler with probability 5.7·10⁻⁷. The exact relative
/// s.d. is 2.4·10⁻⁴, so a bias of 1 % (≈ 41 s.d.) or anything above 7.3 s.d. = 0.18 % (the
/// 99 %-power point, 5 + 2.33 s.d.) fails. Measured with `SEED`: z = +0.16 (exact s.d.
/// 3.78·10⁻⁴); an estimator 1 % high (the estimate times 1.01, applied by hand) gives
/// z = +42.2. The escape hatch this replaces (`within 5 reported s.e. || relative error <
/// 1e-2`) passed that 1 % bias.
pub fn m_1e6(control: &Control) -> Case {
    let (m, n) = (1_000_000, 4);
    let exact = 1.0 + 3.0 * std::f64::consts::PI / 16.0;
    let expected = format!(
        "egsr2005-fig1, streaming RIS, M = 10^6, N = 4: finite and within {Z_MAX} exact standard \
         deviations √(Var_p(g/p)/(M·N)) of 1 + 3π/16 = {exact:.7}"
    );
    let body = || {
        let (problem, _) = preset_problem("egsr2005-fig1")?;
        let (a, b) = (problem.domain.a(), problem.domain.b());
        let g = &problem.target;
        let g2_over_p = quadrature::integrate(
            |x| g.eval(x).powi(2) / problem.proposal.pdf(x),
            a,
            b,
            4096,
            8,
        );
        let sd = ((g2_over_p - exact * exact) / (m * n) as f64).sqrt();
        let r = estimate(
            &problem.integral_problem(),
            Estimator::StreamingRis,
            m,
            n,
            SEED,
            control,
        )?;
        let z = (r.estimate - exact) / sd;
        let pass = r.estimate.is_finite() && sd > 0.0 && z.abs() < Z_MAX;
        Ok((
            format!(
                "{}; exact s.d. {sd:.3e} (relative {:.2e}), z = {z:+.2}; {} candidates in {:.3} s",
                show(&r, exact),
                sd / exact,
                m * n,
                r.seconds
            ),
            pass,
        ))
    };
    finish("m-1e6", expected, body())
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
    // f = g, so an RIS estimate is the mean of M·N weights g/p, which are (up to 1e-300)
    // 2c or 0 with probability ½ each (c = 1e300 or f64::MAX/4): mean c, coefficient of
    // variation 1, so the estimate's exact relative s.d. is 1/√(M·N) = 1.25·10⁻³, and
    // `Z_MAX` of them (6.25·10⁻³) fails a correct sampler with probability 5.7·10⁻⁷.
    let rel_tol = Z_MAX / ((m * n) as f64).sqrt();
    let expected = format!(
        "g = f = 1e300 on [0, 0.5), 1e-300 on [0.5, 1], uniform, M = 64, N = 10^4: every SIR \
         output < 0.5; RIS ≈ 5e299 within {Z_MAX} exact s.d. (relative {rel_tol:.2e}), finite. \
         With f64::MAX/4 on [0, 0.5): Σw overflows (Reservoir::weight_sum = ∞) but selection \
         still lands < 0.5, mean_weight is finite and RIS ≈ f64::MAX/8 = {big_exact:.4e} \
         (relative {rel_tol:.2e})"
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
                pass &= r.estimate.is_finite() && rel < rel_tol;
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
                method.name(),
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
