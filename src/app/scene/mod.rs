//! The scene view: flatland direct lighting. The scene to scale, the receiver's radiance by
//! importance sampling, RIS, streaming RIS, guided sampling and ReSTIR against the exact
//! reference (as curves
//! and as colour strips), their signed errors averaged over independent runs (bias strips),
//! their errors against time, and the numbers. Clicking the receiver
//! opens that point's 1-D resampling problem in the distribution view. In Play mode
//! ([`play`]) a moving scene is rendered frame by frame instead.
//!
//! Its rooms: [`settings`] (what the view is asked for), [`controls`] (the option rows above
//! the plots), [`shown`] (what is shown: a still rendering or Play mode's frame), [`table`],
//! [`drawing`] (the scene to scale: clicks and drags), [`plots`] (radiance and MSE),
//! [`strips`] (the receiver as colour strips) and [`play`] (Play mode). The arrows go one
//! way: this file uses them all, and none of them uses this file.

mod controls;
mod drawing;
pub mod play;
mod plots;
pub mod settings;
mod shown;
mod strips;
mod table;

use std::sync::Arc;

use egui::Ui;

use super::animation::{Animation, FrameWait};
use super::export_flags::ExportFlags;
use super::settings::Settings;
use super::shortcuts::Command;
use super::style;
use super::view::{View, ViewCtx, ViewResponse};
use crate::core::lesson::LessonStep;
use crate::core::scene::{Goal, Scene, Scored};
use crate::core::{CoreError, limits};
use crate::worker::{Job, Output, PlayFrame, PlayJob, SceneJob, SceneOutput, SceneSource};
use controls::options_ui;
use drawing::drawing_part;
use play::{PlayAction, Player, play_action};
use plots::{mse_part, radiance_plot};
pub use settings::SceneSettings;
use shown::Shown;
pub use shown::{SceneAction, SceneResponse};
use strips::{STRIP_ROW, STRIPS_MIN_HEIGHT, strips};
use table::table;

/// The scene view: the loaded scene, its latest rendering, and how its radiance plot maps
/// receiver x to the screen (for clicks, and for tests that click).
#[derive(Default)]
pub struct SceneView {
    pub result: Option<Box<SceneOutput>>,
    /// The scene of the last job (or why it could not be loaded).
    pub scene: Option<Arc<Scene>>,
    pub floor: Option<egui_plot::PlotTransform>,
    /// Play mode's frames.
    pub player: Player,
    /// How the scene drawing maps the scene to the screen (for drags, and for tests).
    pub drawing: Option<egui_plot::PlotTransform>,
    /// Whether a box of the view holds a refused text (no job starts meanwhile).
    refused: bool,
}

impl View for SceneView {
    type Settings = SceneSettings;
    const TITLE: &'static str = "Scene (direct lighting)";
    const CLI_NAME: &'static str = "scene";

    fn job(
        &self,
        own: &SceneSettings,
        s: &Settings,
        _ctx: &ViewCtx,
    ) -> Result<Option<Job>, String> {
        // A box whose text is refused keeps its last valid value: no job starts until the
        // text is corrected (the refusal is shown next to it).
        if self.refused {
            return Ok(None);
        }
        own.check().map_err(|e| e.to_string())?;
        let scene = SceneSource::Named(own.scene.trim().to_string());
        if own.play.on {
            return Ok(Some(Job::new(PlayJob {
                scene,
                methods: own.methods(),
                settings: own.method_settings(),
                pixels: own.pixels,
                seed: s.seed,
                spp_per_frame: own.play.spp_per_frame,
                clock: self.player.clock.clone(),
            })));
        }
        Ok(Some(Job::new(SceneJob {
            scene,
            methods: own.methods(),
            settings: own.method_settings(),
            runs: own.runs,
            spp: own.spp,
            pixels: own.pixels,
            seed: s.seed,
            equal_time: own.equal_time.then_some(own.seconds),
        })))
    }

