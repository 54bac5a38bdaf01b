//! `ris-lab scene`: flatland direct lighting by IS, RIS and streaming RIS against the exact
//! reference, at equal samples or equal time; sweeps over M and over the occluder count.

use std::io::Write;

use anyhow::Result;
use clap::{Args, ValueEnum};
use ris_lab::core::CoreError;
use ris_lab::core::estimators::Estimator;
use ris_lab::core::limits;
use ris_lab::core::scene::{
    Goal, MSweep, Scene, SceneImage, SweepConfig, efficiency, m_sweep, occluder_sweep, reference,
    render,
};
use ris_lab::core::warning::{AbsentReason, Warning, messages, push_unique};
use ris_lab::report::{json_num, or_dash};
use serde_json::json;

use super::{DEFAULT_SEED, control, parse, print_warnings, progress, with_threads};

/// Which estimators to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SceneMethodChoice {
    Is,
    Ris,
    StreamingRis,
    All,
}

impl SceneMethodChoice {
    fn methods(self) -> Vec<Estimator> {
        match self {
            SceneMethodChoice::Is => vec![Estimator::Is],
            SceneMethodChoice::Ris => vec![Estimator::Ris],
            SceneMethodChoice::StreamingRis => vec![Estimator::StreamingRis],
            SceneMethodChoice::All => vec![Estimator::Is, Estimator::Ris, Estimator::StreamingRis],
        }
    }
}

/// Output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SceneFormat {
    Table,
    Json,
}

/// Render a flatland direct-lighting scene with IS and RIS and compare with the reference.
#[derive(Debug, Args)]
pub struct SceneArgs {
    /// A built-in scene (penumbra, many-lights) or the path of a scene file (TOML).
    #[arg(long, default_value = "many-lights", value_name = "NAME|PATH")]
    pub scene: String,
    /// Estimators to run.
    #[arg(long, value_enum, default_value = "all")]
    pub method: SceneMethodChoice,
    /// Candidates per sample for RIS.
    #[arg(short = 'm', long = "m", value_parser = parse::m, allow_negative_numbers = true,
          default_value = "8")]
    pub m: u64,
    /// Samples per pixel (equal samples; ignored with --time-budget).
    #[arg(long, value_parser = parse::spp, allow_negative_numbers = true, default_value = "64")]
    pub spp: u64,
    /// Receiver pixels (default: the scene's).
    #[arg(long, value_parser = parse::pixels, allow_negative_numbers = true)]
    pub pixels: Option<u64>,
    /// Random seed (results do not depend on the thread count).
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// Seconds per method: render each for equal time instead of equal samples (with a
    /// sweep: seconds per configuration, default 1).
    #[arg(long, value_name = "SECONDS", value_parser = parse::seconds,
          allow_negative_numbers = true)]
    pub time_budget: Option<f64>,
    /// Sweep RIS (or streaming RIS with --method streaming-ris) over these M at equal
    /// time, against IS.
    #[arg(long, value_delimiter = ',', value_parser = parse::m_value,
          allow_negative_numbers = true, value_name = "M,M,...")]
    pub sweep_m: Option<Vec<u64>>,
    /// Repeat the sweep over M with this many occluders (evenly thinned), fit the cost
    /// model and compare its best M with the measured one.
    #[arg(long, value_delimiter = ',', value_parser = parse::occluders,
          allow_negative_numbers = true, value_name = "K,K,...")]
    pub sweep_occluders: Option<Vec<u64>>,
    /// Worker threads (default: all cores).
    #[arg(long, value_parser = parse::threads, allow_negative_numbers = true)]
    pub threads: Option<u64>,
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    pub format: SceneFormat,
}

/// The sweeps' M values when only --sweep-occluders is given.
const DEFAULT_SWEEP_M: [u64; 7] = [1, 2, 4, 8, 16, 32, 64];

