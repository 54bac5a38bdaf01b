//! `ris-lab bench --scene`: RIS over M against IS at equal time on many-lights, then guided
//! sampling and ReSTIR's settings against IS and RIS at its best M, at equal time over
//! independent runs.

use anyhow::Result;
use ris_lab::core::scene::{
    DEFAULT_CONFIDENCE_CAP, GuideSettings, MethodSettings, Mis, Reuse, SceneMethod, Spatial,
};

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
    reuse_and_guiding(&scene, seconds, s.best_m)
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

/// The goal of guided sampling and of ReSTIR on many-lights: the best unbiased setting's
/// efficiency over IS's at equal time.
const REUSE_GOAL: f64 = 6.0;

/// One row of the reuse and guiding sweep: a label, a method and what it reads.
struct Row {
    what: &'static str,
    method: SceneMethod,
    settings: MethodSettings,
}

impl Row {
    /// ReSTIR at `m` candidates with `reuse` (and the default guide, which it reads only when
    /// `reuse.guide` is set).
    fn restir(what: &'static str, m: u64, reuse: Reuse) -> Row {
        Row {
            what,
            method: SceneMethod::Restir,
            settings: MethodSettings {
                m: Some(m),
                guide: GuideSettings::default(),
                reuse,
            },
        }
    }

    /// Guided sampling at `m` candidates with `guide`.
    fn guided(what: &'static str, m: u64, guide: GuideSettings) -> Row {
        Row {
            what,
            method: SceneMethod::Guided,
            settings: MethodSettings {
                m: Some(m),
                guide,
                reuse: Reuse::default(),
            },
        }
    }
}

/// Spatial reuse of `k` neighbours within `radius` pixels, `iterations` times.
fn spatial(k: u32, radius: u32, iterations: u32) -> Option<Spatial> {
    Some(Spatial {
        k,
        radius,
        iterations,
    })
}

/// ReSTIR's reuse with no reservoir moved between pixels or frames and visibility reuse on;
/// the rest (MIS weights, no guide) as [`Reuse::default`] has it.
fn plain_reuse() -> Reuse {
    Reuse {
        spatial: None,
        temporal: None,
        visibility: true,
        ..Reuse::default()
    }
}

/// The rows: RIS at the sweep's best M, ReSTIR's reuse settings, guided sampling, and
/// ReSTIR with the guide.
fn rows(best_m: u64) -> Vec<Row> {
    let mut rows = vec![Row {
        what: "ris, best M of the sweep",
        method: SceneMethod::Ris,
        settings: MethodSettings::with_m(best_m),
    }];
    rows.extend(reuse_rows());
    rows.extend(guided_rows());
    rows.extend(guided_reuse_rows());
    rows
}

/// ReSTIR at M = 8: no reuse, spatial reuse of 1 to 4 neighbours, temporal reuse at three
/// confidence caps (alone and with spatial reuse), balance and uniform (biased) MIS
/// weights, and the default reuse without visibility reuse.
fn reuse_rows() -> Vec<Row> {
    let plain = plain_reuse();
    let mut rows = vec![Row::restir("reuse none (= RIS)", 8, plain)];
    for (k, r, it) in [(1, 8, 1), (2, 8, 1), (4, 8, 1), (2, 32, 1), (2, 8, 2)] {
        rows.push(Row::restir(
            "spatial",
            8,
            Reuse {
                spatial: spatial(k, r, it),
                ..plain
            },
        ));
    }
    for cap in [1.0, 5.0, 20.0] {
        rows.push(Row::restir(
            "temporal",
            8,
            Reuse {
                temporal: Some(cap),
                ..plain
            },
        ));
        let both = Reuse {
            spatial: spatial(2, 8, 1),
            temporal: Some(cap),
            ..plain
        };
        rows.push(Row::restir("spatial + temporal", 8, both));
    }
    let balance = Reuse {
        spatial: spatial(2, 8, 1),
        mis: Mis::Balance,
        ..plain
    };
    rows.push(Row::restir("balance", 8, balance));
    let uniform = Reuse {
        spatial: spatial(2, 8, 1),
        mis: Mis::Uniform,
        ..plain
    };
    rows.push(Row::restir("uniform (biased)", 8, uniform));
    rows.push(Row::restir("default (no vis. reuse)", 8, Reuse::default()));
    let wide = Reuse {
        spatial: spatial(8, 16, 1),
        ..Reuse::default()
    };
    rows.push(Row::restir("no vis. reuse, k = 8", 8, wide));
    rows
}

