//! The writers of scene renderings (`ris-lab scene`, the app's Scene view).

use std::fmt::Write as _;

use serde_json::{Value, json};

use super::cells::{cell, json_num, or_dash};
use crate::core::num::Num;
use crate::core::scene::{Goal, MethodSettings, Scene, SceneMethod, Scored};
use crate::core::warning::{Warning, messages};

/// Renderings of a scene's receiver, each scored against the exact reference.
#[derive(Debug, Clone, Copy)]
pub struct SceneRenders<'a> {
    /// What the methods read (M, the guide, ReSTIR's reuse): the report names the guide's
    /// and the reuse's settings when a method among the runs uses them.
    pub settings: MethodSettings,
    pub scene: &'a Scene,
    /// The exact radiance of each pixel.
    pub reference: &'a [f64],
    pub runs: &'a [&'a Scored],
    pub seed: u64,
    pub goal: Goal,
    pub warnings: &'a [Warning],
}

impl SceneRenders<'_> {
    /// IS's efficiency, the base of the `vs IS` ratios (None without an IS run).
    fn is_efficiency(&self) -> Option<Option<f64>> {
        self.runs
            .iter()
            .find(|r| r.image.method == SceneMethod::Is)
            .map(|r| r.efficiency)
    }

    /// The reuse settings, when a ReSTIR run is among the runs.
    fn reuse(&self) -> Option<crate::core::scene::Reuse> {
        self.has(SceneMethod::Restir).then_some(self.settings.reuse)
    }

    /// The guide's settings, when a run among them is guided.
    fn guide(&self) -> Option<crate::core::scene::GuideSettings> {
        let reuse = self.settings.reuse;
        self.runs
            .iter()
            .any(|r| r.image.method.guided(&reuse))
            .then_some(self.settings.guide)
    }

    fn has(&self, method: SceneMethod) -> bool {
        self.runs.iter().any(|r| r.image.method == method)
    }

    /// The receiver's radiance per pixel (`x`, the reference, each method's mean and its
    /// standard error), then each method's totals as `# name,key=value,...` lines.
    pub fn csv(&self) -> String {
        let mut out = String::new();
        let mut header = vec!["x".to_string(), "reference".to_string()];
        for run in self.runs {
            let name = format!("{}_m{}", run.image.method.name(), run.image.m);
            header.push(name.clone());
            header.push(format!("{name}_std_error"));
        }
        let _ = writeln!(out, "{}", header.join(","));
        let pixels = self.reference.len();
        for i in 0..pixels {
            let x = Scene::pixel_centre(i, pixels)[0];
            let mut row = vec![cell(Some(x)), cell(Some(self.reference[i]))];
            for run in self.runs {
                row.push(cell(run.image.radiance.get(i).copied()));
                row.push(cell(run.image.std_error.get(i).copied()));
            }
            let _ = writeln!(out, "{}", row.join(","));
        }
        let _ = writeln!(
            out,
            "# scene={},emitters={},occluders={},seed={},{}",
            self.scene.name.replace(['\n', ','], " "),
            self.scene.emitters.len(),
            self.scene.occluders.len(),
            self.seed,
            match self.goal {
                Goal::Samples(spp) => format!("spp={spp}"),
                Goal::Seconds(t) => format!("time_budget={}", Num(t)),
            }
        );
        for run in self.runs {
            let img = &run.image;
            let _ = writeln!(
                out,
                "# {},m={},spp={},runs={},mse={},seconds={},shadow_tests={},bias={},bias_se={},efficiency={}",
                img.method.name(),
                img.m,
                img.spp,
                run.runs,
                cell(Some(run.mse)),
                cell(Some(run.seconds)),
                img.shadow_tests,
                cell(Some(run.bias)),
                cell(run.bias_se),
                cell(run.efficiency)
            );
        }
        if let Some(reuse) = self.reuse() {
            let _ = writeln!(out, "# restir,\"{}\"", reuse.label());
        }
        if let Some(guide) = self.guide() {
            let _ = writeln!(out, "# guide,\"{}\"", guide.label());
        }
        for w in self.warnings {
            let _ = writeln!(out, "# warning,\"{}\"", w.to_string().replace('"', "'"));
        }
        out
    }

    /// Each method's totals with the scene and the goal (no per-pixel arrays).
    pub fn json(&self) -> Value {
        let is_eff = self.is_efficiency();
        let runs: Vec<_> = self
            .runs
            .iter()
            .map(|r| {
                let img = &r.image;
                json!({
                    "method": img.method.name(),
                    "m": img.m,
                    "spp": img.spp,
                    "runs": r.runs,
                    "mse": json_num(Some(r.mse)),
                    "seconds": r.seconds,
                    "bias": json_num(Some(r.bias)),
                    "bias_se": json_num(r.bias_se),
                    "frame_mse": json_num(Some(r.frame_mse)),
                    "frame_efficiency": json_num(r.frame_efficiency),
                    "shadow_tests": img.shadow_tests,
                    "occluder_tests": img.occluder_tests,
                    "candidates": img.candidates,
                    "null_samples": img.null_samples,
                    "mean_variance": json_num(Some(img.mean_variance())),
                    "efficiency": json_num(r.efficiency),
                    "efficiency_vs_is": is_eff.map(|b| json_num(r.efficiency_vs(b))),
                })
            })
            .collect();
        let (time_budget, spp) = match self.goal {
            Goal::Samples(spp) => (None, Some(spp)),
            Goal::Seconds(t) => (Some(t), None),
        };
        json!({
            "scene": self.scene.name,
            "emitters": self.scene.emitters.len(),
            "occluders": self.scene.occluders.len(),
            "pixels": self.reference.len(),
            "seed": self.seed,
            "equal_time": time_budget.is_some(),
            "time_budget": time_budget,
            "spp": spp,
            "restir": self.reuse().map(|r| json!({
                "spatial": r.spatial.map(|s| json!({
                    "k": s.k, "radius": s.radius, "iterations": s.iterations,
                })),
                "temporal": r.temporal.is_some(),
                "confidence_cap": r.temporal,
                "visibility_reuse": r.visibility,
                "mis": r.mis.name(),
                "guide": r.guide,
            })),
            "guide": self.guide().map(|g| json!({
                "bins": g.bins,
                "defensive": g.defensive,
                "rebuild": g.rebuild,
            })),
            "runs": runs,
            "warnings": messages(self.warnings),
        })
    }

    /// The table of `ris-lab scene`.
    pub fn table(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "scene {}: {} emitters, {} occluders, {} pixels; {} (seed {})",
            self.scene.name,
            self.scene.emitters.len(),
            self.scene.occluders.len(),
            self.reference.len(),
            match self.goal {
                Goal::Seconds(t) => format!("equal time, {} s per method", Num(t)),
                Goal::Samples(spp) => format!("equal samples, {spp} per pixel"),
            },
            self.seed
        );
        let runs = self.runs.iter().map(|r| r.runs).max().unwrap_or(1);
        if runs > 1 {
            let _ = writeln!(
                out,
                "{runs} independent runs per method: mse and seconds are their means, bias the \
                 mean signed error against the reference ± its standard error"
            );
        }
        if let Some(reuse) = self.reuse() {
            let _ = writeln!(out, "restir: {}", reuse.label());
        }
        if let Some(guide) = self.guide() {
            let _ = writeln!(out, "guided: {}", guide.label());
        }
        let _ = writeln!(
            out,
            "{:<14} {:>4} {:>8} {:>11} {:>11} {:>10} {:>9} {:>13} {:>11} {:>7}",
            "method",
            "M",
            "spp",
            "mse",
            "bias",
            "± se",
            "seconds",
            "shadow tests",
            "efficiency",
            "vs IS"
        );
        let is_eff = self.is_efficiency().flatten();
        for r in self.runs {
            let img = &r.image;
            let _ = writeln!(
                out,
                "{:<14} {:>4} {:>8} {:>11} {:>11} {:>10} {:>9.4} {:>13} {:>11} {:>7}",
                img.method.name(),
                img.m,
                img.spp,
                or_dash(Some(r.mse), |v| format!("{v:.4e}")),
                or_dash(Some(r.bias), |v| format!("{v:+.3e}")),
                or_dash(r.bias_se, |v| format!("{v:.2e}")),
                r.seconds,
                img.shadow_tests,
                or_dash(r.efficiency, |v| format!("{v:.4e}")),
                or_dash(r.efficiency_vs(is_eff), |v| format!("{v:.2}×"))
            );
        }
        out
    }
}
