//! One writer per result type, for the command line and the app alike: CSV and JSON of
//! sampled distributions, estimates, trade-off sweeps and scene renderings, and the tables the command line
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
use crate::core::scene::{
    Goal, MSweep, MethodSettings, Scene, SceneMethod, Scored, SweepConfig, SweepPoint,
};
use crate::core::tradeoff::{Tradeoff, TradeoffConfig};
use crate::core::warning::{Warning, messages};
use crate::worker::FigureOutput;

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
            "method": r.config.method.name(),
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

/// `v` with `decimals` decimals when that is short (|v| between 1e-4 and 1e16, or 0), else
/// as [`Num`] writes it: never hundreds of digits.
pub fn fixed(v: f64, decimals: usize) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-4..1e16).contains(&a) {
        format!("{v:.decimals$}")
    } else {
        Num(v).to_string()
    }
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

/// θ, each exact curve (and its KDE when sampled), and M = ∞, one row per grid point.
pub fn figure_csv(f: &FigureOutput) -> Option<String> {
    let mut out = String::new();
    let mut header = vec!["theta".to_string()];
    for c in &f.curves {
        header.push(format!("exact_m{}", c.m));
        if c.kde.is_some() {
            header.push(format!("kde_x_m{}", c.m));
            header.push(format!("kde_m{}", c.m));
        }
    }
    header.push("m_infinity".into());
    let _ = writeln!(out, "{}", header.join(","));
    let grid = f
        .target
        .as_ref()
        .or_else(|| f.curves.iter().find_map(|c| c.exact.as_ref()))?;
    for (i, x) in grid.xs.iter().enumerate() {
        let mut row = vec![cell(Some(*x))];
        for c in &f.curves {
            row.push(cell(c.exact.as_ref().and_then(|e| e.ys.get(i).copied())));
            if let Some(k) = &c.kde {
                row.push(cell(k.xs.get(i).copied()));
                row.push(cell(k.ys.get(i).copied()));
            }
        }
        row.push(cell(f.target.as_ref().and_then(|t| t.ys.get(i).copied())));
        let _ = writeln!(out, "{}", row.join(","));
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
