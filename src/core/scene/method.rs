//! The scene's methods — how a pixel's samples are made — as one list, and the settings they
//! read.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::guide::GuideSettings;
use super::reuse::Reuse;
use crate::core::error::{CoreError, Result};
use crate::core::limits;
use crate::core::text::shorten;

/// A way of rendering the receiver. Every sample ends in one shadow ray from the pixel to
/// the chosen point (visibility reuse moves some of them earlier).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SceneMethod {
    /// Importance sampling: a light ∝ power, a uniform point on it.
    Is,
    /// RIS: M candidates of the power proposal, one chosen ∝ g/p (batch selection).
    Ris,
    /// RIS by streaming the candidates through a reservoir.
    StreamingRis,
    /// Guided sampling: RIS whose candidates come from a proposal learned from the
    /// rendering's own shadow rays and whose target is g · Ṽ ([`super::guide`]); no
    /// reservoir moves between pixels or frames.
    Guided,
    /// ReSTIR: RIS whose reservoirs are reused across pixels and frames ([`super::reuse`]).
    Restir,
}

impl SceneMethod {
    /// Every method, in the order of the command line, the tables and the app.
    pub const ALL: [SceneMethod; 5] = [
        SceneMethod::Is,
        SceneMethod::Ris,
        SceneMethod::StreamingRis,
        SceneMethod::Guided,
        SceneMethod::Restir,
    ];

    /// The name on the command line, in files and in tables.
    pub fn name(self) -> &'static str {
        match self {
            SceneMethod::Is => "is",
            SceneMethod::Ris => "ris",
            SceneMethod::StreamingRis => "streaming-ris",
            SceneMethod::Guided => "guided",
            SceneMethod::Restir => "restir",
        }
    }

    /// One line on what it is.
    pub fn describe(self) -> &'static str {
        match self {
            SceneMethod::Is => "importance sampling: a light by power, a uniform point on it",
            SceneMethod::Ris => "RIS: M candidates, one chosen by its unshadowed contribution",
            SceneMethod::StreamingRis => "RIS with the candidates streamed through a reservoir",
            SceneMethod::Guided => {
                "guided sampling: RIS from a proposal learned from the rendering's shadow rays"
            }
            SceneMethod::Restir => {
                "ReSTIR: RIS whose reservoirs are reused across pixels and frames"
            }
        }
    }

    /// Whether it draws M candidates per sample (all but IS).
    pub fn resamples(self) -> bool {
        match self {
            SceneMethod::Is => false,
            SceneMethod::Ris
            | SceneMethod::StreamingRis
            | SceneMethod::Guided
            | SceneMethod::Restir => true,
        }
    }

    /// Whether it renders frame by frame, carrying what it learned (the guide) or kept
    /// (reservoirs) from one frame to the next: guided sampling and ReSTIR.
    pub fn in_frames(self) -> bool {
        match self {
            SceneMethod::Is | SceneMethod::Ris | SceneMethod::StreamingRis => false,
            SceneMethod::Guided | SceneMethod::Restir => true,
        }
    }

    /// Its M when the user gives none: one candidate for guided sampling (whose candidates
    /// already come mostly from where light comes through: M = 1 was the most efficient on
    /// many-lights, `ris-lab bench --scene`), eight for the others (RIS's gain is within
    /// 10 % of its best from M = 8 to 32 there).
    pub fn default_m(self) -> u64 {
        match self {
            SceneMethod::Is | SceneMethod::Guided => 1,
            SceneMethod::Ris | SceneMethod::StreamingRis | SceneMethod::Restir => 8,
        }
    }

    /// Whether it uses the guide under `reuse`.
    pub fn guided(self, reuse: &Reuse) -> bool {
        match self {
            SceneMethod::Is | SceneMethod::Ris | SceneMethod::StreamingRis => false,
            SceneMethod::Guided => true,
            SceneMethod::Restir => reuse.guide,
        }
    }
}

impl fmt::Display for SceneMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for SceneMethod {
    type Err = CoreError;

    fn from_str(s: &str) -> Result<SceneMethod> {
        let key = s.trim().to_ascii_lowercase();
        SceneMethod::ALL
            .into_iter()
            .find(|m| m.name() == key)
            .ok_or_else(|| {
                CoreError::parameter(
                    "scene method",
                    format!(
                        "unknown scene method `{}` (known: {})",
                        shorten(s.trim()),
                        SceneMethod::ALL.map(SceneMethod::name).join(", ")
                    ),
                )
            })
    }
}

/// What the methods read besides the scene: M, the guide's settings and ReSTIR's reuse.
/// A method reads what applies to it: IS none of it, RIS M, guided sampling M and the
/// guide, ReSTIR M, the reuse and (with `reuse.guide`) the guide.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct MethodSettings {
    /// Candidates per sample (None: each method's [`SceneMethod::default_m`]).
    pub m: Option<u64>,
    pub guide: GuideSettings,
    pub reuse: Reuse,
}

impl MethodSettings {
    /// The settings with M given for every method.
    pub fn with_m(m: u64) -> MethodSettings {
        MethodSettings {
            m: Some(m),
            ..MethodSettings::default()
        }
    }

    /// The M that `method` uses: 1 for IS, else the given M or the method's default.
    pub fn m_of(&self, method: SceneMethod) -> u64 {
        if method.resamples() {
            self.m.unwrap_or(method.default_m())
        } else {
            1
        }
    }

    /// Checks what `method` reads against the limits.
    pub fn check(&self, method: SceneMethod) -> Result<()> {
        limits::M.check(self.m_of(method))?;
        if method.guided(&self.reuse) {
            self.guide.check()?;
        }
        if method == SceneMethod::Restir {
            self.reuse.check()?;
        }
        Ok(())
    }

    /// What `method` reads, in a few words: `M = 8`, `M = 1 · guide 32 bins · …`,
    /// `M = 8 · spatial 2,8,1 · no temporal · pairwise`.
    pub fn label(&self, method: SceneMethod) -> String {
        let mut parts = Vec::new();
        if method.resamples() {
            parts.push(format!("M = {}", self.m_of(method)));
        }
        if method == SceneMethod::Restir {
            parts.push(self.reuse.label());
        }
        if method.guided(&self.reuse) {
            parts.push(self.guide.label());
        }
        parts.join(" · ")
    }
}
