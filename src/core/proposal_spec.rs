//! The proposal as data: what `uniform:LO,HI`, `gauss:MU,SIGMA`, `expr:EXPR`, `mix:…` say,
//! parsed once from text and printed back ([`ProposalSpec`]); [`super::Proposal::new`]
//! makes the density of it on a domain.
//!
//! Parsing checks the syntax only (names, numbers, the mixture's `W*P` pieces); what a
//! spec must satisfy to be a density — LO < HI, σ > 0, weights ≥ 0, the expression and the
//! domain — is checked when the proposal is built, so that a spec the app's widgets hold
//! half-edited still prints, saves and loads. Printing is exact: every number is written
//! with the fewest digits that read back to the same f64, so text → spec → text → spec
//! gives the same spec (a property test checks it).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::domain::split_pair;
use super::error::{CoreError, Result};
use super::expr::{Expr, check_length};
use super::num::Num;
use super::text::shorten;

/// A proposal density's kind and parameters, independent of the domain.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum ProposalSpec {
    /// `uniform`: uniform on the whole domain.
    #[default]
    Uniform,
    /// `uniform:LO,HI`: uniform on [lo, hi] (inside the domain).
    UniformOn { lo: f64, hi: f64 },
    /// `linear`: pdf ∝ x − a.
    Linear,
    /// `gauss:MU,SIGMA`: Normal(mu, sigma) truncated to the domain.
    Gauss { mu: f64, sigma: f64 },
    /// `expr:EXPR`: pdf ∝ an expression in x (tabulated); the text as written, trimmed.
    Expr(String),
    /// `mix:W1*P1,W2*P2,…`: the mixture Σ wᵢ pᵢ / Σ wᵢ of (weight, component) pairs.
    Mix(Vec<(f64, ProposalSpec)>),
}

/// The names a proposal can start with.
const NAMES: [&str; 5] = ["uniform", "linear", "gauss", "expr", "mix"];

impl ProposalSpec {
    /// What the spec must satisfy besides its syntax and the domain: finite parameters,
    /// LO < HI, σ > 0, at most [`super::limits::MIX_COMPONENTS`] components, none of them a
    /// mixture, weights finite and ≥ 0 with a positive, finite sum. The reason, if not.
    pub fn check(&self) -> std::result::Result<(), String> {
        match self {
            ProposalSpec::UniformOn { lo, hi } => {
                if !(lo < hi) {
                    return Err(format!("need LO < HI, got {} and {}", Num(*lo), Num(*hi)));
                }
                if !lo.is_finite() || !hi.is_finite() {
                    return Err(format!(
                        "need finite LO and HI, got {} and {}",
                        Num(*lo),
                        Num(*hi)
                    ));
                }
            }
            ProposalSpec::Gauss { mu, sigma } => {
                if !(*sigma > 0.0) || !sigma.is_finite() || !mu.is_finite() {
                    return Err(format!(
                        "need finite MU and SIGMA > 0, got {} and {}",
                        Num(*mu),
                        Num(*sigma)
                    ));
                }
            }
            ProposalSpec::Mix(parts) => {
                super::limits::MIX_COMPONENTS
                    .check(parts.len() as u64)
                    .map_err(|e| e.to_string())?;
                for (w, p) in parts {
                    if !(*w >= 0.0) || !w.is_finite() {
                        return Err(format!("a weight must be finite and ≥ 0, got {}", Num(*w)));
                    }
                    if matches!(p, ProposalSpec::Mix(_)) {
                        return Err("a mixture's components cannot be mixtures".into());
                    }
                    p.check().map_err(|reason| {
                        CoreError::Proposal {
                            spec: p.to_string(),
                            reason,
                        }
                        .to_string()
                    })?;
                }
                let total: f64 = parts.iter().map(|(w, _)| w).sum();
                if !(total > 0.0) || !total.is_finite() {
                    return Err("the weights must have a positive, finite sum".into());
                }
            }
            ProposalSpec::Uniform | ProposalSpec::Linear | ProposalSpec::Expr(_) => {}
        }
        Ok(())
    }
}

impl FromStr for ProposalSpec {
    type Err = CoreError;

