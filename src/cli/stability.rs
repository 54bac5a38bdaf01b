//! `ris-lab stability`: the battery of extreme cases, one row per case, PASS or FAIL.

use std::io::Write;

use anyhow::{Result, bail};
use clap::Args;
use ris_lab::core::CoreError;
use ris_lab::core::stability::{Case, names, run_one};

use super::integrate::TableFormat;

/// Run the extreme cases and report each.
#[derive(Debug, Args)]
pub struct StabilityArgs {
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    pub format: TableFormat,
    /// Run only these cases (comma separated; default: all).
    #[arg(long = "case", value_name = "NAME", value_delimiter = ',')]
    pub cases: Vec<String>,
}

fn result(c: &Case) -> &'static str {
    if c.pass { "PASS" } else { "FAIL" }
}

/// A CSV field, quoted.
fn csv(s: &str) -> String {
    format!("\"{}\"", s.replace('"', "\"\""))
}

pub fn run(args: &StabilityArgs) -> Result<()> {
    // Ctrl+C stops the battery between cases and inside a case's sampling; a case cut
    // short by it is not reported as a failure, the run ends as cancelled.
    let control = super::control();
    let chosen: Vec<String> = if args.cases.is_empty() {
        names().into_iter().map(String::from).collect()
    } else {
        args.cases.clone()
    };
    let mut cases: Vec<Case> = Vec::with_capacity(chosen.len());
    for name in &chosen {
        if control.is_cancelled() {
            bail!(CoreError::Cancelled);
        }
        let case = run_one(name, &control)?;
        if control.is_cancelled() {
            bail!(CoreError::Cancelled);
        }
        cases.push(case);
    }
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    match args.format {
        TableFormat::Json => {
            serde_json::to_writer_pretty(&mut out, &cases)?;
            writeln!(out)?;
        }
        TableFormat::Csv => {
            writeln!(out, "case,expected,observed,result")?;
            for c in &cases {
                writeln!(
                    out,
                    "{},{},{},{}",
                    c.name,
                    csv(&c.expected),
                    csv(&c.observed),
                    result(c)
                )?;
            }
        }
        TableFormat::Table => {
            let width = cases.iter().map(|c| c.name.len()).max().unwrap_or(4).max(4);
            writeln!(out, "{:<width$} | expected | observed | result", "case")?;
            for c in &cases {
                writeln!(
                    out,
                    "{:<width$} | {} | {} | {}",
                    c.name,
                    c.expected,
                    c.observed,
                    result(c)
                )?;
            }
            let passed = cases.iter().filter(|c| c.pass).count();
            writeln!(out, "{passed} of {} cases passed", cases.len())?;
        }
    }
    out.flush()?;
    let failed = cases.iter().filter(|c| !c.pass).count();
    if failed > 0 {
        // Not a CoreError: failures exit with code 1, bad input with 2.
        bail!("{failed} of {} cases failed", cases.len());
    }
    Ok(())
}
