//! The desktop app: a side panel of parameters, one tab per view, a status bar.
//!
//! Data flows one way: the settings say which problem and which view; the view says which
//! [`Job`] it needs; the [`Worker`] runs it and sends results back to that view, which draws
//! them. The only work on the UI thread is building a problem the user typed (when its text
//! changes: parsing and a 4097-point check) and the explainer's draws (a fraction of a
//! millisecond each); scenes, receiver-point problems and every sampling run are the
//! worker's. The parts: [`view`] (the view trait), [`views`] (the list of views and the
//! settings of the app), one file per view, [`settings`], [`widgets`], [`animation`] and
//! [`export_flags`] (the leaves the views import), [`commands`] (what keys and buttons do),
//! [`toolbar`], [`header`] (what is above the plot), [`side_panel`], [`status`], [`export`]
//! and [`headless`] (pictures and data), [`native`].

pub mod animation;
pub mod commands;
pub mod distribution;
pub mod explainer;
pub mod export;
pub mod export_flags;
pub mod figure1;
pub mod header;
pub mod headless;
pub mod integrate;
pub mod lesson;
pub mod native;
pub mod scene;
pub mod settings;
pub mod shortcuts;
pub mod side_panel;
pub mod status;
pub mod style;
pub mod toolbar;
pub mod tradeoff;
pub mod typed_text;
pub mod view;
pub mod views;
pub mod widgets;

use std::sync::Arc;
use std::time::Instant;

use crate::core::lesson::Lesson;
use crate::core::scene::Scene;
use crate::core::{Presets, Problem, ProblemSpec};
use crate::worker::{Job, JobError, JobResult, Output, ProblemSource, SceneSource, Worker};
pub use native::{NoDisplay, run_native};
pub use status::Status;
use view::ViewCtx;
use views::Views;
pub use views::{AppSettings, LEGACY_STORAGE_KEY, STORAGE_KEY, ViewKind};

/// The least height a view lays out in (points): below it, the view scrolls.
const MIN_VIEW_HEIGHT: f32 = 300.0;

/// The largest share of the window's width the parameter panel takes.
const PANEL_SHARE: f32 = 0.4;

/// The panel's width is never capped below this (points).
const PANEL_MIN_WIDTH: f32 = 200.0;

/// The persisted settings, or the defaults when there are none or they do not parse
/// ([`AppSettings::load`]).
pub fn load_settings(storage: Option<&dyn eframe::Storage>) -> AppSettings {
    AppSettings::load(storage)
}

/// Where the current problem comes from, and what was made of it.
struct ProblemState {
    /// The problem's text (for a problem built here) or the receiver point (built by the
    /// worker): when it changes, the problem is made again.
    key: Option<ProblemKey>,
    source: Result<ProblemSource, String>,
    built: Result<Arc<Problem>, String>,
}

#[derive(Debug, Clone, PartialEq)]
enum ProblemKey {
    Spec(ProblemSpec),
    Point(String, f64),
}

/// The central area of a frame (screen points).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewArea {
    /// The room the header and the view were given.
    pub room: egui::Rect,
    /// What they took: wider or taller than the room, something was cut.
    pub used: egui::Rect,
}

/// The app.
pub struct RisLabApp {
    pub settings: AppSettings,
    pub presets: Presets,
    pub views: Views,
    pub status: Status,
    worker: Worker,
    problem: ProblemState,
    /// The last scene the worker loaded, or why it could not (None before any).
    scene: Option<Result<Arc<Scene>, String>>,
    /// The last job submitted, and for which view.
    submitted: Option<(ViewKind, Job)>,
    got_first_result: bool,
    pub exporter: export::Exporter,
    /// Screen rectangle of the current view's main plot (for "save plot").
    pub plot_rect: Option<egui::Rect>,
    /// The room the central area gave the header and the view in the last frame, and what
    /// they took of it (for the layout tests: what they took must fit in the room).
    pub view_area: Option<ViewArea>,
    /// Duration of the last `ui` call in milliseconds.
    pub last_frame_ms: f32,
    /// The lesson the header steps through.
    pub lesson: Lesson,
    /// The shortcuts overlay is open.
    pub show_shortcuts: bool,
    /// Zoom factor last given to egui (None before the first frame).
    applied_zoom: Option<f32>,
    /// Full-screen state last requested from the window.
    applied_fullscreen: Option<bool>,
    /// A text box has the keyboard this frame (a typed problem waits until it settles).
    typing: bool,
    /// The typed problem waiting to be built, and since when its text is unchanged.
    pending: Option<(ProblemKey, Instant)>,
    /// The settings the changed options were last found for, and those options (found
    /// again only when the settings change).
    changed: std::cell::RefCell<Option<(AppSettings, Vec<String>)>>,
}