    /// Parses `uniform`, `uniform:LO,HI`, `linear`, `gauss:MU,SIGMA`, `expr:EXPR` or a
    /// mixture of these, `mix:W1*P1,W2*P2,…`; numbers are constant expressions (`pi/4`).
    fn from_str(text: &str) -> Result<ProposalSpec> {
        check_length(text)?;
        let text = text.trim();
        parse_one(text).map_err(|reason| CoreError::Proposal {
            spec: text.to_string(),
            reason,
        })
    }
}

/// The syntax of one proposal (a mixture's components recursively), the reason if wrong.
fn parse_one(text: &str) -> std::result::Result<ProposalSpec, String> {
    let (name, args) = match text.split_once(':') {
        Some((n, a)) => (n.trim(), Some(a.trim())),
        None => (text, None),
    };
    let pair = |args: Option<&str>, what: &str| -> std::result::Result<(f64, f64), String> {
        let args = args.ok_or_else(|| format!("expected {name}:{what}"))?;
        let (l, r) = split_pair(args)
            .ok_or_else(|| format!("expected {name}:{what}, got `{}`", shorten(args)))?;
        Ok((number(l)?, number(r)?))
    };
    Ok(match name {
        "uniform" => match args {
            None => ProposalSpec::Uniform,
            Some(_) => {
                let (lo, hi) = pair(args, "LO,HI")?;
                ProposalSpec::UniformOn { lo, hi }
            }
        },
        "linear" => {
            if args.is_some() {
                return Err("`linear` takes no parameters".into());
            }
            ProposalSpec::Linear
        }
        "gauss" => {
            let (mu, sigma) = pair(args, "MU,SIGMA")?;
            ProposalSpec::Gauss { mu, sigma }
        }
        "expr" => ProposalSpec::Expr(args.ok_or("expected expr:EXPR")?.to_string()),
        "mix" => {
            let args = args.ok_or("expected mix:W1*P1,W2*P2,…")?;
            let mut parts = Vec::new();
            for (w, p) in mixture_parts(args)? {
                let p: ProposalSpec = p.parse().map_err(|e: CoreError| e.to_string())?;
                parts.push((number(&w)?, p));
            }
            ProposalSpec::Mix(parts)
        }
        _ => {
            return Err(format!(
                "unknown proposal `{}` (known: uniform, uniform:LO,HI, linear, gauss:MU,SIGMA, expr:EXPR, mix:W1*P1,W2*P2,…)",
                shorten(name)
            ));
        }
    })
}

/// A parameter: a constant expression with a finite value (so that it prints exactly).
fn number(text: &str) -> std::result::Result<f64, String> {
    let v = Expr::constant(text).map_err(|e| e.to_string())?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!(
            "`{}` is {}; a parameter must be a finite number",
            shorten(text.trim()),
            Num(v)
        ))
    }
}

/// Splits a mixture's `W1*P1,W2*P2,…` into its components: a piece starts a component when
/// it reads `NUMBER*NAME` with NAME a proposal's name; any other piece (a proposal's own
/// parameters) belongs to the component before it.
fn mixture_parts(args: &str) -> std::result::Result<Vec<(String, String)>, String> {
    let mut parts: Vec<(String, String)> = Vec::new();
    for piece in args.split(',') {
        let starts = piece.split_once('*').filter(|(w, rest)| {
            let name = rest.trim().split(':').next().unwrap_or("").trim();
            !w.trim().is_empty() && Expr::constant(w.trim()).is_ok() && NAMES.contains(&name)
        });
        match (starts, parts.last_mut()) {
            (Some((w, rest)), _) => parts.push((w.trim().to_string(), rest.trim().to_string())),
            (None, Some(last)) => {
                last.1.push(',');
                last.1.push_str(piece.trim());
            }
            (None, None) => {
                return Err(format!(
                    "expected mix:W1*P1,W2*P2,… (a weight, `*`, a proposal), got `{}`",
                    shorten(piece.trim())
                ));
            }
        }
    }
    Ok(parts)
}

/// `v` with the fewest digits that parse back to it: plain decimals for moderate
/// magnitudes, exponent notation (`1e-300`) where plain digits would be long.
pub fn exact(v: f64) -> String {
    let plain = format!("{v}");
    if plain.len() <= 24 {
        plain
    } else {
        format!("{v:e}")
    }
}

