//! A resampling / integration problem: domain, target g, integrand f, proposal p.

use serde::{Deserialize, Serialize};

use super::domain::Domain;
use super::error::{CoreError, Result};
use super::estimators::IntegralProblem;
use super::expr::Expr;
use super::function::Func;
use super::num::Num;
use super::proposal::Proposal;
use super::proposal_spec::ProposalSpec;

/// A problem as text, the form presets, the command line and the app edit.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct ProblemSpec {
    /// Target g (expression in x or `builtin:NAME`), g ≥ 0.
    pub target: String,
    /// Integrand f; `None` means f = g.
    #[serde(default)]
    pub integrand: Option<String>,
    /// Proposal specification (see [`Proposal::parse`]).
    pub proposal: String,
    /// Domain ends as constant expressions.
    pub domain: [String; 2],
    /// The exact value of ∫f, as a constant expression, when known.
    #[serde(default)]
    pub exact: Option<String>,
}

/// A checked, compiled problem.
#[derive(Debug, Clone)]
pub struct Problem {
    pub domain: Domain,
    pub target: Func,
    pub integrand: Func,
    /// f = g: the problem was given no integrand of its own, so `integrand` is the target
    /// (views that draw f beside g draw it once).
    pub integrand_is_target: bool,
    pub proposal: Proposal,
    /// Exact ∫_a^b f, when known.
    pub exact: Option<f64>,
}

impl Problem {
    /// The integration problem ∫f with proposal p and resampling target g.
    pub fn integral_problem(&self) -> IntegralProblem {
        IntegralProblem {
            f: self.integrand.clone(),
            g: self.target.clone(),
            proposal: self.proposal.clone(),
            domain: self.domain,
        }
    }
}

impl ProblemSpec {
    /// Whether `other` states the same problem: the same texts, but the proposals compared
    /// as specs ([`ProposalSpec`]), so that `gauss: pi/4, 0.1` and the text the app prints
    /// for it, `gauss:0.7853981633974483,0.1`, are one proposal.
    pub fn same_problem(&self, other: &ProblemSpec) -> bool {
        let spec = |s: &ProblemSpec| s.proposal.parse::<ProposalSpec>().ok();
        self.target == other.target
            && self.integrand == other.integrand
            && self.domain == other.domain
            && self.exact == other.exact
            && (self.proposal == other.proposal
                || spec(self).is_some_and(|p| Some(p) == spec(other)))
    }

    /// Parses and checks everything: expressions parse, the domain is valid, g is finite and
    /// ≥ 0 and f is finite on a fine grid of the domain, and the proposal is valid there.
    pub fn build(&self) -> Result<Problem> {
        let end = |t: &str, which: &str| {
            Expr::constant(t)
                .map_err(|e| CoreError::parameter("domain", format!("{which} end: {e}")))
        };
        let domain = Domain::new(
            end(&self.domain[0], "lower")?,
            end(&self.domain[1], "upper")?,
        )?;
        let target = Func::parse(&self.target)?;
        target.check_on(&domain, "the target g", true)?;
        let integrand = match &self.integrand {
            Some(f) => {
                let f = Func::parse(f)?;
                f.check_on(&domain, "the integrand f", false)?;
                f
            }
            None => target.clone(),
        };
        let proposal = Proposal::parse(&self.proposal, domain)?;
        let exact = self.exact.as_deref().map(Expr::constant).transpose()?;
        if let Some(v) = exact.filter(|v| !v.is_finite()) {
            return Err(CoreError::parameter(
                "exact",
                format!(
                    "the exact value of ∫f is {}; it must be a finite number",
                    Num(v)
                ),
            ));
        }
        Ok(Problem {
            domain,
            target,
            integrand,
            integrand_is_target: self.integrand.is_none(),
            proposal,
            exact,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> ProblemSpec {
        ProblemSpec {
            target: "x*sin(x)".into(),
            integrand: Some("x^2*sin(x)".into()),
            proposal: "linear".into(),
            domain: ["0".into(), "2".into()],
            exact: Some("4*sin(2)-2*cos(2)-2".into()),
        }
    }

    #[test]
    fn builds() {
        let p = spec().build().unwrap();
        assert!((p.exact.unwrap() - 2.4694834).abs() < 1e-6);
        assert!(p.integrand.is_builtin());
        assert!(!p.integrand_is_target);
        let same = ProblemSpec {
            integrand: None,
            ..spec()
        };
        assert!(same.build().unwrap().integrand_is_target);
    }

    #[test]
    fn the_same_problem_whatever_the_proposal_is_spelt() {
        let a = ProblemSpec {
            proposal: "gauss: pi/4, 0.1".into(),
            ..spec()
        };
        let printed = ProblemSpec {
            proposal: "gauss:0.7853981633974483,0.1".into(),
            ..spec()
        };
        assert!(a.same_problem(&printed) && printed.same_problem(&a));
        let other = ProblemSpec {
            proposal: "gauss:0.78,0.1".into(),
            ..spec()
        };
        assert!(!a.same_problem(&other));
        let bad = ProblemSpec {
            proposal: "nope".into(),
            ..spec()
        };
        assert!(bad.same_problem(&bad.clone()) && !bad.same_problem(&a));
        let target = ProblemSpec {
            target: "x".into(),
            ..printed.clone()
        };
        assert!(!a.same_problem(&target));
    }

    #[test]
    fn rejects_negative_target_and_nan_integrand() {
        let mut s = spec();
        s.target = "x-1".into();
        assert!(s.build().is_err());
        let mut s = spec();
        s.integrand = Some("1/(x-1)".into());
        let e = s.build().unwrap_err().to_string();
        assert!(e.contains("x = 1"), "{e}");
    }
}
