//! `ris-lab bench --scene`: RIS over M against IS at equal time on many-lights, then
//! ReSTIR's settings against IS at equal time over independent runs.

use anyhow::Result;

use super::super::DEFAULT_SEED;

/// The scene benchmark's goal: RIS's efficiency over IS's at the best M.
const SCENE_GOAL: f64 = 1.5;

pub(super) fn scene_bench(seconds: f64) -> Result<()> {
    use ris_lab::core::scene::{Scene, SweepConfig, m_sweep};
    let scene = Scene::builtin("many-lights")?;
    let cfg = SweepConfig {
        seconds_per_point: seconds,
        pixels: scene.pixels,
        seed: DEFAULT_SEED,
        ..SweepConfig::default()
    };
    let cores = std::thread::available_parallelism()
        .map(|c| c.get())
        .unwrap_or(1);
    println!(
        "ris-lab bench --scene: {} emitters, {} occluders, M = {:?}, {} rounds, {cores} cores",
        scene.emitters.len(),
        scene.occluders.len(),
        cfg.m_values,
        cfg.rounds
    );
    let s = m_sweep(&scene, &cfg, &super::super::control())?;
    print!(
        "{}",
        ris_lab::report::m_sweep_table(&s, seconds, cfg.pixels)
    );
    println!(
        "RIS at the best M (M = {}) / IS, equal time: {:.2}×   (goal ≥ {SCENE_GOAL})",
        s.best_m, s.best_gain
    );
    if let Some(bound) = visibility_bound(&s) {
        println!(
            "bound for any method that picks a pixel's sample without knowing its visibility \
             and traces one shadow ray for it: efficiency ≤ V_IS·T_IS / (A·T_y) = {bound:.2}× \
             IS (A = {:.4e}, the variance left as M → ∞: the visibility's)",
            s.fit.a
        );
    }
    restir_sweep(&scene, seconds)
}

/// The most any method can gain over IS at equal time when it chooses each pixel's sample
/// from an unshadowed target and pays one shadow ray for it: its variance per sample is at
/// least the model's A (RIS's variance as M → ∞, what the binary visibility leaves) and its
/// time per sample at least T_y, against IS's measured V_IS and T_IS. Reuse without
/// visibility (spatial or temporal, with any MIS weights) is such a method; beating the
/// bound takes visibility-aware reuse, which traces more rays per sample. `None` when the
/// fit gives no positive A or T_y.
fn visibility_bound(s: &ris_lab::core::scene::MSweep) -> Option<f64> {
    let (a, t_y) = (s.fit.a, s.fit.t_y);
    (a > 0.0 && t_y > 0.0)
        .then(|| s.is.variance_per_sample * s.is.seconds_per_sample / (a * t_y))
        .filter(|b| b.is_finite())
}

/// ReSTIR's goal: the best unbiased setting's efficiency over IS's at equal time.
const RESTIR_GOAL: f64 = 6.0;

