//! The scene view's settings: the scene, M, equal time or equal samples, the methods and
//! their options, and Play mode's.

use serde::{Deserialize, Serialize};

use super::play::PlaySettings;
use crate::core::CoreError;
use crate::core::limits;
use crate::core::scene::{GuideSettings, MethodSettings, Reuse, SceneMethod};

/// Settings of the scene view.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SceneSettings {
    /// A built-in scene's name or a scene file's path.
    pub scene: String,
    /// Candidates per sample of RIS, streaming RIS, guided sampling and ReSTIR.
    pub m: u64,
    /// Equal time (each method renders for `seconds`) instead of equal samples (`spp`).
    pub equal_time: bool,
    pub seconds: f64,
    pub spp: u64,
    pub pixels: usize,
    /// The receiver point whose 1-D problem the distribution view shows, if one was clicked.
    pub point: Option<f64>,
    /// Render with guided sampling too.
    pub guided: bool,
    /// How the guide learns and draws (guided sampling, and ReSTIR with the guide).
    pub guide: GuideSettings,
    /// Render with ReSTIR too.
    pub restir: bool,
    /// How ReSTIR reuses reservoirs.
    pub reuse: Reuse,
    /// Independent renderings of every method; their signed errors are averaged (the bias).
    pub runs: u64,
    /// Play mode: frame by frame.
    pub play: PlaySettings,
}

impl Default for SceneSettings {
    fn default() -> Self {
        SceneSettings {
            scene: "many-lights".into(),
            m: 8,
            equal_time: true,
            seconds: 1.0,
            spp: 64,
            pixels: 256,
            point: None,
            guided: false,
            guide: GuideSettings::default(),
            restir: true,
            reuse: Reuse::default(),
            runs: 1,
            play: PlaySettings::default(),
        }
    }
}

impl SceneSettings {
    /// The methods rendered.
    pub(super) fn methods(&self) -> Vec<SceneMethod> {
        SceneMethod::ALL
            .into_iter()
            .filter(|m| match m {
                SceneMethod::Is | SceneMethod::Ris | SceneMethod::StreamingRis => true,
                SceneMethod::Guided => self.guided,
                SceneMethod::Restir => self.restir,
            })
            .collect()
    }

    /// What the methods read (in Play mode, its own reuse).
    pub(super) fn method_settings(&self) -> MethodSettings {
        MethodSettings {
            m: Some(self.m),
            guide: self.guide,
            reuse: if self.play.on {
                self.play.reuse
            } else {
                self.reuse
            },
        }
    }

    /// Halves the scene's M (at least [`limits::M`]'s least), as Left does.
    pub fn halve_m(&mut self) {
        self.m = (self.m / 2).max(limits::M.min);
    }

    /// Doubles the scene's M (at most [`limits::M`]'s most), as Right does.
    pub fn double_m(&mut self) {
        self.m = self.m.saturating_mul(2).min(limits::M.max);
    }

    /// Samples per pixel of one rendering: the still rendering's (equal samples), or a frame's
    /// in Play mode; None in equal time.
    fn spp_of_rendering(&self) -> Option<u64> {
        if self.play.on {
            Some(self.play.spp_per_frame)
        } else {
            (!self.equal_time).then_some(self.spp)
        }
    }

    /// The runs, refused as `ris-lab scene --runs` refuses them, and beyond the app's own cap.
    pub fn check_runs(&self) -> Result<u64, CoreError> {
        limits::APP_RUNS.check(limits::RUNS.check(self.runs)?)
    }

    /// Pixels × samples per pixel of one rendering, refused as `ris-lab scene` refuses it.
    pub fn check_samples(&self) -> Result<(), CoreError> {
        match self.spp_of_rendering() {
            Some(spp) => limits::SCENE_SAMPLES
                .check((self.pixels as u64).saturating_mul(spp))
                .map(|_| ()),
            None => Ok(()),
        }
    }

    /// Every value the job reads, in the one table of limits: the first refusal, worded as
    /// `ris-lab scene` words it (nothing is clamped).
    pub fn check(&self) -> Result<(), CoreError> {
        limits::M.check(self.m)?;
        limits::PIXELS.check(self.pixels as u64)?;
        if self.play.on {
            limits::SPP.check(self.play.spp_per_frame)?;
        } else {
            if self.equal_time {
                limits::SECONDS.check(self.seconds)?;
            } else {
                limits::SPP.check(self.spp)?;
            }
            self.check_runs()?;
        }
        self.check_samples()
    }
}
