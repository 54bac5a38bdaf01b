//! `ris-lab tradeoff`: variance and cost against M, the fitted models and their optimum.

use std::io::Write;

use anyhow::Result;
use clap::Args;
use ris_lab::core::estimators::Estimator;
use ris_lab::core::limits;
use ris_lab::core::tradeoff::{TradeoffConfig, tradeoff};
use ris_lab::report::{tradeoff_csv, tradeoff_json, tradeoff_table};

use super::integrate::{IntegralArgs, TableFormat};
use super::{parse, print_warnings, progress};

/// Measure the speed/accuracy trade of RIS over M.
#[derive(Debug, Args)]
pub struct TradeoffArgs {
    #[command(flatten)]
    pub common: IntegralArgs,
    /// The M values to sweep, comma separated.
    #[arg(long, value_delimiter = ',', value_parser = parse::m_value,
          allow_negative_numbers = true, default_value = "1,2,4,8,16,32,64,128,256")]
    pub m_values: Vec<u64>,
    /// Use streaming RIS in the sweep instead of batch RIS.
    #[arg(long)]
    pub streaming: bool,
    /// Seconds of sampling per measured point (the two baselines and each M). The sweep
    /// takes longer than points × seconds: each M also computes the exact output density
    /// for TV(p_M,g) (often longer than a short sampling time), and the support is probed
    /// before each point. The wall time is reported.
    #[arg(long, value_parser = parse::seconds, allow_negative_numbers = true,
          default_value = "0.25")]
    pub seconds_per_point: f64,
    /// A time budget in seconds: what standard error does each method reach? (Predicted
    /// from the sweep, not run.)
    #[arg(long, value_name = "SECONDS", value_parser = parse::budget,
          allow_negative_numbers = true)]
    pub budget: Option<f64>,
    /// A standard-error goal: how long does each method take?
    #[arg(long, value_parser = parse::target_error, allow_negative_numbers = true)]
    pub target_error: Option<f64>,
}

pub fn run(args: &TradeoffArgs) -> Result<()> {
    let (_, problem) = args.common.resolve()?;
    limits::M_VALUES.check(args.m_values.len() as u64)?;
    let cfg = TradeoffConfig {
        m_values: args.m_values.clone(),
        estimator: if args.streaming {
            Estimator::StreamingRis
        } else {
            Estimator::Ris
        },
        seed: args.common.seed,
        seconds_per_point: args.seconds_per_point,
        budget: args.budget,
        target_error: args.target_error,
        ..TradeoffConfig::default()
    };
    let ip = problem.integral_problem();
    let control = super::control();
    let t = super::with_threads(args.common.threads, || {
        let points = cfg.m_values.len() as u64 + 2;
        let bar = progress::Bar::new(points, "points", "trade-off sweep".into());
        tradeoff(&ip, &cfg, &control, |done, _| bar.set(done as u64))
    })??;
    print_warnings(&t.warnings);
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    match args.common.format {
        TableFormat::Json => {
            serde_json::to_writer_pretty(&mut out, &tradeoff_json(&t))?;
            writeln!(out)?;
        }
        TableFormat::Csv => out.write_all(tradeoff_csv(&t).as_bytes())?,
        TableFormat::Table => out.write_all(tradeoff_table(&t, &cfg).as_bytes())?,
    }
    out.flush()?;
    Ok(())
}
