//! The exact density of SIR output for finite M, computed by quadrature (no sampling).
//!
//! With w = g/p (as the sampler computes it: 0 where p = 0, f64::MAX where g/p overflows),
//! ŵ = w/c for any scale c > 0 and L(s) = E_p[exp(−s ŵ(X))], the output density is
//! p_M(y) = M · (g(y)/c) · ∫₀^∞ exp(−s ŵ(y)) L(s)^{M−1} ds,
//! which is p for M = 1 and tends to g/∫g (on the support of p) as M → ∞; its mass is
//! 1 − P(ŵ = 0)^M, the rest being null samples.
//!
//! The weights may span more than f64's range (1e-320 next to 1e300), so the s integral is
//! taken in u = ln s and every product s·ŵ as exp(u + ln ŵ): with c the largest weight,
//! p_M(y) = M p(y) ∫ t e^{−t} L^{M−1} du with t = exp(u + ln ŵ(y)). The u range covers
//! t from 1e-10/(1 + (M−1)E[ŵ]) at the largest weight to 800 at the smallest, so it is at most
//! a few thousand panels whatever the weights: memory is bounded by the x nodes (at most
//! [`MAX_ADAPTIVE_PANELS`] · 16) and the u nodes (at most about 25 000).
//!
//! The x quadrature over the proposal's support is adaptive ([`adaptive`], set up as in
//! [`super::x_quadrature`], which the normalised target of [`super::target`] shares): it
//! refines where p or g need it, and towards points where g is known to be positive (the
//! probe grid, and sample positions the caller passes) so that a spike narrower than the
//! panels is found. What cannot be resolved (a proposal narrower than f64 resolves, a
//! proposal that is 0 at every node) is a [`CoreError::Unresolved`], which callers turn
//! into a warning; a target that is 0 on the proposal's support is a density of mass 0
//! (every draw a null sample).

use rayon::prelude::*;

use crate::core::error::{CoreError, Result};
use crate::core::function::{Func, PROBE_POINTS};
use crate::core::parallel::Control;
use crate::core::proposal::Proposal;
use crate::core::quadrature::{MAX_ADAPTIVE_PANELS, adaptive, gauss_legendre};
use crate::core::simd::{self, math};
use crate::core::warning::{Part, Reason, Unresolved};

use super::x_quadrature::{X_PANELS, X_TOL, bin_averages, check_value, hints, positive_at};

/// Width of one panel in u = ln s.
const U_PANEL: f64 = 0.5;
/// Order of the Gauss–Legendre rule on each u panel.
const U_ORDER: usize = 8;
/// Below s·ŵ = TAYLOR, 1 − exp(−sŵ) is summed from its third-order Taylor series.
const TAYLOR: f64 = 1e-5;
/// From s·ŵ = ONE_FROM on, 1 − exp(−sŵ) is 1 in f64 (e^{−38} < 2^{−54}).
const ONE_FROM: f64 = 38.0;
/// Above s·ŵ = CUTOFF, exp(−sŵ) is zero in f64.
const CUTOFF: f64 = 745.0;
/// ln ŵ from which ŵ is a normal f64 (with room: s = e^u stays finite in the band).
const LINEAR_FROM: f64 = -700.0;
/// s·(1 + (M−1)E[ŵ]) at the lower end of the u range: below it L^{M−1} = 1 to 1e-10.
const LOW: f64 = 1e-10;

/// One node of the u quadrature.
#[derive(Debug, Clone, Copy)]
struct UNode {
    u: f64,
    /// Quadrature weight in u.
    omega: f64,
    /// L(e^u)^{M−1}.
    power: f64,
}

/// u below which s = e^u is kept as a number for [`ExactDensity::eval`] (e^u ≤ e^700, so
/// s · ŵ with a normal ŵ ≤ 1 stays finite).
const MAX_LN_S: f64 = 700.0;

