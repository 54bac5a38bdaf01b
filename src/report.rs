//! One writer per result type, for the command line and the app alike: CSV and JSON of
//! sampled distributions, estimates and trade-off sweeps, and the tables the command line
//! prints. Numbers are written by [`Num`] (shortest exact text, exponent form for very small
//! or large values); a number that is absent or not finite is an empty CSV cell, a JSON
//! `null` or a `-` in a table, and the result's warnings say why.

use std::fmt::Write as _;

use serde_json::{Value, json};

use crate::core::Problem;
use crate::core::estimators::Estimate;
use crate::core::explainer::Explainer;
use crate::core::num::Num;
use crate::core::sample::SampleResult;
use crate::core::sir::Method;
use crate::core::tradeoff::Tradeoff;
use crate::core::warning::{Warning, messages};

/// A CSV cell: the number, or empty when it is absent or not finite.
pub fn cell(v: Option<f64>) -> String {
    match v {
        Some(v) if v.is_finite() => Num(v).to_string(),
        _ => String::new(),
    }
}

/// A JSON number, or `null` when absent or not finite (JSON has no NaN or ∞).
pub fn json_num(v: Option<f64>) -> Value {
    match v {
        Some(v) if v.is_finite() => json!(v),
        _ => Value::Null,
    }
}

/// A table cell: `format(v)`, or `-` when absent or not finite.
pub fn or_dash(v: Option<f64>, format: impl Fn(f64) -> String) -> String {
    match v {
        Some(v) if v.is_finite() => format(v),
        _ => "-".into(),
    }
}

/// The name of a resampling method in outputs.
pub fn method_name(m: Method) -> &'static str {
    match m {
        Method::Batch => "batch",
        Method::Streaming => "streaming",
    }
}

/// A sampled distribution with what it is compared against.
#[derive(Debug, Clone, Copy)]
pub struct Distribution<'a> {
    pub result: &'a SampleResult,
    /// Bin averages of the exact finite-M density (None when unresolved).
    pub exact: Option<&'a [f64]>,
    /// Bin averages of g/∫g (None when unresolved).
    pub target: Option<&'a [f64]>,
    pub warnings: &'a [Warning],
}

impl Distribution<'_> {
    /// `lo,hi,count,density,exact,target`, one row per bin.
    pub fn csv(&self) -> String {
        let h = &self.result.hist;
        let density = self.result.density();
        let mut out = String::from("lo,hi,count,density,exact,target\n");
        for (k, d) in density.iter().enumerate() {
            let _ = writeln!(
                out,
                "{},{},{},{},{},{}",
                Num(h.edge(k)),
                Num(h.edge(k + 1)),
                h.counts()[k],
                cell(Some(*d)),
                cell(self.exact.and_then(|e| e.get(k).copied())),
                cell(self.target.and_then(|t| t.get(k).copied())),
            );
        }
        out
    }

    /// The same arrays as [`Distribution::csv`] with the run's parameters, distances and
    /// warnings; `problem` and `preset` say what was sampled.
    pub fn json(&self, problem: &Problem, preset: &str) -> Value {
        let r = self.result;
        let h = &r.hist;
        let density = r.density();
        let nums = |v: &[f64]| v.iter().map(|x| json_num(Some(*x))).collect::<Vec<_>>();
        let tv = |a: Option<&[f64]>, b: Option<&[f64]>| {
            json_num(
                a.zip(b)
                    .map(|(a, b)| crate::core::density::total_variation(a, b, h.width())),
            )
        };
        json!({
            "preset": preset,
            "target_expression": problem.target.text(),
            "proposal": problem.proposal.spec(),
            "domain": [problem.domain.a(), problem.domain.b()],
            "m": r.config.m,
            "n": r.n_done,
            "seed": r.config.seed,
            "method": method_name(r.config.method),
            "null_samples": r.null_samples,
            "seconds": r.seconds,
            "candidates_per_second": r.candidates() as f64 / r.seconds.max(1e-12),
            "tv_histogram_exact": tv(Some(&density), self.exact),
            "tv_exact_target": tv(self.exact, self.target),
            "lo": (0..h.bins()).map(|k| h.edge(k)).collect::<Vec<_>>(),
            "hi": (0..h.bins()).map(|k| h.edge(k + 1)).collect::<Vec<_>>(),
            "count": h.counts(),
            "density": nums(&density),
            "exact": self.exact.map(nums),
            "target": self.target.map(nums),
            "warnings": messages(self.warnings),
        })
    }
}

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

