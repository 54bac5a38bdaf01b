//! One combination of reservoirs (see [`super`] for the MIS weights), and the choice of
//! spatial neighbours.

use rand::RngExt;

use super::{Mis, Reuse, Spatial, TemporalMis};
use crate::core::error::Result;
use crate::core::limits;
use crate::core::sampling::{ChunkRng, Total};
use crate::core::scene::Scene;
use crate::core::scene::geometry::Point;
use crate::core::scene::guide::Guide;
use crate::core::scene::lights::{Prepared, Tally};

/// A pixel's reservoir between the stages of a frame: its sample (a point on a light, and
/// its place t ∈ [0, 1) along it), the sample's unbiased contribution weight W and its
/// confidence c.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct PixelReservoir {
    pub(crate) y: Point,
    pub(crate) light: u32,
    pub(crate) t: f64,
    /// W (0: no sample, or it was found occluded): E[f(y) · W] = ∫f.
    pub(crate) ucw: f64,
    /// c: the candidates this reservoir stands for.
    pub(crate) c: f64,
}

/// One input of a combination: a reservoir, the pixel it belongs to, and whether it comes
/// from the previous frame (then its sample is shifted into this frame: the same light, the
/// same place t along it).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Input {
    pub(crate) r: PixelReservoir,
    pub(crate) owner: usize,
    pub(crate) prior: bool,
}

/// An input's sample as this frame sees it.
#[derive(Debug, Clone, Copy)]
struct Sample {
    light: u32,
    t: f64,
    /// Its point in this frame.
    y: Point,
    /// Its contribution weight in this frame: W times the shift's Jacobian.
    ucw: f64,
    owner: usize,
    prior: bool,
    /// Whether its visibility from its owner is known in this frame's geometry (a reservoir
    /// with W > 0 holds a visible sample where it was tested).
    known: bool,
}

/// What a combination needs to know: the scene, the pixels, the reuse settings, the guide
/// the frame reads (None without one), and the previous frame's scene when it differs from
/// this one's (a moving scene; None in a still one).
pub(crate) struct Combiner<'a> {
    pub(crate) p: &'a Prepared,
    pub(crate) pixels: usize,
    pub(crate) reuse: Reuse,
    pub(crate) guide: Option<&'a Guide>,
    pub(crate) prior: Option<&'a Prepared>,
}