pub fn run(args: &SceneArgs) -> Result<()> {
    let scene = Scene::load(&args.scene)?;
    let pixels = match args.pixels {
        Some(p) => p as usize,
        None => scene.pixels,
    };
    if args.sweep_m.is_some() || args.sweep_occluders.is_some() {
        return sweeps(args, &scene, pixels);
    }
    limits::SCENE_SAMPLES.check((pixels as u64).saturating_mul(args.spp))?;
    let methods = args.method.methods();
    let control = super::control();
    let goal = match args.time_budget {
        Some(t) => Goal::Seconds(t),
        None => Goal::Samples(args.spp),
    };
    let (reference, images) = with_threads(args.threads, || {
        let reference = reference(&scene, pixels, &control)?;
        let images = methods
            .iter()
            .map(|&method| {
                let _bar = match goal {
                    Goal::Samples(spp) => Some(progress::watch(
                        &control,
                        pixels as u64 * spp,
                        "samples",
                        method.to_string(),
                    )),
                    Goal::Seconds(_) => None,
                };
                render(&scene, method, args.m, goal, pixels, args.seed, &control)
            })
            .collect::<ris_lab::core::Result<Vec<SceneImage>>>()?;
        Ok::<_, CoreError>((reference, images))
    })??;
    let errors: Vec<f64> = images
        .iter()
        .map(|img| img.mse(&reference))
        .collect::<ris_lab::core::Result<_>>()?;
    let mut warnings = Vec::new();
    if reference.iter().all(|&r| r == 0.0) {
        warnings.push(Warning::DarkReceiver);
    }
    // 1/(MSE · seconds): absent when the error is exactly 0 (nothing to compare).
    let eff = |i: usize| efficiency(errors[i], images[i].seconds);
    for (i, img) in images.iter().enumerate() {
        if eff(i).is_none() {
            push_unique(
                &mut warnings,
                Warning::Absent {
                    quantity: format!("the efficiency of {}", img.method),
                    reason: AbsentReason::ZeroError,
                },
            );
        }
    }
    let is_eff = images
        .iter()
        .position(|img| img.method == Estimator::Is)
        .map(eff);
    let vs_is = |i: usize| match is_eff {
        Some(b) => eff(i).zip(b).map(|(e, b)| e / b),
        None => None,
    };
    print_warnings(&warnings);
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    match args.format {
        SceneFormat::Json => {
            let runs: Vec<_> = images
                .iter()
                .enumerate()
                .map(|(i, img)| {
                    json!({
                        "method": img.method.name(),
                        "m": img.m,
                        "spp": img.spp,
                        "mse": json_num(Some(errors[i])),
                        "seconds": img.seconds,
                        "shadow_tests": img.shadow_tests,
                        "occluder_tests": img.occluder_tests,
                        "candidates": img.candidates,
                        "null_samples": img.null_samples,
                        "mean_variance": json_num(Some(img.mean_variance())),
                        "efficiency": json_num(eff(i)),
                        "efficiency_vs_is": is_eff.map(|_| json_num(vs_is(i))),
                    })
                })
                .collect();
            let doc = json!({
                "scene": scene.name,
                "emitters": scene.emitters.len(),
                "occluders": scene.occluders.len(),
                "pixels": pixels,
                "seed": args.seed,
                "equal_time": args.time_budget.is_some(),
                "time_budget": args.time_budget,
                "spp": if args.time_budget.is_some() { None } else { Some(args.spp) },
                "runs": runs,
                "warnings": messages(&warnings),
            });
            serde_json::to_writer_pretty(&mut out, &doc)?;
            writeln!(out)?;
        }
        SceneFormat::Table => {
            writeln!(
                out,
                "scene {}: {} emitters, {} occluders, {pixels} pixels; {} (seed {})",
                scene.name,
                scene.emitters.len(),
                scene.occluders.len(),
                match args.time_budget {
                    Some(t) => format!("equal time, {t} s per method"),
                    None => format!("equal samples, {} per pixel", args.spp),
                },
                args.seed
            )?;
            writeln!(
                out,
                "{:<14} {:>4} {:>8} {:>11} {:>9} {:>13} {:>11} {:>7}",
                "method", "M", "spp", "mse", "seconds", "shadow tests", "efficiency", "vs IS"
            )?;
            for (i, img) in images.iter().enumerate() {
                writeln!(
                    out,
                    "{:<14} {:>4} {:>8} {:>11.4e} {:>9.4} {:>13} {:>11} {:>7}",
                    img.method.name(),
                    img.m,
                    img.spp,
                    errors[i],
                    img.seconds,
                    img.shadow_tests,
                    or_dash(eff(i), |v| format!("{v:.4e}")),
                    or_dash(vs_is(i), |v| format!("{v:.2}×"))
                )?;
            }
        }
    }
    out.flush()?;
    Ok(())
}

