//! UI tests of the desktop app, driven through egui_kittest (AccessKit queries, simulated
//! input) and rendered offscreen with wgpu for snapshots and export.
//!
//! Tests that render need a wgpu adapter (Mesa's lavapipe on a machine without a GPU).
//! Outside CI they skip with a printed reason when there is none; with
//! `RIS_LAB_REQUIRE_GPU_TESTS=1` (set by `.ci/run`) a missing adapter fails them.

use std::time::Duration;

use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use ris_lab::app::RisLabApp;
use ris_lab::app::figure1::FigureEstimate;
use ris_lab::app::headless;
use ris_lab::app::settings::Settings;
use ris_lab::app::{AppSettings, ViewKind};
use ris_lab::core::Presets;
use ris_lab::core::parallel::Control;
use ris_lab::core::scene::{Scene, reference};

use crate::common;

mod boxes;
mod fit;
mod scene;

/// How long a test waits for the app's background work before it calls it hung: a bound on
/// a hang, not a timing assertion (a GIF export took 124 s on the shared 2-core machine
/// while other builds ran).
const WAIT: Duration = Duration::from_secs(600);

/// Asserts that `path` is a PNG of `w`×`h` pixels, then removes it.
fn assert_png_size(path: &std::path::Path, w: u32, h: u32) {
    let img = image::open(path).unwrap();
    assert_eq!((img.width(), img.height()), (w, h));
    std::fs::remove_file(path).unwrap();
}

fn settings(preset: &str, n: u64) -> AppSettings {
    let mut s = AppSettings::default();
    let presets = Presets::builtin().unwrap();
    s.apply_preset(presets.get(preset).unwrap());
    s.n = n;
    s.views.figure.n = n;
    s.views.integrate.n = n;
    s.reproducible_display = true;
    s.dark = false;
    s
}

/// A harness without a renderer (logic and AccessKit only).
fn logic_harness(s: AppSettings) -> Harness<'static, RisLabApp> {
    Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .build_eframe(move |cc| RisLabApp::with_settings(s, &cc.egui_ctx))
}

/// Runs frames until the worker has finished the job for the current parameters.
fn settle(h: &mut Harness<'static, RisLabApp>) {
    h.step();
    h.state_mut().wait_for_worker(WAIT);
    h.run_steps(3);
}

/// A harness with the wgpu renderer, or None (with the reason printed) when no adapter
/// exists and the environment does not require one.
fn render_harness(s: AppSettings, w: f32, h: f32) -> Option<Harness<'static, RisLabApp>> {
    let rs = adapter()?;
    Some(
        Harness::builder()
            .with_theme(egui::Theme::Light)
            .with_size(egui::vec2(w, h))
            .with_pixels_per_point(1.0)
            .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(rs))
            .build_eframe(move |cc| RisLabApp::with_settings(s, &cc.egui_ctx)),
    )
}

/// A wgpu render state; without one (and without RIS_LAB_REQUIRE_GPU_TESTS) the rendering
/// tests skip with the reason printed.
fn adapter() -> Option<egui_wgpu::RenderState> {
    match headless::render_state() {
        Ok(rs) => Some(rs),
        Err(e) => {
            assert!(
                std::env::var_os("RIS_LAB_REQUIRE_GPU_TESTS").is_none(),
                "RIS_LAB_REQUIRE_GPU_TESTS is set but there is no wgpu adapter: {e}"
            );
            eprintln!("skipping a rendering test: {e}");
            None
        }
    }
}

fn have_adapter() -> bool {
    adapter().is_some()
}

#[test]
fn starts_on_every_preset() {
    for p in Presets::builtin().unwrap().all() {
        let mut h = logic_harness(settings(&p.name, 20_000));
        settle(&mut h);
        let app = h.state();
        assert_eq!(app.shown_status().error, None, "preset {}", p.name);
        let d = app
            .views
            .distribution
            .result
            .as_ref()
            .unwrap_or_else(|| panic!("no result for {}", p.name));
        assert_eq!(d.sample.n_done, 20_000);
        assert!(d.exact.is_some());
    }
}

#[test]
fn moving_the_m_slider_changes_the_histogram() {
    let mut h = logic_harness(settings("egsr2005-fig1", 50_000));
    settle(&mut h);
    let before = h
        .state()
        .views
        .distribution
        .result
        .as_ref()
        .unwrap()
        .sample
        .hist
        .clone();
    h.get_by_role_and_label(Role::Slider, "M")
        .set_value_accesskit(64.0);
    settle(&mut h);
    let app = h.state();
    assert_eq!(app.settings.m, 64);
    let after = &app.views.distribution.result.as_ref().unwrap().sample;
    assert_eq!(after.config.m, 64);
    assert_ne!(
        &after.hist, &before,
        "the plotted histogram must change with M"
    );
    // At M = 64 the output is close to g: its first peak bin holds more than at M = 8.
    let peak = |hist: &ris_lab::core::density::Histogram| hist.counts()[10];
    assert!(peak(&after.hist) > peak(&before));
}

/// Values beyond a slider's range (typed in "M exactly", from a preset or `ris-lab export`)
/// are kept, not pulled back into the slider's range: M = 3·10⁶ is sampled at 3·10⁶, and the
/// scene's spp and pixels beyond their sliders stay as set.
#[test]
fn sliders_keep_values_beyond_their_range() {
    let mut s = settings("egsr2005-fig1", 200);
    s.m = 3_000_000;
    s.views.integrate.n = 500;
    s.views.scene.spp = 10_000;
    s.views.scene.pixels = 2048;
    s.views.scene.m = 512;
    let mut h = logic_harness(s);
    settle(&mut h);
    let app = h.state();
    assert_eq!(app.settings.m, 3_000_000);
    assert_eq!(app.settings.n, 200);
    let d = app.views.distribution.result.as_ref().unwrap();
    assert_eq!((d.sample.config.m, d.sample.config.n), (3_000_000, 200));
    for view in [ViewKind::Integrate, ViewKind::Scene] {
        h.state_mut().worker_cancel();
        h.state_mut().settings.view = view;
        h.run_steps(3);
    }
    h.state_mut().worker_cancel();
    let s = &h.state().settings;
    assert_eq!(s.views.integrate.n, 500);
    assert_eq!(
        (s.views.scene.spp, s.views.scene.pixels, s.views.scene.m),
        (10_000, 2048, 512)
    );
}

#[test]
fn invalid_expression_shows_error_and_starts_no_job() {
    let mut h = logic_harness(settings("egsr2005-fig1", 20_000));
    settle(&mut h);
    let generation = h.state().generation();
    let shown = h
        .state()
        .views
        .distribution
        .result
        .as_ref()
        .unwrap()
        .sample
        .config;
    h.get_by_role_and_label(Role::TextInput, "Target g(x) ≥ 0")
        .set_text_value_accesskit("cos(x) + sin(6*x");
    h.run_steps(3);
    let app = h.state();
    assert_eq!(app.settings.target, "cos(x) + sin(6*x");
    assert_eq!(
        app.generation(),
        generation,
        "no job may start for an invalid expression"
    );
    let err = app.shown_status().error.clone().unwrap_or_default();
    assert!(err.contains("cannot parse"), "{err}");
    // The error is on screen (under the box) and the last valid result stays visible.
    assert!(h.query_all_by_label_contains("expected `)`").count() >= 1);
    assert_eq!(
        h.state()
            .views
            .distribution
            .result
            .as_ref()
            .unwrap()
            .sample
            .config,
        shown
    );
    // A negative target is flagged with its x and starts nothing either.
    h.get_by_role_and_label(Role::TextInput, "Target g(x) ≥ 0")
        .set_text_value_accesskit("x - 1");
    h.run_steps(3);
    assert_eq!(h.state().generation(), generation);
    assert!(
        h.state()
            .status
            .error
            .clone()
            .unwrap_or_default()
            .contains("at x = 0")
    );
}

#[test]
fn a_burst_of_200_changes_ends_with_the_last() {
    let mut h = logic_harness(settings("egsr2005-fig1", 200_000));
    h.step();
    for i in 0..200u64 {
        h.state_mut().settings.m = 1 + (i * 37) % 500;
        h.step();
    }
    let last_m = 1 + (199 * 37) % 500;
    settle(&mut h);
    let d = &h.state().views.distribution.result.as_ref().unwrap().sample;
    assert_eq!(d.config.m, last_m);
    assert_eq!(d.n_done, 200_000);
    assert!(!h.state().is_busy());
}

#[test]
fn export_writes_a_png_of_the_requested_size() {
    if !have_adapter() {
        return;
    }
    let dir = common::temp_dir("export");
    let out = dir.path().join("out.png");
    let mut s = settings("egsr2005-fig1", 20_000);
    s.view = ViewKind::Figure1;
    headless::export_png(s, 640, 400, WAIT, &out, &Control::new()).unwrap();
    assert_png_size(&out, 640, 400);
}

fn snapshot_view(name: &str, mut s: AppSettings) {
    s.view = match name {
        "distribution" => ViewKind::Distribution,
        "integrate" => ViewKind::Integrate,
        _ => ViewKind::Figure1,
    };
    let Some(mut h) = render_harness(s, 1280.0, 800.0) else {
        return;
    };
    settle(&mut h);
    assert_eq!(h.state().shown_status().error, None);
    h.snapshot(name);
}

#[test]
fn snapshot_distribution() {
    let mut s = settings("egsr2005-fig1", 100_000);
    s.views.distribution.show_kde = true;
    snapshot_view("distribution", s);
}

#[test]
fn snapshot_figure1_exact() {
    snapshot_view("figure1_exact", settings("egsr2005-fig1", 100_000));
}

#[test]
fn snapshot_figure1_paper_kde() {
    let mut s = settings("egsr2005-fig1", 100_000);
    s.views.figure.estimate = FigureEstimate::Kde;
    snapshot_view("figure1_kde", s);
}

#[test]
fn snapshot_integrate() {
    snapshot_view("integrate", settings("x2sinx", 10_000));
}

/// The trade-off view draws measured timings, which differ run to run; its snapshot uses a
/// fixed measurement so that only the drawing is compared.
fn fixed_tradeoff() -> ris_lab::core::tradeoff::Tradeoff {
    use ris_lab::core::estimators::Estimator;
    use ris_lab::core::tradeoff::{Point, Tradeoff};
    let (t_x, t_y, a, b) = (2.0e-8, 4.0e-7, 0.5, 0.65);
    let point = |estimator, m: u64, v: f64, s: f64, tv: Option<f64>| Point {
        estimator,
        m,
        n: 1 << 20,
        estimate: 2.4694,
        std_error: (v / (1u64 << 20) as f64).sqrt(),
        variance_per_sample: v,
        seconds_per_sample: s,
        efficiency: Some(1.0 / (v * s)),
        tv_to_target: tv,
        kl_to_target: tv.map(|t| t * t),
        null_samples: 0,
    };
    let sweep = [1u64, 2, 4, 8, 16, 32, 64, 128]
        .iter()
        .map(|&m| {
            let mf = m as f64;
            point(
                Estimator::Ris,
                m,
                a + b / mf,
                t_y + mf * t_x,
                Some(0.08 / mf),
            )
        })
        .collect();
    Tradeoff {
        sweep,
        baselines: vec![
            point(Estimator::Uniform, 1, 5.65, 1.2e-8, None),
            point(Estimator::Is, 1, 1.13, 2.9e-8, None),
        ],
        t_x: Some(t_x),
        t_y: Some(t_y),
        a: Some(a),
        b: Some(b),
        predicted_optimal_m: Some((b * t_y / (a * t_x)).sqrt()),
        measured_optimal_m: Some(4),
        answers: Vec::new(),
        warnings: Vec::new(),
        wall_seconds: 1.0,
        distance_seconds: 0.1,
    }
}

