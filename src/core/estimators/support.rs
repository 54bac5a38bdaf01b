//! Where an estimator cannot sample what it integrates: the support gaps (f ≠ 0 where p = 0
//! or g = 0) and the part of the domain a run's candidates almost surely never reach, found
//! on a fine probe grid before a run and returned as warnings.

use crate::core::domain::Domain;
use crate::core::function::{Func, PROBE_POINTS};
use crate::core::proposal::Proposal;
use crate::core::warning::{Warning, Zero};

use super::estimator::{Estimator, IntegralProblem};

/// Sub-intervals of the domain, found on a fine probe grid, where f ≠ 0 but an estimator
/// cannot sample.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SupportGaps {
    /// Ranges where f ≠ 0 and p = 0 (IS and RIS are biased).
    pub p_zero: Vec<(f64, f64)>,
    /// Ranges where f ≠ 0 and g = 0 (RIS is biased).
    pub g_zero: Vec<(f64, f64)>,
    /// Decimal places that resolve the probe grid, for display.
    pub decimals: usize,
}

impl SupportGaps {
    fn p_warning(&self) -> Option<Warning> {
        (!self.p_zero.is_empty()).then(|| Warning::SupportGap {
            zero: Zero::Proposal,
            ranges: self.p_zero.clone(),
            decimals: self.decimals,
        })
    }

    fn g_warning(&self) -> Option<Warning> {
        (!self.g_zero.is_empty()).then(|| Warning::SupportGap {
            zero: Zero::Target,
            ranges: self.g_zero.clone(),
            decimals: self.decimals,
        })
    }

    /// Warnings relevant to `estimator` (none for uniform sampling).
    pub fn warnings(&self, estimator: Estimator) -> Vec<Warning> {
        let mut out = Vec::new();
        if estimator.uses_proposal() {
            out.extend(self.p_warning());
        }
        if estimator.resampling().is_some() {
            out.extend(self.g_warning());
        }
        out
    }

    /// Every warning: p = 0 where f ≠ 0 (IS and RIS) and g = 0 where f ≠ 0 (RIS).
    pub fn all_warnings(&self) -> Vec<Warning> {
        self.p_warning()
            .into_iter()
            .chain(self.g_warning())
            .collect()
    }
}

/// Probes f, p and g on a fine grid (the check grid of [`PROBE_POINTS`] points plus its
/// midpoints) and returns the ranges where f ≠ 0 but p = 0 or g = 0. Each range is
/// widened to the neighbouring probe points, so it contains the true gap; gaps seen at a
/// single probe point (isolated zeros, which do not bias) are ignored.
pub fn support_gaps(problem: &IntegralProblem) -> SupportGaps {
    let points = 2 * PROBE_POINTS - 1;
    let xs: Vec<f64> = problem.domain.probe_grid(points).collect();
    let f_nonzero: Vec<bool> = xs
        .iter()
        .map(|&x| {
            let v = problem.f.eval(x);
            v != 0.0 && !v.is_nan()
        })
        .collect();
    let p_gap: Vec<bool> = xs
        .iter()
        .zip(&f_nonzero)
        .map(|(&x, &nz)| {
            let p = problem.proposal.pdf(x);
            nz && (p <= 0.0 || p.is_nan())
        })
        .collect();
    let g_gap: Vec<bool> = xs
        .iter()
        .zip(&f_nonzero)
        .map(|(&x, &nz)| nz && problem.g.eval(x) == 0.0)
        .collect();
    let step = problem.domain.width() / (points - 1) as f64;
    let decimals = (-step.log10()).ceil().clamp(4.0, 15.0) as usize;
    SupportGaps {
        p_zero: ranges(&xs, &p_gap),
        g_zero: ranges(&xs, &g_gap),
        decimals,
    }
}

