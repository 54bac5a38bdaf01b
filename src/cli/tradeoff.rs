//! `ris-lab tradeoff`: variance and cost against M, the fitted models and their optimum.

use std::io::Write;

use anyhow::Result;
use clap::Args;
use ris_lab::core::estimators::Estimator;
use ris_lab::core::limits;
use ris_lab::core::tradeoff::{TradeoffConfig, tradeoff};
use ris_lab::report::{or_dash, tradeoff_csv, tradeoff_json};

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
    /// Seconds of sampling per measured point (each point takes this long).
    #[arg(long, value_parser = parse::seconds, allow_negative_numbers = true,
          default_value = "0.25")]
    pub seconds_per_point: f64,
    /// A time budget in seconds: what standard error does each method reach?
    #[arg(long, value_parser = parse::target_error, allow_negative_numbers = true)]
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
    if args.common.format != TableFormat::Table {
        print_warnings(&t.warnings);
    }
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    match args.common.format {
        TableFormat::Json => {
            serde_json::to_writer_pretty(&mut out, &tradeoff_json(&t))?;
            writeln!(out)?;
        }
        TableFormat::Csv => out.write_all(tradeoff_csv(&t).as_bytes())?,
        TableFormat::Table => {
            writeln!(
                out,
                "{:<14} {:>6} {:>10} {:>14} {:>13} {:>13} {:>12} {:>10}",
                "method", "M", "N", "estimate", "var/sample", "s/sample", "efficiency", "TV(p_M,g)"
            )?;
            for p in t.baselines.iter().chain(&t.sweep) {
                writeln!(
                    out,
                    "{:<14} {:>6} {:>10} {:>14} {:>13} {:>13.4e} {:>12} {:>10}",
                    p.estimator.name(),
                    p.m,
                    p.n,
                    or_dash(Some(p.estimate), |v| format!("{v:.8}")),
                    or_dash(Some(p.variance_per_sample), |v| format!("{v:.4e}")),
                    p.seconds_per_sample,
                    or_dash(p.efficiency, |v| format!("{v:.4e}")),
                    or_dash(p.tv_to_target, |v| format!("{v:.4}"))
                )?;
            }
            writeln!(out)?;
            writeln!(
                out,
                "cost model     T = N·(M·T_x + T_y): t_x = {:.3e} s, t_y = {:.3e} s",
                t.t_x, t.t_y
            )?;
            writeln!(
                out,
                "variance model V = (A + B/M)/N:     A = {:.4e}, B = {:.4e}",
                t.a, t.b
            )?;
            writeln!(
                out,
                "predicted_optimal_m = {}   measured_optimal_m = {}",
                t.predicted_optimal_m
                    .map(|v| format!("{v:.1}"))
                    .unwrap_or_else(|| "∞ (A = 0)".into()),
                t.measured_optimal_m
            )?;
            for a in &t.answers {
                if let (Some(se), Some(n)) = (a.std_error_at_budget, a.n_at_budget) {
                    writeln!(
                        out,
                        "budget {:>8} s: {:<14} M = {:<5} N = {:<12} std error ≈ {:.3e}",
                        args.budget.unwrap_or_default(),
                        a.estimator.name(),
                        a.m,
                        n,
                        se
                    )?;
                }
                if let (Some(s), Some(n)) = (a.seconds_for_target, a.n_for_target) {
                    writeln!(
                        out,
                        "error {:>9.3e}: {:<14} M = {:<5} N = {:<12} time ≈ {:.3} s",
                        args.target_error.unwrap_or_default(),
                        a.estimator.name(),
                        a.m,
                        n,
                        s
                    )?;
                }
            }
            for w in &t.warnings {
                writeln!(out, "warning: {w}")?;
            }
        }
    }
    out.flush()?;
    Ok(())
}
