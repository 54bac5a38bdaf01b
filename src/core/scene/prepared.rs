//! A scene prepared for sampling and the samples of IS and RIS (batch and streaming).
//!
//! A candidate is a light drawn with probability ∝ power (alias table) and a uniform point
//! y on it: density p(y) = L_e / Φ in the length measure, Φ = Σ power. Its target is the
//! unshadowed contribution g = ρ/2 · L_e · G(x, y), so its weight w = g/p = ρ/2 · Φ · G.
//! IS returns V(y) · w; RIS draws M candidates, selects one ∝ w and returns
//! V(y) · (1/M) Σ w. A candidate with w = 0 (facing away, below the horizon) needs no shadow
//! ray, nor does a RIS sample whose candidates all have w = 0 (a null sample).
//!
//! Within a pass, outputs are numbered pixel-major (output j is sample j mod spp of pixel
//! j / spp) and run in reproducible chunks ([`parallel::run_chunks`]), so an image depends
//! only on the seed and the pass sizes. A candidate consumes two uniform numbers (light,
//! then position on it); IS consumes one more per sample, the selection number of a
//! one-candidate batch draw, so RIS with M = 1 reproduces IS sample for sample.

use std::sync::Arc;

use pulp::{Simd, WithSimd};
use rand::RngExt;

use super::Scene;
use super::geometry::{Occluders, Point, RECEIVER_NORMAL, geometry};
use super::restir::{Rays, estimate};
use crate::core::error::{CoreError, Result};
use crate::core::estimators::Estimator;
use crate::core::limits;
use crate::core::parallel::{self, Control, Ticker, Uniforms};
use crate::core::sampling::batch::look;
use crate::core::sampling::{AliasTable, BLOCK, Blocks, Moments, Reservoir, select_batch};
use crate::core::simd;

/// An emitter laid out for sampling.
#[derive(Debug, Clone, Copy)]
pub(super) struct Light {
    a: Point,
    d: Point,
    pub(super) normal: Point,
    /// ρ/2 · L_e: the unshadowed contribution of a point y on it is this × G(x, y).
    pub(super) scale: f64,
    /// The length of the emitter.
    length: f64,
    /// The power proposal's density on it, L_e / Φ.
    density: f64,
}

impl Light {
    /// The point at place t ∈ [0, 1] along the emitter.
    #[inline(always)]
    fn point(&self, t: f64) -> Point {
        [self.a[0] + t * self.d[0], self.a[1] + t * self.d[1]]
    }

    /// The unshadowed contribution ρ/2 · L_e · G(x, y) of its point y to receiver point x.
    #[inline(always)]
    fn target(&self, x: Point, y: Point) -> f64 {
        self.scale * geometry(x, RECEIVER_NORMAL, y, self.normal)
    }
}

/// One candidate: an emitter point, w = g/p (g the unshadowed contribution).
#[derive(Debug, Clone, Copy)]
struct Candidate {
    y: Point,
    w: f64,
}

/// Counters of a pass.
#[derive(Debug, Clone, Default)]
pub(super) struct Tally {
    pub(super) shadow_tests: u64,
    pub(super) occluder_tests: u64,
    pub(super) candidates: u64,
    pub(super) nulls: u64,
}

impl Tally {
    pub(super) fn add(&mut self, o: &Tally) {
        self.shadow_tests += o.shadow_tests;
        self.occluder_tests += o.occluder_tests;
        self.candidates += o.candidates;
        self.nulls += o.nulls;
    }
}

/// What one chunk yields: moments of the pixels it touched, in order, and its counters.
#[derive(Debug, Default)]
struct ChunkOut {
    pixels: Vec<(usize, Moments)>,
    tally: Tally,
}

/// Buffers of one block of RIS candidates.
#[derive(Debug, Default)]
pub(super) struct Scratch {
    /// Uniform numbers as drawn.
    us: Vec<f64>,
    /// Two per candidate (light, point on it), in order.
    pairs: Vec<f64>,
    /// The reservoir's numbers of a streaming block.
    keep: Vec<f64>,
    picks: Vec<u32>,
    ys: Vec<Point>,
    ws: Vec<f64>,
}

