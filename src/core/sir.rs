//! Sampling importance resampling: M candidates from p, weights w = g/p, one output.
//!
//! Two forms with the same output distribution: [`Sir::draw_batch`] keeps a block of weights
//! and selects with one uniform number by a prefix-sum search ([`select_batch`]);
//! [`Sir::draw_streaming`] feeds the candidates through a [`Reservoir`]. Either holds at
//! most [`BLOCK`] candidates, made and weighed a block at a time on the machine's widest
//! vector units ([`simd`]).

use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::error::{CoreError, Result};
use super::function::Func;
use super::limits;
use super::parallel::Control;
use super::proposal::Proposal;
use super::sampling::rng::Uniforms;
use pulp::{Simd, WithSimd};

use super::sampling::{Blocks, Reservoir, Total, select_batch, select_streaming};
use super::simd;

/// Which form of resampling to run. Written kebab-case in files (`batch`, `streaming`);
/// files written before that (`Batch`, `Streaming`) still load.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Weights in a buffer, one uniform number per output.
    #[default]
    #[serde(alias = "Batch")]
    Batch,
    /// Weighted reservoir, one uniform number per candidate, O(1) memory.
    #[serde(alias = "Streaming")]
    Streaming,
}

impl Method {
    /// Both forms, in the order the command line and the app list them.
    pub const ALL: [Method; 2] = [Method::Batch, Method::Streaming];

    /// The name on the command line, in files and in outputs.
    pub fn name(self) -> &'static str {
        match self {
            Method::Batch => "batch",
            Method::Streaming => "streaming",
        }
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One SIR output: the selected point (None for a null sample, when every weight was
/// zero), g there, and the mean candidate weight (1/M)Σw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Draw {
    pub y: Option<f64>,
    pub g_y: f64,
    pub mean_weight: f64,
}

impl Draw {
    /// A null sample.
    pub const NULL: Draw = Draw {
        y: None,
        g_y: 0.0,
        mean_weight: 0.0,
    };
}

pub use super::sampling::BLOCK;

/// The candidates of one block: points, proposal densities, targets, weights and the
/// prefix sums of the weights.
#[derive(Debug, Default, Clone)]
pub struct Scratch {
    pub(crate) us: Vec<f64>,
    /// The reservoir's uniform numbers of a streaming block (or the selection numbers of a
    /// group of batch draws).
    keep: Vec<f64>,
    /// A group of draws' uniform numbers as drawn (see [`Sir::draw_group`]).
    pairs: Vec<f64>,
    pub(crate) xs: Vec<f64>,
    pub(crate) ps: Vec<f64>,
    pub(crate) gs: Vec<f64>,
    pub(crate) ws: Vec<f64>,
    /// The weight totals of a group of batch draws, one per output.
    totals: Vec<Total>,
    eval: crate::core::function::EvalScratch,
}

impl Scratch {
    /// Points of the last block.
    pub fn xs(&self) -> &[f64] {
        &self.xs
    }

    /// p at the points of the last block.
    pub fn ps(&self) -> &[f64] {
        &self.ps
    }

    /// g at the points of the last block.
    pub fn gs(&self) -> &[f64] {
        &self.gs
    }

    /// Weights g/p of the last block.
    pub fn ws(&self) -> &[f64] {
        &self.ws
    }
}

/// A batch draw of one block (see [`Sir::draw_one_block`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlockDraw {
    /// The chosen candidate (None: every weight was 0).
    pub selected: Option<usize>,
    /// The uniform number that chose it.
    pub u: f64,
    /// Σw = sum · scale.
    pub sum: f64,
    pub scale: f64,
}

/// A resampler: target g, proposal p and M candidates per output.
#[derive(Debug, Clone)]
pub struct Sir<'a> {
    target: &'a Func,
    proposal: &'a Proposal,
    m: u64,
    /// Looked at every [`batch::CHECK_BLOCKS`] blocks of a draw with large M.
    control: Option<&'a Control>,
}

