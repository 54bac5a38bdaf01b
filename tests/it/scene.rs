//! Flatland direct lighting: RIS(M = 1) = IS bit for bit, images independent of the threads
//! and of how frames are split into passes, geometry, scene-file errors, the no-occluder
//! variance prediction, time budgets, the error of one frame, and what the guide is for
//! (less error at equal frames). Unbiasedness, pixel by pixel and with the power to see a
//! 1 % error, is `scene_bias.rs`; the equal-time benchmark is `ris-lab bench --scene` (and
//! `ris-lab scene --sweep-m`, `--sweep-occluders`).

use ris_lab::core::CoreError;
use ris_lab::core::parallel::Control;
use ris_lab::core::scene::geometry::geometry;
use ris_lab::core::scene::{
    Emitter, Goal, GuideSettings, MethodSettings, Mis, Prepared, RECEIVER_NORMAL, Renderer, Reuse,
    Scene, SceneImage, SceneMethod, Scored, Segment, Spatial, efficiency, reference, reference_at,
    render,
};
use ris_lab::core::warning::{AbsentReason, Warning};

fn run(
    scene: &Scene,
    method: SceneMethod,
    m: u64,
    spp: u64,
    pixels: usize,
    seed: u64,
) -> SceneImage {
    render_in(
        scene,
        method,
        &MethodSettings::with_m(m),
        Goal::Samples(spp),
        pixels,
        seed,
    )
}

/// `render` with a fresh control, unwrapped.
fn render_in(
    scene: &Scene,
    method: SceneMethod,
    settings: &MethodSettings,
    goal: Goal,
    pixels: usize,
    seed: u64,
) -> SceneImage {
    render(scene, method, settings, goal, pixels, seed, &Control::new()).unwrap()
}

#[test]
fn ris_with_one_candidate_is_importance_sampling() {
    for name in ["penumbra", "many-lights"] {
        let s = Scene::builtin(name).unwrap();
        let is = run(&s, SceneMethod::Is, 1, 300, 32, 5);
        let ris = run(&s, SceneMethod::Ris, 1, 300, 32, 5);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&is.radiance), bits(&ris.radiance), "{name}");
        assert_eq!(bits(&is.variance), bits(&ris.variance), "{name}");
        assert_eq!(is.shadow_tests, ris.shadow_tests);
        assert_eq!(is.occluder_tests, ris.occluder_tests);
        assert_eq!(is.candidates, ris.candidates);
        // A different seed gives a different image.
        let other = run(&s, SceneMethod::Is, 1, 300, 32, 6);
        assert_ne!(bits(&is.radiance), bits(&other.radiance));
    }
}

#[test]
fn images_do_not_depend_on_the_thread_count() {
    let s = Scene::builtin("many-lights").unwrap();
    for method in [SceneMethod::Is, SceneMethod::Ris, SceneMethod::StreamingRis] {
        let on = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| run(&s, method, 4, 100, 100, 9))
        };
        let (a, b) = (on(1), on(2));
        assert_eq!(a.radiance, b.radiance, "{method}");
        assert_eq!(a.variance, b.variance, "{method}");
        assert_eq!(a.occluder_tests, b.occluder_tests, "{method}");
    }
}

#[test]
fn geometry_term_and_visibility() {
    let down = [0.0, -1.0];
    let x = [0.25, 0.0];
    assert_eq!(geometry(x, RECEIVER_NORMAL, [0.25, 0.5], down), 2.0);
    // 45° on both ends at distance √2: G = ½ / √2.
    let g = geometry(x, RECEIVER_NORMAL, [1.25, 1.0], down);
    assert!((g - 0.5 / 2f64.sqrt()).abs() < 1e-15);
    // Below the horizon or seen from the back: nothing.
    assert_eq!(geometry(x, RECEIVER_NORMAL, [1.25, -1.0], [0.0, 1.0]), 0.0);
    assert_eq!(geometry(x, RECEIVER_NORMAL, [0.25, 1.0], [0.0, 1.0]), 0.0);

    let blocker = Segment::new([0.2, 0.5], [0.3, 0.5]);
    assert!(blocker.blocks(x, [0.25, 1.0]));
    assert!(!blocker.blocks(x, [0.8, 1.0]));
    let p = Scene::builtin("penumbra").unwrap();
    // Straight up from the umbra centre the light is hidden; from the floor's left end
    // the ray to the light's left end passes beside the blocker.
    assert!(!p.visible([0.5, 0.0], [0.5, 1.0]));
    assert!(p.visible([0.0, 0.0], [0.3, 1.0]));
    assert!(p.without_occluders().visible([0.5, 0.0], [0.5, 1.0]));
}

