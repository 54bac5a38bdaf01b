//! The explainer view: one SIR draw at a time. The candidates stand on the x axis as stems
//! as tall as their weights, the selected one is highlighted and dropped into the running
//! histogram underneath, and the draw's RIS estimate is written out with its numbers.

use std::time::{Duration, Instant};

mod controls;
mod export;
pub mod merge;
mod plots;
mod step_panel;

use std::sync::Arc;

use egui::{RichText, Ui};
use serde::{Deserialize, Serialize};

use super::animation::{Animation, FrameWait};
use super::export_flags::ExportFlags;
use super::settings::Settings;
use super::shortcuts::Command;
use super::status::Status;
use super::view::{View, ViewCtx, ViewResponse};
use crate::core::explainer::{Explainer, MAX_EXPLAINER_M};
use crate::core::lesson::LessonStep;
use crate::core::merge::MergeBugs;
use crate::core::sir::Method;
use crate::core::{CoreError, Problem};
use crate::worker::{BuildProblem, Job, Output, ProblemSource};
use step_panel::{FRAME_BUDGET, PlayClock};

/// What the explainer's stem heights show.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum StemHeights {
    /// w_j = g(X_j)/p(X_j).
    #[default]
    Weight,
    /// w_j / Σw, the probability that candidate j is selected.
    Probability,
}

/// Settings of the explainer view.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ExplainerSettings {
    /// Draws per second while playing (1 … 1000).
    pub speed: f64,
    pub heights: StemHeights,
    /// Bins of the running histogram.
    pub bins: usize,
    /// Draws (or merges, with `merge`) made as soon as the explainer starts (for
    /// `ris-lab export --draws`).
    #[serde(skip)]
    pub start_draws: u64,
    /// Time allowed for the start draws (an error when they do not fit).
    #[serde(skip)]
    pub start_budget: Option<std::time::Duration>,
    /// Show the merge step (reservoirs from three proposals merged) instead of one draw.
    pub merge: bool,
    /// The merge's switches that reproduce published bugs. Written with the settings (so
    /// that a changed switch shows as a changed option) but never read back: every launch
    /// starts with them off, and only a lesson step or a click turns one on.
    #[serde(skip_deserializing)]
    pub merge_bugs: MergeBugs,
}

impl Default for ExplainerSettings {
    fn default() -> Self {
        ExplainerSettings {
            speed: 10.0,
            heights: StemHeights::Weight,
            bins: 32,
            start_draws: 0,
            start_budget: None,
            merge: false,
            merge_bugs: MergeBugs::default(),
        }
    }
}

/// The explainer view: its sampler, which draws on the UI thread (a fraction of a
/// millisecond per draw), from the problem the app built.
#[derive(Default)]
pub struct ExplainerView {
    pub state: ExplainerState,
    /// The merge step's state.
    pub merge: merge::MergeState,
}

impl View for ExplainerView {
    type Settings = ExplainerSettings;
    const TITLE: &'static str = "Explainer";
    const CLI_NAME: &'static str = "explainer";

    /// A receiver point's problem is built by the worker; an own problem needs no job.
    fn job(
        &self,
        _own: &ExplainerSettings,
        _s: &Settings,
        ctx: &ViewCtx,
    ) -> Result<Option<Job>, String> {
        Ok(match ctx.problem {
            Ok(p @ ProblemSource::ScenePoint { .. }) => Some(Job::new(BuildProblem(p.clone()))),
            _ => None,
        })
    }

    fn receive(&mut self, _output: Output) {}

    fn update(&mut self, own: &ExplainerSettings, s: &Settings, ctx: &ViewCtx) -> bool {
        if own.merge {
            self.merge.sync(
                ctx.built,
                s.m,
                own.merge_bugs,
                s.seed,
                (own.start_draws, own.start_budget),
            );
            return self.merge.tick(own.speed);
        }
        self.state.sync(ctx.built, own, s);
        self.state.tick(own.speed)
    }

    fn show(
        &mut self,
        ui: &mut Ui,
        own: &mut ExplainerSettings,
        s: &Settings,
        _ctx: &ViewCtx,
    ) -> ViewResponse {
        let (rect, action) = if own.merge {
            (
                merge::show(ui, &mut own.merge, &mut own.merge_bugs, &mut self.merge),
                None,
            )
        } else {
            show(ui, own, s, &self.state)
        };
        if let Some(a) = action {
            self.state.act(a);
        }
        ViewResponse {
            plot_rect: rect,
            ..ViewResponse::default()
        }
    }

