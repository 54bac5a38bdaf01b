//! Frames of guided sampling and ReSTIR: one sample per pixel, and what the next frame
//! inherits (the reservoirs, the guide).
//!
//! A frame runs, for every pixel i: RIS with M candidates towards the resampling target T_i
//! (g_i, or g_i · Ṽ_i with a guide), kept as a reservoir (y, W, c = M); for ReSTIR, then,
//! optionally its sample's shadow ray at once (*visibility reuse*: W = 0 when occluded, so
//! occluded samples do not spread), the combination with the same pixel's reservoir of the
//! previous frame (*temporal*, its confidence capped at cap × M) and, for some iterations,
//! with k neighbours (*spatial*, [`super::super::reuse`]). The pixel's value is f(y) · W =
//! g_i(y) V_i(y) W, with one shadow ray for the final sample unless its visibility is known.
//! After the frame the guide learns its shadow rays.
//!
//! Pixels are processed in fixed groups of [`PIXEL_GROUP`] with their own random streams,
//! so a frame depends only on its seed, never on the threads.

use std::sync::Arc;

use rayon::prelude::*;

use super::blocks::SceneBlocks;
use crate::core::error::{CoreError, Result};
use crate::core::parallel::Control;
use crate::core::sampling::{ChunkRng, Moments, chunk_rng, derive_seed, select_batch};
use crate::core::scene::guide::{Guide, Ray};
use crate::core::scene::lights::{Candidates, Prepared, Tally};
use crate::core::scene::method::{MethodSettings, SceneMethod};
use crate::core::scene::reuse::combine::{Combiner, Input, PixelReservoir};
use crate::core::scene::reuse::{Mis, Reuse, Spatial};

/// Pixels per random stream (and per task) within a stage of a frame.
pub const PIXEL_GROUP: usize = 16;

/// What a rendering in frames carries from one frame to the next.
#[derive(Debug, Clone, Default)]
pub(crate) struct History {
    /// The final reservoir of every pixel in the last frame (empty before the first, and
    /// without temporal reuse), and the scene of that frame.
    prev: Vec<PixelReservoir>,
    prev_scene: Option<Arc<Prepared>>,
    /// The guide, as the frames so far have taught it (None: not guided).
    guide: Option<Guide>,
}

/// One frame to render.
pub(crate) struct FrameSpec<'a> {
    /// The frame's scene (of a moving scene: its still scene at this frame).
    pub(crate) p: &'a Arc<Prepared>,
    pub(crate) method: SceneMethod,
    pub(crate) settings: &'a MethodSettings,
    pub(crate) pixels: usize,
    pub(crate) seed: u64,
    pub(crate) control: &'a Control,
}

/// What a frame's stages need.
struct Frame<'a> {
    comb: Combiner<'a>,
    m: u64,
    control: &'a Control,
}

