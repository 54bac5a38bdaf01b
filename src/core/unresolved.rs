//! A part of a result that cannot be computed, and why: carried by
//! [`crate::core::CoreError::Unresolved`] from where it is found and turned into a
//! [`crate::core::warning::Warning::Unresolved`] by callers that go on without it. A leaf
//! module, so that errors and warnings both name it without importing each other.

use std::fmt;

use serde::Serialize;

use super::num::Num;

/// A part of a result that could not be computed, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Unresolved {
    pub part: Part,
    pub reason: Reason,
}

/// The parts of a result that may be unresolved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Part {
    /// g/∫g, the normalised target (and with it the M = ∞ curve).
    NormalizedTarget,
    /// The exact finite-M density of SIR output.
    ExactDensity,
}

/// Why a part is unresolved.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "reason", rename_all = "kebab-case")]
pub enum Reason {
    /// g was 0 at every quadrature node and probe point: ∫g is 0 as far as f64 can tell (a
    /// spike narrower than `spacing` anywhere else would be missed).
    NoMass { nodes: usize, spacing: f64 },
    /// g is positive (at most `largest`) but so small that its integral underflows f64: the
    /// normalised g/∫g cannot be formed.
    Underflow { largest: f64 },
    /// The proposal is narrower than f64 resolves where it lives: every candidate is (nearly)
    /// the same point.
    ProposalTooNarrow { sigma: f64, spacing: f64, at: f64 },
    /// The proposal's mass was not found by the quadrature.
    ProposalMassMissed,
    /// The quadrature did not reach its tolerance within its budget of panels.
    NotConverged { relative_error: f64, panels: usize },
}

impl fmt::Display for Part {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Part::NormalizedTarget => "the normalised target g/∫g",
            Part::ExactDensity => "the exact density",
        })
    }
}

impl fmt::Display for Reason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Reason::NoMass { nodes, spacing } => write!(
                f,
                "g is 0 at all {nodes} quadrature nodes and probe points, so ∫g = 0 as far as \
                 can be seen (a spike narrower than {} would be missed)",
                Num(*spacing)
            ),
            Reason::Underflow { largest } => write!(
                f,
                "g is positive but at most {} where the quadrature looked, so small that ∫g \
                 underflows f64; multiply g by a constant (g/∫g does not change)",
                Num(*largest)
            ),
            Reason::ProposalTooNarrow { sigma, spacing, at } => write!(
                f,
                "the proposal's σ = {} is narrower than f64 resolves near {} (spacing {}): \
                 every candidate is nearly the same point",
                Num(*sigma),
                Num(*at),
                Num(*spacing)
            ),
            Reason::ProposalMassMissed => {
                f.write_str("the quadrature found no mass of the proposal (it is 0 at every node)")
            }
            Reason::NotConverged {
                relative_error,
                panels,
            } => write!(
                f,
                "the quadrature reached a relative error of only {} with {panels} panels",
                Num(*relative_error)
            ),
        }
    }
}

impl fmt::Display for Unresolved {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} is not shown: {}", self.part, self.reason)
    }
}