/// ln [`CUTOFF`].
const LN_CUTOFF: f64 = 6.613_384_218_379_56;

/// Σ weight · t e^{−t} with t = exp(u + lw) over the u nodes, on the vector units.
fn node_sum(us: &[f64], weights: &[f64], lw: f64) -> f64 {
    simd::sum_zip(
        us,
        weights,
        #[inline(always)]
        |u, w| {
            let t = math::exp(u + lw);
            w * t * math::exp(-t)
        },
    )
}

/// 1 − e^{−x} for 0 ≤ x ≤ ln 2, without cancellation, exp or division: x · P(x) with P the
/// Taylor series of (1 − e^{−x})/x = Σ (−x)^k/(k+1)! to k = 15 (the first term left out is
/// below 10⁻¹⁸ of P on the range, P ∈ [0.72, 1]). Within 2 ulp of std's −(−x).exp_m1() (`one_minus_exp_neg_within_2_ulp`).
#[inline(always)]
fn one_minus_exp_neg(x: f64) -> f64 {
    // 1/(k+1)! for k = 0 … 15.
    const C: [f64; 16] = [
        1.0,
        1.0 / 2.0,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 720.0,
        1.0 / 5040.0,
        1.0 / 40320.0,
        1.0 / 362880.0,
        1.0 / 3628800.0,
        1.0 / 39916800.0,
        1.0 / 479001600.0,
        1.0 / 6227020800.0,
        1.0 / 87178291200.0,
        1.0 / 1307674368000.0,
        1.0 / 20922789888000.0,
    ];
    // Estrin's scheme in y = −x (four levels deep instead of Horner's fifteen, so a vector
    // of lanes does not wait on one long chain): every partial sum is positive (the pairs
    // c_2i − c_2i+1·x are, for x < 1), so none cancels.
    let y = -x;
    let (y2, y4) = (y * y, (y * y) * (y * y));
    let y8 = y4 * y4;
    let p = |i: usize| C[2 * i] + C[2 * i + 1] * y;
    let q0 = p(0) + p(1) * y2;
    let q1 = p(2) + p(3) * y2;
    let q2 = p(4) + p(5) * y2;
    let q3 = p(6) + p(7) * y2;
    let r0 = q0 + q1 * y4;
    let r1 = q2 + q3 * y4;
    x * (r0 + r1 * y8)
}

/// ln(e^a + e^b), exact for −∞ operands.
fn log_add(a: f64, b: f64) -> f64 {
    if a == f64::NEG_INFINITY {
        return b;
    }
    if b == f64::NEG_INFINITY {
        return a;
    }
    let (hi, lo) = if a > b { (a, b) } else { (b, a) };
    hi + (lo - hi).exp().ln_1p()
}

/// The exact output density of SIR with target g, proposal p and M candidates.
#[derive(Debug, Clone)]
pub struct ExactDensity {
    target: Func,
    proposal: Proposal,
    m: u64,
    /// ln c, c the largest weight at the x nodes (−∞ when every weight is 0).
    ln_c: f64,
    /// E_p[ŵ] = E_p[w]/c.
    mu: f64,
    /// P(ŵ(X) = 0) under p.
    p0: f64,
    u_lo: f64,
    u_hi: f64,
    /// The u nodes by increasing u: u, and the quadrature weight times L(e^u)^{M−1}
    /// (apart, so that [`ExactDensity::eval`] sums them on the vector units).
    node_u: Vec<f64>,
    node_weight: Vec<f64>,
    /// e^u of the nodes, when every one is finite (else empty).
    node_s: Vec<f64>,
    /// Points where g was seen to be positive on the support of p, for the bin averages.
    hints: Vec<f64>,
}

impl ExactDensity {
    /// Prepares the density for `m` ≥ 1 candidates (cost independent of the points later
    /// evaluated). g must be finite and ≥ 0 on the support of p.
    pub fn new(target: &Func, proposal: &Proposal, m: u64) -> Result<ExactDensity> {
        ExactDensity::with_hints(target, proposal, m, &Control::new(), &[])
    }