impl Frame<'_> {
    /// Runs `f(pixel, rng, candidates, tally)` for every pixel, in fixed groups with their
    /// own streams under `seed`; the results in pixel order and the counters.
    fn stage<T: Send>(
        &self,
        seed: u64,
        f: impl Fn(usize, &mut ChunkRng, &mut Candidates, &mut Tally) -> Result<T> + Sync,
    ) -> Result<(Vec<T>, Tally)> {
        let (mut out, tally) = self.stages(&[seed], |_, i, rng, c, t| f(i, rng, c, t))?;
        Ok((out.pop().unwrap_or_default(), tally))
    }

    /// [`Frame::stage`] of several independent frames at once, frame k under `seeds[k]`:
    /// `f(k, pixel, …)` for every frame and pixel, each (frame, group) a task with the
    /// stream the frame's own stage gives the group; the results per frame in pixel order,
    /// and the counters.
    fn stages<T: Send>(
        &self,
        seeds: &[u64],
        f: impl Fn(usize, usize, &mut ChunkRng, &mut Candidates, &mut Tally) -> Result<T> + Sync,
    ) -> Result<(Vec<Vec<T>>, Tally)> {
        let pixels = self.comb.pixels;
        let groups = pixels.div_ceil(PIXEL_GROUP);
        let parts: Vec<(Vec<T>, Tally)> = (0..seeds.len() * groups)
            .into_par_iter()
            .map(|task| {
                if self.control.stop()? {
                    return Err(CoreError::Deadline);
                }
                let (k, g) = (task / groups, task % groups);
                let mut rng = chunk_rng(seeds[k], g as u64);
                let (mut tally, mut candidates) = (Tally::default(), Candidates::default());
                let end = ((g + 1) * PIXEL_GROUP).min(pixels);
                let out = (g * PIXEL_GROUP..end)
                    .map(|i| f(k, i, &mut rng, &mut candidates, &mut tally))
                    .collect::<Result<Vec<T>>>()?;
                Ok((out, tally))
            })
            .collect::<Result<_>>()?;
        let mut tally = Tally::default();
        let mut out: Vec<Vec<T>> = Vec::with_capacity(seeds.len());
        for (task, (o, t)) in parts.into_iter().enumerate() {
            if task % groups == 0 {
                out.push(Vec::with_capacity(pixels));
            }
            if let Some(frame) = out.last_mut() {
                frame.extend(o);
            }
            tally.add(&t);
        }
        Ok((out, tally))
    }

    /// Pixel i's RIS reservoir of M candidates, visibility-tested with visibility reuse.
    fn initial(
        &self,
        i: usize,
        rng: &mut ChunkRng,
        c: &mut Candidates,
        tally: &mut Tally,
    ) -> Result<(PixelReservoir, Ray)> {
        let comb = &self.comb;
        let x = comb.x(i);
        let sel = select_batch(
            &mut SceneBlocks {
                p: comb.p,
                x,
                c,
                guide: comb.guide.map(|g| g.pixel(i)),
            },
            self.m,
            rng,
            Some(self.control),
        )?;
        tally.candidates += self.m;
        let confidence = self.m as f64;
        let Some((y, light, t)) = sel.item else {
            tally.nulls += 1;
            let empty = PixelReservoir {
                c: confidence,
                ..PixelReservoir::default()
            };
            return Ok((empty, None));
        };
        // W = (1/M) Σw / T_i(y).
        let target = comb.p.target(x, y, light) * comb.visibility(i, light, t);
        let mut ucw = if target > 0.0 {
            sel.mean_weight / target
        } else {
            0.0
        };
        let mut ray = None;
        if comb.reuse.visibility && ucw > 0.0 {
            let visible = comb.p.visible(x, y, tally);
            ray = Some((light, t, visible));
            if !visible {
                ucw = 0.0;
            }
        }
        let r = PixelReservoir {
            y,
            light,
            t,
            ucw,
            c: confidence,
        };
        Ok((r, ray))
    }

    /// Pixel i's value of the frame: f(y) W = g_i(y) V_i(y) W.
    fn shade(&self, i: usize, r: &PixelReservoir, tally: &mut Tally) -> Result<(f64, Ray)> {
        if !(r.ucw > 0.0) {
            return Ok((0.0, None));
        }
        let comb = &self.comb;
        let x = comb.x(i);
        let g = comb.p.target(x, r.y, r.light);
        // With visible targets a kept sample is visible from x_i; otherwise trace the ray.
        let (visible, ray) = if comb.reuse.visible_targets() {
            (true, None)
        } else {
            let v = comb.p.visible(x, r.y, tally);
            (v, Some((r.light, r.t, v)))
        };
        let v = if visible { g * r.ucw } else { 0.0 };
        if !v.is_finite() {
            return Err(comb.p.overflow(i, x, v));
        }
        Ok((v, ray))
    }
}

