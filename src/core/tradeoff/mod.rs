//! The speed/accuracy trade of RIS: Talbot's cost model T = N·(M·T_x + T_y), the variance
//! model V(M) ≈ (A + B/M)/N, the efficiency 1/(V·T) and its optimum
//! M* = √(B·T_y / (A·T_x)); and the distribution side: how far SIR output at M is from g/∫g.

mod fit;

use serde::Serialize;

use super::density::{ExactDensity, NormalizedTarget, kl_divergence, total_variation};
use super::error::{CoreError, Result};
use super::estimators::{Estimate, Estimator, IntegralProblem, estimate_within};
use std::time::{Duration, Instant};

use super::limits;
use super::num::{Count, Num};
use super::parallel::{CHUNK, Control};
use super::warning::{AbsentReason, Warning, or_unresolved, push_unique};
use fit::{Models, models, optimal_m};

pub use fit::{FIT_MIN_M_VALUES, Measured, ModelFit, fit_models};

/// How to run the sweep over M.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TradeoffConfig {
    /// The M values of the sweep (each ≥ 1).
    pub m_values: Vec<u64>,
    /// The RIS form swept: `Ris` or `StreamingRis`.
    pub estimator: Estimator,
    pub seed: u64,
    /// Sampling time of each point (N is chosen to fill it). The sweep takes longer than
    /// the sum over its points: each RIS point also computes the exact output density at its
    /// M for its distances to g/∫g, and the support is probed before each point
    /// ([`Tradeoff::wall_seconds`] and [`Tradeoff::distance_seconds`] say how long).
    pub seconds_per_point: f64,
    /// Bounds on N per point.
    pub min_n: u64,
    pub max_n: u64,
    /// "What accuracy do I get in this many seconds?"
    pub budget: Option<f64>,
    /// "How long for this standard error?"
    pub target_error: Option<f64>,
}

impl Default for TradeoffConfig {
    fn default() -> Self {
        TradeoffConfig {
            m_values: vec![1, 2, 4, 8, 16, 32, 64, 128, 256],
            estimator: Estimator::Ris,
            seed: 1,
            seconds_per_point: 0.25,
            min_n: 4 * CHUNK,
            max_n: 1 << 26,
            budget: None,
            target_error: None,
        }
    }
}

/// One measured point: a method at one M.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Point {
    pub estimator: Estimator,
    pub m: u64,
    pub n: u64,
    pub estimate: f64,
    pub std_error: f64,
    /// Variance of one contribution (V·N).
    pub variance_per_sample: f64,
    pub seconds_per_sample: f64,
    /// 1 / (variance per sample · seconds per sample); None when the variance is 0 (a
    /// [`Warning::Absent`] says so).
    pub efficiency: Option<f64>,
    /// Distance of the exact SIR output density at this M from g/∫g (RIS points only).
    pub tv_to_target: Option<f64>,
    pub kl_to_target: Option<f64>,
    pub null_samples: u64,
}

/// The answer to a budget or accuracy question for one method.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Answer {
    pub estimator: Estimator,
    /// M used (for RIS the predicted optimum, rounded, or else the measured best M; 1
    /// otherwise).
    pub m: u64,
    /// Expected standard error after `budget` seconds (None without a budget, or when the
    /// question has no answer: a warning says why).
    pub std_error_at_budget: Option<f64>,
    /// Outputs that fit in the budget (at most [`limits::N`]'s maximum).
    pub n_at_budget: Option<u64>,
    /// Expected seconds to reach `target_error` (None as for `std_error_at_budget`).
    pub seconds_for_target: Option<f64>,
    /// Outputs needed for `target_error` (at most [`limits::N`]'s maximum).
    pub n_for_target: Option<u64>,
}