/// How long a problem's text must rest while it is typed before it is built: typing a
/// 6000-character expression builds one problem and starts one job, not one a key.
pub const SETTLE: std::time::Duration = std::time::Duration::from_millis(250);

impl RisLabApp {
    /// The app as eframe creates it: settings from storage (defaults if absent or corrupt).
    pub fn new(cc: &eframe::CreationContext<'_>) -> RisLabApp {
        RisLabApp::with_settings(load_settings(cc.storage), &cc.egui_ctx)
    }

    /// The app with the given settings, repainting `ctx` when results arrive.
    pub fn with_settings(settings: AppSettings, ctx: &egui::Context) -> RisLabApp {
        let repaint = ctx.clone();
        let worker = Worker::new(Arc::new(move || repaint.request_repaint()));
        // The shipped file is checked by tests; an empty list keeps the app usable.
        let mut presets = Presets::builtin().unwrap_or_else(|_| Presets::empty());
        // The user's saved presets are checked as a preset file is (a bad one is dropped).
        if let Ok(saved) = Presets::to_toml(&settings.user_presets)
            .and_then(|text| Presets::parse(&text, "the saved presets"))
        {
            presets.extend(saved);
        }
        style::install(ctx);
        ctx.set_theme(if settings.dark {
            egui::Theme::Dark
        } else {
            egui::Theme::Light
        });
        RisLabApp {
            settings,
            presets,
            views: Views::default(),
            status: Status::default(),
            worker,
            problem: ProblemState {
                key: None,
                source: Err("not built yet".into()),
                built: Err("not built yet".into()),
            },
            scene: None,
            submitted: None,
            got_first_result: false,
            exporter: export::Exporter::new(ctx),
            plot_rect: None,
            view_area: None,
            last_frame_ms: 0.0,
            lesson: Lesson::builtin().unwrap_or_else(|_| Lesson::empty()),
            show_shortcuts: false,
            applied_zoom: None,
            applied_fullscreen: None,
            typing: false,
            pending: None,
            changed: Default::default(),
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
        !self.worker.is_busy() && self.submitted.is_some()
    }

    /// The current problem, or why it is invalid (or not built yet).
    pub fn problem(&self) -> &Result<Arc<Problem>, String> {
        &self.problem.built
    }

    /// The scene the worker loaded last, or why it could not.
    pub fn scene(&self) -> Result<Arc<Scene>, String> {
        self.scene
            .clone()
            .unwrap_or_else(|| Err("no scene has been loaded yet".into()))
    }

    /// Why the last scene could not be loaded, if it could not.
    pub fn scene_error(&self) -> Option<&str> {
        match &self.scene {
            Some(Err(e)) => Some(e),
            _ => None,
        }
    }

    /// Makes the problem again when its text (or the receiver point) changed: a problem
    /// typed by the user is built here (parsing and a check on 4097 points, linear in the
    /// expressions' length) once its text has rested for [`SETTLE`] while a box has the
    /// keyboard, at once otherwise; a receiver point's problem is built by the worker.
    fn refresh_problem(&mut self) {
        let sc = &self.settings.views.scene;
        let key = match sc.point {
            Some(x) => ProblemKey::Point(sc.scene.trim().to_string(), x),
            None => ProblemKey::Spec(self.settings.spec()),
        };
        if self.problem.key.as_ref() == Some(&key) {
            self.pending = None;
            return;
        }
        if self.typing && matches!(key, ProblemKey::Spec(_)) {
            match &self.pending {
                Some((k, since)) if *k == key && since.elapsed() >= SETTLE => {}
                Some((k, _)) if *k == key => return,
                _ => {
                    self.pending = Some((key, Instant::now()));
                    return;
                }
            }
        }
        self.pending = None;
        match &key {
            ProblemKey::Spec(spec) => {
                self.problem.built = spec.build().map(Arc::new).map_err(|e| e.to_string());
                self.problem.source = self.problem.built.clone().map(ProblemSource::Built);
            }
            ProblemKey::Point(scene, x) => {
                self.problem.built = Err("the receiver point's problem is being built".into());
                self.problem.source = Ok(ProblemSource::ScenePoint {
                    scene: SceneSource::Named(scene.clone()),
                    x: *x,
                });
            }
        }
        self.problem.key = Some(key);
    }

    fn ctx(&self) -> ViewCtx<'_> {
        ViewCtx {
            problem: &self.problem.source,
            built: &self.problem.built,
        }
    }

