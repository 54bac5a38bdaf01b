//! Moving scenes: a frame's still scene is the file's parts moved by hand, its reference is
//! that scene's, and temporal reuse that follows the motion is unbiased with the previous
//! frame's targets in its MIS weights and biased without them.
//!
//! Thresholds: the bias statistic is the mean signed error over runs, pixels and scored
//! frames over its standard error across R independent runs: Student's t with R − 1
//! degrees of freedom (a run's mean averages thousands of correlated pixel values, so it is
//! close to normal). Unbiased modes must stay within the t quantile of α = 2·10⁻⁸ (four such
//! checks: a false failure below 10⁻⁷); a biased mode must fall beyond it.

use statrs::distribution::{ContinuousCDF, StudentsT};

use ris_lab::core::parallel::Control;
use ris_lab::core::scene::animate::{AnimatedMethod, AnimationConfig, animate};
use ris_lab::core::scene::{
    DEFAULT_CONFIDENCE_CAP, MethodSettings, Mis, PerFrame, Reuse, Scene, SceneMethod, Segment,
    Spatial, TemporalMis, reference, with_occluders,
};

/// The two-sided t quantile of α = 2·10⁻⁸ with `runs − 1` degrees of freedom.
fn t_critical(runs: u64) -> f64 {
    StudentsT::new(0.0, 1.0, (runs - 1) as f64)
        .unwrap()
        .inverse_cdf(1.0 - 1e-8)
}

/// swinging-lamp's light at frame t, moved by hand from the file's numbers: rotated by
/// 0.8 · s(t) about its midpoint (0.5, 1), radiance 10 · (1 − 0.65 · s'(t)).
#[test]
fn a_frame_is_the_scene_moved_by_hand() {
    let scene = Scene::builtin("swinging-lamp").unwrap();
    for t in [0u64, 7, 24, 48, 1000] {
        let s = |p: f64| 0.5 * (1.0 - (2.0 * std::f64::consts::PI * t as f64 / p).cos());
        let angle = 0.8 * s(96.0);
        let (sin, cos) = angle.sin_cos();
        let by_hand = Segment::new(
            [0.5 - 0.2 * cos, 1.0 - 0.2 * sin],
            [0.5 + 0.2 * cos, 1.0 + 0.2 * sin],
        );
        let frame = scene.at_frame(t);
        let e = frame.emitters[0];
        for (got, want) in [(e.segment.a, by_hand.a), (e.segment.b, by_hand.b)] {
            assert!(
                (got[0] - want[0]).abs() < 1e-12 && (got[1] - want[1]).abs() < 1e-12,
                "frame {t}: {got:?} vs {want:?}"
            );
        }
        let radiance = 10.0 * (1.0 - 0.65 * s(40.0));
        assert!(
            (e.radiance - radiance).abs() < 1e-12 * radiance,
            "frame {t}"
        );
        assert!(frame.is_still());
        // The frame's reference is its still scene's, and it changes with the frame.
        let r = reference(&frame, 8, &Control::new()).unwrap();
        let mut manual = frame.clone();
        manual.emitters[0].segment = by_hand;
        manual.emitters[0].radiance = radiance;
        let m = reference(&manual, 8, &Control::new()).unwrap();
        for (a, b) in r.iter().zip(&m) {
            assert!(
                (a - b).abs() <= 1e-12 * b.abs().max(1e-300),
                "frame {t}: {a} vs {b}"
            );
        }
    }
    let r0 = reference(&scene.at_frame(0), 8, &Control::new()).unwrap();
    let r48 = reference(&scene.at_frame(48), 8, &Control::new()).unwrap();
    assert_ne!(r0, r48);
}

/// moving-blinds with 200 of its 800 slats (shadow rays four times cheaper; the same louvre
/// sliding, so the same sweeping penumbrae).
fn blinds_200() -> Scene {
    with_occluders(&Scene::builtin("moving-blinds").unwrap(), 200).unwrap()
}

/// ReSTIR with every kind of reuse (spatial 2,8,1, temporal at the cap of 20, visibility
/// reuse, pairwise MIS) and the temporal MIS weights `mis`, animated over `frames` frames of
/// 32 pixels, `runs` runs.
fn restir_bias(scene: &Scene, mis: TemporalMis, frames: u64, runs: u64) -> AnimatedMethod {
    let settings = MethodSettings {
        reuse: Reuse {
            spatial: Some(Spatial {
                k: 2,
                radius: 8,
                iterations: 1,
            }),
            temporal: Some(DEFAULT_CONFIDENCE_CAP),
            temporal_mis: mis,
            visibility: true,
            mis: Mis::Pairwise,
            guide: false,
        },
        ..MethodSettings::default()
    };
    let cfg = AnimationConfig {
        frames,
        per: PerFrame::Samples(1),
        warmup: 8,
        pixels: 32,
        seed: 25,
        runs,
    };
    let rows = [(SceneMethod::Restir, settings)];
    let a = animate(scene, &rows, &cfg, &Control::new(), |_| {}).unwrap();
    a.methods.into_iter().next().unwrap()
}

fn t_of(m: &AnimatedMethod) -> f64 {
    m.bias / m.bias_se.unwrap()
}