#[test]
fn emitters_are_one_sided() {
    let up = Segment::new([0.7, 1.0], [0.3, 1.0]); // emits upwards
    let down = Segment::new([0.3, 1.0], [0.7, 1.0]);
    let e = Emitter {
        segment: down,
        radiance: 1.0,
    };
    assert!(e.faces([0.5, 0.0]) && !e.faces([0.5, 2.0]));
    let mut s = Scene {
        name: "two".into(),
        description: String::new(),
        albedo: 1.0,
        emitters: vec![
            e,
            Emitter {
                segment: Segment::new([0.3, 1.0], [0.3, 2.0]), // vertical, facing +x
                radiance: 5.0,
            },
        ],
        occluders: Vec::new(),
        pixels: 4,
        animation: Default::default(),
        frame: None,
    };
    // The vertical emitter faces the part of the floor right of x = 0.3 only …
    let only_down = {
        let mut t = s.clone();
        t.emitters.truncate(1);
        t
    };
    let left = [0.1, 0.0];
    assert_eq!(reference_at(&s, left), reference_at(&only_down, left));
    assert!(reference_at(&s, [0.6, 0.0]) > reference_at(&only_down, [0.6, 0.0]));
    // … and sampling agrees: left of it the image is that of the down-facing light alone.
    let img = run(&s, SceneMethod::Ris, 4, 2000, 4, 3);
    assert!(
        (img.radiance[0] - reference_at(&s, Scene::pixel_centre(0, 4))).abs()
            < 5.5 * img.std_error[0]
    );
    // An emitter facing away from the whole floor is a scene error.
    s.emitters[0].segment = up;
    let err = s.validate().unwrap_err().to_string();
    assert!(
        err.contains("emitter 1") && err.contains("faces away"),
        "{err}"
    );
}

const GOOD: &str = r#"
name = "ok"
albedo = 0.5

[[emitter]]
a = [0.2, 1.0]
b = [0.8, 1.0]
radiance = 3.0

[[occluder]]
a = [0.4, 0.5]
b = [0.6, 0.5]
"#;

fn error_of(text: &str) -> String {
    match Scene::from_toml(text, "scenes/broken.toml") {
        Err(e @ CoreError::Parameter { .. }) => {
            let s = e.to_string();
            assert!(s.contains("scenes/broken.toml"), "{s}");
            assert!(!s.contains('\n'), "{s}");
            s
        }
        other => panic!("expected an error, got {other:?}"),
    }
}