fn sweep_config(args: &SceneArgs, pixels: usize, m_values: Vec<u64>) -> Result<SweepConfig> {
    limits::M_VALUES.check(m_values.len() as u64)?;
    Ok(SweepConfig {
        method: match args.method {
            SceneMethodChoice::StreamingRis => Estimator::StreamingRis,
            _ => Estimator::Ris,
        },
        m_values,
        seconds_per_point: args.time_budget.unwrap_or(1.0),
        rounds: 4,
        pixels,
        seed: args.seed,
    })
}

fn point_json(p: &ris_lab::core::scene::SweepPoint, is_eff: f64) -> serde_json::Value {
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

fn sweep_json(s: &MSweep) -> serde_json::Value {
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

fn sweeps(args: &SceneArgs, scene: &Scene, pixels: usize) -> Result<()> {
    let m_values = args
        .sweep_m
        .clone()
        .unwrap_or_else(|| DEFAULT_SWEEP_M.to_vec());
    let cfg = sweep_config(args, pixels, m_values)?;
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    if let Some(counts) = &args.sweep_occluders {
        limits::OCCLUDER_COUNTS.check(counts.len() as u64)?;
        let counts: Vec<usize> = counts.iter().map(|&c| c as usize).collect();
        let rows = with_threads(args.threads, || {
            let bar = progress::Bar::new(counts.len() as u64, "counts", "occluder sweep".into());
            occluder_sweep(scene, &counts, &cfg, &control(), |done, _| {
                bar.set(done as u64)
            })
        })??;
        match args.format {
            SceneFormat::Json => {
                let doc = json!({
                    "scene": scene.name,
                    "pixels": pixels,
                    "seconds_per_point": cfg.seconds_per_point,
                    "m_values": cfg.m_values,
                    "rows": rows.iter().map(sweep_json).collect::<Vec<_>>(),
                });
                serde_json::to_writer_pretty(&mut out, &doc)?;
                writeln!(out)?;
            }
            SceneFormat::Table => {
                writeln!(
                    out,
                    "scene {}: occluders thinned evenly; {} at M = {:?} vs IS, {} s each, {pixels} pixels",
                    scene.name, cfg.method, cfg.m_values, cfg.seconds_per_point
                )?;
                writeln!(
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
                )?;
                for r in &rows {
                    writeln!(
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
                    )?;
                }
            }
        }
        out.flush()?;
        return Ok(());
    }
    let s = with_threads(args.threads, || m_sweep(scene, &cfg, &control()))??;
    match args.format {
        SceneFormat::Json => {
            serde_json::to_writer_pretty(&mut out, &sweep_json(&s))?;
            writeln!(out)?;
        }
        SceneFormat::Table => write_m_sweep(&mut out, &s, cfg.seconds_per_point, pixels)?,
    }
    out.flush()?;
    Ok(())
}

/// The table of a sweep over M (also printed by `ris-lab bench --scene`).
pub fn write_m_sweep(
    out: &mut impl Write,
    s: &MSweep,
    seconds: f64,
    pixels: usize,
) -> std::io::Result<()> {
    writeln!(
        out,
        "scene {}: {} occluders, {pixels} pixels, equal time {seconds} s per configuration \
         (efficiency = 1 / (variance per sample · seconds per sample))",
        s.scene, s.occluders
    )?;
    writeln!(
        out,
        "{:<14} {:>4} {:>8} {:>11} {:>9} {:>13} {:>11} {:>11} {:>7}",
        "method", "M", "spp", "mse", "seconds", "shadow tests", "var/sample", "efficiency", "vs IS"
    )?;
    for p in std::iter::once(&s.is).chain(&s.ris) {
        writeln!(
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
        )?;
    }
    writeln!(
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
    )?;
    for w in &s.fit.warnings {
        writeln!(out, "warning: {w}")?;
    }
    Ok(())
}
