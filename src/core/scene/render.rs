//! The one progressive renderer of the receiver's outgoing radiance: importance sampling of
//! the lights by power, and RIS towards the unshadowed contribution (batch and streaming).
//!
//! A candidate is a light drawn with probability ∝ power (alias table) and a uniform point
//! y on it: density p(y) = L_e / Φ in the length measure, Φ = Σ power. Its target is the
//! unshadowed contribution g = ρ/2 · L_e · G(x, y), so its weight w = g/p = ρ/2 · Φ · G.
//! IS returns V(y) · w; RIS draws M candidates, selects one ∝ w and returns
//! V(y) · (1/M) Σ w. A candidate with w = 0 (facing away, below the horizon) needs no shadow
//! ray, nor does a RIS sample whose candidates all have w = 0 (a null sample).
//!
//! A [`Renderer`] holds the scene prepared once ([`Prepared`]: lights, alias table,
//! occluders) and accumulates passes into per-pixel moments: pass k uses the seed
//! [`pass_seed`]`(seed, k)`, and the pass sizes follow one rule ([`Renderer::next_pass`]:
//! 1, then doubling the samples so far, the last pass sized to what is left of the goal).
//! The command line, the app's worker and the sweeps all render through it, so the same
//! settings give the same image everywhere.
//!
//! Within a pass, outputs are numbered pixel-major (output j is sample j mod spp of pixel
//! j / spp) and run in reproducible chunks ([`parallel::run_chunks`]), so an image depends
//! only on the seed and the pass sizes. A candidate consumes two uniform numbers (light,
//! then position on it); IS consumes one more per sample, the selection number of a
//! one-candidate batch draw, so RIS with M = 1 reproduces IS sample for sample.

use std::sync::Arc;
use std::time::{Duration, Instant};

use rand::RngExt;
use serde::Serialize;

use super::Scene;
use super::geometry::{Occluders, Point, RECEIVER_NORMAL, geometry};
use super::restir::{self, History, Reuse};
use crate::core::error::{CoreError, Result};
use crate::core::estimators::Estimator;
use crate::core::limits;
use crate::core::num::{Count, Num};
use crate::core::parallel::{self, Control, Ticker, Uniforms};
use pulp::{Simd, WithSimd};

use crate::core::sampling::batch::look;
use crate::core::sampling::{AliasTable, BLOCK, Blocks, Moments, Reservoir, select_batch};
use crate::core::simd;
use crate::core::warning::{AbsentReason, Warning, push_unique};

/// What a rendering has accumulated: per-pixel estimates of L_o and what they cost.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneImage {
    /// The scene's name.
    pub scene: String,
    /// The estimator used (`is`, `ris` or `streaming-ris`).
    pub method: Estimator,
    /// Candidates per sample (1 for IS).
    pub m: u64,
    /// Samples per pixel.
    pub spp: u64,
    /// Passes the samples were taken in.
    pub passes: u64,
    /// Mean radiance of each pixel.
    pub radiance: Vec<f64>,
    /// Standard error of each pixel's mean, √(variance / spp) (0 when spp = 1).
    pub std_error: Vec<f64>,
    /// Sample variance of one sample of each pixel (0 when spp = 1).
    pub variance: Vec<f64>,
    /// Shadow rays traced (one per sample whose candidate can contribute).
    pub shadow_tests: u64,
    /// Ray–occluder intersection tests done by those rays (each stops at its first hit).
    pub occluder_tests: u64,
    /// Candidates drawn.
    pub candidates: u64,
    /// Samples whose candidates all had zero unshadowed contribution.
    pub null_samples: u64,
    /// Rendering time (the passes only).
    pub seconds: f64,
}

impl SceneImage {
    /// Number of pixels.
    pub fn pixels(&self) -> usize {
        self.radiance.len()
    }

