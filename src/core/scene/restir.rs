//! Reservoir reuse in flatland (ReSTIR; Bitterli et al. 2020, GRIS: Lin et al. 2022, the
//! SIGGRAPH 2023 course "A Gentle Introduction to ReSTIR" by Wyman et al.).
//!
//! Each pass of a ReSTIR rendering is one *frame*: every pixel i runs RIS with M candidates
//! towards its target p̂_i(y) = ρ/2 · L_e · G(x_i, y) and keeps a reservoir (sample y, unbiased
//! contribution weight W, confidence c = M); optionally its sample's shadow ray is traced at
//! once (*visibility reuse*: W = 0 when occluded, so occluded samples do not spread); the
//! reservoir is combined with the same pixel's reservoir of the previous frame (*temporal*,
//! its confidence capped at `cap` × M), then, for a number of iterations, with k neighbours
//! picked uniformly within a radius (*spatial*). The pixel's value of the frame is
//! f(y) · W = p̂_i(y) V_i(y) W, with one shadow ray for the final sample unless its
//! visibility is already known. The frames are averaged into the image.
//!
//! A combination resamples its inputs q (sample y_q, weight W_q, confidence c_q, owner pixel
//! o_q) with weights w_q = m_q(y_q) · T_i(y_q) · W_q and keeps y ∝ w_q with W = Σw / T_i(y),
//! c = Σc. The identity shift maps a point on an emitter to itself (Jacobian 1). T_r is the
//! resampling target of pixel r: p̂_r, or p̂_r · V_r with visibility reuse in an unbiased mode
//! (the support of a visibility-tested reservoir is where the sample is visible, and unbiased
//! weights must vanish outside each input's support; this costs shadow rays from the other
//! pixels). The MIS weights m:
//! - `uniform`: c_q / Σc (the "1/M" weights); biased where the inputs' supports differ —
//!   with visibility reuse a lit pixel counts the confidence of occluded neighbours and
//!   darkens near shadow boundaries.
//! - `balance`: the generalized balance heuristic c_q T_q(y_q) / Σ_r c_r T_r(y_q); unbiased,
//!   O(k²) target evaluations (and shadow rays with visibility reuse).
//! - `pairwise`: pairwise MIS with confidence weights, O(k): the canonical input (index 0,
//!   the pixel's own) is paired with each of the n neighbours j; pair j gets the share
//!   s_j = (c_j + c_0/n) / Σc of the unit and splits it by the balance heuristic with the
//!   counts c_j and c_0/n. The weights add up to 1 wherever T_0 > 0, which covers the
//!   integrand, so the result is unbiased; with equal targets m_q = c_q / Σc.
//!
//! A *visibility cache* ([`VisCache`], `Reuse::visibility_cache` bins per light) makes the
//! targets visibility-aware without more shadow rays: each pixel counts how many of its own
//! shadow rays into each bin of each light were unoccluded, and its targets, those of the
//! initial RIS and of every combination, are p̂_i · Ṽ_i with Ṽ_i the cache's estimate, never
//! 0. A result is unbiased for any resampling target that is positive on the integrand's
//! support (the target cancels from its expectation), so the cache only has to stay out of
//! the MIS weights where they would depend on the samples they weigh: under temporal reuse
//! (see [`Frame::cache_in_mis`]). With `Reuse::cache_proposal` the cache also learns where
//! to draw the initial candidates from (see [`VisCache`]).
//!
//! Frames are sequential (each needs the previous one); inside a frame, pixels are processed
//! in fixed groups of [`PIXEL_GROUP`] with their own random streams, so a rendering depends
//! only on the seed and the number of frames, never on the threads or the pass sizes.

use std::fmt;
use std::str::FromStr;
use std::sync::Arc;

use rand::RngExt;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::Scene;
use super::geometry::Point;
use super::prepared::{Guide, Prepared, SceneBlocks, Scratch, Tally};
use crate::core::error::{CoreError, Result};
use crate::core::limits;
use crate::core::parallel::{ChunkRng, Control, chunk_rng};
use crate::core::sampling::{AliasTable, select_batch};

/// Pixels per random stream (and per task) within a stage of a frame.
pub const PIXEL_GROUP: usize = 16;

/// The MIS weights of a combination of reservoirs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mis {
    /// c_q / Σc: biased where the supports differ.
    Uniform,
    /// The generalized balance heuristic, unbiased, O(k²).
    Balance,
    /// Pairwise MIS with confidence weights, unbiased, O(k).
    #[default]
    Pairwise,
}

impl Mis {
    pub const ALL: [Mis; 3] = [Mis::Uniform, Mis::Balance, Mis::Pairwise];

