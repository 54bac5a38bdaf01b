//! Animated renderings: every method renders a moving scene frame by frame, each frame's
//! image judged against that frame's exact reference — what a real-time renderer, which
//! shows every frame, is judged by.
//!
//! The frames are rendered in order, every method (and each of its independent runs) in
//! turn at each frame, so a slow phase of a shared machine hits all methods alike. A
//! method's scores are means over the frames after a warm-up (the guide and temporal reuse
//! need a few frames to learn and to fill) and over the runs.

use std::sync::Arc;

use serde::Serialize;

use super::file::Scene;
use super::lights::Prepared;
use super::method::{MethodSettings, SceneMethod};
use super::reference::reference;
use super::render::{Animator, FrameImage, PerFrame};
use super::score::efficiency;
use crate::core::error::{CoreError, Result};
use crate::core::limits;
use crate::core::parallel::Control;
use crate::core::sampling::{Moments, run_seed};

/// How to animate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnimationConfig {
    pub frames: u64,
    pub per: PerFrame,
    /// Frames left out of the scores at the start.
    pub warmup: u64,
    pub pixels: usize,
    pub seed: u64,
    /// Independent renderings of every method.
    pub runs: u64,
}

/// The warm-up of an animation of `frames` frames by default: a quarter of it, at most 16
/// frames (the guide's proposal is rebuilt after frames 1, 2, 4, 8 and 16; temporal reuse
/// at the usual cap of 20 fills within about as many).
pub fn default_warmup(frames: u64) -> u64 {
    (frames / 4).min(16)
}

impl AnimationConfig {
    /// Checks the configuration against the limits.
    pub fn check(&self) -> Result<()> {
        limits::FRAMES.check(self.frames)?;
        limits::PIXELS.check(self.pixels as u64)?;
        limits::RUNS.check(self.runs)?;
        match self.per {
            PerFrame::Samples(spp) => {
                limits::SPP.check(spp)?;
                limits::ANIMATION_SAMPLES.check(
                    self.frames
                        .saturating_mul(self.pixels as u64)
                        .saturating_mul(spp)
                        .saturating_mul(self.runs),
                )?;
            }
            PerFrame::Seconds(s) => {
                limits::FRAME_BUDGET_MS.check(s * 1e3)?;
            }
        }
        if self.warmup >= self.frames {
            return Err(CoreError::parameter(
                "warm-up",
                format!(
                    "{} warm-up frames leave none of the {} to score",
                    self.warmup, self.frames
                ),
            ));
        }
        Ok(())
    }
}

/// One frame of one method, over the runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrameScore {
    pub frame: u64,
    /// The frame's MSE against its reference, averaged over the runs.
    pub mse: f64,
    /// Its mean signed error over the pixels, averaged over the runs.
    pub bias: f64,
    /// Its seconds, averaged over the runs.
    pub seconds: f64,
    /// Its samples per pixel, averaged over the runs.
    pub spp: f64,
}

/// One method's animation, scored.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AnimatedMethod {
    pub method: SceneMethod,
    /// What it read.
    pub settings: MethodSettings,
    pub m: u64,
    pub runs: u64,
    /// Every frame's scores, warm-up included.
    pub frames: Vec<FrameScore>,
    /// The mean over the scored frames (after the warm-up) of the frame MSE.
    pub frame_mse: f64,
    /// The mean seconds of a scored frame.
    pub frame_seconds: f64,
    /// 1 / (frame_mse · frame_seconds); None when it has no meaning.
    pub frame_efficiency: Option<f64>,
    /// The mean signed error over the runs, the pixels and the scored frames.
    pub bias: f64,
    /// Its standard error over the runs (None with one run).
    pub bias_se: Option<f64>,
    /// Shadow rays per scored frame, averaged over the runs.
    pub shadow_tests: f64,
    /// The last frame of the first run.
    pub last: Vec<f64>,
}

impl AnimatedMethod {
    /// This frame efficiency relative to `base`'s (None when either is absent).
    pub fn frame_efficiency_vs(&self, base: Option<f64>) -> Option<f64> {
        self.frame_efficiency.zip(base).map(|(e, b)| e / b)
    }
}

/// An animated rendering of every method.
#[derive(Debug, Clone, PartialEq)]
pub struct Animated {
    pub scene: String,
    pub config: AnimationConfig,
    pub methods: Vec<AnimatedMethod>,
    /// The last frame's exact reference.
    pub reference: Vec<f64>,
}

/// Per run of a method: the scored frames' moments of the signed error and the sums.
#[derive(Debug, Clone, Default)]
struct RunSums {
    signed: Moments,
    shadow_tests: u64,
}