impl Frame<'_> {
    /// Pixel i's own reservoir combined with its reservoir of the previous frame, `old`
    /// (its confidence capped at `cap`), under the temporal MIS weights `mis`.
    fn temporal(
        &self,
        (i, own, old): (usize, PixelReservoir, &PixelReservoir),
        (cap, mis): (f64, Mis),
        rng: &mut ChunkRng,
        tally: &mut Tally,
    ) -> Result<PixelReservoir> {
        let own = Input {
            r: own,
            owner: i,
            prior: false,
        };
        let old = Input {
            r: PixelReservoir {
                c: old.c.min(cap),
                ..*old
            },
            owner: i,
            prior: true,
        };
        self.comb.combine((i, &[own, old], mis), rng, tally)
    }

    /// One iteration of spatial reuse from the reservoirs `from`, under `seed`.
    fn spatial(
        &self,
        from: &[PixelReservoir],
        s: Spatial,
        seed: u64,
    ) -> Result<(Vec<PixelReservoir>, Tally)> {
        self.stage(seed, |i, rng, _, tally| {
            self.spatial_at(i, from, s, rng, tally)
        })
    }

    /// Pixel i's reservoir after one iteration of spatial reuse from the reservoirs `from`.
    fn spatial_at(
        &self,
        i: usize,
        from: &[PixelReservoir],
        s: Spatial,
        rng: &mut ChunkRng,
        tally: &mut Tally,
    ) -> Result<PixelReservoir> {
        let mut picked = Vec::with_capacity(s.k as usize);
        self.comb.neighbours(i, s, rng, &mut picked);
        let mut inputs = Vec::with_capacity(picked.len() + 1);
        inputs.extend([i].iter().chain(&picked).map(|&j| Input {
            r: from[j],
            owner: j,
            prior: false,
        }));
        self.comb
            .combine((i, &inputs, self.comb.reuse.mis), rng, tally)
    }
}

/// The reuse a frame of `spec` runs (guided sampling reuses nothing: its frame is ReSTIR's
/// without the reuse steps), with `history`'s guide made ready for it (a new one when the
/// settings, lights or pixels changed; none when the method is not guided).
fn ready(spec: &FrameSpec<'_>, history: &mut History) -> Reuse {
    let (p, pixels, settings) = (&**spec.p, spec.pixels, spec.settings);
    if spec.method.guided(&settings.reuse) {
        let lights = p.light_count();
        let fits = matches!(&history.guide, Some(g) if g.fits(settings.guide, lights, pixels));
        if !fits {
            // Its size was checked with the settings (`Sampler::new`).
            history.guide = Some(Guide::new(settings.guide, lights, pixels));
        }
    } else {
        history.guide = None;
    }
    // The previous frame's reservoirs live in its scene: another one (a moving scene) is
    // the temporal inputs' domain; one with other lights has nothing to give.
    if let Some(q) = &history.prev_scene
        && q.light_count() != p.light_count()
    {
        history.prev.clear();
    }
    match spec.method {
        SceneMethod::Restir => settings.reuse,
        SceneMethod::Is | SceneMethod::Ris | SceneMethod::StreamingRis | SceneMethod::Guided => {
            Reuse {
                spatial: None,
                temporal: None,
                visibility: false,
                ..settings.reuse
            }
        }
    }
}

/// Renders one frame: each pixel's value, the counters, and `history` advanced. `history`
/// is left unchanged when the control stops it.
pub(crate) fn frame(spec: &FrameSpec<'_>, history: &mut History) -> Result<(Vec<f64>, Tally)> {
    let (p, pixels) = (&**spec.p, spec.pixels);
    let reuse = ready(spec, history);
    let prior = match &history.prev_scene {
        Some(q) if !Arc::ptr_eq(q, spec.p) && q.light_count() == p.light_count() => Some(&**q),
        _ => None,
    };
    let f = Frame {
        comb: Combiner {
            p,
            pixels,
            reuse,
            guide: history.guide.as_ref(),
            prior,
        },
        m: spec.settings.m_of(spec.method),
        control: spec.control,
    };
    let stage_seed = |stage: u64| derive_seed(spec.seed, stage + 1);
    let prev = &history.prev;
    let cap = reuse.temporal.map(|c| c * f.m as f64);
    let temporal_mis = reuse.temporal_weights();
    let spatial = reuse.spatial_for(pixels);
    // Initial candidates, visibility reuse, temporal reuse; without spatial reuse the
    // reservoir is final and is shaded in the same stage (one meeting of the threads per
    // frame instead of two, the same values: shading draws no random numbers).
    let (first, mut tally) = f.stage(stage_seed(0), |i, rng, c, tally| {
        let (own, ray) = f.initial(i, rng, c, tally)?;
        let r = match (cap, prev.get(i)) {
            (Some(cap), Some(old)) => f.temporal((i, own, old), (cap, temporal_mis), rng, tally)?,
            _ => own,
        };
        let shaded = match spatial {
            None => Some(f.shade(i, &r, tally)?),
            Some(_) => None,
        };
        Ok((r, ray, shaded))
    })?;
    let mut cur = Vec::with_capacity(pixels);
    let mut rays = Vec::with_capacity(pixels);
    let mut shaded = Vec::with_capacity(pixels);
    for (r, ray, sh) in first {
        cur.push(r);
        rays.push(ray);
        shaded.extend(sh);
    }
    // Spatial reuse, from the previous iteration's reservoirs, then shading.
    if let Some(s) = spatial {
        for it in 0..s.iterations as u64 {
            let (next, t) = f.spatial(&cur, s, stage_seed(1 + it))?;
            tally.add(&t);
            cur = next;
        }
        // Shading traces a shadow ray per pixel (without visibility reuse): on every core.
        let t;
        (shaded, t) = f.stage(stage_seed(0), |i, _, _, tally| f.shade(i, &cur[i], tally))?;
        tally.add(&t);
    }
    spec.control.add_done(pixels as u64);
    let (values, shade_rays): (Vec<f64>, Vec<Ray>) = shaded.into_iter().unzip();
    if let Some(g) = history.guide.as_mut() {
        g.learn(p, &rays, &shade_rays);
    }
    if reuse.temporal.is_some() {
        history.prev = cur;
        history.prev_scene = Some(spec.p.clone());
    }
    Ok((values, tally))
}