    /// What the status bar shows: the worker's job, or the current view's own status
    /// (the explainer has no job).
    pub fn shown_status(&self) -> Status {
        let mut shown = match self.views.status(&self.settings, &self.ctx()) {
            Some(s) => Status {
                message: self.status.message.clone(),
                ..s
            },
            None => self.status.clone(),
        };
        shown.changed_options = self.changed_options();
        shown
    }

    /// Submits the job the current view needs if it differs from the last one; an invalid
    /// input is shown and starts nothing (the last valid result stays on screen).
    fn update_job(&mut self) {
        self.refresh_problem();
        let kind = self.settings.view;
        match self.views.job(&self.settings, &self.ctx()) {
            Ok(None) => {}
            Ok(Some(job)) => {
                if self.submitted.as_ref() != Some(&(kind, job.clone())) {
                    self.status.error = None;
                    self.status.job = job.label();
                    self.status.busy = true;
                    self.status.progress = 0.0;
                    self.status.candidates = None;
                    self.got_first_result = false;
                    self.worker.submit(job.clone());
                    self.submitted = Some((kind, job));
                }
            }
            Err(e) => self.status.error = Some(e),
        }
    }

    fn receive(&mut self) {
        for r in self.worker.poll() {
            self.apply(r);
        }
        self.status.busy = self.worker.is_busy();
        self.count_candidates();
    }

    /// Progress in candidates (the work) for a job of one run of outputs, read live from
    /// the worker: one output of 4·10⁹ candidates moves the bar as it is drawn.
    fn count_candidates(&mut self) {
        let Some((m, total)) = self.submitted.as_ref().and_then(|(_, j)| j.candidates()) else {
            self.status.candidates = None;
            return;
        };
        let before = self.status.candidates.map_or(0, |c| c.0);
        let done = match self.worker.candidates(m) {
            Some(c) => c.max(before).min(total),
            None => total,
        };
        self.status.candidates = Some((done, total));
        if self.status.busy {
            self.status.progress = (done as f64 / total.max(1) as f64) as f32;
        }
    }

    /// Takes a result of the current job: the problem and scene it built for the app, the
    /// rest for the view that asked.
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
        let Some((kind, _)) = &self.submitted else {
            return;
        };
        match r.output {
            Output::Problem(p) => {
                if matches!(self.problem.key, Some(ProblemKey::Point(..))) {
                    self.problem.built = Ok(p);
                }
            }
            Output::Error(e) => {
                // Only a scene that failed to load marks the scene failed; a method that
                // failed is the job's error, the scene and the last rendering stay.
                let message = e.to_string();
                if matches!(e, JobError::Scene(_)) {
                    self.scene = Some(Err(message.clone()));
                }
                if matches!(self.problem.key, Some(ProblemKey::Point(..)))
                    && self.problem.built.is_err()
                {
                    self.problem.built = Err(message.clone());
                }
                self.status.error = Some(message);
            }
            Output::Scene(s) => {
                self.scene = Some(Ok(s.clone()));
                self.views.receive(*kind, Output::Scene(s));
            }
            other => self.views.receive(*kind, other),
        }
    }

    /// Blocks until the current job is done (for headless export and tests).
    pub fn wait_for_worker(&mut self, timeout: std::time::Duration) {
        // Waiting is not typing: a problem still settling is built now.
        self.typing = false;
        self.update_job();
        for r in self.worker.wait(timeout) {
            self.apply(r);
        }
        self.status.busy = self.worker.is_busy();
    }
}

