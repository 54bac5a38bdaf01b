//! The writers of estimates of ∫f (`ris-lab integrate`, the app's Integrate view).

use std::fmt::Write as _;

use serde_json::{Value, json};

use super::cells::{cell, fixed, json_num, or_dash};
use crate::core::Problem;
use crate::core::estimators::Estimate;
use crate::core::num::Num;
use crate::core::warning::messages;

/// Header of [`estimates_csv`].
pub const ESTIMATES_HEADER: &str =
    "method,estimate,std_error,n,m,seconds,null_samples,exact,warnings";

/// Estimates of ∫f, one row each (an estimator at one N), against the exact value if known.
pub fn estimates_csv<'a>(
    rows: impl IntoIterator<Item = &'a Estimate>,
    exact: Option<f64>,
) -> String {
    let mut out = format!("{ESTIMATES_HEADER}\n");
    for r in rows {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},\"{}\"",
            r.estimator.name(),
            cell(Some(r.estimate)),
            cell(Some(r.std_error)),
            r.n,
            r.m,
            Num(r.seconds),
            r.null_samples,
            cell(exact),
            messages(&r.warnings).join("; ").replace('"', "'")
        );
    }
    out
}

/// One estimate as JSON.
pub fn estimate_json(r: &Estimate, exact: Option<f64>) -> Value {
    json!({
        "method": r.estimator.name(),
        "estimate": json_num(Some(r.estimate)),
        "std_error": json_num(Some(r.std_error)),
        "variance": json_num(Some(r.variance)),
        "n": r.n,
        "m": r.m,
        "seconds": r.seconds,
        "null_samples": r.null_samples,
        "exact": exact.map(|x| json_num(Some(x))),
        "error": exact.map(|x| json_num(Some(r.estimate - x))),
        "warnings": messages(&r.warnings),
    })
}

/// The table of `ris-lab integrate` (the estimates' warnings are printed apart).
pub fn estimates_table(problem: &Problem, rows: &[Estimate]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "∫ f = {} on [{}, {}], proposal {}, g = {}{}",
        problem.integrand.text(),
        Num(problem.domain.a()),
        Num(problem.domain.b()),
        problem.proposal.spec(),
        problem.target.text(),
        problem
            .exact
            .map(|x| format!(", exact {}", fixed(x, 10)))
            .unwrap_or_default()
    );
    let _ = writeln!(
        out,
        "{:<14} {:>14} {:>12} {:>9} {:>10} {:>6} {:>10} {:>8}",
        "method", "estimate", "std error", "|err|/se", "N", "M", "seconds", "nulls"
    );
    for r in rows {
        let z = problem
            .exact
            .map(|x| (r.estimate - x).abs() / r.std_error)
            .filter(|z| r.std_error > 0.0 && r.std_error.is_finite() && z.is_finite());
        let _ = writeln!(
            out,
            "{:<14} {:>14} {:>12} {:>9} {:>10} {:>6} {:>10.4} {:>8}",
            r.estimator.name(),
            or_dash(Some(r.estimate), |v| fixed(v, 8)),
            or_dash(Some(r.std_error), |v| format!("{v:.3e}")),
            or_dash(z, |v| fixed(v, 2)),
            r.n,
            r.m,
            r.seconds,
            r.null_samples
        );
    }
    out
}
