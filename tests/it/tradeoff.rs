//! The speed/accuracy trade-off sweep (`core::tradeoff`): internal consistency of the fitted
//! models and of the answers, checked against exact values where the mathematics gives them.
//! Nothing here asserts how fast anything runs: timings only enter through identities
//! (M* from the fitted T_x, T_y; N·seconds ≈ budget), which hold whatever the timings are.
//!
//! # Statistics
//!
//! The variance model is exact for RIS: with w = g/p and h = (f/g)², the second moment of
//! f(Y)/g(Y)·(1/M)Σw is E[w]E[wh] + (E[w²h] − E[w]E[wh])/M, so the variance per sample is
//! V(M) = A + B/M with A = ∫g·∫f²/g − I² and B = ∫f²/p − ∫g·∫f²/g (V(1) is the IS
//! variance). A and B are computed here by quadrature.
//!
//! Each point samples for its `seconds_per_point` (the budget is strict: the sweep stops each
//! point when its time is up) on a thread pool of its own, long enough that it has
//! N ≥ `min_n` = 16 384 outputs on this machine (far more at small M; not asserted, since N
//! is what fits in the time: with fewer outputs every variance tolerance below widens by
//! √(16 383/(N − 1)), keeping its number of σ, and the shortfall must be warned about). The
//! contributions are bounded with excess kurtosis κ ≤ 0 (measured −0.74 … −0.02 at M = 1
//! and 32 for these two presets), so a sample variance has a relative standard deviation of
//! at most √((2 + κ)/(N − 1)) ≤ √(2/16 383) = 1.1 % (1.35 % even if κ were 1). Hence, over
//! the three runs checked against exact values (x2sinx twice, egsr2005-fig1 once):
//!
//! * each measured variance within `TOL_EXACT` = 8 % (≥ 5.9 σ even at κ = 1, 7 σ at κ = 0)
//!   of the exact A + B/M: 30 checks · P(|z| > 7) = 30 · 2.6·10⁻¹² < 10⁻¹⁰;
//! * the fitted model A + B/M within `TOL_FIT` = 10 % of each measured variance: the fit is
//!   a least-squares fit of relative errors (weights N/v²), whose residuals have a standard
//!   deviation at most that of the points (1.1 %), so 10 % is ≥ 9 σ;
//! * each sweep and baseline estimate within 6 reported standard errors of the exact
//!   integral: 33 checks · 2·10⁻⁹ ≈ 7·10⁻⁸ (skewness ≤ 0.71 at N ≥ 16 384 changes this by
//!   less than 2×);
//! * the fitted A and B against their exact values: see `check_against_exact`.
//!
//! Total false-failure probability ≈ 10⁻⁷. The TV distances are exact quadrature (no noise).
//!
//! Teeth: `checks_reject_inconsistent_results` feeds each check a result with one deliberate
//! error (wrong M*, wrong fit, wrong answers, growing TV, inflated variance, biased estimate).

use ris_lab::core::CoreError;
use ris_lab::core::estimators::{Estimator, IntegralProblem};
use ris_lab::core::parallel::Control;
use ris_lab::core::tradeoff::{Tradeoff, TradeoffConfig, tradeoff};
use ris_lab::core::warning::Warning;
use ris_lab::core::{Presets, Problem};

/// Relative tolerance of a measured variance against the exact A + B/M (≥ 7 σ).
const TOL_EXACT: f64 = 0.08;
/// Relative tolerance of the fitted model against each measured variance (≥ 9 σ).
const TOL_FIT: f64 = 0.10;
/// N per point the two tolerances above are stated for (`TradeoffConfig::default().min_n`).
const N_STATED: u64 = 16_384;

/// How much wider the variance tolerances are for the fewest outputs any point of `t` got
/// (at least 1): a sample variance's relative s.d. grows as 1/√(N − 1), so the tolerances keep
/// their ≥ 7 σ at any N instead of assuming the N a fast machine reaches.
fn tolerance_scale(t: &Tradeoff) -> f64 {
    let fewest = t
        .sweep
        .iter()
        .chain(&t.baselines)
        .map(|p| p.n)
        .min()
        .unwrap_or(0);
    ((N_STATED - 1) as f64 / (fewest.max(2) - 1) as f64)
        .sqrt()
        .max(1.0)
}