#[test]
fn invalid_scene_files_are_rejected() {
    Scene::from_toml(GOOD, "t").unwrap();
    let e = error_of(&GOOD.replace("b = [0.6, 0.5]", "b = [0.4, 0.5]"));
    assert!(
        e.contains("occluder 1 (line 10)") && e.contains("zero-length segment"),
        "{e}"
    );
    let e = error_of(&GOOD.replace("a = [0.2, 1.0]", "a = [nan, 1.0]"));
    assert!(
        e.contains("emitter 1 (line 5)") && e.contains("a.x is NaN"),
        "{e}"
    );
    let e = error_of(&GOOD.replace("b = [0.6, 0.5]", "b = [0.6, inf]"));
    assert!(e.contains("occluder 1") && e.contains("b.y is inf"), "{e}");
    let e = error_of(&GOOD.replace("radiance = 3.0", "radiance = -3.0"));
    assert!(
        e.contains("emitter 1") && e.contains("negative radiance -3"),
        "{e}"
    );
    let e = error_of(&GOOD.replace("albedo = 0.5", "albedo = 1.5"));
    assert!(e.contains("albedo 1.5 is outside [0, 1]"), "{e}");
    let e = error_of(&GOOD.replace("b = [0.8, 1.0]", "b = [0.8, 1.0"));
    assert!(e.contains("invalid TOML") && e.contains("line 8"), "{e}");
    let e = error_of(&GOOD.replace("radiance = 3.0", "radiance = 3.0\ncolour = 1"));
    assert!(e.contains("unknown field `colour`"), "{e}");
    let e = error_of(&GOOD.replace("b = [0.8, 1.0]", "b = [0.8]"));
    assert!(e.contains("invalid TOML"), "{e}");
    let e = error_of("name = \"dark\"\nalbedo = 0.5\n");
    assert!(e.contains("no emitters"), "{e}");

    // From disk: the path is named.
    let dir = crate::common::temp_dir("scene");
    let dir = dir.path();
    let path = dir.join("bad.toml");
    std::fs::write(&path, GOOD.replace("radiance = 3.0", "radiance = -1")).unwrap();
    let e = Scene::load(path.to_str().unwrap()).unwrap_err().to_string();
    assert!(e.contains("bad.toml") && e.contains("emitter 1"), "{e}");
    std::fs::write(&path, GOOD).unwrap();
    assert_eq!(Scene::load(path.to_str().unwrap()).unwrap().name, "ok");
    let e = Scene::load("no-such-scene").unwrap_err().to_string();
    assert!(e.contains("penumbra") && e.contains("many-lights"), "{e}");
}

#[test]
fn rows_and_explicit_lists_agree() {
    let rows = r#"
name = "rows"
albedo = 0.5
[[emitter_row]]
a = [0.0, 1.0]
b = [0.1, 1.0]
step = [0.25, 0.0]
count = 4
radiance = 2.0
[[occluder_row]]
a = [0.0, 0.5]
b = [0.05, 0.55]
step = [0.1, 0.0]
count = 10
"#;
    let s = Scene::from_toml(rows, "rows.toml").unwrap();
    let mut explicit = String::from("name = \"rows\"\nalbedo = 0.5\n");
    for e in &s.emitters {
        let sg = e.segment;
        explicit += &format!(
            "[[emitter]]\na = [{:?}, {:?}]\nb = [{:?}, {:?}]\nradiance = 2.0\n",
            sg.a[0], sg.a[1], sg.b[0], sg.b[1]
        );
    }
    for o in &s.occluders {
        explicit += &format!(
            "[[occluder]]\na = [{:?}, {:?}]\nb = [{:?}, {:?}]\n",
            o.a[0], o.a[1], o.b[0], o.b[1]
        );
    }
    assert_eq!(Scene::from_toml(&explicit, "explicit.toml").unwrap(), s);
    assert_eq!((s.emitters.len(), s.occluders.len()), (4, 10));
    let bad = rows.replace("b = [0.05, 0.55]", "b = [0.0, 0.5]");
    let e = Scene::from_toml(&bad, "rows.toml").unwrap_err().to_string();
    assert!(
        e.contains("occluder_row 1 (line 10), segment 1") && e.contains("zero-length"),
        "{e}"
    );
}