    pub fn name(self) -> &'static str {
        match self {
            Mis::Uniform => "uniform",
            Mis::Balance => "balance",
            Mis::Pairwise => "pairwise",
        }
    }

    /// Whether the weights give an unbiased estimate.
    pub fn unbiased(self) -> bool {
        self != Mis::Uniform
    }
}

impl fmt::Display for Mis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Mis {
    type Err = CoreError;

    fn from_str(s: &str) -> Result<Mis> {
        let key = s.trim().to_ascii_lowercase();
        Mis::ALL
            .into_iter()
            .find(|m| m.name() == key)
            .ok_or_else(|| {
                CoreError::parameter(
                    "mis",
                    format!(
                        "unknown MIS weights `{}` (known: uniform, balance, pairwise)",
                        crate::core::expr::shorten(s.trim())
                    ),
                )
            })
    }
}

/// Spatial reuse: `k` neighbours within `radius` pixels, `iterations` times per frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Spatial {
    pub k: u32,
    pub radius: u32,
    pub iterations: u32,
}

impl Spatial {
    /// Parses `K,RADIUS,ITERATIONS` (each a whole number within its limit) or `off`.
    pub fn parse(s: &str) -> Result<Option<Spatial>> {
        let text = s.trim();
        if text.eq_ignore_ascii_case("off") || text.eq_ignore_ascii_case("none") {
            return Ok(None);
        }
        let parts: Vec<&str> = text.split(',').map(str::trim).collect();
        let bad = || {
            CoreError::parameter(
                "spatial",
                format!(
                    "`{}` is not K,RADIUS,ITERATIONS (e.g. 3,8,2) or off",
                    crate::core::expr::shorten(text)
                ),
            )
        };
        let [k, r, i] = parts.as_slice() else {
            return Err(bad());
        };
        let num = |t: &str, limit: &limits::CountLimit| -> Result<u32> {
            let v: u64 = t.parse().map_err(|_| bad())?;
            Ok(limit.check(v)? as u32)
        };
        let s = Spatial {
            k: num(k, &limits::REUSE_NEIGHBOURS)?,
            radius: num(r, &limits::REUSE_RADIUS)?,
            iterations: num(i, &limits::REUSE_ITERATIONS)?,
        };
        Ok((s.k > 0 && s.iterations > 0).then_some(s))
    }
}

/// How ReSTIR reuses reservoirs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Reuse {
    /// Spatial reuse (None: off).
    pub spatial: Option<Spatial>,
    /// Temporal reuse with this confidence cap, in multiples of M (None: off).
    pub temporal: Option<f64>,
    /// Trace each initial sample's shadow ray before reuse.
    pub visibility: bool,
    pub mis: Mis,
    /// Bins per light of a visibility cache whose estimates multiply the resampling
    /// targets (0: off).
    pub visibility_cache: u32,
    /// Draw the initial candidates from a proposal the visibility cache learns (see
    /// [`VisCache`]); needs the cache.
    pub cache_proposal: bool,
}

/// The course's default confidence cap (20 × M).
pub const DEFAULT_CONFIDENCE_CAP: f64 = 20.0;

impl Default for Reuse {
    /// Two neighbours within 8 pixels, once per pass, pairwise MIS; no temporal reuse, no
    /// visibility reuse and no visibility cache. On `many-lights` (`ris-lab bench --scene`)
    /// no unbiased setting without the cache beat RIS at equal time: shadow rays cost some
    /// 40 candidates there, visibility-aware reuse needs two more rays per neighbour, and
    /// temporal reuse of a still scene re-weights the same candidates while it correlates
    /// the passes. This one costs no extra ray and came within the noise of the best. The
    /// cache is off, so that the default is the published algorithm: it gains most from
    /// M ≈ 16 on (the scene's default M is 8) and needs frames to learn.
    fn default() -> Self {
        Reuse {
            spatial: Some(Spatial {
                k: 2,
                radius: 8,
                iterations: 1,
            }),
            temporal: None,
            visibility: false,
            mis: Mis::Pairwise,
            visibility_cache: 0,
            cache_proposal: false,
        }
    }
}

impl Reuse {
    /// Checks the settings against the limits.
    pub fn check(&self) -> Result<()> {
        if let Some(s) = self.spatial {
            limits::REUSE_NEIGHBOURS.check(s.k as u64)?;
            limits::REUSE_RADIUS.check(s.radius as u64)?;
            limits::REUSE_ITERATIONS.check(s.iterations as u64)?;
        }
        if let Some(cap) = self.temporal {
            limits::CONFIDENCE_CAP.check(cap)?;
        }
        limits::VISIBILITY_CACHE_BINS.check(self.visibility_cache as u64)?;
        if self.cache_proposal && self.visibility_cache == 0 {
            return Err(CoreError::parameter(
                "cache proposal",
                "a proposal learned from the visibility cache needs the cache (visibility cache bins > 0)",
            ));
        }
        Ok(())
    }

