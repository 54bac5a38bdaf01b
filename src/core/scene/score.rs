//! Renderings judged against the exact reference: the one MSE, bias over independent runs,
//! and efficiency.

use super::render::SceneImage;
use crate::core::error::{CoreError, Result};
use crate::core::sampling::Moments;
use crate::core::warning::{AbsentReason, Warning, push_unique};

impl SceneImage {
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

/// The mean over an image's samples and pixels of (sample − reference)²: each pixel's
/// population variance of its samples plus its squared error, (n−1)/n · s² + (mean − ref)².
fn frame_mse(img: &SceneImage, reference: &[f64]) -> f64 {
    let n = img.spp.max(1) as f64;
    let s: f64 = img
        .variance
        .iter()
        .zip(&img.radiance)
        .zip(reference)
        .map(|((v, m), r)| v * (n - 1.0) / n + (m - r) * (m - r))
        .sum();
    s / reference.len().max(1) as f64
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
    /// The mean squared error of one sample per pixel (one pass of one sample, one ReSTIR
    /// frame) against the reference, averaged over the samples and the runs: what a
    /// real-time renderer, which shows every frame, is judged by.
    pub frame_mse: f64,
    /// 1 / (frame_mse · seconds per frame): the efficiency of one frame.
    pub frame_efficiency: Option<f64>,
}

impl Scored {
    /// Scores `image` against `reference` (same pixel count).
    pub fn new(image: SceneImage, reference: &[f64]) -> Result<Self> {
        Scored::of_runs(vec![image], reference)
    }

    /// Scores independent runs of one method (at least one; same pixel counts).
    pub fn of_runs(images: Vec<SceneImage>, reference: &[f64]) -> Result<Self> {
        let mut moments = Moments::default();
        let (mut mse_sum, mut seconds, mut frame_sum, mut frame_secs) = (0.0, 0.0, 0.0, 0.0);
        for img in &images {
            mse_sum += img.mse(reference)?;
            seconds += img.seconds;
            frame_sum += frame_mse(img, reference);
            frame_secs += img.seconds / img.spp.max(1) as f64;
            let signed: f64 = img.radiance.iter().zip(reference).map(|(a, b)| a - b).sum();
            moments.add(signed / reference.len() as f64);
        }
        let runs = images.len() as u64;
        let Some(image) = images.into_iter().next() else {
            return Err(CoreError::parameter("runs", "no run to score"));
        };
        let (mse, seconds) = (mse_sum / runs as f64, seconds / runs as f64);
        let (frame_mse, frame_secs) = (frame_sum / runs as f64, frame_secs / runs as f64);
        Ok(Scored {
            image,
            runs,
            mse,
            seconds,
            bias: moments.mean,
            bias_se: (runs > 1).then(|| (moments.variance() / runs as f64).sqrt()),
            frame_mse,
            frame_efficiency: efficiency(frame_mse, frame_secs),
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

    /// This frame efficiency relative to `base`'s (None when either is absent).
    pub fn frame_efficiency_vs(&self, base: Option<f64>) -> Option<f64> {
        self.frame_efficiency.zip(base).map(|(e, b)| e / b)
    }
}

/// Efficiency 1 / (MSE · seconds): None when it has no meaning (an error of exactly 0 or
/// beyond f64's range, or no time), which callers report as absent.
pub fn efficiency(mse: f64, seconds: f64) -> Option<f64> {
    Some(1.0 / (mse * seconds))
        .filter(|e| e.is_finite() && *e > 0.0 && mse.is_finite() && mse > 0.0 && seconds > 0.0)
}
