//! g/∫g on the domain, normalised by the adaptive x quadrature (refined towards the probe
//! grid and the caller's points, so that a spike narrower than the panels is found). A g
//! that is 0 at every node and probe point, or whose integral underflows or does not
//! converge, is a [`CoreError::Unresolved`], which callers turn into a warning.

use crate::core::domain::Domain;
use crate::core::error::{CoreError, Result};
use crate::core::function::{Func, PROBE_POINTS};
use crate::core::quadrature::{MAX_ADAPTIVE_PANELS, adaptive};
use crate::core::warning::{Part, Reason, Unresolved};

use super::x_quadrature::{X_PANELS, X_TOL, bin_averages, check_value, hints, positive_at};

/// Relative error of ∫g beyond which the normalised target counts as unresolved.
const UNRESOLVED_ERROR: f64 = 1e-4;

/// g/∫g on the domain: the target density, and the SIR output density as M → ∞ when the
/// proposal covers the target's support.
#[derive(Debug, Clone)]
pub struct NormalizedTarget {
    g: Func,
    domain: Domain,
    z: f64,
    /// Points where g was seen to be positive, for the bin averages.
    hints: Vec<f64>,
}

impl NormalizedTarget {
    /// Normalises `g` on `domain`; g must be finite and ≥ 0. A g that is 0 wherever the
    /// quadrature and the probe grid look is [`CoreError::Unresolved`].
    pub fn new(g: &Func, domain: Domain) -> Result<NormalizedTarget> {
        NormalizedTarget::with_hints(g, domain, &[])
    }

    /// As [`NormalizedTarget::new`], also refining towards `hints` (points where g is known
    /// to be positive, e.g. sample positions, or a proposal's breakpoints).
    pub fn with_hints(g: &Func, domain: Domain, hints: &[f64]) -> Result<NormalizedTarget> {
        NormalizedTarget::refined(
            g,
            domain,
            2 * X_PANELS,
            MAX_ADAPTIVE_PANELS,
            PROBE_POINTS,
            hints,
        )
    }

    /// As [`NormalizedTarget::new`] with a quadrature of about `panels` panels (at most four
    /// times as many after refinement) and a coarser probe grid: for a quick picture, as the
    /// explainer on the UI thread wants.
    pub fn with_panels(g: &Func, domain: Domain, panels: usize) -> Result<NormalizedTarget> {
        let panels = panels.max(1);
        NormalizedTarget::refined(g, domain, panels, 4 * panels, panels + 1, &[])
    }

    fn refined(
        g: &Func,
        domain: Domain,
        panels: usize,
        max_panels: usize,
        probes: usize,
        extra: &[f64],
    ) -> Result<NormalizedTarget> {
        let (a, b) = (domain.a(), domain.b());
        let hinted: Vec<(f64, [f64; 1])> = hints(g, a, b, probes, extra)?
            .into_iter()
            .map(|(x, v)| (x, [v]))
            .collect();
        let bad = std::cell::Cell::new(None);
        // The largest value of g seen: a g that is positive but whose integral underflows
        // is told apart from a g that is 0.
        let largest = std::cell::Cell::new(hinted.iter().map(|h| h.1[0]).fold(0.0, f64::max));
        let f = |x: f64| {
            let v = g.eval(x);
            if bad.get().is_none() && check_value(g, x, v).is_err() {
                bad.set(Some((x, v)));
            }
            if v > largest.get() {
                largest.set(v);
            }
            [if v.is_finite() { v } else { 0.0 }]
        };
        let r = adaptive(&f, &[a, b], panels, max_panels, X_TOL, &hinted);
        if let Some((x, v)) = bad.get() {
            check_value(g, x, v)?;
        }
        let z = r.totals[0];
        if !z.is_finite() {
            return Err(CoreError::parameter(
                "target",
                format!("∫g = {} over the domain overflows f64", g.text()),
            ));
        }
        let unresolved = |reason| {
            CoreError::Unresolved(Unresolved {
                part: Part::NormalizedTarget,
                reason,
            })
        };
        if !(z > 0.0) && largest.get() > 0.0 {
            return Err(unresolved(Reason::Underflow {
                largest: largest.get(),
            }));
        }
        if !(z > 0.0) {
            return Err(unresolved(Reason::NoMass {
                nodes: r.nodes.len() + hinted.len(),
                spacing: domain.width() / (probes.max(2) - 1) as f64,
            }));
        }
        if r.errors[0] > UNRESOLVED_ERROR * z {
            return Err(unresolved(Reason::NotConverged {
                relative_error: r.errors[0] / z,
                panels: r.panels,
            }));
        }
        Ok(NormalizedTarget {
            g: g.clone(),
            domain,
            z,
            hints: positive_at(&hinted, 0),
        })
    }

    /// ∫g over the domain.
    pub fn integral(&self) -> f64 {
        self.z
    }

    /// g(x)/∫g (0 outside the domain).
    pub fn eval(&self, x: f64) -> f64 {
        if self.domain.contains(x) {
            let v = self.g.eval(x);
            if v.is_finite() && v > 0.0 {
                v / self.z
            } else {
                0.0
            }
        } else {
            0.0
        }
    }

    /// Bin averages over `bins` equal bins of [lo, hi], each integrated adaptively (towards
    /// the points where g was seen to be positive).
    pub fn bin_averages(&self, lo: f64, hi: f64, bins: usize) -> Vec<f64> {
        bin_averages(
            &|x| self.eval(x),
            lo,
            hi,
            bins,
            &[self.domain.a(), self.domain.b()],
            &self.hints,
        )
    }
}
