//! The explainer view: one SIR draw at a time. The candidates stand on the x axis as stems
//! as tall as their weights, the selected one is highlighted and dropped into the running
//! histogram underneath, and the draw's RIS estimate is written out with its numbers.

use std::time::{Duration, Instant};

use std::sync::Arc;

use egui::{Color32, RichText, Ui};
use egui_plot::{Bar, BarChart, HLine, Legend, Line, LineStyle, Plot, PlotPoints, Points, VLine};
use serde::{Deserialize, Serialize};

use super::Status;
use super::distribution::{EXACT, HISTOGRAM, PROPOSAL, TARGET};
use super::settings::Settings;
use super::shortcuts::Command;
use super::view::{View, ViewCtx, ViewResponse};
use crate::core::Problem;
use crate::core::explainer::{ExplainedDraw, Explainer, MAX_EXPLAINER_M};
use crate::core::sir::Method;
use crate::worker::{Job, Output, ProblemSource};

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
    /// Draws made as soon as the explainer starts (for `ris-lab export --draws`).
    #[serde(skip)]
    pub start_draws: u64,
    /// Time allowed for the start draws (an error when they do not fit).
    #[serde(skip)]
    pub start_budget: Option<std::time::Duration>,
}

impl Default for ExplainerSettings {
    fn default() -> Self {
        ExplainerSettings {
            speed: 10.0,
            heights: StemHeights::Weight,
            bins: 32,
            start_draws: 0,
            start_budget: None,
        }
    }
}