    /// A short description, e.g. `spatial 2,8,1 · temporal ×20 · visibility · pairwise`.
    pub fn label(&self) -> String {
        let mut parts = Vec::new();
        match self.spatial {
            Some(s) if s.k > 0 && s.iterations > 0 => {
                parts.push(format!("spatial {},{},{}", s.k, s.radius, s.iterations))
            }
            _ => parts.push("no spatial".to_string()),
        }
        match self.temporal {
            Some(cap) => parts.push(format!("temporal ×{}", crate::core::num::Num(cap))),
            None => parts.push("no temporal".to_string()),
        }
        if self.visibility {
            parts.push("visibility".to_string());
        }
        if self.visibility_cache > 0 {
            parts.push(format!("cache {}", self.visibility_cache));
            if self.cache_proposal {
                parts.push("cache proposal".to_string());
            }
        }
        parts.push(self.mis.name().to_string());
        parts.join(" · ")
    }

    /// Whether resampling targets include visibility (visibility reuse, unbiased weights).
    fn visible_targets(&self) -> bool {
        self.visibility && self.mis.unbiased()
    }
}

/// A pixel's reservoir between the stages of a frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct Res {
    y: Point,
    light: u32,
    /// The sample's place along its light, in [0, 1).
    t: f64,
    /// The unbiased contribution weight (0: no sample, or it was found occluded).
    w: f64,
    /// Confidence: the candidates this reservoir stands for.
    c: f64,
}

/// One input of a combination: a reservoir and the pixel it belongs to.
#[derive(Debug, Clone, Copy)]
struct Input {
    r: Res,
    owner: usize,
}

/// The state a ReSTIR rendering carries from frame to frame.
#[derive(Debug, Clone, Default)]
pub(super) struct History {
    /// The final reservoir of every pixel in the last frame (empty before the first).
    prev: Vec<Res>,
    /// The visibility cache, as the frames so far have taught it (None: off).
    cache: Option<VisCache>,
}

/// A shadow ray's outcome from a pixel: the light, the place along it, visible or not.
type Obs = Option<(u32, f64, bool)>;

/// Learned visibility (a *visibility cache*): for each pixel, light and bin along the light
/// (a *cell*), the shadow rays the pixel has traced into the cell and how many of them were
/// unoccluded, and the same counts for the pixel's tile of [`CACHE_TILE`] pixels. Every
/// shadow ray of a frame teaches the cache after the frame, so a frame's targets depend only
/// on earlier frames.
///
/// A cell's estimate of the visibility is computed where it is read ([`estimate`]), from
/// three levels of counts, each the prior of the next, worth two rays of its own:
/// the tile's rate over the cell's *group* of [`CACHE_GROUP`] neighbouring bins (Laplace's
/// rule), then the pixel's rate over the group, then the pixel's rate in the cell. A pixel
/// so learns from its neighbours and from the neighbouring bins until it has seen enough
/// itself: at M = 1 and 2048 frames on many-lights the groups cut the error by 29 % with
/// 32 bins (1.35e-2 against 1.92e-2 with the tile's rate in the cell as the only prior,
/// itself 12 % better than a prior of ½) and by 11 % with 16 bins (both with a defensive
/// share of 0.05; 1.41e-2 with the 0.1 kept). The floor ε = [`CACHE_FLOOR`] keeps it
/// above 0: a target multiplied by it keeps the unshadowed target's support, which unbiased
/// weights need, and a bin that was unlucky keeps being drawn. Stored, the estimates would
/// have to be rewritten for all the tile's pixels at every ray, and they would double the
/// memory the candidates read from at random.
///
/// With a *learned proposal* the cache also keeps, for each pixel, an alias table over its
/// cells with weights Ṽ · p̂(cell's centre) · the cell's length (≈ the cell's share of the
/// shadowed integrand). The initial candidates come from the mixture of the power proposal
/// (share [`super::prepared::DEFENSIVE`], which covers every point where p̂ > 0) and that
/// table (a cell, then a uniform place in it), weighted by their exact mixture density. The
/// tables are rebuilt after frames 1, 2, 4, … and then every [`PROPOSAL_REBUILD`] frames:
/// like the targets, they depend only on earlier frames.
#[derive(Debug, Clone, Default)]
pub(super) struct VisCache {
    bins: usize,
    lights: usize,
    pixels: usize,
    /// Each pixel's rays, pixel-major then light-major.
    own: Vec<Rays>,
    /// Each tile's rays, tile-major then light-major.
    tile: Vec<Rays>,
    /// Whether the cache learns a proposal.
    proposal: bool,
    /// The frames that taught it.
    frames: u64,
    /// Each pixel's learned proposal (empty before the first rebuild; None where all of a
    /// pixel's weights are 0), shared with the copies a pass makes.
    tables: Arc<Vec<Option<AliasTable>>>,
}

