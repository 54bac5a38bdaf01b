//! The cost and variance models of a sweep over M, fitted by weighted least squares: seconds
//! per sample T_y + M·T_x, variance per sample A + B/M, and the optimum
//! M* = √(B·T_y / (A·T_x)).

use serde::Serialize;

use crate::core::warning::{AbsentReason, Warning};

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
pub(super) fn optimal_m(t_x: f64, t_y: f64, a: f64, b: f64) -> Option<f64> {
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
pub(super) struct Models {
    pub(super) cost: Option<(f64, f64)>,
    pub(super) variance: Option<(f64, f64)>,
    pub(super) warnings: Vec<Warning>,
}

/// The models fitted to the `measured` points of a sweep (as [`Models`] says).
pub(super) fn models(measured: &[Measured]) -> Models {
    let mut warnings = Vec::new();
    let too_few = |quantity: &str, points: &[Measured]| Warning::Absent {
        quantity: quantity.to_string(),
        reason: AbsentReason::TooFewPoints {
            measured: distinct_m(points),
            needed: FIT_MIN_M_VALUES,
        },
    };
    let cost = if distinct_m(measured) >= FIT_MIN_M_VALUES {
        let (t_x, t_y, w) = fit_cost(measured, false);
        warnings.extend(w);
        Some((t_x, t_y))
    } else {
        warnings.push(too_few("the cost model (T_x, T_y)", measured));
        None
    };
    let finite: Vec<Measured> = measured
        .iter()
        .copied()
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
