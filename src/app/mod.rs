//! The desktop app: a side panel of parameters, one tab per view, a status bar. Views
//! only draw; every computation runs in the [`Worker`].

pub mod distribution;
pub mod export;
pub mod figure1;
pub mod headless;
pub mod integrate;
pub mod settings;
pub mod side_panel;
pub mod status;
pub mod tradeoff;

use std::sync::Arc;
use std::time::Instant;

use egui::{Key, KeyboardShortcut, Modifiers};

use crate::core::density::kde::KdeOptions;
use crate::core::sample::SampleConfig;
use crate::core::tradeoff::TradeoffConfig;
use crate::core::{Presets, Problem, ProblemSpec};
use crate::worker::{
    DistributionOutput, FigureOutput, IntegrateOutput, Job, JobResult, Output, Worker,
};
use settings::{FigureEstimate, Settings, ViewKind, parse_m_list};

/// Key of the persisted settings in eframe's storage.
pub const STORAGE_KEY: &str = "ris-lab-settings";

/// Ctrl+S: save a screenshot of the window.
pub const SCREENSHOT_SHORTCUT: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::S);

/// The latest result of each view.
#[derive(Default)]
pub struct Results {
    pub distribution: Option<Box<DistributionOutput>>,
    pub figure: Option<Box<FigureOutput>>,
    pub integrate: Option<Box<IntegrateOutput>>,
    pub tradeoff: Option<Box<crate::core::tradeoff::Tradeoff>>,
}

/// What the status bar shows.
#[derive(Debug, Default, Clone)]
pub struct Status {
    pub progress: f32,
    pub busy: bool,
    pub job: &'static str,
    pub samples: u64,
    pub samples_per_second: f64,
    pub null_samples: u64,
    pub warnings: Vec<String>,
    /// The last job's error, or an input error that keeps a job from starting.
    pub error: Option<String>,
    /// The last export's outcome.
    pub message: Option<String>,
    /// Seconds from the last submission to its first result.
    pub first_result_seconds: Option<f64>,
}

/// The persisted settings, or the defaults when there are none or they do not parse.
pub fn load_settings(storage: Option<&dyn eframe::Storage>) -> Settings {
    storage
        .and_then(|s| eframe::get_value::<Settings>(s, STORAGE_KEY))
        .unwrap_or_default()
}

/// The app.
pub struct RisLabApp {
    pub settings: Settings,
    pub presets: Presets,
    worker: Worker,
    pub results: Results,
    pub status: Status,
    problem: Result<Problem, String>,
    problem_key: Option<ProblemSpec>,
    submitted_key: Option<String>,
    got_first_result: bool,
    pub exporter: export::Exporter,
    /// Screen rectangle of the current view's main plot (for "save plot").
    pub plot_rect: Option<egui::Rect>,
    /// Duration of the last `ui` call in milliseconds.
    pub last_frame_ms: f32,
}

impl RisLabApp {
    /// The app as eframe creates it: settings from storage (defaults if absent or corrupt).
    pub fn new(cc: &eframe::CreationContext<'_>) -> RisLabApp {
        RisLabApp::with_settings(load_settings(cc.storage), &cc.egui_ctx)
    }

    /// The app with the given settings, repainting `ctx` when results arrive.
    pub fn with_settings(settings: Settings, ctx: &egui::Context) -> RisLabApp {
        let repaint = ctx.clone();
        let worker = Worker::new(Arc::new(move || repaint.request_repaint()));
        // The shipped file is checked by tests; an empty list keeps the app usable.
        let presets = Presets::builtin().unwrap_or_else(|_| Presets::empty());
        ctx.set_theme(if settings.dark {
            egui::Theme::Dark
        } else {
            egui::Theme::Light
        });
        RisLabApp {
            settings,
            presets,
            worker,
            results: Results::default(),
            status: Status::default(),
            problem: Err("not built yet".into()),
            problem_key: None,
            submitted_key: None,
            got_first_result: false,
            exporter: export::Exporter::new(ctx),
            plot_rect: None,
            last_frame_ms: 0.0,
        }
    }

    /// Cancels the running job.
    pub fn worker_cancel(&mut self) {
        self.worker.cancel();
    }

    /// Generation of the last submitted job (grows by one per submission).
    pub fn generation(&self) -> u64 {
        self.worker.generation()
    }

    /// Whether a job is running.
    pub fn is_busy(&self) -> bool {
        self.worker.is_busy()
    }

    /// Whether the worker has finished the job for the current parameters.
    pub fn is_idle(&self) -> bool {
        !self.worker.is_busy() && self.submitted_key.is_some()
    }

    /// The problem of the current settings, or why it is invalid.
    pub fn problem(&self) -> &Result<Problem, String> {
        &self.problem
    }

