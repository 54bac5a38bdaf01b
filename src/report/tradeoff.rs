//! The writers of a trade-off sweep over M (`ris-lab tradeoff`, the app's Trade-off view).

use std::fmt::Write as _;

use serde_json::{Value, json};

use super::cells::{cell, fixed, or_dash};
use crate::core::num::Num;
use crate::core::tradeoff::{Tradeoff, TradeoffConfig};
use crate::core::warning::messages;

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
    let _ = writeln!(out, "# t_x,{}", cell(t.t_x));
    let _ = writeln!(out, "# t_y,{}", cell(t.t_y));
    let _ = writeln!(out, "# a,{}", cell(t.a));
    let _ = writeln!(out, "# b,{}", cell(t.b));
    // Without an optimum: `inf` when A = 0 (more candidates always pay), empty when the
    // models are missing (a warning says why).
    let predicted = match (t.predicted_optimal_m, t.a) {
        (Some(v), _) => cell(Some(v)),
        (None, Some(0.0)) => "inf".into(),
        _ => String::new(),
    };
    let _ = writeln!(out, "# predicted_optimal_m,{predicted}");
    let _ = writeln!(out, "# wall_seconds,{}", cell(Some(t.wall_seconds)));
    let _ = writeln!(out, "# distance_seconds,{}", cell(Some(t.distance_seconds)));
    let _ = writeln!(
        out,
        "# measured_optimal_m,{}",
        t.measured_optimal_m
            .map_or(String::new(), |m| m.to_string())
    );
    for w in &t.warnings {
        let _ = writeln!(out, "# warning,\"{}\"", w.to_string().replace('"', "'"));
    }
    out
}

/// The table of `ris-lab tradeoff`: the measured points (baselines first), the fitted
/// models and the answers to the budget and accuracy questions of `cfg`. Absent numbers are
/// `-`; the warnings (printed apart) say why.
pub fn tradeoff_table(t: &Tradeoff, cfg: &TradeoffConfig) -> String {
    let mut out = String::new();
    let e = |v: Option<f64>, d: usize| or_dash(v, |v| format!("{v:.d$e}"));
    let _ = writeln!(
        out,
        "{:<14} {:>6} {:>10} {:>14} {:>13} {:>13} {:>12} {:>10}",
        "method", "M", "N", "estimate", "var/sample", "s/sample", "efficiency", "TV(p_M,g)"
    );
    for p in t.baselines.iter().chain(&t.sweep) {
        let _ = writeln!(
            out,
            "{:<14} {:>6} {:>10} {:>14} {:>13} {:>13} {:>12} {:>10}",
            p.estimator.name(),
            p.m,
            p.n,
            or_dash(Some(p.estimate), |v| fixed(v, 8)),
            e(Some(p.variance_per_sample), 4),
            e(Some(p.seconds_per_sample), 4),
            e(p.efficiency, 4),
            or_dash(p.tv_to_target, |v| format!("{v:.4}"))
        );
    }
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "cost model     T = N·(M·T_x + T_y): t_x = {} s, t_y = {} s",
        e(t.t_x, 3),
        e(t.t_y, 3)
    );
    let _ = writeln!(
        out,
        "variance model V = (A + B/M)/N:     A = {}, B = {}",
        e(t.a, 4),
        e(t.b, 4)
    );
    let predicted = match (t.predicted_optimal_m, t.a) {
        (Some(v), _) => format!("{v:.1}"),
        (None, Some(0.0)) => "∞ (A = 0)".into(),
        _ => "-".into(),
    };
    let _ = writeln!(
        out,
        "predicted_optimal_m = {predicted}   measured_optimal_m = {}",
        t.measured_optimal_m.map_or("-".into(), |m| m.to_string())
    );
    let points = t.baselines.len() + t.sweep.len();
    let _ = writeln!(
        out,
        "wall time {} s: {} points × {} s of sampling, {} s for the exact densities behind \
         TV(p_M,g), the rest probing and fitting",
        fixed(t.wall_seconds, 2),
        points,
        Num(cfg.seconds_per_point),
        fixed(t.distance_seconds, 2)
    );
    for a in &t.answers {
        if let (Some(se), Some(n), Some(b)) = (a.std_error_at_budget, a.n_at_budget, cfg.budget) {
            let _ = writeln!(
                out,
                "budget {:>8} s: {:<14} M = {:<5} N = {:<12} std error ≈ {}",
                Num(b).to_string(),
                a.estimator.name(),
                a.m,
                n,
                e(Some(se), 3)
            );
        }
        if let (Some(s), Some(n), Some(te)) =
            (a.seconds_for_target, a.n_for_target, cfg.target_error)
        {
            let _ = writeln!(
                out,
                "error {:>9}: {:<14} M = {:<5} N = {:<12} time ≈ {} s",
                e(Some(te), 3),
                a.estimator.name(),
                a.m,
                n,
                or_dash(Some(s), |v| fixed(v, 3))
            );
        }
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
