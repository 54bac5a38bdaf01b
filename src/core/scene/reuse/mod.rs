//! Reservoir reuse (ReSTIR; Bitterli et al. 2020, GRIS: Lin et al. 2022, the SIGGRAPH 2023
//! course "A Gentle Introduction to ReSTIR" by Wyman et al.): how a frame's reservoirs are
//! combined with the same pixel's reservoir of the previous frame (*temporal* reuse) and
//! with neighbours' (*spatial* reuse), and the MIS weights of those combinations
//! ([`combine`]). The frame itself — initial candidates, the reuse steps, shading — is the
//! renderer's ([`super::render`]).
//!
//! A combination resamples its inputs q (sample y_q, contribution weight W_q, confidence
//! c_q, owner pixel o_q) with resampling weights w_q = m_q(y_q) · T_i(y_q) · W_q and keeps y
//! ∝ w_q with W = Σw / T_i(y), c = Σc. The identity shift maps a point on an emitter to
//! itself (Jacobian 1). T_r is pixel r's resampling target: g_r (· Ṽ_r with a guide), times
//! V_r with visibility reuse in an unbiased mode (the support of a visibility-tested
//! reservoir is where its sample is visible, and unbiased weights must vanish outside each
//! input's support; this costs shadow rays from the other pixels). The MIS weights m:
//! - `uniform`: c_q / Σc (the "1/M" weights); biased where the inputs' supports differ —
//!   with visibility reuse a lit pixel counts the confidence of occluded neighbours and
//!   darkens near shadow boundaries.
//! - `balance`: the generalized balance heuristic c_q T_q(y_q) / Σ_r c_r T_r(y_q); unbiased,
//!   O(k²) target evaluations (and shadow rays with visibility reuse).
//! - `pairwise`: pairwise MIS with confidence weights, O(k): the canonical input (index 0,
//!   the pixel's own) is paired with each of the n neighbours j; pair j gets the share
//!   s_j = (c_j + c_0/n) / Σc of the unit and splits it by the balance heuristic with the
//!   counts c_j and c_0/n. The weights add up to 1 wherever T_0 > 0, which covers the
//!   integrand, so the result is unbiased; with equal targets m_q = c_q / Σc.

pub(crate) mod combine;

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::core::error::{CoreError, Result};
use crate::core::limits;

/// The MIS weights of a combination of reservoirs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mis {
    /// c_q / Σc: biased where the supports differ.
    Uniform,
    /// The generalized balance heuristic, unbiased, O(k²).
    Balance,
    /// Pairwise MIS with confidence weights, unbiased, O(k).
    #[default]
    Pairwise,
}

impl Mis {
    /// Every choice, in the order the command line and the app list them.
    pub const ALL: [Mis; 3] = [Mis::Uniform, Mis::Balance, Mis::Pairwise];

    pub fn name(self) -> &'static str {
        match self {
            Mis::Uniform => "uniform",
            Mis::Balance => "balance",
            Mis::Pairwise => "pairwise",
        }
    }

    /// Whether the weights give an unbiased estimate.
    pub fn unbiased(self) -> bool {
        match self {
            Mis::Uniform => false,
            Mis::Balance | Mis::Pairwise => true,
        }
    }
}

impl fmt::Display for Mis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Mis {
    type Err = CoreError;

    fn from_str(s: &str) -> Result<Mis> {
        let key = s.trim().to_ascii_lowercase();
        Mis::ALL
            .into_iter()
            .find(|m| m.name() == key)
            .ok_or_else(|| {
                CoreError::parameter(
                    "mis",
                    format!(
                        "unknown MIS weights `{}` (known: {})",
                        crate::core::text::shorten(s.trim()),
                        Mis::ALL.map(Mis::name).join(", ")
                    ),
                )
            })
    }
}

/// The MIS weights of temporal reuse in a moving scene: which target the previous frame's
/// reservoir is weighed by. In a still scene the three are the same as [`Reuse::mis`]'s
/// weights (`prior` and `current` exactly; `uniform` is the uniform weights).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TemporalMis {
    /// The previous frame's target at the sample's place in the previous frame (and the
    /// Jacobian of the shift): unbiased, as in GRIS and the ReSTIR course. Needs the
    /// previous frame's scene, and with visibility reuse its shadow rays.
    #[default]
    Prior,
    /// The current frame's target for both: cheaper, biased where the lighting changed.
    Current,
    /// c_q / Σc: the cheapest, biased.
    Uniform,
}