    /// Per-sample variance averaged over the pixels.
    pub fn mean_variance(&self) -> f64 {
        if self.variance.is_empty() {
            0.0
        } else {
            self.variance.iter().sum::<f64>() / self.variance.len() as f64
        }
    }

    /// Mean squared error against `reference` ([`mse`]).
    pub fn mse(&self, reference: &[f64]) -> Result<f64> {
        mse(&self.radiance, reference)
    }
}

/// Mean squared error over the pixels of `radiance` against `reference` (same pixel count).
pub fn mse(radiance: &[f64], reference: &[f64]) -> Result<f64> {
    if radiance.len() != reference.len() || reference.is_empty() {
        return Err(CoreError::parameter(
            "reference",
            format!(
                "the image has {} pixels but the reference {}",
                radiance.len(),
                reference.len()
            ),
        ));
    }
    let s: f64 = radiance
        .iter()
        .zip(reference)
        .map(|(a, b)| (a - b) * (a - b))
        .sum();
    Ok(s / reference.len() as f64)
}

/// A rendering judged against the exact reference, over one or more independent runs (the
/// same settings, independent seeds): its error, its bias and its efficiency.
///
/// Efficiency is 1 / (MSE · seconds) of the final images, MSE and seconds averaged over the
/// runs. Reuse (ReSTIR) correlates pixels and passes, so a per-pass variance is not the error
/// of the image: only the images' error against the reference is.
#[derive(Debug, Clone, PartialEq)]
pub struct Scored {
    /// The first run's image.
    pub image: SceneImage,
    /// Independent runs scored.
    pub runs: u64,
    /// Mean squared error of the images against the reference, averaged over the runs.
    pub mse: f64,
    /// Rendering seconds per run, averaged over the runs.
    pub seconds: f64,
    /// Mean over the pixels of the signed error (image − reference), averaged over the runs.
    pub bias: f64,
    /// The standard error of `bias` over the runs (None with one run).
    pub bias_se: Option<f64>,
    /// 1 / (mse · seconds); None when the error is exactly 0 ([`Scored::warnings`] says so).
    pub efficiency: Option<f64>,
}

impl Scored {
    /// Scores `image` against `reference` (same pixel count).
    pub fn new(image: SceneImage, reference: &[f64]) -> Result<Self> {
        Scored::of_runs(vec![image], reference)
    }

    /// Scores independent runs of one method (at least one; same pixel counts).
    pub fn of_runs(images: Vec<SceneImage>, reference: &[f64]) -> Result<Self> {
        let mut moments = Moments::default();
        let (mut mse_sum, mut seconds) = (0.0, 0.0);
        for img in &images {
            mse_sum += img.mse(reference)?;
            seconds += img.seconds;
            let signed: f64 = img.radiance.iter().zip(reference).map(|(a, b)| a - b).sum();
            moments.add(signed / reference.len() as f64);
        }
        let runs = images.len() as u64;
        let Some(image) = images.into_iter().next() else {
            return Err(CoreError::parameter("runs", "no run to score"));
        };
        let (mse, seconds) = (mse_sum / runs as f64, seconds / runs as f64);
        Ok(Scored {
            image,
            runs,
            mse,
            seconds,
            bias: moments.mean,
            bias_se: (runs > 1).then(|| (moments.variance() / runs as f64).sqrt()),
            efficiency: efficiency(mse, seconds),
        })
    }

