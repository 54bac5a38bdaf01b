//! Animated renderings of a moving scene: per method the frame error, time and efficiency
//! and their ratio to IS, the bias over runs; per frame and method the frame's MSE and bias.

use std::fmt::Write;

use serde_json::{Value, json};

use super::cells::{cell, json_num, or_dash};
use crate::core::scene::animate::Animated;
use crate::core::scene::{PerFrame, SceneMethod};

/// An animation, for the writers.
#[derive(Debug, Clone, Copy)]
pub struct Animation<'a> {
    pub animated: &'a Animated,
}

impl Animation<'_> {
    /// IS's frame efficiency, the base of the `vs IS` ratios.
    fn is_efficiency(&self) -> Option<f64> {
        self.animated
            .methods
            .iter()
            .find(|m| m.method == SceneMethod::Is)
            .and_then(|m| m.frame_efficiency)
    }

    fn per_frame(&self) -> String {
        match self.animated.config.per {
            PerFrame::Samples(spp) => format!("{spp} samples per pixel and frame"),
            PerFrame::Seconds(s) => format!("equal time, {} ms per frame", s * 1e3),
        }
    }

    /// The table of `ris-lab scene --frames`.
    pub fn table(&self) -> String {
        let a = self.animated;
        let c = &a.config;
        let mut out = String::new();
        let _ = writeln!(
            out,
            "scene {}: {} frames of {} pixels, {}; scores over frames {}…{} (after a warm-up \
             of {}), seed {}",
            a.scene,
            c.frames,
            c.pixels,
            self.per_frame(),
            c.warmup,
            c.frames - 1,
            c.warmup,
            c.seed
        );
        if c.runs > 1 {
            let _ = writeln!(
                out,
                "{} independent runs per method: bias is the mean signed error over runs, pixels \
                 and frames ± its standard error over the runs",
                c.runs
            );
        }
        for m in &a.methods {
            if m.method.guided(&m.settings.reuse) || m.method == SceneMethod::Restir {
                let _ = writeln!(out, "{}: {}", m.method, m.settings.label(m.method));
            }
        }
        let _ = writeln!(
            out,
            "{:<14} {:>4} {:>8} {:>11} {:>11} {:>10} {:>11} {:>11} {:>12} {:>8}",
            "method",
            "M",
            "spp/frm",
            "frame mse",
            "bias",
            "± se",
            "frame secs",
            "rays/frame",
            "frame eff.",
            "vs IS"
        );
        let base = self.is_efficiency();
        for m in &a.methods {
            let scored = &m.frames[c.warmup as usize..];
            let spp = scored.iter().map(|f| f.spp).sum::<f64>() / scored.len().max(1) as f64;
            let _ = writeln!(
                out,
                "{:<14} {:>4} {:>8.1} {:>11} {:>11} {:>10} {:>11.3e} {:>11.0} {:>12} {:>8}",
                m.method.name(),
                m.m,
                spp,
                or_dash(Some(m.frame_mse), |v| format!("{v:.4e}")),
                or_dash(Some(m.bias), |v| format!("{v:+.3e}")),
                or_dash(m.bias_se, |v| format!("{v:.2e}")),
                m.frame_seconds,
                m.shadow_tests,
                or_dash(m.frame_efficiency, |v| format!("{v:.4e}")),
                or_dash(m.frame_efficiency_vs(base), |v| format!("{v:.2}×"))
            );
        }
        out
    }

    /// Each method's totals and settings as JSON, `{"runs": [...]}` as for still scenes.
    pub fn json(&self) -> Value {
        let a = self.animated;
        let c = &a.config;
        let base = self.is_efficiency();
        let runs: Vec<Value> = a
            .methods
            .iter()
            .map(|m| {
                json!({
                    "method": m.method.name(),
                    "m": m.m,
                    "settings": m.settings.label(m.method),
                    "runs": m.runs,
                    "frame_mse": json_num(Some(m.frame_mse)),
                    "frame_seconds": m.frame_seconds,
                    "frame_efficiency": json_num(m.frame_efficiency),
                    "frame_efficiency_vs_is": json_num(m.frame_efficiency_vs(base)),
                    "bias": json_num(Some(m.bias)),
                    "bias_se": json_num(m.bias_se),
                    "shadow_tests_per_frame": m.shadow_tests,
                })
            })
            .collect();
        let (spp, budget) = match c.per {
            PerFrame::Samples(spp) => (Some(spp), None),
            PerFrame::Seconds(s) => (None, Some(s * 1e3)),
        };
        json!({
            "scene": a.scene,
            "frames": c.frames,
            "warmup": c.warmup,
            "pixels": c.pixels,
            "seed": c.seed,
            "spp_per_frame": spp,
            "frame_budget_ms": budget,
            "runs": runs,
        })
    }

    /// One row per frame and method: frame, method, M, mse, bias, seconds, spp.
    pub fn csv(&self) -> String {
        let mut out = String::from("frame,method,m,mse,bias,seconds,spp\n");
        let a = self.animated;
        for f in 0..a.config.frames as usize {
            for m in &a.methods {
                let s = &m.frames[f];
                let _ = writeln!(
                    out,
                    "{},{},{},{},{},{},{}",
                    s.frame,
                    m.method.name(),
                    m.m,
                    cell(Some(s.mse)),
                    cell(Some(s.bias)),
                    cell(Some(s.seconds)),
                    cell(Some(s.spp))
                );
            }
        }
        out
    }
}