impl eframe::App for RisLabApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let start = Instant::now();
        let ctx = ui.ctx().clone();
        self.typing = ctx.text_edit_focused();
        self.refresh_problem();
        // A changed problem, M or seed rebuilds the explainer before any key acts on it.
        let view_ctx = ViewCtx {
            problem: &self.problem.source,
            built: &self.problem.built,
        };
        if self.views.update(&self.settings, &view_ctx) {
            ctx.request_repaint();
        }
        ctx.input_mut(|i| typed_text::join_typed_text(&mut i.events));
        for cmd in shortcuts::read(&ctx) {
            self.run(cmd, &ctx);
        }
        self.apply_presentation(&ctx);
        style::begin_frame(&ctx);
        if let Some(msg) = self.exporter.poll() {
            self.status.message = Some(msg);
        }
        self.receive();
        egui::Panel::top("toolbar").show(ui, |ui| self.toolbar(ui));
        egui::Panel::bottom("status").show(ui, |ui| {
            status::show(ui, &self.shown_status(), self.settings.reproducible_display)
        });
        if self.settings.panel_visible() {
            let mut save = false;
            // At most two fifths of a narrow window (a projector's zoom), so that the view
            // keeps room for its plots.
            let widest = (ctx.content_rect().width() * PANEL_SHARE).max(PANEL_MIN_WIDTH);
            egui::Panel::left("parameters")
                .resizable(true)
                .default_size(300.0)
                .max_size(widest)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| {
                        side_panel::show(
                            ui,
                            &mut self.settings,
                            &self.presets,
                            &self.problem.built,
                        );
                        save = side_panel::save_preset_ui(ui, &mut self.settings);
                        side_panel::export_ui(ui, &mut self.settings);
                    });
                });
            if save {
                self.save_preset();
            }
        }
        self.refresh_problem();
        let mut nav = None;
        let mut response = view::ViewResponse::default();
        let mut area = None;
        egui::CentralPanel::default().show(ui, |ui| {
            let room = ui.max_rect();
            nav = header::show(ui, self);
            let ctx = ViewCtx {
                problem: &self.problem.source,
                built: &self.problem.built,
            };
            let (views, settings) = (&mut self.views, &mut self.settings);
            let mut show = |ui: &mut egui::Ui| views.show(ui, settings, &ctx);
            // In a very small room (a projector's zoom with the panel shown), the view lays
            // out in a taller one and scrolls, rather than squeezing its plots to nothing.
            response = if ui.available_height() >= MIN_VIEW_HEIGHT {
                show(ui)
            } else {
                style::scroll_down(ui, "view", |ui| {
                    let size = egui::vec2(ui.available_width(), MIN_VIEW_HEIGHT);
                    ui.allocate_ui(size, |ui| show(ui)).inner
                })
            };
            area = Some(ViewArea {
                room,
                used: ui.min_rect(),
            });
        });
        self.view_area = area;
        self.plot_rect = response.plot_rect;
        match nav {
            Some(header::HeaderAction::Lesson(n)) => self.navigate(n),
            Some(header::HeaderAction::BackToScene) => self.settings.view = ViewKind::Scene,
            Some(header::HeaderAction::BackToPreset) => self.settings.views.scene.point = None,
            None => {}
        }
        if let Some(x) = response.open_point {
            self.open_receiver_point(x);
        }
        if self.show_shortcuts {
            let views: Vec<&str> = ViewKind::ALL.iter().map(|v| v.title()).collect();
            self.show_shortcuts = shortcuts::overlay(&ctx, &views);
        }
        // Parameters changed this frame start their job now, not a frame later.
        self.update_job();
        if self.worker.is_busy() {
            // The progress moves between results too (one output may take minutes).
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
        }
        if self.pending.is_some() {
            ctx.request_repaint_after(SETTLE);
        }
        self.last_frame_ms = start.elapsed().as_secs_f32() * 1e3;
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        self.settings.save(storage);
    }
}