/// The RIS candidates of receiver point `x` as [`Blocks`] for [`select_batch`]: an item is
/// the point, the index of its light and its place t ∈ [0, 1) along the light. With a
/// `guide` (a [`super::restir`] visibility cache's row for x) each weight is multiplied by
/// the guide's estimate of the candidate's visibility, and with the guide's learned
/// proposal the candidates come from it (mixed with the power proposal).
pub(super) struct SceneBlocks<'a> {
    pub(super) prepared: &'a Prepared,
    pub(super) x: Point,
    pub(super) s: &'a mut Scratch,
    pub(super) guide: Option<Guide<'a>>,
}

/// Estimated visibilities of the lights from one receiver point: a visibility cache's rays
/// from the point's pixel and from its tile into `bins` cells per light, light-major.
#[derive(Debug, Clone, Copy)]
pub(super) struct Guide<'a> {
    pub(super) own: &'a [Rays],
    pub(super) tile: &'a [Rays],
    pub(super) bins: usize,
    /// A proposal over the cells, learned with the estimates (see [`super::restir`]).
    pub(super) proposal: Option<&'a AliasTable>,
}

/// The share of the candidates that a learned proposal leaves to the power proposal, whose
/// density is positive wherever the target is: it keeps the mixture's support and bounds
/// the weights where the learned proposal is poor. The learned proposal's floor already
/// draws every cell whose centre has p̂ > 0, so the share can be small: at M = 1 on
/// many-lights 0.1 had 10–16 % less error than 0.25 over three seeds (0.05 was within the
/// noise of 0.1).
pub(super) const DEFENSIVE: f64 = 0.1;

impl Guide<'_> {
    /// The cell of place t on `light`.
    #[inline]
    pub(super) fn cell(bins: usize, light: u32, t: f64) -> usize {
        light as usize * bins + ((t * bins as f64) as usize).min(bins - 1)
    }

    /// The estimated visibility of cell `cell`.
    #[inline]
    pub(super) fn est(&self, cell: usize) -> f64 {
        estimate(self.own, self.tile, self.bins, cell)
    }

    /// The estimated visibility of place t on `light`.
    #[inline]
    pub(super) fn at(&self, light: u32, t: f64) -> f64 {
        self.est(Self::cell(self.bins, light, t))
    }
}

impl Blocks for SceneBlocks<'_> {
    type Item = (Point, u32, f64);

    fn draw<R: Uniforms + ?Sized>(&mut self, rng: &mut R, n: usize) -> Result<()> {
        self.s.pairs.resize(2 * n, 0.0);
        rng.fill_uniforms(&mut self.s.pairs);
        if let Some(g) = self.guide
            && let Some(table) = g.proposal
        {
            self.prepared.learned_candidates(self.x, self.s, g, table);
            return Ok(());
        }
        self.prepared.candidates(self.x, self.s);
        if let Some(g) = self.guide {
            let s = &mut *self.s;
            for (j, w) in s.ws.iter_mut().enumerate() {
                *w *= g.at(s.picks[j], s.pairs[2 * j + 1]);
            }
        }
        Ok(())
    }

    fn weights(&self) -> &[f64] {
        &self.s.ws
    }

    fn item(&self, k: usize) -> ((Point, u32, f64), f64) {
        (
            (self.s.ys[k], self.s.picks[k], self.s.pairs[2 * k + 1]),
            self.s.ws[k],
        )
    }
}

/// A scene prepared for sampling: the lights of positive power, their alias table and the
/// occluders, built once and shared by every pass.
#[derive(Debug)]
pub struct Prepared {
    scene: Scene,
    pub(super) lights: Vec<Light>,
    table: AliasTable,
    /// ρ/2 · Σ power: a candidate's weight is w = g/p = (ρ/2 L_e G)/(L_e / Σ power) =
    /// this × G.
    weight_scale: f64,
    occluders: Occluders,
}