/// The measured trade. A fitted quantity is `None` when the sweep has too few points for
/// it (points at fewer than two M values; a [`Warning::Absent`] says so), never a stand-in.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Tradeoff {
    /// The RIS sweep, in the order of `m_values` (M values with no output in their time are
    /// left out, with a [`Warning::FewOutputs`]).
    pub sweep: Vec<Point>,
    /// Uniform Monte Carlo and importance sampling, for comparison.
    pub baselines: Vec<Point>,
    /// Seconds per candidate (draw from p, evaluate g and p).
    pub t_x: Option<f64>,
    /// Seconds per output beyond its candidates (select, evaluate f and g).
    pub t_y: Option<f64>,
    /// Fitted variance model per sample: A + B/M.
    pub a: Option<f64>,
    pub b: Option<f64>,
    /// √(B·T_y / (A·T_x)); `None` when A = 0 (more candidates always pay) or when the
    /// models could not be fitted.
    pub predicted_optimal_m: Option<f64>,
    /// The M of the sweep with the highest measured efficiency; `None` when no point of
    /// the sweep was measured.
    pub measured_optimal_m: Option<u64>,
    pub answers: Vec<Answer>,
    pub warnings: Vec<Warning>,
    /// Wall time of the whole sweep, in seconds.
    pub wall_seconds: f64,
    /// Of which computing the exact densities behind the distances to g/∫g (not part of
    /// any point's sampling time).
    pub distance_seconds: f64,
}

impl Tradeoff {
    /// Predicted variance per sample at M (None without the variance model).
    pub fn model_variance(&self, m: f64) -> Option<f64> {
        Some(self.a? + self.b? / m)
    }

    /// Predicted seconds per sample at M (None without the cost model).
    pub fn model_seconds(&self, m: f64) -> Option<f64> {
        Some(m * self.t_x? + self.t_y?)
    }

    /// Predicted efficiency at M (None without both models).
    pub fn model_efficiency(&self, m: f64) -> Option<f64> {
        Some(1.0 / (self.model_variance(m)? * self.model_seconds(m)?))
    }
}

fn point(e: &Estimate) -> Point {
    let sps = e.seconds / e.n as f64;
    let v = e.variance;
    Point {
        estimator: e.estimator,
        m: e.m,
        n: e.n,
        estimate: e.estimate,
        std_error: e.std_error,
        variance_per_sample: v,
        seconds_per_sample: sps,
        efficiency: (v > 0.0 && v.is_finite() && sps > 0.0)
            .then(|| 1.0 / (v * sps))
            .filter(|e| e.is_finite() && *e > 0.0),
        tv_to_target: None,
        kl_to_target: None,
        null_samples: e.null_samples,
    }
}

/// Runs `estimator` at `m` for `cfg.seconds_per_point` (up to `cfg.max_n` outputs); None
/// when not one output fits in that time. Fewer than `cfg.min_n` outputs is warned about.
fn measure(
    problem: &IntegralProblem,
    estimator: Estimator,
    m: u64,
    cfg: &TradeoffConfig,
    control: &Control,
    warnings: &mut Vec<Warning>,
) -> Result<Option<Estimate>> {
    let budget = Duration::from_secs_f64(cfg.seconds_per_point.max(0.0));
    let r = estimate_within(
        problem,
        estimator,
        m,
        cfg.max_n,
        cfg.seed,
        control,
        Some(budget),
    );
    let outputs = match &r {
        Ok(e) => e.n,
        Err(CoreError::Deadline) => 0,
        Err(e) => return Err(e.clone()),
    };
    if outputs < cfg.min_n && outputs < cfg.max_n {
        push_unique(
            warnings,
            Warning::FewOutputs {
                what: format!("{estimator} at M = {}", Count(m)),
                outputs,
                wanted: cfg.min_n,
            },
        );
    }
    Ok(r.ok())
}

impl From<&Point> for Measured {
    fn from(p: &Point) -> Measured {
        Measured {
            m: p.m,
            n: p.n,
            variance_per_sample: p.variance_per_sample,
            seconds_per_sample: p.seconds_per_sample,
        }
    }
}