    /// As [`ExactDensity::new`], returning [`CoreError::Cancelled`] soon after `control`
    /// is cancelled.
    pub fn new_cancellable(
        target: &Func,
        proposal: &Proposal,
        m: u64,
        control: &Control,
    ) -> Result<ExactDensity> {
        ExactDensity::with_hints(target, proposal, m, control, &[])
    }

    /// As [`ExactDensity::new_cancellable`], the x quadrature also refining towards `hints`
    /// (points where g is known to be positive, such as SIR outputs already drawn).
    pub fn with_hints(
        target: &Func,
        proposal: &Proposal,
        m: u64,
        control: &Control,
        hint_points: &[f64],
    ) -> Result<ExactDensity> {
        crate::core::limits::M.check(m)?;
        if let Some(reason) = proposal.too_narrow() {
            return Err(CoreError::Unresolved(Unresolved {
                part: Part::ExactDensity,
                reason,
            }));
        }
        let XNodes { q, ln_w, hints } = XNodes::new(target, proposal, control, hint_points)?;
        let ln_c = ln_w
            .iter()
            .zip(&q)
            .filter(|(_, qi)| **qi > 0.0)
            .map(|(l, _)| *l)
            .fold(f64::NEG_INFINITY, f64::max);
        let mut me = ExactDensity {
            target: target.clone(),
            proposal: proposal.clone(),
            m,
            ln_c,
            mu: 0.0,
            p0: 1.0,
            u_lo: 0.0,
            u_hi: 0.0,
            node_u: Vec::new(),
            node_weight: Vec::new(),
            node_s: Vec::new(),
            hints,
        };
        if ln_c == f64::NEG_INFINITY {
            // g = 0 on the support of p: every draw is a null sample.
            return Ok(me);
        }
        // (ln ŵ, q) of the nodes with positive weight, by increasing weight.
        let mut pos: Vec<(f64, f64)> = ln_w
            .iter()
            .zip(&q)
            .filter(|(l, qi)| **l > f64::NEG_INFINITY && **qi > 0.0)
            .map(|(l, qi)| (l - ln_c, *qi))
            .collect();
        pos.sort_by(|a, b| a.0.total_cmp(&b.0));
        // Summed from the zero-weight nodes (not 1 − Σ q_pos) so that it is exactly 0 when
        // g > 0 on the whole support.
        me.p0 = ln_w
            .iter()
            .zip(&q)
            .filter(|(l, qi)| **l == f64::NEG_INFINITY && **qi > 0.0)
            .map(|(_, qi)| *qi)
            .sum::<f64>()
            .min(1.0);
        me.mu = pos.iter().map(|(l, qi)| qi * l.exp()).sum();
        if m == 1 {
            return Ok(me);
        }
        let ln_w_min = pos.first().map(|p| p.0).unwrap_or(0.0);
        let mf = m as f64;
        me.u_lo = LOW.ln() - (1.0 + (mf - 1.0) * me.mu).ln();
        me.u_hi = (CUTOFF + 55.0).ln() - ln_w_min;
        let mut nodes = WeightSums::new(&pos).u_nodes(me.u_lo, me.u_hi, m, control)?;
        if me.p0 == 0.0 {
            // L decreases to 0: once L^{M−1} underflows it stays zero.
            if let Some(last) = nodes.iter().rposition(|n| n.power > 0.0) {
                nodes.truncate(last + 1);
            }
        }
        me.node_u = nodes.iter().map(|n| n.u).collect();
        me.node_weight = nodes.iter().map(|n| n.omega * n.power).collect();
        if nodes.last().is_none_or(|n| n.u < MAX_LN_S) {
            me.node_s = nodes.iter().map(|n| n.u.exp()).collect();
        }
        Ok(me)
    }

