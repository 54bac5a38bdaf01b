//! `ris-lab bench --scene --frames F`: per frame at equal time per frame on moving-blinds —
//! IS, RIS over M, guided sampling and ReSTIR's settings, every frame's error against its
//! own exact reference, what a real-time renderer is judged by.

use anyhow::Result;
use ris_lab::core::scene::animate::{AnimationConfig, animate, default_warmup};
use ris_lab::core::scene::{
    DEFAULT_CONFIDENCE_CAP, GuideSettings, MethodSettings, Mis, PerFrame, Reuse, Scene,
    SceneMethod, Spatial, TemporalMis,
};

use super::super::DEFAULT_SEED;

/// The goals of issue 25 on moving-blinds, per frame at equal time per frame: the best
/// unbiased ReSTIR over IS, and over RIS at its best M.
const IS_GOAL: f64 = 20.0;
const RIS_GOAL: f64 = 4.0;

/// Independent runs of every row (for the bias and its standard error).
const RUNS: u64 = 2;

/// One row of the sweep.
struct Row {
    what: &'static str,
    method: SceneMethod,
    settings: MethodSettings,
}

fn restir(what: &'static str, reuse: Reuse) -> Row {
    Row {
        what,
        method: SceneMethod::Restir,
        settings: MethodSettings {
            m: Some(8),
            reuse,
            ..MethodSettings::default()
        },
    }
}

/// The rows: IS; RIS over M; guided sampling; ReSTIR over the confidence cap (lag against
/// noise), temporal reuse alone, and the variations of the moving default.
fn rows() -> Vec<Row> {
    let mut rows = vec![Row {
        what: "importance sampling",
        method: SceneMethod::Is,
        settings: MethodSettings::default(),
    }];
    rows.extend(ris_and_guided_rows());
    rows.extend(temporal_rows());
    rows.extend(variation_rows());
    rows
}

/// RIS over M and guided sampling.
fn ris_and_guided_rows() -> Vec<Row> {
    let mut rows = Vec::new();
    for m in [1, 2, 4, 8, 16, 32] {
        rows.push(Row {
            what: "ris",
            method: SceneMethod::Ris,
            settings: MethodSettings::with_m(m),
        });
    }
    for (m, bins) in [(1, 32), (4, 32), (1, 16)] {
        rows.push(Row {
            what: "guided",
            method: SceneMethod::Guided,
            settings: MethodSettings {
                m: Some(m),
                guide: GuideSettings {
                    bins,
                    ..GuideSettings::default()
                },
                ..MethodSettings::default()
            },
        });
    }
    rows
}

/// Spatial reuse of K neighbours within RADIUS pixels, ITERATIONS times.
fn spatial(k: u32, radius: u32, iterations: u32) -> Option<Spatial> {
    Some(Spatial {
        k,
        radius,
        iterations,
    })
}

/// Every kind of reuse at once: spatial 2,8,1, temporal with the course's cap of 20 and the
/// prior frame's targets, visibility reuse, pairwise MIS.
fn full() -> Reuse {
    Reuse {
        spatial: spatial(2, 8, 1),
        temporal: Some(DEFAULT_CONFIDENCE_CAP),
        temporal_mis: TemporalMis::Prior,
        visibility: true,
        mis: Mis::Pairwise,
        guide: false,
    }
}

/// ReSTIR over the confidence cap (lag against noise), with and without spatial reuse, and
/// temporal reuse alone over M, without visibility reuse and with the guide.
fn temporal_rows() -> Vec<Row> {
    let full = full();
    let mut rows = Vec::new();
    for cap in [1.0, 5.0, DEFAULT_CONFIDENCE_CAP, 100.0] {
        let reuse = Reuse {
            temporal: Some(cap),
            ..full
        };
        rows.push(restir("temporal + spatial, cap", reuse));
    }
    let temporal_only = Reuse {
        spatial: None,
        ..full
    };
    for cap in [1.0, 5.0, DEFAULT_CONFIDENCE_CAP, 100.0] {
        let reuse = Reuse {
            temporal: Some(cap),
            ..temporal_only
        };
        rows.push(restir("temporal only, cap", reuse));
    }
    for m in [2, 4, 16] {
        let mut row = restir("temporal only, M", temporal_only);
        row.settings.m = Some(m);
        rows.push(row);
    }
    let no_visibility = Reuse {
        visibility: false,
        ..temporal_only
    };
    rows.push(restir("temporal only, no vis.", no_visibility));
    for m in [1, 4] {
        let with_guide = Reuse {
            guide: true,
            ..temporal_only
        };
        let mut row = restir("temporal only + guide", with_guide);
        row.settings.m = Some(m);
        rows.push(row);
    }
    rows
}