/// Measures the trade on the current rayon pool. `progress(done, total)` is called after
/// each measured point.
pub fn tradeoff(
    problem: &IntegralProblem,
    cfg: &TradeoffConfig,
    control: &Control,
    mut progress: impl FnMut(usize, usize),
) -> Result<Tradeoff> {
    check_config(cfg)?;
    let started = Instant::now();
    let mut warnings = Vec::new();
    let total = cfg.m_values.len() + 2;
    let mut done = 0;
    let mut tick = || {
        done += 1;
        progress(done, total);
    };
    let mut baselines = Vec::new();
    for est in [Estimator::Uniform, Estimator::Is] {
        if let Some(e) = measure(problem, est, 1, cfg, control, &mut warnings)? {
            for w in &e.warnings {
                push_unique(&mut warnings, w.clone());
            }
            baselines.push(point(&e));
        }
        tick();
    }
    let (sweep, distance) = ris_sweep(problem, cfg, control, &mut warnings, &mut tick)?;
    let measured: Vec<Measured> = sweep.iter().map(Measured::from).collect();
    let Models {
        cost,
        variance,
        warnings: fit_warnings,
    } = models(&measured);
    warnings.extend(fit_warnings);
    for p in sweep.iter().chain(&baselines) {
        if p.efficiency.is_none() {
            push_unique(
                &mut warnings,
                Warning::Absent {
                    quantity: format!("the efficiency of {} at M = {}", p.estimator, p.m),
                    reason: if p.variance_per_sample.is_finite() {
                        AbsentReason::ZeroVariance
                    } else {
                        AbsentReason::Overflow
                    },
                },
            );
        }
    }
    let measured_optimal_m = measured_optimum(&sweep, &mut warnings);
    let (t_x, t_y) = cost.unzip();
    let (a, b) = variance.unzip();
    let predicted_optimal_m = match (cost, variance) {
        (Some((t_x, t_y)), Some((a, b))) => optimal_m(t_x, t_y, a, b),
        _ => None,
    };
    let mut out = Tradeoff {
        sweep,
        baselines,
        t_x,
        t_y,
        a,
        b,
        predicted_optimal_m,
        measured_optimal_m,
        answers: Vec::new(),
        warnings,
        wall_seconds: 0.0,
        distance_seconds: distance.as_secs_f64(),
    };
    let (answers, answer_warnings) = answers(&out, cfg);
    out.answers = answers;
    for w in answer_warnings {
        push_unique(&mut out.warnings, w);
    }
    out.wall_seconds = started.elapsed().as_secs_f64();
    Ok(out)
}

/// Refuses a sweep whose M values, M or seconds per point are beyond their limits, or whose
/// estimator does not resample.
fn check_config(cfg: &TradeoffConfig) -> Result<()> {
    limits::M_VALUES.check(cfg.m_values.len() as u64)?;
    for &m in &cfg.m_values {
        limits::M.check(m)?;
    }
    limits::SECONDS.check(cfg.seconds_per_point)?;
    if cfg.estimator.resampling().is_none() {
        return Err(CoreError::parameter(
            "estimator",
            "the sweep needs ris or streaming-ris",
        ));
    }
    Ok(())
}

/// The RIS points of the sweep, in the order of `cfg.m_values` (an M with no output in its
/// time is left out, `tick` called for it all the same), each with the distances of the
/// exact output density at its M from g/∫g over 256 bins when both densities are resolved
/// (a warning says why not); and the time those distances took.
fn ris_sweep(
    problem: &IntegralProblem,
    cfg: &TradeoffConfig,
    control: &Control,
    warnings: &mut Vec<Warning>,
    tick: &mut dyn FnMut(),
) -> Result<(Vec<Point>, Duration)> {
    let mut distance = Duration::ZERO;
    let target = or_unresolved(NormalizedTarget::new(&problem.g, problem.domain), warnings)?;
    let (lo, hi, bins) = (problem.domain.a(), problem.domain.b(), 256);
    let target_bins = target.as_ref().map(|t| t.bin_averages(lo, hi, bins));
    let width = (hi - lo) / bins as f64;
    let mut sweep = Vec::new();
    for &m in &cfg.m_values {
        let Some(e) = measure(problem, cfg.estimator, m, cfg, control, warnings)? else {
            tick();
            continue;
        };
        for w in &e.warnings {
            push_unique(warnings, w.clone());
        }
        let mut p = point(&e);
        let distance_started = Instant::now();
        if let Some(tb) = &target_bins
            && let Some(exact) = or_unresolved(
                ExactDensity::new_cancellable(&problem.g, &problem.proposal, m, control),
                warnings,
            )?
        {
            let eb = exact.bin_averages(lo, hi, bins);
            p.tv_to_target = Some(total_variation(&eb, tb, width));
            p.kl_to_target = Some(kl_divergence(&eb, tb, width));
        }
        distance += distance_started.elapsed();
        sweep.push(p);
        tick();
    }
    Ok((sweep, distance))
}

