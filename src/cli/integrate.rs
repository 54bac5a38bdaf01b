//! `ris-lab integrate`: ∫f by uniform MC, importance sampling, RIS and streaming RIS.

use std::io::Write;

use anyhow::Result;
use clap::{Args, ValueEnum};
use ris_lab::core::estimators::{Estimate, Estimator, estimate};
use ris_lab::core::parallel::Control;
use ris_lab::core::{Preset, Problem};
use serde_json::json;

use super::{DEFAULT_SEED, ProblemArgs, finite_or_null, parse_count, with_threads};

/// Output format of `integrate` and `tradeoff`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TableFormat {
    Table,
    Csv,
    Json,
}

/// Which estimators to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodChoice {
    Uniform,
    Is,
    Ris,
    StreamingRis,
    All,
}

impl MethodChoice {
    pub fn estimators(self) -> Vec<Estimator> {
        match self {
            MethodChoice::Uniform => vec![Estimator::Uniform],
            MethodChoice::Is => vec![Estimator::Is],
            MethodChoice::Ris => vec![Estimator::Ris],
            MethodChoice::StreamingRis => vec![Estimator::StreamingRis],
            MethodChoice::All => Estimator::ALL.to_vec(),
        }
    }
}

/// The integrand and problem shared by `integrate` and `tradeoff`.
#[derive(Debug, Args)]
pub struct IntegralArgs {
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// Integrand f as an expression in x (may change sign); default: the preset's.
    #[arg(
        long = "f",
        visible_alias = "integrand",
        value_name = "EXPR",
        allow_hyphen_values = true
    )]
    pub f: Option<String>,
    /// Use g = |f| as the resampling target (for a signed f).
    #[arg(long)]
    pub g_abs_f: bool,
    /// Random seed (results do not depend on the thread count).
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    pub format: TableFormat,
}

impl IntegralArgs {
    /// The preset and the problem with every override applied.
    pub fn resolve(&self) -> Result<(Preset, Problem)> {
        let mut args = self.problem.clone();
        if self.g_abs_f {
            let f = match &self.f {
                Some(f) => f.clone(),
                None => {
                    let (preset, _) = self.problem.resolve("x2sinx", None)?;
                    preset.spec.integrand.unwrap_or(preset.spec.target)
                }
            };
            args.target = Some(format!("abs({f})"));
            let (preset, mut problem) = args.resolve("x2sinx", Some(&f))?;
            problem.exact = if self.f.is_none() {
                preset
                    .spec
                    .exact
                    .as_deref()
                    .map(ris_lab::core::Expr::constant)
                    .transpose()?
            } else {
                None
            };
            return Ok((preset, problem));
        }
        let (preset, mut problem) = args.resolve("x2sinx", self.f.as_deref())?;
        if self.f.is_none() && self.problem.target.is_some() {
            // A new g does not change ∫f.
            problem.exact = preset
                .spec
                .exact
                .as_deref()
                .map(ris_lab::core::Expr::constant)
                .transpose()?;
        }
        Ok((preset, problem))
    }
}

/// Estimate ∫f with several methods, side by side.
#[derive(Debug, Args)]
pub struct IntegrateArgs {
    #[command(flatten)]
    pub common: IntegralArgs,
    /// Estimators to run.
    #[arg(long, value_enum, default_value = "all")]
    pub method: MethodChoice,
    /// Candidates per output for RIS (default: the preset's M).
    #[arg(short = 'm', long = "m", value_parser = parse_count)]
    pub m: Option<u64>,
    /// Outputs per estimator.
    #[arg(short = 'n', long = "n", value_parser = parse_count, default_value = "100000")]
    pub n: u64,
}

pub fn run(args: &IntegrateArgs) -> Result<()> {
    let (preset, problem) = args.common.resolve()?;
    let m = args.m.unwrap_or(preset.m);
    let ip = problem.integral_problem();
    let results: Vec<Estimate> = with_threads(args.common.threads, || {
        args.method
            .estimators()
            .into_iter()
            .map(|e| estimate(&ip, e, m, args.n, args.common.seed, &Control::new()))
            .collect::<ris_lab::core::Result<Vec<_>>>()
    })??;
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    match args.common.format {
        TableFormat::Json => {
            let rows: Vec<_> = results
                .iter()
                .map(|r| {
                    json!({
                        "method": r.estimator.name(),
                        "estimate": finite_or_null(r.estimate),
                        "std_error": finite_or_null(r.std_error),
                        "variance": finite_or_null(r.variance),
                        "n": r.n,
                        "m": r.m,
                        "seconds": r.seconds,
                        "null_samples": r.null_samples,
                        "exact": problem.exact.map(finite_or_null),
                        "error": problem.exact.map(|x| finite_or_null(r.estimate - x)),
                        "warnings": r.warnings,
                    })
                })
                .collect();
            serde_json::to_writer_pretty(&mut out, &rows)?;
            writeln!(out)?;
        }
        TableFormat::Csv => {
            writeln!(
                out,
                "method,estimate,std_error,n,m,seconds,null_samples,exact,warnings"
            )?;
            for r in &results {
                writeln!(
                    out,
                    "{},{},{},{},{},{},{},{},\"{}\"",
                    r.estimator.name(),
                    r.estimate,
                    r.std_error,
                    r.n,
                    r.m,
                    r.seconds,
                    r.null_samples,
                    problem.exact.map(|x| x.to_string()).unwrap_or_default(),
                    r.warnings.join("; ").replace('"', "'")
                )?;
            }
        }
        TableFormat::Table => {
            writeln!(
                out,
                "∫ f = {} on [{}, {}], proposal {}, g = {}{}",
                problem.integrand.text(),
                problem.domain.a(),
                problem.domain.b(),
                problem.proposal.spec(),
                problem.target.text(),
                problem
                    .exact
                    .map(|x| format!(", exact {x:.10}"))
                    .unwrap_or_default()
            )?;
            writeln!(
                out,
                "{:<14} {:>14} {:>12} {:>9} {:>10} {:>6} {:>10} {:>8}",
                "method", "estimate", "std error", "|err|/se", "N", "M", "seconds", "nulls"
            )?;
            for r in &results {
                let z = problem
                    .exact
                    .map(|x| format!("{:.2}", (r.estimate - x).abs() / r.std_error))
                    .unwrap_or_else(|| "-".into());
                writeln!(
                    out,
                    "{:<14} {:>14.8} {:>12.3e} {:>9} {:>10} {:>6} {:>10.4} {:>8}",
                    r.estimator.name(),
                    r.estimate,
                    r.std_error,
                    z,
                    r.n,
                    r.m,
                    r.seconds,
                    r.null_samples
                )?;
                for w in &r.warnings {
                    writeln!(out, "{:<14} warning: {w}", "")?;
                }
            }
        }
    }
    out.flush()?;
    Ok(())
}
