//! Frame by frame: an [`Animator`] renders each frame of a moving scene at that frame's
//! geometry, its image from that frame's samples alone (for guided sampling and ReSTIR,
//! with what earlier frames taught the guide and the reservoirs they kept).

use std::sync::Arc;
use std::time::Instant;

use super::sampler::Sampler;
use crate::core::error::Result;
use crate::core::limits;
use crate::core::parallel::Control;
use crate::core::sampling::Moments;
use crate::core::scene::lights::{Prepared, Tally};
use crate::core::scene::method::{MethodSettings, SceneMethod};

/// What each frame renders: samples per pixel, or as many as fit a time (equal time per
/// frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PerFrame {
    /// This many samples per pixel (frames, for guided sampling and ReSTIR).
    Samples(u64),
    /// As many samples per pixel as the last frame's rate says fit this many seconds (at
    /// least one; the first frame takes one).
    Seconds(f64),
}

/// The share of a frame's time budget its samples are sized to fill (timing noise then
/// rarely makes a frame overrun).
const FIT_SHARE: f64 = 0.9;

/// One frame of an animation.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameImage {
    /// The frame number.
    pub frame: u64,
    /// Each pixel's mean of this frame's samples.
    pub radiance: Vec<f64>,
    /// Samples per pixel of this frame.
    pub spp: u64,
    /// Its rendering time.
    pub seconds: f64,
    pub shadow_tests: u64,
    pub candidates: u64,
    pub null_samples: u64,
}

/// A method rendering a moving scene frame by frame.
#[derive(Debug, Clone)]
pub struct Animator {
    sampler: Sampler,
    pixels: usize,
    /// The next frame's number.
    frame: u64,
    /// Seconds per sample per pixel of the last frame.
    rate: Option<f64>,
}

impl Animator {
    /// An animation of `pixels` pixels by `method` with what it reads of `settings`, for a
    /// scene of `lights` lights (checked as [`super::Renderer::new`] checks).
    pub fn new(
        method: SceneMethod,
        settings: &MethodSettings,
        pixels: usize,
        lights: usize,
        seed: u64,
    ) -> Result<Animator> {
        Ok(Animator {
            sampler: Sampler::new(method, settings, pixels, lights, seed)?,
            pixels,
            frame: 0,
            rate: None,
        })
    }

    /// The method.
    pub fn method(&self) -> SceneMethod {
        self.sampler.method
    }

    /// The method's M.
    pub fn m(&self) -> u64 {
        self.sampler.m
    }

    /// The next frame's number.
    pub fn next_frame(&self) -> u64 {
        self.frame
    }

    /// Renders the next frame at its scene `p` (the still scene of that frame); whole, or
    /// not at all when `control` stops it.
    pub fn frame(
        &mut self,
        p: &Arc<Prepared>,
        per: PerFrame,
        control: &Control,
    ) -> Result<FrameImage> {
        let spp = match (per, self.rate) {
            (PerFrame::Samples(spp), _) => spp,
            (PerFrame::Seconds(_), None) => 1,
            (PerFrame::Seconds(budget), Some(rate)) => {
                let fits = (FIT_SHARE * budget / rate).floor();
                if fits >= 1.0 {
                    fits.min(limits::SPP.max as f64) as u64
                } else {
                    1
                }
            }
        };
        let mut moments = vec![Moments::default(); self.pixels];
        let mut tally = Tally::default();
        let t = Instant::now();
        self.sampler
            .pass(p, spp, (&mut moments, &mut tally), control)?;
        let seconds = t.elapsed().as_secs_f64();
        self.rate = Some(seconds / spp as f64);
        let image = FrameImage {
            frame: self.frame,
            radiance: moments.iter().map(|m| m.mean).collect(),
            spp,
            seconds,
            shadow_tests: tally.shadow_tests,
            candidates: tally.candidates,
            null_samples: tally.nulls,
        };
        self.frame += 1;
        Ok(image)
    }
}