    /// What a reader of these scores must know: a receiver the emitters cannot light
    /// (everything is 0) and each efficiency that is absent.
    pub fn warnings<'a>(
        reference: &[f64],
        runs: impl IntoIterator<Item = &'a Scored>,
    ) -> Vec<Warning> {
        let mut warnings = Vec::new();
        if reference.iter().all(|&r| r == 0.0) {
            warnings.push(Warning::DarkReceiver);
        }
        for run in runs {
            let method = run.image.method;
            let overflow = !run.mse.is_finite();
            if overflow {
                push_unique(
                    &mut warnings,
                    Warning::Absent {
                        quantity: format!("the MSE of {method}"),
                        reason: AbsentReason::Overflow,
                    },
                );
            }
            if run.efficiency.is_none() {
                push_unique(
                    &mut warnings,
                    Warning::Absent {
                        quantity: format!("the efficiency of {method}"),
                        reason: if overflow {
                            AbsentReason::ZeroDenominator
                        } else {
                            AbsentReason::ZeroError
                        },
                    },
                );
            }
        }
        warnings
    }

    /// This efficiency relative to `base`'s (None when either is absent).
    pub fn efficiency_vs(&self, base: Option<f64>) -> Option<f64> {
        self.efficiency.zip(base).map(|(e, b)| e / b)
    }
}

/// Efficiency 1 / (MSE · seconds): None when it has no meaning (an error of exactly 0 or
/// beyond f64's range, or no time), which callers report as absent.
pub fn efficiency(mse: f64, seconds: f64) -> Option<f64> {
    Some(1.0 / (mse * seconds))
        .filter(|e| e.is_finite() && *e > 0.0 && mse.is_finite() && mse > 0.0 && seconds > 0.0)
}

/// The seed of pass `k` of a rendering with `seed` (pass 0 uses the seed itself).
pub fn pass_seed(seed: u64, k: u64) -> u64 {
    seed ^ k.wrapping_mul(0x9E37_79B9_7F4A_7C15)
}

/// The seed of independent run `r` of a rendering with `seed` (run 0 uses the seed itself),
/// for `scene --runs` and the app's runs alike.
pub fn run_seed(seed: u64, r: u64) -> u64 {
    if r == 0 {
        seed
    } else {
        pass_seed(seed ^ 0x52_554E_5321, r)
    }
}

/// Checks a method, M and a pixel count for rendering.
fn check(method: Estimator, m: u64, pixels: usize) -> Result<()> {
    if method == Estimator::Uniform {
        return Err(CoreError::parameter(
            "method",
            "the scene renders with is, ris or streaming-ris (uniform sampling of the \
             emitters is not implemented)",
        ));
    }
    limits::M.check(m)?;
    limits::PIXELS.check(pixels as u64)?;
    Ok(())
}

/// An emitter laid out for sampling.
#[derive(Debug, Clone, Copy)]
pub(super) struct Light {
    a: Point,
    d: Point,
    pub(super) normal: Point,
    /// ρ/2 · L_e: the unshadowed contribution of a point y on it is this × G(x, y).
    pub(super) scale: f64,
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
/// the point and the index of its light.
pub(super) struct SceneBlocks<'a> {
    pub(super) prepared: &'a Prepared,
    pub(super) x: Point,
    pub(super) s: &'a mut Scratch,
}

