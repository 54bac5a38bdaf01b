//! Which estimator of a 1-D integral (the one list every caller reads) and the integral it
//! estimates.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::core::domain::Domain;
use crate::core::error::{CoreError, Result};
use crate::core::function::Func;
use crate::core::proposal::Proposal;
use crate::core::sir::Method;
use crate::core::text::shorten;

/// An estimator of ∫_a^b f(x) dx.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Estimator {
    /// Uniform Monte Carlo: (b − a)·f(U) with U uniform on [a, b].
    Uniform,
    /// Importance sampling: f(X)/p(X) with X ~ p (0 where p = 0).
    Is,
    /// Resampled importance sampling with batch SIR: f(Y)/g(Y) · (1/M)Σw.
    Ris,
    /// Resampled importance sampling with streaming (reservoir) SIR.
    StreamingRis,
}

impl Estimator {
    /// Every estimator of a 1-D integral, in the order of increasing sophistication.
    pub const ALL: [Estimator; 4] = [
        Estimator::Uniform,
        Estimator::Is,
        Estimator::Ris,
        Estimator::StreamingRis,
    ];

    /// Short name: `uniform`, `is`, `ris` or `streaming-ris`.
    pub fn name(self) -> &'static str {
        match self {
            Estimator::Uniform => "uniform",
            Estimator::Is => "is",
            Estimator::Ris => "ris",
            Estimator::StreamingRis => "streaming-ris",
        }
    }

    /// The resampling method behind a RIS estimator (None for uniform and IS).
    pub fn resampling(self) -> Option<Method> {
        match self {
            Estimator::Uniform | Estimator::Is => None,
            Estimator::Ris => Some(Method::Batch),
            Estimator::StreamingRis => Some(Method::Streaming),
        }
    }

    /// Whether the estimator draws from the proposal p.
    pub fn uses_proposal(self) -> bool {
        match self {
            Estimator::Uniform => false,
            Estimator::Is | Estimator::Ris | Estimator::StreamingRis => true,
        }
    }
}

impl fmt::Display for Estimator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Estimator {
    type Err = CoreError;

    fn from_str(s: &str) -> Result<Estimator> {
        let key = s.trim().to_ascii_lowercase();
        Estimator::ALL
            .into_iter()
            .find(|e| e.name() == key)
            .ok_or_else(|| {
                CoreError::parameter(
                    "estimator",
                    format!(
                        "unknown estimator `{}` (known: {})",
                        shorten(s.trim()),
                        Estimator::ALL.map(Estimator::name).join(", ")
                    ),
                )
            })
    }
}

/// The integral ∫_a^b f(x) dx over `domain`, with the proposal p and the resampling
/// target g (g ≥ 0, ideally ∝ |f|) used by the estimators.
#[derive(Debug, Clone)]
pub struct IntegralProblem {
    /// The integrand (may be signed).
    pub f: Func,
    /// The resampling target of RIS.
    pub g: Func,
    /// The proposal density of IS and RIS; it must live on `domain`.
    pub proposal: Proposal,
    /// The integration interval [a, b].
    pub domain: Domain,
}

impl IntegralProblem {
    /// A problem on the proposal's domain.
    pub fn new(f: Func, g: Func, proposal: Proposal) -> IntegralProblem {
        let domain = proposal.domain();
        IntegralProblem {
            f,
            g,
            proposal,
            domain,
        }
    }
}