    /// Rebuilds the problem when its text changed (parsing and a 4097-point check: well
    /// under a millisecond for expressions of usual size).
    fn refresh_problem(&mut self) {
        let spec = self.settings.spec();
        if self.problem_key.as_ref() != Some(&spec) {
            self.problem = spec.build().map_err(|e| e.to_string());
            self.problem_key = Some(spec);
        }
    }

    /// The job the current view needs, with a key that changes whenever it must rerun.
    fn desired_job(&self) -> Result<(String, Job), String> {
        let problem = self.problem.clone()?;
        let s = &self.settings;
        let spec = format!("{:?}", self.problem_key);
        Ok(match s.view {
            ViewKind::Distribution => {
                let config = SampleConfig {
                    m: s.m.max(1),
                    n: s.n.max(1),
                    seed: s.seed,
                    method: s.method,
                    bins: s.bins.max(1),
                };
                let kde = s.show_kde.then_some(KdeOptions {
                    bandwidth: None,
                    reflect: s.kde_reflect,
                    points: 512,
                });
                (
                    format!("dist {spec} {config:?} {kde:?}"),
                    Job::Distribution {
                        problem,
                        config,
                        kde,
                    },
                )
            }
            ViewKind::Figure1 => {
                let m_values = parse_m_list(&s.figure.m_values)?;
                let sampled = s.figure.estimate != FigureEstimate::Exact;
                let kde = KdeOptions {
                    bandwidth: Some(s.figure.bandwidth),
                    reflect: s.figure.reflect,
                    points: 512,
                };
                let n = if sampled { s.figure.n.max(1) } else { 0 };
                (
                    format!("fig {spec} {m_values:?} {n} {} {} {kde:?}", s.seed, s.bins),
                    Job::Figure {
                        problem,
                        m_values,
                        n,
                        seed: s.seed,
                        bins: s.bins.max(1),
                        kde,
                    },
                )
            }
            ViewKind::Integrate => {
                let n = s.integrate.n.max(1);
                (
                    format!("int {spec} {} {n} {}", s.m, s.seed),
                    Job::Integrate {
                        problem,
                        m: s.m.max(1),
                        n,
                        seed: s.seed,
                    },
                )
            }
            ViewKind::Tradeoff => {
                let m_values = parse_m_list(&s.tradeoff.m_values)?;
                let config = TradeoffConfig {
                    m_values,
                    seed: s.seed,
                    seconds_per_point: s.tradeoff.seconds_per_point.clamp(0.01, 10.0),
                    budget: Some(s.tradeoff.budget).filter(|b| *b > 0.0),
                    target_error: Some(s.tradeoff.target_error).filter(|e| *e > 0.0),
                    ..TradeoffConfig::default()
                };
                (
                    format!("trade {spec} {config:?}"),
                    Job::Tradeoff { problem, config },
                )
            }
        })
    }

    /// Submits the job for the current settings if they changed; an invalid input is shown
    /// and starts nothing (the last valid result stays on screen).
    fn update_job(&mut self) {
        self.refresh_problem();
        match self.desired_job() {
            Ok((key, job)) => {
                if self.submitted_key.as_ref() != Some(&key) {
                    self.status.error = None;
                    self.status.job = job.label();
                    self.status.busy = true;
                    self.status.progress = 0.0;
                    self.got_first_result = false;
                    self.worker.submit(job);
                    self.submitted_key = Some(key);
                }
            }
            Err(e) => {
                self.status.error = Some(e);
            }
        }
    }

    fn receive(&mut self) {
        for r in self.worker.poll() {
            self.apply(r);
        }
        self.status.busy = self.worker.is_busy();
    }

    fn apply(&mut self, r: JobResult) {
        if !self.got_first_result {
            self.got_first_result = true;
            self.status.first_result_seconds = Some(r.elapsed);
        }
        self.status.progress = r.progress;
        self.status.samples = r.samples;
        self.status.samples_per_second = r.samples_per_second;
        self.status.null_samples = r.null_samples;
        self.status.warnings = r.warnings;
        match r.output {
            Output::Distribution(d) => self.results.distribution = Some(d),
            Output::Figure(f) => self.results.figure = Some(f),
            Output::Integrate(i) => self.results.integrate = Some(i),
            Output::Tradeoff(t) => self.results.tradeoff = Some(t),
            Output::Error(e) => self.status.error = Some(e),
        }
    }

    /// Blocks until the current job is done (for headless export and tests).
    pub fn wait_for_worker(&mut self, timeout: std::time::Duration) {
        self.update_job();
        for r in self.worker.wait(timeout) {
            self.apply(r);
        }
        self.status.busy = self.worker.is_busy();
    }