#[test]
fn snapshot_tradeoff() {
    let rs = match headless::render_state() {
        Ok(rs) => rs,
        Err(e) => {
            assert!(
                std::env::var_os("RIS_LAB_REQUIRE_GPU_TESTS").is_none(),
                "{e}"
            );
            eprintln!("skipping: {e}");
            return;
        }
    };
    let t = fixed_tradeoff();
    let mut s = settings("x2sinx", 10_000);
    s.view = ViewKind::Tradeoff;
    let mut h = Harness::builder()
        .with_theme(egui::Theme::Light)
        .with_size(egui::vec2(1000.0, 700.0))
        .with_pixels_per_point(1.0)
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(rs))
        .build_ui(move |ui| {
            ui.ctx().set_theme(egui::Theme::Light);
            egui::CentralPanel::default().show(ui, |ui| {
                ris_lab::app::tradeoff::show(ui, &mut s.views.tradeoff, Some(&t));
            });
        });
    h.run_steps(4);
    h.snapshot("tradeoff");
}

/// An in-memory eframe storage.
#[derive(Default)]
struct MemoryStorage(std::collections::HashMap<String, String>);

impl eframe::Storage for MemoryStorage {
    fn get_string(&self, key: &str) -> Option<String> {
        self.0.get(key).cloned()
    }
    fn set_string(&mut self, key: &str, value: String) {
        self.0.insert(key.to_string(), value);
    }
    fn remove_string(&mut self, key: &str) {
        self.0.remove(key);
    }
    fn flush(&mut self) {}
}

#[test]
fn settings_persist_and_a_corrupt_state_falls_back_to_defaults() {
    use eframe::Storage;
    use ris_lab::app::{STORAGE_KEY, load_settings};
    let mut store = MemoryStorage::default();
    let s = AppSettings {
        shared: Settings {
            m: 321,
            target: "x^2".into(),
            ..Settings::default()
        },
        ..AppSettings::default()
    };
    eframe::set_value(&mut store, STORAGE_KEY, &s);
    let back = load_settings(Some(&store));
    assert_eq!((back.m, back.target.as_str()), (321, "x^2"));
    store.set_string(STORAGE_KEY, "(m: \"not a number\", garbage".into());
    assert_eq!(load_settings(Some(&store)), AppSettings::default());
    assert_eq!(load_settings(None), AppSettings::default());
}

/// A state saved by a version before the view's settings moved out of the shared ones (one
/// flat record, under the old key) loads whole: the shared options, the view shown and the
/// views' own options; options it did not have take their defaults. A state under the
/// current key wins over it, and a corrupt old one falls back to the defaults.
#[test]
fn a_state_saved_by_the_previous_version_still_loads() {
    use eframe::Storage;
    use ris_lab::app::{LEGACY_STORAGE_KEY, STORAGE_KEY, load_settings};
    let mut store = MemoryStorage::default();
    store.set_string(
        LEGACY_STORAGE_KEY,
        "(preset: \"my-own\", m: 5, n: 3000, seed: 17, method: Streaming, view: Scene, \
         dark: false, views: (scene: (scene: \"penumbra\", spp: 7, restir: true), \
         figure: (reflect: true, m_values: \"1, 4\"), explainer: (speed: 3.0), \
         tradeoff: (budget: 5.0, target_error: 0.0)), \
         presentation: (on: true, zoom: 2.0), panel_hidden: true, export_dir: \"/tmp/x\")"
            .into(),
    );
    let back = load_settings(Some(&store));
    let d = AppSettings::default();
    assert_eq!(
        (back.preset.as_str(), back.m, back.n, back.seed, back.dark),
        ("my-own", 5, 3000, 17, false)
    );
    assert_eq!(back.method, ris_lab::core::sir::Method::Streaming);
    assert_eq!(back.view, ViewKind::Scene);
    assert!(back.presentation.on && back.panel_hidden);
    assert_eq!(
        (back.presentation.zoom, back.export_dir.as_str()),
        (2.0, "/tmp/x")
    );
    let sc = &back.views.scene;
    assert_eq!((sc.scene.as_str(), sc.spp), ("penumbra", 7));
    assert_eq!(sc.pixels, d.views.scene.pixels);
    assert!(back.views.figure.reflect);
    assert_eq!(back.views.figure.m_values, "1, 4");
    assert_eq!(back.views.explainer.speed, 3.0);
    // The trade-off's budget and error goal were numbers, 0 for not asked.
    let t = &back.views.tradeoff;
    assert_eq!((t.budget, t.target_error), (Some(5.0), None));
    assert_eq!(back.views.integrate, d.views.integrate);
    assert_eq!(back.target, d.target);
    // Saved again, it is under the current key, which is read first.
    let mut again = back.clone();
    again.m = 6;
    again.views.tradeoff.budget = None;
    again.save(&mut store);
    assert_eq!(load_settings(Some(&store)), again);
    // A corrupt old state: the defaults, without an error.
    store.remove_string(STORAGE_KEY);
    store.set_string(LEGACY_STORAGE_KEY, "(m: 5, view: NoSuchView".into());
    assert_eq!(load_settings(Some(&store)), d);
}

/// The proposal is saved as its text; settings saved before it was typed (its kind and the
/// texts of the side panel's boxes) still load, with the parameters they held.
#[test]
fn saved_proposals_load_in_the_old_and_the_new_form() {
    use eframe::Storage;
    use ris_lab::app::{LEGACY_STORAGE_KEY, STORAGE_KEY, load_settings};
    use ris_lab::core::ProposalSpec;
    let mut store = MemoryStorage::default();
    let s = AppSettings {
        shared: Settings {
            m: 77,
            proposal: "mix:1*gauss:pi/4,1e-300, 2*uniform".parse().unwrap(),
            ..Settings::default()
        },
        ..AppSettings::default()
    };
    eframe::set_value(&mut store, STORAGE_KEY, &s);
    let saved = store.get_string(STORAGE_KEY).unwrap();
    assert!(
        saved.contains("\"mix:1*gauss:0.7853981633974483,1e-300, 2*uniform\""),
        "{saved}"
    );
    assert_eq!(load_settings(Some(&store)), s);
    let old = |proposal: &str| format!("(m: 9, proposal: {proposal}, seed: 4)");
    for (saved, want) in [
        (
            "(kind: Gauss, lo: \"0\", hi: \"1\", mu: \"0.25\", sigma: \"pi/100\", expr: \"1+x\", \
             mix: \"0.5*uniform\")",
            ProposalSpec::Gauss {
                mu: 0.25,
                sigma: std::f64::consts::PI / 100.0,
            },
        ),
        (
            "(kind: UniformSub, lo: \" 0.1\", hi: \"0.6\")",
            ProposalSpec::UniformOn { lo: 0.1, hi: 0.6 },
        ),
        (
            "(kind: Mix, mix: \"1*linear, 3*expr:x^2\")",
            ProposalSpec::Mix(vec![
                (1.0, ProposalSpec::Linear),
                (3.0, ProposalSpec::Expr("x^2".into())),
            ]),
        ),
        (
            "(kind: Expr, expr: \"sin(\")",
            ProposalSpec::Expr("sin(".into()),
        ),
        // A half-typed number loads as the uniform proposal, the rest as saved.
        (
            "(kind: Gauss, mu: \"0.5\", sigma: \"(0.2\")",
            ProposalSpec::Uniform,
        ),
        ("\"linear\"", ProposalSpec::Linear),
    ] {
        // Settings that old were saved by a version that stored them flat.
        store.remove_string(STORAGE_KEY);
        store.set_string(LEGACY_STORAGE_KEY, old(saved));
        let back = load_settings(Some(&store));
        assert_eq!((back.m, back.seed), (9, 4), "{saved}");
        assert_eq!(back.proposal, want, "{saved}");
    }
}

#[test]
fn save_plot_writes_a_png_and_a_bad_folder_is_reported() {
    let dir = common::temp_dir("shots");
    let dir = dir.path();
    let mut s = settings("egsr2005-fig1", 20_000);
    s.export_dir = dir.display().to_string();
    let Some(mut h) = render_harness(s, 1280.0, 800.0) else {
        return;
    };
    settle(&mut h);
    h.get_by_label("Save plot").click();
    // The screenshot arrives a frame later; saving happens on a thread.
    for _ in 0..200 {
        h.step();
        if h.state().status.message.is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let msg = h.state().status.message.clone().unwrap_or_default();
    assert!(msg.starts_with("saved "), "{msg}");
    let pngs: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().extension().is_some_and(|x| x == "png"))
        .collect();
    assert_eq!(pngs.len(), 1);
    let img = image::open(pngs[0].path()).unwrap();
    assert!(
        img.width() > 300 && img.width() < 1280,
        "cropped to the plot: {}",
        img.width()
    );
    // An export folder that does not exist: the failure is shown, not swallowed.
    h.state_mut().settings.export_dir = dir.join("missing").display().to_string();
    h.state_mut().status.message = None;
    h.get_by_label("Save CSV").click();
    h.step();
    let msg = h.state().status.message.clone().unwrap_or_default();
    assert!(msg.starts_with("could not save"), "{msg}");
}

fn explainer_settings(preset: &str, m: u64) -> AppSettings {
    let mut s = settings(preset, 20_000);
    s.view = ViewKind::Explainer;
    s.m = m;
    s
}

#[test]
fn next_draw_adds_exactly_one_sample_to_the_explainer_histogram() {
    let mut h = logic_harness(explainer_settings("egsr2005-fig1", 8));
    h.run_steps(2);
    assert_eq!(
        h.state().views.explainer.state.explainer().unwrap().draws(),
        0
    );
    for k in 1..=3u64 {
        h.get_by_role_and_label(Role::Button, "Next draw").click();
        h.run_steps(2);
        let ex = h.state().views.explainer.state.explainer().unwrap();
        assert_eq!(ex.draws(), k);
        assert_eq!(ex.histogram().total() + ex.null_draws(), k);
    }
    assert_eq!(h.state().shown_status().error, None);
}