/// Runs of at least two flagged points, as index pairs (first, last).
fn runs(flagged: &[bool]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < flagged.len() {
        if !flagged[i] {
            i += 1;
            continue;
        }
        let first = i;
        while i < flagged.len() && flagged[i] {
            i += 1;
        }
        if i - 1 > first {
            out.push((first, i - 1));
        }
    }
    out
}

/// Merged ranges of runs of at least two flagged points, each widened to its unflagged
/// neighbours.
fn ranges(xs: &[f64], flagged: &[bool]) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    for (first, last) in runs(flagged) {
        let lo = xs[first.saturating_sub(1)];
        let hi = xs[(last + 1).min(xs.len() - 1)];
        match out.last_mut() {
            Some(prev) if prev.1 >= lo => prev.1 = hi,
            _ => out.push((lo, hi)),
        }
    }
    out
}

/// Fewer expected candidates than this in a region make it "never sampled".
const UNSAMPLED_EXPECTED: f64 = 0.01;
/// A share of ∫|f| at least this large, never sampled, is worth a warning.
const UNSAMPLED_SHARE: f64 = 0.01;

/// The part of `domain` a run of `candidates` draws from `proposal` almost surely never
/// sees, if it holds at least 1 % of ∫|f|: the probe grid's cells are taken from the one where p is
/// smallest against |f| upwards while the run expects fewer than 0.01 candidates in all of
/// them together. (A proposal whose ratio |f|/p stays within a factor C of its mean can
/// only be warned about below C candidates: ordinary proposals never are.)
pub fn unsampled(
    f: &Func,
    proposal: &Proposal,
    domain: Domain,
    candidates: u64,
) -> Option<Warning> {
    let points = 2 * PROBE_POINTS - 1;
    let xs: Vec<f64> = domain.probe_grid(points).collect();
    let mut cells: Vec<(f64, f64, usize)> = Vec::with_capacity(points);
    let mut f_total = 0.0;
    for (k, w) in xs.windows(2).enumerate() {
        let (mid, h) = (0.5 * (w[0] + w[1]), w[1] - w[0]);
        let (f, p) = (f.eval(mid).abs() * h, proposal.pdf(mid) * h);
        if !(f.is_finite() && p.is_finite()) {
            return None;
        }
        f_total += f;
        if f > 0.0 && p > 0.0 {
            cells.push((f, p, k));
        }
    }
    if !(f_total > 0.0) || !f_total.is_finite() {
        return None;
    }
    cells.sort_by(|a, b| (a.1 / a.0).total_cmp(&(b.1 / b.0)));
    let budget = UNSAMPLED_EXPECTED / candidates.max(1) as f64;
    let (mut mass, mut share) = (0.0, 0.0);
    let mut flagged = vec![false; xs.len()];
    for (f, p, k) in cells {
        if mass + p > budget {
            break;
        }
        mass += p;
        share += f / f_total;
        flagged[k] = true;
        flagged[k + 1] = true;
    }
    if share < UNSAMPLED_SHARE {
        return None;
    }
    let step = domain.width() / (points - 1) as f64;
    Some(Warning::Unsampled {
        // Each flagged cell flags both its ends: its runs are the cells' ranges, unwidened.
        ranges: runs(&flagged)
            .into_iter()
            .map(|(first, last)| (xs[first], xs[last]))
            .collect(),
        share,
        mass,
        candidates,
        decimals: (-step.log10()).ceil().clamp(4.0, 15.0) as usize,
    })
}

/// All support warnings of the problem: p = 0 where f ≠ 0 (biases IS and RIS) and
/// g = 0 where f ≠ 0 (biases RIS).
pub fn support_warnings(problem: &IntegralProblem) -> Vec<Warning> {
    support_gaps(problem).all_warnings()
}

/// The support warnings that concern `estimator` (none for uniform sampling).
pub fn support_warnings_for(problem: &IntegralProblem, estimator: Estimator) -> Vec<Warning> {
    if estimator.uses_proposal() {
        support_gaps(problem).warnings(estimator)
    } else {
        Vec::new()
    }
}
