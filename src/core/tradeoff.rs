//! The speed/accuracy trade of RIS: Talbot's cost model T = N·(M·T_x + T_y), the variance
//! model V(M) ≈ (A + B/M)/N, the efficiency 1/(V·T) and its optimum
//! M* = √(B·T_y / (A·T_x)); and the distribution side: how far SIR output at M is from g/∫g.

use serde::Serialize;

use super::density::{ExactDensity, NormalizedTarget, kl_divergence, total_variation};
use super::error::{CoreError, Result};
use super::estimators::{Estimate, Estimator, IntegralProblem, estimate_within};
use std::time::{Duration, Instant};

use super::limits;
use super::num::{Count, Num};
use super::parallel::{CHUNK, Control};
use super::warning::{AbsentReason, Warning, or_unresolved, push_unique};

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

/// Weighted least squares of y ≈ c0 + c1·x with weights w; returns (c0, c1), both clamped
/// to ≥ 0 by refitting the one-parameter model when one would be negative.
fn fit_nonneg(x: &[f64], y: &[f64], w: &[f64]) -> (f64, f64) {
    let (mut s, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for ((&xi, &yi), &wi) in x.iter().zip(y).zip(w) {
        s += wi;
        sx += wi * xi;
        sy += wi * yi;
        sxx += wi * xi * xi;
        sxy += wi * xi * yi;
    }
    let det = s * sxx - sx * sx;
    let (c0, c1) = if det.abs() > 0.0 {
        ((sxx * sy - sx * sxy) / det, (s * sxy - sx * sy) / det)
    } else {
        (sy / s.max(1e-300), 0.0)
    };
    if c0 < 0.0 {
        // y ≈ c1·x through the origin.
        (0.0, (sxy / sxx.max(1e-300)).max(0.0))
    } else if c1 < 0.0 {
        (sy / s.max(1e-300), 0.0)
    } else {
        (c0, c1)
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

/// The cost and variance models fitted to a sweep over M.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelFit {
    /// Seconds per candidate.
    pub t_x: f64,
    /// Seconds per output beyond its candidates.
    pub t_y: f64,
    /// Variance per sample ≈ A + B/M.
    pub a: f64,
    pub b: f64,
    /// √(B·T_y / (A·T_x)) (at least 1); `None` when A = 0.
    pub predicted_optimal_m: Option<f64>,
    /// Why the fit may be unreliable.
    pub warnings: Vec<Warning>,
}

/// What the models are fitted to: one configuration's M, outputs, variance and cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measured {
    pub m: u64,
    /// Outputs (samples) the variance was measured on.
    pub n: u64,
    pub variance_per_sample: f64,
    pub seconds_per_sample: f64,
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

/// Fits seconds per sample = T_y + M·T_x (relative errors weighted equally) and variance per
/// sample = A + B/M (weighted by the inverse variance of each variance estimate) to the
/// measured points of a sweep over M, and the optimum M* = √(B·T_y / (A·T_x)). The points
/// should cover at least two M values (the trade-off checks, and leaves the models out
/// otherwise). A T_y that fits as 0 is replaced by a floor of a thousandth of the cheapest
/// point's seconds per sample, which the [`Warning::ZeroOutputCost`] states (the trade-off
/// itself keeps T_y = 0).
pub fn fit_models(sweep: &[Measured]) -> ModelFit {
    let (t_x, t_y, warnings) = fit_cost(sweep, true);
    let (a, b) = fit_variance(sweep);
    ModelFit {
        t_x,
        t_y,
        a,
        b,
        predicted_optimal_m: optimal_m(t_x, t_y, a, b),
        warnings,
    }
}

/// M* = √(B·T_y / (A·T_x)), at least 1; None when A = 0 or T_x = 0.
fn optimal_m(t_x: f64, t_y: f64, a: f64, b: f64) -> Option<f64> {
    (a > 0.0 && t_x > 0.0)
        .then(|| (b * t_y / (a * t_x)).sqrt().max(1.0))
        .filter(|m| m.is_finite())
}

/// T_x and T_y fitted to seconds per sample = T_y + M·T_x, with the warnings of the fit; with
/// `floor`, a T_y fitted as 0 is replaced by a thousandth of the cheapest point's time.
fn fit_cost(sweep: &[Measured], floor: bool) -> (f64, f64, Vec<Warning>) {
    let mut warnings = Vec::new();
    let ms: Vec<f64> = sweep.iter().map(|p| p.m as f64).collect();
    // Cost: seconds per sample = T_y + M·T_x, relative errors weighted equally.
    let secs: Vec<f64> = sweep.iter().map(|p| p.seconds_per_sample).collect();
    let wt: Vec<f64> = secs.iter().map(|s| 1.0 / (s * s).max(1e-300)).collect();
    let (mut t_y, mut t_x) = fit_nonneg(&ms, &secs, &wt);
    if !(t_x > 0.0) {
        // Timing noise hid the growth with M: charge the largest M's time to its candidates.
        let (m_max, s_max) = ms
            .iter()
            .zip(&secs)
            .max_by(|p, q| p.0.total_cmp(q.0))
            .map(|(m, s)| (*m, *s))
            .unwrap_or((1.0, 0.0));
        t_x = s_max / m_max;
        t_y = t_y.min(s_max);
        warnings.push(Warning::NoisyTiming);
    }
    if t_y <= 0.0 {
        let cheapest = secs.iter().cloned().fold(f64::INFINITY, f64::min);
        let used = (floor && cheapest.is_finite()).then_some(cheapest * 1e-3);
        t_y = used.unwrap_or(0.0);
        warnings.push(Warning::ZeroOutputCost { floor: used });
    }
    (t_x, t_y, warnings)
}

/// A and B fitted to variance per sample = A + B/M, weighted by the inverse variance of each
/// estimate of the variance (≈ v²·2/(N−1) for near-normal contributions).
fn fit_variance(sweep: &[Measured]) -> (f64, f64) {
    let inv: Vec<f64> = sweep.iter().map(|p| 1.0 / p.m as f64).collect();
    let vs: Vec<f64> = sweep.iter().map(|p| p.variance_per_sample).collect();
    let wv: Vec<f64> = sweep
        .iter()
        .map(|p| (p.n as f64) / (p.variance_per_sample * p.variance_per_sample).max(1e-300))
        .collect();
    fit_nonneg(&inv, &vs, &wv)
}

/// Fewest distinct M values a model is fitted to.
pub const FIT_MIN_M_VALUES: usize = 2;

/// How many distinct M values `points` cover.
fn distinct_m(points: &[Measured]) -> usize {
    let mut ms: Vec<u64> = points.iter().map(|p| p.m).collect();
    ms.sort_unstable();
    ms.dedup();
    ms.len()
}

/// The models of a sweep, each only when its points cover [`FIT_MIN_M_VALUES`] M values
/// (the variance model only from points whose variance is finite); a [`Warning::Absent`]
/// for each model left out.
struct Models {
    cost: Option<(f64, f64)>,
    variance: Option<(f64, f64)>,
    warnings: Vec<Warning>,
}

fn models(sweep: &[Point]) -> Models {
    let mut warnings = Vec::new();
    let measured: Vec<Measured> = sweep.iter().map(Measured::from).collect();
    let too_few = |quantity: &str, points: &[Measured]| Warning::Absent {
        quantity: quantity.to_string(),
        reason: AbsentReason::TooFewPoints {
            measured: distinct_m(points),
            needed: FIT_MIN_M_VALUES,
        },
    };
    let cost = if distinct_m(&measured) >= FIT_MIN_M_VALUES {
        let (t_x, t_y, w) = fit_cost(&measured, false);
        warnings.extend(w);
        Some((t_x, t_y))
    } else {
        warnings.push(too_few("the cost model (T_x, T_y)", &measured));
        None
    };
    let finite: Vec<Measured> = measured
        .into_iter()
        .filter(|p| p.variance_per_sample.is_finite())
        .collect();
    let variance = if distinct_m(&finite) >= FIT_MIN_M_VALUES {
        Some(fit_variance(&finite))
    } else {
        warnings.push(too_few("the variance model (A, B)", &finite));
        None
    };
    if cost.is_none() || variance.is_none() {
        warnings.push(Warning::Absent {
            quantity: "the predicted optimal M".into(),
            reason: AbsentReason::NoModel,
        });
    }
    Models {
        cost,
        variance,
        warnings,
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
    let started = Instant::now();
    let mut distance = Duration::ZERO;
    let mut warnings = Vec::new();
    let total = cfg.m_values.len() + 2;
    let mut done = 0;
    let mut baselines = Vec::new();
    for est in [Estimator::Uniform, Estimator::Is] {
        if let Some(e) = measure(problem, est, 1, cfg, control, &mut warnings)? {
            for w in &e.warnings {
                push_unique(&mut warnings, w.clone());
            }
            baselines.push(point(&e));
        }
        done += 1;
        progress(done, total);
    }
    let target = or_unresolved(
        NormalizedTarget::new(&problem.g, problem.domain),
        &mut warnings,
    )?;
    let (lo, hi, bins) = (problem.domain.a(), problem.domain.b(), 256);
    let target_bins = target.as_ref().map(|t| t.bin_averages(lo, hi, bins));
    let width = (hi - lo) / bins as f64;
    let mut sweep = Vec::new();
    for &m in &cfg.m_values {
        let Some(e) = measure(problem, cfg.estimator, m, cfg, control, &mut warnings)? else {
            done += 1;
            progress(done, total);
            continue;
        };
        for w in &e.warnings {
            push_unique(&mut warnings, w.clone());
        }
        let mut p = point(&e);
        let distance_started = Instant::now();
        if let Some(tb) = &target_bins
            && let Some(exact) = or_unresolved(
                ExactDensity::new_cancellable(&problem.g, &problem.proposal, m, control),
                &mut warnings,
            )?
        {
            let eb = exact.bin_averages(lo, hi, bins);
            p.tv_to_target = Some(total_variation(&eb, tb, width));
            p.kl_to_target = Some(kl_divergence(&eb, tb, width));
        }
        distance += distance_started.elapsed();
        sweep.push(p);
        done += 1;
        progress(done, total);
    }
    let Models {
        cost,
        variance,
        warnings: fit_warnings,
    } = models(&sweep);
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
    // A zero variance is the best there is: such a point wins; a variance that overflowed
    // is not a measurement of efficiency.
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nonneg_fit_recovers_line() {
        let x = [1.0, 2.0, 4.0, 8.0];
        let y: Vec<f64> = x.iter().map(|v| 3.0 + 0.5 * v).collect();
        let (c0, c1) = fit_nonneg(&x, &y, &[1.0; 4]);
        assert!((c0 - 3.0).abs() < 1e-12 && (c1 - 0.5).abs() < 1e-12);
        let y: Vec<f64> = x.iter().map(|v| 5.0 - v).collect();
        let (c0, c1) = fit_nonneg(&x, &y, &[1.0; 4]);
        assert!(c1 == 0.0 && c0 > 0.0);
    }
}