    fn stop(&mut self) {
        self.player.pause();
    }

    /// The step's scene, Play mode and temporal reuse: the cap and the weights are those of
    /// the mode shown (Play mode has its own reuse).
    fn apply_lesson_step(own: &mut SceneSettings, step: &LessonStep) {
        if let Some(name) = &step.scene {
            own.scene = name.clone();
        }
        own.play.on = step.play;
        let reuse = if step.play {
            &mut own.play.reuse
        } else {
            &mut own.reuse
        };
        if let Some(cap) = step.confidence_cap {
            reuse.temporal = Some(cap);
        }
        if let Some(mis) = step.temporal_mis {
            reuse.temporal_mis = mis;
        }
    }

    fn receive(&mut self, output: Output) {
        match output {
            Output::Scene(sc) => {
                // A drag edits the scene it began on: another scene forgets it.
                if !self.scene.as_ref().is_some_and(|s| Arc::ptr_eq(s, &sc)) {
                    self.player.forget_edit();
                }
                self.scene = Some(sc);
            }
            other => match other.take::<SceneOutput>() {
                Ok(o) => self.result = Some(o),
                Err(other) => {
                    if let Ok(f) = other.take::<PlayFrame>() {
                        self.player.receive(f);
                    }
                }
            },
        }
    }

    fn update(&mut self, own: &SceneSettings, _s: &Settings, _ctx: &ViewCtx) -> bool {
        if own.play.on {
            self.player.start();
        }
        false
    }

    fn command(&mut self, cmd: Command, own: &mut SceneSettings, _s: &mut Settings) -> bool {
        // Left and Right change the M the scene renders with (its own), not the side panel's.
        match cmd {
            Command::HalveM => own.halve_m(),
            Command::DoubleM => own.double_m(),
            Command::PlayPause if own.play.on => play_action(
                &mut self.player,
                &mut own.play,
                PlayAction::TogglePlay,
                None,
            ),
            Command::NextDraw if own.play.on => {
                play_action(&mut self.player, &mut own.play, PlayAction::Step, None)
            }
            _ => return false,
        }
        true
    }

    const GIF: Option<&'static str> = Some("its frames 0 … 119 in Play mode");

    fn gif(own: &SceneSettings) -> Option<Animation> {
        own.play
            .on
            .then_some(Animation::SceneFrames(limits::GIF_FRAMES.max))
    }