impl Prepared {
    /// Validates and prepares `scene`.
    pub fn new(scene: &Scene) -> Result<Arc<Prepared>> {
        scene.validate()?;
        let lit: Vec<_> = scene.emitters.iter().filter(|e| e.power() > 0.0).collect();
        let powers: Vec<f64> = lit.iter().map(|e| e.power()).collect();
        let lights = lit
            .iter()
            .map(|e| Light {
                a: e.segment.a,
                d: e.segment.direction(),
                normal: e.segment.normal(),
                scale: 0.5 * scene.albedo * e.radiance,
                length: e.segment.length(),
                density: e.radiance / powers.iter().sum::<f64>(),
            })
            .collect();
        Ok(Arc::new(Prepared {
            scene: scene.clone(),
            lights,
            table: AliasTable::new(&powers),
            weight_scale: 0.5 * scene.albedo * powers.iter().sum::<f64>(),
            occluders: Occluders::new(&scene.occluders),
        }))
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// One IS candidate for receiver point x (two uniform numbers: the light, the point on
    /// it). Its density in the length measure is p = L_e / Σ power.
    #[inline]
    fn candidate<R: Uniforms + ?Sized>(&self, x: Point, rng: &mut R) -> Candidate {
        let light = &self.lights[self.table.pick(rng.random::<f64>())];
        let t = rng.random::<f64>();
        let y = light.point(t);
        let w = self.weight_scale * geometry(x, RECEIVER_NORMAL, y, light.normal);
        Candidate { y, w }
    }

    /// The candidates at the uniform pairs `s.pairs` (as [`Prepared::candidate`] makes them
    /// from the same numbers, the same values) into `s.ys` and `s.ws`: the lights picked,
    /// then points and weights in one loop on the widest vector units.
    fn candidates(&self, x: Point, s: &mut Scratch) {
        let n = s.pairs.len() / 2;
        s.picks.clear();
        s.picks.extend(
            s.pairs
                .chunks_exact(2)
                .map(|p| self.table.pick(p[0]) as u32),
        );
        s.ys.resize(n, [0.0; 2]);
        s.ws.resize(n, 0.0);
        struct Make<'a> {
            p: &'a Prepared,
            x: Point,
            pairs: &'a [f64],
            picks: &'a [u32],
            ys: &'a mut [Point],
            ws: &'a mut [f64],
        }
        impl WithSimd for Make<'_> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: Simd>(self, _: S) {
                let n = self.ws.len();
                let (picks, ys, ws) = (&self.picks[..n], &mut self.ys[..n], &mut self.ws[..n]);
                let pairs = &self.pairs[..2 * n];
                for j in 0..n {
                    let light = &self.p.lights[picks[j] as usize];
                    let t = pairs[2 * j + 1];
                    let y = light.point(t);
                    ys[j] = y;
                    ws[j] =
                        self.p.weight_scale * geometry(self.x, RECEIVER_NORMAL, y, light.normal);
                }
            }
        }
        simd::dispatch(Make {
            p: self,
            x,
            pairs: &s.pairs,
            picks: &s.picks,
            ys: &mut s.ys,
            ws: &mut s.ws,
        });
    }

    /// The candidates at the uniform pairs `s.pairs` from the mixture of the power proposal
    /// (share [`DEFENSIVE`]) and the learned proposal `table` over the guide's cells (a cell,
    /// then a uniform place in it). A candidate's place t is written back into its pair, and
    /// its weight is the guided target p̂ · Ṽ over the mixture's density at y,
    /// DEFENSIVE · L_e/Φ + (1 − DEFENSIVE) · P(cell) · bins / length.
    fn learned_candidates(&self, x: Point, s: &mut Scratch, g: Guide<'_>, table: &AliasTable) {
        let n = s.pairs.len() / 2;
        s.picks.resize(n, 0);
        s.ys.resize(n, [0.0; 2]);
        s.ws.resize(n, 0.0);
        let bins = g.bins;
        for j in 0..n {
            let (u, v) = (s.pairs[2 * j], s.pairs[2 * j + 1]);
            let (light, t, drawn) = if u < DEFENSIVE {
                (self.table.pick(u / DEFENSIVE), v, None)
            } else {
                let (c, pc) = table.pick_with_probability((u - DEFENSIVE) / (1.0 - DEFENSIVE));
                let t = ((c % bins) as f64 + v) / bins as f64;
                (c / bins, t.min(1.0), Some((c, pc)))
            };
            let l = &self.lights[light];
            let y = l.point(t);
            let cell = Guide::cell(bins, light as u32, t);
            // The drawn cell's probability came with it, unless rounding moved t out of it.
            let pc = match drawn {
                Some((c, pc)) if c == cell => pc,
                _ => table.probability(cell),
            };
            let density = DEFENSIVE * l.density + (1.0 - DEFENSIVE) * pc * bins as f64 / l.length;
            let target = l.target(x, y) * g.est(cell);
            s.picks[j] = light as u32;
            s.pairs[2 * j + 1] = t;
            s.ys[j] = y;
            s.ws[j] = if target > 0.0 { target / density } else { 0.0 };
        }
    }

    /// The weights of a learned proposal at receiver point x from its pixel's guide into
    /// `out`: each cell's estimate × the unshadowed target at its centre × its length, about
    /// the cell's share of the shadowed integrand.
    pub(super) fn cell_weights(&self, x: Point, g: Guide<'_>, out: &mut Vec<f64>) {
        out.clear();
        let bins = g.bins;
        for (li, l) in self.lights.iter().enumerate() {
            let length = l.length / bins as f64;
            for b in 0..bins {
                let t = (b as f64 + 0.5) / bins as f64;
                let e = g.est(li * bins + b);
                out.push(e * l.scale * geometry(x, RECEIVER_NORMAL, l.point(t), l.normal) * length);
            }
        }
    }

    /// The target of RIS at receiver point x: the unshadowed contribution ρ/2 · L_e · G of
    /// point y on light `light`.
    #[inline]
    pub(super) fn target(&self, x: Point, y: Point, light: u32) -> f64 {
        let l = &self.lights[light as usize];
        l.target(x, y)
    }

    #[inline]
    pub(super) fn visible(&self, x: Point, y: Point, tally: &mut Tally) -> bool {
        let (visible, tests) = self.occluders.visible(x, y);
        tally.shadow_tests += 1;
        tally.occluder_tests += tests;
        visible
    }

    #[cold]
    pub(super) fn overflow(&self, pixel: usize, x: Point, value: f64) -> CoreError {
        CoreError::NonFinite {
            what: format!(
                "the contribution to pixel {pixel} of scene `{}`",
                self.scene.name
            ),
            x: x[0],
            value,
        }
    }

    /// One sample of L_o(x); `control` is looked at during a sample with many candidates.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn sample<R: Uniforms + ?Sized>(
        &self,
        method: Estimator,
        m: u64,
        x: Point,
        rng: &mut R,
        s: &mut Scratch,
        tally: &mut Tally,
        control: &Control,
    ) -> Result<f64> {
        Ok(match method {
            Estimator::Ris => {
                let sel = select_batch(
                    &mut SceneBlocks {
                        prepared: self,
                        x,
                        s,
                        guide: None,
                    },
                    m,
                    rng,
                    Some(control),
                )?;
                tally.candidates += m;
                match sel.item {
                    Some((y, _, _)) if self.visible(x, y, tally) => sel.mean_weight,
                    Some(_) => 0.0,
                    None => {
                        tally.nulls += 1;
                        0.0
                    }
                }
            }
            Estimator::StreamingRis => {
                // Three numbers per candidate, in order: the light, the point, the reservoir's.
                let mut r = Reservoir::<Point>::new();
                let (mut left, mut blocks) = (m, 0u64);
                while left > 0 {
                    blocks += 1;
                    look(Some(control), blocks)?;
                    let n = left.min(BLOCK as u64) as usize;
                    left -= n as u64;
                    s.us.resize(3 * n, 0.0);
                    rng.fill_uniforms(&mut s.us);
                    s.pairs.clear();
                    s.keep.clear();
                    for c in s.us.chunks_exact(3) {
                        s.pairs.extend_from_slice(&c[..2]);
                        s.keep.push(c[2]);
                    }
                    self.candidates(x, s);
                    let ys = &s.ys;
                    r.add_block(&s.ws, &s.keep, |j| ys[j]);
                }
                tally.candidates += m;
                match r.sample() {
                    Some(&y) => {
                        if self.visible(x, y, tally) {
                            r.mean_weight()
                        } else {
                            0.0
                        }
                    }
                    None => {
                        tally.nulls += 1;
                        0.0
                    }
                }
            }
            // IS (and nothing else reaches here: `check` refuses uniform sampling).
            _ => {
                let c = self.candidate(x, rng);
                // The selection number of a one-candidate batch draw (stream alignment).
                let _ = rng.random::<f64>();
                tally.candidates += 1;
                if c.w > 0.0 && self.visible(x, c.y, tally) {
                    c.w
                } else {
                    0.0
                }
            }
        })
    }

    /// Outputs [first, first + count) of a pass with `spp` samples per pixel.
    #[allow(clippy::too_many_arguments)]
    fn chunk<R: Uniforms + ?Sized>(
        &self,
        method: Estimator,
        m: u64,
        spp: u64,
        pixels: usize,
        first: u64,
        count: u64,
        rng: &mut R,
        control: &Control,
    ) -> Result<ChunkOut> {
        let mut out = ChunkOut::default();
        let mut scratch = Scratch::default();
        let mut current: Option<(usize, Moments)> = None;
        let mut ticker = Ticker::default();
        for j in first..first + count {
            // A pass is whole or nothing: the deadline ends it like a cancellation.
            if ticker.tick(control, j - first)? {
                return Err(CoreError::Deadline);
            }
            let pixel = (j / spp) as usize;
            let x = Scene::pixel_centre(pixel, pixels);
            let c = self.sample(method, m, x, rng, &mut scratch, &mut out.tally, control)?;
            if !c.is_finite() {
                return Err(self.overflow(pixel, x, c));
            }
            match &mut current {
                Some((p, mo)) if *p == pixel => mo.add(c),
                _ => {
                    if let Some(done) = current.take() {
                        out.pixels.push(done);
                    }
                    let mut mo = Moments::default();
                    mo.add(c);
                    current = Some((pixel, mo));
                }
            }
        }
        out.pixels.extend(current);
        ticker.finish(control, count);
        Ok(out)
    }

    /// One pass of `spp` samples per pixel, folded into `moments` and `tally` only when it is
    /// whole: a pass cut by the control's deadline is [`CoreError::Deadline`] and leaves them
    /// as they were.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn pass(
        &self,
        method: Estimator,
        m: u64,
        spp: u64,
        seed: u64,
        control: &Control,
        moments: &mut [Moments],
        tally: &mut Tally,
    ) -> Result<()> {
        let pixels = moments.len();
        let n = limits::SCENE_SAMPLES.check((pixels as u64).saturating_mul(spp))?;
        let mut acc = (vec![Moments::default(); pixels], Tally::default(), 0u64);
        parallel::run_chunks(
            n,
            seed,
            control,
            &mut acc,
            |rng, k, count| {
                self.chunk(
                    method,
                    m,
                    spp,
                    pixels,
                    k * parallel::CHUNK,
                    count,
                    rng,
                    control,
                )
                .map(|out| (out, count))
            },
            |(moments, tally, done), (r, count): (ChunkOut, u64)| {
                for (p, mo) in &r.pixels {
                    moments[*p].merge(mo);
                }
                tally.add(&r.tally);
                *done += count;
            },
            |_, _| {},
        )?;
        let (pass, pass_tally, done) = acc;
        if done < n {
            return Err(CoreError::Deadline);
        }
        for (mo, p) in moments.iter_mut().zip(&pass) {
            mo.merge(p);
        }
        tally.add(&pass_tally);
        Ok(())
    }
}
