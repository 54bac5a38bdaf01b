//! The scene view's settings: the scene, M, equal time or equal samples, the methods and
//! their options, and Play mode's.

use serde::{Deserialize, Serialize};

use super::play::PlaySettings;
use crate::core::limits;
use crate::core::scene::{GuideSettings, MethodSettings, Reuse, SceneMethod};

/// The most independent runs the app renders at once (each method's runs share its time).
pub const MAX_APP_RUNS: u64 = 16;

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
            m: Some(limits::M.clamp(self.m)),
            guide: self.guide,
            reuse: if self.play.on {
                self.play.reuse
            } else {
                self.reuse
            },
        }
    }
}