/// Renders `cfg.frames` frames of `scene` with every method of `rows` (each with what it
/// reads of its settings), `cfg.runs` independent runs each, against each frame's exact
/// reference; `done(frame)` is told each finished frame. A still scene is its own frame
/// every time.
pub fn animate(
    scene: &Scene,
    rows: &[(SceneMethod, MethodSettings)],
    cfg: &AnimationConfig,
    control: &Control,
    mut done: impl FnMut(u64),
) -> Result<Animated> {
    cfg.check()?;
    scene.validate()?;
    let lights = scene.emitters.len();
    let mut animators = rows
        .iter()
        .map(|(method, settings)| {
            (0..cfg.runs)
                .map(|r| {
                    let seed = run_seed(cfg.seed, r);
                    Animator::new(*method, settings, cfg.pixels, lights, seed)
                })
                .collect::<Result<Vec<_>>>()
        })
        .collect::<Result<Vec<_>>>()?;
    let mut frames: Vec<Vec<FrameScore>> = vec![Vec::new(); rows.len()];
    let mut sums: Vec<Vec<RunSums>> = vec![vec![RunSums::default(); cfg.runs as usize]; rows.len()];
    let mut last: Vec<Vec<f64>> = vec![Vec::new(); rows.len()];
    let mut still: Option<(Arc<Prepared>, Vec<f64>)> = None;
    let mut reference_now = Vec::new();
    for f in 0..cfg.frames {
        let (p, r) = match &still {
            Some((p, r)) => (p.clone(), r.clone()),
            None => {
                let at = scene.at_frame(f);
                let frame = (Prepared::new(&at)?, reference(&at, cfg.pixels, control)?);
                if scene.is_still() {
                    still = Some(frame.clone());
                }
                frame
            }
        };
        for (k, runs) in animators.iter_mut().enumerate() {
            let mut score = FrameScore {
                frame: f,
                mse: 0.0,
                bias: 0.0,
                seconds: 0.0,
                spp: 0.0,
            };
            let n = runs.len() as f64;
            for (run, a) in runs.iter_mut().enumerate() {
                let img = a.frame(&p, cfg.per, control)?;
                let (mse, signed) = errors(&img, &r)?;
                score.mse += mse / n;
                score.bias += signed / n;
                score.seconds += img.seconds / n;
                score.spp += img.spp as f64 / n;
                if f >= cfg.warmup {
                    sums[k][run].signed.add(signed);
                    sums[k][run].shadow_tests += img.shadow_tests;
                }
                if run == 0 {
                    last[k] = img.radiance;
                }
            }
            frames[k].push(score);
        }
        reference_now = r;
        done(f);
    }
    let methods = rows
        .iter()
        .zip(frames)
        .zip(sums)
        .zip(last)
        .zip(&animators)
        .map(|(((((method, settings), frames), sums), last), a)| {
            let what = (*method, *settings, a[0].m());
            summarize(what, frames, &sums, last, cfg)
        })
        .collect();
    Ok(Animated {
        scene: scene.name.clone(),
        config: *cfg,
        methods,
        reference: reference_now,
    })
}

/// A frame's MSE and mean signed error against its reference.
fn errors(img: &FrameImage, reference: &[f64]) -> Result<(f64, f64)> {
    let mse = super::score::mse(&img.radiance, reference)?;
    let signed = img
        .radiance
        .iter()
        .zip(reference)
        .map(|(a, b)| a - b)
        .sum::<f64>()
        / reference.len() as f64;
    Ok((mse, signed))
}

fn summarize(
    (method, settings, m): (SceneMethod, MethodSettings, u64),
    frames: Vec<FrameScore>,
    runs: &[RunSums],
    last: Vec<f64>,
    cfg: &AnimationConfig,
) -> AnimatedMethod {
    let scored = &frames[cfg.warmup as usize..];
    let k = scored.len().max(1) as f64;
    let frame_mse = scored.iter().map(|f| f.mse).sum::<f64>() / k;
    let frame_seconds = scored.iter().map(|f| f.seconds).sum::<f64>() / k;
    let mut over_runs = Moments::default();
    for r in runs {
        over_runs.add(r.signed.mean);
    }
    let n = runs.len() as u64;
    AnimatedMethod {
        method,
        settings,
        m,
        runs: n,
        frame_mse,
        frame_seconds,
        frame_efficiency: efficiency(frame_mse, frame_seconds),
        bias: over_runs.mean,
        bias_se: (n > 1).then(|| (over_runs.variance() / n as f64).sqrt()),
        shadow_tests: runs.iter().map(|r| r.shadow_tests as f64).sum::<f64>() / (n as f64 * k),
        frames,
        last,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg(frames: u64, per: PerFrame) -> AnimationConfig {
        AnimationConfig {
            frames,
            per,
            warmup: 2,
            pixels: 16,
            seed: 3,
            runs: 2,
        }
    }

    /// Each frame is scored against its own reference; IS's image of a frame is the frame's
    /// samples only; the scores average what they say they average.
    #[test]
    fn every_frame_is_scored_against_its_own_reference() {
        let scene = Scene::builtin("swinging-lamp").unwrap();
        let methods = [SceneMethod::Is, SceneMethod::Restir];
        let settings = MethodSettings::default();
        let mut seen = Vec::new();
        let rows: Vec<_> = methods.iter().map(|&m| (m, settings)).collect();
        let a = animate(
            &scene,
            &rows,
            &cfg(6, PerFrame::Samples(4)),
            &Control::new(),
            |f| seen.push(f),
        )
        .unwrap();
        assert_eq!(seen, [0, 1, 2, 3, 4, 5]);
        let want = reference(&scene.at_frame(5), 16, &Control::new()).unwrap();
        assert_eq!(a.reference, want);
        assert_ne!(
            want,
            reference(&scene.at_frame(0), 16, &Control::new()).unwrap()
        );
        for m in &a.methods {
            assert_eq!(m.frames.len(), 6);
            assert!(m.frames.iter().all(|f| f.spp == 4.0 && f.mse > 0.0));
            let mean = m.frames[2..].iter().map(|f| f.mse).sum::<f64>() / 4.0;
            assert!((m.frame_mse - mean).abs() <= 1e-12 * mean);
            assert!(m.bias_se.is_some());
            assert_eq!(m.last.len(), 16);
        }
        let bad = AnimationConfig {
            warmup: 6,
            ..cfg(6, PerFrame::Samples(4))
        };
        assert!(animate(&scene, &rows, &bad, &Control::new(), |_| {}).is_err());
        let too_many = cfg(limits::FRAMES.max + 1, PerFrame::Samples(1));
        assert!(too_many.check().is_err());
        assert!(cfg(4, PerFrame::Seconds(f64::NAN)).check().is_err());
    }
}