/// The M of the sweep with the highest measured efficiency. A zero variance is the best
/// there is: such a point wins; a variance that overflowed is not a measurement of
/// efficiency. None, with a warning, when no point of the sweep has a measured efficiency
/// or a zero variance.
fn measured_optimum(sweep: &[Point], warnings: &mut Vec<Warning>) -> Option<u64> {
    let measured_optimal_m = sweep
        .iter()
        .filter_map(|p| match p.efficiency {
            Some(e) => Some((p.m, e)),
            None => (p.variance_per_sample == 0.0).then_some((p.m, f64::INFINITY)),
        })
        .max_by(|p, q| p.1.total_cmp(&q.1))
        .map(|(m, _)| m);
    if measured_optimal_m.is_none() {
        warnings.push(Warning::Absent {
            quantity: "the measured optimal M".into(),
            reason: if sweep.is_empty() {
                AbsentReason::TooFewPoints {
                    measured: 0,
                    needed: 1,
                }
            } else {
                AbsentReason::Overflow
            },
        });
    }
    measured_optimal_m
}

/// The answers to the budget and accuracy questions, one per baseline and one for the
/// sweep's method at its optimum (the predicted M* with the models, else the measured best
/// M with its own measurement), with the warnings of questions left unanswered: a method
/// whose variance overflowed, a budget too short for one output, an N beyond
/// [`limits::N`].
fn answers(t: &Tradeoff, cfg: &TradeoffConfig) -> (Vec<Answer>, Vec<Warning>) {
    let mut rows: Vec<(Estimator, u64, f64, f64)> = t
        .baselines
        .iter()
        .map(|p| (p.estimator, 1, p.variance_per_sample, p.seconds_per_sample))
        .collect();
    let modelled = t.predicted_optimal_m.map(|m| m.round().max(1.0) as u64);
    let ris = match modelled.or(t.measured_optimal_m) {
        Some(m) => {
            let mf = m as f64;
            match (t.model_variance(mf), t.model_seconds(mf)) {
                (Some(v), Some(s)) => Some((cfg.estimator, m, v, s)),
                _ => t
                    .sweep
                    .iter()
                    .find(|p| p.m == m)
                    .map(|p| (p.estimator, m, p.variance_per_sample, p.seconds_per_sample)),
            }
        }
        None => None,
    };
    rows.extend(ris);
    let mut warnings = Vec::new();
    let answers = rows
        .into_iter()
        .map(|(estimator, m, v, s)| {
            let what = if estimator.resampling().is_some() {
                format!("{estimator} at M = {m}")
            } else {
                estimator.to_string()
            };
            let mut answer = Answer {
                estimator,
                m,
                std_error_at_budget: None,
                n_at_budget: None,
                seconds_for_target: None,
                n_for_target: None,
            };
            if !(v.is_finite() && s.is_finite() && s > 0.0) {
                if cfg.budget.is_some() || cfg.target_error.is_some() {
                    warnings.push(Warning::Absent {
                        quantity: format!("the budget and error answers for {what}"),
                        reason: AbsentReason::Overflow,
                    });
                }
                return answer;
            }
            if let Some(budget) = cfg.budget {
                let n = (budget / s).floor();
                if n < 1.0 {
                    warnings.push(Warning::Absent {
                        quantity: format!("the standard error of {what} after {} s", Num(budget)),
                        reason: AbsentReason::NoOutput,
                    });
                } else if n > limits::N.max as f64 {
                    warnings.push(Warning::TooManyOutputs {
                        question: format!("{what} in a budget of {} s", Num(budget)),
                        outputs_log10: budget.log10() - s.log10(),
                        max: limits::N.max,
                    });
                } else {
                    answer.n_at_budget = Some(n as u64);
                    answer.std_error_at_budget = Some((v / n).sqrt());
                }
            }
            if let Some(e) = cfg.target_error {
                let n = (v / (e * e)).ceil().max(1.0);
                if !(n <= limits::N.max as f64) {
                    warnings.push(Warning::TooManyOutputs {
                        question: format!("{what} to a standard error of {}", Num(e)),
                        outputs_log10: v.log10() - 2.0 * e.log10(),
                        max: limits::N.max,
                    });
                } else {
                    answer.n_for_target = Some(n as u64);
                    answer.seconds_for_target = Some(n * s);
                }
            }
            answer
        })
        .collect();
    (answers, warnings)
}