impl TemporalMis {
    /// Every choice, in the order the command line and the app list them.
    pub const ALL: [TemporalMis; 3] = [
        TemporalMis::Prior,
        TemporalMis::Current,
        TemporalMis::Uniform,
    ];

    pub fn name(self) -> &'static str {
        match self {
            TemporalMis::Prior => "prior",
            TemporalMis::Current => "current",
            TemporalMis::Uniform => "uniform",
        }
    }

    /// Whether the weights give an unbiased estimate in a moving scene.
    pub fn unbiased(self) -> bool {
        match self {
            TemporalMis::Prior => true,
            TemporalMis::Current | TemporalMis::Uniform => false,
        }
    }
}

/// Spatial reuse: `k` neighbours within `radius` pixels, `iterations` times per frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Spatial {
    pub k: u32,
    pub radius: u32,
    pub iterations: u32,
}

impl Spatial {
    /// Parses `K,RADIUS,ITERATIONS` (each a whole number within its limit) or `off`.
    pub fn parse(s: &str) -> Result<Option<Spatial>> {
        let text = s.trim();
        if text.eq_ignore_ascii_case("off") || text.eq_ignore_ascii_case("none") {
            return Ok(None);
        }
        let parts: Vec<&str> = text.split(',').map(str::trim).collect();
        let bad = || {
            CoreError::parameter(
                "spatial",
                format!(
                    "`{}` is not K,RADIUS,ITERATIONS (e.g. 3,8,2) or off",
                    crate::core::text::shorten(text)
                ),
            )
        };
        let [k, r, i] = parts.as_slice() else {
            return Err(bad());
        };
        let num = |t: &str, limit: &limits::CountLimit| -> Result<u32> {
            let v: u64 = t.parse().map_err(|_| bad())?;
            Ok(limit.check(v)? as u32)
        };
        let s = Spatial {
            k: num(k, &limits::REUSE_NEIGHBOURS)?,
            radius: num(r, &limits::REUSE_RADIUS)?,
            iterations: num(i, &limits::REUSE_ITERATIONS)?,
        };
        Ok((s.k > 0 && s.iterations > 0).then_some(s))
    }
}

/// How ReSTIR reuses reservoirs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Reuse {
    /// Spatial reuse (None: off).
    pub spatial: Option<Spatial>,
    /// Temporal reuse with this confidence cap, in multiples of M (None: off).
    pub temporal: Option<f64>,
    /// The MIS weights of temporal reuse (how the previous frame's reservoir is weighed).
    pub temporal_mis: TemporalMis,
    /// Trace each initial sample's shadow ray before reuse (occluded samples do not spread).
    pub visibility: bool,
    pub mis: Mis,
    /// Use the guide ([`super::GuideSettings`]): its learned proposal for the initial
    /// candidates and Ṽ in the resampling targets.
    pub guide: bool,
}

/// The course's default confidence cap (20 × M).
pub const DEFAULT_CONFIDENCE_CAP: f64 = 20.0;

impl Default for Reuse {
    /// Two neighbours within 8 pixels, once per frame, pairwise MIS; no temporal reuse, no
    /// visibility reuse and no guide. On `many-lights` (`ris-lab bench --scene`) no unbiased
    /// reuse without the guide beat RIS at equal time: shadow rays cost some 40 candidates
    /// there, visibility-aware reuse needs two more rays per neighbour, and temporal reuse of
    /// a still scene re-weights the same candidates while it correlates the frames. This one
    /// costs no extra ray and came within the noise of the best. The guide is off, so that
    /// the default is the published algorithm.
    fn default() -> Self {
        Reuse {
            spatial: Some(Spatial {
                k: 2,
                radius: 8,
                iterations: 1,
            }),
            temporal: None,
            temporal_mis: TemporalMis::Prior,
            visibility: false,
            mis: Mis::Pairwise,
            guide: false,
        }
    }
}