/// The table of `ris-lab integrate`.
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
            .map(|x| format!(", exact {x:.10}"))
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
            .filter(|z| r.std_error > 0.0 && z.is_finite());
        let _ = writeln!(
            out,
            "{:<14} {:>14} {:>12} {:>9} {:>10} {:>6} {:>10.4} {:>8}",
            r.estimator.name(),
            or_dash(Some(r.estimate), |v| format!("{v:.8}")),
            or_dash(Some(r.std_error), |v| format!("{v:.3e}")),
            or_dash(z, |v| format!("{v:.2}")),
            r.n,
            r.m,
            r.seconds,
            r.null_samples
        );
        for w in &r.warnings {
            let _ = writeln!(out, "{:<14} warning: {w}", "");
        }
    }
    out
}

/// Header of [`tradeoff_csv`].
pub const TRADEOFF_HEADER: &str = "method,m,n,estimate,std_error,variance_per_sample,\
                                   seconds_per_sample,efficiency,tv_to_target,kl_to_target";

/// The measured points of a trade-off sweep (baselines first), then the fitted models as
/// `# name,value` lines.
pub fn tradeoff_csv(t: &Tradeoff) -> String {
    let mut out = format!("{TRADEOFF_HEADER}\n");
    for p in t.baselines.iter().chain(&t.sweep) {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{}",
            p.estimator.name(),
            p.m,
            p.n,
            cell(Some(p.estimate)),
            cell(Some(p.std_error)),
            cell(Some(p.variance_per_sample)),
            cell(Some(p.seconds_per_sample)),
            cell(p.efficiency),
            cell(p.tv_to_target),
            cell(p.kl_to_target)
        );
    }
    let _ = writeln!(out, "# t_x,{}", Num(t.t_x));
    let _ = writeln!(out, "# t_y,{}", Num(t.t_y));
    let _ = writeln!(out, "# a,{}", Num(t.a));
    let _ = writeln!(out, "# b,{}", Num(t.b));
    let _ = writeln!(
        out,
        "# predicted_optimal_m,{}",
        t.predicted_optimal_m
            .map(|v| Num(v).to_string())
            .unwrap_or_else(|| "inf".into())
    );
    let _ = writeln!(out, "# measured_optimal_m,{}", t.measured_optimal_m);
    for w in &t.warnings {
        let _ = writeln!(out, "# warning,\"{}\"", w.to_string().replace('"', "'"));
    }
    out
}

/// A trade-off sweep as JSON: the result's own fields, warnings as their messages.
pub fn tradeoff_json(t: &Tradeoff) -> Value {
    let mut v = serde_json::to_value(t).unwrap_or(Value::Null);
    if let Some(obj) = v.as_object_mut() {
        obj.insert("warnings".into(), json!(messages(&t.warnings)));
    }
    v
}

/// The explainer's last draw (one row per candidate) and its running histogram (None before
/// the first draw).
pub fn explainer_csv(e: &Explainer) -> Option<String> {
    let d = e.last()?;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# draw {}, M = {}, seed {}, sum of weights {}, estimate {}",
        d.index + 1,
        e.m(),
        e.seed(),
        Num(d.weight_sum),
        Num(d.estimate)
    );
    let _ = writeln!(out, "candidate,x,p,g,w,probability,selected");
    for (j, (c, prob)) in d.candidates.iter().zip(d.probabilities()).enumerate() {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{}",
            j + 1,
            Num(c.x),
            Num(c.p),
            Num(c.g),
            Num(c.w),
            Num(prob),
            u8::from(d.selected == Some(j))
        );
    }
    let h = e.histogram();
    let _ = writeln!(out, "\nlo,hi,count,density");
    for (k, dens) in e.density().iter().enumerate() {
        let _ = writeln!(
            out,
            "{},{},{},{}",
            Num(h.edge(k)),
            Num(h.edge(k + 1)),
            h.counts()[k],
            Num(*dens)
        );
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn absent_numbers() {
        assert_eq!(cell(None), "");
        assert_eq!(cell(Some(f64::INFINITY)), "");
        assert_eq!(cell(Some(1e-300)), "1e-300");
        assert_eq!(json_num(Some(f64::NAN)), Value::Null);
        assert_eq!(or_dash(None, |v| v.to_string()), "-");
        assert_eq!(or_dash(Some(2.5), |v| format!("{v:.1}")), "2.5");
    }
}