/// Without occluders V ≡ 1, so f = g and the RIS estimate (1/M)Σw is the mean of M IS
/// samples: the cost model predicts a per-sample variance of exactly Var_IS / M (and,
/// since a shadow ray is free here, the same efficiency per candidate as IS).
#[test]
fn without_occluders_ris_variance_is_is_over_m() {
    for name in ["penumbra", "many-lights"] {
        let s = Scene::builtin(name).unwrap().without_occluders();
        let is = run(&s, SceneMethod::Is, 1, 4096, 16, 31);
        let ris = run(&s, SceneMethod::Ris, 8, 4096, 16, 32);
        let st = run(&s, SceneMethod::StreamingRis, 8, 4096, 16, 33);
        let (vi, vr, vs) = (is.mean_variance(), ris.mean_variance(), st.mean_variance());
        println!(
            "{name}: Var IS {vi:.4e}, RIS(8) {vr:.4e} ({:.3} × IS/8), streaming {vs:.4e}",
            8.0 * vr / vi
        );
        // Not worse than IS (by a wide margin it is better) …
        assert!(
            vr <= 1.1 * vi && vs <= 1.1 * vi,
            "{name}: {vr} {vs} vs {vi}"
        );
        // … and close to the prediction Var_IS / 8.
        for v in [vr, vs] {
            let ratio = 8.0 * v / vi;
            assert!(
                (0.7..1.4).contains(&ratio),
                "{name}: 8 Var_RIS / Var_IS = {ratio}"
            );
        }
    }
}

#[test]
fn render_for_uses_the_budget() {
    let s = Scene::builtin("penumbra").unwrap();
    let img = render_in(
        &s,
        SceneMethod::Ris,
        &MethodSettings::with_m(4),
        Goal::Seconds(0.2),
        32,
        1,
    );
    // The first pass (one sample per pixel) always completes, and a pass the budget cuts is
    // dropped: the image holds whole passes only. (How many passes fit, and by how much the
    // last one may end after the budget — the work between two of its stop checks, longer
    // on a loaded machine: 0.2015 s once in CI while another build ran — is the machine's:
    // no timing here, `ris-lab bench --scene` measures it.)
    assert!(img.spp >= 1, "{}", img.spp);
    assert!(img.seconds > 0.0, "{}", img.seconds);
    assert_eq!(img.candidates, 4 * 32 * img.spp);
    let r = reference(&s, 32, &Control::new()).unwrap();
    let err = img.mse(&r).unwrap();
    assert!(err > 0.0);
    assert!(efficiency(err, img.seconds).unwrap().is_finite());
}

#[test]
fn a_time_budget_too_short_for_one_sample_per_pixel_is_refused() {
    let s = Scene::builtin("penumbra").unwrap();
    // 256 · 10^6 candidates cannot take a millisecond.
    let settings = MethodSettings::with_m(1_000_000);
    let e = render(
        &s,
        SceneMethod::Ris,
        &settings,
        Goal::Seconds(1e-3),
        256,
        1,
        &Control::new(),
    )
    .unwrap_err();
    let text = e.to_string();
    assert!(matches!(e, CoreError::Parameter { .. }), "{e:?}");
    assert!(
        text.contains("one sample per pixel") && text.contains("M = 10^6"),
        "{text}"
    );
}

/// A scene whose single pixel is millions of emitter–occluder pairs: the reference looks at
/// its control inside the pixel, so an expired deadline (or Ctrl+C) stops it.
#[test]
fn the_reference_stops_inside_a_pixel() {
    let emitter = |k: usize| Emitter {
        segment: Segment::new([k as f64 * 1e-3, 2.0], [k as f64 * 1e-3 + 1e-3, 2.0]),
        radiance: 1.0,
    };
    let s = Scene {
        name: "heavy".into(),
        description: String::new(),
        albedo: 0.5,
        emitters: (0..2000).map(emitter).collect(),
        occluders: (0..2000)
            .map(|k| {
                Segment::new(
                    [-9.0 + k as f64 * 1e-3, 1.0],
                    [-9.0 + k as f64 * 1e-3 + 5e-4, 1.0],
                )
            })
            .collect(),
        pixels: 1,
        animation: Default::default(),
        frame: None,
    };
    let c = Control::new();
    c.set_deadline(Some(std::time::Duration::ZERO));
    assert!(matches!(reference(&s, 1, &c), Err(CoreError::Deadline)));
    c.cancel();
    assert!(matches!(reference(&s, 1, &c), Err(CoreError::Cancelled)));
}

