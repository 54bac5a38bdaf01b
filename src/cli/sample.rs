//! `ris-lab sample`: SIR outputs binned, with the exact finite-M density and the target.

use std::io::Write;

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use ris_lab::core::density::kde::{KdeOptions, kde};
use ris_lab::core::density::{ExactDensity, NormalizedTarget};
use ris_lab::core::estimators::{Estimator, support_warnings_for, unsampled};
use ris_lab::core::limits;
use ris_lab::core::sample::{FINE_BINS, SampleConfig, sample};
use ris_lab::core::sir::Method;
use ris_lab::core::warning::{or_unresolved, push_unique};
use ris_lab::report::{Distribution, json_num};
use serde_json::json;

use super::{DEFAULT_SEED, ProblemArgs, parse, print_warnings, progress, with_threads};

/// Output format of `sample`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SampleFormat {
    Csv,
    Json,
}

/// Draw N SIR outputs and print their histogram beside the exact density and the target.
#[derive(Debug, Args)]
pub struct SampleArgs {
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// Candidates per output (default: the preset's M).
    #[arg(short = 'm', long = "m", value_parser = parse::m, allow_negative_numbers = true)]
    pub m: Option<u64>,
    /// Outputs (1e6, 10^6 and 1_000_000 are accepted).
    #[arg(short = 'n', long = "n", value_parser = parse::n, allow_negative_numbers = true,
          default_value = "1000000")]
    pub n: u64,
    /// Histogram bins.
    #[arg(long, value_parser = parse::bins, allow_negative_numbers = true, default_value = "64")]
    pub bins: u64,
    /// Random seed; the output is the same for the same seed whatever the thread count.
    #[arg(long, value_parser = parse::seed, allow_negative_numbers = true,
          default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// Batch (buffered weights) or streaming (weighted reservoir) resampling.
    #[arg(long, value_parser = parse::method(), default_value = "batch")]
    pub method: Method,
    /// Worker threads (default: all cores).
    #[arg(long, value_parser = parse::threads, allow_negative_numbers = true)]
    pub threads: Option<u64>,
    /// Output format.
    #[arg(long, value_enum, default_value = "csv")]
    pub format: SampleFormat,
    /// JSON only: add a kernel density estimate (Silverman bandwidth unless --bandwidth).
    #[arg(long)]
    pub kde: bool,
    /// Kernel bandwidth for --kde (between a quarter of a fine bin and 100 domain widths).
    #[arg(long, value_parser = parse::bandwidth, allow_negative_numbers = true)]
    pub bandwidth: Option<f64>,
    /// Reflect the kernel estimate at the domain ends.
    #[arg(long)]
    pub reflect: bool,
}

pub fn run(args: &SampleArgs) -> Result<()> {
    let (preset, problem) = args.problem.resolve("egsr2005-fig1", None)?;
    let config = SampleConfig {
        m: args.m.unwrap_or(preset.m),
        n: args.n,
        seed: args.seed,
        method: args.method,
        bins: args.bins as usize,
    };
    config.validate()?;
    if let Some(h) = args.bandwidth {
        limits::bandwidth(problem.domain.width(), FINE_BINS).check(h)?;
    }
    let control = super::control();
    let (result, exact, target, warnings) = with_threads(args.threads, || -> Result<_> {
        let _bar = progress::watch_candidates(
            &control,
            config.m,
            config.n,
            format!("sampling M = {}", config.m),
        );
        let result = sample(&problem, &config, &control, |_| {})?;
        let (a, b) = (problem.domain.a(), problem.domain.b());
        let mut warnings = result.warnings();
        for w in support_warnings_for(&problem.integral_problem(), Estimator::Ris) {
            push_unique(&mut warnings, w);
        }
        let drawn = result.n_done.saturating_mul(config.m);
        if let Some(w) = unsampled(&problem.target, &problem.proposal, problem.domain, drawn) {
            push_unique(&mut warnings, w);
        }
        let exact = or_unresolved(
            ExactDensity::with_hints(
                &problem.target,
                &problem.proposal,
                config.m,
                &control,
                &result.hints,
            ),
            &mut warnings,
        )?
        .map(|e| e.bin_averages(a, b, config.bins));
        let target = or_unresolved(
            NormalizedTarget::with_hints(&problem.target, problem.domain, &result.hints),
            &mut warnings,
        )?
        .map(|t| t.bin_averages(a, b, config.bins));
        Ok((result, exact, target, warnings))
    })??;
    let mut warnings = warnings;
    let estimate = (args.kde && args.format == SampleFormat::Json).then(|| {
        kde(
            &result.fine,
            &result.moments,
            result.n_done,
            &KdeOptions {
                bandwidth: args.bandwidth,
                reflect: args.reflect,
                points: 512,
            },
        )
    });
    for w in estimate.iter().flat_map(|k| &k.warnings) {
        push_unique(&mut warnings, w.clone());
    }
    let report = Distribution {
        result: &result,
        exact: exact.as_deref(),
        target: target.as_deref(),
        warnings: &warnings,
    };
    print_warnings(&warnings);
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    match args.format {
        SampleFormat::Csv => out.write_all(report.csv().as_bytes())?,
        SampleFormat::Json => {
            let mut doc = report.json(&problem, &preset.name);
            if let Some(k) = estimate {
                let ys: Vec<_> = k.ys.iter().map(|y| json_num(Some(*y))).collect();
                doc["kde"] = json!({"bandwidth": k.bandwidth, "x": k.xs, "y": ys});
            }
            serde_json::to_writer_pretty(&mut out, &doc)?;
            writeln!(out)?;
        }
    }
    out.flush().context("writing the output")?;
    Ok(())
}
