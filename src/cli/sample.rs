//! `ris-lab sample`: SIR outputs binned, with the exact finite-M density and the target.

use std::io::Write;

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use ris_lab::core::density::{ExactDensity, NormalizedTarget, kde::KdeOptions, total_variation};
use ris_lab::core::parallel::Control;
use ris_lab::core::sample::{SampleConfig, sample};
use ris_lab::core::sir::Method;
use serde_json::json;

use super::{DEFAULT_SEED, ProblemArgs, finite_or_null, parse_count, with_threads};

/// Output format of `sample`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SampleFormat {
    Csv,
    Json,
}

/// Resampling form.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    Batch,
    Streaming,
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Method {
        match m {
            MethodArg::Batch => Method::Batch,
            MethodArg::Streaming => Method::Streaming,
        }
    }
}

/// Draw N SIR outputs and print their histogram beside the exact density and the target.
#[derive(Debug, Args)]
pub struct SampleArgs {
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// Candidates per output (default: the preset's M).
    #[arg(short = 'm', long = "m", value_parser = parse_count)]
    pub m: Option<u64>,
    /// Outputs (1e6, 10^6 and 1_000_000 are accepted).
    #[arg(short = 'n', long = "n", value_parser = parse_count, default_value = "1000000")]
    pub n: u64,
    /// Histogram bins.
    #[arg(long, value_parser = parse_count, default_value = "64")]
    pub bins: u64,
    /// Random seed; the output is the same for the same seed whatever the thread count.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// Batch (buffered weights) or streaming (weighted reservoir) resampling.
    #[arg(long, value_enum, default_value = "batch")]
    pub method: MethodArg,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output format.
    #[arg(long, value_enum, default_value = "csv")]
    pub format: SampleFormat,
    /// JSON only: add a kernel density estimate (Silverman bandwidth unless --bandwidth).
    #[arg(long)]
    pub kde: bool,
    /// Kernel bandwidth for --kde.
    #[arg(long)]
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
        method: args.method.into(),
        bins: usize::try_from(args.bins).unwrap_or(usize::MAX),
    };
    config.validate()?;
    let (result, exact, target) = with_threads(args.threads, || -> Result<_> {
        let result = sample(&problem, &config, &Control::new(), |_| {})?;
        let (a, b) = (problem.domain.a(), problem.domain.b());
        let exact = ExactDensity::new(&problem.target, &problem.proposal, config.m)?.bin_averages(
            a,
            b,
            config.bins,
        );
        let target =
            NormalizedTarget::new(&problem.target, problem.domain)?.bin_averages(a, b, config.bins);
        Ok((result, exact, target))
    })??;
    let density = result.density();
    let hist = &result.hist;
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    match args.format {
        SampleFormat::Csv => {
            writeln!(out, "lo,hi,count,density,exact,target")?;
            for k in 0..hist.bins() {
                writeln!(
                    out,
                    "{},{},{},{},{},{}",
                    hist.edge(k),
                    hist.edge(k + 1),
                    hist.counts()[k],
                    density[k],
                    exact[k],
                    target[k]
                )?;
            }
        }
        SampleFormat::Json => {
            let nums = |v: &[f64]| v.iter().map(|x| finite_or_null(*x)).collect::<Vec<_>>();
            let mut doc = json!({
                "preset": preset.name,
                "target_expression": problem.target.text(),
                "proposal": problem.proposal.spec(),
                "domain": [problem.domain.a(), problem.domain.b()],
                "m": config.m,
                "n": config.n,
                "seed": config.seed,
                "method": format!("{:?}", config.method).to_lowercase(),
                "null_samples": result.null_samples,
                "seconds": result.seconds,
                "candidates_per_second": result.candidates() as f64 / result.seconds.max(1e-12),
                "tv_histogram_exact": total_variation(&density, &exact, hist.width()),
                "tv_exact_target": total_variation(&exact, &target, hist.width()),
                "lo": (0..hist.bins()).map(|k| hist.edge(k)).collect::<Vec<_>>(),
                "hi": (0..hist.bins()).map(|k| hist.edge(k + 1)).collect::<Vec<_>>(),
                "count": hist.counts(),
                "density": nums(&density),
                "exact": nums(&exact),
                "target": nums(&target),
            });
            if args.kde {
                let k = ris_lab::core::density::kde::kde(
                    &result.fine,
                    &result.moments,
                    result.n_done,
                    &KdeOptions {
                        bandwidth: args.bandwidth,
                        reflect: args.reflect,
                        points: 512,
                    },
                );
                doc["kde"] = json!({"bandwidth": k.bandwidth, "x": k.xs, "y": nums(&k.ys)});
            }
            serde_json::to_writer_pretty(&mut out, &doc)?;
            writeln!(out)?;
        }
    }
    out.flush().context("writing the output")?;
    Ok(())
}
