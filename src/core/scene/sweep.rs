//! Equal-time sweeps of a scene: RIS over M against IS, and the same as the occluders
//! thin out, with the cost model of [`crate::core::tradeoff`] predicting the best M.
//!
//! Every configuration renders for the same time, split into interleaved rounds so that a
//! slow phase of a shared machine hits all configurations alike; the rounds of one
//! configuration are merged into one image (per-pixel moments). Its efficiency is
//! 1 / (variance per sample · seconds per sample), variance averaged over the pixels: the
//! expectation of 1 / (MSE · seconds) for these unbiased estimators, with far less noise
//! than one image's MSE (also reported).

use serde::Serialize;

use super::file::Scene;
use super::lights::Prepared;
use super::method::{MethodSettings, SceneMethod};
use super::reference::reference;
use super::render::{Goal, Renderer};
use super::score::efficiency;
use crate::core::error::{CoreError, Result};
use crate::core::limits;
use crate::core::parallel::Control;
use crate::core::tradeoff::{self, ModelFit};

/// The scene with `count` of its occluders, spread evenly over its list (occluder
/// ⌊i · n / count⌋ for i < count, of n); `count` = n gives the scene itself.
pub fn with_occluders(scene: &Scene, count: usize) -> Result<Scene> {
    let n = scene.occluders.len();
    if count > n {
        return Err(CoreError::parameter(
            "occluder count",
            format!("{count}: scene `{}` has only {n} occluders", scene.name),
        ));
    }
    if count == n {
        return Ok(scene.clone());
    }
    let kept = |i: usize| i * n / count;
    let mut animation = scene.animation.clone();
    // The kept occluders' motions, renumbered: kept occluder k is the scene's kept(k).
    animation.occluders = (0..count)
        .filter_map(|k| {
            let m = scene
                .animation
                .occluders
                .iter()
                .find(|m| m.index == kept(k))?;
            Some(super::motion::MovingOccluder { index: k, ..*m })
        })
        .collect();
    Ok(Scene {
        name: format!("{} ({count} of {n} occluders)", scene.name),
        occluders: (0..count).map(|k| scene.occluders[kept(k)]).collect(),
        animation,
        ..scene.clone()
    })
}

/// How to run an equal-time sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepConfig {
    /// The resampling method swept over M: `Ris` or `StreamingRis`.
    pub method: SceneMethod,
    /// The M values (each ≥ 1).
    pub m_values: Vec<u64>,
    /// Rendering time of each configuration, in seconds.
    pub seconds_per_point: f64,
    /// Interleaved rounds the time is split into.
    pub rounds: usize,
    pub pixels: usize,
    pub seed: u64,
}

impl Default for SweepConfig {
    fn default() -> Self {
        SweepConfig {
            method: SceneMethod::Ris,
            m_values: vec![1, 2, 4, 8, 16, 32, 64],
            seconds_per_point: 1.0,
            rounds: 4,
            pixels: super::DEFAULT_PIXELS,
            seed: 1,
        }
    }
}

/// One configuration measured at equal time.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepPoint {
    pub method: SceneMethod,
    /// Candidates per sample (1 for IS).
    pub m: u64,
    /// Samples per pixel reached.
    pub spp: u64,
    pub seconds: f64,
    /// Mean squared error of the merged image against the reference.
    pub mse: f64,
    /// Per-sample variance averaged over the pixels.
    pub variance_per_sample: f64,
    /// Seconds per sample (per pixel sample), in the fastest round.
    pub seconds_per_sample: f64,
    /// 1 / (variance per sample · seconds per sample).
    pub efficiency: f64,
    /// 1 / (MSE · seconds) of the merged image (noisier; NaN when the error is 0).
    pub mse_efficiency: f64,
    pub shadow_tests: u64,
    pub occluder_tests: u64,
}

/// IS and RIS over M at equal time on one scene, with the fitted models.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MSweep {
    pub scene: String,
    pub occluders: usize,
    /// The importance-sampling baseline.
    pub is: SweepPoint,
    /// The resampling method at each M, in the order of the configuration.
    pub ris: Vec<SweepPoint>,
    /// T_x, T_y, A, B and M* fitted to `ris`.
    pub fit: ModelFit,
    /// The M of `ris` with the highest efficiency.
    pub best_m: u64,
    /// Its efficiency over IS's.
    pub best_gain: f64,
}