    const EXPORT_FLAGS: &'static [&'static str] = &["--animate", "--frames", "--spp-per-frame"];

    /// Its own scene, samples, pixels and M; `--animate` plays its frames.
    fn export(
        own: &mut SceneSettings,
        _s: &mut Settings,
        flags: &ExportFlags,
    ) -> Result<Option<Animation>, CoreError> {
        let animation = flags
            .animate
            .then(|| Animation::SceneFrames(flags.frames.unwrap_or(limits::GIF_FRAMES.max)));
        if animation.is_some() && flags.time_budget.is_some() {
            return Err(CoreError::parameter(
                "animation",
                "--time-budget renders a still picture; the scene's --animate renders \
                 --spp-per-frame samples per frame",
            ));
        }
        Scene::load(&flags.scene)?;
        own.scene = flags.scene.clone();
        own.spp = flags.spp;
        own.pixels = flags.pixels as usize;
        if let Some(m) = flags.m {
            own.m = m;
        }
        own.equal_time = flags.time_budget.is_some();
        if let Some(t) = flags.time_budget {
            own.seconds = t;
        }
        if let Some(k) = flags.spp_per_frame {
            own.play.spp_per_frame = k;
        }
        Ok(animation)
    }

    fn animate(own: &mut SceneSettings, _s: &mut Settings, animation: &Animation, _k: usize) {
        if let Animation::SceneFrames(_) = animation {
            own.play.on = true;
        }
    }

    /// The view is paused: it shows the frames asked for here, one by one.
    fn advance(
        &mut self,
        _own: &SceneSettings,
        _animation: &Animation,
        k: usize,
    ) -> Result<FrameWait, String> {
        self.player.seek(k as u64);
        Ok(FrameWait::Shown(k as u64))
    }

    fn shows_frame(&self, t: u64) -> bool {
        !self.player.waiting() && self.player.shown() == Some(t)
    }

    fn show(
        &mut self,
        ui: &mut Ui,
        own: &mut SceneSettings,
        s: &Settings,
        _ctx: &ViewCtx,
    ) -> ViewResponse {
        let r = show(
            ui,
            own,
            s.reproducible_display,
            (self.result.as_deref(), self.scene.as_ref()),
            &mut self.player,
        );
        self.drawing = r.drawing;
        self.floor = r.floor;
        // Folded away, the boxes keep what they held.
        if let Some(refused) = r.refused {
            self.refused = refused;
        }
        ViewResponse {
            plot_rect: r.rect,
            open_point: r.action.map(|SceneAction::OpenPoint(x)| x),
        }
    }

    fn csv(&self, own: &SceneSettings, s: &Settings) -> Option<String> {
        if own.play.on {
            // Play mode has no table of its own to save.
            return None;
        }
        let o = self.result.as_deref()?;
        let runs: Vec<_> = o.runs.iter().map(|r| &r.scored).collect();
        let warnings = Scored::warnings(&o.reference, runs.iter().copied());
        let goal = if own.equal_time {
            Goal::Seconds(own.seconds)
        } else {
            Goal::Samples(own.spp)
        };
        Some(
            crate::report::SceneRenders {
                settings: o.settings,
                scene: &o.scene,
                reference: &o.reference,
                runs: &runs,
                seed: s.seed,
                goal,
                warnings: &warnings,
            }
            .csv(),
        )
    }
}

/// Draws the view; returns the plots' screen rectangle and what the user did.
fn show(
    ui: &mut Ui,
    s: &mut SceneSettings,
    reproducible: bool,
    (result, base): (Option<&SceneOutput>, Option<&Arc<Scene>>),
    player: &mut Player,
) -> SceneResponse {
    let compact = style::compact(ui);
    let timed = !reproducible;
    let mut play = None;
    let response = {
        let p: &Player = player;
        let shown = if s.play.on {
            p.frame.as_deref().map(|f| Shown::Frame(f, p))
        } else {
            result.map(Shown::Still)
        };
        let options = if compact && shown.is_some() {
            // Short of room: the options fold away, and the table, the plots and the strips
            // are shown one at a time.
            ui.collapsing(format!("scene {}, M = {}", s.scene, s.m), |ui| {
                options_ui(ui, s)
            })
            .body_returned
        } else {
            Some(options_ui(ui, s))
        };
        let mut refused = options.map(|o| o.refused);
        if options.is_some_and(|o| o.play) {
            s.play.on = true;
            play = Some(PlayAction::TogglePlay);
        } else if s.play.on {
            // The loaded scene, whose parts move (a frame's scene is that frame, still).
            let scene = base.map(Arc::as_ref);
            let typed;
            (play, typed) = play::controls(ui, &mut s.play, p, scene, timed);
            refused = refused.map(|r| r || typed);
        }
        let mut response = match shown {
            Some(v) => show_parts(ui, s, v, timed, compact),
            None => {
                ui.label("Rendering…");
                SceneResponse::default()
            }
        };
        response.refused = refused;
        response
    };
    for a in [play, response.play].into_iter().flatten() {
        play_action(player, &mut s.play, a, base);
    }
    response
}

