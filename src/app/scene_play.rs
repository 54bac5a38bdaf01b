//! The scene view's Play mode: a moving scene rendered frame by frame by the worker's play
//! job ([`crate::worker::play`]), one frame per displayed frame. It shows the current
//! frame's image for every method beside that frame's exact reference, their frame MSE
//! against the frame number (a rolling window) and the frame's signed errors; Play/Pause,
//! Step and a frame slider drive it. An end point of an emitter or an occluder can be dragged
//! in the scene drawing while it plays: the dragged scene (its parts still moving as the file
//! says) is rendered from the next frame on, its reference with it.

use std::collections::VecDeque;
use std::sync::Arc;
use std::time::Instant;

use egui::{RichText, Ui};
use egui_plot::{Line, Plot};
use serde::{Deserialize, Serialize};

use super::integrate::log_label;
use super::scene::method_color;
use super::style::{self, LegendEntry, Swatch};
use crate::core::limits;
use crate::core::scene::{Reuse, Scene, SceneMethod};
use crate::worker::{PlayClock, PlayFrame};

/// The persisted settings of Play mode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PlaySettings {
    /// Render frame by frame (Play mode) instead of the accumulated rendering.
    pub on: bool,
    /// Samples per pixel of each method and frame.
    pub spp_per_frame: u64,
    /// ReSTIR's reuse in Play mode (the animation defaults, [`Reuse::moving`]).
    pub reuse: Reuse,
}

impl Default for PlaySettings {
    fn default() -> Self {
        PlaySettings {
            on: false,
            spp_per_frame: 1,
            reuse: Reuse::moving(),
        }
    }
}

/// Frames of the MSE plot's rolling window.
pub const MSE_WINDOW: u64 = 240;

/// Frame arrivals the frame rate is measured over.
const RATE_FRAMES: usize = 30;

/// The player: what was asked of the play job, what it sent, and the MSE history.
#[derive(Debug, Default)]
pub struct Player {
    /// How the view asks the play job for frames.
    pub clock: PlayClock,
    /// The frame shown.
    pub frame: Option<Box<PlayFrame>>,
    /// Whether each frame received asks for the next.
    pub playing: bool,
    /// (frame, each method's MSE) of the frames shown, in frame order, within
    /// [`MSE_WINDOW`] frames of the newest.
    pub history: VecDeque<(u64, Vec<(SceneMethod, f64)>)>,
    /// When the last frames arrived while playing.
    arrivals: VecDeque<Instant>,
    /// The end point being dragged.
    grab: Option<Grab>,
}

/// An emitter or an occluder of a scene, by index.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Part {
    Emitter(usize),
    Occluder(usize),
}

/// An end point of a part, as the drawing found it under the pointer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GrabTarget {
    pub part: Part,
    /// The second end point (b) rather than the first (a).
    pub end_b: bool,
    /// Where it was drawn (in the frame shown) when the drag began.
    pub from: [f64; 2],
}

/// A drag under way.
#[derive(Debug, Clone)]
struct Grab {
    target: GrabTarget,
    /// The scene it started from (the job's, or an earlier edit).
    source: Arc<Scene>,
}

/// The end points of every part of `scene`, with what they are.
fn end_points(scene: &Scene) -> impl Iterator<Item = (Part, bool, [f64; 2])> + '_ {
    let ends = |part: Part, a: [f64; 2], b: [f64; 2]| [(part, false, a), (part, true, b)];
    let emitters = scene.emitters.iter().enumerate();
    let occluders = scene.occluders.iter().enumerate();
    emitters
        .flat_map(move |(i, e)| ends(Part::Emitter(i), e.segment.a, e.segment.b))
        .chain(occluders.flat_map(move |(i, o)| ends(Part::Occluder(i), o.a, o.b)))
}

/// The end point nearest to `at` within `radius` screen points, in the drawing of `scene`
/// whose transform is `t`.
pub fn grab_target(
    scene: &Scene,
    t: &egui_plot::PlotTransform,
    at: egui::Pos2,
    radius: f32,
) -> Option<GrabTarget> {
    end_points(scene)
        .map(|(part, end_b, p)| {
            let screen = t.position_from_point(&egui_plot::PlotPoint::new(p[0], p[1]));
            (screen.distance(at), part, end_b, p)
        })
        .filter(|(d, ..)| *d <= radius)
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, part, end_b, from)| GrabTarget { part, end_b, from })
}