/// Shadow rays into one cell of a visibility cache: how many, and how many were unoccluded.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(super) struct Rays {
    seen: u32,
    lit: u32,
}

impl Rays {
    /// The rays of `cells` together: [seen, lit].
    #[inline]
    fn sum(cells: &[Rays]) -> [f64; 2] {
        cells.iter().fold([0.0, 0.0], |[s, l], r| {
            [s + r.seen as f64, l + r.lit as f64]
        })
    }

    fn add(&mut self, visible: bool) {
        self.seen = self.seen.saturating_add(1);
        self.lit = self.lit.saturating_add(visible as u32);
    }
}

/// The estimated visibility of cell `cell` (of `bins` per light) from a pixel whose rays
/// into its cells are `own` and whose tile's are `tile` (see [`VisCache`]).
#[inline]
pub(super) fn estimate(own: &[Rays], tile: &[Rays], bins: usize, cell: usize) -> f64 {
    let b = cell % bins;
    let lo = cell - b % CACHE_GROUP;
    let hi = (lo + CACHE_GROUP).min(cell - b + bins);
    let ([own_seen, own_lit], [tile_seen, tile_lit]) =
        (Rays::sum(&own[lo..hi]), Rays::sum(&tile[lo..hi]));
    let rate = |seen: f64, lit: f64, prior: f64| (lit + PRIOR_RAYS * prior) / (seen + PRIOR_RAYS);
    // With PRIOR_RAYS = 2 the tile's rate under the prior ½ is Laplace's rule.
    let group = rate(own_seen, own_lit, rate(tile_seen, tile_lit, 0.5));
    let r = own[cell];
    CACHE_FLOOR + (1.0 - CACHE_FLOOR) * rate(r.seen as f64, r.lit as f64, group)
}

/// Frames between rebuilds of the learned proposals, once the frames reach it (before,
/// they are rebuilt after frames 1, 2, 4, …, while the cache learns fastest).
pub const PROPOSAL_REBUILD: u64 = 128;

/// Pixels per tile of the visibility cache's prior.
pub const CACHE_TILE: usize = 8;

/// Neighbouring bins of a light whose rays together are the prior of each (see
/// [`VisCache`]).
pub const CACHE_GROUP: usize = 4;

/// What a prior weighs in a rate of the visibility cache, in rays.
const PRIOR_RAYS: f64 = 2.0;

/// The visibility cache's lowest estimate.
pub const CACHE_FLOOR: f64 = 0.05;

impl VisCache {
    fn new(bins: usize, lights: usize, pixels: usize, proposal: bool) -> VisCache {
        let row = lights * bins;
        VisCache {
            bins,
            lights,
            pixels,
            own: vec![Rays::default(); pixels * row],
            tile: vec![Rays::default(); pixels.div_ceil(CACHE_TILE) * row],
            proposal,
            frames: 0,
            tables: Arc::default(),
        }
    }

    fn guide(&self, pixel: usize) -> Guide<'_> {
        let n = self.lights * self.bins;
        let (row, tile) = (pixel * n, pixel / CACHE_TILE * n);
        Guide {
            own: &self.own[row..row + n],
            tile: &self.tile[tile..tile + n],
            bins: self.bins,
            proposal: self.tables.get(pixel).and_then(Option::as_ref),
        }
    }

    /// Teaches the cache a frame's shadow rays, two per pixel at most (`first[i]`, then
    /// `second[i]`, for pixel i). Then the frame is counted and the learned proposals
    /// rebuilt when due.
    fn learn(&mut self, p: &Prepared, first: &[Obs], second: &[Obs]) {
        let row = self.lights * self.bins;
        for i in 0..self.pixels {
            for obs in [first.get(i), second.get(i)] {
                let Some(&Some((light, t, visible))) = obs else {
                    continue;
                };
                let cell = Guide::cell(self.bins, light, t);
                self.own[i * row + cell].add(visible);
                self.tile[i / CACHE_TILE * row + cell].add(visible);
            }
        }
        self.frames += 1;
        let due = self.frames.is_power_of_two() || self.frames.is_multiple_of(PROPOSAL_REBUILD);
        if self.proposal && due {
            self.rebuild(p);
        }
    }

    /// Rebuilds every pixel's learned proposal from the current estimates.
    fn rebuild(&mut self, p: &Prepared) {
        let pixels = self.pixels;
        let tables = (0..pixels)
            .into_par_iter()
            .map_init(Vec::new, |weights, i| {
                p.cell_weights(Scene::pixel_centre(i, pixels), self.guide(i), weights);
                let total: f64 = weights.iter().sum();
                (total > 0.0 && total.is_finite()).then(|| AliasTable::new(weights))
            })
            .collect();
        self.tables = Arc::new(tables);
    }
}