/// Whether the frames of one pass can run pixel by pixel ([`pixelwise_frames`]): without
/// spatial reuse and without a guide, pixel i's reservoir of frame f + 1 depends only on
/// pixel i's of frame f.
fn pixelwise(spec: &FrameSpec<'_>) -> bool {
    let reuse = &spec.settings.reuse;
    spec.method == SceneMethod::Restir
        && reuse.spatial_for(spec.pixels).is_none()
        && !spec.method.guided(reuse)
}

/// `frames` frames at the scene of `spec`, frame f under the seed `seed_of(f)` (`spec`'s
/// own seed unused), each pixel's values of them folded into its moments, in order: the
/// moments, the counters and `history` advanced past the last frame, or `history` as it
/// was when `spec.control` stops them. The same numbers, bit for bit, as [`frame`] called
/// for each frame; where each pixel's chain of reservoirs is its own ([`pixelwise`]) a
/// group of pixels runs all its frames in one task, and where the frames are independent
/// ([`independent`]) a batch of them runs each stage together: one meeting of the threads
/// per stage of a pass instead of one per stage of each frame (at 60 frames of 256 pixels a
/// pass, the meetings and the frames' buffers cost more than the frames' work).
pub(crate) fn frames(
    spec: &FrameSpec<'_>,
    (frames, seed_of): (u64, &(dyn Fn(u64) -> u64 + Sync)),
    history: &mut History,
) -> Result<(Vec<Moments>, Tally)> {
    let pixels = spec.pixels;
    if pixelwise(spec) {
        return pixelwise_frames(spec, (frames, seed_of), history);
    }
    if independent(spec) {
        return independent_frames(spec, (frames, seed_of), history);
    }
    // One frame leaves the history as it was when it is stopped (`frame`), so it needs no
    // copy (every frame of an animation: a guide's counts are megabytes); several are
    // folded in only when all are done.
    let mut copy = (frames > 1).then(|| history.clone());
    let mut moments = vec![Moments::default(); pixels];
    let mut tally = Tally::default();
    for f in 0..frames {
        let h = copy.as_mut().unwrap_or(&mut *history);
        let (values, t) = frame(
            &FrameSpec {
                seed: seed_of(f),
                ..*spec
            },
            h,
        )?;
        for (mo, v) in moments.iter_mut().zip(values) {
            mo.add(v);
        }
        tally.add(&t);
    }
    if let Some(h) = copy {
        *history = h;
    }
    Ok((moments, tally))
}