/// The table, the plots and the strips of what is shown.
fn show_parts(
    ui: &mut Ui,
    s: &SceneSettings,
    v: Shown,
    timed: bool,
    compact: bool,
) -> SceneResponse {
    let picture = v.picture();
    let methods = picture.images.len();
    let mut action = None;
    let mut play = None;
    let mut drawing = None;
    // The table (a header, a row per method and a two-line caption), the plots and a few
    // strip rows: when they do not fit (a short window or a projector's zoom), the table,
    // the plots and the strips are shown one at a time.
    let table_h = style::measure(ui, |ui| table(ui, v, timed)).y;
    let fits = ui.available_height() >= table_h + PLOTS_MIN_HEIGHT + STRIPS_MIN_HEIGHT;
    let shown = if compact || !fits {
        Some(style::pick_one(
            ui,
            "scene shown",
            &["table", "radiance", "scene and MSE", "strips"],
        ))
    } else {
        None
    };
    let part = |k: usize| shown.is_none_or(|p| p == k);
    if shown == Some(0) {
        style::scroll_down(ui, "scene numbers", |ui| table(ui, v, timed));
    } else if part(0) {
        table(ui, v, timed);
    }
    let top = ui.cursor().min;
    // Together, the plots get PLOTS_MIN_HEIGHT first and the strips (reference, each
    // method's radiance and signed error, a caption) what is left, scrolling when it is less
    // than all their rows; one at a time, each gets the whole height.
    let strips_h = STRIP_ROW * (2 * methods + 2) as f32 + 8.0;
    let total = ui.available_height();
    let (drawing_h, radiance_h) = match shown {
        None => {
            let avail = total
                - strips_h
                    .min(total - PLOTS_MIN_HEIGHT)
                    .max(STRIPS_MIN_HEIGHT);
            // The radiance plot is the one to read values from: it gets the larger share.
            ((avail * 0.42).max(130.0), (avail * 0.52).max(130.0))
        }
        Some(_) => (total, total),
    };
    if part(2) {
        // Side by side when each half holds a usable plot beside its axis labels, else one
        // above the other.
        if ui.available_width() >= 2.0 * HALF_MIN_WIDTH {
            ui.columns(2, |cols| {
                (action, play, drawing) = drawing_part(&mut cols[0], v, &picture, s, drawing_h);
                mse_part(&mut cols[1], v, timed, drawing_h);
            });
        } else {
            // Two plots and the spacing between them in the drawing's height, each at least
            // its floor (legend and a usable plot): in a shorter room they scroll.
            let half =
                ((drawing_h - ui.spacing().item_spacing.y) / 2.0 - 4.0).max(STACKED_MIN_HEIGHT);
            style::scroll_down(ui, "scene and MSE", |ui| {
                (action, play, drawing) = drawing_part(ui, v, &picture, s, half);
                mse_part(ui, v, timed, half);
            });
        }
    }
    let mut floor = None;
    if part(1) {
        let (a, f) = radiance_plot(ui, &picture, s.point, radiance_h);
        if a.is_some() {
            action = a;
        }
        floor = Some(f);
    }
    if part(3) {
        style::scroll_down(ui, "scene strips", |ui| {
            let r = ui.scope(|ui| strips(ui, &picture)).response.rect;
            style::record_table(ui, "scene strips", r);
        });
    }
    // Only the table: nothing to save as a plot.
    let rect = (shown != Some(0)).then(|| egui::Rect::from_min_max(top, ui.min_rect().max));
    SceneResponse {
        rect,
        action,
        floor,
        drawing,
        play,
        refused: None,
    }
}

/// The least width of half the view for the scene drawing and the MSE plot side by side, in
/// points (a plot of 140 beside its axis labels).
const HALF_MIN_WIDTH: f32 = 200.0;

/// The least height of the scene drawing or the MSE plot one above the other, legend
/// included, in points: two or three legend rows in a narrow room and a usable plot.
const STACKED_MIN_HEIGHT: f32 = 130.0;

/// The least height the plots need, in points (their floors of 130 each and spacing).
const PLOTS_MIN_HEIGHT: f32 = 275.0;