impl Player {
    /// The number of the frame shown.
    pub fn shown(&self) -> Option<u64> {
        self.frame.as_ref().map(|f| f.frame())
    }

    /// Whether a frame asked for has not arrived yet.
    pub fn waiting(&self) -> bool {
        let latest = self.clock.latest();
        latest.seq > 0 && self.frame.as_ref().map(|f| f.request.seq) != Some(latest.seq)
    }

    /// The frame asked for last (the one shown next), if any.
    fn target(&self) -> Option<u64> {
        let latest = self.clock.latest();
        (latest.seq > 0).then_some(latest.frame)
    }

    /// Plays from the frame shown.
    pub fn play(&mut self) {
        self.playing = true;
        self.arrivals.clear();
        if !self.waiting() {
            self.request_next();
        }
    }

    /// Stops asking for frames (a frame already asked for still arrives).
    pub fn pause(&mut self) {
        self.playing = false;
        self.arrivals.clear();
    }

    /// Pauses and asks for the frame after the one asked for last.
    pub fn step(&mut self) {
        self.pause();
        self.request_next();
    }

    /// Asks for frame `t` (playing goes on from there).
    pub fn seek(&mut self, t: u64) {
        self.clock.request(limits::AT_FRAME.clamp(t));
    }

    fn request_next(&mut self) {
        let next = self.target().map_or(0, |t| t.saturating_add(1));
        self.seek(next);
    }

    /// Asks for the first frame when Play mode shows nothing and has asked for nothing.
    pub fn start(&mut self) {
        if self.clock.latest().seq == 0 {
            self.seek(0);
        }
    }

    /// Takes a frame of the play job; while playing, asks for the next one at once (so the
    /// job renders it while this one is shown).
    pub fn receive(&mut self, f: Box<PlayFrame>) {
        let t = f.frame();
        // A frame at or before the newest one kept (a scrub back, or the same frame rendered
        // again with new settings) replaces the history from there on.
        while self.history.back().is_some_and(|(k, _)| *k >= t) {
            self.history.pop_back();
        }
        self.history
            .push_back((t, f.methods.iter().map(|m| (m.method, m.mse)).collect()));
        while self
            .history
            .front()
            .is_some_and(|(k, _)| k.saturating_add(MSE_WINDOW) <= t)
        {
            self.history.pop_front();
        }
        let answers_latest = f.request.seq == self.clock.latest().seq;
        self.frame = Some(f);
        if self.playing {
            self.arrivals.push_back(Instant::now());
            if self.arrivals.len() > RATE_FRAMES {
                self.arrivals.pop_front();
            }
            if answers_latest {
                self.request_next();
            }
        }
    }

    /// Starts dragging `target` of the scene rendered (the edit in force, or `base`, the
    /// job's scene).
    pub fn grab(&mut self, target: GrabTarget, base: Option<&Arc<Scene>>) {
        if let Some(source) = self.clock.edited().or_else(|| base.cloned()) {
            self.grab = Some(Grab { target, source });
        }
    }

    /// Moves the end point being dragged so that it is drawn at `to` (exactly for a part that
    /// does not move or only shifts; a turning part turns about its new midpoint); the play
    /// job renders the edited scene from the next frame on (paused: the frame shown again).
    pub fn drag_to(&mut self, to: [f64; 2]) {
        let Some(g) = &self.grab else {
            return;
        };
        let mut s = (*g.source).clone();
        let seg = match g.target.part {
            Part::Emitter(i) => s.emitters.get_mut(i).map(|e| &mut e.segment),
            Part::Occluder(i) => s.occluders.get_mut(i),
        };
        let Some(seg) = seg else {
            return;
        };
        let end = if g.target.end_b {
            &mut seg.b
        } else {
            &mut seg.a
        };
        // A shift moves the given end point by the same amount at every frame.
        *end = [
            end[0] + to[0] - g.target.from[0],
            end[1] + to[1] - g.target.from[1],
        ];
        self.clock.edit(Some(Arc::new(s)));
        if !self.playing {
            self.seek(self.target().unwrap_or(0));
        }
    }

