//! The writers of sweeps over M on a scene, at one occluder count or several (`ris-lab
//! scene --sweep-m`/`--sweep-occluders`, `ris-lab bench --scene`).

use std::fmt::Write as _;

use serde_json::{Value, json};

use super::cells::{cell, json_num};
use crate::core::scene::{MSweep, Scene, SweepConfig, SweepPoint};
use crate::core::warning::messages;

fn point_json(p: &SweepPoint, is_eff: f64) -> Value {
    json!({
        "method": p.method.name(),
        "m": p.m,
        "spp": p.spp,
        "mse": json_num(Some(p.mse)),
        "seconds": p.seconds,
        "shadow_tests": p.shadow_tests,
        "variance_per_sample": json_num(Some(p.variance_per_sample)),
        "seconds_per_sample": p.seconds_per_sample,
        "efficiency": json_num(Some(p.efficiency)),
        "mse_efficiency": json_num(Some(p.mse_efficiency)),
        "efficiency_vs_is": json_num(Some(p.efficiency / is_eff)),
    })
}

/// A sweep over M as JSON: the fitted cost model, IS and every M's point.
pub fn m_sweep_json(s: &MSweep) -> Value {
    json!({
        "scene": s.scene,
        "occluders": s.occluders,
        "t_x": s.fit.t_x,
        "t_y": s.fit.t_y,
        "t_y_over_t_x": json_num(Some(s.cost_ratio())),
        "a": s.fit.a,
        "b": s.fit.b,
        "predicted_m": json_num(s.fit.predicted_optimal_m),
        "best_m": s.best_m,
        "best_gain": json_num(Some(s.best_gain)),
        "prediction_within_2": s.prediction_within_2(),
        "is": point_json(&s.is, s.is.efficiency),
        "ris": s.ris.iter().map(|p| point_json(p, s.is.efficiency)).collect::<Vec<_>>(),
        "warnings": messages(&s.fit.warnings),
    })
}

fn predicted(s: &MSweep) -> String {
    s.fit
        .predicted_optimal_m
        .map(|m| format!("{m:.1}"))
        .unwrap_or_else(|| "∞".into())
}

/// The table of a sweep over M (also printed by `ris-lab bench --scene`).
pub fn m_sweep_table(s: &MSweep, seconds: f64, pixels: usize) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "scene {}: {} occluders, {pixels} pixels, equal time {seconds} s per configuration \
         (efficiency = 1 / (variance per sample · seconds per sample))",
        s.scene, s.occluders
    );
    let _ = writeln!(
        out,
        "{:<14} {:>4} {:>8} {:>11} {:>9} {:>13} {:>11} {:>11} {:>7}",
        "method", "M", "spp", "mse", "seconds", "shadow tests", "var/sample", "efficiency", "vs IS"
    );
    for p in std::iter::once(&s.is).chain(&s.ris) {
        let _ = writeln!(
            out,
            "{:<14} {:>4} {:>8} {:>11.4e} {:>9.3} {:>13} {:>11.4e} {:>11.4e} {:>6.2}×",
            p.method.name(),
            p.m,
            p.spp,
            p.mse,
            p.seconds,
            p.shadow_tests,
            p.variance_per_sample,
            p.efficiency,
            p.efficiency / s.is.efficiency
        );
    }
    let _ = writeln!(
        out,
        "best M = {} (efficiency {:.2}× IS); cost model: T_x = {:.1} ns, T_y = {:.1} ns \
         (T_y/T_x = {:.1}), variance ≈ {:.4e} + {:.4e}/M, predicted M* = {}",
        s.best_m,
        s.best_gain,
        s.fit.t_x * 1e9,
        s.fit.t_y * 1e9,
        s.cost_ratio(),
        s.fit.a,
        s.fit.b,
        predicted(s)
    );
    for w in &s.fit.warnings {
        let _ = writeln!(out, "warning: {w}");
    }
    out
}

/// Sweeps over M at several occluder counts as JSON.
pub fn occluder_sweep_json(scene: &Scene, cfg: &SweepConfig, rows: &[MSweep]) -> Value {
    json!({
        "scene": scene.name,
        "pixels": cfg.pixels,
        "seconds_per_point": cfg.seconds_per_point,
        "m_values": cfg.m_values,
        "rows": rows.iter().map(m_sweep_json).collect::<Vec<_>>(),
    })
}

/// The table of sweeps over M at several occluder counts: one row per count with the cost
/// model's prediction and the measured best M.
pub fn occluder_sweep_table(scene: &Scene, cfg: &SweepConfig, rows: &[MSweep]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "scene {}: occluders thinned evenly; {} at M = {:?} vs IS, {} s each, {} pixels",
        scene.name, cfg.method, cfg.m_values, cfg.seconds_per_point, cfg.pixels
    );
    let _ = writeln!(
        out,
        "{:>9} {:>10} {:>10} {:>10} {:>11} {:>11} {:>11} {:>8}",
        "occluders",
        "T_x (ns)",
        "T_y (ns)",
        "T_y/T_x",
        "predicted M*",
        "best M",
        "gain vs IS",
        "within 2×"
    );
    for r in rows {
        let _ = writeln!(
            out,
            "{:>9} {:>10.1} {:>10.1} {:>10.1} {:>11} {:>11} {:>10.2}× {:>8}",
            r.occluders,
            r.fit.t_x * 1e9,
            r.fit.t_y * 1e9,
            r.cost_ratio(),
            predicted(r),
            r.best_m,
            r.best_gain,
            match r.prediction_within_2() {
                Some(true) => "yes",
                Some(false) => "no",
                None => "-",
            }
        );
    }
    out
}

/// Header of [`sweeps_csv`].
pub const SWEEP_HEADER: &str = "occluders,method,m,spp,mse,seconds,shadow_tests,\
                                variance_per_sample,seconds_per_sample,efficiency,efficiency_vs_is";

/// Every measured point of sweeps over M (IS first in each), one row each.
pub fn sweeps_csv(rows: &[MSweep]) -> String {
    let mut out = format!("{SWEEP_HEADER}\n");
    for s in rows {
        for p in std::iter::once(&s.is).chain(&s.ris) {
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{},{},{},{},{}",
                s.occluders,
                p.method.name(),
                p.m,
                p.spp,
                cell(Some(p.mse)),
                cell(Some(p.seconds)),
                p.shadow_tests,
                cell(Some(p.variance_per_sample)),
                cell(Some(p.seconds_per_sample)),
                cell(Some(p.efficiency)),
                cell(Some(p.efficiency / s.is.efficiency))
            );
        }
    }
    out
}
