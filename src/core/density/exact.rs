//! The exact density of SIR output for finite M, computed by quadrature (no sampling).
//!
//! With w = g/p, ŵ = w / E_p[w] and L(s) = E_p[exp(−s ŵ(X))], the output density is
//! p_M(y) = M · (g(y)/E_p[w]) · ∫₀^∞ exp(−s ŵ(y)) L(s)^{M−1} ds,
//! which is p for M = 1 and tends to g/∫g (on the support of p) as M → ∞; its mass is
//! 1 − P(ŵ = 0)^M, the rest being null samples.

use rayon::prelude::*;

use crate::core::domain::Domain;
use crate::core::error::{CoreError, Result};
use crate::core::function::Func;
use crate::core::parallel::Control;
use crate::core::proposal::Proposal;
use crate::core::quadrature::{composite, gauss_legendre};

/// Panels of the x quadrature over the proposal's support.
const X_PANELS: usize = 2048;
/// Order of the Gauss–Legendre rule on each x panel.
const X_ORDER: usize = 8;
/// Width of one panel in u = ln s.
const U_PANEL: f64 = 0.5;
/// Order of the Gauss–Legendre rule on each u panel.
const U_ORDER: usize = 8;
/// Below s·ŵ = TAYLOR, 1 − exp(−sŵ) is summed from its third-order Taylor series.
const TAYLOR: f64 = 1e-5;
/// Above s·ŵ = CUTOFF, exp(−sŵ) is zero in f64.
const CUTOFF: f64 = 745.0;

fn check_value(g: &Func, x: f64, v: f64) -> Result<()> {
    if !v.is_finite() {
        return Err(CoreError::NonFinite {
            what: format!("the target g = {}", g.text()),
            x,
            value: v,
        });
    }
    if v < 0.0 {
        return Err(CoreError::Negative {
            what: format!("the target g = {}", g.text()),
            x,
            value: v,
        });
    }
    Ok(())
}

/// Averages of `f` over `bins` equal bins of [lo, hi], each bin split at `breaks` inside it
/// (when there are few) and integrated by Gauss–Legendre.
fn bin_averages(
    f: &(dyn Fn(f64) -> f64 + Sync),
    lo: f64,
    hi: f64,
    bins: usize,
    breaks: &[f64],
) -> Vec<f64> {
    let bins = bins.max(1);
    let width = (hi - lo) / bins as f64;
    (0..bins)
        .into_par_iter()
        .map(|k| {
            let a = lo + width * k as f64;
            let b = if k + 1 == bins { hi } else { a + width };
            let start = breaks.partition_point(|&x| x <= a);
            let end = breaks.partition_point(|&x| x < b);
            let mut pts = vec![a];
            if end - start <= 8 {
                pts.extend_from_slice(&breaks[start..end]);
            }
            pts.push(b);
            let panels = if end - start <= 8 { pts.len() - 1 } else { 16 };
            let nodes = composite(&pts, panels.max(2), 6);
            nodes.iter().map(|&(x, w)| w * f(x)).sum::<f64>() / (b - a)
        })
        .collect()
}

/// g/∫g on the domain: the target density, and the SIR output density as M → ∞ when the
/// proposal covers the target's support.
#[derive(Debug, Clone)]
pub struct NormalizedTarget {
    g: Func,
    domain: Domain,
    z: f64,
}

impl NormalizedTarget {
    /// Normalises `g` on `domain`; g must be finite, ≥ 0 and not identically zero.
    pub fn new(g: &Func, domain: Domain) -> Result<NormalizedTarget> {
        NormalizedTarget::with_panels(g, domain, 4096)
    }