impl Combiner<'_> {
    /// The receiver point of pixel i.
    pub(crate) fn x(&self, i: usize) -> Point {
        Scene::pixel_centre(i, self.pixels)
    }

    /// Ṽ of place t on `light` from pixel r (1 without a guide).
    pub(crate) fn visibility(&self, r: usize, light: u32, t: f64) -> f64 {
        match self.guide {
            Some(g) => g.pixel(r).visibility(light, t),
            None => 1.0,
        }
    }

    /// Whether the MIS weights' targets carry the guide's Ṽ. A combination's result is
    /// unbiased for any resampling target T_i > 0 on the support (T_i cancels out of its
    /// expectation), but its MIS weights must not depend on the samples they weigh. With
    /// temporal reuse the reservoirs carry samples whose own shadow rays taught the guide,
    /// so there the MIS weights use the targets without Ṽ (read there, Ṽ biases many-lights
    /// measurably: `tests/it/scene_bias.rs`); without temporal reuse every sample of a frame
    /// is newer than the guide, and Ṽ makes better MIS weights (a neighbour's sample that
    /// pixel i is not likely to see weighs less).
    pub(crate) fn guide_in_mis(&self) -> bool {
        self.guide.is_some() && self.reuse.temporal.is_none()
    }

    /// Input `q`'s sample in this frame: a previous frame's sample shifted to the same light
    /// and place t, its W times the Jacobian |dy/dy_prior| = (this frame's light length) /
    /// (the previous frame's), 1 under rotation and translation.
    fn sample(&self, q: &Input) -> Sample {
        let r = &q.r;
        let (y, ucw, known) = match self.prior {
            Some(prior) if q.prior => {
                let (now, then) = (
                    &self.p.lights[r.light as usize],
                    &prior.lights[r.light as usize],
                );
                (now.point(r.t), r.ucw * (now.length / then.length), false)
            }
            _ => (r.y, r.ucw, true),
        };
        Sample {
            light: r.light,
            t: r.t,
            y,
            ucw,
            owner: q.owner,
            prior: q.prior,
            known,
        }
    }

    /// The target T_r of pixel `r` in this frame at sample `s` (the MIS target: Ṽ only where
    /// [`Combiner::guide_in_mis`]). With visible targets the shadow ray from x_r is traced
    /// unless the sample's visibility from x_r is known.
    fn target(&self, r: usize, s: &Sample, tally: &mut Tally) -> f64 {
        let x = self.x(r);
        let v = if self.guide_in_mis() {
            self.visibility(r, s.light, s.t)
        } else {
            1.0
        };
        let t = self.p.target(x, s.y, s.light) * v;
        if t > 0.0
            && self.reuse.visible_targets()
            && !(s.known && r == s.owner)
            && !self.p.visible(x, s.y, tally)
        {
            0.0
        } else {
            t
        }
    }

    /// The density of input `r`'s domain at sample `s`, for the MIS weights: this frame's
    /// target T_r, except for a previous frame's input under `temporal-mis prior` in a
    /// moving scene, whose target is the previous frame's at the sample's place there, times
    /// the inverse shift's Jacobian (GRIS; the course's "prior frame's target"). With
    /// visible targets that traces the ray in the previous frame's geometry.
    fn density(&self, r: &Input, s: &Sample, tally: &mut Tally) -> f64 {
        let prior = match self.prior {
            Some(p) if r.prior && self.reuse.temporal_mis == TemporalMis::Prior => p,
            _ => return self.target(r.owner, s, tally),
        };
        let x = self.x(r.owner);
        let (then, now) = (
            &prior.lights[s.light as usize],
            &self.p.lights[s.light as usize],
        );
        let y = then.point(s.t);
        let t = then.target(x, y);
        let known = s.prior && s.owner == r.owner;
        if t > 0.0 && self.reuse.visible_targets() && !known && !prior.visible(x, y, tally) {
            0.0
        } else {
            t * (then.length / now.length)
        }
    }

    /// m_q(y_q): input `qi`'s MIS weight among `inputs` under `mis`, at its sample `s`, whose
    /// target at pixel i is `t_i`.
    fn mis_weight(
        &self,
        (inputs, mis): (&[Input], Mis),
        qi: usize,
        s: &Sample,
        t_i: f64,
        tally: &mut Tally,
    ) -> f64 {
        let n = inputs.len();
        let q = &inputs[qi];
        let c_sum: f64 = inputs.iter().map(|q| q.r.c).sum();
        let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { 0.0 };
        match mis {
            Mis::Uniform => q.r.c / c_sum,
            Mis::Balance => {
                let mut den = 0.0;
                let mut own = 0.0;
                for (ri, r) in inputs.iter().enumerate() {
                    let t = if ri == 0 {
                        t_i
                    } else {
                        self.density(r, s, tally)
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
                            let t_j = self.density(j, s, tally);
                            share * ratio(c0 * t_i, j.r.c * t_j + c0 * t_i)
                        })
                        .sum()
                } else {
                    let share = (q.r.c + c0) / c_sum;
                    let t_q = self.density(q, s, tally);
                    share * ratio(q.r.c * t_q, q.r.c * t_q + c0 * t_i)
                }
            }
        }
    }

    /// Combines `inputs` (input 0 is pixel i's own, of this frame) into pixel i's new
    /// reservoir, with the MIS weights `mis` (see [`super`]). A sum of resampling weights
    /// beyond f64 (radiances near 10³⁰⁸) is an error, not a reservoir silently emptied.
    pub(crate) fn combine(
        &self,
        (i, inputs, mis): (usize, &[Input], Mis),
        rng: &mut ChunkRng,
        tally: &mut Tally,
    ) -> Result<PixelReservoir> {
        let n = inputs.len();
        let c_sum: f64 = inputs.iter().map(|q| q.r.c).sum();
        // Resampling weights w_q = m_q(y_q) T_i(y_q) W_q; an input without a sample (W = 0)
        // gives nothing, though its confidence and target still count in the others' m.
        // The picked input's sample is made again below rather than kept for every input
        // (an array of them is 2 KB to clear for every pixel and frame).
        let mut ws = [0.0f64; limits::REUSE_NEIGHBOURS.max as usize + 2];
        for (qi, q) in inputs.iter().enumerate() {
            let s = self.sample(q);
            if !(s.ucw > 0.0) {
                continue;
            }
            let t_i = self.target(i, &s, tally);
            if t_i == 0.0 {
                continue;
            }
            let m = self.mis_weight((inputs, mis), qi, &s, t_i, tally);
            // T_i carries the guide's Ṽ, here or already in the MIS targets.
            let v = if self.guide_in_mis() {
                1.0
            } else {
                self.visibility(i, s.light, s.t)
            };
            ws[qi] = m * t_i * v * s.ucw;
            if !ws[qi].is_finite() {
                return Err(self.p.overflow(i, self.x(i), ws[qi]));
            }
        }
        let base = PixelReservoir {
            c: c_sum,
            ..inputs[0].r
        };
        // The one weighted pick (lane sums: the same bits at every vector level).
        let total = Total::of(&ws[..n]);
        let sum = total.value();
        if !sum.is_finite() {
            return Err(self.p.overflow(i, self.x(i), sum));
        }
        // Nothing to pick: no random number is drawn.
        if !(sum > 0.0) {
            return Ok(PixelReservoir { ucw: 0.0, ..base });
        }
        let Some(s) = total
            .pick(&ws[..n], rng.random::<f64>())
            .and_then(|qi| inputs.get(qi).map(|q| self.sample(q)))
        else {
            return Ok(PixelReservoir { ucw: 0.0, ..base });
        };
        // T_i(y) > 0 for the kept sample (its weight was positive), known without a new ray.
        let t = self.p.target(self.x(i), s.y, s.light) * self.visibility(i, s.light, s.t);
        Ok(PixelReservoir {
            y: s.y,
            light: s.light,
            t: s.t,
            ucw: sum / t,
            c: c_sum,
        })
    }

    /// k distinct neighbours of pixel i within the radius, uniformly (Floyd's sampling).
    pub(crate) fn neighbours(
        &self,
        i: usize,
        s: Spatial,
        rng: &mut ChunkRng,
        out: &mut Vec<usize>,
    ) {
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
}