/// Standard errors allowed between a sweep estimate and the exact integral.
const Z_ESTIMATE: f64 = 6.0;

const BUDGET: f64 = 2.0;
const TARGET_ERROR: f64 = 1e-3;

fn problem(name: &str) -> Problem {
    Presets::builtin().unwrap().problem(name).unwrap()
}

fn config() -> TradeoffConfig {
    TradeoffConfig {
        m_values: (0..=8).map(|k| 1u64 << k).collect(),
        // Each point takes this long; 16 384 outputs at M = 256 fit in it with room to
        // spare even when another test shares the two cores.
        seconds_per_point: 0.6,
        budget: Some(BUDGET),
        target_error: Some(TARGET_ERROR),
        ..TradeoffConfig::default()
    }
}

fn run(ip: &IntegralProblem, cfg: &TradeoffConfig) -> Tradeoff {
    let mut calls = Vec::new();
    // A pool of its own: tests running at the same time must not queue its work behind
    // theirs while its points' clocks run.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let t = pool
        .install(|| {
            tradeoff(ip, cfg, &Control::new(), |done, total| {
                calls.push((done, total))
            })
        })
        .unwrap();
    let total = cfg.m_values.len() + 2;
    assert_eq!(calls, (1..=total).map(|d| (d, total)).collect::<Vec<_>>());
    t
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Composite Simpson rule with `panels` (even) panels.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, panels: usize) -> f64 {
    let h = (b - a) / panels as f64;
    let inner: f64 = (1..panels)
        .map(|i| f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
        .sum();
    (f(a) + f(b) + inner) * h / 3.0
}

/// The exact (A, B) of the RIS variance model (see the module notes).
fn exact_model(ip: &IntegralProblem, exact: f64) -> (f64, f64) {
    let (a, b) = (ip.domain.a(), ip.domain.b());
    let safe = |v: f64| if v.is_finite() { v } else { 0.0 };
    let q = |h: &dyn Fn(f64) -> f64| simpson(h, a, b, 20_000);
    let int_g = q(&|x| ip.g.eval(x));
    let int_f2_g = q(&|x| safe(ip.f.eval(x).powi(2) / ip.g.eval(x)));
    let int_f2_p = q(&|x| safe(ip.f.eval(x).powi(2) / ip.proposal.pdf(x)));
    (
        (int_g * int_f2_g - exact * exact).max(0.0),
        int_f2_p - int_g * int_f2_g,
    )
}

/// What a check returns: `Err(reason)` when it fails.
type Check = Result<(), String>;

/// The fitted T_x, T_y, A and B, or why they are missing.
fn fitted(t: &Tradeoff) -> Result<(f64, f64, f64, f64), String> {
    match (t.t_x, t.t_y, t.a, t.b) {
        (Some(t_x), Some(t_y), Some(a), Some(b)) => Ok((t_x, t_y, a, b)),
        _ => Err(format!(
            "models missing: t_x {:?}, t_y {:?}, A {:?}, B {:?}",
            t.t_x, t.t_y, t.a, t.b
        )),
    }
}

/// `return Err(format!(…))` unless `cond`.
macro_rules! ensure {
    ($cond:expr, $($fmt:tt)+) => {
        if !$cond {
            return Err(format!($($fmt)+));
        }
    };
}

/// Shape of the result and finiteness of the fitted constants.
fn check_structure(t: &Tradeoff, cfg: &TradeoffConfig) -> Check {
    ensure!(
        t.sweep.len() == cfg.m_values.len(),
        "{} points",
        t.sweep.len()
    );
    for (p, &m) in t.sweep.iter().zip(&cfg.m_values) {
        ensure!(
            p.m == m && p.estimator == cfg.estimator,
            "{p:?} for M = {m}"
        );
        // N is what fitted in the point's time, so it is not asserted (a slow or busy
        // machine gets fewer outputs; the tolerances below widen with 1/√N instead). What
        // must hold whatever the timings: fewer than `min_n` outputs is warned about.
        ensure!(p.n >= 2, "M = {m}: N = {}", p.n);
        let warned = t.warnings.iter().any(|w| {
            matches!(w, Warning::FewOutputs { outputs, wanted, .. }
                if *outputs == p.n && *wanted == cfg.min_n)
        });
        ensure!(
            warned == (p.n < cfg.min_n),
            "M = {m}: N = {} against min_n = {}, warned: {warned}",
            p.n,
            cfg.min_n
        );
        ensure!(
            p.variance_per_sample > 0.0 && p.variance_per_sample.is_finite(),
            "{p:?}"
        );
        ensure!(
            p.seconds_per_sample > 0.0 && p.seconds_per_sample.is_finite(),
            "{p:?}"
        );
        ensure!(p.null_samples == 0, "{p:?}");
        let eff = 1.0 / (p.variance_per_sample * p.seconds_per_sample);
        ensure!(rel(p.efficiency.unwrap_or(f64::NAN), eff) < 1e-12, "{p:?}");
    }
    let kinds: Vec<_> = t.baselines.iter().map(|p| (p.estimator, p.m)).collect();
    ensure!(
        kinds == [(Estimator::Uniform, 1), (Estimator::Is, 1)],
        "baselines {kinds:?}"
    );
    let (t_x, t_y, a, b) = fitted(t)?;
    ensure!(t_x > 0.0 && t_x.is_finite(), "t_x = {t_x}");
    ensure!(t_y >= 0.0 && t_y.is_finite(), "t_y = {t_y}");
    ensure!(a >= 0.0 && a.is_finite(), "A = {a}");
    ensure!(b >= 0.0 && b.is_finite(), "B = {b}");
    Ok(())
}

/// M* = √(B·T_y / (A·T_x)) (at least 1), and it maximises the model efficiency.
fn check_optimum(t: &Tradeoff) -> Check {
    let (t_x, t_y, a, b) = fitted(t)?;
    let Some(m_star) = t.predicted_optimal_m else {
        ensure!(a == 0.0 || t_x == 0.0, "no M* with A = {a}");
        return Ok(());
    };
    ensure!(a > 0.0, "M* given with A = {a}");
    let raw = (b * t_y / (a * t_x)).sqrt();
    ensure!(m_star.is_finite() && m_star >= 1.0, "M* = {m_star}");
    ensure!(
        rel(m_star, raw.max(1.0)) < 1e-12,
        "M* = {m_star}, recomputed {raw}"
    );
    let eff = |m: f64| t.model_efficiency(m).unwrap_or(f64::NAN);
    // Exactly 1/(V(M)·T(M)) with the documented models.
    let direct = 1.0 / ((a + b / m_star) * (m_star * t_x + t_y));
    ensure!(
        rel(eff(m_star), direct) < 1e-12,
        "efficiency {} vs {direct}",
        eff(m_star)
    );
    let tol = 1.0 + 1e-12;
    ensure!(
        eff(m_star) * tol >= eff(2.0 * m_star),
        "M* = {m_star} < 2M*"
    );
    if raw >= 1.0 {
        ensure!(
            eff(m_star) * tol >= eff(m_star / 2.0),
            "M* = {m_star} < M*/2"
        );
        // And it is the maximum, not just a local bump.
        for k in -40..=40 {
            let m = m_star * 2f64.powf(k as f64 / 10.0);
            ensure!(eff(m_star) * tol >= eff(m), "M* = {m_star} < M = {m}");
        }
    } else {
        // Clamped to 1: the efficiency only falls as M grows from 1.
        ensure!(eff(1.0) * tol >= eff(1.5), "M* = 1 < M = 1.5");
    }
    Ok(())
}

/// The fitted variance model against the measured variances.
fn check_fit(t: &Tradeoff) -> Check {
    let worst = t
        .sweep
        .iter()
        .map(|p| {
            rel(
                t.model_variance(p.m as f64).unwrap_or(f64::NAN),
                p.variance_per_sample,
            )
        })
        .fold(0.0, f64::max);
    println!(
        "fit: worst relative residual {worst:.4}; N per point {:?}",
        t.sweep.iter().map(|p| p.n).collect::<Vec<_>>()
    );
    for p in &t.sweep {
        let Some(model) = t.model_variance(p.m as f64) else {
            return Err("no variance model".into());
        };
        ensure!(
            rel(model, p.variance_per_sample) < TOL_FIT * tolerance_scale(t),
            "M = {}: model {model}, measured {}",
            p.m,
            p.variance_per_sample
        );
    }
    Ok(())
}

/// The measured optimum is a swept M with the largest measured efficiency.
fn check_measured_optimum(t: &Tradeoff, cfg: &TradeoffConfig) -> Check {
    let Some(m) = t.measured_optimal_m else {
        return Err("no measured optimum".into());
    };
    ensure!(cfg.m_values.contains(&m), "M = {m} was not swept");
    let best = t
        .sweep
        .iter()
        .filter_map(|p| p.efficiency)
        .fold(f64::NEG_INFINITY, f64::max);
    let at = t.sweep.iter().find(|p| p.m == m).and_then(|p| p.efficiency);
    ensure!(
        at == Some(best),
        "efficiency at M = {m}: {at:?}, best {best}"
    );
    Ok(())
}

/// The budget and accuracy answers follow from the models.
fn check_answers(t: &Tradeoff, cfg: &TradeoffConfig) -> Check {
    let Some(m_star) = t
        .predicted_optimal_m
        .map(|m| m.round().max(1.0) as u64)
        .or(t.measured_optimal_m)
    else {
        return Err("no optimum".into());
    };
    let expected: Vec<(Estimator, u64, f64, f64)> = t
        .baselines
        .iter()
        .map(|p| (p.estimator, 1, p.variance_per_sample, p.seconds_per_sample))
        .chain([(
            cfg.estimator,
            m_star,
            t.model_variance(m_star as f64).unwrap_or(f64::NAN),
            t.model_seconds(m_star as f64).unwrap_or(f64::NAN),
        )])
        .collect();
    ensure!(
        t.answers.len() == expected.len(),
        "{} answers",
        t.answers.len()
    );
    let (budget, target) = (cfg.budget.unwrap(), cfg.target_error.unwrap());
    for (a, &(estimator, m, v, s)) in t.answers.iter().zip(&expected) {
        ensure!(
            (a.estimator, a.m) == (estimator, m),
            "{a:?}: expected {estimator} with M = {m}"
        );
        ensure!(s > 0.0 && v > 0.0, "{a:?}: v = {v}, s = {s}");
        match (a.n_at_budget, a.std_error_at_budget) {
            (Some(n), Some(se)) => {
                // N at budget: as many outputs as fit, so N·s ≈ B within one output's time.
                let spent = n as f64 * s;
                ensure!(n > 0, "{a:?}: an answer with no output");
                ensure!(spent <= budget * (1.0 + 1e-12), "{a:?}: {spent} s");
                ensure!(spent + s > budget, "{a:?}: one more output would still fit");
                ensure!(rel(se, (v / n as f64).sqrt()) < 1e-12, "{a:?}: se² ≠ V/N");
            }
            // Not one output fits (possible for the RIS row if M* is huge): no answer.
            (None, None) => ensure!(s > budget, "{a:?}: no budget answer"),
            _ => return Err(format!("{a:?}: half a budget answer")),
        }
        // N for the target: the fewest outputs with V/N ≤ E².
        let (Some(n), Some(secs)) = (a.n_for_target, a.seconds_for_target) else {
            return Err(format!("{a:?}: no target answer"));
        };
        ensure!(
            v / n as f64 <= target * target * (1.0 + 1e-12),
            "{a:?}: V/N > E²"
        );
        ensure!(
            n == 1 || v / (n - 1) as f64 > target * target,
            "{a:?}: fewer outputs would do"
        );
        ensure!(rel(secs, n as f64 * s) < 1e-12, "{a:?}: seconds ≠ N·s");
    }
    Ok(())
}

/// TV(p_M, g/∫g) does not grow with M; returns the TV distances.
fn check_tv(t: &Tradeoff) -> Result<Vec<f64>, String> {
    let tv: Vec<f64> = t
        .sweep
        .iter()
        .map(|p| p.tv_to_target.ok_or(format!("M = {}: no TV", p.m)))
        .collect::<Result<_, _>>()?;
    for (i, w) in tv.windows(2).enumerate() {
        ensure!(
            w[1] <= w[0] + 1e-12,
            "TV grows from M = {} to M = {}: {tv:?}",
            t.sweep[i].m,
            t.sweep[i + 1].m
        );
    }
    ensure!(
        t.sweep
            .iter()
            .all(|p| p.kl_to_target.is_some_and(|kl| kl >= -1e-12)),
        "KL missing or negative"
    );
    Ok(tv)
}

/// Sweep estimates, measured variances and fitted constants against exact values.
fn check_against_exact(t: &Tradeoff, problem: &Problem) -> Check {
    let ip = problem.integral_problem();
    let exact = problem.exact.unwrap();
    let (a, b) = exact_model(&ip, exact);
    let (_, _, fit_a, fit_b) = fitted(t)?;
    let tol_exact = TOL_EXACT * tolerance_scale(t);
    println!("exact A = {a}, B = {b}; fitted A = {fit_a}, B = {fit_b}");
    for p in t.sweep.iter().chain(&t.baselines) {
        let z = (p.estimate - exact) / p.std_error;
        ensure!(z.abs() < Z_ESTIMATE, "{} M = {}: z = {z}", p.estimator, p.m);
    }
    let worst = t
        .sweep
        .iter()
        .map(|p| rel(p.variance_per_sample, a + b / p.m as f64))
        .fold(0.0, f64::max);
    println!("measured against exact: worst relative deviation {worst:.4}");
    for p in &t.sweep {
        let v = a + b / p.m as f64;
        ensure!(
            rel(p.variance_per_sample, v) < tol_exact,
            "M = {}: measured {}, exact {v}",
            p.m,
            p.variance_per_sample
        );
    }
    // The IS baseline has V(1) too.
    let v_is = t.baselines[1].variance_per_sample;
    ensure!(rel(v_is, a + b) < tol_exact, "IS: {v_is}, exact {}", a + b);
    // Fitted B against exact: B ≈ (V(1) − V(∞))·(M/(M−1)) is carried by the points with
    // 1/M ≥ 1/4, each within 8 % (≥ 7σ) of exact, so B within 25 % is safe even when the
    // error of V(1) is amplified by B < V(1). A (when not 0) is fixed by the large-M points:
    // within 8 % of A + B/256 of exact.
    ensure!(
        rel(fit_b, b) < 0.25 * tolerance_scale(t),
        "B = {fit_b}, exact {b}"
    );
    ensure!(
        (fit_a - a).abs() < tol_exact * (a + b / 256.0),
        "A = {fit_a}, exact {a}"
    );
    Ok(())
}

/// Every check that holds whatever the integrand; returns the TV distances.
fn check_consistency(t: &Tradeoff, cfg: &TradeoffConfig) -> Result<Vec<f64>, String> {
    check_structure(t, cfg)?;
    check_optimum(t)?;
    check_fit(t)?;
    check_measured_optimum(t, cfg)?;
    check_answers(t, cfg)?;
    check_tv(t)
}

#[test]
fn x2sinx_tradeoff_is_consistent() {
    let problem = problem("x2sinx");
    let cfg = config();
    let t = run(&problem.integral_problem(), &cfg);
    check_consistency(&t, &cfg).unwrap();
    check_against_exact(&t, &problem).unwrap();
    // Here A > 0 (f/g = x is not constant), so an optimum M* is predicted.
    assert!(
        t.a.is_some_and(|a| a > 0.0) && t.predicted_optimal_m.is_some(),
        "A = {:?}",
        t.a
    );
    // No support warnings (the cost fit may warn about T_y, and a slow machine about too few
    // outputs, both of which depend on timings).
    assert!(
        t.warnings.iter().all(|w| matches!(
            w,
            Warning::ZeroOutputCost { .. } | Warning::NoisyTiming | Warning::FewOutputs { .. }
        )),
        "{:?}",
        t.warnings
    );
}

#[test]
fn egsr2005_fig1_tradeoff_is_consistent() {
    let problem = problem("egsr2005-fig1");
    let cfg = config();
    let t = run(&problem.integral_problem(), &cfg);
    let tv = check_consistency(&t, &cfg).unwrap();
    // f = g, so A = 0 exactly: V(M) = B/M (and M* is None or large).
    check_against_exact(&t, &problem).unwrap();
    let last = *tv.last().unwrap();
    assert!(last <= 0.1, "TV at M = 256 is {last}");
    // M = 1 is the uniform proposal, far from the three-peaked target.
    assert!(tv[0] > 0.1, "{tv:?}");
}

#[test]
fn streaming_sweep_is_consistent() {
    let problem = problem("x2sinx");
    let cfg = TradeoffConfig {
        m_values: vec![1, 4, 16, 64],
        estimator: Estimator::StreamingRis,
        ..config()
    };
    let t = run(&problem.integral_problem(), &cfg);
    check_consistency(&t, &cfg).unwrap();
    assert_eq!(t.answers.last().unwrap().estimator, Estimator::StreamingRis);
}

/// Teeth: each check rejects a result with one deliberate inconsistency.
#[test]
fn checks_reject_inconsistent_results() {
    let problem = problem("x2sinx");
    let cfg = config();
    let good = run(&problem.integral_problem(), &cfg);
    check_consistency(&good, &cfg).unwrap();
    check_against_exact(&good, &problem).unwrap();
    let all = |t: &Tradeoff| {
        check_consistency(t, &cfg)
            .map(|_| ())
            .and_then(|_| check_against_exact(t, &problem))
    };
    let rejects = |what: &str, check: &dyn Fn(&Tradeoff) -> Check, edit: &dyn Fn(&mut Tradeoff)| {
        let mut t = good.clone();
        edit(&mut t);
        let r = check(&t);
        assert!(r.is_err(), "{what}: not rejected");
        assert!(all(&t).is_err(), "{what}: not rejected by all checks");
        println!("{what}: {}", r.unwrap_err());
    };
    rejects("no T_x", &|t| check_structure(t, &cfg), &|t| {
        t.t_x = Some(0.0)
    });
    rejects("negative B", &|t| check_structure(t, &cfg), &|t| {
        t.b = t.b.map(|b| -b)
    });
    rejects("M* off by 50 %", &check_optimum, &|t| {
        t.predicted_optimal_m = t.predicted_optimal_m.map(|m| 1.5 * m)
    });
    rejects("M* without A", &check_optimum, &|t| t.a = Some(0.0));
    // A wrong fit (B 30 % low) misses V(1) by 17 % > TOL_FIT.
    rejects("B 30 % low", &check_fit, &|t| t.b = t.b.map(|b| 0.7 * b));
    // The model the wrong way round: V = B + A/M.
    rejects("A and B swapped", &check_fit, &|t| {
        std::mem::swap(&mut t.a, &mut t.b)
    });
    rejects(
        "wrong measured optimum",
        &|t| check_measured_optimum(t, &cfg),
        &|t| {
            let other = t
                .sweep
                .iter()
                .find(|p| Some(p.m) != t.measured_optimal_m)
                .unwrap();
            t.measured_optimal_m = Some(other.m);
        },
    );
    rejects(
        "one output over budget",
        &|t| check_answers(t, &cfg),
        &|t| {
            let n = t.answers[1].n_at_budget.as_mut().unwrap();
            *n += 1;
        },
    );
    rejects("se at budget 1 % off", &|t| check_answers(t, &cfg), &|t| {
        let se = t.answers[2].std_error_at_budget.as_mut().unwrap();
        *se *= 1.01;
    });
    rejects(
        "one output short of the target",
        &|t| check_answers(t, &cfg),
        &|t| {
            let n = t.answers[0].n_for_target.as_mut().unwrap();
            *n -= 1;
        },
    );
    rejects("TV grows", &|t| check_tv(t).map(|_| ()), &|t| {
        t.sweep[3].tv_to_target = t.sweep[1].tv_to_target.map(|v| v * 1.01)
    });
    // Statistical checks: a variance 15 % high (≈ 14 σ) and an estimate 7 se off.
    rejects(
        "variance 15 % high",
        &|t| check_against_exact(t, &problem),
        &|t| t.sweep[4].variance_per_sample *= 1.15,
    );
    rejects(
        "biased estimate",
        &|t| check_against_exact(t, &problem),
        &|t| {
            let p = &mut t.sweep[2];
            p.estimate = problem.exact.unwrap() + 7.0 * p.std_error;
        },
    );
}

#[test]
fn bad_configs_are_rejected() {
    let ip = problem("x2sinx").integral_problem();
    let bad = |cfg: TradeoffConfig| {
        let r = tradeoff(&ip, &cfg, &Control::new(), |_, _| {});
        assert!(
            matches!(
                r,
                Err(CoreError::Parameter { .. } | CoreError::OutOfRange { .. })
            ),
            "{:?}: {r:?}",
            cfg.m_values
        );
    };
    bad(TradeoffConfig {
        m_values: vec![0, 2],
        ..config()
    });
    bad(TradeoffConfig {
        m_values: vec![4, 0],
        ..config()
    });
    bad(TradeoffConfig {
        m_values: vec![],
        ..config()
    });
    bad(TradeoffConfig {
        estimator: Estimator::Is,
        ..config()
    });
}