/// ReSTIR against IS at equal time on `scene`, over neighbours k, radius, iterations, the
/// confidence cap, visibility reuse and the MIS weights. Reuse correlates pixels and passes,
/// so each efficiency is 1 / (MSE · seconds) of final images, averaged over independent runs.
/// Each row is compared with IS at the load of its own runs: IS's efficiency is its
/// variance per pass (from the IS row, which does not depend on the load) over its seconds
/// per pass, timed just before each of the row's runs.
fn restir_sweep(scene: &ris_lab::core::scene::Scene, seconds: f64) -> Result<()> {
    use ris_lab::core::estimators::Estimator;
    use ris_lab::core::scene::{
        DEFAULT_CONFIDENCE_CAP, Goal, Mis, Reuse, Scored, Spatial, reference, render_with, run_seed,
    };
    const RUNS: u64 = 4;
    let control = super::super::control();
    let pixels = scene.pixels;
    let reference = reference(scene, pixels, &control)?;
    let render = |method: Estimator, m: u64, reuse: Reuse, goal: Goal, seed: u64| {
        render_with(scene, method, m, reuse, goal, pixels, seed, &control)
    };
    // IS's seconds per pass over a short run, between a row's runs: the machine's load at
    // that moment, to compare the row with IS as if both had run under the same load.
    let pace_seconds = (seconds / 4.0).clamp(0.05, 1.0);
    let is_pace = |seed: u64| -> ris_lab::core::Result<f64> {
        let img = render(
            Estimator::Is,
            1,
            Reuse::default(),
            Goal::Seconds(pace_seconds),
            seed,
        )?;
        Ok(img.seconds / img.spp.max(1) as f64)
    };
    // A row's runs, each after a pace run of IS; the row's score and IS's mean pace.
    let score = |method: Estimator, m: u64, reuse: Reuse, row: u64| -> Result<(Scored, f64)> {
        let (mut images, mut pace) = (Vec::new(), 0.0);
        for r in 0..RUNS {
            let seed = run_seed(DEFAULT_SEED, row * RUNS + r);
            // Only the pace run's time is used, so it may share the run's seed.
            pace += is_pace(seed)? / RUNS as f64;
            images.push(render(method, m, reuse, Goal::Seconds(seconds), seed)?);
        }
        Ok((Scored::of_runs(images, &reference)?, pace))
    };
    let sp = |k, radius, iterations| {
        Some(Spatial {
            k,
            radius,
            iterations,
        })
    };
    let plain = Reuse {
        spatial: None,
        temporal: None,
        visibility: true,
        mis: Mis::Pairwise,
        visibility_cache: 0,
        cache_proposal: false,
    };
    let mut configs = vec![("no reuse (= RIS)", plain)];
    for (k, r, it) in [
        (1, 8, 1),
        (2, 4, 1),
        (2, 8, 1),
        (4, 8, 1),
        (8, 8, 1),
        (2, 32, 1),
        (2, 8, 2),
        (3, 8, 2),
    ] {
        configs.push((
            "spatial",
            Reuse {
                spatial: sp(k, r, it),
                ..plain
            },
        ));
    }
    for cap in [1.0, 5.0, 20.0] {
        configs.push((
            "temporal",
            Reuse {
                temporal: Some(cap),
                ..plain
            },
        ));
        configs.push((
            "spatial + temporal",
            Reuse {
                spatial: sp(2, 8, 1),
                temporal: Some(cap),
                ..plain
            },
        ));
    }
    configs.push((
        "balance",
        Reuse {
            spatial: sp(2, 8, 1),
            mis: Mis::Balance,
            ..plain
        },
    ));
    configs.push((
        "uniform (biased)",
        Reuse {
            spatial: sp(2, 8, 1),
            mis: Mis::Uniform,
            ..plain
        },
    ));
    configs.push(("default (no vis. reuse)", Reuse::default()));
    configs.push((
        "no vis. reuse, k = 8",
        Reuse {
            spatial: sp(8, 16, 1),
            ..Reuse::default()
        },
    ));
    let mut configs: Vec<(&str, u64, Reuse)> =
        configs.into_iter().map(|(what, r)| (what, 8, r)).collect();
    let no_reuse = Reuse {
        spatial: None,
        visibility: false,
        ..plain
    };
    configs.push(("no reuse (= RIS)", 32, no_reuse));
    // The visibility cache: visibility-aware targets without more shadow rays.
    for (m, bins) in [(16, 16), (32, 8), (32, 16), (64, 16)] {
        configs.push((
            "visibility cache",
            m,
            Reuse {
                visibility_cache: bins,
                ..no_reuse
            },
        ));
    }
    // The cache's learned proposal: candidates drawn where the cache expects light, so a
    // few of them do (one, at best: its cost is the shadow ray's).
    for (m, bins) in [(1, 32), (4, 32), (1, 16), (4, 16)] {
        configs.push((
            "cache proposal",
            m,
            Reuse {
                visibility_cache: bins,
                cache_proposal: true,
                ..no_reuse
            },
        ));
    }
    for (m, k, radius) in [(16, 4, 2), (32, 2, 2), (32, 2, 8)] {
        configs.push((
            "cache + spatial",
            m,
            Reuse {
                spatial: sp(k, radius, 1),
                visibility_cache: 16,
                ..no_reuse
            },
        ));
    }
    configs.push((
        "cache + temporal",
        32,
        Reuse {
            temporal: Some(DEFAULT_CONFIDENCE_CAP),
            visibility: true,
            visibility_cache: 16,
            ..no_reuse
        },
    ));
    println!(
        "\nReSTIR at equal time ({} s per run, {RUNS} runs each; efficiency = 1 / (MSE of \
         the final images · seconds); bias/se is Student's t with {} degrees of freedom \
         over runs with seeds of their own, so |t| < 10 is no evidence of bias (P(|t| > 10) ≈ \
         0.2 % per row); `frame vs IS` compares one frame's error · time, what \
         a real-time renderer shows; before each run IS runs {} s, and `IS pace` is its time \
         per pass then over its time before the IS row's runs: both `vs IS` are taken at that load, \
         which this shared machine moves by tens of per cent)",
        ris_lab::core::num::Num(seconds),
        RUNS - 1,
        ris_lab::core::num::Num(pace_seconds),
    );
    let (is, is_pace) = score(Estimator::Is, 1, plain, 0)?;
    println!(
        "{:<24} {:>3} {:<62} {:>11} {:>8} {:>7} {:>7} {:>12} {:>7}",
        "", "M", "settings", "mse", "bias/se", "frames", "vs IS", "frame vs IS", "IS pace"
    );
    let mut best: Option<(f64, String)> = None;
    let mut best_frame: Option<(f64, String)> = None;
    for (row, (what, m, reuse)) in configs.into_iter().enumerate() {
        let (s, pace) = score(Estimator::Restir, m, reuse, row as u64 + 1)?;
        // IS's efficiencies, rescaled to the load measured between this row's runs.
        let load = is_pace / pace;
        let vs = s.efficiency_vs(is.efficiency.map(|e| e * load));
        let frame = s.frame_efficiency_vs(is.frame_efficiency.map(|e| e * load));
        let t = s.bias_se.filter(|se| *se > 0.0).map(|se| s.bias / se);
        println!(
            "{:<24} {:>3} {:<62} {:>11.4e} {:>8} {:>7} {:>7} {:>12} {:>7.2}",
            what,
            m,
            reuse.label(),
            s.mse,
            t.map(|t| format!("{t:+.2}")).unwrap_or_else(|| "-".into()),
            s.image.spp,
            vs.map(|v| format!("{v:.2}×")).unwrap_or_else(|| "-".into()),
            frame
                .map(|v| format!("{v:.2}×"))
                .unwrap_or_else(|| "-".into()),
            pace / is_pace
        );
        if reuse.mis.unbiased()
            && let Some(v) = frame
            && best_frame.as_ref().is_none_or(|(b, _)| v > *b)
        {
            best_frame = Some((v, format!("M = {m} · {}", reuse.label())));
        }
        if reuse.mis.unbiased()
            && let Some(v) = vs
            && best.as_ref().is_none_or(|(b, _)| v > *b)
        {
            best = Some((v, format!("M = {m} · {}", reuse.label())));
        }
    }
    if let Some((v, label)) = best {
        println!(
            "best unbiased ReSTIR / IS, equal time: {v:.2}× ({label})   (goal ≥ {RESTIR_GOAL})"
        );
    }
    if let Some((v, label)) = best_frame {
        println!("best unbiased ReSTIR / IS, one frame at equal time per frame: {v:.2}× ({label})");
    }
    Ok(())
}