    /// As [`NormalizedTarget::new`], with ∫g from `panels` order-8 Gauss–Legendre panels
    /// (fewer for a quick picture, as the explainer on the UI thread wants).
    pub fn with_panels(g: &Func, domain: Domain, panels: usize) -> Result<NormalizedTarget> {
        let nodes = composite(&[domain.a(), domain.b()], panels.max(1), 8);
        let mut z = 0.0;
        for (x, w) in nodes {
            let v = g.eval(x);
            check_value(g, x, v)?;
            z += w * v;
        }
        if !(z > 0.0) || !z.is_finite() {
            return Err(CoreError::parameter(
                "target",
                format!(
                    "g = {} has no positive, finite integral on the domain",
                    g.text()
                ),
            ));
        }
        Ok(NormalizedTarget {
            g: g.clone(),
            domain,
            z,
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

    /// Bin averages over `bins` equal bins of [lo, hi].
    pub fn bin_averages(&self, lo: f64, hi: f64, bins: usize) -> Vec<f64> {
        bin_averages(
            &|x| self.eval(x),
            lo,
            hi,
            bins,
            &[self.domain.a(), self.domain.b()],
        )
    }
}

#[derive(Debug, Clone, Copy)]
struct SNode {
    s: f64,
    /// Quadrature weight in s (Jacobian included).
    omega: f64,
    /// L(s)^{M−1}.
    power: f64,
}

/// The exact output density of SIR with target g, proposal p and M candidates.
#[derive(Debug, Clone)]
pub struct ExactDensity {
    target: Func,
    proposal: Proposal,
    m: u64,
    /// E_p[w] = ∫ g over the support of p.
    z: f64,
    /// P(ŵ(X) = 0) under p.
    p0: f64,
    s_lo: f64,
    s_hi: f64,
    nodes: Vec<SNode>,
}

impl ExactDensity {
    /// Prepares the density for `m` ≥ 1 candidates (cost independent of the points later
    /// evaluated). g must be finite and ≥ 0 on the support of p.
    pub fn new(target: &Func, proposal: &Proposal, m: u64) -> Result<ExactDensity> {
        ExactDensity::new_cancellable(target, proposal, m, &Control::new())
    }

    /// As [`ExactDensity::new`], returning [`CoreError::Cancelled`] soon after `control`
    /// is cancelled.
    pub fn new_cancellable(
        target: &Func,
        proposal: &Proposal,
        m: u64,
        control: &Control,
    ) -> Result<ExactDensity> {
        if m == 0 {
            return Err(CoreError::parameter(
                "M",
                "at least one candidate is needed (M ≥ 1)",
            ));
        }
        let xs = composite(&proposal.breakpoints(), X_PANELS, X_ORDER);
        let mut q = Vec::with_capacity(xs.len());
        let mut w = Vec::with_capacity(xs.len());
        for &(x, wt) in &xs {
            let g = target.eval(x);
            check_value(target, x, g)?;
            let p = proposal.pdf(x);
            q.push(p * wt);
            w.push(if p > 0.0 { (g / p).min(f64::MAX) } else { 0.0 });
        }
        let qsum: f64 = q.iter().sum();
        q.iter_mut().for_each(|v| *v /= qsum);
        let z: f64 = q.iter().zip(&w).map(|(a, b)| a * b).sum();
        let mut me = ExactDensity {
            target: target.clone(),
            proposal: proposal.clone(),
            m,
            z,
            p0: 1.0,
            s_lo: 0.0,
            s_hi: 0.0,
            nodes: Vec::new(),
        };
        if !(z > 0.0) {
            // g = 0 on the support of p: every draw is a null sample.
            return Ok(me);
        }
        let mut pos: Vec<(f64, f64)> = w
            .iter()
            .zip(&q)
            .filter(|(wi, qi)| **wi > 0.0 && **qi > 0.0)
            .map(|(wi, qi)| (wi / z, *qi))
            .collect();
        pos.sort_by(|a, b| a.0.total_cmp(&b.0));
        let q_pos: f64 = pos.iter().map(|p| p.1).sum();
        // Summed from the zero-weight nodes (not 1 − Σ q_pos) so that it is exactly 0 when
        // g > 0 on the whole support.
        me.p0 = w
            .iter()
            .zip(&q)
            .filter(|(wi, qi)| **wi <= 0.0 && **qi > 0.0)
            .map(|(_, qi)| *qi)
            .sum::<f64>()
            .min(1.0);
        if m == 1 {
            return Ok(me);
        }
        let n = pos.len();
        let (mut a1, mut a2, mut a3, mut qc) = (
            Vec::with_capacity(n + 1),
            Vec::with_capacity(n + 1),
            Vec::with_capacity(n + 1),
            Vec::with_capacity(n + 1),
        );
        let (mut s1, mut s2, mut s3, mut sq) = (0.0, 0.0, 0.0, 0.0);
        for &(wh, qi) in &pos {
            a1.push(s1);
            a2.push(s2);
            a3.push(s3);
            qc.push(sq);
            s1 += qi * wh;
            s2 += qi * wh * wh;
            s3 += qi * wh * wh * wh;
            sq += qi;
        }
        a1.push(s1);
        a2.push(s2);
        a3.push(s3);
        qc.push(sq);
        let w_min = pos.first().map(|p| p.0).unwrap_or(1.0);
        let w_max = pos.last().map(|p| p.0).unwrap_or(1.0);
        let mf = m as f64;
        me.s_lo = 1e-10 / (mf + w_max);
        me.s_hi = (CUTOFF + 55.0) / w_min;
        let (u_lo, u_hi) = (me.s_lo.ln(), me.s_hi.ln());
        let panels = ((u_hi - u_lo) / U_PANEL).ceil().max(1.0) as usize;
        let h = (u_hi - u_lo) / panels as f64;
        let rule = gauss_legendre(U_ORDER);
        let one_minus_l = |s: f64| -> f64 {
            let i_lo = pos.partition_point(|p| s * p.0 < TAYLOR);
            let i_hi = pos.partition_point(|p| s * p.0 <= CUTOFF);
            let taylor = s * a1[i_lo] - s * s * a2[i_lo] / 2.0 + s * s * s * a3[i_lo] / 6.0;
            let taylor = if taylor.is_finite() {
                taylor
            } else {
                pos[..i_lo]
                    .iter()
                    .map(|&(wh, qi)| -qi * (-s * wh).exp_m1())
                    .sum()
            };
            let mid: f64 = pos[i_lo..i_hi]
                .iter()
                .map(|&(wh, qi)| -qi * (-s * wh).exp_m1())
                .sum();
            let top = q_pos - qc[i_hi];
            taylor + mid + top
        };
        let nodes: Option<Vec<SNode>> = (0..panels * U_ORDER)
            .into_par_iter()
            .map(|i| {
                if control.is_cancelled() {
                    return None;
                }
                let (panel, j) = (i / U_ORDER, i % U_ORDER);
                let (t, wt) = rule[j];
                let u = u_lo + h * (panel as f64 + 0.5 + 0.5 * t);
                let s = u.exp();
                let oml = one_minus_l(s).clamp(0.0, 1.0);
                let power = ((mf - 1.0) * (-oml).ln_1p()).exp();
                Some(SNode {
                    s,
                    omega: 0.5 * h * wt * s,
                    power,
                })
            })
            .collect();
        let mut nodes = nodes.ok_or(CoreError::Cancelled)?;
        if me.p0 == 0.0 {
            // L decreases to 0: once L^{M−1} underflows it stays zero.
            if let Some(last) = nodes.iter().rposition(|n| n.power > 0.0) {
                nodes.truncate(last + 1);
            }
        }
        me.nodes = nodes;
        Ok(me)
    }

    /// Candidates per output.
    pub fn m(&self) -> u64 {
        self.m
    }

    /// E_p[w], the integral of g over the support of p.
    pub fn mean_weight(&self) -> f64 {
        self.z
    }

    /// Probability that a draw is a null sample (every weight zero): P(w = 0)^M.
    pub fn null_probability(&self) -> f64 {
        if !(self.z > 0.0) {
            1.0
        } else {
            self.p0.powf(self.m as f64)
        }
    }

    /// Total mass of the output density, 1 − P(null).
    pub fn mass(&self) -> f64 {
        1.0 - self.null_probability()
    }

    /// The density at `y`.
    pub fn eval(&self, y: f64) -> f64 {
        if !(self.z > 0.0) {
            return 0.0;
        }
        let p = self.proposal.pdf(y);
        let g = self.target.eval(y);
        if !(p > 0.0 && g > 0.0 && g.is_finite()) {
            return 0.0;
        }
        if self.m == 1 {
            return p;
        }
        let wh = (g / p).min(f64::MAX) / self.z;
        let mf = self.m as f64;
        let mut integral = self.s_lo * (1.0 - 0.5 * self.s_lo * (wh + mf - 1.0));
        for n in &self.nodes {
            let e = n.s * wh;
            if e > CUTOFF {
                break;
            }
            integral += n.omega * (-e).exp() * n.power;
        }
        if self.p0 > 0.0 {
            integral += self.p0.powf(mf - 1.0) * (-self.s_hi * wh).exp() / wh;
        }
        mf * (g / self.z) * integral
    }

    /// The density at many points (in parallel).
    pub fn eval_many(&self, ys: &[f64]) -> Vec<f64> {
        ys.par_iter().map(|&y| self.eval(y)).collect()
    }

    /// Bin averages over `bins` equal bins of [lo, hi] (above [`FINE_BINS`] bins, the value
    /// at each bin's centre: bins that narrow make the difference negligible).
    pub fn bin_averages(&self, lo: f64, hi: f64, bins: usize) -> Vec<f64> {
        if bins > FINE_BINS {
            let w = (hi - lo) / bins as f64;
            let centres: Vec<f64> = (0..bins).map(|k| lo + w * (k as f64 + 0.5)).collect();
            return self.eval_many(&centres);
        }
        let breaks = self.proposal.breakpoints();
        bin_averages(&|x| self.eval(x), lo, hi, bins, &breaks)
    }
}

/// Above this many bins, exact bin averages are taken at the bin centres.
pub const FINE_BINS: usize = 4096;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::quadrature::integrate;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn fig1() -> (Func, Proposal, Domain) {
        let d = Domain::new(0.0, FRAC_PI_2).unwrap();
        (
            Func::parse("cos(x)+sin(6*x)^4").unwrap(),
            Proposal::parse("uniform", d).unwrap(),
            d,
        )
    }

    #[test]
    fn check_values_from_the_paper() {
        let (g, p, d) = fig1();
        let xs = [0.0, PI / 12.0, 0.5, PI / 4.0, 1.1, 5.0 * PI / 12.0, 1.5];
        let table = [
            (
                2u64,
                [0.6755, 0.8641, 0.6378, 0.8267, 0.4603, 0.7418, 0.1698],
            ),
            (8, [0.6471, 1.1300, 0.5774, 1.0115, 0.3223, 0.7880, 0.0731]),
        ];
        for (m, want) in table {
            let e = ExactDensity::new(&g, &p, m).unwrap();
            for (x, w) in xs.iter().zip(want) {
                let v = e.eval(*x);
                assert!((v - w).abs() < 6e-5, "M={m} x={x}: {v} vs {w}");
            }
        }
        let inf = NormalizedTarget::new(&g, d).unwrap();
        assert!((inf.integral() - (1.0 + 3.0 * PI / 16.0)).abs() < 1e-12);
        for (x, w) in xs
            .iter()
            .zip([0.6293, 1.2372, 0.5525, 1.0743, 0.2914, 0.7922, 0.0627])
        {
            assert!((inf.eval(*x) - w).abs() < 6e-5);
        }
    }

    #[test]
    fn m2_matches_one_dimensional_integral() {
        // p_2(y) = 2 g(y) ∫ p(x) / (w(y) + w(x)) dx.
        let (g, p, d) = fig1();
        let e = ExactDensity::new(&g, &p, 2).unwrap();
        let pdf = 1.0 / d.width();
        for y in [0.0, 0.1, 0.37, 0.8, 1.2, 1.57] {
            let wy = g.eval(y) / pdf;
            let direct = 2.0
                * g.eval(y)
                * integrate(|x| pdf / (wy + g.eval(x) / pdf), 0.0, FRAC_PI_2, 2000, 8);
            let v = e.eval(y);
            assert!(
                ((v - direct) / direct).abs() < 1e-8,
                "y={y}: {v} vs {direct}"
            );
        }
    }

    #[test]
    fn m1_is_proposal_and_large_m_is_target() {
        let (g, p, d) = fig1();
        let e1 = ExactDensity::new(&g, &p, 1).unwrap();
        assert_eq!(e1.eval(0.3), 1.0 / d.width());
        // g > 0 everywhere: no null samples at all, exactly.
        assert_eq!(e1.null_probability(), 0.0);
        assert_eq!(e1.mass(), 1.0);
        let inf = NormalizedTarget::new(&g, d).unwrap();
        let big = ExactDensity::new(&g, &p, 1_000_000).unwrap();
        for y in [0.05, 0.26, 0.9, 1.4] {
            let (v, t) = (big.eval(y), inf.eval(y));
            assert!(((v - t) / t).abs() < 1e-5, "y={y}: {v} vs {t}");
        }
    }

    #[test]
    fn mass_is_one_minus_null_probability() {
        // g zero on half the domain: P(w = 0) = 1/2, mass 1 − 2^−M.
        let d = Domain::new(0.0, 1.0).unwrap();
        let g = Func::parse("max(x-0.5, 0)").unwrap();
        let p = Proposal::parse("uniform", d).unwrap();
        for m in [1u64, 2, 3, 8, 100] {
            let e = ExactDensity::new(&g, &p, m).unwrap();
            let mass = integrate(|x| e.eval(x), 0.5, 1.0, 64, 8);
            let want = 1.0 - 0.5f64.powi(m as i32);
            assert!((mass - want).abs() < 1e-6, "M={m}: {mass} vs {want}");
            assert!((e.mass() - want).abs() < 1e-9);
        }
    }

    #[test]
    fn mass_with_gauss_proposal() {
        let d = Domain::new(-1.0, 3.0).unwrap();
        let g = Func::parse("exp(-(x-1)^2)").unwrap();
        let p = Proposal::parse("gauss:0.5,0.8", d).unwrap();
        for m in [2u64, 5, 32, 1000] {
            let e = ExactDensity::new(&g, &p, m).unwrap();
            let mass = integrate(|x| e.eval(x), -1.0, 3.0, 256, 8);
            assert!((mass - 1.0).abs() < 1e-7, "M={m}: {mass}");
        }
    }

    #[test]
    fn narrow_target_under_wide_proposal() {
        // Weights from ~1e-300 up: the t range must reach 1/(smallest weight).
        let d = Domain::new(0.0, 1.0).unwrap();
        let g = Func::parse("exp(-(x-0.5)^2/(2*0.02^2))").unwrap();
        let p = Proposal::parse("uniform", d).unwrap();
        for m in [2u64, 16, 1000] {
            let e = ExactDensity::new(&g, &p, m).unwrap();
            let mass = integrate(|x| e.eval(x), 0.0, 1.0, 2048, 8);
            assert!((mass - 1.0).abs() < 1e-6, "M={m}: {mass}");
        }
        // Against the one-dimensional form for M = 2, deep in the tails too.
        let e = ExactDensity::new(&g, &p, 2).unwrap();
        for y in [0.0, 0.02, 0.1, 0.3, 0.45, 0.5] {
            let wy = g.eval(y);
            let direct = 2.0 * wy * integrate(|x| 1.0 / (wy + g.eval(x)), 0.0, 1.0, 8000, 8);
            let v = e.eval(y);
            assert!(
                ((v - direct) / direct).abs() < 1e-6,
                "y={y}: {v} vs {direct}"
            );
        }
    }
}