/// Radiance near f64::MAX makes squared errors overflow: the MSE and efficiency are absent
/// and a warning says why.
#[test]
fn an_overflowing_error_is_absent_with_a_warning() {
    let mut s = Scene::builtin("penumbra").unwrap();
    s.emitters[0].radiance = 1e308;
    let reference = reference(&s, 16, &Control::new()).unwrap();
    let img = run(&s, SceneMethod::Is, 1, 4, 16, 1);
    let scored = Scored::new(img, &reference).unwrap();
    assert!(!scored.mse.is_finite());
    assert_eq!(scored.efficiency, None);
    let w = Scored::warnings(&reference, [&scored]);
    assert!(
        w.contains(&Warning::Absent {
            quantity: "the MSE of is".into(),
            reason: AbsentReason::Overflow,
        }),
        "{w:?}"
    );
}

/// A method rendering in frames and what it reads.
#[derive(Debug, Clone, Copy)]
struct Config {
    method: SceneMethod,
    settings: MethodSettings,
}

/// ReSTIR at M = 8 with these reuse settings (a confidence cap of 20 with temporal reuse).
fn reuse(spatial: Option<(u32, u32, u32)>, temporal: bool, visibility: bool, mis: Mis) -> Config {
    let reuse = Reuse {
        spatial: spatial.map(|(k, radius, iterations)| Spatial {
            k,
            radius,
            iterations,
        }),
        temporal: temporal.then_some(20.0),
        visibility,
        mis,
        ..Reuse::default()
    };
    Config {
        method: SceneMethod::Restir,
        settings: MethodSettings {
            m: Some(8),
            reuse,
            ..MethodSettings::default()
        },
    }
}

/// `c` with a guide of `bins` bins per light that also learns a proposal (the method's
/// guide: ReSTIR with `--guide`, or guided sampling when `c` reuses nothing).
fn proposed(c: Config, bins: u32) -> Config {
    guided(c, bins, GuideSettings::default().defensive)
}

/// `c` with a guide of `bins` bins per light that only weighs the targets (the old
/// visibility cache without its proposal).
fn cached(c: Config, bins: u32) -> Config {
    guided(c, bins, 1.0)
}

fn guided(c: Config, bins: u32, defensive: f64) -> Config {
    let mut settings = c.settings;
    settings.guide = GuideSettings {
        bins,
        defensive,
        ..GuideSettings::default()
    };
    settings.reuse.guide = true;
    let method = if settings.reuse.reuses() {
        SceneMethod::Restir
    } else {
        SceneMethod::Guided
    };
    Config { method, settings }
}

/// A ReSTIR image depends on the seed and the number of frames only: not on the threads,
/// nor (up to the rounding of merged means) on how the frames were split into passes.
#[test]
fn restir_images_do_not_depend_on_threads_or_passes() {
    let scene = Scene::builtin("penumbra").unwrap();
    let plain = reuse(Some((3, 8, 2)), true, true, Mis::Pairwise);
    // The cache learns tile by tile in parallel, and its proposal is rebuilt in parallel.
    let learned = proposed(reuse(Some((3, 8, 2)), false, false, Mis::Pairwise), 8);
    for r in [plain, learned] {
        same_with_any_threads_or_passes(&scene, r);
    }
}

fn same_with_any_threads_or_passes(scene: &Scene, c: Config) {
    let settings = MethodSettings {
        m: Some(4),
        ..c.settings
    };
    let one = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| render_in(scene, c.method, &settings, Goal::Samples(6), 40, 5))
    };
    let (a, b) = (one(1), one(3));
    assert_eq!(a.radiance, b.radiance);
    let p = Prepared::new(scene).unwrap();
    let mut split = Renderer::new(p, c.method, &settings, 40, 5).unwrap();
    split.pass(2, &Control::new()).unwrap();
    split.pass(4, &Control::new()).unwrap();
    // The same frame values; only the order of the moment merges differs (rounding).
    for (s, a) in split.image().radiance.iter().zip(&a.radiance) {
        assert!((s - a).abs() <= 1e-12 * a.abs().max(1e-300), "{s} vs {a}");
    }
}