#[test]
fn the_explainer_selects_what_the_core_selects_for_the_seed() {
    use ris_lab::core::sampling::rng::chunk_rng;
    use ris_lab::core::sir::{Method, Scratch, Sir};
    for method in [Method::Batch, Method::Streaming] {
        let mut s = explainer_settings("egsr2005-fig1", 8);
        s.seed = 4242;
        s.method = method;
        let mut h = logic_harness(s);
        h.run_steps(2);
        let problem = h.state().problem().clone().unwrap();
        let sir = Sir::new(&problem.target, &problem.proposal, 8).unwrap();
        let mut rng = chunk_rng(4242, 0);
        let mut scratch = Scratch::default();
        for _ in 0..5 {
            h.get_by_role_and_label(Role::Button, "Next draw").click();
            h.run_steps(2);
            let core = sir.draw(method, &mut rng, &mut scratch).unwrap();
            let ex = h.state().views.explainer.state.explainer().unwrap();
            let d = ex.last().unwrap();
            assert_eq!(d.y(), core.y, "{method:?} draw {}", d.index);
            assert!((d.mean_weight() - core.mean_weight).abs() <= 1e-12 * core.mean_weight);
        }
    }
}

#[test]
fn streaming_steps_show_the_reservoir() {
    let mut s = explainer_settings("egsr2005-fig1", 4);
    s.method = ris_lab::core::sir::Method::Streaming;
    let mut h = logic_harness(s);
    h.run_steps(2);
    h.get_by_role_and_label(Role::Button, "Next candidate")
        .click();
    h.run_steps(2);
    assert_eq!(
        h.state()
            .views
            .explainer
            .state
            .explainer()
            .unwrap()
            .revealed(),
        1
    );
    assert!(
        h.query_all_by_label_contains("replace with probability")
            .count()
            >= 1
    );
    for _ in 0..3 {
        h.key_press(egui::Key::Comma);
        h.run_steps(1);
    }
    let ex = h.state().views.explainer.state.explainer().unwrap();
    assert_eq!((ex.revealed(), ex.draws()), (4, 1));
    assert!(
        h.query_all_by_label_contains("RIS estimate of this draw")
            .count()
            >= 1
    );
}

