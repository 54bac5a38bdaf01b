//! `ris-lab integrate`: ∫f by uniform MC, importance sampling, RIS and streaming RIS.

use std::io::Write;

use anyhow::Result;
use clap::{Args, ValueEnum};
use ris_lab::core::estimators::{Estimate, Estimator, estimate};
use ris_lab::core::limits;
use ris_lab::core::warning::push_unique;
use ris_lab::core::{Preset, Problem};
use ris_lab::report::{estimate_json, estimates_csv, estimates_table};

use super::{DEFAULT_SEED, ProblemArgs, parse, print_warnings, progress, with_threads};

/// Output format of `integrate` and `tradeoff`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TableFormat {
    Table,
    Csv,
    Json,
}

/// Which estimators to run: one of [`Estimator::ALL`], or all of them.
pub type MethodChoice = parse::Choice<Estimator>;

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
    #[arg(long, value_parser = parse::seed, allow_negative_numbers = true,
          default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// Worker threads (default: all cores).
    #[arg(long, value_parser = parse::threads, allow_negative_numbers = true)]
    pub threads: Option<u64>,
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
    #[arg(long, value_parser = parse::one_of(&Estimator::ALL, Estimator::name, true),
          default_value = "all")]
    pub method: MethodChoice,
    /// Candidates per output for RIS (default: the preset's M).
    #[arg(short = 'm', long = "m", value_parser = parse::m, allow_negative_numbers = true)]
    pub m: Option<u64>,
    /// Outputs per estimator.
    #[arg(short = 'n', long = "n", value_parser = parse::n, allow_negative_numbers = true,
          default_value = "100000")]
    pub n: u64,
}

pub fn run(args: &IntegrateArgs) -> Result<()> {
    let (preset, problem) = args.common.resolve()?;
    let m = args.m.unwrap_or(preset.m);
    limits::M.check(m)?;
    let estimators = args.method.values(&Estimator::ALL);
    if estimators.iter().any(|e| e.resampling().is_some()) {
        limits::candidates(m, args.n)?;
    }
    let ip = problem.integral_problem();
    let control = super::control();
    let results: Vec<Estimate> = with_threads(args.common.threads, || {
        estimators
            .iter()
            .map(|&e| {
                // Counted in candidates: M per output of RIS, one per plain sample.
                let per_output = if e.resampling().is_some() { m } else { 1 };
                let _bar = progress::watch_candidates(&control, per_output, args.n, e.to_string());
                estimate(&ip, e, m, args.n, args.common.seed, &control)
            })
            .collect::<ris_lab::core::Result<Vec<_>>>()
    })??;
    // Warnings go to stderr in every format (JSON and CSV also carry each estimate's own).
    let mut warnings = Vec::new();
    for w in results.iter().flat_map(|r| &r.warnings) {
        push_unique(&mut warnings, w.clone());
    }
    print_warnings(&warnings);
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    match args.common.format {
        TableFormat::Json => {
            let rows: Vec<_> = results
                .iter()
                .map(|r| estimate_json(r, problem.exact))
                .collect();
            serde_json::to_writer_pretty(&mut out, &rows)?;
            writeln!(out)?;
        }
        TableFormat::Csv => out.write_all(estimates_csv(&results, problem.exact).as_bytes())?,
        TableFormat::Table => out.write_all(estimates_table(&problem, &results).as_bytes())?,
    }
    out.flush()?;
    Ok(())
}