/// Guided sampling: the learned proposal and Ṽ in the target, no reservoir reused, at
/// several M, bin counts, defensive shares and rebuild intervals; then the guide's targets
/// alone (every candidate from the power proposal).
fn guided_rows() -> Vec<Row> {
    let g = GuideSettings::default();
    let mut rows = Vec::new();
    for (m, bins) in [(1, 32), (2, 32), (4, 32), (1, 16), (4, 16)] {
        rows.push(Row::guided("guided", m, GuideSettings { bins, ..g }));
    }
    for defensive in [0.05, 0.25] {
        rows.push(Row::guided("guided", 1, GuideSettings { defensive, ..g }));
    }
    rows.push(Row::guided(
        "guided, rebuild 32",
        1,
        GuideSettings { rebuild: 32, ..g },
    ));
    for (m, bins) in [(16, 16), (32, 16)] {
        let targets = GuideSettings {
            bins,
            defensive: 1.0,
            ..g
        };
        rows.push(Row::guided("guided, targets only", m, targets));
    }
    rows
}

/// ReSTIR with the guide: spatial reuse at M = 1 and 4, and temporal reuse at M = 4.
fn guided_reuse_rows() -> Vec<Row> {
    let guided_reuse = Reuse {
        spatial: None,
        visibility: false,
        guide: true,
        ..plain_reuse()
    };
    let mut rows = Vec::new();
    for (m, k, radius) in [(1, 2, 2), (4, 2, 8)] {
        let reuse = Reuse {
            spatial: spatial(k, radius, 1),
            ..guided_reuse
        };
        rows.push(Row::restir("restir + guide, spatial", m, reuse));
    }
    let temporal = Reuse {
        temporal: Some(DEFAULT_CONFIDENCE_CAP),
        visibility: true,
        ..guided_reuse
    };
    rows.push(Row::restir("restir + guide, temporal", 4, temporal));
    rows
}