#[test]
fn play_makes_draws_and_pause_stops_them() {
    let mut s = explainer_settings("egsr2005-fig1", 8);
    s.views.explainer.speed = 1000.0;
    let mut h = logic_harness(s);
    h.run_steps(2);
    h.key_press(egui::Key::Space);
    for _ in 0..20 {
        h.step();
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(h.state().views.explainer.state.playing);
    let drawn = h.state().views.explainer.state.explainer().unwrap().draws();
    assert!(drawn > 10, "{drawn} draws at 1000/s in about 100 ms");
    h.get_by_role_and_label(Role::Button, "Pause").click();
    h.run_steps(2);
    let stopped = h.state().views.explainer.state.explainer().unwrap().draws();
    h.run_steps(5);
    assert_eq!(
        h.state().views.explainer.state.explainer().unwrap().draws(),
        stopped
    );
}

#[test]
fn keyboard_shortcuts_do_what_the_overlay_says() {
    use egui::Key;
    let mut h = logic_harness(settings("egsr2005-fig1", 20_000));
    h.run_steps(2);
    assert_eq!(h.state().settings.m, 8);
    h.key_press(Key::ArrowRight);
    h.run_steps(1);
    assert_eq!(h.state().settings.m, 16, "Right doubles M");
    h.key_press(Key::ArrowLeft);
    h.key_press(Key::ArrowLeft);
    h.run_steps(1);
    assert_eq!(h.state().settings.m, 4, "Left halves M");
    for _ in 0..5 {
        h.key_press(Key::ArrowLeft);
    }
    h.run_steps(1);
    assert_eq!(h.state().settings.m, 1, "M stays at least 1");
    h.key_press(Key::ArrowUp);
    h.run_steps(1);
    assert_eq!(h.state().settings.n, 200_000, "Up multiplies N by 10");
    h.key_press(Key::ArrowDown);
    h.run_steps(1);
    assert_eq!(h.state().settings.n, 20_000);
    let seed = h.state().settings.seed;
    h.key_press(Key::R);
    h.run_steps(1);
    assert_ne!(h.state().settings.seed, seed, "R reseeds");
    for (k, key) in [Key::Num1, Key::Num2, Key::Num3, Key::Num4, Key::Num5]
        .into_iter()
        .enumerate()
    {
        h.key_press(key);
        h.run_steps(1);
        assert_eq!(h.state().settings.view, ViewKind::ALL[k]);
    }
    h.key_press(Key::H);
    h.run_steps(1);
    assert!(h.state().settings.panel_hidden, "H collapses the panel");
    assert!(h.query_by_label("Target g(x) ≥ 0").is_none());
    h.key_press(Key::H);
    h.run_steps(1);
    assert!(!h.state().settings.panel_hidden);
    h.key_press_modifiers(egui::Modifiers::SHIFT, Key::Questionmark);
    h.run_steps(1);
    assert!(h.state().show_shortcuts);
    assert!(h.query_all_by_label_contains("halve / double M").count() >= 1);
    h.key_press(Key::Escape);
    h.run_steps(1);
    assert!(!h.state().show_shortcuts);
    // Typing in a box is typing, not a shortcut.
    h.key_press(Key::Num1);
    h.run_steps(1);
    let m = h.state().settings.m;
    h.get_by_role_and_label(Role::TextInput, "Target g(x) ≥ 0")
        .click();
    h.run_steps(2);
    assert!(h.ctx.text_edit_focused(), "the box has the keyboard");
    let target = h.state().settings.target.clone();
    h.key_press(Key::Num3);
    h.get_by_role_and_label(Role::TextInput, "Target g(x) ≥ 0")
        .type_text("3");
    h.run_steps(1);
    assert_eq!(h.state().settings.m, m);
    assert_eq!(h.state().settings.target, format!("{target}3"));
    assert_eq!(h.state().settings.view, ViewKind::Distribution);
}

#[test]
fn the_lesson_steps_through_its_presets_without_errors() {
    use egui::Key;
    let mut h = logic_harness(settings("egsr2005-fig1", 20_000));
    h.run_steps(2);
    h.get_by_role_and_label(Role::Button, "Lesson").click();
    h.run_steps(1);
    let n = h.state().lesson.len();
    for k in 0..n {
        let step = h.state().lesson.steps()[k].clone();
        {
            let app = h.state();
            assert_eq!(app.settings.lesson_step, Some(k));
            assert_eq!(app.settings.preset, step.preset);
            assert_eq!(app.settings.view.cli_name(), step.view);
            if let Some(m) = step.m {
                assert_eq!(app.settings.m, m);
            }
            assert_eq!(app.settings.views.explainer.merge, step.merge);
            assert_eq!(app.settings.views.explainer.merge_bugs, step.bugs);
            let sc = &app.settings.views.scene;
            assert_eq!(sc.play.on, step.play, "step {k}");
            if let Some(name) = &step.scene {
                assert_eq!(&sc.scene, name, "step {k}");
            }
        }
        assert!(h.query_by_label(&step.title).is_some(), "title of step {k}");
        h.state_mut().settings.views.tradeoff.seconds_per_point = 0.01;
        settle(&mut h);
        assert_eq!(
            h.state().shown_status().error,
            None,
            "step {k}: {}",
            step.title
        );
        h.key_press(Key::PageDown);
        h.run_steps(1);
    }
    assert_eq!(
        h.state().settings.lesson_step,
        Some(n - 1),
        "Next stops at the end"
    );
    h.key_press(Key::PageUp);
    h.run_steps(1);
    assert_eq!(h.state().settings.lesson_step, Some(n - 2));
    h.get_by_role_and_label(Role::Button, "End lesson").click();
    h.run_steps(1);
    assert_eq!(h.state().settings.lesson_step, None);
}

#[test]
fn presentation_mode_persists_its_zoom() {
    use eframe::Storage as _;
    use ris_lab::app::{STORAGE_KEY, load_settings};
    let mut h = logic_harness(settings("egsr2005-fig1", 20_000));
    h.run_steps(2);
    assert_eq!(h.ctx.zoom_factor(), 1.0);
    h.key_press(egui::Key::F11);
    h.run_steps(2);
    assert!(h.state().settings.presentation.on);
    assert_eq!(h.ctx.zoom_factor(), 1.5, "the default presentation zoom");
    // Presentation mode hides the parameter panel; H brings it back (and hides it again).
    assert!(!h.state().settings.panel_visible());
    assert!(h.query_by_label("Target g(x) ≥ 0").is_none());
    h.key_press(egui::Key::H);
    h.run_steps(2);
    assert!(h.state().settings.panel_visible());
    assert!(h.query_by_label("Target g(x) ≥ 0").is_some());
    h.key_press(egui::Key::H);
    h.run_steps(2);
    assert!(!h.state().settings.panel_visible());
    // 1280 points at zoom 1.5 are 853: the toolbar's tools are in its menu. The zoom is
    // two buttons, not a slider (which egui's new scale moved under the pointer: 1.5 jumped
    // to 0.5); each click is one step of a quarter.
    for want in [1.75, 2.0] {
        if h.query_by_label("zoom in").is_none() {
            h.get_by_label("More…").click();
            h.run_steps(2);
        }
        assert!(h.query_by_role_and_label(Role::Slider, "zoom").is_none());
        h.get_by_label("zoom in").click();
        h.run_steps(3);
        assert_eq!(h.state().settings.presentation.zoom, want);
        assert_eq!(h.ctx.zoom_factor(), want);
    }
    // Saved as eframe saves it, and restored in a new app.
    let mut store = MemoryStorage::default();
    eframe::App::save(h.state_mut(), &mut store);
    assert!(store.get_string(STORAGE_KEY).is_some());
    let back = load_settings(Some(&store));
    assert!(back.presentation.on);
    assert_eq!(back.presentation.zoom, 2.0);
    let mut h2 = logic_harness(back);
    h2.run_steps(3);
    assert_eq!(h2.ctx.zoom_factor(), 2.0);
    // Leaving presentation mode restores normal size but keeps the zoom for next time.
    h2.key_press(egui::Key::F11);
    h2.run_steps(3);
    assert_eq!(h2.ctx.zoom_factor(), 1.0);
    assert_eq!(h2.state().settings.presentation.zoom, 2.0);
}

#[test]
fn save_as_preset_writes_a_file_the_command_line_reads() {
    let dir = common::temp_dir("preset");
    let dir = dir.path();
    let mut s = settings("egsr2005-fig1", 20_000);
    s.export_dir = dir.display().to_string();
    s.target = "1+x^2".into();
    s.proposal = "expr:1+x".parse().unwrap();
    s.m = 5;
    let mut h = logic_harness(s);
    settle(&mut h);
    h.get_by_role_and_label(Role::TextInput, "Preset name")
        .set_text_value_accesskit("classroom_1");
    h.run_steps(1);
    h.get_by_role_and_label(Role::Button, "Save as preset")
        .click();
    h.run_steps(2);
    let msg = h.state().status.message.clone().unwrap_or_default();
    let path = dir.join("classroom_1.toml");
    assert!(msg.contains("--preset-file"), "{msg}");
    let presets = Presets::from_file(&path).unwrap();
    let p = presets.get("classroom_1").unwrap();
    assert_eq!(p.spec.target, "1+x^2");
    assert_eq!(p.spec.proposal, "expr:1+x");
    assert_eq!(p.m, 5);
    assert_eq!(h.state().settings.preset, "classroom_1");
    common::ok(&[
        "sample",
        "-n",
        "1000",
        "--format",
        "json",
        "--preset-file",
        path.to_str().unwrap(),
    ]);
    // A bad name is refused with a message, and nothing is written.
    h.get_by_role_and_label(Role::TextInput, "Preset name")
        .set_text_value_accesskit("no spaces");
    h.run_steps(1);
    h.get_by_role_and_label(Role::Button, "Save as preset")
        .click();
    h.run_steps(2);
    let msg = h.state().status.message.clone().unwrap_or_default();
    assert!(msg.contains("not a preset name"), "{msg}");
    assert_eq!(std::fs::read_dir(dir).unwrap().count(), 1);
}

#[test]
fn snapshot_explainer() {
    let mut s = explainer_settings("egsr2005-fig1", 8);
    s.seed = 2005;
    s.views.explainer.start_draws = 200;
    let Some(mut h) = render_harness(s, 1280.0, 800.0) else {
        return;
    };
    h.run_steps(4);
    assert_eq!(h.state().shown_status().error, None);
    assert_eq!(
        h.state().views.explainer.state.explainer().unwrap().draws(),
        200
    );
    h.snapshot("explainer");
}

#[test]
fn snapshot_explainer_merge() {
    let mut s = explainer_settings("egsr2005-fig1", 4);
    s.seed = 2005;
    s.views.explainer.merge = true;
    let Some(mut h) = render_harness(s, 1280.0, 800.0) else {
        return;
    };
    h.run_steps(2);
    if let Some(Some(Ok(m))) = Some(h.state_mut().views.explainer.merge.engine.as_mut()) {
        m.run(500, None).unwrap();
    }
    h.run_steps(4);
    assert_eq!(h.state().shown_status().error, None);
    h.snapshot("explainer_merge");
}

#[test]
fn explainer_export_draws_k_times() {
    if !have_adapter() {
        return;
    }
    let dir = common::temp_dir("explainer");
    let out = dir.path().join("out.png");
    let out_s = out.to_str().unwrap();
    common::ok(&[
        "export",
        "--view",
        "explainer",
        "--preset",
        "egsr2005-fig1",
        "-m",
        "16",
        "--seed",
        "7",
        "--draws",
        "500",
        "--width",
        "800",
        "--height",
        "600",
        "--out",
        out_s,
    ]);
    assert_png_size(&out, 800, 600);
    // M above the explainer's limit: exit code 2 and a message.
    let err = common::fails(&[
        "export",
        "--view",
        "explainer",
        "-m",
        "100000",
        "--out",
        out_s,
    ]);
    assert!(err.contains("at most M = 1024"));
}

fn scene_settings() -> AppSettings {
    let mut s = settings("egsr2005-fig1", 20_000);
    s.view = ViewKind::Scene;
    s.views.scene.scene = "penumbra".into();
    s.views.scene.equal_time = false;
    s.views.scene.spp = 16;
    s.views.scene.pixels = 128;
    s.views.scene.m = 8;
    s
}

#[test]
fn the_scene_view_renders_every_method_against_the_reference() {
    let mut h = logic_harness(scene_settings());
    settle(&mut h);
    let app = h.state();
    assert_eq!(app.shown_status().error, None);
    let o = app.views.scene.result.as_ref().expect("a scene result");
    assert_eq!(o.runs.len(), 4);
    assert_eq!(
        o.runs[3].scored.image.method,
        ris_lab::core::scene::SceneMethod::Restir
    );
    assert_eq!(o.reference.len(), 128);
    for r in o.runs.iter().map(|r| &r.scored) {
        assert_eq!(r.image.spp, 16);
        assert!(r.mse.is_finite() && r.mse > 0.0);
    }
    assert!(h.query_all_by_label_contains("vs IS").count() >= 1);
    // The M slider of the view reruns the job with the new M.
    h.get_by_role_and_label(Role::Slider, "scene M")
        .set_value_accesskit(32.0);
    settle(&mut h);
    let o = h.state().views.scene.result.as_ref().unwrap();
    assert!(o.runs.iter().any(|r| r.scored.image.m == 32));
    // ReSTIR's controls rerun it with the new reuse, and runs give the bias a standard error.
    h.get_by_role_and_label(Role::TextInput, "neighbours k")
        .set_text_value_accesskit("4");
    h.get_by_role_and_label(Role::TextInput, "runs")
        .set_text_value_accesskit("3");
    settle(&mut h);
    let o = h.state().views.scene.result.as_ref().unwrap();
    assert_eq!(o.settings.reuse.spatial.map(|s| s.k), Some(4));
    assert!(
        o.runs
            .iter()
            .all(|r| r.scored.runs == 3 && r.scored.bias_se.is_some())
    );
    assert!(h.query_all_by_label_contains("restir error").count() >= 1);
    // Without ReSTIR, three methods.
    h.get_by_label("ReSTIR").click();
    settle(&mut h);
    assert_eq!(h.state().views.scene.result.as_ref().unwrap().runs.len(), 3);
}

/// A scene method whose settings are refused fails alone: the worker names it, its row in
/// the table says why, the other methods are rendered and the scene is not marked failed.
#[test]
fn a_failed_scene_method_is_shown_beside_the_others() {
    use ris_lab::core::CoreError;
    use ris_lab::core::scene::SceneMethod;
    let mut s = scene_settings();
    s.views.scene.guided = true;
    // No control of the app sets the rebuild interval; a saved 0 is refused by the limits.
    s.views.scene.guide.rebuild = 0;
    let mut h = logic_harness(s);
    settle(&mut h);
    let app = h.state();
    assert_eq!(app.scene_error(), None);
    let o = app.views.scene.result.as_ref().expect("a scene result");
    let rendered: Vec<SceneMethod> = o.runs.iter().map(|r| r.scored.image.method).collect();
    for m in [SceneMethod::Is, SceneMethod::Ris, SceneMethod::StreamingRis] {
        assert!(rendered.contains(&m), "{rendered:?}");
    }
    assert!(!rendered.contains(&SceneMethod::Guided), "{rendered:?}");
    assert!(o.runs.iter().all(|r| r.scored.image.spp == 16));
    assert!(o.failed.iter().any(|(m, _)| *m == SceneMethod::Guided));
    for (m, e) in &o.failed {
        assert!(
            matches!(e, CoreError::OutOfRange { name, .. } if name.contains("rebuild")),
            "{m}: {e:?}"
        );
    }
    assert!(h.query_all_by_label_contains("failed: ").count() >= 1);
}

/// The scene view in Play mode on `scene` (64 pixels, one sample per pixel and frame).
fn play_settings(scene: &str) -> AppSettings {
    let mut s = scene_settings();
    s.views.scene.scene = scene.into();
    s.views.scene.pixels = 64;
    s.views.scene.play.on = true;
    s
}

/// Steps the app until the scene view shows the frame it asked for last; returns its number.
fn until_shown(h: &mut Harness<'static, RisLabApp>) -> u64 {
    let deadline = std::time::Instant::now() + WAIT;
    loop {
        h.step();
        let p = &h.state().views.scene.player;
        if let (false, Some(t)) = (p.waiting(), p.shown()) {
            return t;
        }
        assert_eq!(h.state().shown_status().error, None);
        assert!(std::time::Instant::now() < deadline, "no frame arrived");
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// Steps the app (playing) until the scene view shows a frame after `t`; returns it.
fn until_after(h: &mut Harness<'static, RisLabApp>, t: u64) -> u64 {
    let deadline = std::time::Instant::now() + WAIT;
    loop {
        h.step();
        if let Some(k) = h.state().views.scene.player.shown()
            && k > t
        {
            return k;
        }
        assert!(std::time::Instant::now() < deadline, "the frame stayed {t}");
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// Asserts that the scene view shows frame `t` of `scene`: that frame's geometry and its exact
/// reference (computed here from the scene file, apart from the app), and one image per
/// method scored against it.
fn assert_shows_frame(h: &Harness<'static, RisLabApp>, scene: &Scene, t: u64) {
    let f = h
        .state()
        .views
        .scene
        .player
        .frame
        .as_ref()
        .expect("a frame");
    assert_eq!(f.frame(), t);
    let at = scene.at_frame(t);
    assert_eq!(f.scene.emitters, at.emitters, "frame {t}");
    assert_eq!(f.scene.occluders, at.occluders, "frame {t}");
    let exact = reference(&at, 64, &Control::new()).unwrap();
    assert_eq!(*f.reference, exact, "frame {t}");
    assert_eq!(f.methods.len(), 4);
    for m in &f.methods {
        assert_eq!(m.image.radiance.len(), 64);
        let mse = m
            .image
            .radiance
            .iter()
            .zip(&exact)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            / 64.0;
        assert!(
            (m.mse - mse).abs() <= 1e-12 * mse,
            "{:?} frame {t}",
            m.method
        );
    }
}

/// Play renders frame after frame, each against that frame's own exact reference; Pause
/// stops it, Step renders exactly the next frame, the slider jumps to any frame, Space plays,
/// and the MSE plot's history holds the frames shown.
#[test]
fn play_mode_plays_pauses_steps_and_scrubs_the_frames() {
    let scene = Scene::builtin("swinging-lamp").unwrap();
    let mut h = logic_harness(play_settings("swinging-lamp"));
    // Paused at first: frame 0 only.
    assert_eq!(until_shown(&mut h), 0);
    assert_shows_frame(&h, &scene, 0);
    h.run_steps(3);
    assert_eq!(h.state().views.scene.player.shown(), Some(0));
    h.get_by_role_and_label(Role::Button, "Play").click();
    let mut t = 0;
    while t < 6 {
        t = until_after(&mut h, t);
        assert_shows_frame(&h, &scene, t);
    }
    h.get_by_role_and_label(Role::Button, "Pause").click();
    let paused = until_shown(&mut h);
    assert!(paused >= t);
    assert_shows_frame(&h, &scene, paused);
    for _ in 0..5 {
        h.step();
        std::thread::sleep(Duration::from_millis(5));
    }
    assert_eq!(h.state().views.scene.player.shown(), Some(paused));
    assert!(!h.state().views.scene.player.waiting());
    // The history holds every frame from 0 to the one shown, once each, in order.
    let frames: Vec<u64> = h
        .state()
        .views
        .scene
        .player
        .history
        .iter()
        .map(|(k, _)| *k)
        .collect();
    assert_eq!(frames, (0..=paused).collect::<Vec<_>>());
    h.get_by_role_and_label(Role::Button, "Step").click();
    assert_eq!(until_shown(&mut h), paused + 1);
    assert_shows_frame(&h, &scene, paused + 1);
    // The . key steps too.
    h.key_press(egui::Key::Period);
    assert_eq!(until_shown(&mut h), paused + 2);
    // Scrubbing to frame 48 (the lamp at its farthest swing) shows that frame.
    h.get_by_role_and_label(Role::Slider, "frame")
        .set_value_accesskit(48.0);
    assert_eq!(until_shown(&mut h), 48);
    assert_shows_frame(&h, &scene, 48);
    assert_ne!(
        reference(&scene.at_frame(48), 64, &Control::new()).unwrap(),
        reference(&scene.at_frame(0), 64, &Control::new()).unwrap()
    );
    // Space plays on from there.
    h.key_press(egui::Key::Space);
    let next = until_after(&mut h, 48);
    assert_shows_frame(&h, &scene, next);
    assert!(h.state().views.scene.player.playing);
    // Back to the accumulated rendering.
    h.get_by_role_and_label(Role::Button, "Still rendering")
        .click();
    settle(&mut h);
    assert!(!h.state().settings.views.scene.play.on);
    assert!(h.state().views.scene.result.is_some());
}

/// A change of settings while paused renders the frame shown again with the new settings,
/// and a moving scene's frames of the same geometry (one period apart) show the same
/// reference.
#[test]
fn play_mode_renders_the_frame_again_when_settings_change() {
    let scene = Scene::builtin("moving-blinds").unwrap();
    let mut h = logic_harness(play_settings("moving-blinds"));
    assert_eq!(until_shown(&mut h), 0);
    h.get_by_role_and_label(Role::Slider, "frame")
        .set_value_accesskit(30.0);
    assert_eq!(until_shown(&mut h), 30);
    assert_shows_frame(&h, &scene, 30);
    h.get_by_role_and_label(Role::Slider, "scene M")
        .set_value_accesskit(32.0);
    h.step();
    let deadline = std::time::Instant::now() + WAIT;
    while h.state().views.scene.player.frame.as_ref().unwrap().methods[1].m != 32 {
        assert!(std::time::Instant::now() < deadline, "M stayed");
        h.step();
        std::thread::sleep(Duration::from_millis(1));
    }
    assert_eq!(h.state().views.scene.player.shown(), Some(30));
    assert_shows_frame(&h, &scene, 30);
    // Frame 150 is frame 30 one period (120 frames) on.
    h.get_by_role_and_label(Role::Slider, "frame")
        .set_value_accesskit(150.0);
    assert_eq!(until_shown(&mut h), 150);
    assert_shows_frame(&h, &scene, 150);
}

/// Drags the pointer in the app from `from` to `to` (screen points) in small moves.
fn drag(h: &mut Harness<'static, RisLabApp>, from: egui::Pos2, to: egui::Pos2) {
    h.hover_at(from);
    h.step();
    h.event(egui::Event::PointerButton {
        pos: from,
        button: egui::PointerButton::Primary,
        pressed: true,
        modifiers: egui::Modifiers::NONE,
    });
    h.step();
    for k in 1..=10 {
        h.hover_at(from + (to - from) * (k as f32 / 10.0));
        h.step();
    }
    h.event(egui::Event::PointerButton {
        pos: to,
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: egui::Modifiers::NONE,
    });
    h.step();
}

/// Dragging the blocker's end point in the scene drawing edits the scene: the frame shown
/// has the moved blocker and the exact reference of the edited scene at that frame (the
/// lamp still swinging), and playing on keeps the edit; a drag of the lamp's end point below
/// the floor is refused with a message, the frame showing the last place that passed.
#[test]
fn dragging_a_blocker_while_playing_edits_the_scene_and_its_reference() {
    let base = Scene::builtin("swinging-lamp").unwrap();
    let mut h = logic_harness(play_settings("swinging-lamp"));
    assert_eq!(until_shown(&mut h), 0);
    h.run_steps(2);
    let t = h.state().views.scene.drawing.expect("the scene is drawn");
    let at = |p: [f64; 2]| t.position_from_point(&egui_plot::PlotPoint::new(p[0], p[1]));
    // The blocker's second end point, (0.6, 0.5), dragged to about (0.75, 0.6).
    drag(&mut h, at(base.occluders[0].b), at([0.75, 0.6]));
    until_shown(&mut h);
    let f = h.state().views.scene.player.frame.as_ref().unwrap();
    let moved = f.scene.occluders[0];
    assert!(
        (moved.b[0] - 0.75).abs() < 0.02 && (moved.b[1] - 0.6).abs() < 0.02,
        "{moved:?}"
    );
    assert_eq!(moved.a, base.occluders[0].a);
    assert_eq!(f.refused, None);
    let mut edited = base.clone();
    edited.occluders[0] = moved;
    assert_shows_frame(&h, &edited, 0);
    assert_ne!(
        *f.reference,
        reference(&base.at_frame(0), 64, &Control::new()).unwrap()
    );
    // Playing on keeps the edit, frame after frame.
    h.get_by_role_and_label(Role::Button, "Play").click();
    let k = until_after(&mut h, 3);
    h.get_by_role_and_label(Role::Button, "Pause").click();
    let k = until_shown(&mut h).max(k);
    assert_shows_frame(&h, &edited, k);
    // The lamp's end point below the floor: refused, the edit before it stays.
    h.run_steps(2);
    let t = h.state().views.scene.drawing.unwrap();
    let at = |p: [f64; 2]| t.position_from_point(&egui_plot::PlotPoint::new(p[0], p[1]));
    let lamp_b = h
        .state()
        .views
        .scene
        .player
        .frame
        .as_ref()
        .unwrap()
        .scene
        .emitters[0]
        .segment
        .b;
    drag(&mut h, at(lamp_b), at([lamp_b[0], -0.3]));
    until_shown(&mut h);
    let f = h.state().views.scene.player.frame.as_ref().unwrap();
    assert!(f.refused.is_some());
    assert!(
        f.scene.emitters[0].segment.b[1] > 0.0,
        "{:?}",
        f.scene.emitters
    );
    assert_eq!(f.scene.occluders[0], moved);
    assert_eq!(f.frame(), k);
    assert_eq!(
        *f.reference,
        reference(&f.scene, 64, &Control::new()).unwrap()
    );
    h.run_steps(2);
    assert!(h.query_all_by_label_contains("refused").count() >= 1);
}

#[test]
fn a_receiver_point_opens_its_problem_in_the_distribution_view() {
    let mut h = logic_harness(scene_settings());
    settle(&mut h);
    h.state_mut().open_receiver_point(0.42);
    settle(&mut h);
    let app = h.state();
    assert_eq!(app.settings.view, ViewKind::Distribution);
    assert_eq!(app.shown_status().error, None);
    let scene = app.scene().clone().unwrap();
    let p = app.problem().clone().unwrap();
    let total: f64 = scene.emitters.iter().map(|e| e.segment.length()).sum();
    assert!((p.domain.b() - total).abs() < 1e-12);
    // ∫f of the point's problem is the scene's exact radiance there.
    let exact = ris_lab::core::scene::reference_at(&scene, [0.42, 0.0]);
    assert!((p.exact.unwrap() - exact).abs() <= 1e-9 * exact.max(1e-12));
    assert!(app.views.distribution.result.is_some());
    assert!(
        h.query_all_by_label_contains("Receiver point x = 0.42")
            .count()
            >= 1
    );
    h.get_by_role_and_label(Role::Button, "Back to the preset")
        .click();
    settle(&mut h);
    assert_eq!(h.state().settings.views.scene.point, None);
    assert_eq!(
        h.state().problem().clone().unwrap().exact,
        Some(1.0 + 3.0 * std::f64::consts::PI / 16.0)
    );
}

#[test]
fn clicking_the_floor_opens_that_point() {
    let mut h = logic_harness(scene_settings());
    settle(&mut h);
    let t = h
        .state()
        .views
        .scene
        .floor
        .expect("the radiance plot is drawn");
    let pos = t.position_from_point(&egui_plot::PlotPoint::new(0.25, 0.5));
    h.hover_at(pos);
    h.step();
    for pressed in [true, false] {
        h.event(egui::Event::PointerButton {
            pos,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        });
        h.step();
    }
    h.run_steps(2);
    let app = h.state();
    assert_eq!(app.settings.view, ViewKind::Distribution);
    let x = app.settings.views.scene.point.expect("a receiver point");
    assert!((x - 0.25).abs() < 0.01, "clicked at x = 0.25, opened {x}");
}

#[test]
fn a_bad_scene_file_is_reported_in_the_view() {
    let dir = common::temp_dir("scene");
    let dir = dir.path();
    let path = dir.join("bad.toml");
    std::fs::write(&path, "name = \"bad\"\nalbedo = 0.5\n[[emitters]]\n").unwrap();
    let mut s = scene_settings();
    s.views.scene.scene = path.display().to_string();
    let mut h = logic_harness(s);
    // The worker loads the scene: its error comes back as the job's result.
    settle(&mut h);
    let err = h.state().shown_status().error.clone().unwrap_or_default();
    assert!(err.contains("bad.toml"), "{err}");
    assert!(h.state().views.scene.result.is_none());
}

#[test]
fn snapshot_scene() {
    let mut s = scene_settings();
    s.seed = 2005;
    let Some(mut h) = render_harness(s, 1280.0, 800.0) else {
        return;
    };
    settle(&mut h);
    assert_eq!(h.state().shown_status().error, None);
    h.snapshot("scene");
}

#[test]
fn scene_export_writes_a_png_and_rejects_a_bad_scene() {
    let dir = common::temp_dir("scene-export");
    let out = dir.path().join("out.png");
    let out_s = out.to_str().unwrap();
    let err = common::fails(&[
        "export",
        "--view",
        "scene",
        "--scene",
        "no-such-scene",
        "--out",
        out_s,
    ]);
    assert!(err.contains("no-such-scene"));
    if !have_adapter() {
        return;
    }
    common::ok(&[
        "export", "--view", "scene", "--scene", "penumbra", "-m", "4", "--spp", "8", "--pixels",
        "64", "--width", "900", "--height", "700", "--out", out_s,
    ]);
    assert_png_size(&out, 900, 700);
}

#[test]
fn leaving_the_explainer_shows_the_jobs_status_again_without_rerunning_it() {
    let mut h = logic_harness(settings("egsr2005-fig1", 20_000));
    settle(&mut h);
    let generation = h.state().generation();
    h.state_mut().settings.view = ViewKind::Explainer;
    h.run_steps(2);
    h.get_by_role_and_label(Role::Button, "Next draw").click();
    h.run_steps(2);
    let shown = h.state().shown_status();
    assert_eq!(shown.label.as_deref(), Some("explainer paused"));
    assert_eq!(shown.samples, 1);
    h.state_mut().settings.view = ViewKind::Distribution;
    h.run_steps(2);
    let shown = h.state().shown_status();
    assert_eq!(shown.label, None);
    assert_eq!(shown.samples, 20_000);
    assert_eq!(h.state().generation(), generation, "no job reran");
}

/// What the app must show after an input of issue 10's list.
enum Shows {
    /// A picture for the new problem, no error.
    Picture,
    /// A picture, and a warning containing this.
    Warning(&'static str),
    /// The error containing this, and the last good picture.
    Error(&'static str),
    /// The error containing this under the box typed into (the problem stays the last one
    /// that read), and the last good picture.
    FieldError(&'static str),
}

/// Every pathological input of issue 10, typed into the side panel one after another: the
/// app keeps running, shows each problem's message, and keeps the last good picture when an
/// input is refused.
#[test]
fn pathological_inputs_keep_the_app_running_and_say_why() {
    use ris_lab::app::settings::ProposalKind;
    let mut h = logic_harness(settings("egsr2005-fig1", 20_000));
    settle(&mut h);
    let deep = format!("{}x{}", "(".repeat(4000), ")".repeat(4000));
    let signs = format!("{}x", "-".repeat(9000));
    let tower = vec!["x"; 300].join("^");
    let long = vec!["x"; 3000].join("+");
    let typed = |h: &mut Harness<'static, RisLabApp>, label: &str, text: &str| {
        h.get_by_role_and_label(Role::TextInput, label)
            .set_text_value_accesskit(text);
        h.run_steps(2);
        settle(h);
    };
    typed(&mut h, "domain upper end", "1");
    let cases: Vec<(&str, String, Shows)> = vec![
        ("Target g(x) ≥ 0", "x^400".into(), Shows::Picture),
        ("Target g(x) ≥ 0", "exp(-740*x)".into(), Shows::Picture),
        ("Target g(x) ≥ 0", "exp(-1/x)".into(), Shows::Picture),
        (
            "Target g(x) ≥ 0",
            "exp(-(x-0.5)^2/1e-14)".into(),
            Shows::Picture,
        ),
        ("Target g(x) ≥ 0", deep, Shows::Error("nesting")),
        ("Target g(x) ≥ 0", signs, Shows::Picture),
        ("Target g(x) ≥ 0", tower, Shows::Error("nesting")),
        ("Target g(x) ≥ 0", long, Shows::Picture),
        ("Target g(x) ≥ 0", "1e400".into(), Shows::Error("too large")),
        ("Target g(x) ≥ 0", "1".into(), Shows::Picture),
    ];
    let check = |h: &mut Harness<'static, RisLabApp>, what: &str, shows: &Shows| {
        let st = h.state().shown_status();
        let warnings = ris_lab::core::warning::messages(&st.warnings).join("; ");
        let error = st.error.clone().unwrap_or_default();
        match shows {
            Shows::Picture => assert!(st.error.is_none(), "{what}: error {error}"),
            Shows::Warning(w) => {
                assert!(st.error.is_none(), "{what}: error {error}");
                assert!(warnings.contains(w), "{what}: warnings `{warnings}`");
            }
            Shows::Error(e) => assert!(error.contains(e), "{what}: error `{error}`"),
            Shows::FieldError(e) => assert!(
                h.query_all_by_label_contains(e).count() > 0,
                "{what}: no error containing `{e}` under its box"
            ),
        }
        let d = h.state().views.distribution.result.as_ref();
        assert!(d.is_some(), "{what}: the last good picture is gone");
        assert!(
            d.unwrap().sample.density().iter().all(|v| v.is_finite()),
            "{what}"
        );
    };
    for (label, text, shows) in &cases {
        let good = h
            .state()
            .views
            .distribution
            .result
            .as_ref()
            .unwrap()
            .sample
            .config;
        typed(&mut h, label, text);
        let what = &text[..text.len().min(40)];
        check(&mut h, what, shows);
        if matches!(shows, Shows::Error(_) | Shows::FieldError(_)) {
            assert_eq!(
                h.state()
                    .views
                    .distribution
                    .result
                    .as_ref()
                    .unwrap()
                    .sample
                    .config,
                good,
                "{what}: a refused input starts no job"
            );
        }
    }
    // Proposals: a narrow Gaussian, one narrower than f64 resolves, and a tabulated
    // exponential that underflows over most of the domain.
    let number = |h: &mut Harness<'static, RisLabApp>, label: &str, value: f64| {
        h.get_by_role_and_label(Role::SpinButton, label)
            .set_value_accesskit(value);
        h.run_steps(2);
        settle(h);
    };
    h.state_mut().settings.proposal = ProposalKind::Gauss.default_spec();
    h.run_steps(2);
    number(&mut h, "μ", 0.5);
    number(&mut h, "σ", 0.001);
    check(&mut h, "gauss:0.5,0.001", &Shows::Picture);
    number(&mut h, "σ", 1e-300);
    check(
        &mut h,
        "gauss:0.5,1e-300",
        &Shows::Warning("narrower than f64"),
    );
    h.state_mut().settings.proposal = ProposalKind::Expr.default_spec();
    h.run_steps(2);
    typed(&mut h, "p(x) proportional to", "exp(-1000*x)");
    check(
        &mut h,
        "expr:exp(-1000*x)",
        &Shows::Warning("p = 0 where f ≠ 0"),
    );
    // Mixtures: a good one draws, a malformed one and one with a negative weight say why.
    h.state_mut().settings.proposal = ProposalKind::Mix.default_spec();
    h.run_steps(2);
    typed(
        &mut h,
        "components W·P, …",
        "0.5*uniform, 0.5*gauss:0.3,0.1",
    );
    check(
        &mut h,
        "mix:0.5*uniform, 0.5*gauss:0.3,0.1",
        &Shows::Picture,
    );
    typed(&mut h, "components W·P, …", "0.5*uniform, gauss:0.3");
    check(
        &mut h,
        "mix: a piece without a weight",
        &Shows::FieldError("unknown proposal `uniform,gauss`"),
    );
    typed(&mut h, "components W·P, …", "-1*uniform");
    check(&mut h, "mix: a negative weight", &Shows::Error("weight"));
    // A domain too narrow for f64.
    typed(&mut h, "domain lower end", "1e-320");
    typed(&mut h, "domain upper end", "2e-320");
    check(&mut h, "[1e-320, 2e-320]", &Shows::Error("below"));
}

/// The explainer's merge step: Next merge fills three reservoirs and merges them, the table
/// shows each input, and a bug switch restarts the merge with the bug (the estimate darkens).
#[test]
fn the_merge_step_merges_and_its_bug_switches_darken() {
    let mut s = settings("egsr2005-fig1", 20_000);
    s.view = ViewKind::Explainer;
    s.m = 4;
    s.views.explainer.merge = true;
    let mut h = logic_harness(s);
    settle(&mut h);
    h.get_by_role_and_label(Role::Button, "Next merge").click();
    settle(&mut h);
    let engine = |h: &Harness<'_, RisLabApp>| {
        h.state()
            .views
            .explainer
            .merge
            .engine
            .as_ref()
            .and_then(|e| e.as_ref().ok())
            .map(|m| (m.draws(), m.bugs()))
    };
    assert_eq!(engine(&h).map(|e| e.0), Some(1));
    assert!(h.query_all_by_label_contains("uniform on the left").count() >= 1);
    assert!(
        h.query_all_by_label_contains("W = w(y)/(P(y) g(y))")
            .count()
            >= 1
    );
    h.get_by_label("bug: count M where p = 0").click();
    settle(&mut h);
    let (draws, bugs) = engine(&h).unwrap();
    assert_eq!(draws, 0);
    assert!(bugs.count_unsupported);
    // Many merges with the bug: the running estimate is darker than ∫f (measured in the core).
    if let Some(Some(Ok(m))) = Some(h.state_mut().views.explainer.merge.engine.as_mut()) {
        m.run(20_000, None).unwrap();
        let (mean, se) = m.estimate();
        let exact = 1.0 + 3.0 * std::f64::consts::PI / 16.0;
        assert!((mean - exact) / se < -10.0, "{mean} ± {se}");
    }
    assert_eq!(h.state().shown_status().error, None);
}

/// The settings of `view` for the layout tests: small jobs that finish in a second.
fn layout_settings(view: ViewKind, preset: &str) -> AppSettings {
    let mut s = match view {
        ViewKind::Scene => scene_settings(),
        _ => settings(preset, 20_000),
    };
    s.view = view;
    s.views.integrate.n = 10_000;
    s.views.tradeoff.m_values = "1, 2, 4, 8, 16, 32, 64, 128".into();
    s.views.tradeoff.seconds_per_point = 0.01;
    s.views.explainer.start_draws = 50;
    s
}

/// Legends never cover data: on every shipped preset, in every view with a legend, each
/// legend lies outside its plot's rectangle (where all the data are drawn), and no plot
/// draws egui_plot's legend inside itself (its entries are AccessKit check boxes).
#[test]
fn legends_lie_outside_the_data_on_every_preset() {
    let views = [
        ViewKind::Distribution,
        ViewKind::Figure1,
        ViewKind::Integrate,
        ViewKind::Tradeoff,
        ViewKind::Explainer,
        ViewKind::Scene,
    ];
    for p in Presets::builtin().unwrap().all() {
        for view in views {
            let mut h = logic_harness(layout_settings(view, &p.name));
            settle(&mut h);
            h.run_steps(2);
            let case = format!("{view:?} on {}", p.name);
            let plots = ris_lab::app::style::frame_plots(&h.ctx);
            assert!(!plots.is_empty(), "{case}: no plot drawn");
            for pl in &plots {
                let legend = pl
                    .legend
                    .unwrap_or_else(|| panic!("{case}: plot {} has no legend", pl.name));
                let overlap = legend.intersect(pl.plot);
                assert!(
                    overlap.width() <= 0.0 || overlap.height() <= 0.0,
                    "{case}: the legend of {} ({legend:?}) overlaps its plot ({:?})",
                    pl.name,
                    pl.plot
                );
            }
            for node in h.query_all_by_role(Role::CheckBox) {
                let r = node.rect();
                for pl in &plots {
                    let overlap = r.intersect(pl.plot);
                    assert!(
                        overlap.width() <= 0.0 || overlap.height() <= 0.0,
                        "{case}: a check box at {r:?} lies inside plot {}",
                        pl.name
                    );
                }
            }
        }
    }
}

/// Record GIF in the explainer writes an animated GIF into the export folder (in the
/// background, by the headless export's path) and says so in the status bar.
#[test]
fn record_gif_writes_an_animation_of_the_explainer() {
    if !have_adapter() {
        return;
    }
    let dir = common::temp_dir("gif");
    let dir = dir.path();
    let mut s = explainer_settings("egsr2005-fig1", 8);
    s.export_dir = dir.display().to_string();
    let mut h = logic_harness(s);
    h.run_steps(2);
    h.get_by_label("Record GIF").click();
    h.run_steps(1);
    let msg = h.state().status.message.clone().unwrap_or_default();
    assert!(msg.starts_with("recording "), "{msg}");
    let deadline = std::time::Instant::now() + WAIT;
    while std::time::Instant::now() < deadline {
        h.step();
        if h.state()
            .status
            .message
            .as_deref()
            .is_some_and(|m| !m.starts_with("recording"))
        {
            break;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let msg = h.state().status.message.clone().unwrap_or_default();
    assert!(msg.starts_with("saved "), "{msg}");
    let gifs: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().extension().is_some_and(|x| x == "gif"))
        .collect();
    assert_eq!(gifs.len(), 1);
    use image::AnimationDecoder;
    let file = std::io::BufReader::new(std::fs::File::open(gifs[0].path()).unwrap());
    let frames = image::codecs::gif::GifDecoder::new(file)
        .unwrap()
        .into_frames()
        .collect_frames()
        .unwrap();
    assert_eq!(frames.len(), 100, "one frame per draw");
}

/// A persisted state that leaked between launches: a merge bug switch, ReSTIR's temporal
/// and visibility reuse, M and the theme.
fn leaky_settings() -> AppSettings {
    let mut s = settings("egsr2005-fig1", 20_000);
    s.m = 321;
    s.dark = true;
    s.views.explainer.merge = true;
    s.views.explainer.merge_bugs.count_unsupported = true;
    s.views.explainer.merge_bugs.wsum_as_weight = true;
    s.views.scene.reuse.temporal = Some(20.0);
    s.views.scene.reuse.visibility = true;
    s.views.scene.guided = true;
    s
}

/// The bug switches never outlive a launch; `gui --preset NAME` starts from the preset's
/// complete state, whatever was persisted, and keeps only the theme and such.
#[test]
fn a_clean_start_drops_bug_switches_and_gui_preset_ignores_persisted_options() {
    use ris_lab::app::{STORAGE_KEY, load_settings};
    let mut store = MemoryStorage::default();
    eframe::set_value(&mut store, STORAGE_KEY, &leaky_settings());
    // A plain launch restores the options, but never a bug switch.
    let back = load_settings(Some(&store));
    assert_eq!(back.m, 321);
    assert!(back.views.explainer.merge);
    assert_eq!(
        back.views.explainer.merge_bugs,
        Default::default(),
        "a bug switch is never persisted"
    );
    // `gui --preset x2sinx`: the preset's complete state.
    let mut h = logic_harness(back);
    h.state_mut().start_on_preset("x2sinx").unwrap();
    h.run_steps(2);
    let presets = Presets::builtin().unwrap();
    let x2sinx = presets.get("x2sinx").unwrap();
    let s = &h.state().settings;
    assert_eq!((s.preset.as_str(), s.m), ("x2sinx", x2sinx.m));
    assert_eq!(s.spec(), x2sinx.spec);
    assert_eq!(s.views.scene.reuse.temporal, None);
    assert!(!s.views.scene.reuse.visibility && !s.views.scene.guided);
    assert!(!s.views.explainer.merge);
    assert!(s.dark, "the theme is kept");
    assert_eq!(h.state().changed_options(), Vec::<String>::new());
    assert!(h.query_all_by_label_contains("changed:").next().is_none());
    assert!(h.state_mut().start_on_preset("no-such-preset").is_err());
}

/// Reset to defaults (Ctrl+R, and the toolbar's button) restores every option of the
/// preset; the status bar says which options differ until then.
#[test]
fn reset_to_defaults_restores_every_option() {
    let mut h = logic_harness(leaky_settings());
    h.run_steps(2);
    let changed = h.state().changed_options();
    for name in [
        "m",
        "n",
        "scene.reuse.temporal",
        "explainer.merge_bugs.count_unsupported",
    ] {
        assert!(changed.iter().any(|c| c == name), "{name} in {changed:?}");
    }
    assert!(h.query_all_by_label_contains("changed: ").count() >= 1);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::R);
    h.run_steps(2);
    let clean = AppSettings::default().clean(None);
    let s = &h.state().settings;
    assert_eq!(s.changed_options(&clean), Vec::<String>::new());
    assert_eq!((s.m, s.n), (clean.m, clean.n));
    assert_eq!(s.views.explainer.merge_bugs, Default::default());
    assert_eq!(s.views.scene.reuse, clean.views.scene.reuse);
    assert!(s.dark, "the theme stays");
    assert!(h.query_all_by_label_contains("changed: ").next().is_none());
    // The button does the same.
    h.state_mut().settings.m = 77;
    h.run_steps(1);
    h.get_by_role_and_label(Role::Button, "Reset to defaults")
        .click();
    h.run_steps(2);
    assert_eq!(h.state().settings.m, clean.m);
}

/// Each lesson step sets every option it relies on: what was changed before (ReSTIR's
/// reuse, a bug switch, N) does not leak into the next step.
#[test]
fn every_lesson_step_starts_from_its_own_options() {
    let mut h = logic_harness(leaky_settings());
    h.run_steps(1);
    let n = h.state().lesson.len();
    for k in 0..n {
        // Whatever the teacher touched on the step before …
        {
            let s = &mut h.state_mut().settings;
            s.views.scene.reuse.temporal = Some(20.0);
            s.views.scene.reuse.visibility = true;
            s.views.explainer.merge_bugs.wsum_as_weight = true;
            s.n = 123;
        }
        if k == 0 {
            h.state_mut()
                .navigate(ris_lab::app::lesson::LessonNav::Start);
        } else {
            h.key_press(egui::Key::PageDown);
        }
        h.run_steps(1);
        let step = h.state().lesson.steps()[k].clone();
        let s = &h.state().settings;
        assert_eq!(s.lesson_step, Some(k));
        // … the step starts from its preset's defaults and its own switches.
        assert_eq!(s.views.scene.reuse.temporal, None, "step {k}");
        assert!(!s.views.scene.reuse.visibility, "step {k}");
        assert_eq!(s.views.explainer.merge_bugs, step.bugs, "step {k}");
        assert_eq!(s.n, AppSettings::default().n, "step {k}");
        assert_eq!(
            h.state().changed_options(),
            Vec::<String>::new(),
            "step {k}"
        );
    }
    h.state_mut().worker_cancel();
}

/// The lesson's two moving-scene steps put the Scene view in Play mode on moving-blinds with
/// each step's confidence cap and temporal MIS weights, whatever was set before, and the
/// frames the worker renders are made with them; going back, the still ReSTIR step before
/// them leaves Play mode.
#[test]
fn the_lessons_moving_scene_steps_play_with_their_own_reuse() {
    use ris_lab::app::lesson::LessonNav;
    use ris_lab::core::scene::{SceneMethod, TemporalMis};
    let blinds = Scene::builtin("moving-blinds").unwrap();
    let mut h = logic_harness(leaky_settings());
    h.run_steps(1);
    let playing: Vec<usize> = (0..h.state().lesson.len())
        .filter(|&k| h.state().lesson.steps()[k].play)
        .collect();
    assert_eq!(playing.len(), 2, "two Play-mode steps");
    for k in playing {
        let step = h.state().lesson.steps()[k].clone();
        let (cap, mis) = (step.confidence_cap.unwrap(), step.temporal_mis.unwrap());
        // Whatever the teacher set on the step before …
        {
            let s = &mut h.state_mut().settings;
            s.views.scene.scene = "penumbra".into();
            s.views.scene.play.on = false;
            s.views.scene.play.reuse.temporal = Some(7.0);
            s.views.scene.play.reuse.temporal_mis = TemporalMis::Uniform;
            s.lesson_step = Some(k - 1);
        }
        h.state_mut().navigate(LessonNav::Next);
        h.run_steps(1);
        // … the step shows moving-blinds in Play mode with its own reuse.
        let sc = &h.state().settings.views.scene;
        assert_eq!(h.state().settings.lesson_step, Some(k));
        assert_eq!(h.state().settings.view, ViewKind::Scene);
        assert_eq!(sc.scene, "moving-blinds");
        assert!(sc.play.on && sc.restir, "step {k}");
        assert_eq!(sc.play.reuse.temporal, Some(cap), "step {k}");
        assert_eq!(sc.play.reuse.temporal_mis, mis, "step {k}");
        assert_eq!(h.state().changed_options(), Vec::<String>::new());
        // The frame shown was rendered with them (paused: the teacher presses Space).
        let deadline = std::time::Instant::now() + WAIT;
        loop {
            h.step();
            let p = &h.state().views.scene.player;
            if let Some(f) = p.frame.as_ref().filter(|_| !p.waiting())
                && f.settings.reuse.temporal == Some(cap)
                && f.settings.reuse.temporal_mis == mis
            {
                let at = blinds.at_frame(f.frame());
                assert_eq!(f.scene.occluders, at.occluders, "step {k}");
                assert!(f.methods.iter().any(|m| m.method == SceneMethod::Restir));
                assert!(!p.playing);
                break;
            }
            assert_eq!(h.state().shown_status().error, None);
            assert!(std::time::Instant::now() < deadline, "no frame of step {k}");
            std::thread::sleep(Duration::from_millis(1));
        }
        assert!(h.query_by_label(&step.title).is_some());
        // Played past the reservoirs' warm-up, restir's signed errors of one frame: with
        // current weights below 0 (the strip blue) nearly everywhere; with prior weights a
        // third of a frame's pixels are too bright. Measured: 0.977 too dark (0.961 full
        // blue) at frame 85 of the current step, 0.676 at frame 42 of the prior one.
        let first = h.state().views.scene.player.shown().unwrap_or(0);
        h.get_by_role_and_label(Role::Button, "Play").click();
        until_after(&mut h, first + 40);
        h.run_steps(1);
        h.get_by_role_and_label(Role::Button, "Pause").click();
        until_shown(&mut h);
        let f = h.state().views.scene.player.frame.as_ref().unwrap();
        let restir = f
            .methods
            .iter()
            .find(|m| m.method == SceneMethod::Restir)
            .unwrap();
        // The strip's full blue: a tenth of the brightest exact pixel too dark.
        let full = 0.1 * f.reference.iter().copied().fold(0.0, f64::max);
        let share = |below: f64| {
            restir.signed_error.iter().filter(|e| **e < below).count() as f64
                / restir.signed_error.len() as f64
        };
        let (dark, blue) = (share(0.0), share(-full));
        eprintln!(
            "step {k} ({mis:?}, cap {cap}), frame {}: {dark:.3} of the pixels too dark, {blue:.3} full blue",
            f.frame()
        );
        if mis == TemporalMis::Current {
            assert!(dark >= 0.9, "{dark}");
        } else {
            assert!(dark <= 0.8, "{dark}");
        }
        // The step before sets its own mode (the still ReSTIR step leaves Play mode).
        h.state_mut().navigate(LessonNav::Previous);
        h.run_steps(1);
        let before = h.state().lesson.steps()[k - 1].play;
        assert_eq!(
            h.state().settings.views.scene.play.on,
            before,
            "step {}",
            k - 1
        );
    }
    h.state_mut().worker_cancel();
}

/// A long expression typed into the target box: the header shortens it to one line within
/// the window (the whole text on hover), and the app keeps to the last valid problem.
#[test]
fn a_long_expression_keeps_the_header_within_the_window() {
    let mut h = logic_harness(settings("egsr2005-fig1", 20_000));
    h.run_steps(2);
    let target = h.get_by_role_and_label(Role::TextInput, "Target g(x) ≥ 0");
    target.focus();
    h.run_steps(1);
    // x+x+…+x, 4001 characters, typed 100 at a time.
    let long = format!("x{}", "+x".repeat(2000));
    h.get_by_role_and_label(Role::TextInput, "Target g(x) ≥ 0")
        .set_text_value_accesskit("");
    h.run_steps(1);
    for piece in long.as_bytes().chunks(100) {
        h.get_by_role_and_label(Role::TextInput, "Target g(x) ≥ 0")
            .type_text(std::str::from_utf8(piece).unwrap());
        h.step();
    }
    h.run_steps(2);
    assert_eq!(h.state().settings.target, long);
    let window = h.ctx.content_rect();
    let header = h.get_by_label_contains("g = x+x+x");
    let r = header.rect();
    assert!(
        r.left() >= window.left() && r.right() <= window.right() + 0.5,
        "the header {r:?} leaves the window {window:?}"
    );
    assert!(r.height() < 40.0, "one line, not {}", r.height());
    h.state_mut().worker_cancel();
}

/// A text box holds at most `limits::TEXT_BOX_CHARS` characters (egui lays a box out whole
/// after every keystroke): 25 000 pasted characters are cut to 20 000, and the expression,
/// still over its own limit of 10 000, is refused under the box with the parser's message.
#[test]
fn a_pasted_flood_is_cut_to_the_box_and_refused_by_the_parser() {
    let box_chars = ris_lab::core::limits::TEXT_BOX_CHARS.max as usize;
    let mut h = logic_harness(settings("egsr2005-fig1", 20_000));
    h.run_steps(2);
    h.get_by_role_and_label(Role::TextInput, "Target g(x) ≥ 0")
        .focus();
    h.run_steps(1);
    h.get_by_role_and_label(Role::TextInput, "Target g(x) ≥ 0")
        .type_text(&"x".repeat(box_chars + 5_000));
    h.run_steps(2);
    assert_eq!(h.state().settings.target.chars().count(), box_chars);
    h.get_by_label_contains("more than the limit of 10000");
    h.state_mut().worker_cancel();
}

/// Queues `n` characters of `x+x+…` for the next frame as X delivers them to a window: each
/// a key press, its text and the key's release, and every `+` between Shift's press and
/// release (each a key of its own and a change of the modifiers). (Straight into the frame's
/// input: the harness's own queue gives each event a frame of its own.)
fn queue_typed<S>(h: &mut Harness<'_, S>, n: usize) {
    use egui::{Event, Key, Modifiers};
    let key = |key, pressed, modifiers| Event::Key {
        key,
        physical_key: None,
        pressed,
        repeat: false,
        modifiers,
    };
    let events = &mut h.input_mut().events;
    for i in 0..n {
        if i % 2 == 0 {
            events.push(key(Key::X, true, Modifiers::NONE));
            events.push(Event::Text("x".into()));
            events.push(key(Key::X, false, Modifiers::NONE));
        } else {
            events.push(key(Key::ShiftLeft, true, Modifiers::NONE));
            events.push(Event::ModifiersChanged(Modifiers::SHIFT));
            events.push(key(Key::Plus, true, Modifiers::SHIFT));
            events.push(Event::Text("+".into()));
            events.push(key(Key::Plus, false, Modifiers::SHIFT));
            events.push(key(Key::ShiftLeft, false, Modifiers::SHIFT));
            events.push(Event::ModifiersChanged(Modifiers::NONE));
        }
    }
}

/// Characters typed faster than frames are laid out once a frame, not once a character.
/// egui's TextEdit lays its whole text out again after every event that edits it, and the
/// galley cache keeps every layout of a pass until the next one: 60 characters queued in a
/// box of 2000 kept 60 galleys of some 2000 glyphs each (issue 26: a 6000-character
/// expression typed under Xvfb grew the process to 712 MB). A box of the app
/// (`widgets::line_edit`) behind the app's join of the frame's typed text (what `ui` does
/// first), alone, so that nothing else lays text out: counted in egui's galley cache, a
/// frame of 60 queued characters leaves at most 2 galleys more than a frame of 2. Without
/// the join (or with a join that a modifier key ends) it leaves about 60 more.
#[test]
fn characters_queued_in_one_frame_are_laid_out_once() {
    use ris_lab::app::{typed_text, widgets};
    let mut h = Harness::new_ui_state(
        |ui, text: &mut String| {
            ui.ctx()
                .input_mut(|i| typed_text::join_typed_text(&mut i.events));
            let label = ui.label("g").id;
            ui.add(widgets::line_edit(text)).labelled_by(label);
        },
        "x+".repeat(1000),
    );
    h.run_steps(2);
    h.get_by_role(Role::TextInput).focus();
    h.run_steps(2);
    let galleys = |h: &Harness<'_, String>| h.ctx.fonts(|f| f.num_galleys_in_cache());
    queue_typed(&mut h, 2);
    h.step();
    let two = galleys(&h);
    queue_typed(&mut h, 60);
    h.step();
    let sixty = galleys(&h);
    assert_eq!(h.state().chars().count(), 2000 + 62);
    assert!(
        sixty <= two + 2,
        "{sixty} galleys after a frame of 60 typed characters, {two} after one of 2"
    );
}

/// What `ris-lab sample -m 1e10 -n 1e6` refuses, the app refuses at once with the same
/// message next to the control, and starts no job; N = 10¹² is taken as typed, not clamped.
#[test]
fn the_app_refuses_what_the_command_line_refuses() {
    let mut h = logic_harness(settings("egsr2005-fig1", 20_000));
    settle(&mut h);
    h.get_by_role_and_label(Role::TextInput, "N =")
        .set_text_value_accesskit("1e6");
    h.run_steps(2);
    assert_eq!(h.state().settings.n, 1_000_000);
    h.state_mut().worker_cancel();
    let generation = h.state().generation();
    h.get_by_role_and_label(Role::TextInput, "M =")
        .set_text_value_accesskit("1e10");
    h.run_steps(3);
    assert_eq!(h.state().settings.m, 10_000_000_000);
    let cli = ris_lab::core::limits::candidates(10_000_000_000, 1_000_000)
        .unwrap_err()
        .to_string();
    assert!(h.query_all_by_label_contains(&cli).count() >= 1, "{cli}");
    assert_eq!(h.state().generation(), generation, "no job starts");
    assert_eq!(h.state().status.error.as_deref(), Some(cli.as_str()));
    // A count beyond M's limit is refused under the box; the last valid M stays.
    h.get_by_role_and_label(Role::TextInput, "M =")
        .set_text_value_accesskit("1e11");
    h.run_steps(2);
    assert_eq!(h.state().settings.m, 10_000_000_000);
    let refused = ris_lab::core::limits::M
        .parse("1e11")
        .unwrap_err()
        .to_string();
    assert!(
        h.query_all_by_label_contains(&refused).count() >= 1,
        "{refused}"
    );
    // N = 10^12 with M = 8 is within the limits: taken as typed.
    h.get_by_role_and_label(Role::TextInput, "M =")
        .set_text_value_accesskit("8");
    h.run_steps(2);
    h.get_by_role_and_label(Role::TextInput, "N =")
        .set_text_value_accesskit("1e12");
    h.run_steps(3);
    assert_eq!(
        (h.state().settings.m, h.state().settings.n),
        (8, 1_000_000_000_000)
    );
    h.state_mut().worker_cancel();
    // Figure 1's M list reads counts as the M box does.
    h.state_mut().settings.view = ViewKind::Figure1;
    h.state_mut().settings.views.figure.m_values = "1, 1e3, 1e10".into();
    h.run_steps(2);
    assert_eq!(h.state().status.error, None);
    h.state_mut().worker_cancel();
}

/// The explainer's summary says only what is known: no error bar after one draw (one draw
/// has no spread), an error bar from the second on.
#[test]
fn the_running_estimate_has_no_error_bar_before_two_draws() {
    let mut h = logic_harness(explainer_settings("egsr2005-fig1", 8));
    h.run_steps(2);
    h.get_by_role_and_label(Role::Button, "Next draw").click();
    h.run_steps(2);
    assert!(h.query_all_by_label_contains("no error bar yet").count() >= 1);
    assert!(h.query_all_by_label_contains("±").next().is_none());
    h.get_by_role_and_label(Role::Button, "Next draw").click();
    h.run_steps(2);
    assert!(h.query_all_by_label_contains("±").count() >= 1);
    assert!(
        h.query_all_by_label_contains("no error bar yet")
            .next()
            .is_none()
    );
}

/// With every output a null sample (p draws only where g = 0) the histogram's distance to
/// g/∫g is undefined: shown as —, never as 0.0000.
#[test]
fn total_variation_of_only_null_samples_is_undefined() {
    let mut s = settings("egsr2005-fig1", 5_000);
    s.target = "max(x-0.5, 0)".into();
    s.domain_a = "0".into();
    s.domain_b = "1".into();
    s.exact = None;
    s.proposal = "uniform:0,0.4".parse().unwrap();
    let mut h = logic_harness(s);
    settle(&mut h);
    let d = h.state().views.distribution.result.as_ref().unwrap();
    assert_eq!(d.sample.null_samples, d.sample.n_done);
    assert_eq!(d.tv_histogram, None);
    assert!(
        h.query_all_by_label_contains("TV(histogram, g/∫g) = —")
            .count()
            >= 1
    );
}

/// The shortcuts overlay lists the app's views by their keys, not "1 … 9".
#[test]
fn the_shortcuts_overlay_lists_the_real_views() {
    let mut h = logic_harness(settings("egsr2005-fig1", 20_000));
    h.run_steps(1);
    h.key_press(egui::Key::F1);
    h.run_steps(1);
    for v in ViewKind::ALL {
        let row = format!("the {} view", v.title());
        assert!(h.query_all_by_label(&row).count() >= 1, "{row}");
    }
    assert!(h.query_all_by_label_contains("1 ... 9").next().is_none());
    assert!(h.query_all_by_label_contains("reset to defaults").count() >= 1);
    h.state_mut().worker_cancel();
}