    fn csv(&self, _own: &ExplainerSettings, _s: &Settings) -> Option<String> {
        self.state
            .explainer()
            .and_then(crate::report::explainer_csv)
    }

    fn status(&self, own: &ExplainerSettings, ctx: &ViewCtx) -> Option<Status> {
        if own.merge {
            let merges = match &self.merge.engine {
                Some(Ok(m)) => m.draws(),
                _ => 0,
            };
            let state = if self.merge.playing {
                "playing"
            } else {
                "paused"
            };
            return Some(Status {
                label: Some(format!("merge {state}")),
                samples: merges,
                error: match ctx.built {
                    Err(e) => Some(e.clone()),
                    Ok(_) => self.merge.error.clone(),
                },
                ..Status::default()
            });
        }
        let (draws, nulls) = self
            .state
            .explainer()
            .map(|e| (e.draws(), e.null_draws()))
            .unwrap_or((0, 0));
        let state = if self.state.playing {
            "playing"
        } else {
            "paused"
        };
        Some(Status {
            label: Some(format!("explainer {state}")),
            samples: draws,
            null_samples: nulls,
            error: match ctx.built {
                Err(e) => Some(e.clone()),
                Ok(_) => self.state.error.clone(),
            },
            ..Status::default()
        })
    }

    fn command(&mut self, cmd: Command, own: &mut ExplainerSettings, _s: &mut Settings) -> bool {
        if own.merge {
            match cmd {
                Command::PlayPause => self.merge.act(merge::MergeAction::TogglePlay),
                Command::NextDraw => self.merge.act(merge::MergeAction::Next),
                Command::ResetExplainer => self.merge.act(merge::MergeAction::Reset),
                Command::MoreN => own.speed = (own.speed * 10.0).min(1000.0),
                Command::FewerN => own.speed = (own.speed / 10.0).max(1.0),
                _ => return false,
            }
            return true;
        }
        match cmd {
            Command::PlayPause => self.state.act(ExplainerAction::TogglePlay),
            Command::NextDraw => self.state.act(ExplainerAction::NextDraw),
            Command::NextCandidate => self.state.act(ExplainerAction::NextCandidate),
            Command::ResetExplainer => self.state.act(ExplainerAction::Reset),
            Command::MoreN => own.speed = (own.speed * 10.0).min(1000.0),
            Command::FewerN => own.speed = (own.speed / 10.0).max(1.0),
            _ => return false,
        }
        true
    }

    fn stop(&mut self) {
        self.merge.playing = false;
        self.state.playing = false;
    }

    fn apply_lesson_step(own: &mut ExplainerSettings, step: &LessonStep) {
        own.merge = step.merge;
        own.merge_bugs = step.bugs;
        // A merge step opens on its first merge: before one, the view has only how to start
        // to show, not the inputs' table and the plot that the step's text points at.
        own.start_draws = u64::from(step.merge);
    }

    const GIF: Option<&'static str> = Some("100 draws");

    fn gif(_own: &ExplainerSettings) -> Option<Animation> {
        Some(Animation::draws(100))
    }

    const EXPORT_FLAGS: &'static [&'static str] = &["--animate", "--merge", "--merge-bug"];

    fn export(
        own: &mut ExplainerSettings,
        s: &mut Settings,
        flags: &ExportFlags,
    ) -> Result<Option<Animation>, CoreError> {
        export::take_flags(own, s, flags)
    }

    fn bound_export(own: &mut ExplainerSettings, timeout: Duration) {
        own.start_budget = Some(timeout);
    }

    fn animate(own: &mut ExplainerSettings, _s: &mut Settings, animation: &Animation, _k: usize) {
        export::animate(own, animation);
    }

    fn advance(
        &mut self,
        own: &ExplainerSettings,
        animation: &Animation,
        k: usize,
    ) -> Result<FrameWait, String> {
        export::advance(self, own, animation, k)
    }
}

/// What the sampler was built from: the problem (by identity: the sampler keeps the `Arc`,
/// so no other problem can take its place), M, method, seed and bins.
#[derive(Debug, Clone)]
struct EngineKey(Option<Arc<Problem>>, u64, Method, u64, usize);

