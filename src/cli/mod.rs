//! The command line: shared arguments, number parsing and error reporting.

pub mod bench;
#[cfg(feature = "gui")]
pub mod export;
#[cfg(feature = "gui")]
pub mod gui;
pub mod integrate;
pub mod presets;
pub mod sample;
pub mod scene;
pub mod stability;
pub mod tradeoff;

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args;
use ris_lab::core::domain::split_pair;
use ris_lab::core::{CoreError, Preset, Presets, Problem};

/// Default seed: runs are reproducible unless a seed is given.
pub const DEFAULT_SEED: u64 = 2005;

/// Where the problem comes from and what overrides it.
#[derive(Debug, Clone, Args)]
pub struct ProblemArgs {
    /// Preset to start from (`ris-lab presets` lists them).
    #[arg(long)]
    pub preset: Option<String>,
    /// Extra preset file (TOML with [[preset]] tables) to load before choosing the preset.
    #[arg(long, value_name = "PATH")]
    pub preset_file: Option<PathBuf>,
    /// Target g ≥ 0 as an expression in x, e.g. "cos(x)+sin(6*x)^4".
    #[arg(
        long,
        visible_alias = "g",
        value_name = "EXPR",
        allow_hyphen_values = true
    )]
    pub target: Option<String>,
    /// Proposal: uniform | uniform:LO,HI | linear | gauss:MU,SIGMA | expr:EXPR.
    #[arg(long, value_name = "SPEC", allow_hyphen_values = true)]
    pub proposal: Option<String>,
    /// Domain A,B (expressions allowed: 0,pi/2).
    #[arg(long, value_name = "A,B", allow_hyphen_values = true)]
    pub domain: Option<String>,
}

impl ProblemArgs {
    /// The chosen preset (after loading `--preset-file`) and the problem with overrides
    /// applied; `default` names the preset used when none is given. With `integrand`,
    /// f is replaced too.
    pub fn resolve(&self, default: &str, integrand: Option<&str>) -> Result<(Preset, Problem)> {
        let mut presets = Presets::builtin().context("loading the shipped presets")?;
        if let Some(path) = &self.preset_file {
            presets.extend(Presets::from_file(path)?);
        }
        let name = self.preset.as_deref().unwrap_or(match &self.preset_file {
            // A preset file given alone: use its first preset.
            Some(path) => {
                let first = Presets::from_file(path)?;
                let n = first.all().first().map(|p| p.name.clone());
                return match n {
                    Some(n) => self.finish(presets.get(&n)?.clone(), integrand),
                    None => bail!(CoreError::Preset(format!(
                        "{} holds no preset",
                        path.display()
                    ))),
                };
            }
            None => default,
        });
        let preset = presets.get(name)?.clone();
        self.finish(preset, integrand)
    }

    fn finish(&self, mut preset: Preset, integrand: Option<&str>) -> Result<(Preset, Problem)> {
        let spec = &mut preset.spec;
        if let Some(t) = &self.target {
            spec.target = t.clone();
            if integrand.is_none() && self.target.is_some() {
                // A new target invalidates the preset's exact value unless f is kept.
                if spec.integrand.is_none() {
                    spec.exact = None;
                }
            }
        }
        if let Some(f) = integrand {
            spec.integrand = Some(f.to_string());
            spec.exact = None;
        }
        if let Some(p) = &self.proposal {
            spec.proposal = p.clone();
        }
        if let Some(d) = &self.domain {
            let (a, b) = split_pair(d).ok_or_else(|| {
                CoreError::parameter("domain", format!("`{d}` is not of the form A,B"))
            })?;
            spec.domain = [a.to_string(), b.to_string()];
            spec.exact = None;
        }
        let problem = spec.build()?;
        Ok((preset, problem))
    }
}

/// Parses a positive count written as 1000000, 1_000_000, 1e6 or 10^6.
pub fn parse_count(s: &str) -> std::result::Result<u64, String> {
    let t = s.trim().replace('_', "");
    if let Ok(v) = t.parse::<u64>() {
        return Ok(v);
    }
    let v = if let Some((base, exp)) = t.split_once('^') {
        let base: f64 = base.parse().map_err(|_| format!("`{s}` is not a count"))?;
        let exp: f64 = exp.parse().map_err(|_| format!("`{s}` is not a count"))?;
        base.powf(exp)
    } else {
        t.parse::<f64>()
            .map_err(|_| format!("`{s}` is not a count"))?
    };
    if !(v >= 0.0) || v.fract() != 0.0 || v > u64::MAX as f64 {
        return Err(format!("`{s}` is not a whole number ≥ 0"));
    }
    Ok(v as u64)
}

/// Runs `f` on a rayon pool of `threads` threads (all cores when `None`).
pub fn with_threads<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> Result<T> {
    match threads {
        None => Ok(f()),
        Some(0) => bail!(CoreError::parameter(
            "threads",
            "at least one thread is needed"
        )),
        Some(t) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .context("starting the thread pool")?;
            Ok(pool.install(f))
        }
    }
}

/// Exit code for an error: 2 for bad input (anything the core rejected), 1 otherwise.
pub fn exit_code(e: &anyhow::Error) -> u8 {
    let bad_input = |c: &(dyn std::error::Error + 'static)| {
        #[cfg(feature = "gui")]
        if matches!(
            c.downcast_ref::<ris_lab::app::headless::HeadlessError>(),
            Some(ris_lab::app::headless::HeadlessError::NoAdapter(_))
        ) {
            return true;
        }
        c.downcast_ref::<CoreError>().is_some()
    };
    if e.chain().any(bad_input) { 2 } else { 1 }
}

/// JSON numbers cannot be NaN or ∞: those become null.
pub fn finite_or_null(v: f64) -> serde_json::Value {
    if v.is_finite() {
        serde_json::json!(v)
    } else {
        serde_json::Value::Null
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts() {
        assert_eq!(parse_count("1000"), Ok(1000));
        assert_eq!(parse_count("1e6"), Ok(1_000_000));
        assert_eq!(parse_count("10^6"), Ok(1_000_000));
        assert_eq!(parse_count("1_000"), Ok(1000));
        assert!(parse_count("1.5").is_err());
        assert!(parse_count("-3").is_err());
        assert!(parse_count("x").is_err());
    }
}
