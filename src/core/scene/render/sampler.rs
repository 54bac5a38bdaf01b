//! What a rendering carries from pass to pass, whatever it does with the samples: the method
//! and what it reads, the seed, the passes and samples drawn so far, and the frames'
//! history. The accumulating [`super::Renderer`] and the frame-by-frame
//! [`super::Animator`] both draw their passes here.

use std::sync::Arc;

use super::frames::{self, History};
use super::independent;
use crate::core::error::Result;
use crate::core::limits;
use crate::core::parallel::Control;
use crate::core::sampling::{Moments, derive_seed};
use crate::core::scene::lights::{Prepared, Tally};
use crate::core::scene::method::{MethodSettings, SceneMethod};

/// Mixed into the seed of frames, whose streams are drawn per pixel group rather than per
/// output.
const FRAME_SEED: u64 = 0x5265_5354_4952_2020;

/// The passes of one method: independent samples of pass k under [`derive_seed`]`(seed, k)`;
/// frame f (counting every frame drawn) under [`derive_seed`]`(seed ^ FRAME_SEED, f)`.
#[derive(Debug, Clone)]
pub(super) struct Sampler {
    pub(super) method: SceneMethod,
    pub(super) settings: MethodSettings,
    /// The method's M ([`MethodSettings::m_of`]).
    pub(super) m: u64,
    seed: u64,
    pixels: usize,
    /// Passes and samples per pixel (frames) drawn so far.
    passes: u64,
    samples: u64,
    history: History,
}

impl Sampler {
    /// A sampler of `pixels` pixels, its settings checked against the limits (with a guide,
    /// its size for `lights` lights too: the frames build it without another look).
    pub(super) fn new(
        method: SceneMethod,
        settings: &MethodSettings,
        pixels: usize,
        lights: usize,
        seed: u64,
    ) -> Result<Sampler> {
        settings.check(method)?;
        limits::PIXELS.check(pixels as u64)?;
        if method.guided(&settings.reuse) {
            settings.guide.cells(pixels, lights)?;
        }
        Ok(Sampler {
            method,
            settings: *settings,
            m: settings.m_of(method),
            seed,
            pixels,
            passes: 0,
            samples: 0,
            history: History::default(),
        })
    }

    /// Renders one pass of `spp` samples per pixel at the scene `p` into `moments` and
    /// `tally`: whole, or not at all when `control` stops it (the sampler, its history
    /// included, is then as it was).
    pub(super) fn pass(
        &mut self,
        p: &Arc<Prepared>,
        spp: u64,
        (moments, tally): (&mut [Moments], &mut Tally),
        control: &Control,
    ) -> Result<()> {
        limits::SPP.check(spp)?;
        if self.method.in_frames() {
            self.frames(p, spp, (moments, tally), control)?;
        } else {
            independent::Pass {
                p,
                method: self.method,
                m: self.m,
                spp,
                seed: derive_seed(self.seed, self.passes),
                control,
            }
            .run(moments, tally)?;
        }
        self.passes += 1;
        self.samples += spp;
        Ok(())
    }

    /// `spp` frames, folded in only when all are done.
    fn frames(
        &mut self,
        p: &Arc<Prepared>,
        spp: u64,
        (moments, tally): (&mut [Moments], &mut Tally),
        control: &Control,
    ) -> Result<()> {
        let pixels = self.pixels;
        limits::SCENE_SAMPLES.check((pixels as u64).saturating_mul(spp))?;
        let spec = frames::FrameSpec {
            p,
            method: self.method,
            settings: &self.settings,
            pixels,
            seed: 0,
            control,
        };
        let (seed, samples) = (self.seed ^ FRAME_SEED, self.samples);
        let seed_of = move |f: u64| derive_seed(seed, samples + f);
        let (pass, pass_tally) = frames::frames(&spec, (spp, &seed_of), &mut self.history)?;
        for (mo, p) in moments.iter_mut().zip(&pass) {
            mo.merge(p);
        }
        tally.add(&pass_tally);
        Ok(())
    }
}