/// Every kind of reuse with one thing changed: spatial reuse, visibility reuse, the MIS
/// weights (also the biased temporal ones) and the guide; and the moving default.
fn variation_rows() -> Vec<Row> {
    let full = full();
    let with = |what, reuse| restir(what, reuse);
    let mut rows = vec![
        with(
            "spatial only",
            Reuse {
                temporal: None,
                ..full
            },
        ),
        with(
            "no visibility reuse",
            Reuse {
                visibility: false,
                ..full
            },
        ),
        with(
            "spatial 4,8,1",
            Reuse {
                spatial: spatial(4, 8, 1),
                ..full
            },
        ),
        with(
            "spatial 2,16,2",
            Reuse {
                spatial: spatial(2, 16, 2),
                ..full
            },
        ),
        with(
            "balance",
            Reuse {
                mis: Mis::Balance,
                ..full
            },
        ),
    ];
    for mis in [TemporalMis::Current, TemporalMis::Uniform] {
        let reuse = Reuse {
            temporal_mis: mis,
            ..full
        };
        rows.push(restir("temporal mis (biased)", reuse));
    }
    let mut guide = restir(
        "with the guide",
        Reuse {
            guide: true,
            ..full
        },
    );
    guide.settings.m = Some(4);
    rows.push(guide);
    let moving = MethodSettings {
        reuse: Reuse::moving(),
        ..MethodSettings::default()
    };
    rows.push(Row {
        what: "the moving default",
        method: SceneMethod::Restir,
        settings: moving,
    });
    rows
}

/// Runs the sweep over `frames` frames, each method given `budget_ms` per frame.
pub(super) fn moving_bench(frames: u64, budget_ms: f64) -> Result<()> {
    let scene = Scene::builtin("moving-blinds")?;
    let cfg = AnimationConfig {
        frames,
        per: PerFrame::Seconds(budget_ms / 1e3),
        warmup: default_warmup(frames),
        pixels: scene.pixels,
        seed: DEFAULT_SEED,
        runs: RUNS,
    };
    let rows = rows();
    let techniques: Vec<_> = rows.iter().map(|r| (r.method, r.settings)).collect();
    println!(
        "ris-lab bench --scene --frames {frames}: moving-blinds, {} pixels, equal time per frame \
         {budget_ms} ms (each method renders as many samples per pixel as fit, at least one), \
         {RUNS} runs; scores over frames {}…{} against each frame's exact reference; \
         efficiency = 1 / (frame MSE · frame seconds); bias/se is Student's t with {} degrees \
         of freedom",
        cfg.pixels,
        cfg.warmup,
        frames - 1,
        RUNS - 1
    );
    let control = super::super::control();
    let bar = super::super::progress::Bar::new(frames, "frames", "moving bench".into());
    let a = animate(&scene, &techniques, &cfg, &control, |f| bar.set(f + 1))?;
    drop(bar);
    let base = a.methods[0].frame_efficiency;
    let ris_best = a
        .methods
        .iter()
        .filter(|m| m.method == SceneMethod::Ris)
        .filter_map(|m| m.frame_efficiency_vs(base).map(|v| (v, m.m)))
        .max_by(|x, y| x.0.total_cmp(&y.0));
    println!(
        "{:<26} {:<7} {:<62} {:>8} {:>11} {:>8} {:>10} {:>8} {:>8}",
        "", "method", "settings", "spp/frm", "frame mse", "bias/se", "frame ms", "vs IS", "vs RIS"
    );
    let mut best: Option<(f64, String)> = None;
    for (row, m) in rows.iter().zip(&a.methods) {
        let scored = &m.frames[cfg.warmup as usize..];
        let spp = scored.iter().map(|f| f.spp).sum::<f64>() / scored.len().max(1) as f64;
        let vs = m.frame_efficiency_vs(base);
        let vs_ris = vs.zip(ris_best).map(|(v, (r, _))| v / r);
        let t = m.bias_se.filter(|se| *se > 0.0).map(|se| m.bias / se);
        let label = m.settings.label(m.method);
        let dash = |v: Option<f64>| v.map(|v| format!("{v:.2}×")).unwrap_or_else(|| "-".into());
        println!(
            "{:<26} {:<7} {:<62} {:>8.1} {:>11.4e} {:>8} {:>10.3} {:>8} {:>8}",
            row.what,
            m.method.name(),
            label,
            spp,
            m.frame_mse,
            t.map(|t| format!("{t:+.2}")).unwrap_or_else(|| "-".into()),
            m.frame_seconds * 1e3,
            dash(vs),
            dash(vs_ris)
        );
        let unbiased = m.settings.reuse.unbiased();
        if m.method == SceneMethod::Restir
            && unbiased
            && let Some(v) = vs
            && best.as_ref().is_none_or(|(b, _)| v > *b)
        {
            best = Some((v, label));
        }
    }
    if let (Some((v, label)), Some((r, best_m))) = (best, ris_best) {
        println!(
            "best unbiased ReSTIR per frame / IS: {v:.2}× (goal ≥ {IS_GOAL}); / RIS at its best \
             M = {best_m} ({r:.2}× IS): {:.2}× (goal ≥ {RIS_GOAL}) ({label})",
            v / r
        );
    }
    Ok(())
}