impl MSweep {
    /// T_y / T_x: what a shadow ray costs in candidates.
    pub fn cost_ratio(&self) -> f64 {
        self.fit.t_y / self.fit.t_x
    }

    /// Whether the predicted M* is within a factor 2 of the measured best M (`None` when
    /// the model predicts no finite optimum).
    pub fn prediction_within_2(&self) -> Option<bool> {
        self.fit.predicted_optimal_m.map(|p| {
            let r = p / self.best_m as f64;
            (0.5..=2.0).contains(&r)
        })
    }
}

/// A configuration rendered in interleaved rounds, with the fastest round's rate.
struct Configuration {
    renderer: Renderer,
    /// The fastest round's seconds per sample: the least disturbed by the rest of the machine.
    fastest: f64,
}

impl Configuration {
    /// Renders until `budget` seconds in all, timing this round.
    fn round(&mut self, budget: f64, control: &Control) -> Result<()> {
        let (spp0, t0) = (self.renderer.spp(), self.renderer.seconds());
        self.renderer.run(Goal::Seconds(budget), control)?;
        let spp = self.renderer.spp() - spp0;
        let samples = spp as f64 * self.renderer.image().pixels() as f64;
        if samples > 0.0 {
            self.fastest = self.fastest.min((self.renderer.seconds() - t0) / samples);
        }
        Ok(())
    }

    fn point(&self, reference: &[f64]) -> Result<SweepPoint> {
        let img = self.renderer.image();
        let mse = img.mse(reference)?;
        let variance = img.mean_variance();
        let sps = if self.fastest.is_finite() {
            self.fastest
        } else {
            img.seconds / (img.spp as f64 * img.pixels() as f64)
        };
        Ok(SweepPoint {
            method: img.method,
            m: img.m,
            spp: img.spp,
            seconds: img.seconds,
            mse,
            variance_per_sample: variance,
            seconds_per_sample: sps,
            efficiency: 1.0 / (variance * sps),
            mse_efficiency: efficiency(mse, img.seconds).unwrap_or(f64::NAN),
            shadow_tests: img.shadow_tests,
            occluder_tests: img.occluder_tests,
        })
    }
}

fn check(cfg: &SweepConfig) -> Result<()> {
    match cfg.method {
        SceneMethod::Ris | SceneMethod::StreamingRis => {}
        SceneMethod::Is | SceneMethod::Guided | SceneMethod::Restir => {
            return Err(CoreError::parameter(
                "method",
                "the sweep over M needs ris or streaming-ris",
            ));
        }
    }
    limits::M_VALUES.check(cfg.m_values.len() as u64)?;
    for &m in &cfg.m_values {
        limits::M.check(m)?;
    }
    limits::SECONDS.check(cfg.seconds_per_point)?;
    if cfg.rounds == 0 {
        return Err(CoreError::parameter("rounds", "at least one round"));
    }
    Ok(())
}

