//! The desktop app: a side panel of parameters, one tab per view, a status bar. Views
//! only draw; every computation runs in the [`Worker`].

pub mod distribution;
pub mod explainer;
pub mod export;
pub mod figure1;
pub mod headless;
pub mod integrate;
pub mod lesson;
pub mod scene;
pub mod settings;
pub mod shortcuts;
pub mod side_panel;
pub mod status;
pub mod tradeoff;

use std::sync::Arc;
use std::time::Instant;

use crate::core::density::kde::KdeOptions;
use crate::core::lesson::Lesson;
use crate::core::sample::SampleConfig;
use crate::core::scene::SceneMethod;
use crate::core::tradeoff::TradeoffConfig;
use crate::core::{Presets, Problem};
use crate::worker::{
    DistributionOutput, FigureOutput, IntegrateOutput, Job, JobResult, Output, Worker,
};
use egui::RichText;
use explainer::{ExplainerAction, ExplainerState};
use lesson::LessonNav;
use settings::{FigureEstimate, Settings, ViewKind, ZOOM_RANGE, parse_m_list};
use shortcuts::Command;

/// Key of the persisted settings in eframe's storage.
pub const STORAGE_KEY: &str = "ris-lab-settings";

/// The latest result of each view.
#[derive(Default)]
pub struct Results {
    pub distribution: Option<Box<DistributionOutput>>,
    pub figure: Option<Box<FigureOutput>>,
    pub integrate: Option<Box<IntegrateOutput>>,
    pub tradeoff: Option<Box<crate::core::tradeoff::Tradeoff>>,
    pub scene: Option<Box<crate::worker::SceneOutput>>,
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
    pub warnings: Vec<crate::core::warning::Warning>,
    /// The last job's error, or an input error that keeps a job from starting.
    pub error: Option<String>,
    /// The last export's outcome.
    pub message: Option<String>,
    /// Seconds from the last submission to its first result.
    pub first_result_seconds: Option<f64>,
    /// Shown instead of the job's progress (the explainer has no job).
    pub label: Option<String>,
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
    problem_key: Option<String>,
    /// The scene of the scene view, loaded when its name changes.
    scene: Result<crate::core::scene::Scene, String>,
    scene_key: Option<String>,
    submitted_key: Option<String>,
    got_first_result: bool,
    pub exporter: export::Exporter,
    /// Screen rectangle of the current view's main plot (for "save plot").
    pub plot_rect: Option<egui::Rect>,
    /// Duration of the last `ui` call in milliseconds.
    pub last_frame_ms: f32,
    /// The explainer view's step-through sampler.
    pub explainer: ExplainerState,
    /// The lesson the header steps through.
    pub lesson: Lesson,
    /// The shortcuts overlay is open.
    pub show_shortcuts: bool,
    /// How the scene view's radiance plot maps receiver x to the screen (last frame).
    pub scene_floor: Option<egui_plot::PlotTransform>,
    /// Zoom factor last given to egui (None before the first frame).
    applied_zoom: Option<f32>,
    /// Full-screen state last requested from the window.
    applied_fullscreen: Option<bool>,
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
            scene: Err("not loaded yet".into()),
            scene_key: None,
            submitted_key: None,
            got_first_result: false,
            exporter: export::Exporter::new(ctx),
            plot_rect: None,
            last_frame_ms: 0.0,
            explainer: ExplainerState::default(),
            lesson: Lesson::builtin().unwrap_or_else(|_| Lesson::empty()),
            show_shortcuts: false,
            scene_floor: None,
            applied_zoom: None,
            applied_fullscreen: None,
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
        let scene_name = self.settings.scene.scene.trim().to_string();
        if self.scene_key.as_deref() != Some(scene_name.as_str()) {
            self.scene = crate::core::scene::Scene::load(&scene_name).map_err(|e| e.to_string());
            self.scene_key = Some(scene_name);
        }
        let key = match self.settings.scene.point {
            Some(x) => format!("scene {:?} point {x}", self.scene_key),
            None => format!("{:?}", self.settings.spec()),
        };
        if self.problem_key.as_ref() != Some(&key) {
            self.problem = match (self.settings.scene.point, &self.scene) {
                (Some(x), Ok(scene)) => {
                    crate::core::scene::receiver_problem(scene, x).map_err(|e| e.to_string())
                }
                (Some(_), Err(e)) => Err(e.clone()),
                (None, _) => self.settings.spec().build().map_err(|e| e.to_string()),
            };
            self.problem_key = Some(key);
        }
    }

    /// The scene of the scene view, or why it cannot be loaded.
    pub fn scene(&self) -> &Result<crate::core::scene::Scene, String> {
        &self.scene
    }

    /// The scene view's job and its key.
    fn scene_job(&self) -> Result<(String, Job), String> {
        let s = &self.settings;
        let scene = self.scene.clone()?;
        let sc = &s.scene;
        let job = Job::Scene {
            scene: Box::new(scene),
            methods: vec![SceneMethod::Is, SceneMethod::Ris, SceneMethod::StreamingRis],
            m: sc.m.max(1),
            spp: sc.spp.max(1),
            pixels: crate::core::limits::PIXELS.clamp(sc.pixels as u64) as usize,
            seed: s.seed,
            equal_time: sc
                .equal_time
                .then_some(crate::core::limits::SECONDS.clamp(sc.seconds)),
        };
        Ok((
            format!(
                "scene {:?} {} {} {} {} {} {}",
                self.scene_key, sc.m, sc.spp, sc.pixels, s.seed, sc.equal_time, sc.seconds
            ),
            job,
        ))
    }

    /// The job the current view needs, with a key that changes whenever it must rerun.
    fn desired_job(&self) -> Result<Option<(String, Job)>, String> {
        let s = &self.settings;
        if s.view == ViewKind::Explainer {
            // The explainer draws on the UI thread, a fraction of a millisecond per draw.
            return Ok(None);
        }
        if s.view == ViewKind::Scene {
            return self.scene_job().map(Some);
        }
        let problem = self.problem.clone()?;
        let spec = format!("{:?}", self.problem_key);
        Ok(Some(match s.view {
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
            ViewKind::Explainer => return Ok(None),
            ViewKind::Scene => return Ok(None),
        }))
    }

    /// What the status bar shows: the worker's job, or, in the explainer (which has no
    /// job), its draws and the error that keeps it from drawing.
    pub fn shown_status(&self) -> Status {
        if self.settings.view != ViewKind::Explainer {
            return self.status.clone();
        }
        let (draws, nulls) = self
            .explainer
            .explainer()
            .map(|e| (e.draws(), e.null_draws()))
            .unwrap_or((0, 0));
        let state = if self.explainer.playing {
            "playing"
        } else {
            "paused"
        };
        Status {
            label: Some(format!("explainer {state}")),
            samples: draws,
            null_samples: nulls,
            error: match &self.problem {
                Err(e) => Some(e.clone()),
                Ok(_) => self.explainer.error.clone(),
            },
            message: self.status.message.clone(),
            ..Status::default()
        }
    }

    /// Submits the job for the current settings if they changed; an invalid input is shown
    /// and starts nothing (the last valid result stays on screen).
    fn update_job(&mut self) {
        self.refresh_problem();
        if self.settings.view == ViewKind::Explainer {
            let key = format!("{:?}", self.problem_key);
            self.explainer.sync(&self.problem, &key, &self.settings);
        }
        match self.desired_job() {
            Ok(None) => {}
            Ok(Some((key, job))) => {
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
            Output::Scene(o) => self.results.scene = Some(o),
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
            for (k, v) in ViewKind::ALL.into_iter().enumerate() {
                ui.selectable_value(&mut self.settings.view, v, v.title())
                    .on_hover_text(format!("Show the {} view (key {}).", v.title(), k + 1));
            }
            ui.separator();
            if ui
                .button("Save window")
                .on_hover_text("Save a PNG screenshot of the whole window (Ctrl+S).")
                .clicked()
            {
                self.run(Command::Screenshot, ui.ctx());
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
                .on_hover_text("Save the data of the current view as CSV (Ctrl+E).")
                .clicked()
            {
                self.run(Command::ExportCsv, ui.ctx());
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
            let panel = if self.settings.panel_hidden {
                "Show panel"
            } else {
                "Hide panel"
            };
            if ui
                .button(panel)
                .on_hover_text("Collapse or restore the parameter panel (H).")
                .clicked()
            {
                self.run(Command::TogglePanel, ui.ctx());
            }
            if ui
                .selectable_label(self.settings.presentation.on, "Presentation")
                .on_hover_text("Full screen with larger text, for a projector (F11).")
                .clicked()
            {
                self.run(Command::TogglePresentation, ui.ctx());
            }
            if self.settings.presentation.on {
                ui.add(
                    egui::Slider::new(&mut self.settings.presentation.zoom, ZOOM_RANGE)
                        .step_by(0.05)
                        .text("zoom"),
                )
                .on_hover_text(
                    "Text and widget size in presentation mode (Ctrl+Plus / Ctrl+Minus).",
                );
            }
            if self.settings.lesson_step.is_none()
                && !self.lesson.is_empty()
                && ui
                    .button("Lesson")
                    .on_hover_text(
                        "Step through the lesson: uniform Monte Carlo, importance sampling, SIR \
                         as M grows, RIS, and where it fails (PageDown / PageUp).",
                    )
                    .clicked()
            {
                self.navigate(LessonNav::Start);
            }
            if ui
                .button("Shortcuts")
                .on_hover_text("List the keyboard shortcuts (? or F1).")
                .clicked()
            {
                self.run(Command::ToggleShortcuts, ui.ctx());
            }
        });
    }

    /// Carries out a shortcut's command (buttons call this too).
    pub fn run(&mut self, cmd: Command, ctx: &egui::Context) {
        let s = &mut self.settings;
        match cmd {
            Command::HalveM => s.halve_m(),
            Command::DoubleM => s.double_m(),
            Command::MoreN | Command::FewerN => {
                let up = cmd == Command::MoreN;
                let scale = |n: &mut u64, lo: u64, hi: u64| {
                    *n = if up {
                        n.saturating_mul(10).min(hi)
                    } else {
                        (*n / 10).max(lo)
                    };
                };
                match s.view {
                    ViewKind::Figure1 => scale(&mut s.figure.n, 1_000, 100_000_000),
                    ViewKind::Integrate => scale(&mut s.integrate.n, 1_000, 10_000_000),
                    ViewKind::Explainer => {
                        s.explainer.speed = if up {
                            (s.explainer.speed * 10.0).min(1000.0)
                        } else {
                            (s.explainer.speed / 10.0).max(1.0)
                        }
                    }
                    _ => scale(&mut s.n, 1_000, 100_000_000),
                }
            }
            Command::PlayPause => {
                if s.view == ViewKind::Explainer {
                    self.explainer.act(ExplainerAction::TogglePlay);
                }
            }
            Command::NextDraw | Command::NextCandidate | Command::ResetExplainer => {
                if s.view == ViewKind::Explainer {
                    self.update_job();
                    self.explainer.act(match cmd {
                        Command::NextDraw => ExplainerAction::NextDraw,
                        Command::NextCandidate => ExplainerAction::NextCandidate,
                        _ => ExplainerAction::Reset,
                    });
                }
            }
            Command::Reseed => s.seed = side_panel::fresh_seed(s.seed),
            Command::View(k) => {
                if let Some(v) = ViewKind::ALL.get(k) {
                    s.view = *v;
                }
            }
            Command::Screenshot => self.exporter.request_screenshot(ctx, None, s),
            Command::ExportCsv => {
                let outcome = if s.view == ViewKind::Explainer {
                    self.exporter
                        .save_explainer_csv(s, self.explainer.explainer())
                } else {
                    self.exporter.save_csv(s, &self.results)
                };
                self.status.message = Some(outcome);
            }
            Command::ToggleShortcuts => self.show_shortcuts = !self.show_shortcuts,
            Command::TogglePresentation => s.presentation.on = !s.presentation.on,
            Command::TogglePanel => s.panel_hidden = !s.panel_hidden,
            Command::NextLessonStep => self.navigate(LessonNav::Next),
            Command::PreviousLessonStep => self.navigate(LessonNav::Previous),
            Command::Escape => {
                if self.show_shortcuts {
                    self.show_shortcuts = false;
                } else {
                    s.presentation.on = false;
                }
            }
        }
    }

    /// Moves through the lesson: loads the step's preset, view, M and method.
    pub fn navigate(&mut self, nav: LessonNav) {
        let n = self.lesson.len();
        if n == 0 {
            return;
        }
        let current = self.settings.lesson_step;
        let next = match (nav, current) {
            (LessonNav::Start, _) => Some(0),
            (LessonNav::End, _) => None,
            (LessonNav::Next, None) => Some(0),
            (LessonNav::Next, Some(k)) => Some((k + 1).min(n - 1)),
            (LessonNav::Previous, None) => None,
            (LessonNav::Previous, Some(k)) => Some(k.saturating_sub(1)),
        };
        self.settings.lesson_step = next;
        let Some(k) = next else { return };
        if Some(k) == current {
            return;
        }
        let step = self.lesson.steps()[k].clone();
        if let Ok(p) = self.presets.get(&step.preset).cloned() {
            self.settings.apply_preset(&p);
        }
        if let Some(v) = ViewKind::from_cli_name(&step.view) {
            self.settings.view = v;
        }
        if let Some(m) = step.m {
            self.settings.m = m;
        }
        if let Some(method) = step.method {
            self.settings.method = method;
        }
        self.explainer.playing = false;
    }

    /// Gives egui the zoom and the window the full-screen state the settings ask for; a
    /// zoom changed with Ctrl+Plus/Minus while presenting is kept.
    fn apply_presentation(&mut self, ctx: &egui::Context) {
        let p = &mut self.settings.presentation;
        p.zoom = p.zoom.clamp(*ZOOM_RANGE.start(), *ZOOM_RANGE.end());
        let want = if p.on { p.zoom } else { 1.0 };
        let actual = ctx.zoom_factor();
        if p.on
            && self.applied_zoom == Some(want)
            && (actual - want).abs() > 1e-3
            && ZOOM_RANGE.contains(&actual)
        {
            p.zoom = actual;
            self.applied_zoom = Some(actual);
        } else if self.applied_zoom != Some(want) {
            ctx.set_zoom_factor(want);
            self.applied_zoom = Some(want);
        }
        if self.applied_fullscreen != Some(p.on) {
            if self.applied_fullscreen.is_some() || p.on {
                ctx.send_viewport_cmd(egui::ViewportCommand::Fullscreen(p.on));
            }
            self.applied_fullscreen = Some(p.on);
        }
    }

    /// Shows the 1-D resampling problem of receiver point `x` of the scene in the
    /// distribution view.
    pub fn open_receiver_point(&mut self, x: f64) {
        self.settings.scene.point = Some((x * 1e4).round() / 1e4);
        self.settings.view = ViewKind::Distribution;
        self.settings.lesson_step = None;
    }

    /// Writes the current problem as a preset file in the export folder.
    fn save_preset(&mut self) {
        let name = self.settings.save_name.trim().to_string();
        let outcome = (|| -> Result<String, String> {
            if name.is_empty()
                || !name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
            {
                return Err(format!(
                    "`{name}` is not a preset name: use letters, digits, - and _"
                ));
            }
            if let Err(e) = &self.problem {
                return Err(format!("the problem is not valid: {e}"));
            }
            let preset = crate::core::Preset {
                name: name.clone(),
                title: name.clone(),
                description: format!("saved from ris-lab: g = {}", self.settings.target.trim()),
                caption: String::new(),
                spec: self.settings.spec(),
                m: self.settings.m,
                figure_m: parse_m_list(&self.settings.figure.m_values)
                    .unwrap_or_else(|_| vec![1, 2, 8]),
            };
            let text =
                Presets::to_toml(std::slice::from_ref(&preset)).map_err(|e| e.to_string())?;
            // The file must read back as it will on the command line.
            let parsed = Presets::parse(&text, &name).map_err(|e| e.to_string())?;
            let path =
                std::path::Path::new(self.settings.export_dir.trim()).join(format!("{name}.toml"));
            export::write_atomic(&path, text.as_bytes())
                .map_err(|e| format!("could not save the preset: {e}"))?;
            self.presets.extend(parsed);
            self.settings.preset = name.clone();
            Ok(format!(
                "saved preset {}: ris-lab sample --preset-file {} --preset {name}",
                path.display(),
                path.display()
            ))
        })();
        self.status.message = Some(outcome.unwrap_or_else(|e| e));
    }
}

impl eframe::App for RisLabApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let start = Instant::now();
        let ctx = ui.ctx().clone();
        for cmd in shortcuts::read(&ctx) {
            self.run(cmd, &ctx);
        }
        self.apply_presentation(&ctx);
        if let Some(msg) = self.exporter.poll() {
            self.status.message = Some(msg);
        }
        self.receive();
        egui::Panel::top("toolbar").show(ui, |ui| self.toolbar(ui));
        egui::Panel::bottom("status").show(ui, |ui| {
            status::show(ui, &self.shown_status(), self.settings.reproducible_display)
        });
        if !self.settings.panel_hidden {
            let mut save = false;
            egui::Panel::left("parameters")
                .resizable(true)
                .default_size(300.0)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| {
                        side_panel::show(ui, &mut self.settings, &self.presets, &self.problem);
                        save = side_panel::save_preset_ui(ui, &mut self.settings);
                        side_panel::export_ui(ui, &mut self.settings);
                    });
                });
            if save {
                self.save_preset();
            }
        }
        // A changed problem or M rebuilds the explainer before it is drawn.
        self.update_job();
        if self.settings.view == ViewKind::Explainer
            && self.explainer.tick(self.settings.explainer.speed)
        {
            ctx.request_repaint();
        }
        let mut nav = None;
        let mut action = None;
        let mut scene_action = None;
        egui::CentralPanel::default().show(ui, |ui| {
            match (self.settings.scene.point, &self.scene) {
                (Some(x), Ok(scene)) if self.settings.view == ViewKind::Distribution => {
                    ui.horizontal_wrapped(|ui| {
                        ui.heading(format!(
                            "Receiver point x = {x} of the scene {}",
                            scene.name
                        ));
                        if ui
                            .button("Back to the scene")
                            .on_hover_text("Return to the scene view.")
                            .clicked()
                        {
                            self.settings.view = ViewKind::Scene;
                        }
                        if ui
                            .button("Back to the preset")
                            .on_hover_text("Show the preset's problem again.")
                            .clicked()
                        {
                            self.settings.scene.point = None;
                        }
                    });
                    ui.label(crate::core::scene::receiver_problem_label(scene, x));
                    ui.label(
                        "The target g (blue) is the unshadowed contribution that RIS resamples \
                         towards; the histogram follows it. The true integrand also has \
                         visibility: where occluders block the light, f = 0 though g > 0, and \
                         the shadow ray of the selected candidate finds that out.",
                    );
                    ui.separator();
                }
                (_, Ok(scene))
                    if self.settings.view == ViewKind::Scene
                        && self.settings.lesson_step.is_none() =>
                {
                    ui.heading(format!("Direct lighting in flatland: {}", scene.name));
                    ui.label(&scene.description);
                    ui.separator();
                }
                _ => nav = lesson::header(ui, &self.settings, &self.presets, &self.lesson),
            }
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
                ViewKind::Explainer => {
                    let (rect, a) = explainer::show(ui, &mut self.settings, &self.explainer);
                    action = a;
                    rect
                }
                ViewKind::Scene => {
                    if let Err(e) = &self.scene {
                        ui.label(RichText::new(e).color(ui.visuals().error_fg_color));
                    }
                    let r = scene::show(ui, &mut self.settings, self.results.scene.as_deref());
                    scene_action = r.action;
                    self.scene_floor = r.floor;
                    r.rect
                }
            };
        });
        if let Some(n) = nav {
            self.navigate(n);
        }
        if let Some(a) = action {
            self.update_job();
            self.explainer.act(a);
        }
        if let Some(scene::SceneAction::OpenPoint(x)) = scene_action {
            self.open_receiver_point(x);
        }
        if self.show_shortcuts {
            let views: Vec<&str> = ViewKind::ALL.iter().map(|v| v.title()).collect();
            self.show_shortcuts = shortcuts::overlay(&ctx, &views);
        }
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