/// Guided sampling and ReSTIR against IS and against RIS at its best M, at equal time on
/// `scene`. Reuse correlates pixels and frames, so each efficiency is 1 / (MSE · seconds)
/// of final images, averaged over independent runs. Each row is compared with IS at the
/// load of its own runs: IS's efficiency is its variance per pass (from the IS row, which
/// does not depend on the load) over its seconds per pass, timed just before each of the
/// row's runs.
fn reuse_and_guiding(scene: &ris_lab::core::scene::Scene, seconds: f64, best_m: u64) -> Result<()> {
    use ris_lab::core::sampling::run_seed;
    use ris_lab::core::scene::{Goal, Scored, reference, render};
    const RUNS: u64 = 4;
    let control = super::super::control();
    let pixels = scene.pixels;
    let reference = reference(scene, pixels, &control)?;
    let render = |method, settings: &MethodSettings, goal, seed| {
        render(scene, method, settings, goal, pixels, seed, &control)
    };
    // IS's seconds per pass over a short run, between a row's runs: the machine's load at
    // that moment, to compare the row with IS as if both had run under the same load.
    let pace_seconds = (seconds / 4.0).clamp(0.05, 1.0);
    let is_settings = MethodSettings::default();
    let is_pace = |seed: u64| -> ris_lab::core::Result<f64> {
        let img = render(
            SceneMethod::Is,
            &is_settings,
            Goal::Seconds(pace_seconds),
            seed,
        )?;
        Ok(img.seconds / img.spp.max(1) as f64)
    };
    // A row's runs, each after a pace run of IS; the row's score and IS's mean pace.
    let score = |method, settings: &MethodSettings, row: u64| -> Result<(Scored, f64)> {
        let (mut images, mut pace) = (Vec::new(), 0.0);
        for r in 0..RUNS {
            let seed = run_seed(DEFAULT_SEED, row * RUNS + r);
            // Only the pace run's time is used, so it may share the run's seed.
            pace += is_pace(seed)? / RUNS as f64;
            images.push(render(method, settings, Goal::Seconds(seconds), seed)?);
        }
        Ok((Scored::of_runs(images, &reference)?, pace))
    };
    println!(
        "\nGuided sampling and ReSTIR at equal time ({} s per run, {RUNS} runs each; \
         efficiency = 1 / (MSE of the final images · seconds); bias/se is Student's t with {} \
         degrees of freedom over runs with seeds of their own, so |t| < 10 is no evidence of \
         bias (P(|t| > 10) ≈ 0.2 % per row); `frame vs IS` compares one frame's error · time, \
         what a real-time renderer shows; before each run IS runs {} s, and `IS pace` is its \
         time per pass then over its time before the IS row's runs: both `vs IS` are taken at \
         that load, which this shared machine moves by tens of per cent)",
        ris_lab::core::num::Num(seconds),
        RUNS - 1,
        ris_lab::core::num::Num(pace_seconds),
    );
    let (is, is_pace) = score(SceneMethod::Is, &is_settings, 0)?;
    println!(
        "{:<26} {:<7} {:<66} {:>11} {:>8} {:>7} {:>7} {:>12} {:>7}",
        "", "method", "settings", "mse", "bias/se", "frames", "vs IS", "frame vs IS", "IS pace"
    );
    let mut ris_best = None;
    let mut best: [Option<(f64, String)>; 2] = [None, None];
    let mut best_frame: Option<(f64, String)> = None;
    for (row, r) in rows(best_m).into_iter().enumerate() {
        let (s, pace) = score(r.method, &r.settings, row as u64 + 1)?;
        // IS's efficiencies, rescaled to the load measured between this row's runs.
        let load = is_pace / pace;
        let vs = s.efficiency_vs(is.efficiency.map(|e| e * load));
        let frame = s.frame_efficiency_vs(is.frame_efficiency.map(|e| e * load));
        let t = s.bias_se.filter(|se| *se > 0.0).map(|se| s.bias / se);
        let label = r.settings.label(r.method);
        let dash = |v: Option<f64>| v.map(|v| format!("{v:.2}×")).unwrap_or_else(|| "-".into());
        println!(
            "{:<26} {:<7} {:<66} {:>11.4e} {:>8} {:>7} {:>7} {:>12} {:>7.2}",
            r.what,
            r.method.name(),
            label,
            s.mse,
            t.map(|t| format!("{t:+.2}")).unwrap_or_else(|| "-".into()),
            s.image.spp,
            dash(vs),
            dash(frame),
            pace / is_pace
        );
        let unbiased = r.method != SceneMethod::Restir || r.settings.reuse.mis.unbiased();
        let slot = match r.method {
            SceneMethod::Ris => {
                ris_best = vs;
                continue;
            }
            SceneMethod::Guided => 0,
            SceneMethod::Restir => 1,
            SceneMethod::Is | SceneMethod::StreamingRis => continue,
        };
        if !unbiased {
            continue;
        }
        if r.method == SceneMethod::Restir
            && let Some(v) = frame
            && best_frame.as_ref().is_none_or(|(b, _)| v > *b)
        {
            best_frame = Some((v, label.clone()));
        }
        if let Some(v) = vs
            && best[slot].as_ref().is_none_or(|(b, _)| v > *b)
        {
            best[slot] = Some((v, label));
        }
    }
    for (name, b) in ["guided sampling", "unbiased ReSTIR"].into_iter().zip(best) {
        if let Some((v, label)) = b {
            let over_ris = ris_best.map(|r| format!("{:.2}×", v / r));
            println!(
                "best {name} / IS, equal time: {v:.2}× (goal ≥ {REUSE_GOAL}); / RIS at M = \
                 {best_m}: {} ({label})",
                over_ris.unwrap_or_else(|| "-".into())
            );
        }
    }
    if let Some((v, label)) = best_frame {
        println!("best unbiased ReSTIR / IS, one frame at equal time per frame: {v:.2}× ({label})");
    }
    Ok(())
}
