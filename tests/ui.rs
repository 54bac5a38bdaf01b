#![cfg(feature = "gui")]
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
use ris_lab::app::headless;
use ris_lab::app::settings::{FigureEstimate, Settings, ViewKind};
use ris_lab::core::Presets;

const WAIT: Duration = Duration::from_secs(120);

fn settings(preset: &str, n: u64) -> Settings {
    let mut s = Settings::default();
    let presets = Presets::builtin().unwrap();
    s.apply_preset(presets.get(preset).unwrap());
    s.n = n;
    s.figure.n = n;
    s.integrate.n = n;
    s.reproducible_display = true;
    s.dark = false;
    s
}

/// A harness without a renderer (logic and AccessKit only).
fn logic_harness(s: Settings) -> Harness<'static, RisLabApp> {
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
fn render_harness(s: Settings, w: f32, h: f32) -> Option<Harness<'static, RisLabApp>> {
    match headless::render_state() {
        Ok(rs) => Some(
            Harness::builder()
                .with_theme(egui::Theme::Light)
                .with_size(egui::vec2(w, h))
                .with_pixels_per_point(1.0)
                .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(rs))
                .build_eframe(move |cc| RisLabApp::with_settings(s, &cc.egui_ctx)),
        ),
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

#[test]
fn starts_on_every_preset() {
    for p in Presets::builtin().unwrap().all() {
        let mut h = logic_harness(settings(&p.name, 20_000));
        settle(&mut h);
        let app = h.state();
        assert_eq!(app.status.error, None, "preset {}", p.name);
        let d = app
            .results
            .distribution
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
        .results
        .distribution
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
    let after = &app.results.distribution.as_ref().unwrap().sample;
    assert_eq!(after.config.m, 64);
    assert_ne!(
        &after.hist, &before,
        "the plotted histogram must change with M"
    );
    // At M = 64 the output is close to g: its first peak bin holds more than at M = 8.
    let peak = |hist: &ris_lab::core::density::Histogram| hist.counts()[10];
    assert!(peak(&after.hist) > peak(&before));
}

#[test]
fn invalid_expression_shows_error_and_starts_no_job() {
    let mut h = logic_harness(settings("egsr2005-fig1", 20_000));
    settle(&mut h);
    let generation = h.state().generation();
    let shown = h
        .state()
        .results
        .distribution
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
    let err = app.status.error.clone().unwrap_or_default();
    assert!(err.contains("cannot parse"), "{err}");
    // The error is on screen (under the box) and the last valid result stays visible.
    assert!(h.query_all_by_label_contains("expected `)`").count() >= 1);
    assert_eq!(
        h.state()
            .results
            .distribution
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
    let d = &h.state().results.distribution.as_ref().unwrap().sample;
    assert_eq!(d.config.m, last_m);
    assert_eq!(d.n_done, 200_000);
    assert!(!h.state().is_busy());
}

#[test]
fn export_writes_a_png_of_the_requested_size() {
    if let Err(e) = headless::render_state() {
        assert!(
            std::env::var_os("RIS_LAB_REQUIRE_GPU_TESTS").is_none(),
            "{e}"
        );
        eprintln!("skipping: {e}");
        return;
    }
    let out = std::env::temp_dir().join(format!("ris-lab-export-{}.png", std::process::id()));
    let mut s = settings("egsr2005-fig1", 20_000);
    s.view = ViewKind::Figure1;
    headless::export_png(s, 640, 400, WAIT, &out).unwrap();
    let img = image::open(&out).unwrap();
    assert_eq!((img.width(), img.height()), (640, 400));
    std::fs::remove_file(&out).unwrap();
}

fn snapshot_view(name: &str, mut s: Settings) {
    s.view = match name {
        "distribution" => ViewKind::Distribution,
        "integrate" => ViewKind::Integrate,
        _ => ViewKind::Figure1,
    };
    let Some(mut h) = render_harness(s, 1280.0, 800.0) else {
        return;
    };
    settle(&mut h);
    assert_eq!(h.state().status.error, None);
    h.snapshot(name);
}

#[test]
fn snapshot_distribution() {
    let mut s = settings("egsr2005-fig1", 100_000);
    s.show_kde = true;
    snapshot_view("distribution", s);
}

#[test]
fn snapshot_figure1_exact() {
    snapshot_view("figure1_exact", settings("egsr2005-fig1", 100_000));
}

#[test]
fn snapshot_figure1_paper_kde() {
    let mut s = settings("egsr2005-fig1", 100_000);
    s.figure.estimate = FigureEstimate::Kde;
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
        efficiency: 1.0 / (v * s),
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
        t_x,
        t_y,
        a,
        b,
        predicted_optimal_m: Some((b * t_y / (a * t_x)).sqrt()),
        measured_optimal_m: 4,
        answers: Vec::new(),
        warnings: Vec::new(),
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
                ris_lab::app::tradeoff::show(ui, &mut s, Some(&t));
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
    let s = Settings {
        m: 321,
        target: "x^2".into(),
        ..Settings::default()
    };
    eframe::set_value(&mut store, STORAGE_KEY, &s);
    let back = load_settings(Some(&store));
    assert_eq!((back.m, back.target.as_str()), (321, "x^2"));
    store.set_string(STORAGE_KEY, "(m: \"not a number\", garbage".into());
    assert_eq!(load_settings(Some(&store)), Settings::default());
    assert_eq!(load_settings(None), Settings::default());
}

#[test]
fn save_plot_writes_a_png_and_a_bad_folder_is_reported() {
    let dir = std::env::temp_dir().join(format!("ris-lab-shots-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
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
    let pngs: Vec<_> = std::fs::read_dir(&dir)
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
    std::fs::remove_dir_all(&dir).unwrap();
}