    /// Candidates per output.
    pub fn m(&self) -> u64 {
        self.m
    }

    /// E_p[w], the integral of g over the support of p (∞ if it exceeds f64's range).
    pub fn mean_weight(&self) -> f64 {
        if self.ln_c == f64::NEG_INFINITY {
            0.0
        } else {
            self.mu * self.ln_c.exp()
        }
    }

    /// Probability that a draw is a null sample (every weight zero): P(w = 0)^M.
    pub fn null_probability(&self) -> f64 {
        if self.ln_c == f64::NEG_INFINITY {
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
        if self.ln_c == f64::NEG_INFINITY {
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
        let w = (g / p).min(f64::MAX);
        if !(w > 0.0) {
            return 0.0;
        }
        let lw = w.ln() - self.ln_c;
        let mf = self.m as f64;
        let s_lo = self.u_lo.exp();
        let t_lo = (self.u_lo + lw).exp();
        // Below u_lo, L^{M−1} = 1 − (M−1)μs to 1e-10, and with s = t/ŵ(y) the piece is
        // ∫₀^{t_lo} e^{−t} dt − (M−1)μ s_lo · (1 − e^{−t_lo}(1 + t_lo))/t_lo, in closed form:
        // also when ŵ(y) is far above every weight at the x nodes (a proposal's tail), where
        // t_lo is large and the piece holds all the mass.
        let q = if t_lo < 1e-4 {
            t_lo * (0.5 - t_lo / 3.0)
        } else {
            -((-t_lo).exp_m1() + t_lo * (-t_lo).exp()) / t_lo
        };
        let mut integral = -(-t_lo).exp_m1() - (mf - 1.0) * self.mu * s_lo * q;
        // Beyond t = CUTOFF, t e^{−t} is 0 in f64.
        let k = self.node_u.partition_point(|&u| u + lw <= LN_CUTOFF);
        integral += if lw >= LINEAR_FROM && !self.node_s.is_empty() {
            // t = s · ŵ(y): one product a node instead of an exp.
            let wy = lw.exp();
            simd::sum_zip(
                &self.node_s[..k],
                &self.node_weight[..k],
                #[inline(always)]
                |s, w| {
                    let t = s * wy;
                    w * t * math::exp(-t)
                },
            )
        } else {
            node_sum(&self.node_u[..k], &self.node_weight[..k], lw)
        };
        if self.p0 > 0.0 {
            integral += self.p0.powf(mf - 1.0) * (-(self.u_hi + lw).exp()).exp();
        }
        mf * p * integral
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
        bin_averages(&|x| self.eval(x), lo, hi, bins, &breaks, &self.hints)
    }

    /// The number of u nodes behind the density (for the memory bound).
    pub fn nodes(&self) -> usize {
        self.node_u.len()
    }
}

/// The x quadrature's nodes over the proposal's support, as the finite-M density reads them.
struct XNodes {
    /// Each node's share of the proposal's mass: p · quadrature weight, normalised to sum 1.
    q: Vec<f64>,
    /// ln w at each node, w = g/p as the sampler computes it (−∞ where w = 0).
    ln_w: Vec<f64>,
    /// Points where g was seen to be positive on the support of p, for the bin averages.
    hints: Vec<f64>,
}

impl XNodes {
    /// Integrates p, g and p·[g > 0] adaptively over the support of p (refining towards the
    /// probe grid and `hint_points`) and takes q and ln w at the nodes. An error when g is
    /// not finite or negative where it is evaluated, when `control` is cancelled, or when
    /// the nodes miss the proposal's mass.
    fn new(
        target: &Func,
        proposal: &Proposal,
        control: &Control,
        hint_points: &[f64],
    ) -> Result<XNodes> {
        let (lo, hi) = proposal.support();
        let breaks = proposal.breakpoints();
        let hinted: Vec<(f64, [f64; 3])> = hints(target, lo, hi, PROBE_POINTS, hint_points)?
            .into_iter()
            .map(|(x, v)| {
                let p = proposal.pdf(x);
                (x, [p, v, if v > 0.0 { p } else { 0.0 }])
            })
            .collect();
        let bad = std::cell::Cell::new(None);
        // ∫p, ∫g and ∫p·[g > 0]: the last one places the ends of g's support (where the
        // null probability changes) as precisely as the first two place its mass.
        let f = |x: f64| {
            let p = proposal.pdf(x);
            let g = target.eval(x);
            if bad.get().is_none() && check_value(target, x, g).is_err() {
                bad.set(Some((x, g)));
            }
            let g = if p > 0.0 && g.is_finite() { g } else { 0.0 };
            [p, g, if g > 0.0 { p } else { 0.0 }]
        };
        let refined = adaptive(&f, &breaks, X_PANELS, MAX_ADAPTIVE_PANELS, X_TOL, &hinted);
        if let Some((x, v)) = bad.get() {
            check_value(target, x, v)?;
        }
        if control.is_cancelled() {
            return Err(CoreError::Cancelled);
        }
        let mut q = Vec::with_capacity(refined.nodes.len());
        let mut ln_w = Vec::with_capacity(refined.nodes.len());
        for &(x, wt) in &refined.nodes {
            let g = target.eval(x);
            check_value(target, x, g)?;
            let p = proposal.pdf(x);
            q.push(p * wt);
            let w = if p > 0.0 { (g / p).min(f64::MAX) } else { 0.0 };
            ln_w.push(w.ln());
        }
        let qsum: f64 = q.iter().sum();
        if !(qsum > 0.0 && qsum.is_finite()) {
            return Err(CoreError::Unresolved(Unresolved {
                part: Part::ExactDensity,
                reason: Reason::ProposalMassMissed,
            }));
        }
        q.iter_mut().for_each(|v| *v /= qsum);
        Ok(XNodes {
            q,
            ln_w,
            hints: positive_at(&hinted, 1),
        })
    }
}

/// The x nodes of positive weight, by increasing ŵ, with the sums behind
/// 1 − L(s) = Σ q (1 − e^{−sŵ}) over them (ŵ = w/c, c the largest weight).
struct WeightSums {
    /// ln ŵ of the nodes, increasing.
    lws: Vec<f64>,
    /// ŵ of the nodes (a normal number from `i_normal` on).
    wh: Vec<f64>,
    /// q of the nodes.
    qs: Vec<f64>,
    /// Σ q over the nodes.
    q_pos: f64,
    /// Prefix sums of q (one more than the nodes).
    qc: Vec<f64>,
    /// Prefix sums, in logs, of q ŵ, q ŵ², q ŵ³ for the Taylor part (as `qc`).
    la: [Vec<f64>; 3],
    /// The first node whose ŵ is a normal number (ln ŵ ≥ [`LINEAR_FROM`]).
    i_normal: usize,
    /// ln [`TAYLOR`], ln [`ONE_FROM`] and ln ln 2: where 1 − e^{−sŵ} changes formula.
    ln_taylor: f64,
    ln_one: f64,
    ln_ln2: f64,
}

impl WeightSums {
    /// The sums of `pos`, the (ln ŵ, q) of the nodes of positive weight by increasing ŵ.
    fn new(pos: &[(f64, f64)]) -> WeightSums {
        let q_pos: f64 = pos.iter().map(|p| p.1).sum();
        let n = pos.len();
        let mut qc = Vec::with_capacity(n + 1);
        let mut la = [
            Vec::with_capacity(n + 1),
            Vec::with_capacity(n + 1),
            Vec::with_capacity(n + 1),
        ];
        let (mut sq, mut s) = (0.0, [f64::NEG_INFINITY; 3]);
        for &(lw, qi) in pos {
            qc.push(sq);
            for k in 0..3 {
                la[k].push(s[k]);
                s[k] = log_add(s[k], qi.ln() + (k + 1) as f64 * lw);
            }
            sq += qi;
        }
        qc.push(sq);
        for k in 0..3 {
            la[k].push(s[k]);
        }
        // ŵ itself where it is a normal number: there s·ŵ is one product (s = e^u is finite
        // wherever such a ŵ is in the middle band), below it exp(u + ln ŵ).
        let wh: Vec<f64> = pos.iter().map(|p| p.0.exp()).collect();
        let (lws, qs): (Vec<f64>, Vec<f64>) = pos.iter().copied().unzip();
        let i_normal = pos.partition_point(|p| p.0 < LINEAR_FROM);
        WeightSums {
            lws,
            wh,
            qs,
            q_pos,
            qc,
            la,
            i_normal,
            ln_taylor: TAYLOR.ln(),
            ln_one: ONE_FROM.ln(),
            ln_ln2: 2f64.ln().ln(),
        }
    }

    /// 1 − L(e^u) = Σ q (1 − e^{−s ŵ}) with s = e^u: the Taylor part from the prefix sums,
    /// the nodes between it and the cutoff on the vector units (this is most of the
    /// preparation's time), and the nodes beyond, where the term is q, from `qc`.
    fn one_minus_l(&self, u: f64) -> f64 {
        let (la, qc, lws, qs, wh) = (&self.la, &self.qc, &self.lws, &self.qs, &self.wh);
        let i_lo = lws.partition_point(|&lw| u + lw < self.ln_taylor);
        let i_hi = lws.partition_point(|&lw| u + lw <= self.ln_one);
        let taylor = (u + la[0][i_lo]).exp() - 0.5 * (2.0 * u + la[1][i_lo]).exp()
            + (3.0 * u + la[2][i_lo]).exp() / 6.0;
        let split = self.i_normal.clamp(i_lo, i_hi);
        let tiny = simd::sum_zip(
            &lws[i_lo..split],
            &qs[i_lo..split],
            #[inline(always)]
            |lw, qi| -qi * math::exp_m1(-math::exp(u + lw)),
        );
        let s = u.exp();
        // Below s·ŵ = ln 2 by a polynomial, from there on 1 − e^{−sŵ} ≥ 1/2 has no
        // cancellation: one exp.
        let mid = split.max(lws.partition_point(|&lw| u + lw < self.ln_ln2));
        let mid = mid.min(i_hi);
        let normal = simd::sum_zip(
            &wh[split..mid],
            &qs[split..mid],
            #[inline(always)]
            |w, qi| qi * one_minus_exp_neg(s * w),
        ) + simd::sum_zip(
            &wh[mid..i_hi],
            &qs[mid..i_hi],
            #[inline(always)]
            |w, qi| qi * (1.0 - math::exp(-s * w)),
        );
        let top = self.q_pos - qc[i_hi];
        taylor + tiny + normal + top
    }

    /// The u nodes of ∫ t e^{−t} L^{M−1} du over [u_lo, u_hi] for `m` candidates: panels of
    /// width about [`U_PANEL`] with an order-[`U_ORDER`] rule each, L^{M−1} at every node
    /// (computed in parallel); [`CoreError::Cancelled`] soon after `control` is cancelled.
    fn u_nodes(&self, u_lo: f64, u_hi: f64, m: u64, control: &Control) -> Result<Vec<UNode>> {
        let mf = m as f64;
        let panels = ((u_hi - u_lo) / U_PANEL).ceil().max(1.0) as usize;
        let h = (u_hi - u_lo) / panels as f64;
        let rule = gauss_legendre(U_ORDER);
        let nodes: Option<Vec<UNode>> = (0..panels * U_ORDER)
            .into_par_iter()
            .map(|i| {
                if control.is_cancelled() {
                    return None;
                }
                let (panel, j) = (i / U_ORDER, i % U_ORDER);
                let (t, wt) = rule[j];
                let u = u_lo + h * (panel as f64 + 0.5 + 0.5 * t);
                let oml = self.one_minus_l(u).clamp(0.0, 1.0);
                let power = ((mf - 1.0) * (-oml).ln_1p()).exp();
                Some(UNode {
                    u,
                    omega: 0.5 * h * wt,
                    power,
                })
            })
            .collect();
        nodes.ok_or(CoreError::Cancelled)
    }
}

/// Above this many bins, exact bin averages are taken at the bin centres.
pub const FINE_BINS: usize = 4096;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::density::NormalizedTarget;
    use crate::core::domain::Domain;

    #[test]
    fn one_minus_exp_neg_within_2_ulp() {
        let mut worst = 0.0f64;
        for i in 0..=200_000 {
            let x = std::f64::consts::LN_2 * i as f64 / 200_000.0;
            let want = -(-x).exp_m1();
            let got = one_minus_exp_neg(x);
            if want > 0.0 {
                worst = worst.max((got - want).abs() / (f64::EPSILON * want));
            } else {
                assert_eq!(got, 0.0);
            }
        }
        for x in [1e-300f64, 1e-20, 1e-10, 1e-5] {
            let want = -(-x).exp_m1();
            worst = worst.max((one_minus_exp_neg(x) - want).abs() / (f64::EPSILON * want));
        }
        assert!(worst <= 2.0, "{worst} ulp");
    }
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
    fn a_proposal_tail_beyond_every_node_weighs_all_its_candidates() {
        // g = 1/4 on [0, 1e12] with p = N(0.1, 1): at y = 29 the weight g/p is ~10^180 times
        // the largest weight at the x nodes, so a candidate there always wins: p_M ≈ M·p.
        let d = Domain::new(0.0, 1e12).unwrap();
        let g = Func::parse("abs(-0.25)").unwrap();
        let p = Proposal::parse("gauss:0.1,1", d).unwrap();
        let e = ExactDensity::new(&g, &p, 2).unwrap();
        for y in [28.8, 29.4, 30.6, 35.0] {
            let v = e.eval(y);
            assert!(v.is_finite() && v >= 0.0, "p_2({y}) = {v}");
            assert!((v / (2.0 * p.pdf(y)) - 1.0).abs() < 1e-9, "p_2({y}) = {v}");
        }
        let bins = e.bin_averages(0.0, 1e12, 8);
        let mass: f64 = bins.iter().map(|v| v * 1.25e11).sum();
        assert!(bins.iter().all(|v| v.is_finite() && *v >= 0.0), "{bins:?}");
        assert!((mass - 1.0).abs() < 1e-6, "mass {mass}");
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

    /// p_2(y) = 2 ∫ p(x) g(y)/(g(y) p(x)/p(y)... ) in its one-dimensional form
    /// 2 g(y) ∫ p(x) / (w(y) + w(x)) dx, with the sampler's f64 weights.
    fn m2_direct(g: &Func, p: &Proposal, y: f64, panels: usize) -> f64 {
        let w = |x: f64| {
            let px = p.pdf(x);
            if px > 0.0 {
                (g.eval(x) / px).min(f64::MAX)
            } else {
                0.0
            }
        };
        let (lo, hi) = p.support();
        let wy = w(y);
        let pts = p.breakpoints();
        let nodes = crate::core::quadrature::composite(&pts, panels, 8);
        let s: f64 = nodes
            .iter()
            .map(|&(x, wt)| wt * p.pdf(x) / (wy + w(x)))
            .sum();
        let _ = (lo, hi);
        2.0 * g.eval(y) * s
    }

    /// The weights of these problems span more than f64's range (the earlier s quadrature
    /// needed 6 GB for them); the density stays bounded and matches the M = 2 integral.
    #[test]
    fn weights_beyond_f64_range() {
        let d = Domain::new(0.0, 1.0).unwrap();
        let cases = [
            ("x^400", "uniform", vec![0.2, 0.5, 0.9, 0.99]),
            ("exp(-740*x)", "uniform", vec![0.0, 0.1, 0.5, 0.95]),
            ("exp(-1/x)", "uniform", vec![0.05, 0.2, 0.7]),
            ("1", "gauss:0.5,0.001", vec![0.5, 0.501, 0.503, 0.51]),
        ];
        for (g, prop, ys) in cases {
            let g = Func::parse(g).unwrap();
            let p = Proposal::parse(prop, d).unwrap();
            for m in [2u64, 8, 1000] {
                let e = ExactDensity::new(&g, &p, m).unwrap();
                assert!(
                    e.nodes() < 30_000,
                    "{} M={m}: {} u nodes",
                    g.text(),
                    e.nodes()
                );
                let mass = integrate(|x| e.eval(x), 0.0, 1.0, 512, 8);
                assert!(
                    (mass - e.mass()).abs() < 1e-4,
                    "{} {prop} M={m}: mass {mass} vs {}",
                    g.text(),
                    e.mass()
                );
                if m == 2 {
                    for &y in &ys {
                        let (v, want) = (e.eval(y), m2_direct(&g, &p, y, 40_000));
                        assert!(
                            (v - want).abs() <= 1e-6 * want.abs().max(1e-3),
                            "{} {prop} y={y}: {v} vs {want}",
                            g.text()
                        );
                    }
                }
            }
        }
    }

    /// A spike of width 7e-8 that no node of the initial grid sees: the probe point at its
    /// centre makes the refinement find it.
    #[test]
    fn narrow_spike_is_found_not_refused() {
        let d = Domain::new(0.0, 1.0).unwrap();
        let g = Func::parse("exp(-(x-0.5)^2/1e-14)").unwrap();
        let t = NormalizedTarget::new(&g, d).unwrap();
        let want = (PI * 1e-14).sqrt();
        assert!(
            ((t.integral() - want) / want).abs() < 1e-8,
            "{}",
            t.integral()
        );
        let p = Proposal::parse("uniform", d).unwrap();
        let e = ExactDensity::new(&g, &p, 8).unwrap();
        // g > 0 in f64 where (x − 1/2)² < 745e-14: P(w > 0) = 2·√(745e-14).
        let pos = 2.0 * (745e-14f64).sqrt();
        let want_mass = 1.0 - (1.0 - pos).powi(8);
        assert!(
            ((e.mass() - want_mass) / want_mass).abs() < 1e-3,
            "{} vs {want_mass}",
            e.mass()
        );
    }

    #[test]
    fn what_cannot_be_resolved_says_so() {
        let d = Domain::new(0.0, 1.0).unwrap();
        let g = Func::parse("1").unwrap();
        let p = Proposal::parse("gauss:0.5,1e-300", d).unwrap();
        match ExactDensity::new(&g, &p, 4) {
            Err(CoreError::Unresolved(u)) => {
                assert_eq!(u.part, Part::ExactDensity);
                assert!(matches!(u.reason, Reason::ProposalTooNarrow { .. }), "{u}");
            }
            other => panic!("{other:?}"),
        }
        let zero = Func::parse("0").unwrap();
        match NormalizedTarget::new(&zero, d) {
            Err(CoreError::Unresolved(u)) => {
                assert!(matches!(u.reason, Reason::NoMass { .. }), "{u}")
            }
            other => panic!("{other:?}"),
        }
        // g = 0 on the support of p is not unresolved: every draw is a null sample.
        let e = ExactDensity::new(&zero, &Proposal::parse("uniform", d).unwrap(), 3).unwrap();
        assert_eq!((e.null_probability(), e.eval(0.3)), (1.0, 0.0));
    }
}