/// The cells of a visibility cache of `bins` bins per light for `pixels` pixels and `lights`
/// lights, within [`limits::VISIBILITY_CACHE_CELLS`] (the bins themselves are checked with
/// the other settings, by [`Reuse::check`]).
pub fn cache_cells(pixels: usize, lights: usize, bins: u32) -> Result<u64> {
    limits::VISIBILITY_CACHE_CELLS.check(
        (pixels as u64)
            .saturating_mul(lights as u64)
            .saturating_mul(bins as u64),
    )
}

/// What a frame needs to know.
struct Frame<'a> {
    p: &'a Prepared,
    reuse: Reuse,
    m: u64,
    pixels: usize,
    control: &'a Control,
    cache: Option<&'a VisCache>,
}

impl Frame<'_> {
    /// The cache's estimate of the visibility of place t on `light` from pixel r (1 without).
    fn est(&self, r: usize, light: u32, t: f64) -> f64 {
        match self.cache {
            Some(c) => c.guide(r).at(light, t),
            None => 1.0,
        }
    }

    /// Whether the MIS weights' targets carry the cache's estimates. A combination's result
    /// is unbiased for any resampling target T_i > 0 on the support (T_i cancels out of its
    /// expectation), but its MIS weights must not depend on the samples they weigh. With
    /// temporal reuse the reservoirs carry samples whose own shadow rays taught the cache,
    /// so there the MIS weights use the targets without it (read there, the cache biases
    /// many-lights by +5 standard errors in `tests/scene.rs`); without temporal reuse every
    /// sample of a frame is newer than the cache, and the cache makes better MIS weights
    /// (a neighbour's sample that pixel i is not likely to see weighs less).
    fn cache_in_mis(&self) -> bool {
        self.cache.is_some() && self.reuse.temporal.is_none()
    }

    /// The cache's estimate in the MIS target of pixel r at q's sample (1 when not used).
    fn mis_est(&self, r: usize, q: &Input) -> f64 {
        if self.cache_in_mis() {
            self.est(r, q.r.light, q.r.t)
        } else {
            1.0
        }
    }

    fn x(&self, i: usize) -> Point {
        Scene::pixel_centre(i, self.pixels)
    }

    /// Runs `f(pixel, rng, tally)` for every pixel, in fixed groups with their own streams
    /// under `seed`; the results in pixel order and the counters.
    fn stage<T: Send>(
        &self,
        seed: u64,
        f: impl Fn(usize, &mut ChunkRng, &mut Scratch, &mut Tally) -> Result<T> + Sync,
    ) -> Result<(Vec<T>, Tally)> {
        let groups = self.pixels.div_ceil(PIXEL_GROUP);
        let parts: Vec<(Vec<T>, Tally)> = (0..groups)
            .into_par_iter()
            .map(|g| {
                if self.control.stop()? {
                    return Err(CoreError::Deadline);
                }
                let mut rng = chunk_rng(seed, g as u64);
                let (mut tally, mut scratch) = (Tally::default(), Scratch::default());
                let end = ((g + 1) * PIXEL_GROUP).min(self.pixels);
                let out = (g * PIXEL_GROUP..end)
                    .map(|i| f(i, &mut rng, &mut scratch, &mut tally))
                    .collect::<Result<Vec<T>>>()?;
                Ok((out, tally))
            })
            .collect::<Result<_>>()?;
        let mut tally = Tally::default();
        let mut out = Vec::with_capacity(self.pixels);
        for (o, t) in parts {
            out.extend(o);
            tally.add(&t);
        }
        Ok((out, tally))
    }

    /// Pixel i's RIS reservoir of M candidates, visibility-tested with visibility reuse.
    fn initial(
        &self,
        i: usize,
        rng: &mut ChunkRng,
        s: &mut Scratch,
        tally: &mut Tally,
    ) -> Result<(Res, Obs)> {
        let x = self.x(i);
        let sel = select_batch(
            &mut SceneBlocks {
                prepared: self.p,
                x,
                s,
                guide: self.cache.map(|c| c.guide(i)),
            },
            self.m,
            rng,
            Some(self.control),
        )?;
        tally.candidates += self.m;
        let c = self.m as f64;
        let Some((y, light, t)) = sel.item else {
            tally.nulls += 1;
            return Ok((
                Res {
                    c,
                    ..Res::default()
                },
                None,
            ));
        };
        let target = self.p.target(x, y, light) * self.est(i, light, t);
        let mut w = if target > 0.0 {
            sel.mean_weight / target
        } else {
            0.0
        };
        let mut obs = None;
        if self.reuse.visibility && w > 0.0 {
            let visible = self.p.visible(x, y, tally);
            obs = Some((light, t, visible));
            if !visible {
                w = 0.0;
            }
        }
        Ok((Res { y, light, t, w, c }, obs))
    }

    /// The resampling target of pixel `r` at the sample of input `q`. With visible targets
    /// the shadow ray from x_r is traced unless q belongs to r (its sample is then known to
    /// be visible from x_r: a reservoir with W > 0 only holds such samples).
    fn target(&self, r: usize, q: &Input, tally: &mut Tally) -> f64 {
        let x = self.x(r);
        let t = self.p.target(x, q.r.y, q.r.light) * self.mis_est(r, q);
        if t > 0.0
            && self.reuse.visible_targets()
            && r != q.owner
            && !self.p.visible(x, q.r.y, tally)
        {
            0.0
        } else {
            t
        }
    }

    /// Combines `inputs` (input 0 is pixel i's own) into pixel i's new reservoir.
    /// A sum of resampling weights beyond f64 (radiances near 10³⁰⁸) is an error, not a
    /// reservoir silently emptied.
    fn combine(
        &self,
        i: usize,
        inputs: &[Input],
        rng: &mut ChunkRng,
        tally: &mut Tally,
    ) -> Result<Res> {
        let n = inputs.len();
        let c_sum: f64 = inputs.iter().map(|q| q.r.c).sum();
        // Resampling weights w_q = m_q(y_q) T_i(y_q) W_q; an input without a sample (W = 0)
        // gives nothing, though its confidence and target still count in the others' m.
        let mut ws = [0.0f64; limits::REUSE_NEIGHBOURS.max as usize + 2];
        let mut total = 0.0;
        let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { 0.0 };
        for (qi, q) in inputs.iter().enumerate() {
            if !(q.r.w > 0.0) {
                continue;
            }
            let t_i = self.target(i, q, tally);
            if t_i == 0.0 {
                continue;
            }
            let m = match self.reuse.mis {
                Mis::Uniform => q.r.c / c_sum,
                Mis::Balance => {
                    let mut den = 0.0;
                    let mut own = 0.0;
                    for (ri, r) in inputs.iter().enumerate() {
                        let t = if ri == 0 {
                            t_i
                        } else {
                            self.target(r.owner, q, tally)
                        };
                        if ri == qi {
                            own = r.r.c * t;
                        }
                        den += r.r.c * t;
                    }
                    ratio(own, den)
                }
                Mis::Pairwise if n == 1 => 1.0,
                Mis::Pairwise => {
                    let k = (n - 1) as f64;
                    let c0 = inputs[0].r.c / k;
                    if qi == 0 {
                        inputs[1..]
                            .iter()
                            .map(|j| {
                                let share = (j.r.c + c0) / c_sum;
                                let t_j = self.target(j.owner, q, tally);
                                share * ratio(c0 * t_i, j.r.c * t_j + c0 * t_i)
                            })
                            .sum()
                    } else {
                        let share = (q.r.c + c0) / c_sum;
                        let t_q = self.target(q.owner, q, tally);
                        share * ratio(q.r.c * t_q, q.r.c * t_q + c0 * t_i)
                    }
                }
            };
            // T_i carries the cache's estimate, here or already in the MIS targets.
            let est = if self.cache_in_mis() {
                1.0
            } else {
                self.est(i, q.r.light, q.r.t)
            };
            ws[qi] = m * t_i * est * q.r.w;
            total += ws[qi];
        }
        let base = Res {
            c: c_sum,
            ..inputs[0].r
        };
        if !total.is_finite() {
            return Err(self.p.overflow(i, self.x(i), total));
        }
        if !(total > 0.0) {
            return Ok(Res { w: 0.0, ..base });
        }
        let u = rng.random::<f64>() * total;
        let mut acc = 0.0;
        let mut pick = None;
        for (qi, &w) in ws[..n].iter().enumerate() {
            if w > 0.0 {
                pick = Some(qi);
                acc += w;
                if u < acc {
                    break;
                }
            }
        }
        let Some(qi) = pick else {
            return Ok(Res { w: 0.0, ..base });
        };
        let q = &inputs[qi];
        // T_i(y) > 0 for the kept sample (its weight was positive), known without a new ray.
        let t = self.p.target(self.x(i), q.r.y, q.r.light) * self.est(i, q.r.light, q.r.t);
        Ok(Res {
            y: q.r.y,
            light: q.r.light,
            t: q.r.t,
            w: total / t,
            c: c_sum,
        })
    }

    /// k distinct neighbours of pixel i within the radius, uniformly (Floyd's sampling).
    fn neighbours(&self, i: usize, s: Spatial, rng: &mut ChunkRng, out: &mut Vec<usize>) {
        out.clear();
        let r = s.radius as usize;
        let lo = i.saturating_sub(r);
        let hi = (i + r).min(self.pixels - 1);
        let window = hi - lo; // pixels in [lo, hi] other than i
        let k = (s.k as usize).min(window);
        let to_pixel = |t: usize| if lo + t >= i { lo + t + 1 } else { lo + t };
        for j in window - k..window {
            let t = rng.random_range(0..=j);
            let p = to_pixel(t);
            out.push(if out.contains(&p) { to_pixel(j) } else { p });
        }
    }

    /// Pixel i's value of the frame: f(y) W = p̂_i(y) V_i(y) W.
    fn shade(&self, i: usize, r: &Res, tally: &mut Tally) -> Result<(f64, Obs)> {
        if !(r.w > 0.0) {
            return Ok((0.0, None));
        }
        let x = self.x(i);
        let t = self.p.target(x, r.y, r.light);
        // With visible targets a kept sample is visible from x_i; otherwise trace the ray.
        let (visible, obs) = if self.reuse.visible_targets() {
            (true, None)
        } else {
            let v = self.p.visible(x, r.y, tally);
            (v, Some((r.light, r.t, v)))
        };
        let v = if visible { t * r.w } else { 0.0 };
        if !v.is_finite() {
            return Err(self.p.overflow(i, x, v));
        }
        Ok((v, obs))
    }
}

