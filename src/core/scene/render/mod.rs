//! The one progressive renderer of the receiver's outgoing radiance, for every method
//! ([`SceneMethod`]), over a scene prepared once ([`Prepared`]).
//!
//! Three words, defined here once:
//! - a *frame* is one sample per pixel. Guided sampling and ReSTIR render frame by frame
//!   ([`frames`]), each frame inheriting from the last (the guide's counts, the
//!   reservoirs); IS and RIS draw every sample independently ([`independent`]).
//! - a *pass* is what a rendering draws at once: `spp` samples per pixel (for guided
//!   sampling and ReSTIR, `spp` frames), kept only when whole. The progressive [`Renderer`]
//!   adds its passes to one image.
//! - an *animation frame* is a moving scene at frame t (its still scene,
//!   [`crate::core::scene::Scene::at_frame`]): the [`Animator`] renders one pass at each
//!   animation frame's geometry, and that pass alone is the frame's image (in real time, one
//!   sample, one frame, per pixel).
//!
//! A [`Renderer`] accumulates passes into per-pixel moments. The pass sizes follow one rule
//! ([`Renderer::next_pass`]: 1, then doubling the samples so far, the last pass sized to
//! what is left of the goal). The seeds of the passes and frames are the [`sampler`]'s: a
//! rendering in frames depends on the number of frames, not on how they were split into
//! passes. The command line, the app's worker and the sweeps all render through it, so the
//! same settings give the same image everywhere.

mod animation;
mod blocks;
mod frames;
mod independent;
mod sampler;

pub use animation::{Animator, FrameImage, PerFrame};
use sampler::Sampler;

use std::sync::Arc;
use std::time::{Duration, Instant};

use serde::Serialize;

use super::Scene;
use super::lights::{Prepared, Tally};
use super::method::{MethodSettings, SceneMethod};
use crate::core::error::{CoreError, Result};
use crate::core::limits;
use crate::core::num::{Count, Num};
use crate::core::parallel::Control;
use crate::core::sampling::Moments;

/// What a rendering has accumulated: per-pixel estimates of L_o and what they cost.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneImage {
    /// The scene's name.
    pub scene: String,
    /// The method.
    pub method: SceneMethod,
    /// Candidates per sample (1 for IS).
    pub m: u64,
    /// Samples per pixel (frames, for a method that renders in frames).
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
}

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
    sampler: Sampler,
    moments: Vec<Moments>,
    tally: Tally,
    spp: u64,
    passes: u64,
    seconds: f64,
    /// Samples per pixel and seconds of the last pass.
    last: Option<(u64, f64)>,
    /// The time budget at which a pass was cut (dropped): that goal is reached.
    cut_at: Option<f64>,
}

impl Renderer {
    /// A rendering of `pixels` receiver pixels with `method` and what it reads of
    /// `settings` (checked, the guide's size included: the frames build it without another
    /// look); nothing is rendered yet.
    pub fn new(
        prepared: Arc<Prepared>,
        method: SceneMethod,
        settings: &MethodSettings,
        pixels: usize,
        seed: u64,
    ) -> Result<Renderer> {
        let sampler = Sampler::new(method, settings, pixels, prepared.light_count(), seed)?;
        Ok(Renderer {
            prepared,
            sampler,
            moments: vec![Moments::default(); pixels],
            tally: Tally::default(),
            spp: 0,
            passes: 0,
            seconds: 0.0,
            last: None,
            cut_at: None,
        })
    }

    /// The settings it renders with.
    pub fn settings(&self) -> &MethodSettings {
        &self.sampler.settings
    }

    /// The method.
    pub fn method(&self) -> SceneMethod {
        self.sampler.method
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
        let t = Instant::now();
        let p = &self.prepared;
        self.sampler
            .pass(p, spp, (&mut self.moments, &mut self.tally), control)?;
        let secs = t.elapsed().as_secs_f64();
        self.spp += spp;
        self.passes += 1;
        self.seconds += secs;
        self.last = Some((spp, secs));
        Ok(())
    }