/// A resampler's candidates as [`Blocks`] for [`select_batch`].
struct SirBlocks<'s, 'a> {
    sir: &'s Sir<'a>,
    s: &'s mut Scratch,
}

impl Blocks for SirBlocks<'_, '_> {
    type Item = (f64, f64);
    const UNIFORMS: usize = 1;

    fn uniforms(&mut self) -> &mut Vec<f64> {
        &mut self.s.us
    }

    fn make(&mut self) -> Result<()> {
        self.sir.weigh(self.s)
    }

    fn weights(&self) -> &[f64] {
        &self.s.ws
    }

    fn item(&self, k: usize) -> ((f64, f64), f64) {
        ((self.s.xs[k], self.s.gs[k]), self.s.ws[k])
    }
}

impl<'a> Sir<'a> {
    /// A resampler drawing `m` candidates per output, within [`limits::M`].
    pub fn new(target: &'a Func, proposal: &'a Proposal, m: u64) -> Result<Self> {
        limits::M.check(m)?;
        Ok(Sir {
            target,
            proposal,
            m,
            control: None,
        })
    }

    /// The same resampler, stopping a draw with large M soon after `control` is cancelled
    /// ([`CoreError::Cancelled`]) or its deadline passes ([`CoreError::Deadline`]).
    pub fn with_control(mut self, control: &'a Control) -> Self {
        self.control = Some(control);
        self
    }

    /// Candidates per output.
    pub fn m(&self) -> u64 {
        self.m
    }

    /// w(x) = g(x)/p(x) and g(x). A point where p = 0 gets weight 0; NaN, ∞ or a negative
    /// value of g is an error naming x.
    #[inline]
    pub fn weight(&self, x: f64) -> Result<(f64, f64)> {
        let g = self.target.eval(x);
        if !valid(g) {
            return Err(self.bad_target(x, g));
        }
        Ok((weight(g, self.proposal.pdf(x)), g))
    }

    #[cold]
    fn bad_target(&self, x: f64, g: f64) -> CoreError {
        let what = format!("the target g = {}", self.target.text());
        if g < 0.0 {
            CoreError::Negative { what, x, value: g }
        } else {
            CoreError::NonFinite { what, x, value: g }
        }
    }

    /// Draws `n` ≤ [`BLOCK`] candidates into `s` (one uniform number each, in order) with
    /// their weights.
    pub fn block<R: Uniforms + ?Sized>(
        &self,
        rng: &mut R,
        n: usize,
        s: &mut Scratch,
    ) -> Result<()> {
        s.us.resize(n, 0.0);
        rng.fill_uniforms(&mut s.us);
        self.weigh(s)
    }

    /// The candidates at the uniform numbers `s.us`: points, p, g and weights, each a
    /// block loop on the widest vector units; the first point where g is negative, NaN or
    /// ∞ is an error naming it.
    fn weigh(&self, s: &mut Scratch) -> Result<()> {
        let n = s.us.len();
        s.xs.resize(n, 0.0);
        self.proposal.inverse_cdf_block(&s.us, &mut s.xs);
        s.gs.resize(n, 0.0);
        self.target.eval_block(&s.xs, &mut s.gs, &mut s.eval);
        s.ps.resize(n, 0.0);
        self.proposal.pdf_block(&s.xs, &mut s.ps);
        s.ws.resize(n, 0.0);
        // A closure (inlined into the vector loop), not the function item, on purpose.
        #[allow(clippy::redundant_closure)]
        simd::zip_map(
            &s.gs,
            &s.ps,
            &mut s.ws,
            #[inline(always)]
            |g, p| weight(g, p),
        );
        if !all_valid(&s.gs) {
            let j = s.gs.iter().position(|g| !valid(*g)).unwrap_or(0);
            return Err(self.bad_target(s.xs[j], s.gs[j]));
        }
        Ok(())
    }