/// Temporal reuse of a moving scene with the previous frame's targets in its MIS weights
/// (`prior`, the default) is unbiased on both moving scenes; with the current frame's
/// targets for the previous reservoir (`current`) a lit pixel counts the confidence of
/// samples whose visibility has since changed, and the sweeping penumbrae of moving-blinds
/// come out darker. Measured (32 runs, 40 and 64 frames of 32 pixels): prior t = −0.76 on
/// moving-blinds (200 slats) and −1.48 on swinging-lamp, against ±7.48; current t = −23.3 on
/// moving-blinds. (On swinging-lamp the light's rotation moves the shadow's edges little,
/// and current is within its noise: t = 0.14 over 32 runs of 48 frames.)
#[test]
fn temporal_reuse_follows_the_motion_without_bias() {
    const RUNS: u64 = 32;
    let crit = t_critical(RUNS);
    let blinds = blinds_200();
    let lamp = Scene::builtin("swinging-lamp").unwrap();
    for (scene, frames) in [(&blinds, 40), (&lamp, 64)] {
        let prior = restir_bias(scene, TemporalMis::Prior, frames, RUNS);
        eprintln!(
            "{} prior: t = {:.2} (critical {crit:.2})",
            scene.name,
            t_of(&prior)
        );
        assert!(t_of(&prior).abs() < crit, "{}: {prior:?}", scene.name);
    }
    let current = restir_bias(&blinds, TemporalMis::Current, 40, RUNS);
    eprintln!("{} current: t = {:.2}", blinds.name, t_of(&current));
    assert!(t_of(&current) < -crit, "{current:?}");
}

/// The lesson's moving-scene steps (assets/lesson.toml, after "Reusing reservoirs"): ReSTIR
/// as Play mode renders moving-blinds (the animation reuse, [`Reuse::moving`]: temporal reuse
/// with visibility reuse, no spatial reuse; 256 pixels, one sample per pixel and frame, M = 8)
/// over 120 frames of 8 runs, scored after 16 frames, as
/// `ris-lab scene --scene moving-blinds --frames 120 --method restir --runs 8
/// [--confidence-cap C] [--temporal-mis current]` measures it (the same seeds: these are that
/// command's numbers).
///
/// Measured, and quoted by the steps: with `prior` weights the frame MSE is 57.9 at the cap
/// of 1 and 122.7 at the cap of 20 (lag: samples outlive the lighting they were drawn for),
/// both unbiased (t = 0.08 and 0.12, bias +0.014 ± 0.113 at cap 20); with `current` weights
/// at the cap of 20 the frame MSE is 31.4 but the mean signed error −5.142 ± 0.009, 72 % of
/// the mean exact radiance (7.19 over every eighth scored frame), and at the cap of 1 it is
/// −0.961 ± 0.016 (t = −62, 13 %).
#[test]
fn the_lessons_lag_and_bias_of_moving_reuse_hold() {
    const RUNS: u64 = 8;
    let crit = t_critical(RUNS);
    let blinds = Scene::builtin("moving-blinds").unwrap();
    let reuse = |cap: f64, mis: TemporalMis| MethodSettings {
        reuse: Reuse {
            temporal: Some(cap),
            temporal_mis: mis,
            ..Reuse::moving()
        },
        ..MethodSettings::default()
    };
    let rows = [
        (SceneMethod::Restir, reuse(1.0, TemporalMis::Prior)),
        (SceneMethod::Restir, reuse(20.0, TemporalMis::Prior)),
        (SceneMethod::Restir, reuse(1.0, TemporalMis::Current)),
        (SceneMethod::Restir, reuse(20.0, TemporalMis::Current)),
    ];
    let cfg = AnimationConfig {
        frames: 120,
        per: PerFrame::Samples(1),
        warmup: 16,
        pixels: 256,
        seed: 2005,
        runs: RUNS,
    };
    let a = animate(&blinds, &rows, &cfg, &Control::new(), |_| {}).unwrap();
    let [cap1, cap20, current1, current20] = &a.methods[..] else {
        panic!("{} methods", a.methods.len())
    };
    let named = [
        ("prior, cap 1", cap1),
        ("prior, cap 20", cap20),
        ("current, cap 1", current1),
        ("current, cap 20", current20),
    ];
    for (name, m) in named {
        eprintln!(
            "{name}: frame mse {:.4e}, bias {:+.4e} ± {:.3e}, t = {:.2}",
            m.frame_mse,
            m.bias,
            m.bias_se.unwrap(),
            t_of(m)
        );
    }
    // Lag: a high cap at least doubles the frame MSE, without bias.
    assert!(cap20.frame_mse > 2.0 * cap1.frame_mse, "{cap20:?} {cap1:?}");
    assert!(t_of(cap1).abs() < crit && t_of(cap20).abs() < crit);
    // Current weights: darker, beyond any noise, against the mean exact radiance of the
    // scored frames (every eighth one), at a lower frame MSE than prior's at the same cap.
    let lit: Vec<f64> = (16..120)
        .step_by(8)
        .map(|f| {
            let r = reference(&blinds.at_frame(f), 256, &Control::new()).unwrap();
            r.iter().sum::<f64>() / r.len() as f64
        })
        .collect();
    let mean = lit.iter().sum::<f64>() / lit.len() as f64;
    eprintln!("mean exact radiance {mean:.3}");
    for (current, prior, range) in [
        (current1, cap1, -0.16..-0.11),
        (current20, cap20, -0.75..-0.68),
    ] {
        assert!(t_of(current) < -crit, "{current:?}");
        let relative = current.bias / mean;
        assert!(range.contains(&relative), "{relative}");
        assert!(current.frame_mse < prior.frame_mse);
    }
    // At the cap of 20 the bias is most of the error.
    assert!(current20.bias.powi(2) > 0.8 * current20.frame_mse);
}