    /// Ends the drag (the edit stays).
    pub fn release(&mut self) {
        self.grab = None;
    }

    /// Forgets the edit (a new scene was loaded).
    pub fn forget_edit(&mut self) {
        self.grab = None;
        self.clock.edit(None);
    }

    /// Frames shown per second while playing, over the last [`RATE_FRAMES`] frames.
    pub fn frames_per_second(&self) -> Option<f64> {
        let (first, last) = (self.arrivals.front()?, self.arrivals.back()?);
        let span = last.duration_since(*first).as_secs_f64();
        (self.arrivals.len() >= 2 && span > 0.0).then(|| (self.arrivals.len() - 1) as f64 / span)
    }
}

/// What the user asked of the player.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlayAction {
    TogglePlay,
    Step,
    Seek(u64),
    /// Back to the accumulated rendering.
    Stop,
    /// A drag in the scene drawing began on this end point.
    Grab(GrabTarget),
    /// The pointer dragging it is at this point of the drawing.
    DragTo([f64; 2]),
    Release,
}

/// What a drag in the scene drawing (`resp`, drawing `scene`) asks for.
pub fn drag_action(
    ui: &Ui,
    resp: &egui_plot::PlotResponse<()>,
    scene: &Scene,
) -> Option<PlayAction> {
    /// How near an end point a drag must begin, in points.
    const GRAB_RADIUS: f32 = 10.0;
    let r = &resp.response;
    if r.drag_started() {
        let origin = ui.input(|i| i.pointer.press_origin())?;
        return grab_target(scene, &resp.transform, origin, GRAB_RADIUS).map(PlayAction::Grab);
    }
    if r.drag_stopped() {
        return Some(PlayAction::Release);
    }
    if r.dragged() {
        let p = resp
            .transform
            .value_from_position(r.interact_pointer_pos()?);
        return Some(PlayAction::DragTo([p.x, p.y]));
    }
    None
}

/// The largest period of `scene`'s moving parts, in frames (None for a still scene).
fn longest_period(scene: &Scene) -> Option<f64> {
    let a = &scene.animation;
    a.emitters
        .iter()
        .flat_map(|m| [m.motion.map(|m| m.period), m.flicker.map(|f| f.period)])
        .flatten()
        .chain(a.occluders.iter().map(|m| m.motion.period))
        .reduce(f64::max)
}

/// The Play mode row: Play/Pause, Step, the frame slider, samples per frame, the rate.
pub fn controls(
    ui: &mut Ui,
    own: &mut PlaySettings,
    player: &Player,
    scene: Option<&Scene>,
    timed: bool,
) -> Option<PlayAction> {
    let mut action = None;
    ui.horizontal_wrapped(|ui| {
        let label = if player.playing { "Pause" } else { "Play" };
        if ui
            .button(label)
            .on_hover_text("Render one frame per displayed frame (Space).")
            .clicked()
        {
            action = Some(PlayAction::TogglePlay);
        }
        if ui
            .button("Step")
            .on_hover_text("Pause and render the next frame (. key).")
            .clicked()
        {
            action = Some(PlayAction::Step);
        }
        // The slider spans two of the longest periods; the frame may go beyond as it plays.
        let span = scene
            .and_then(longest_period)
            .map_or(240.0, |p| (2.0 * p).ceil().clamp(1.0, 1e6));
        let mut t = player.target().unwrap_or(0);
        let before = t;
        ui.spacing_mut().slider_width = 160.0;
        ui.add(
            egui::Slider::new(&mut t, 0..=span as u64)
                .clamping(egui::SliderClamping::Edits)
                .text("frame"),
        )
        .on_hover_text(
            "Scrub the frame number: the frame is rendered with the reservoirs of the frames \
             shown before (a jump is a sudden motion to the reuse).",
        );
        if t != before {
            action = Some(PlayAction::Seek(t));
        }
        let l = ui.label("spp / frame");
        ui.add(egui::DragValue::new(&mut own.spp_per_frame).range(1..=64))
            .labelled_by(l.id)
            .on_hover_text("Samples per pixel of each method in each frame.");
        if ui
            .button("Still rendering")
            .on_hover_text("Leave Play mode: every method accumulates samples of one frame.")
            .clicked()
        {
            action = Some(PlayAction::Stop);
        }
        if let Some(scene) = scene
            && scene.is_still()
        {
            ui.label(RichText::new("(this scene does not move)").weak());
        }
        if timed {
            let rate = player
                .frames_per_second()
                .map_or("—".into(), |r| format!("{r:.1}"));
            let worker = player
                .frame
                .as_ref()
                .map_or("—".into(), |f| format!("{:.1}", f.seconds * 1e3));
            ui.label(
                RichText::new(format!("{rate} frames/s · worker {worker} ms/frame")).monospace(),
            );
        }
    });
    action
}