    /// The batch draw for M ≤ [`BLOCK`], with what went into it: the candidates are left in
    /// `s`, the choice among them is returned with the uniform number that made it.
    pub fn draw_one_block<R: Uniforms + ?Sized>(
        &self,
        rng: &mut R,
        s: &mut Scratch,
    ) -> Result<BlockDraw> {
        let m = self.m as usize;
        if m > BLOCK {
            return Err(CoreError::parameter(
                "M",
                format!("a one-block draw holds at most {BLOCK} candidates, not {m}"),
            ));
        }
        self.block(rng, m, s)?;
        let u = rng.random::<f64>();
        let t = Total::of(&s.ws);
        Ok(BlockDraw {
            selected: t.pick(&s.ws, u),
            u,
            sum: t.sum,
            scale: t.scale,
        })
    }

    /// Outputs (`count` ≥ 1 of them) into `out` by `method`, with the same random numbers in
    /// the same order as one [`Sir::draw`] after another, so the same outputs. While `count`
    /// outputs' candidates fit in a block they are made and weighed together, which saves
    /// the per-block work of small M.
    pub fn draw_group<R: Uniforms + ?Sized>(
        &self,
        method: Method,
        rng: &mut R,
        s: &mut Scratch,
        count: usize,
        out: &mut Vec<Draw>,
    ) -> Result<()> {
        let m = self.m as usize;
        if count <= 1 || m.saturating_mul(count) > BLOCK {
            for _ in 0..count {
                out.push(self.draw(method, rng, s)?);
            }
            return Ok(());
        }
        s.us.resize(m * count, 0.0);
        s.keep.clear();
        // The same numbers in the same order as one draw after another, made in one call:
        // batch, M for the candidates and one to select; streaming, a (point, reservoir)
        // pair per candidate.
        match method {
            Method::Batch => {
                s.pairs.resize((m + 1) * count, 0.0);
                rng.fill_uniforms(&mut s.pairs);
                for (j, c) in s.pairs.chunks_exact(m + 1).enumerate() {
                    s.us[j * m..(j + 1) * m].copy_from_slice(&c[..m]);
                    s.keep.push(c[m]);
                }
            }
            Method::Streaming => {
                s.pairs.resize(2 * m * count, 0.0);
                rng.fill_uniforms(&mut s.pairs);
                for (u, p) in s.us.iter_mut().zip(s.pairs.chunks_exact(2)) {
                    *u = p[0];
                    s.keep.push(p[1]);
                }
            }
        }
        self.weigh(s)?;
        if method == Method::Batch {
            Total::of_each(&s.ws, m, &mut s.totals);
        }
        for j in 0..count {
            let seg = j * m..(j + 1) * m;
            out.push(match method {
                Method::Batch => {
                    let t = s.totals[j];
                    match t.pick(&s.ws[seg.clone()], s.keep[j]) {
                        Some(k) => Draw {
                            y: Some(s.xs[seg.start + k]),
                            g_y: s.gs[seg.start + k],
                            mean_weight: (t.sum / m as f64) * t.scale,
                        },
                        None => Draw::NULL,
                    }
                }
                Method::Streaming => {
                    let mut r = Reservoir::<(f64, f64)>::new();
                    let first = seg.start;
                    r.add_block(&s.ws[seg.clone()], &s.keep[seg], |j| {
                        (s.xs[first + j], s.gs[first + j])
                    });
                    let mean_weight = r.mean_weight();
                    match r.into_sample() {
                        Some((y, g_y)) => Draw {
                            y: Some(y),
                            g_y,
                            mean_weight,
                        },
                        None => Draw::NULL,
                    }
                }
            });
        }
        Ok(())
    }