/// The explainer view: its sampler, which draws on the UI thread (a fraction of a
/// millisecond per draw), from the problem the app built.
#[derive(Default)]
pub struct ExplainerView {
    pub state: ExplainerState,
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
            Ok(p @ ProblemSource::ScenePoint { .. }) => Some(Job::Problem(p.clone())),
            _ => None,
        })
    }

    fn receive(&mut self, _output: Output) {}

    fn update(&mut self, own: &ExplainerSettings, s: &Settings, ctx: &ViewCtx) -> bool {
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
        let (rect, action) = show(ui, own, s, &self.state);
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

    fn status(&self, _own: &ExplainerSettings, ctx: &ViewCtx) -> Option<Status> {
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

/// Colour of the selected candidate (and of the bin it falls in).
pub const SELECTED: Color32 = Color32::from_rgb(0xe0, 0x3e, 0x3e);
/// Colour of the candidate the reservoir just received.
pub const NEWCOMER: Color32 = Color32::from_rgb(0x5c, 0xc2, 0x6b);
/// Colour of the other candidates.
pub const STEM: Color32 = Color32::from_rgb(0x4d, 0xa6, 0xff);

/// Above this M the stems are drawn as a thin, translucent "density of stems".
pub const LEGIBLE_M: u64 = 64;

/// Plots shorter than this (at a projector's zoom) leave out their legend.
const LEGEND_MIN_HEIGHT: f32 = 170.0;

/// Longest time the explainer may spend drawing in one frame while playing.
const FRAME_BUDGET: Duration = Duration::from_millis(4);

/// The explainer's sampler and its play state (owned by the app).
#[derive(Debug, Default)]
pub struct ExplainerState {
    /// The sampler, or why it cannot run for the current parameters.
    pub engine: Option<Result<Explainer, String>>,
    key: Option<EngineKey>,
    /// Playing: draws are made at the speed of the settings.
    pub playing: bool,
    last_tick: Option<Instant>,
    carry: f64,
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
        self.carry = 0.0;
        self.engine = Some(match problem {
            Err(e) => Err(e.clone()),
            Ok(p) => Explainer::new(
                Problem::clone(p),
                s.m,
                s.method,
                s.seed,
                own.bins.clamp(1, 1000),
            )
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
                self.last_tick = None;
                self.carry = 0.0;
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
        let now = Instant::now();
        let dt = self
            .last_tick
            .map(|t| now.duration_since(t).as_secs_f64())
            .unwrap_or(0.0)
            .min(0.25);
        self.last_tick = Some(now);
        self.carry += dt * speed.clamp(1.0, 1000.0);
        let due = self.carry.floor();
        if due >= 1.0
            && let Some(Ok(e)) = &mut self.engine
        {
            match e.run(due as u64, Some(FRAME_BUDGET)) {
                Ok(done) => self.carry -= done as f64,
                Err(err) => {
                    self.error = Some(err.to_string());
                    self.playing = false;
                }
            }
            // Behind after a slow frame: do not try to catch up later.
            self.carry = self.carry.min(1.0);
        }
        true
    }
}

fn points(xs: &[f64], ys: &[f64], scale: f64) -> PlotPoints<'static> {
    xs.iter()
        .zip(ys)
        .map(|(&x, &y)| [x, y * scale])
        .collect::<Vec<_>>()
        .into()
}

/// Buttons and options above the plots; returns the action clicked.
fn options_ui(
    ui: &mut Ui,
    own: &mut ExplainerSettings,
    s: &Settings,
    state: &ExplainerState,
) -> Option<ExplainerAction> {
    let mut action = None;
    ui.horizontal_wrapped(|ui| {
        if ui
            .button("Next draw")
            .on_hover_text("Draw M candidates, select one and add it to the histogram (. key).")
            .clicked()
        {
            action = Some(ExplainerAction::NextDraw);
        }
        if ui
            .add_enabled(
                s.method == Method::Streaming,
                egui::Button::new("Next candidate"),
            )
            .on_hover_text("Streaming form: feed the reservoir one more candidate (, key).")
            .on_disabled_hover_text(
                "Choose the streaming method in the side panel to step through the reservoir.",
            )
            .clicked()
        {
            action = Some(ExplainerAction::NextCandidate);
        }
        let play = if state.playing { "Pause" } else { "Play" };
        if ui
            .button(play)
            .on_hover_text("Draw continuously at the chosen speed (Space).")
            .clicked()
        {
            action = Some(ExplainerAction::TogglePlay);
        }
        if ui
            .button("Reset")
            .on_hover_text("Forget every draw and start again from the seed (Home).")
            .clicked()
        {
            action = Some(ExplainerAction::Reset);
        }
    });
    // A slider does not wrap inside a wrapped row: options go on a row of their own.
    ui.horizontal_wrapped(|ui| {
        ui.add(
            egui::Slider::new(&mut own.speed, 1.0..=1000.0)
                .logarithmic(true)
                .integer()
                .text("draws/s"),
        )
        .on_hover_text("Playing speed in draws per second.");
        ui.separator();
        ui.label("stem height");
        ui.radio_value(&mut own.heights, StemHeights::Weight, "w = g/p")
            .on_hover_text("Stems as tall as the weights w_j = g(X_j)/p(X_j).");
        ui.radio_value(&mut own.heights, StemHeights::Probability, "w/Σw")
            .on_hover_text("Stems as tall as the selection probabilities w_j/Σw.");
        ui.add(
            egui::DragValue::new(&mut own.bins)
                .range(4..=200)
                .prefix("bins "),
        )
        .on_hover_text("Bins of the running histogram.");
    });
    action
}

/// Draws the view; returns the screen rectangle of its plots and the action clicked.
fn show(
    ui: &mut Ui,
    own: &mut ExplainerSettings,
    s: &Settings,
    state: &ExplainerState,
) -> (Option<egui::Rect>, Option<ExplainerAction>) {
    let action = options_ui(ui, own, s, state);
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
    draw_text(ui, ex);
    let top = ui.cursor().min;
    let avail = ui.available_height();
    // Proportions, not minimum sizes: at a projector's zoom the plots must still fit. When
    // the room is short the convergence plot gives way (its numbers stay in the text).
    let with_estimate = avail >= 420.0;
    let (stems_h, hist_h) = if with_estimate {
        (avail * 0.42, avail * 0.28)
    } else {
        (avail * 0.55, avail * 0.43)
    };
    let x_range = (ex.problem().domain.a(), ex.problem().domain.b());
    stems_plot(ui, own, ex, stems_h, x_range);
    let falling = state.drop_progress();
    if falling.is_some() {
        ui.ctx().request_repaint();
    }
    histogram_plot(ui, ex, hist_h, x_range, falling);
    if with_estimate {
        estimate_plot(ui, ex);
    }
    let rect = egui::Rect::from_min_max(top, ui.min_rect().max);
    (Some(rect), action)
}

/// The draw's numbers written out.
fn draw_text(ui: &mut Ui, ex: &Explainer) {
    let m = ex.m();
    let mono = |t: String| RichText::new(t).monospace();
    let Some(d) = ex.last() else {
        ui.label(format!(
            "No draw yet. Each draw takes M = {m} candidates X_j from p, weighs them by \
             w_j = g(X_j)/p(X_j) and selects one with probability w_j/Σw."
        ));
        return;
    };
    let revealed = ex.revealed();
    if d.method == Method::Streaming && !ex.is_committed() {
        let j = revealed - 1;
        let c = d.candidates[j];
        let st = d.steps[j];
        let pick = st
            .pick
            .map(|k| format!("X_{} = {:.4}", k + 1, d.candidates[k].x))
            .unwrap_or_else(|| "none yet (all weights 0)".into());
        ui.label(mono(format!(
            "Draw {}: candidate {} of {m}: X = {:.4}, w = {:.4}, w_sum = {:.4}, \
             replace with probability w/w_sum = {:.4}; u = {:.4} -> {}; current pick {pick}",
            d.index + 1,
            j + 1,
            c.x,
            c.w,
            st.weight_sum,
            st.replace_probability,
            st.u,
            if st.replaced { "replaced" } else { "kept" },
        )));
        return;
    }
    match d.selected {
        Some(k) => {
            let c = d.candidates[k];
            let prob = c.w / d.weight_sum;
            ui.label(mono(format!(
                "Draw {}: M = {m}, Σw = {:.4}; selected X_{} = {:.4} (w = {:.4}, probability w/Σw = {:.4})",
                d.index + 1,
                d.weight_sum,
                k + 1,
                c.x,
                c.w,
                prob
            )));
            ui.label(mono(format!(
                "RIS estimate of this draw: f(Y)/g(Y) · (1/M)Σw = {:.4} / {:.4} · {:.4} = {:.4}",
                d.f_y,
                c.g,
                d.mean_weight(),
                d.estimate
            )));
        }
        None => {
            ui.label(mono(format!(
                "Draw {}: every weight is 0 (no candidate where g > 0): a null sample, estimate 0.",
                d.index + 1
            )));
        }
    }
    let r = ex.estimate();
    let exact = ex
        .exact()
        .map(|v| format!(", exact ∫f = {v:.4}"))
        .unwrap_or_default();
    ui.label(mono(format!(
        "Running estimate after {} draws: {:.4} ± {:.4}{exact}",
        r.draws, r.mean, r.std_error
    )));
}

fn stems_plot(ui: &mut Ui, own: &ExplainerSettings, ex: &Explainer, height: f32, x: (f64, f64)) {
    let d = ex.last();
    let revealed = ex.revealed();
    let probability = own.heights == StemHeights::Probability;
    let (heights, selected, newcomer) = match d {
        Some(d) => stem_heights(d, revealed, ex.is_committed(), probability),
        None => (Vec::new(), None, None),
    };
    let max_h = heights.iter().map(|h| h.1).fold(0.0f64, f64::max);
    let curve_max = ex
        .target_curve()
        .ys
        .iter()
        .chain(&ex.proposal_curve().ys)
        .fold(0.0f64, |a, &b| a.max(b));
    // p and g/∫g are drawn to the stems' scale (their shapes matter here, not their units).
    let scale = if max_h > 0.0 && curve_max > 0.0 {
        max_h / curve_max
    } else {
        1.0
    };
    let dense = ex.m() > LEGIBLE_M;
    let bar_width = (x.1 - x.0) / if dense { 800.0 } else { 300.0 };
    let y_label = if probability {
        "w_j / Σw"
    } else {
        "w_j = g(X_j)/p(X_j)"
    };
    x_linked_plot("explainer stems", height, x)
        .y_axis_label(y_label)
        .show(ui, |plot| {
            plot.line(
                Line::new(
                    "p (shape)",
                    points(&ex.proposal_curve().xs, &ex.proposal_curve().ys, scale),
                )
                .color(PROPOSAL)
                .style(LineStyle::dashed_loose())
                .width(1.5),
            );
            plot.line(
                Line::new(
                    "g/∫g (shape)",
                    points(&ex.target_curve().xs, &ex.target_curve().ys, scale),
                )
                .color(TARGET.gamma_multiply(0.6))
                .width(1.5),
            );
            let alpha = if dense { 0.35 } else { 1.0 };
            let bars: Vec<Bar> = heights
                .iter()
                .enumerate()
                .filter(|(j, _)| Some(*j) != selected && Some(*j) != newcomer)
                .map(|(_, &(xj, h))| Bar::new(xj, h).width(bar_width))
                .collect();
            plot.bar_chart(BarChart::new("candidates", bars).color(STEM.gamma_multiply(alpha)));
            if let Some(j) = newcomer {
                let (xj, h) = heights[j];
                plot.bar_chart(
                    BarChart::new("newcomer", vec![Bar::new(xj, h).width(bar_width * 1.5)])
                        .color(NEWCOMER),
                );
                plot.points(
                    Points::new("newcomer", vec![[xj, h]])
                        .radius(4.0)
                        .color(NEWCOMER),
                );
            }
            if let Some(k) = selected {
                let (xk, h) = heights[k];
                let name = if ex.is_committed() {
                    "selected"
                } else {
                    "current pick"
                };
                plot.bar_chart(
                    BarChart::new(name, vec![Bar::new(xk, h).width(bar_width * 2.0)])
                        .color(SELECTED),
                );
                plot.points(Points::new(name, vec![[xk, h]]).radius(5.0).color(SELECTED));
            }
            if !dense {
                let tops: Vec<[f64; 2]> = heights
                    .iter()
                    .enumerate()
                    .filter(|(j, _)| Some(*j) != selected && Some(*j) != newcomer)
                    .map(|(_, &(xj, h))| [xj, h])
                    .collect();
                plot.points(Points::new("candidates", tops).radius(3.0).color(STEM));
            }
        });
}

/// A plot over the domain whose x axis moves with the explainer's other x plot; short plots
/// leave out their legend.
fn x_linked_plot(name: &str, height: f32, x: (f64, f64)) -> Plot<'_> {
    let plot = Plot::new(name)
        .height(height)
        .link_axis(egui::Id::unique("explainer x"), [true, false])
        .include_x(x.0)
        .include_x(x.1)
        .include_y(0.0)
        .allow_scroll(false);
    if height >= LEGEND_MIN_HEIGHT {
        plot.legend(Legend::default())
    } else {
        plot
    }
}

/// (x, height) of every revealed candidate, the selected (or currently picked) one and the
/// newcomer of a streaming step.
fn stem_heights(
    d: &ExplainedDraw,
    revealed: usize,
    committed: bool,
    probability: bool,
) -> (Vec<(f64, f64)>, Option<usize>, Option<usize>) {
    let shown = &d.candidates[..revealed.min(d.candidates.len())];
    let sum = if d.method == Method::Streaming && !committed {
        d.steps[revealed - 1].weight_sum
    } else {
        d.weight_sum
    };
    let heights = shown
        .iter()
        .map(|c| {
            let h = if probability {
                if sum > 0.0 { c.w / sum } else { 0.0 }
            } else {
                c.w
            };
            (c.x, h)
        })
        .collect();
    if d.method == Method::Streaming && !committed {
        let st = d.steps[revealed - 1];
        (heights, st.pick, Some(revealed - 1))
    } else {
        (heights, d.selected, None)
    }
}

fn histogram_plot(ui: &mut Ui, ex: &Explainer, height: f32, x: (f64, f64), falling: Option<f32>) {
    let h = ex.histogram();
    let density = ex.density();
    let selected = ex.last().filter(|_| ex.is_committed()).and_then(|d| d.y());
    let landed = selected
        .and_then(|y| h.bin_of(y))
        .filter(|_| falling.is_none());
    let top = density
        .iter()
        .chain(&ex.target_curve().ys)
        .fold(0.0f64, |a, &b| a.max(b));
    x_linked_plot("explainer histogram", height, x)
        .y_axis_label("density")
        .show(ui, |plot| {
            let bars: Vec<Bar> = density
                .iter()
                .enumerate()
                .map(|(k, &y)| {
                    let b = Bar::new(h.center(k), y).width(h.width());
                    if Some(k) == landed {
                        b.fill(SELECTED.gamma_multiply(0.8))
                    } else {
                        b
                    }
                })
                .collect();
            plot.bar_chart(
                BarChart::new(format!("{} selected points", ex.draws()), bars)
                    .color(HISTOGRAM.gamma_multiply(0.6)),
            );
            plot.line(
                Line::new(
                    "g/∫g",
                    points(&ex.target_curve().xs, &ex.target_curve().ys, 1.0),
                )
                .color(TARGET)
                .width(2.0),
            );
            plot.line(
                Line::new(
                    "p",
                    points(&ex.proposal_curve().xs, &ex.proposal_curve().ys, 1.0),
                )
                .color(PROPOSAL)
                .style(LineStyle::dashed_loose())
                .width(1.5),
            );
            if let Some(y) = selected {
                plot.vline(VLine::new("last selected", y).color(SELECTED).width(1.5));
                if let (Some(t), Some(k)) = (falling, h.bin_of(y)) {
                    // The point falls from the top of the plot onto its bin.
                    let t = f64::from(t);
                    let height = top * 1.05 * (1.0 - t * t) + density[k] * t * t;
                    plot.points(
                        Points::new("falling", vec![[y, height]])
                            .radius(6.0)
                            .color(SELECTED),
                    );
                }
            }
        });
}

fn estimate_plot(ui: &mut Ui, ex: &Explainer) {
    let hist = ex.history();
    Plot::new("explainer estimate")
        .legend(Legend::default())
        .x_axis_label("draws")
        .y_axis_label("running RIS estimate")
        .allow_scroll(false)
        .show(ui, |plot| {
            let mean: Vec<[f64; 2]> = hist.iter().map(|r| [r.draws as f64, r.mean]).collect();
            let hi: Vec<[f64; 2]> = hist
                .iter()
                .filter(|r| r.draws > 1)
                .map(|r| [r.draws as f64, r.mean + 2.0 * r.std_error])
                .collect();
            let lo: Vec<[f64; 2]> = hist
                .iter()
                .filter(|r| r.draws > 1)
                .map(|r| [r.draws as f64, r.mean - 2.0 * r.std_error])
                .collect();
            plot.line(Line::new("estimate", mean).color(HISTOGRAM).width(2.0));
            plot.line(
                Line::new("± 2 std errors", hi)
                    .color(HISTOGRAM.gamma_multiply(0.5))
                    .style(LineStyle::dashed_dense()),
            );
            plot.line(
                Line::new("± 2 std errors", lo)
                    .color(HISTOGRAM.gamma_multiply(0.5))
                    .style(LineStyle::dashed_dense()),
            );
            if let Some(v) = ex.exact() {
                plot.hline(HLine::new("exact ∫f", v).color(EXACT).width(1.5));
            }
        });
}