/// [`frames`] where each pixel's chain is its own: every group of [`PIXEL_GROUP`] pixels
/// runs all the frames in one task, frame f of group g drawing from the stream [`frame`]
/// gives it (`chunk_rng` of the frame's first stage seed and g), so the numbers are the
/// same. Only the first frame meets the previous scene (a moving scene); the later ones
/// reuse the reservoirs of the frame before, at the same scene.
fn pixelwise_frames(
    spec: &FrameSpec<'_>,
    (frames, seed_of): (u64, &(dyn Fn(u64) -> u64 + Sync)),
    history: &mut History,
) -> Result<(Vec<Moments>, Tally)> {
    let (p, pixels) = (&**spec.p, spec.pixels);
    // Made ready on a copy (no guide: a vector of reservoirs), kept only when all is done.
    let mut next = history.clone();
    let reuse = ready(spec, &mut next);
    let prior = match &next.prev_scene {
        Some(q) if !Arc::ptr_eq(q, spec.p) && q.light_count() == p.light_count() => Some(&**q),
        _ => None,
    };
    let frame_at = |prior| Frame {
        comb: Combiner {
            p,
            pixels,
            reuse,
            guide: None,
            prior,
        },
        m: spec.settings.m_of(spec.method),
        control: spec.control,
    };
    let (first, later) = (frame_at(prior), frame_at(None));
    let cap = reuse.temporal.map(|c| c * first.m as f64);
    let temporal_mis = reuse.temporal_weights();
    let prev = &next.prev;
    type Group = (Vec<Moments>, Vec<Option<PixelReservoir>>, Tally);
    let parts: Vec<Group> = (0..pixels.div_ceil(PIXEL_GROUP))
        .into_par_iter()
        .map(|g| {
            let range = g * PIXEL_GROUP..((g + 1) * PIXEL_GROUP).min(pixels);
            let mut kept: Vec<Option<PixelReservoir>> =
                range.clone().map(|i| prev.get(i).copied()).collect();
            let mut moments = vec![Moments::default(); range.len()];
            let (mut tally, mut candidates) = (Tally::default(), Candidates::default());
            for f in 0..frames {
                if spec.control.stop()? {
                    return Err(CoreError::Deadline);
                }
                let fr = if f == 0 { &first } else { &later };
                let mut rng = chunk_rng(derive_seed(seed_of(f), 1), g as u64);
                for (k, i) in range.clone().enumerate() {
                    let (own, _) = fr.initial(i, &mut rng, &mut candidates, &mut tally)?;
                    let r = match (cap, &kept[k]) {
                        (Some(cap), Some(old)) => {
                            fr.temporal((i, own, old), (cap, temporal_mis), &mut rng, &mut tally)?
                        }
                        _ => own,
                    };
                    moments[k].add(fr.shade(i, &r, &mut tally)?.0);
                    if cap.is_some() {
                        kept[k] = Some(r);
                    }
                }
                spec.control.add_done(range.len() as u64);
            }
            Ok((moments, kept, tally))
        })
        .collect::<Result<_>>()?;
    let mut moments = Vec::with_capacity(pixels);
    let mut kept = Vec::with_capacity(pixels);
    let mut tally = Tally::default();
    for (m, k, t) in parts {
        moments.extend(m);
        kept.extend(k);
        tally.add(&t);
    }
    if cap.is_some() && frames > 0 {
        // Every pixel kept a reservoir in each frame.
        next.prev = kept.into_iter().flatten().collect();
        next.prev_scene = Some(spec.p.clone());
    }
    *history = next;
    Ok((moments, tally))
}

/// Whether the frames of one pass are independent of each other ([`independent_frames`]):
/// ReSTIR without temporal reuse and without a guide (with spatial reuse; without it the
/// frames run [`pixelwise`]).
fn independent(spec: &FrameSpec<'_>) -> bool {
    let reuse = &spec.settings.reuse;
    spec.method == SceneMethod::Restir && reuse.temporal.is_none() && !reuse.guide
}

/// Reservoirs held at once by [`independent_frames`] (a few megabytes): as many frames as
/// fit run each stage together.
const BATCH_RESERVOIRS: usize = 1 << 16;