/// IS and `cfg.method` at each M of `cfg.m_values` on `scene`, each for
/// `cfg.seconds_per_point` seconds (in `cfg.rounds` interleaved rounds), on the current
/// rayon pool; the cost and variance models fitted with [`tradeoff::fit_models`].
pub fn m_sweep(scene: &Scene, cfg: &SweepConfig, control: &Control) -> Result<MSweep> {
    check(cfg)?;
    let reference = reference(scene, cfg.pixels, control)?;
    let prepared = Prepared::new(scene)?;
    let mut configs = vec![(SceneMethod::Is, 1)];
    configs.extend(cfg.m_values.iter().map(|&m| (cfg.method, m)));
    let mut runs = configs
        .iter()
        .enumerate()
        .map(|(k, &(method, m))| {
            Ok(Configuration {
                renderer: Renderer::new(
                    prepared.clone(),
                    method,
                    &MethodSettings::with_m(m),
                    cfg.pixels,
                    cfg.seed.wrapping_add(k as u64),
                )?,
                fastest: f64::INFINITY,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let budget = cfg.seconds_per_point / cfg.rounds as f64;
    for round in 0..cfg.rounds {
        for run in runs.iter_mut() {
            run.round(budget * (round + 1) as f64, control)?;
        }
    }
    let mut points = runs
        .iter()
        .map(|r| r.point(&reference))
        .collect::<Result<Vec<SweepPoint>>>()?;
    let ris = points.split_off(1);
    let is = points.remove(0);
    let measured: Vec<tradeoff::Measured> = ris
        .iter()
        .map(|p| tradeoff::Measured {
            m: p.m,
            n: p.spp * cfg.pixels as u64,
            variance_per_sample: p.variance_per_sample,
            seconds_per_sample: p.seconds_per_sample,
        })
        .collect();
    let fit = tradeoff::fit_models(&measured);
    let best = ris
        .iter()
        .max_by(|p, q| p.efficiency.total_cmp(&q.efficiency))
        .map_or((1, f64::NAN), |p| (p.m, p.efficiency));
    Ok(MSweep {
        scene: scene.name.clone(),
        occluders: scene.occluders.len(),
        best_m: best.0,
        best_gain: best.1 / is.efficiency,
        is,
        ris,
        fit,
    })
}

/// [`m_sweep`] on `scene` with each of `counts` occluders ([`with_occluders`]);
/// `progress(done, total)` after each count.
pub fn occluder_sweep(
    scene: &Scene,
    counts: &[usize],
    cfg: &SweepConfig,
    control: &Control,
    mut progress: impl FnMut(usize, usize),
) -> Result<Vec<MSweep>> {
    check(cfg)?;
    if counts.is_empty() {
        return Err(CoreError::parameter(
            "occluder counts",
            "need one or more counts",
        ));
    }
    let scenes = counts
        .iter()
        .map(|&c| with_occluders(scene, c))
        .collect::<Result<Vec<_>>>()?;
    let mut out = Vec::with_capacity(scenes.len());
    for (i, s) in scenes.iter().enumerate() {
        out.push(m_sweep(s, cfg, control)?);
        progress(i + 1, scenes.len());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_a_spread() {
        let s = Scene::builtin("many-lights").unwrap();
        let n = s.occluders.len();
        assert_eq!(with_occluders(&s, n).unwrap(), s);
        let t = with_occluders(&s, 100).unwrap();
        assert_eq!(t.occluders.len(), 100);
        assert_eq!(t.occluders[1], s.occluders[n / 100]);
        assert_eq!(t.emitters, s.emitters);
        assert!(with_occluders(&s, 0).unwrap().occluders.is_empty());
        assert!(with_occluders(&s, n + 1).is_err());
    }

    #[test]
    fn small_sweep_runs() {
        let s = Scene::builtin("penumbra").unwrap();
        let cfg = SweepConfig {
            m_values: vec![1, 4],
            seconds_per_point: 0.02,
            pixels: 16,
            ..SweepConfig::default()
        };
        let r = m_sweep(&s, &cfg, &Control::new()).unwrap();
        assert_eq!(r.ris.len(), 2);
        assert_eq!(r.is.m, 1);
        assert!(r.is.spp >= 2 && r.ris[1].spp >= 2);
        assert!(r.fit.t_x > 0.0 && r.fit.t_y > 0.0);
        assert!(r.best_gain.is_finite() && r.best_gain > 0.0);
        let bad = SweepConfig {
            m_values: vec![0],
            ..cfg.clone()
        };
        assert!(m_sweep(&s, &bad, &Control::new()).is_err());
        let bad = SweepConfig {
            method: SceneMethod::Is,
            ..cfg.clone()
        };
        assert!(m_sweep(&s, &bad, &Control::new()).is_err());
        let rows = occluder_sweep(&s, &[0, 1], &cfg, &Control::new(), |_, _| {}).unwrap();
        assert_eq!(rows[0].occluders, 0);
        assert_eq!(rows[1].occluders, 1);
        assert!(occluder_sweep(&s, &[2], &cfg, &Control::new(), |_, _| {}).is_err());
    }
}