    fn toolbar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            for v in ViewKind::ALL {
                ui.selectable_value(&mut self.settings.view, v, v.title())
                    .on_hover_text(format!("Show the {} view.", v.title()));
            }
            ui.separator();
            if ui
                .button("Save window")
                .on_hover_text("Save a PNG screenshot of the whole window (Ctrl+S).")
                .clicked()
            {
                self.exporter
                    .request_screenshot(ui.ctx(), None, &self.settings);
            }
            if ui
                .button("Save plot")
                .on_hover_text("Save a PNG of the current plot alone.")
                .clicked()
            {
                self.exporter
                    .request_screenshot(ui.ctx(), self.plot_rect, &self.settings);
            }
            if ui
                .button("Save CSV")
                .on_hover_text("Save the data of the current view as CSV.")
                .clicked()
            {
                let outcome = self.exporter.save_csv(&self.settings, &self.results);
                self.status.message = Some(outcome);
            }
            ui.separator();
            let label = if self.settings.dark {
                "Light theme"
            } else {
                "Dark theme"
            };
            if ui
                .button(label)
                .on_hover_text("Switch between the dark and the light theme.")
                .clicked()
            {
                self.settings.dark = !self.settings.dark;
                ui.ctx().set_theme(if self.settings.dark {
                    egui::Theme::Dark
                } else {
                    egui::Theme::Light
                });
            }
        });
    }
}

impl eframe::App for RisLabApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let start = Instant::now();
        if ui.input_mut(|i| i.consume_shortcut(&SCREENSHOT_SHORTCUT)) {
            self.exporter
                .request_screenshot(ui.ctx(), None, &self.settings);
        }
        if let Some(msg) = self.exporter.poll() {
            self.status.message = Some(msg);
        }
        self.receive();
        egui::Panel::top("toolbar").show(ui, |ui| self.toolbar(ui));
        egui::Panel::bottom("status").show(ui, |ui| {
            status::show(ui, &self.status, self.settings.reproducible_display)
        });
        egui::Panel::left("parameters")
            .resizable(true)
            .default_size(300.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    side_panel::show(ui, &mut self.settings, &self.presets, &self.problem);
                    side_panel::export_ui(ui, &mut self.settings);
                });
            });
        egui::CentralPanel::default().show(ui, |ui| {
            self.plot_rect = match self.settings.view {
                ViewKind::Distribution => {
                    distribution::show(ui, &mut self.settings, self.results.distribution.as_deref())
                }
                ViewKind::Figure1 => {
                    figure1::show(ui, &mut self.settings, self.results.figure.as_deref())
                }
                ViewKind::Integrate => {
                    integrate::show(ui, &mut self.settings, self.results.integrate.as_deref())
                }
                ViewKind::Tradeoff => {
                    tradeoff::show(ui, &mut self.settings, self.results.tradeoff.as_deref())
                }
            };
        });
        // Parameters changed this frame start their job now, not a frame later.
        self.update_job();
        self.last_frame_ms = start.elapsed().as_secs_f32() * 1e3;
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, STORAGE_KEY, &self.settings);
    }
}

/// Opens the app window; `preset` overrides the persisted preset. Without a display this
/// returns an error suggesting `ris-lab export`.
pub fn run_native(preset: Option<&str>) -> anyhow::Result<()> {
    let has_display = std::env::var_os("DISPLAY").is_some()
        || std::env::var_os("WAYLAND_DISPLAY").is_some()
        || cfg!(any(target_os = "windows", target_os = "macos"));
    if !has_display {
        anyhow::bail!(
            "no display found (DISPLAY and WAYLAND_DISPLAY are unset); \
             use `ris-lab export --view figure1 --out figure1.png` to render views to PNG headless"
        );
    }
    let preset = preset.map(str::to_string);
    if let Some(name) = &preset {
        // Fail early, on the command line, for an unknown preset.
        Presets::builtin()?.get(name)?;
    }
    let options = |renderer| eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("ris-lab")
            .with_inner_size([1280.0, 800.0])
            .with_min_inner_size([640.0, 400.0]),
        persist_window: true,
        renderer,
        ..Default::default()
    };
    let creator = |preset: Option<String>| -> eframe::AppCreator<'static> {
        Box::new(move |cc| {
            let mut app = RisLabApp::new(cc);
            if let Some(name) = &preset
                && let Ok(p) = app.presets.get(name).cloned()
            {
                app.settings.apply_preset(&p);
            }
            Ok(Box::new(app))
        })
    };
    // wgpu first; OpenGL (glow) when no wgpu adapter can draw to the window.
    match eframe::run_native(
        "ris-lab",
        options(eframe::Renderer::Wgpu),
        creator(preset.clone()),
    ) {
        Ok(()) => Ok(()),
        Err(wgpu_err) => {
            eprintln!("wgpu renderer unavailable ({wgpu_err}); trying OpenGL");
            eframe::run_native("ris-lab", options(eframe::Renderer::Glow), creator(preset))
                .map_err(|e| anyhow::anyhow!("cannot open the window: {e} (wgpu: {wgpu_err})"))
        }
    }
}
