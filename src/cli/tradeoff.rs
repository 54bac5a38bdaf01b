//! `ris-lab tradeoff`: variance and cost against M, the fitted models and their optimum.

use std::io::Write;

use anyhow::Result;
use clap::Args;
use ris_lab::core::CoreError;
use ris_lab::core::estimators::Estimator;
use ris_lab::core::parallel::Control;
use ris_lab::core::tradeoff::{TradeoffConfig, tradeoff};

use super::integrate::{IntegralArgs, TableFormat};
use super::parse_count;

/// Measure the speed/accuracy trade of RIS over M.
#[derive(Debug, Args)]
pub struct TradeoffArgs {
    #[command(flatten)]
    pub common: IntegralArgs,
    /// The M values to sweep, comma separated.
    #[arg(long, value_delimiter = ',', value_parser = parse_count,
          default_value = "1,2,4,8,16,32,64,128,256")]
    pub m_values: Vec<u64>,
    /// Use streaming RIS in the sweep instead of batch RIS.
    #[arg(long)]
    pub streaming: bool,
    /// Seconds of sampling per measured point.
    #[arg(long, default_value_t = 0.25)]
    pub seconds_per_point: f64,
    /// A time budget in seconds: what standard error does each method reach?
    #[arg(long)]
    pub budget: Option<f64>,
    /// A standard-error goal: how long does each method take?
    #[arg(long)]
    pub target_error: Option<f64>,
}

pub fn run(args: &TradeoffArgs) -> Result<()> {
    let (_, problem) = args.common.resolve()?;
    for (name, v) in [("budget", args.budget), ("target error", args.target_error)] {
        if let Some(v) = v
            && !(v > 0.0 && v.is_finite())
        {
            return Err(
                CoreError::parameter(name, format!("must be a positive number, got {v}")).into(),
            );
        }
    }
    if !(args.seconds_per_point > 0.0 && args.seconds_per_point <= 600.0) {
        return Err(CoreError::parameter("seconds per point", "must be in (0, 600]").into());
    }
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
    let t = super::with_threads(args.common.threads, || {
        tradeoff(&ip, &cfg, &Control::new(), |_, _| {})
    })??;
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    match args.common.format {
        TableFormat::Json => {
            serde_json::to_writer_pretty(&mut out, &t)?;
            writeln!(out)?;
        }
        TableFormat::Csv => {
            writeln!(
                out,
                "method,m,n,estimate,std_error,variance_per_sample,seconds_per_sample,efficiency,tv_to_target,kl_to_target"
            )?;
            for p in t.baselines.iter().chain(&t.sweep) {
                writeln!(
                    out,
                    "{},{},{},{},{},{},{},{},{},{}",
                    p.estimator.name(),
                    p.m,
                    p.n,
                    p.estimate,
                    p.std_error,
                    p.variance_per_sample,
                    p.seconds_per_sample,
                    p.efficiency,
                    p.tv_to_target.map(|v| v.to_string()).unwrap_or_default(),
                    p.kl_to_target.map(|v| v.to_string()).unwrap_or_default()
                )?;
            }
            writeln!(out, "# t_x,{}", t.t_x)?;
            writeln!(out, "# t_y,{}", t.t_y)?;
            writeln!(out, "# a,{}", t.a)?;
            writeln!(out, "# b,{}", t.b)?;
            writeln!(
                out,
                "# predicted_optimal_m,{}",
                t.predicted_optimal_m
                    .map(|v| v.to_string())
                    .unwrap_or_else(|| "inf".into())
            )?;
            writeln!(out, "# measured_optimal_m,{}", t.measured_optimal_m)?;
        }
        TableFormat::Table => {
            writeln!(
                out,
                "{:<14} {:>6} {:>10} {:>14} {:>13} {:>13} {:>12} {:>10}",
                "method", "M", "N", "estimate", "var/sample", "s/sample", "efficiency", "TV(p_M,g)"
            )?;
            for p in t.baselines.iter().chain(&t.sweep) {
                writeln!(
                    out,
                    "{:<14} {:>6} {:>10} {:>14.8} {:>13.4e} {:>13.4e} {:>12.4e} {:>10}",
                    p.estimator.name(),
                    p.m,
                    p.n,
                    p.estimate,
                    p.variance_per_sample,
                    p.seconds_per_sample,
                    p.efficiency,
                    p.tv_to_target
                        .map(|v| format!("{v:.4}"))
                        .unwrap_or_else(|| "-".into())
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