impl Blocks for SceneBlocks<'_> {
    type Item = (Point, u32);

    fn draw<R: Uniforms + ?Sized>(&mut self, rng: &mut R, n: usize) -> Result<()> {
        self.s.pairs.resize(2 * n, 0.0);
        rng.fill_uniforms(&mut self.s.pairs);
        self.prepared.candidates(self.x, self.s);
        Ok(())
    }

    fn weights(&self) -> &[f64] {
        &self.s.ws
    }

    fn item(&self, k: usize) -> ((Point, u32), f64) {
        ((self.s.ys[k], self.s.picks[k]), self.s.ws[k])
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
        let y = [light.a[0] + t * light.d[0], light.a[1] + t * light.d[1]];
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
                    let y = [light.a[0] + t * light.d[0], light.a[1] + t * light.d[1]];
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

    /// The target of RIS at receiver point x: the unshadowed contribution ρ/2 · L_e · G of
    /// point y on light `light`.
    #[inline]
    pub(super) fn target(&self, x: Point, y: Point, light: u32) -> f64 {
        let l = &self.lights[light as usize];
        l.scale * geometry(x, RECEIVER_NORMAL, y, l.normal)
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
                    },
                    m,
                    rng,
                    Some(control),
                )?;
                tally.candidates += m;
                match sel.item {
                    Some((y, _)) if self.visible(x, y, tally) => sel.mean_weight,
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
    fn pass(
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

/// Mixed into the seed of ReSTIR's frames, whose streams are drawn per pixel group rather
/// than per output.
const RESTIR_SEED: u64 = 0x5265_5354_4952_2020;

/// The share of the time left that a pass towards a time budget is sized to fill.
const FIT_SHARE: f64 = 0.85;

/// When a rendering is done: a number of samples per pixel, or a time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Goal {
    /// Equal samples: this many per pixel.
    Samples(u64),
    /// Equal time: this many seconds of rendering.
    Seconds(f64),
}

/// A progressive rendering: passes accumulated into per-pixel moments.
#[derive(Debug, Clone)]
pub struct Renderer {
    prepared: Arc<Prepared>,
    method: Estimator,
    m: u64,
    seed: u64,
    moments: Vec<Moments>,
    tally: Tally,
    spp: u64,
    passes: u64,
    seconds: f64,
    /// Samples per pixel and seconds of the last pass.
    last: Option<(u64, f64)>,
    /// The time budget at which a pass was cut (dropped): that goal is reached.
    cut_at: Option<f64>,
    /// How ReSTIR reuses reservoirs (used by [`Estimator::Restir`] only).
    reuse: Reuse,
    /// ReSTIR's reservoirs carried from frame to frame.
    history: History,
}

impl Renderer {
    /// A rendering of `pixels` receiver pixels with `method` (`m` candidates per sample for
    /// RIS; ignored by IS); nothing is rendered yet.
    pub fn new(
        prepared: Arc<Prepared>,
        method: Estimator,
        m: u64,
        pixels: usize,
        seed: u64,
    ) -> Result<Renderer> {
        check(method, m, pixels)?;
        Ok(Renderer {
            prepared,
            method,
            m: if method.resampling().is_some() { m } else { 1 },
            seed,
            moments: vec![Moments::default(); pixels],
            tally: Tally::default(),
            spp: 0,
            passes: 0,
            seconds: 0.0,
            last: None,
            cut_at: None,
            reuse: Reuse::default(),
            history: History::default(),
        })
    }

    /// The same rendering with ReSTIR's reuse settings `reuse` (checked).
    pub fn with_reuse(mut self, reuse: Reuse) -> Result<Renderer> {
        reuse.check()?;
        self.reuse = reuse;
        Ok(self)
    }

    /// The reuse settings (meaningful for [`Estimator::Restir`]).
    pub fn reuse(&self) -> Reuse {
        self.reuse
    }

    /// The method.
    pub fn method(&self) -> Estimator {
        self.method
    }

    /// Samples per pixel so far.
    pub fn spp(&self) -> u64 {
        self.spp
    }

    /// Seconds of rendering so far.
    pub fn seconds(&self) -> f64 {
        self.seconds
    }

    /// Samples so far whose candidates all had zero unshadowed contribution.
    pub fn null_samples(&self) -> u64 {
        self.tally.nulls
    }

    /// The size of the next pass towards `goal` (None when it is reached): one sample per
    /// pixel first, then as many as are done so far (doubling the total), the last pass
    /// sized to what is left — of the samples, or of the time at the last pass's rate.
    pub fn next_pass(&self, goal: Goal) -> Option<u64> {
        if let (Goal::Seconds(budget), Some(cut)) = (goal, self.cut_at)
            && budget <= cut
        {
            return None;
        }
        if self.passes == 0 {
            return Some(1);
        }
        let doubled = self.spp;
        let next = match goal {
            Goal::Samples(total) => doubled.min(total.saturating_sub(self.spp)),
            Goal::Seconds(budget) => {
                let left = budget - self.seconds;
                let (spp, secs) = self.last.unwrap_or((1, 0.0));
                let per = secs / spp.max(1) as f64;
                // Sized to a share of what is left, so that timing noise rarely makes the
                // budget cut (and drop) the pass.
                let fits = if per > 0.0 {
                    (FIT_SHARE * left / per).floor()
                } else {
                    f64::MAX
                };
                if !(left > 0.0) || !(fits >= 1.0) {
                    0
                } else {
                    (doubled as f64).min(fits).min(u32::MAX as f64) as u64
                }
            }
        };
        (next > 0).then_some(next)
    }

    /// Renders one pass of `spp` samples per pixel: whole, or not at all when `control`
    /// stops it ([`CoreError::Cancelled`], [`CoreError::Deadline`]).
    pub fn pass(&mut self, spp: u64, control: &Control) -> Result<()> {
        limits::SPP.check(spp)?;
        let t = Instant::now();
        if self.method == Estimator::Restir {
            self.restir_pass(spp, control)?;
        } else {
            self.prepared.pass(
                self.method,
                self.m,
                spp,
                pass_seed(self.seed, self.passes),
                control,
                &mut self.moments,
                &mut self.tally,
            )?;
        }
        let secs = t.elapsed().as_secs_f64();
        self.spp += spp;
        self.passes += 1;
        self.seconds += secs;
        self.last = Some((spp, secs));
        Ok(())
    }

    /// `spp` frames of ReSTIR, one sample per pixel each, folded in only when all are done
    /// (a stopped pass leaves the rendering, its reservoirs included, as it was). Frame f of
    /// the rendering has the seed [`pass_seed`]`(seed ^ RESTIR_SEED, f)`, so the image
    /// depends on the number of frames, not on how they were split into passes.
    fn restir_pass(&mut self, spp: u64, control: &Control) -> Result<()> {
        let pixels = self.moments.len();
        limits::SCENE_SAMPLES.check((pixels as u64).saturating_mul(spp))?;
        let mut history = self.history.clone();
        let mut pass = vec![Moments::default(); pixels];
        let mut tally = Tally::default();
        for f in 0..spp {
            let seed = pass_seed(self.seed ^ RESTIR_SEED, self.spp + f);
            let (values, t) = restir::frame(
                &self.prepared,
                self.reuse,
                self.m,
                pixels,
                seed,
                &mut history,
                control,
            )?;
            for (mo, v) in pass.iter_mut().zip(values) {
                mo.add(v);
            }
            tally.add(&t);
        }
        for (mo, p) in self.moments.iter_mut().zip(&pass) {
            mo.merge(p);
        }
        self.tally.add(&tally);
        self.history = history;
        Ok(())
    }

    /// Renders the next pass towards `goal` ([`Renderer::next_pass`]); false when the goal
    /// is reached. With a time budget the pass ends at the budget at the latest: a pass
    /// the budget cuts is dropped (the rendering keeps its earlier passes, and its
    /// seconds count only those) and the goal is reached. A budget too short for the
    /// first pass (one sample per pixel) is an error saying what takes the time.
    pub fn step(&mut self, goal: Goal, control: &Control) -> Result<bool> {
        let Some(spp) = self.next_pass(goal) else {
            return Ok(false);
        };
        let Goal::Seconds(budget) = goal else {
            self.pass(spp, control)?;
            return Ok(true);
        };
        let left = Duration::from_secs_f64((budget - self.seconds).clamp(0.0, 1e9));
        match control.within(left, || self.pass(spp, control)) {
            Err(CoreError::Deadline) if !control.expired() => {
                self.cut_at = Some(budget);
                if self.passes == 0 {
                    return Err(self.too_slow(budget));
                }
                Ok(false)
            }
            r => r.map(|()| true),
        }
    }

    #[cold]
    fn too_slow(&self, budget: f64) -> CoreError {
        let m = match self.method.resampling() {
            Some(_) => format!(" with M = {} candidates each", Count(self.m)),
            None => String::new(),
        };
        CoreError::parameter(
            "time budget",
            format!(
                "{} takes longer than {} s for one sample per pixel ({} pixels{m}); give it \
                 more time, or fewer candidates or pixels",
                self.method,
                Num(budget),
                self.moments.len()
            ),
        )
    }

    /// Passes until `goal` is reached.
    pub fn run(&mut self, goal: Goal, control: &Control) -> Result<()> {
        match goal {
            Goal::Seconds(t) => limits::SECONDS.check(t).map(|_| ())?,
            Goal::Samples(n) => limits::SPP.check(n).map(|_| ())?,
        }
        while self.step(goal, control)? {}
        Ok(())
    }

    /// What has been accumulated.
    pub fn image(&self) -> SceneImage {
        let variance: Vec<f64> = self.moments.iter().map(Moments::variance).collect();
        SceneImage {
            scene: self.prepared.scene.name.clone(),
            method: self.method,
            m: self.m,
            spp: self.spp,
            passes: self.passes,
            radiance: self.moments.iter().map(|mo| mo.mean).collect(),
            std_error: self
                .moments
                .iter()
                .map(|mo| (mo.variance() / mo.count.max(1) as f64).sqrt())
                .collect(),
            variance,
            shadow_tests: self.tally.shadow_tests,
            occluder_tests: self.tally.occluder_tests,
            candidates: self.tally.candidates,
            null_samples: self.tally.nulls,
            seconds: self.seconds,
        }
    }
}

/// Renders `pixels` receiver pixels of `scene` towards `goal` with `method` (`m` candidates
/// per sample for RIS) on the current rayon pool. With a number of samples the image
/// depends only on the seed, never on the thread count; `control` can cancel the run and
/// reports progress in samples.
#[allow(clippy::too_many_arguments)]
pub fn render(
    scene: &Scene,
    method: Estimator,
    m: u64,
    goal: Goal,
    pixels: usize,
    seed: u64,
    control: &Control,
) -> Result<SceneImage> {
    render_with(
        scene,
        method,
        m,
        Reuse::default(),
        goal,
        pixels,
        seed,
        control,
    )
}

/// [`render`] with ReSTIR's reuse settings `reuse` (used by [`Estimator::Restir`] only).
#[allow(clippy::too_many_arguments)]
pub fn render_with(
    scene: &Scene,
    method: Estimator,
    m: u64,
    reuse: Reuse,
    goal: Goal,
    pixels: usize,
    seed: u64,
    control: &Control,
) -> Result<SceneImage> {
    let mut r = Renderer::new(Prepared::new(scene)?, method, m, pixels, seed)?.with_reuse(reuse)?;
    r.run(goal, control)?;
    Ok(r.image())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene() -> Scene {
        Scene::builtin("penumbra").unwrap()
    }

    fn samples(
        scene: &Scene,
        method: Estimator,
        m: u64,
        spp: u64,
        pixels: usize,
        seed: u64,
        c: &Control,
    ) -> Result<SceneImage> {
        render(scene, method, m, Goal::Samples(spp), pixels, seed, c)
    }

    #[test]
    fn counts_add_up() {
        let s = scene();
        let c = Control::new();
        let is = samples(&s, Estimator::Is, 1, 10, 8, 1, &c).unwrap();
        assert_eq!(is.candidates, 80);
        assert!(is.shadow_tests <= 80);
        assert!(is.occluder_tests <= is.shadow_tests * s.occluders.len() as u64);
        for method in [Estimator::Ris, Estimator::StreamingRis] {
            let r = samples(&s, method, 4, 10, 8, 1, &c).unwrap();
            assert_eq!(r.candidates, 320);
            assert_eq!(r.shadow_tests + r.null_samples, 80);
            assert_eq!(r.m, 4);
        }
        assert_eq!(c.done(), 240);
    }

    #[test]
    fn passes_double_up_to_the_goal() {
        let s = scene();
        let mut r = Renderer::new(Prepared::new(&s).unwrap(), Estimator::Is, 1, 4, 1).unwrap();
        let mut sizes = Vec::new();
        while let Some(n) = r.next_pass(Goal::Samples(10)) {
            sizes.push(n);
            r.pass(n, &Control::new()).unwrap();
        }
        assert_eq!(sizes, [1, 1, 2, 4, 2]);
        assert_eq!(r.image().spp, 10);
        assert_eq!(r.image().passes, 5);
    }

    /// A pass the deadline cuts is dropped whole: the rendering is as it was.
    #[test]
    fn a_cut_pass_leaves_the_rendering_as_it_was() {
        let s = scene();
        let mut r = Renderer::new(Prepared::new(&s).unwrap(), Estimator::Ris, 8, 16, 1).unwrap();
        r.pass(2, &Control::new()).unwrap();
        let before = r.image();
        let c = Control::new();
        c.set_deadline(Some(Duration::ZERO));
        assert!(matches!(r.pass(4, &c), Err(CoreError::Deadline)));
        assert_eq!(r.image(), before);
        // A time budget that ends before the pass: the goal is reached with what was done.
        let spent = r.seconds();
        assert!(!r.step(Goal::Seconds(spent), &Control::new()).unwrap());
        assert_eq!(r.image(), before);
    }

    #[test]
    fn pixels_span_chunks() {
        // 3 pixels × 5000 samples cross chunk boundaries inside pixels.
        let s = scene();
        let img = samples(&s, Estimator::Is, 1, 5000, 3, 2, &Control::new()).unwrap();
        assert_eq!(img.candidates, 15_000);
        // Pixel 1 (x = 1/2) is in the umbra.
        assert_eq!((img.radiance[1], img.std_error[1]), (0.0, 0.0));
        assert!(img.radiance[0] > 0.0 && img.std_error[0] > 0.0);
    }

    #[test]
    fn bad_parameters_rejected() {
        let s = scene();
        let c = Control::new();
        assert!(samples(&s, Estimator::Ris, 0, 1, 4, 1, &c).is_err());
        assert!(samples(&s, Estimator::Ris, 1, 0, 4, 1, &c).is_err());
        assert!(samples(&s, Estimator::Ris, 1, 1, 0, 1, &c).is_err());
        assert!(samples(&s, Estimator::Uniform, 1, 1, 4, 1, &c).is_err());
        let t = |secs| render(&s, Estimator::Is, 1, Goal::Seconds(secs), 4, 1, &c);
        assert!(t(f64::NAN).is_err());
        assert!(t(0.0).is_err());
        let img = samples(&s, Estimator::Is, 1, 1, 4, 1, &c).unwrap();
        assert!(img.mse(&[0.0; 3]).is_err());
        let mut bad = s.clone();
        bad.emitters[0].radiance = f64::NAN;
        assert!(samples(&bad, Estimator::Is, 1, 1, 4, 1, &c).is_err());
        assert_eq!(efficiency(0.0, 1.0), None);
        assert_eq!(efficiency(2.0, 0.5), Some(1.0));
    }

    #[test]
    fn cancelled_render_stops() {
        let c = Control::new();
        c.cancel();
        assert_eq!(
            samples(&scene(), Estimator::Ris, 4, 10, 8, 1, &c),
            Err(CoreError::Cancelled)
        );
    }

    #[test]
    fn equal_time_reaches_some_samples() {
        let img = render(
            &scene(),
            Estimator::Ris,
            4,
            Goal::Seconds(0.05),
            16,
            3,
            &Control::new(),
        )
        .unwrap();
        assert!(img.spp >= 1);
        assert_eq!(img.candidates, 4 * 16 * img.spp);
        assert!(img.seconds > 0.0);
    }
}