/// The confidence cap of [`Reuse::moving`]: in a moving scene the previous frame's
/// reservoir counts for at most as many candidates as this frame's (1 × M).
pub const MOVING_CONFIDENCE_CAP: f64 = 1.0;

impl Reuse {
    /// The reuse of an animation (`ris-lab scene --frames`) when none is asked for:
    /// temporal reuse alone, with the previous frame's targets in its MIS weights (the
    /// unbiased form), at a confidence cap of [`MOVING_CONFIDENCE_CAP`], with visibility
    /// reuse and pairwise MIS. It was the most efficient unbiased setting per frame at equal
    /// time per frame on moving-blinds (`ris-lab bench --scene --frames 240`, the README's
    /// table): spatial reuse costs more shadow rays than the variance it removes there, and
    /// a higher cap keeps samples whose visibility the sliding louvre has changed.
    pub fn moving() -> Reuse {
        Reuse {
            spatial: None,
            temporal: Some(MOVING_CONFIDENCE_CAP),
            temporal_mis: TemporalMis::Prior,
            visibility: true,
            mis: Mis::Pairwise,
            guide: false,
        }
    }

    /// Checks the settings against the limits.
    pub fn check(&self) -> Result<()> {
        if let Some(s) = self.spatial {
            limits::REUSE_NEIGHBOURS.check(s.k as u64)?;
            limits::REUSE_RADIUS.check(s.radius as u64)?;
            limits::REUSE_ITERATIONS.check(s.iterations as u64)?;
        }
        if let Some(cap) = self.temporal {
            limits::CONFIDENCE_CAP.check(cap)?;
        }
        Ok(())
    }

    /// A short description, e.g. `spatial 2,8,1 · temporal ×20 · visibility · pairwise`.
    pub fn label(&self) -> String {
        let mut parts = Vec::new();
        match self.spatial {
            Some(s) if s.k > 0 && s.iterations > 0 => {
                parts.push(format!("spatial {},{},{}", s.k, s.radius, s.iterations))
            }
            _ => parts.push("no spatial".to_string()),
        }
        match self.temporal {
            Some(cap) => parts.push(format!("temporal ×{}", crate::core::num::Num(cap))),
            None => parts.push("no temporal".to_string()),
        }
        if self.temporal.is_some() && self.temporal_mis != TemporalMis::Prior {
            parts.push(format!("temporal mis {}", self.temporal_mis.name()));
        }
        if self.visibility {
            parts.push("visibility".to_string());
        }
        if self.guide {
            parts.push("guided".to_string());
        }
        parts.push(self.mis.name().to_string());
        parts.join(" · ")
    }

    /// Whether any reservoir moves between pixels or frames.
    pub fn reuses(&self) -> bool {
        self.temporal.is_some() || self.spatial.is_some_and(|s| s.k > 0 && s.iterations > 0)
    }

    /// Spatial reuse as a frame of `pixels` pixels runs it: None when it reuses nothing (no
    /// neighbour, no iteration, or one pixel alone).
    pub(crate) fn spatial_for(&self, pixels: usize) -> Option<Spatial> {
        self.spatial
            .filter(|s| s.k > 0 && s.iterations > 0 && pixels > 1)
    }

    /// The form of the temporal combination's MIS weights: [`Reuse::mis`], or uniform under
    /// `temporal-mis uniform` (`prior` and `current` differ in the target the previous
    /// reservoir is weighed by, not in the form).
    pub(crate) fn temporal_weights(&self) -> Mis {
        match self.temporal_mis {
            TemporalMis::Prior | TemporalMis::Current => self.mis,
            TemporalMis::Uniform => Mis::Uniform,
        }
    }

    /// Whether the weights are unbiased in a moving scene too.
    pub fn unbiased(&self) -> bool {
        self.mis.unbiased() && (self.temporal.is_none() || self.temporal_mis.unbiased())
    }

    /// Whether resampling targets include visibility (visibility reuse, unbiased weights).
    pub(crate) fn visible_targets(&self) -> bool {
        self.visibility && self.mis.unbiased()
    }
}