    /// One output by batch selection: M candidates, one chosen with probability w/Σw, at
    /// most [`BLOCK`] held at once ([`select_batch`]).
    pub fn draw_batch<R: Uniforms + ?Sized>(&self, rng: &mut R, s: &mut Scratch) -> Result<Draw> {
        let sel = select_batch(&mut SirBlocks { sir: self, s }, self.m, rng, self.control)?;
        Ok(match sel.item {
            Some((y, g_y)) => Draw {
                y: Some(y),
                g_y,
                mean_weight: sel.mean_weight,
            },
            None => Draw::NULL,
        })
    }

    /// One output by streaming (reservoir) selection ([`select_streaming`]): the candidates
    /// are made and weighed a block at a time (two uniform numbers each, for the point and
    /// for the reservoir's choice, in that order), then offered to one reservoir in order.
    pub fn draw_streaming<R: Uniforms + ?Sized>(
        &self,
        rng: &mut R,
        s: &mut Scratch,
    ) -> Result<Draw> {
        self.stream(rng, s, BLOCK, |_, _, _, _| {})
    }

    /// [`Sir::draw_streaming`] `block` candidates at a time, with `observe(scratch,
    /// reservoir, picked, keep)` after each block: the block's candidates are in the scratch,
    /// `picked` is the one the reservoir took last, if it took one, and `keep` the block's
    /// reservoir numbers (the explainer streams one candidate a block).
    pub fn stream<R: Uniforms + ?Sized>(
        &self,
        rng: &mut R,
        s: &mut Scratch,
        block: usize,
        mut observe: impl FnMut(&Scratch, &Reservoir<(f64, f64)>, Option<usize>, &[f64]),
    ) -> Result<Draw> {
        let mut keep = std::mem::take(&mut s.keep);
        let mut blocks = SirBlocks { sir: self, s };
        let sel = select_streaming(
            &mut blocks,
            self.m,
            rng,
            self.control,
            &mut keep,
            block,
            |b, r, picked, keep| observe(b.s, r, picked, keep),
        );
        s.keep = keep;
        let sel = sel?;
        Ok(match sel.item {
            Some((y, g_y)) => Draw {
                y: Some(y),
                g_y,
                mean_weight: sel.mean_weight,
            },
            None => Draw::NULL,
        })
    }

    /// One output by the chosen method.
    #[inline]
    pub fn draw<R: Uniforms + ?Sized>(
        &self,
        method: Method,
        rng: &mut R,
        s: &mut Scratch,
    ) -> Result<Draw> {
        match method {
            Method::Batch => self.draw_batch(rng, s),
            Method::Streaming => self.draw_streaming(rng, s),
        }
    }
}

/// Outputs one at a time, made [`Sir::draw_group`] by group: the loops of sampling and
/// estimation take their outputs from here.
#[derive(Debug, Default)]
pub struct Draws {
    scratch: Scratch,
    queue: Vec<Draw>,
    next: usize,
}

impl Draws {
    /// Outputs at most in the chunk: how many outputs' candidates fit in a block.
    fn group(sir: &Sir, left: u64) -> usize {
        let per = (BLOCK as u64 / sir.m.max(1)).max(1);
        per.min(left.max(1)) as usize
    }

    /// The next output of `sir` by `method`; `left` ≥ 1 is how many the caller still wants
    /// from `rng` (a group never draws beyond it).
    #[inline]
    pub fn next<R: Uniforms + ?Sized>(
        &mut self,
        sir: &Sir,
        method: Method,
        rng: &mut R,
        left: u64,
    ) -> Result<Draw> {
        if self.next == self.queue.len() {
            self.queue.clear();
            self.next = 0;
            let count = Draws::group(sir, left);
            sir.draw_group(method, rng, &mut self.scratch, count, &mut self.queue)?;
        }
        let d = self.queue[self.next];
        self.next += 1;
        Ok(d)
    }
}

/// Whether a target value can be resampled: finite and ≥ 0.
#[inline(always)]
fn valid(g: f64) -> bool {
    g >= 0.0 && g.is_finite()
}