/// Renders one frame (pass `frame` of the rendering under `seed`): each pixel's value, the
/// counters, and `history` advanced. `history` is left unchanged when the control stops it.
#[allow(clippy::too_many_arguments)]
pub(super) fn frame(
    p: &Prepared,
    reuse: Reuse,
    m: u64,
    pixels: usize,
    seed: u64,
    history: &mut History,
    control: &Control,
) -> Result<(Vec<f64>, Tally)> {
    if reuse.visibility_cache > 0 {
        let bins = reuse.visibility_cache as usize;
        let fits = matches!(&history.cache,
            Some(c) if c.bins == bins && c.pixels == pixels && c.lights == p.lights.len()
                && c.proposal == reuse.cache_proposal);
        if !fits {
            // Its size was checked with the settings (`Renderer::with_reuse`).
            history.cache = Some(VisCache::new(
                bins,
                p.lights.len(),
                pixels,
                reuse.cache_proposal,
            ));
        }
    } else {
        history.cache = None;
    }
    let f = Frame {
        p,
        reuse,
        m,
        pixels,
        control,
        cache: history.cache.as_ref(),
    };
    let stage_seed = |stage: u64| super::render::pass_seed(seed, stage + 1);
    let prev = &history.prev;
    let cap = reuse.temporal.map(|c| c * m as f64);
    let spatial = reuse
        .spatial
        .filter(|s| s.k > 0 && s.iterations > 0 && pixels > 1);
    // Initial candidates, visibility reuse, temporal reuse; without spatial reuse the
    // reservoir is final and is shaded in the same stage (one meeting of the threads per
    // frame instead of two, the same values: shading draws no random numbers).
    let (first, mut tally) = f.stage(stage_seed(0), |i, rng, s, tally| {
        let (own, obs) = f.initial(i, rng, s, tally)?;
        let r = match (cap, prev.get(i)) {
            (Some(cap), Some(old)) => {
                let old = Res {
                    c: old.c.min(cap),
                    ..*old
                };
                f.combine(
                    i,
                    &[Input { r: own, owner: i }, Input { r: old, owner: i }],
                    rng,
                    tally,
                )?
            }
            _ => own,
        };
        let shaded = match spatial {
            None => Some(f.shade(i, &r, tally)?),
            Some(_) => None,
        };
        Ok((r, obs, shaded))
    })?;
    let mut cur = Vec::with_capacity(pixels);
    let mut seen = Vec::with_capacity(pixels);
    let mut shaded = Vec::with_capacity(pixels);
    for (r, obs, sh) in first {
        cur.push(r);
        seen.push(obs);
        shaded.extend(sh);
    }
    // Spatial reuse, from the previous iteration's reservoirs, then shading.
    if let Some(s) = spatial {
        for it in 0..s.iterations as u64 {
            let from = &cur;
            let (next, t) = f.stage(stage_seed(1 + it), |i, rng, _, tally| {
                let mut picked = Vec::with_capacity(s.k as usize);
                f.neighbours(i, s, rng, &mut picked);
                let mut inputs = Vec::with_capacity(picked.len() + 1);
                inputs.push(Input {
                    r: from[i],
                    owner: i,
                });
                inputs.extend(picked.iter().map(|&j| Input {
                    r: from[j],
                    owner: j,
                }));
                f.combine(i, &inputs, rng, tally)
            })?;
            tally.add(&t);
            cur = next;
        }
        // Shading traces a shadow ray per pixel (without visibility reuse): on every core.
        let t;
        (shaded, t) = f.stage(stage_seed(0), |i, _, _, tally| f.shade(i, &cur[i], tally))?;
        tally.add(&t);
    }
    control.add_done(pixels as u64);
    let (values, shade_seen): (Vec<f64>, Vec<Obs>) = shaded.into_iter().unzip();
    if let Some(c) = history.cache.as_mut() {
        c.learn(p, &seen, &shade_seen);
    }
    if reuse.temporal.is_some() {
        history.prev = cur;
    }
    Ok((values, tally))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::scene::Scene;

    /// The estimate's three levels: with no rays it is the prior ½ above the floor; the
    /// tile's rays into any bin of the cell's group move it, those into the next group do
    /// not; the pixel's own rays in the group outweigh the tile's, and its rays in the cell
    /// outweigh the group's. A group is cut at the light's last bin.
    #[test]
    fn the_estimate_learns_from_the_tile_the_group_and_the_cell() {
        let bins = 6; // groups of 4 and 2 bins per light
        let est = |own: &[Rays], tile: &[Rays], cell| estimate(own, tile, bins, cell);
        let none = vec![Rays::default(); 2 * bins];
        let half = CACHE_FLOOR + (1.0 - CACHE_FLOOR) * 0.5;
        assert_eq!(est(&none, &none, 0), half);
        let rays = |seen, lit| Rays { seen, lit };
        // The tile saw bin 3 (group 0) occluded 98 times: every bin of group 0 darkens.
        let mut tile = none.clone();
        tile[3] = rays(98, 0);
        for cell in 0..4 {
            assert!(est(&none, &tile, cell) < 0.1, "{cell}");
        }
        // Bins 4 and 5 are the light's second group, and bin 6 starts the next light.
        for cell in [4, 5, 6] {
            assert_eq!(est(&none, &tile, cell), half, "{cell}");
        }
        // The pixel's own 20 lit rays into bin 1 outweigh the tile's prior in the group…
        let mut own = none.clone();
        own[1] = rays(20, 20);
        assert!(est(&own, &tile, 0) > 0.8, "{}", est(&own, &tile, 0));
        // …and 40 occluded rays into bin 0 itself outweigh the group's rate.
        own[0] = rays(40, 0);
        assert!(est(&own, &tile, 0) < 0.15, "{}", est(&own, &tile, 0));
        assert!(est(&own, &tile, 2) > 0.3, "{}", est(&own, &tile, 2));
        // All lit: the estimate nears 1 and never exceeds it.
        let lit = vec![rays(u32::MAX, u32::MAX); 2 * bins];
        let e = est(&lit, &lit, 5);
        assert!(e <= 1.0 && e > 0.999, "{e}");
    }

    /// The confidences of the pixels' reservoirs after `frames` frames of temporal reuse
    /// alone with confidence cap `cap` (× M).
    fn confidences(cap: f64, frames: u64) -> Vec<f64> {
        let p = Prepared::new(&Scene::builtin("penumbra").unwrap()).unwrap();
        let reuse = Reuse {
            spatial: None,
            temporal: Some(cap),
            visibility: false,
            mis: Mis::Pairwise,
            visibility_cache: 0,
            cache_proposal: false,
        };
        let (m, pixels) = (4u64, 32usize);
        let mut history = History::default();
        let control = Control::new();
        for t in 0..frames {
            frame(&p, reuse, m, pixels, t, &mut history, &control).unwrap();
        }
        history.prev.iter().map(|r| r.c).collect()
    }

    /// Each frame adds M to the temporal input's confidence, which the cap clips at C·M: after
    /// ten frames of M = 4 with C = 3 every lit pixel stands for 4 + 12 = 16 candidates, not
    /// the 40 an uncapped history reaches (so an old sample cannot stay for ever).
    #[test]
    fn the_confidence_cap_bounds_m() {
        let capped = confidences(3.0, 10);
        let free = confidences(1000.0, 10);
        assert!(capped.iter().all(|c| *c <= 16.0), "{capped:?}");
        assert!(
            capped.iter().filter(|c| **c == 16.0).count() > 16,
            "{capped:?}"
        );
        assert!(free.contains(&40.0), "{free:?}");
    }
}