impl PartialEq for EngineKey {
    fn eq(&self, o: &Self) -> bool {
        let same = match (&self.0, &o.0) {
            (Some(a), Some(b)) => Arc::ptr_eq(a, b),
            (None, None) => true,
            _ => false,
        };
        same && (self.1, self.2, self.3, self.4) == (o.1, o.2, o.3, o.4)
    }
}

/// Above this M the stems are drawn as a thin, translucent "density of stems".
pub const LEGIBLE_M: u64 = 64;

/// Plots shorter than this (at a projector's zoom) leave out their legend.
const LEGEND_MIN_HEIGHT: f32 = 110.0;

/// Below this height the stems and the histogram do not both fit: one plot at a time.
const TWO_PLOTS_MIN_HEIGHT: f32 = 260.0;

/// Below this height the three plots do not fit: the draw's two and the running estimate
/// are a click apart.
const THREE_PLOTS_MIN_HEIGHT: f32 = 420.0;

/// The explainer's sampler and its play state (owned by the app).
#[derive(Debug, Default)]
pub struct ExplainerState {
    /// The sampler, or why it cannot run for the current parameters.
    pub engine: Option<Result<Explainer, String>>,
    key: Option<EngineKey>,
    /// Playing: draws are made at the speed of the settings.
    pub playing: bool,
    clock: PlayClock,
    /// The last step's error (a NaN from the user's expression, say).
    pub error: Option<String>,
    /// When the selected point of a single step started falling into the histogram.
    dropped_at: Option<Instant>,
}

/// How long the selected point takes to fall into the histogram after a single step.
pub const DROP_SECONDS: f32 = 0.35;

/// What the user asked of the explainer this frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExplainerAction {
    NextDraw,
    NextCandidate,
    TogglePlay,
    Reset,
}

impl ExplainerState {
    /// The sampler when it is ready.
    pub fn explainer(&self) -> Option<&Explainer> {
        self.engine.as_ref().and_then(|e| e.as_ref().ok())
    }

    /// Rebuilds the sampler when the problem, M, method, seed or bins changed (a new one
    /// has no draws; `start_draws` are made at once).
    pub fn sync(
        &mut self,
        problem: &Result<Arc<Problem>, String>,
        own: &ExplainerSettings,
        s: &Settings,
    ) {
        let key = Some(EngineKey(
            problem.as_ref().ok().cloned(),
            s.m,
            s.method,
            s.seed,
            own.bins,
        ));
        if self.key == key && self.engine.is_some() {
            return;
        }
        self.key = key;
        self.error = None;
        self.clock.restart();
        self.engine = Some(match problem {
            Err(e) => Err(e.clone()),
            Ok(p) => Explainer::new(Problem::clone(p), s.m, s.method, s.seed, own.bins)
                .map_err(|e| e.to_string())
                .and_then(|mut ex| {
                    let want = own.start_draws;
                    let made = ex.run(want, own.start_budget).map_err(|e| e.to_string())?;
                    if made < want {
                        return Err(format!(
                            "only {made} of the {want} draws fit in the time allowed ({:.1} s)",
                            own.start_budget.unwrap_or_default().as_secs_f64()
                        ));
                    }
                    Ok(ex)
                }),
        });
    }

    /// Applies a button or key press.
    pub fn act(&mut self, action: ExplainerAction) {
        match action {
            ExplainerAction::TogglePlay => {
                self.playing = !self.playing;
                self.clock.restart();
            }
            ExplainerAction::Reset => {
                self.key = None;
                self.playing = false;
            }
            ExplainerAction::NextDraw | ExplainerAction::NextCandidate => {
                self.playing = false;
                self.dropped_at = Some(Instant::now());
                if let Some(Ok(e)) = &mut self.engine {
                    let r = if action == ExplainerAction::NextDraw {
                        e.next_draw().map(|_| ())
                    } else {
                        e.next_candidate().map(|_| ())
                    };
                    self.error = r.err().map(|e| e.to_string());
                }
            }
        }
    }

    /// Makes `k` draws at once, without the falling animation (for animated exports).
    pub fn advance(&mut self, k: u64) -> Result<u64, String> {
        self.playing = false;
        self.dropped_at = None;
        match &mut self.engine {
            Some(Ok(e)) => e.run(k, None).map_err(|e| e.to_string()),
            Some(Err(e)) => Err(e.clone()),
            None => Err("the explainer is not ready".into()),
        }
    }