/// Whether every value of a block is [`valid`] (a vectorised test).
#[inline(always)]
fn all_valid(gs: &[f64]) -> bool {
    struct All<'a>(&'a [f64]);
    impl WithSimd for All<'_> {
        type Output = bool;
        #[inline(always)]
        fn with_simd<S: Simd>(self, _: S) -> bool {
            self.0.iter().fold(true, |ok, g| ok & valid(*g))
        }
    }
    simd::dispatch(All(gs))
}

/// The resampling weight g/p of a valid g: 0 where p = 0, f64::MAX where g/p overflows.
#[inline(always)]
pub(crate) fn weight(g: f64, p: f64) -> f64 {
    let w = g / p;
    if p > 0.0 {
        if w.is_finite() { w } else { f64::MAX }
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::domain::Domain;
    use crate::core::sampling::rng::chunk_rng;
    use crate::core::simd::{Level, with_level};

    /// Outputs made by groups are the outputs made one at a time, bit for bit.
    #[test]
    fn groups_give_the_outputs_of_single_draws() {
        let d = Domain::new(0.0, 1.5).unwrap();
        let g = Func::parse("cos(x)+sin(6*x)^4").unwrap();
        let p = Proposal::parse("gauss:0.7,0.4", d).unwrap();
        for m in [1, 2, 5, 32, 300, 1024, 3000] {
            let sir = Sir::new(&g, &p, m).unwrap();
            for method in [Method::Batch, Method::Streaming] {
                let mut rng = chunk_rng(5, m);
                let mut s = Scratch::default();
                let one: Vec<Draw> = (0..50)
                    .map(|_| sir.draw(method, &mut rng, &mut s).unwrap())
                    .collect();
                let mut rng = chunk_rng(5, m);
                let mut draws = Draws::default();
                let grouped: Vec<Draw> = (0..50u64)
                    .map(|i| draws.next(&sir, method, &mut rng, 50 - i).unwrap())
                    .collect();
                assert_eq!(one, grouped, "M = {m}, {method:?}");
            }
        }
    }

    /// A seed gives the same outputs bit for bit at every vector level, batch and streaming,
    /// for a built-in target, a user expression and a Gaussian proposal (so the statistical
    /// tests, run at the widest level, hold for the others).
    #[test]
    fn every_vector_level_gives_the_same_outputs() {
        let d = Domain::new(-1.5, 1.5).unwrap();
        for (g, p, m) in [
            ("cos(x)+sin(6*x)^4", "uniform", 32),
            ("exp(-x^2)*cos(3*x)^2+0.1", "gauss:0.3,0.7", 2000),
            ("(x+1.5)^2.5*ln(x+3)", "linear", 7),
        ] {
            let g = Func::parse(g).unwrap();
            let p = Proposal::parse(p, d).unwrap();
            let sir = Sir::new(&g, &p, m).unwrap();
            let outputs = |level: Level| {
                with_level(level, || {
                    let mut rng = chunk_rng(11, 2);
                    let mut s = Scratch::default();
                    (0..200)
                        .flat_map(|_| {
                            let b = sir.draw_batch(&mut rng, &mut s).unwrap();
                            let st = sir.draw_streaming(&mut rng, &mut s).unwrap();
                            [b, st]
                        })
                        .map(|d| (d.y.map(f64::to_bits), d.mean_weight.to_bits()))
                        .collect::<Vec<_>>()
                })
            };
            let want = outputs(Level::Baseline);
            for level in Level::available_levels() {
                assert_eq!(outputs(level), want, "{} at {level}", g.text());
            }
        }
    }

    #[test]
    fn zero_pdf_candidate_gets_zero_weight() {
        let d = Domain::new(0.0, 2.0).unwrap();
        let p = Proposal::parse("linear", d).unwrap();
        let g = Func::parse("x*sin(x)").unwrap();
        let s = Sir::new(&g, &p, 4).unwrap();
        let (w, gx) = s.weight(0.0).unwrap();
        assert_eq!((w, gx), (0.0, 0.0));
        let g2 = Func::parse("1").unwrap();
        let s2 = Sir::new(&g2, &p, 4).unwrap();
        assert_eq!(s2.weight(0.0).unwrap().0, 0.0);
    }

    #[test]
    fn all_zero_is_null() {
        let d = Domain::new(0.0, 1.0).unwrap();
        let p = Proposal::parse("uniform", d).unwrap();
        let g = Func::parse("0").unwrap();
        let s = Sir::new(&g, &p, 5).unwrap();
        let mut rng = chunk_rng(1, 1);
        let mut scratch = Scratch::default();
        for method in [Method::Batch, Method::Streaming] {
            let dr = s.draw(method, &mut rng, &mut scratch).unwrap();
            assert_eq!(dr.y, None);
            assert_eq!(dr.mean_weight, 0.0);
        }
    }

    #[test]
    fn huge_and_tiny_weights_select_correctly() {
        // g = 1e300 on [0, 0.5), 1e-300 on [0.5, 1]: a sample from the upper half has
        // probability ~1e-600 per candidate; every output must land in the lower half,
        // and the sum of M = 64 weights of 1e300 (6.4e301) and the batch rescaling work.
        let d = Domain::new(0.0, 1.0).unwrap();
        let p = Proposal::parse("uniform", d).unwrap();
        let g = Func::from_fn("step", |x| if x < 0.5 { 1e300 } else { 1e-300 });
        let big = Func::from_fn("big", |x| if x < 0.5 { f64::MAX } else { 1e-300 });
        for g in [&g, &big] {
            let s = Sir::new(g, &p, 64).unwrap();
            let mut rng = chunk_rng(3, 3);
            let mut scratch = Scratch::default();
            for method in [Method::Batch, Method::Streaming] {
                for _ in 0..200 {
                    let dr = s.draw(method, &mut rng, &mut scratch).unwrap();
                    let y = dr.y.unwrap();
                    assert!(y < 0.5, "{method:?} {y}");
                    assert!(dr.mean_weight.is_finite() && dr.mean_weight > 0.0);
                }
            }
        }
        // Only tiny weights: still a proper selection, no underflow to a null sample.
        let tiny = Func::from_fn("tiny", |x| 1e-300 * (1.0 + x));
        let s = Sir::new(&tiny, &p, 8).unwrap();
        let mut rng = chunk_rng(3, 4);
        let mut scratch = Scratch::default();
        for method in [Method::Batch, Method::Streaming] {
            let dr = s.draw(method, &mut rng, &mut scratch).unwrap();
            assert!(dr.y.is_some());
            assert!(dr.mean_weight > 1e-301);
        }
    }

    #[test]
    fn nan_target_is_an_error_with_x() {
        let d = Domain::new(0.0, 1.0).unwrap();
        let p = Proposal::parse("uniform", d).unwrap();
        let g = Func::from_fn("nan above 0.5", |x| if x > 0.5 { f64::NAN } else { 1.0 });
        let s = Sir::new(&g, &p, 16).unwrap();
        let mut rng = chunk_rng(3, 5);
        let mut scratch = Scratch::default();
        let mut saw = false;
        for _ in 0..10 {
            if let Err(CoreError::NonFinite { x, .. }) = s.draw_streaming(&mut rng, &mut scratch) {
                assert!(x > 0.5);
                saw = true;
            }
            if let Err(CoreError::NonFinite { x, .. }) = s.draw_batch(&mut rng, &mut scratch) {
                assert!(x > 0.5);
                saw = true;
            }
        }
        assert!(saw);
    }

    #[test]
    fn m_zero_rejected() {
        let d = Domain::new(0.0, 1.0).unwrap();
        let p = Proposal::parse("uniform", d).unwrap();
        let g = Func::parse("1").unwrap();
        assert!(Sir::new(&g, &p, 0).is_err());
    }
}