/// One sample per pixel: the frame error is the image's error; more samples: the frame error
/// is each pixel's mean squared deviation of its samples from the reference, which an
/// independent computation from the per-pixel moments reproduces.
#[test]
fn frame_error_is_the_error_of_one_sample() {
    let scene = Scene::builtin("penumbra").unwrap();
    let reference = reference(&scene, 16, &Control::new()).unwrap();
    let one = run(&scene, SceneMethod::Is, 1, 1, 16, 4);
    let s = Scored::new(one, &reference).unwrap();
    assert_eq!(s.frame_mse, s.mse);
    let many = run(&scene, SceneMethod::Ris, 4, 400, 16, 4);
    let s = Scored::new(many.clone(), &reference).unwrap();
    let want: f64 = (0..16)
        .map(|i| {
            let n = 400.0;
            many.variance[i] * (n - 1.0) / n + (many.radiance[i] - reference[i]).powi(2)
        })
        .sum::<f64>()
        / 16.0;
    assert!((s.frame_mse - want).abs() <= 1e-12 * want);
    // One sample's error is far larger than the 400-sample mean's.
    assert!(s.frame_mse > 50.0 * s.mse, "{} vs {}", s.frame_mse, s.mse);
}

/// What the learned proposal is for: on many-lights, after 1024 frames of 4 candidates,
/// the image's error with it is at most 0.7 of the error with the cache alone (measured
/// 0.44). Against the exact reference; a proposal that learns nothing (the power
/// proposal: ratio 1) fails, and so does the wrong density above (ratio 6.3).
#[test]
fn the_learned_proposal_lowers_the_error_at_equal_frames() {
    const FRAMES: u64 = 1024;
    let scene = Scene::builtin("many-lights").unwrap();
    let pixels = 32;
    let reference = reference(&scene, pixels, &Control::new()).unwrap();
    let mse_with = |c: Config| {
        let settings = MethodSettings {
            m: Some(4),
            ..c.settings
        };
        let images: Vec<_> = (0..8)
            .map(|run| {
                let goal = Goal::Samples(FRAMES);
                render_in(&scene, c.method, &settings, goal, pixels, 1300 + run)
            })
            .collect();
        Scored::of_runs(images, &reference).unwrap().mse
    };
    let plain = reuse(None, false, false, Mis::Pairwise);
    let (alone, with) = (mse_with(cached(plain, 16)), mse_with(proposed(plain, 16)));
    eprintln!("mse with the cache alone {alone:.4e}, with its proposal {with:.4e}");
    assert!(with < 0.7 * alone, "{with} vs {alone}");
}

/// What the cache is for: on penumbra (one light, one occluder edge) a pixel learns which
/// part of the light it sees, and after 1024 frames its image's error is at most 0.5 of
/// that of the same rendering without the cache (measured 0.30 … 0.36 over three sets of
/// seeds; 0.44 after 256 frames). Compared against the exact reference over the same
/// frames, so a cache that learns nothing (a constant estimate: ratio 1) fails.
#[test]
fn the_visibility_cache_lowers_the_error_at_equal_frames() {
    const FRAMES: u64 = 1024;
    const BINS: u32 = 16;
    const SEED: u64 = 900;
    let scene = Scene::builtin("penumbra").unwrap();
    let pixels = 64;
    let reference = reference(&scene, pixels, &Control::new()).unwrap();
    let mse_with = |bins: u32| {
        let plain = reuse(None, false, false, Mis::Pairwise);
        let c = if bins > 0 { cached(plain, bins) } else { plain };
        let images: Vec<_> = (0..8)
            .map(|run| {
                let goal = Goal::Samples(FRAMES);
                render_in(&scene, c.method, &c.settings, goal, pixels, SEED + run)
            })
            .collect();
        Scored::of_runs(images, &reference).unwrap().mse
    };
    let (without, with) = (mse_with(0), mse_with(BINS));
    eprintln!("mse without the cache {without:.4e}, with 16 bins {with:.4e}");
    assert!(with < 0.5 * without, "{with} vs {without}");
}