impl fmt::Display for ProposalSpec {
    /// The text [`ProposalSpec::from_str`] reads back to this spec.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ProposalSpec::Uniform => write!(f, "uniform"),
            ProposalSpec::UniformOn { lo, hi } => {
                write!(f, "uniform:{},{}", exact(*lo), exact(*hi))
            }
            ProposalSpec::Linear => write!(f, "linear"),
            ProposalSpec::Gauss { mu, sigma } => {
                write!(f, "gauss:{},{}", exact(*mu), exact(*sigma))
            }
            ProposalSpec::Expr(text) => write!(f, "expr:{}", text.trim()),
            ProposalSpec::Mix(parts) => {
                write!(f, "mix:")?;
                for (i, (w, p)) in parts.iter().enumerate() {
                    let sep = if i == 0 { "" } else { ", " };
                    write!(f, "{sep}{}*{p}", exact(*w))?;
                }
                Ok(())
            }
        }
    }
}

/// Serialised as its text: the form presets, the command line and settings saved before
/// the spec was typed all use.
impl Serialize for ProposalSpec {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for ProposalSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        String::deserialize(d)?
            .parse()
            .map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_prints() {
        for (text, spec, printed) in [
            ("uniform", ProposalSpec::Uniform, "uniform"),
            (
                " uniform: 0, 0.6 ",
                ProposalSpec::UniformOn { lo: 0.0, hi: 0.6 },
                "uniform:0,0.6",
            ),
            ("linear", ProposalSpec::Linear, "linear"),
            (
                "gauss:pi/4,1e-300",
                ProposalSpec::Gauss {
                    mu: std::f64::consts::FRAC_PI_4,
                    sigma: 1e-300,
                },
                "gauss:0.7853981633974483,1e-300",
            ),
            (
                "expr: max(x, 0.5) ",
                ProposalSpec::Expr("max(x, 0.5)".into()),
                "expr:max(x, 0.5)",
            ),
            (
                "mix:0.45*gauss:0.25,0.04, 0.45*gauss:0.75,0.04, 0.1*uniform",
                ProposalSpec::Mix(vec![
                    (
                        0.45,
                        ProposalSpec::Gauss {
                            mu: 0.25,
                            sigma: 0.04,
                        },
                    ),
                    (
                        0.45,
                        ProposalSpec::Gauss {
                            mu: 0.75,
                            sigma: 0.04,
                        },
                    ),
                    (0.1, ProposalSpec::Uniform),
                ]),
                "mix:0.45*gauss:0.25,0.04, 0.45*gauss:0.75,0.04, 0.1*uniform",
            ),
        ] {
            let parsed: ProposalSpec = text.parse().unwrap();
            assert_eq!(parsed, spec, "{text}");
            assert_eq!(parsed.to_string(), printed, "{text}");
        }
    }

    /// Syntax errors are refused when parsed; what needs checking beyond syntax parses and
    /// is refused by `check` (and so when built).
    #[test]
    fn syntax_at_parse_the_rest_at_check() {
        for bad in [
            "nope",
            "uniform:1",
            "gauss:0",
            "linear:3",
            "mix",
            "mix:",
            "mix:uniform",
            "mix:1e400*uniform",
            "mix:1*nope",
            "mix:1*gauss:0.3",
            "gauss:1/0,1",
        ] {
            assert!(bad.parse::<ProposalSpec>().is_err(), "{bad}");
        }
        for unchecked in [
            "uniform:0.5,0.2",
            "gauss:0,-1",
            "mix:-1*uniform,2*linear",
            "mix:0*uniform",
            "mix:1*mix:1*uniform",
        ] {
            let spec: ProposalSpec = unchecked.parse().unwrap();
            assert!(spec.check().is_err(), "{unchecked}");
            assert_eq!(spec.to_string().parse::<ProposalSpec>().unwrap(), spec);
        }
    }

    #[test]
    fn serde_is_the_text() {
        #[derive(Serialize, Deserialize, PartialEq, Debug)]
        struct File {
            proposal: ProposalSpec,
        }
        let file: File = toml::from_str("proposal = \"gauss:0.5, 0.1\"").unwrap();
        assert_eq!(
            file.proposal,
            ProposalSpec::Gauss {
                mu: 0.5,
                sigma: 0.1
            }
        );
        assert_eq!(
            toml::to_string(&file).unwrap().trim(),
            "proposal = \"gauss:0.5,0.1\""
        );
        assert!(toml::from_str::<File>("proposal = \"nope\"").is_err());
    }
}