/// [`frames`] of independent frames: a batch of them runs each stage (initial candidates,
/// each spatial iteration, shading) in one meeting of the threads, frame k's groups with the
/// streams its own stages give them, so the numbers are those of [`frame`] after [`frame`];
/// the values are folded in frame by frame, in order.
fn independent_frames(
    spec: &FrameSpec<'_>,
    (frames, seed_of): (u64, &(dyn Fn(u64) -> u64 + Sync)),
    history: &mut History,
) -> Result<(Vec<Moments>, Tally)> {
    let pixels = spec.pixels;
    let mut next = history.clone();
    let reuse = ready(spec, &mut next);
    let f = Frame {
        comb: Combiner {
            p: spec.p,
            pixels,
            reuse,
            guide: None,
            prior: None,
        },
        m: spec.settings.m_of(spec.method),
        control: spec.control,
    };
    let spatial = reuse.spatial_for(pixels);
    let batch = (BATCH_RESERVOIRS / pixels.max(1)).max(1) as u64;
    let mut moments = vec![Moments::default(); pixels];
    let mut tally = Tally::default();
    let mut start = 0;
    while start < frames {
        let end = (start + batch).min(frames);
        let stage_seeds = |stage: u64| -> Vec<u64> {
            (start..end)
                .map(|k| derive_seed(seed_of(k), stage + 1))
                .collect()
        };
        let (mut cur, t) = f.stages(&stage_seeds(0), |_, i, rng, c, tally| {
            Ok(f.initial(i, rng, c, tally)?.0)
        })?;
        tally.add(&t);
        if let Some(s) = spatial {
            for it in 0..s.iterations as u64 {
                let (after, t) = f.stages(&stage_seeds(1 + it), |k, i, rng, _, tally| {
                    f.spatial_at(i, &cur[k], s, rng, tally)
                })?;
                tally.add(&t);
                cur = after;
            }
        }
        // Shading draws no random numbers.
        let (shaded, t) = f.stages(&stage_seeds(0), |k, i, _, _, tally| {
            Ok(f.shade(i, &cur[k][i], tally)?.0)
        })?;
        tally.add(&t);
        for values in shaded {
            for (mo, v) in moments.iter_mut().zip(values) {
                mo.add(v);
            }
            spec.control.add_done(pixels as u64);
        }
        start = end;
    }
    *history = next;
    Ok((moments, tally))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::scene::reuse::TemporalMis;
    use crate::core::scene::{Reuse, Scene};

    /// The confidences of the pixels' reservoirs after `frames` frames of temporal reuse
    /// alone with confidence cap `cap` (× M).
    fn confidences(cap: f64, frames: u64) -> Vec<f64> {
        let p = Prepared::new(&Scene::builtin("penumbra").unwrap()).unwrap();
        let settings = MethodSettings {
            m: Some(4),
            reuse: Reuse {
                spatial: None,
                temporal: Some(cap),
                visibility: false,
                mis: Mis::Pairwise,
                guide: false,
                ..Reuse::default()
            },
            ..MethodSettings::default()
        };
        let mut history = History::default();
        let control = Control::new();
        for t in 0..frames {
            let spec = FrameSpec {
                p: &p,
                method: SceneMethod::Restir,
                settings: &settings,
                pixels: 32,
                seed: t,
                control: &control,
            };
            frame(&spec, &mut history).unwrap();
        }
        history.prev.iter().map(|r| r.c).collect()
    }

    /// The frames of one pass rendered one by one with [`frame`]: each pixel's moments and
    /// the counters.
    fn frames_one_by_one(
        spec: &FrameSpec<'_>,
        (frames, seed_of): (u64, &dyn Fn(u64) -> u64),
        history: &mut History,
    ) -> (Vec<Moments>, Tally) {
        let mut moments = vec![Moments::default(); spec.pixels];
        let mut tally = Tally::default();
        for f in 0..frames {
            let one = FrameSpec {
                seed: seed_of(f),
                ..*spec
            };
            let (values, t) = frame(&one, history).unwrap();
            for (m, v) in moments.iter_mut().zip(values) {
                m.add(v);
            }
            tally.add(&t);
        }
        (moments, tally)
    }

    /// The same moments, bit for bit, and the same counters.
    fn assert_same(got: (&[Moments], &Tally), want: (&[Moments], &Tally), spec: &FrameSpec<'_>) {
        let reuse = spec.settings.reuse.label();
        assert!(got.0 == want.0, "{} pixels, {reuse}", spec.pixels);
        let counts = |t: &Tally| (t.candidates, t.shadow_tests, t.nulls);
        assert_eq!(counts(got.1), counts(want.1), "{reuse}");
    }

    /// Several frames of a pass at each of 4 frames of a moving scene, with temporal
    /// reuse under each MIS choice (and without): the pixel-by-pixel path gives the values,
    /// counters and kept reservoirs of one [`frame`] after another, bit for bit (it only
    /// changes which thread runs what).
    #[test]
    fn pixelwise_frames_are_the_frames_one_by_one() {
        let scene = Scene::builtin("swinging-lamp").unwrap();
        let scenes: Vec<Arc<Prepared>> = (0..4)
            .map(|t| Prepared::new(&scene.at_frame(t * 7)).unwrap())
            .collect();
        for (temporal, temporal_mis) in [
            (Some(1.0), TemporalMis::Prior),
            (Some(20.0), TemporalMis::Current),
            (Some(5.0), TemporalMis::Uniform),
            (None, TemporalMis::Prior),
        ] {
            let settings = MethodSettings {
                m: Some(4),
                reuse: Reuse {
                    temporal,
                    temporal_mis,
                    ..Reuse::moving()
                },
                ..MethodSettings::default()
            };
            let control = Control::new();
            let (mut fused, mut one_by_one) = (History::default(), History::default());
            for (t, p) in scenes.iter().enumerate() {
                let spec = FrameSpec {
                    p,
                    method: SceneMethod::Restir,
                    settings: &settings,
                    pixels: 37,
                    seed: 0,
                    control: &control,
                };
                assert!(pixelwise(&spec));
                let seed_of = |f: u64| derive_seed(99, 10 * t as u64 + f);
                let (moments, tally) = frames(&spec, (5, &seed_of), &mut fused).unwrap();
                let want = frames_one_by_one(&spec, (5, &seed_of), &mut one_by_one);
                assert_same((&moments, &tally), (&want.0, &want.1), &spec);
                assert_eq!(fused.prev, one_by_one.prev);
                assert_eq!(fused.prev.len(), if temporal.is_some() { 37 } else { 0 });
            }
        }
    }

    /// Several independent frames of a pass (spatial reuse, no temporal reuse) at each of 3
    /// frames of a moving scene, under each MIS choice, with and without visibility reuse,
    /// and with so many pixels that a pass runs in several batches: the batched stages give
    /// the values and counters of one [`frame`] after another, bit for bit.
    #[test]
    fn independent_frames_are_the_frames_one_by_one() {
        let scene = Scene::builtin("swinging-lamp").unwrap();
        let scenes: Vec<Arc<Prepared>> = (0..3)
            .map(|t| Prepared::new(&scene.at_frame(t * 11)).unwrap())
            .collect();
        let cases = [
            (37, 5, (2, 8, 1), true, Mis::Pairwise),
            (37, 5, (3, 4, 2), false, Mis::Balance),
            (37, 3, (2, 8, 1), true, Mis::Uniform),
            // 65 536 / 30 000: two frames a batch, three batches.
            (30_000, 5, (1, 4, 1), true, Mis::Pairwise),
        ];
        for (pixels, spp, (k, radius, iterations), visibility, mis) in cases {
            let settings = MethodSettings {
                m: Some(2),
                reuse: Reuse {
                    spatial: Some(Spatial {
                        k,
                        radius,
                        iterations,
                    }),
                    temporal: None,
                    visibility,
                    mis,
                    guide: false,
                    ..Reuse::default()
                },
                ..MethodSettings::default()
            };
            let control = Control::new();
            let (mut batched, mut one_by_one) = (History::default(), History::default());
            for (t, p) in scenes.iter().enumerate() {
                let spec = FrameSpec {
                    p,
                    method: SceneMethod::Restir,
                    settings: &settings,
                    pixels,
                    seed: 0,
                    control: &control,
                };
                assert!(independent(&spec) && !pixelwise(&spec));
                let seed_of = |f: u64| derive_seed(7, 10 * t as u64 + f);
                let (moments, tally) = frames(&spec, (spp, &seed_of), &mut batched).unwrap();
                let want = frames_one_by_one(&spec, (spp, &seed_of), &mut one_by_one);
                assert_same((&moments, &tally), (&want.0, &want.1), &spec);
            }
        }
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