    /// Renders the next pass towards `goal` ([`Renderer::next_pass`]); false when the goal
    /// is reached. With a time budget the pass ends at the budget at the latest, give or
    /// take the work between two of its stop checks: a pass the budget cuts is dropped (the
    /// rendering keeps its earlier passes, and its seconds count only those) and the goal
    /// is reached. A budget too short for the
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
        let m = if self.method().resamples() {
            format!(" with M = {} candidates each", Count(self.sampler.m))
        } else {
            String::new()
        };
        CoreError::parameter(
            "time budget",
            format!(
                "{} takes longer than {} s for one sample per pixel ({} pixels{m}); give it \
                 more time, or fewer candidates or pixels",
                self.method(),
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
            scene: self.prepared.scene().name.clone(),
            method: self.method(),
            m: self.sampler.m,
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

/// Renders `pixels` receiver pixels of `scene` towards `goal` with `method` and what it
/// reads of `settings`, on the current rayon pool. With a number of samples the image
/// depends only on the seed, never on the thread count; `control` can cancel the run and
/// reports progress in samples.
pub fn render(
    scene: &Scene,
    method: SceneMethod,
    settings: &MethodSettings,
    goal: Goal,
    pixels: usize,
    seed: u64,
    control: &Control,
) -> Result<SceneImage> {
    let mut r = Renderer::new(Prepared::new(scene)?, method, settings, pixels, seed)?;
    r.run(goal, control)?;
    Ok(r.image())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::scene::score::efficiency;

    fn scene() -> Scene {
        Scene::builtin("penumbra").unwrap()
    }

    fn samples(
        scene: &Scene,
        method: SceneMethod,
        m: u64,
        spp: u64,
        pixels: usize,
        seed: u64,
        c: &Control,
    ) -> Result<SceneImage> {
        let settings = MethodSettings::with_m(m);
        render(
            scene,
            method,
            &settings,
            Goal::Samples(spp),
            pixels,
            seed,
            c,
        )
    }

    fn renderer(method: SceneMethod, m: u64, pixels: usize) -> Renderer {
        let p = Prepared::new(&scene()).unwrap();
        Renderer::new(p, method, &MethodSettings::with_m(m), pixels, 1).unwrap()
    }

    #[test]
    fn counts_add_up() {
        let s = scene();
        let c = Control::new();
        let is = samples(&s, SceneMethod::Is, 1, 10, 8, 1, &c).unwrap();
        assert_eq!(is.candidates, 80);
        assert!(is.shadow_tests <= 80);
        assert!(is.occluder_tests <= is.shadow_tests * s.occluders.len() as u64);
        for method in [SceneMethod::Ris, SceneMethod::StreamingRis] {
            let r = samples(&s, method, 4, 10, 8, 1, &c).unwrap();
            assert_eq!(r.candidates, 320);
            assert_eq!(r.shadow_tests + r.null_samples, 80);
            assert_eq!(r.m, 4);
        }
        assert_eq!(c.done(), 240);
    }

    #[test]
    fn passes_double_up_to_the_goal() {
        let mut r = renderer(SceneMethod::Is, 1, 4);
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
        let mut r = renderer(SceneMethod::Ris, 8, 16);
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
        let img = samples(&s, SceneMethod::Is, 1, 5000, 3, 2, &Control::new()).unwrap();
        assert_eq!(img.candidates, 15_000);
        // Pixel 1 (x = 1/2) is in the umbra.
        assert_eq!((img.radiance[1], img.std_error[1]), (0.0, 0.0));
        assert!(img.radiance[0] > 0.0 && img.std_error[0] > 0.0);
    }

    fn samples_for(s: &Scene, seconds: f64, c: &Control) -> Result<SceneImage> {
        let settings = MethodSettings::default();
        render(
            s,
            SceneMethod::Is,
            &settings,
            Goal::Seconds(seconds),
            4,
            1,
            c,
        )
    }

    #[test]
    fn bad_parameters_rejected() {
        let s = scene();
        let c = Control::new();
        assert!(samples(&s, SceneMethod::Ris, 0, 1, 4, 1, &c).is_err());
        assert!(samples(&s, SceneMethod::Ris, 1, 0, 4, 1, &c).is_err());
        assert!(samples(&s, SceneMethod::Ris, 1, 1, 0, 1, &c).is_err());
        // Uniform sampling of the emitters is no scene method.
        assert!("uniform".parse::<SceneMethod>().is_err());
        let t = |secs| samples_for(&s, secs, &c);
        assert!(t(f64::NAN).is_err());
        assert!(t(0.0).is_err());
        let img = samples(&s, SceneMethod::Is, 1, 1, 4, 1, &c).unwrap();
        assert!(img.mse(&[0.0; 3]).is_err());
        let mut bad = s.clone();
        bad.emitters[0].radiance = f64::NAN;
        assert!(samples(&bad, SceneMethod::Is, 1, 1, 4, 1, &c).is_err());
        assert_eq!(efficiency(0.0, 1.0), None);
        assert_eq!(efficiency(2.0, 0.5), Some(1.0));
    }

    #[test]
    fn cancelled_render_stops() {
        let c = Control::new();
        c.cancel();
        assert_eq!(
            samples(&scene(), SceneMethod::Ris, 4, 10, 8, 1, &c),
            Err(CoreError::Cancelled)
        );
    }

    #[test]
    fn equal_time_reaches_some_samples() {
        let settings = MethodSettings::with_m(4);
        let c = Control::new();
        let img = render(
            &scene(),
            SceneMethod::Ris,
            &settings,
            Goal::Seconds(0.05),
            16,
            3,
            &c,
        )
        .unwrap();
        assert!(img.spp >= 1);
        assert_eq!(img.candidates, 4 * 16 * img.spp);
        assert!(img.seconds > 0.0);
    }
}