    /// How far (0 … 1) the selected point has fallen into the histogram; None when no
    /// fall is under way (while playing, points land at once).
    pub fn drop_progress(&self) -> Option<f32> {
        let t = self.dropped_at?.elapsed().as_secs_f32() / DROP_SECONDS;
        (t < 1.0 && !self.playing).then_some(t)
    }

    /// While playing, makes the draws that `speed` draws per second call for since the last
    /// frame (within a few milliseconds of work); returns whether to repaint.
    pub fn tick(&mut self, speed: f64) -> bool {
        if !self.playing {
            return false;
        }
        let due = self.clock.due(speed);
        if due >= 1
            && let Some(Ok(e)) = &mut self.engine
        {
            match e.run(due, Some(FRAME_BUDGET)) {
                Ok(done) => self.clock.made(done),
                Err(err) => {
                    self.error = Some(err.to_string());
                    self.playing = false;
                }
            }
        }
        true
    }
}

/// Draws the view; returns the screen rectangle of its plots and the action clicked.
fn show(
    ui: &mut Ui,
    own: &mut ExplainerSettings,
    s: &Settings,
    state: &ExplainerState,
) -> (Option<egui::Rect>, Option<ExplainerAction>) {
    let action = controls::controls_ui(ui, own, s, state);
    let ex = match &state.engine {
        None => {
            ui.label("Preparing…");
            return (None, action);
        }
        Some(Err(e)) => {
            let hint = if s.m > MAX_EXPLAINER_M {
                format!(" Lower M to at most {MAX_EXPLAINER_M} (the Left arrow key halves it).")
            } else {
                String::new()
            };
            ui.label(
                RichText::new(format!("The explainer cannot run: {e}.{hint}"))
                    .color(ui.visuals().error_fg_color),
            );
            return (None, action);
        }
        Some(Ok(ex)) => ex,
    };
    if let Some(e) = &state.error {
        ui.label(RichText::new(e).color(ui.visuals().error_fg_color));
    }
    let compact = super::style::compact(ui);
    if compact {
        plots::summary_line(ui, ex);
    } else {
        plots::draw_text(ui, ex);
    }
    let top = ui.cursor().min;
    let avail = ui.available_height();
    let x_range = (ex.problem().domain.a(), ex.problem().domain.b());
    let falling = state.drop_progress();
    if falling.is_some() {
        ui.ctx().request_repaint();
    }
    // Proportions, not minimum sizes: at a projector's zoom the plots must still fit. When
    // the room is short for three plots, the draw (stems and histogram, which the selected
    // point falls into) and the running estimate are a click apart; when it is very short,
    // one plot at a time. No plot is ever dropped.
    if avail >= THREE_PLOTS_MIN_HEIGHT {
        plots::stems_plot(ui, own, ex, avail * 0.42, x_range);
        plots::histogram_plot(ui, ex, avail * 0.28, x_range, falling);
        plots::estimate_plot(ui, ex);
    } else if avail >= TWO_PLOTS_MIN_HEIGHT {
        let k = super::style::pick_one(
            ui,
            "explainer plots shown",
            &["the draw", "running estimate", "numbers"],
        );
        let h = ui.available_height();
        match k {
            0 => {
                plots::stems_plot(ui, own, ex, h * 0.56, x_range);
                plots::histogram_plot(ui, ex, ui.available_height(), x_range, falling);
            }
            1 => plots::estimate_plot(ui, ex),
            _ => super::style::scroll_down(ui, "explainer numbers", |ui| plots::draw_text(ui, ex)),
        }
    } else {
        let k = super::style::pick_one(
            ui,
            "explainer plot shown",
            &["candidates", "histogram", "running estimate", "numbers"],
        );
        let h = ui.available_height();
        match k {
            0 => plots::stems_plot(ui, own, ex, h, x_range),
            1 => plots::histogram_plot(ui, ex, h, x_range, falling),
            2 => plots::estimate_plot(ui, ex),
            _ => super::style::scroll_down(ui, "explainer numbers", |ui| plots::draw_text(ui, ex)),
        }
    }
    let rect = egui::Rect::from_min_max(top, ui.min_rect().max);
    (Some(rect), action)
}