/// The frame's numbers: per method its frame MSE, the mean over the window, the frame's
/// mean signed error and its time.
pub fn numbers(ui: &mut Ui, f: &PlayFrame, player: &Player, timed: bool) {
    let window_mean = |m: SceneMethod| {
        let v: Vec<f64> = player
            .history
            .iter()
            .filter_map(|(_, ms)| ms.iter().find(|(k, _)| *k == m).map(|(_, e)| *e))
            .collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    ui.label(RichText::new(format!("frame {}", f.frame())).strong());
    let head = [
        ("method", ""),
        ("M", ""),
        ("spp", ""),
        ("frame MSE", ""),
        ("mean MSE (window)", ""),
        (
            "signed error",
            "The frame's mean signed error (image − exact) over the pixels.",
        ),
        ("shadow tests", ""),
        ("ms", ""),
    ];
    let mono = |t: String| RichText::new(t).monospace();
    let rows: Vec<Vec<RichText>> = f
        .methods
        .iter()
        .map(|m| {
            vec![
                RichText::new(m.method.name()).color(method_color(m.method)),
                RichText::new(m.m.to_string()),
                RichText::new(m.image.spp.to_string()),
                mono(format!("{:.3e}", m.mse)),
                mono(crate::report::or_dash(window_mean(m.method), |v| {
                    format!("{v:.3e}")
                })),
                mono(format!("{:+.2e}", m.bias)),
                mono(m.image.shadow_tests.to_string()),
                mono(if timed {
                    format!("{:.2}", m.image.seconds * 1e3)
                } else {
                    "—".into()
                }),
            ]
        })
        .collect();
    // Stacked to the width and recorded, as the still rendering's table.
    style::fitted_table(ui, "scene numbers", &head, &rows);
    style::caption(
        ui,
        RichText::new(
            "Each frame's image comes from that frame's samples alone (ReSTIR: and the \
             reservoirs carried from the frames before, guided sampling: what its guide \
             learned), against that frame's exact reference. Temporal reuse lags where the \
             lighting moves; `current` temporal weights are biased there.",
        )
        .small()
        .weak(),
    );
}

/// Frame MSE against the frame number over the rolling window (log scale).
pub fn mse_plot(ui: &mut Ui, f: &PlayFrame, player: &Player, height: f32) {
    let entries: Vec<LegendEntry> = f
        .methods
        .iter()
        .map(|m| LegendEntry::new(m.method.name(), method_color(m.method), Swatch::Solid))
        .collect();
    let plot = Plot::new("play mse vs frame")
        .x_axis_label("frame")
        .y_axis_label("frame MSE (log)")
        .y_axis_formatter(log_label)
        .allow_scroll(false)
        .allow_drag(false)
        .allow_zoom(false);
    style::plot_with_legend(
        ui,
        "play mse vs frame",
        plot,
        Some(height),
        &entries,
        |plot| {
            for m in &f.methods {
                let pts: Vec<[f64; 2]> = player
                    .history
                    .iter()
                    .filter_map(|(t, ms)| {
                        let e = ms.iter().find(|(k, _)| *k == m.method)?.1;
                        (e > 0.0).then(|| [*t as f64, e.log10()])
                    })
                    .collect();
                plot.line(
                    Line::new(m.method.name(), pts)
                        .color(method_color(m.method))
                        .width(1.5),
                );
            }
        },
    );
}
