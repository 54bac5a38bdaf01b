//! The scene view: flatland direct lighting. The scene to scale, the receiver's radiance by
//! importance sampling, RIS, streaming RIS, guided sampling and ReSTIR against the exact
//! reference (as curves
//! and as colour strips), their signed errors averaged over independent runs (bias strips),
//! their errors against time, and the numbers. Clicking the receiver
//! opens that point's 1-D resampling problem in the distribution view. In Play mode
//! ([`super::scene_play`]) a moving scene is rendered frame by frame instead.

use std::sync::Arc;

use egui::{Color32, RichText, Ui};
use egui_plot::{Line, LineStyle, Plot, PlotPoints, VLine};

use super::style::{self, LegendEntry, OCCLUDER, Swatch};
use serde::{Deserialize, Serialize};

use super::integrate::log_label;
use super::scene_play::{self, PlayAction, PlaySettings, Player};
use super::settings::Settings;
use super::shortcuts::Command;
use super::view::{View, ViewCtx, ViewResponse};
use crate::core::limits;
use crate::core::scene::{
    Goal, GuideSettings, MethodSettings, Mis, Reuse, Scene, SceneMethod, Scored, Spatial,
    TemporalMis,
};
use crate::worker::{Job, Output, PlayFrame, SceneOutput, SceneSource};

/// Colour of each method's curves: the app's one palette.
pub fn method_color(m: SceneMethod) -> Color32 {
    super::style::scene_method_colour(m)
}

/// The most independent runs the app renders at once (each method's runs share its time).
pub const MAX_APP_RUNS: u64 = 16;

/// Settings of the scene view.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SceneSettings {
    /// A built-in scene's name or a scene file's path.
    pub scene: String,
    /// Candidates per sample of RIS, streaming RIS, guided sampling and ReSTIR.
    pub m: u64,
    /// Equal time (each method renders for `seconds`) instead of equal samples (`spp`).
    pub equal_time: bool,
    pub seconds: f64,
    pub spp: u64,
    pub pixels: usize,
    /// The receiver point whose 1-D problem the distribution view shows, if one was clicked.
    pub point: Option<f64>,
    /// Render with guided sampling too.
    pub guided: bool,
    /// How the guide learns and draws (guided sampling, and ReSTIR with the guide).
    pub guide: GuideSettings,
    /// Render with ReSTIR too.
    pub restir: bool,
    /// How ReSTIR reuses reservoirs.
    pub reuse: Reuse,
    /// Independent renderings of every method; their signed errors are averaged (the bias).
    pub runs: u64,
    /// Play mode: frame by frame.
    pub play: PlaySettings,
}

impl Default for SceneSettings {
    fn default() -> Self {
        SceneSettings {
            scene: "many-lights".into(),
            m: 8,
            equal_time: true,
            seconds: 1.0,
            spp: 64,
            pixels: 256,
            point: None,
            guided: false,
            guide: GuideSettings::default(),
            restir: true,
            reuse: Reuse::default(),
            runs: 1,
            play: PlaySettings::default(),
        }
    }
}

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
}

impl SceneSettings {
    /// The methods rendered.
    fn methods(&self) -> Vec<SceneMethod> {
        SceneMethod::ALL
            .into_iter()
            .filter(|m| match m {
                SceneMethod::Is | SceneMethod::Ris | SceneMethod::StreamingRis => true,
                SceneMethod::Guided => self.guided,
                SceneMethod::Restir => self.restir,
            })
            .collect()
    }

    /// What the methods read (in Play mode, its own reuse).
    fn method_settings(&self) -> MethodSettings {
        MethodSettings {
            m: Some(limits::M.clamp(self.m)),
            guide: self.guide,
            reuse: if self.play.on {
                self.play.reuse
            } else {
                self.reuse
            },
        }
    }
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
        let scene = SceneSource::Named(own.scene.trim().to_string());
        let pixels = limits::PIXELS.clamp(own.pixels as u64) as usize;
        if own.play.on {
            return Ok(Some(Job::ScenePlay {
                scene,
                methods: own.methods(),
                settings: own.method_settings(),
                pixels,
                seed: s.seed,
                spp_per_frame: limits::SPP.clamp(own.play.spp_per_frame),
                clock: self.player.clock.clone(),
            }));
        }
        Ok(Some(Job::Scene {
            scene,
            methods: own.methods(),
            settings: own.method_settings(),
            runs: limits::RUNS.clamp(own.runs).min(MAX_APP_RUNS),
            spp: limits::SPP.clamp(own.spp),
            pixels,
            seed: s.seed,
            equal_time: own.equal_time.then_some(limits::SECONDS.clamp(own.seconds)),
        }))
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
            Output::Render(o) => self.result = Some(o),
            Output::Frame(f) => self.player.receive(f),
            _ => {}
        }
    }

    fn update(&mut self, own: &SceneSettings, _s: &Settings, _ctx: &ViewCtx) -> bool {
        if own.play.on {
            self.player.start();
        }
        false
    }

    fn command(&mut self, cmd: Command, own: &mut SceneSettings, _s: &mut Settings) -> bool {
        if !own.play.on {
            return false;
        }
        match cmd {
            Command::PlayPause => play_action(&mut self.player, own, PlayAction::TogglePlay, None),
            Command::NextDraw => play_action(&mut self.player, own, PlayAction::Step, None),
            _ => return false,
        }
        true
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

/// Colour of the exact reference.
pub const REFERENCE: Color32 = super::style::REFERENCE;

/// What the view drew and what the user did in it.
#[derive(Debug, Clone, Default)]
pub struct SceneResponse {
    /// Screen rectangle of the plots.
    pub rect: Option<egui::Rect>,
    pub action: Option<SceneAction>,
    /// How the radiance plot maps receiver x (and radiance) to the screen.
    pub floor: Option<egui_plot::PlotTransform>,
    /// How the scene drawing maps the scene to the screen.
    pub drawing: Option<egui_plot::PlotTransform>,
    /// A Play mode action (a drag in the drawing).
    pub play: Option<PlayAction>,
}

/// What the user did in the view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SceneAction {
    /// Open the 1-D problem at receiver point x in the distribution view.
    OpenPoint(f64),
}

/// An emitter's colour: dim red for the weakest, bright yellow for the most powerful
/// (by log power across the scene).
fn power_color(power: f64, lo: f64, hi: f64) -> Color32 {
    let t = if hi > lo && power > 0.0 {
        ((power.ln() - lo.ln()) / (hi.ln() - lo.ln())).clamp(0.0, 1.0)
    } else {
        1.0
    };
    let lerp = |a: f64, b: f64| (a + (b - a) * t).round() as u8;
    Color32::from_rgb(lerp(150.0, 255.0), lerp(40.0, 220.0), lerp(30.0, 40.0))
}

/// Carries out a Play mode action (`base`: the job's scene, which a drag edits).
fn play_action(
    player: &mut Player,
    own: &mut SceneSettings,
    a: PlayAction,
    base: Option<&Arc<Scene>>,
) {
    match a {
        PlayAction::TogglePlay => {
            if player.playing {
                player.pause()
            } else {
                player.play()
            }
        }
        PlayAction::Step => player.step(),
        PlayAction::Seek(t) => player.seek(t),
        PlayAction::Stop => {
            player.pause();
            own.play.on = false;
        }
        PlayAction::Grab(t) => player.grab(t, base),
        PlayAction::DragTo(p) => player.drag_to(p),
        PlayAction::Release => player.release(),
    }
}

/// Options above the plots; returns whether Play was pressed.
fn options_ui(ui: &mut Ui, sc: &mut SceneSettings) -> bool {
    let mut play = false;
    ui.horizontal_wrapped(|ui| {
        if !sc.play.on {
            play = ui
                .button("Play frames")
                .on_hover_text(
                    "Play mode: render the moving scene frame by frame, each frame from its own \
                     samples (and the reservoirs carried over), against its exact reference.",
                )
                .clicked();
        }
        ui.label("scene");
        egui::ComboBox::from_id_salt("scene name")
            .selected_text(sc.scene.clone())
            .show_ui(ui, |ui| {
                for name in Scene::builtin_names() {
                    ui.selectable_value(&mut sc.scene, name.to_string(), name);
                }
            })
            .response
            .on_hover_text("A shipped scene (assets/scenes/).");
        let label = ui.label("or file");
        ui.add(egui::TextEdit::singleline(&mut sc.scene).desired_width(160.0))
            .labelled_by(label.id)
            .on_hover_text("A scene name or the path of a scene TOML file.");
        ui.add(
            egui::Slider::new(&mut sc.pixels, 16..=1024)
                // The range is the slider's, not a limit: a value set elsewhere (M exactly,
                // a preset, `ris-lab export`) stays as it is.
                .clamping(egui::SliderClamping::Edits)
                .logarithmic(true)
                .text("pixels"),
        )
        .on_hover_text("Receiver pixels along the floor.");
    });
    // Sliders do not wrap inside a wrapped row: the rest goes on a row of its own.
    ui.horizontal_wrapped(|ui| {
        ui.spacing_mut().slider_width = 120.0;
        ui.add(
            egui::Slider::new(&mut sc.m, 1..=256)
                .clamping(egui::SliderClamping::Edits)
                .logarithmic(true)
                .text("scene M"),
        )
        .on_hover_text("Candidates per sample for RIS (one shadow test per sample either way).");
        if sc.play.on {
            return;
        }
        ui.radio_value(&mut sc.equal_time, true, "equal time")
            .on_hover_text("Every method renders for the same time.");
        ui.radio_value(&mut sc.equal_time, false, "equal samples")
            .on_hover_text("Every method takes the same number of samples per pixel.");
        if sc.equal_time {
            ui.add(
                egui::Slider::new(&mut sc.seconds, 0.1..=10.0)
                    .clamping(egui::SliderClamping::Edits)
                    .logarithmic(true)
                    .text("s per method"),
            )
            .on_hover_text("Rendering time of each method.");
        } else {
            ui.add(
                egui::Slider::new(&mut sc.spp, 1..=4096)
                    .clamping(egui::SliderClamping::Edits)
                    .logarithmic(true)
                    .text("spp"),
            )
            .on_hover_text("Samples per pixel of each method.");
        }
    });
    reuse_ui(ui, sc);
    play
}

/// ReSTIR's reuse controls.
fn reuse_ui(ui: &mut Ui, sc: &mut SceneSettings) {
    // Labelled drag values, not sliders: a wrapped row wraps them, so the controls stay
    // inside a projector's window.
    fn number<N: egui::emath::Numeric>(
        ui: &mut Ui,
        label: &str,
        value: &mut N,
        range: std::ops::RangeInclusive<N>,
        tip: &str,
    ) {
        let l = ui.label(label);
        ui.add(egui::DragValue::new(value).range(range))
            .labelled_by(l.id)
            .on_hover_text(tip);
    }
    ui.horizontal_wrapped(|ui| {
        if !sc.play.on {
            number(
                ui,
                "runs",
                &mut sc.runs,
                1..=MAX_APP_RUNS,
                "Independent renderings of every method (sharing its time). The error strips \
                 show their signed error averaged: noise shrinks with more runs, bias stays.",
            );
            ui.separator();
        }
        ui.checkbox(&mut sc.guided, "guided").on_hover_text(
            "Also render with guided sampling: candidates from a proposal learned from the \
                 rendering's own shadow rays, no reservoir reused.",
        );
        ui.checkbox(&mut sc.restir, "ReSTIR")
            .on_hover_text("Also render with reservoir reuse across pixels and frames.");
    });
    let r = if sc.play.on {
        &mut sc.play.reuse
    } else {
        &mut sc.reuse
    };
    if sc.guided || (sc.restir && r.guide) {
        guide_ui(ui, &mut sc.guide);
    }
    if !sc.restir {
        return;
    }
    ui.horizontal_wrapped(|ui| {
        let mut spatial = r.spatial.unwrap_or(Spatial {
            k: 0,
            radius: 8,
            iterations: 1,
        });
        number(
            ui,
            "neighbours k",
            &mut spatial.k,
            0..=16,
            "Spatial reuse: neighbours combined per iteration (0: none).",
        );
        number(
            ui,
            "radius (pixels)",
            &mut spatial.radius,
            1..=64,
            "Neighbours are picked uniformly within this many pixels.",
        );
        number(
            ui,
            "iterations",
            &mut spatial.iterations,
            1..=4,
            "Spatial reuse passes per frame.",
        );
        r.spatial = (spatial.k > 0).then_some(spatial);
        let mut temporal = r.temporal.is_some();
        ui.checkbox(&mut temporal, "temporal")
            .on_hover_text("Combine each pixel's reservoir with its own from the previous frame.");
        // The cap is always there (greyed out without temporal reuse): ticking temporal
        // must not move the controls after it.
        let mut cap = r
            .temporal
            .unwrap_or(crate::core::scene::DEFAULT_CONFIDENCE_CAP);
        ui.add_enabled_ui(temporal, |ui| {
            number(
                ui,
                "cap ×M",
                &mut cap,
                1.0..=100.0,
                "The previous reservoir counts for at most this many times M.",
            );
            egui::ComboBox::from_label("temporal MIS")
                .selected_text(r.temporal_mis.name())
                .show_ui(ui, |ui| {
                    for m in TemporalMis::ALL {
                        let tip = match m {
                            TemporalMis::Prior => {
                                "the previous frame's target in the weights: unbiased"
                            }
                            TemporalMis::Current => {
                                "the current target only: cheaper, biased where the lighting \
                                 changes"
                            }
                            TemporalMis::Uniform => "c/Σc: the cheapest, biased",
                        };
                        ui.selectable_value(&mut r.temporal_mis, m, m.name())
                            .on_hover_text(tip);
                    }
                });
        });
        r.temporal = temporal.then_some(cap);
        ui.checkbox(&mut r.visibility, "visibility reuse")
            .on_hover_text(
                "Trace each initial sample's shadow ray before reuse, so occluded samples do not \
                 spread (the unbiased weights then trace rays from the neighbours too).",
            );
        ui.checkbox(&mut r.guide, "guide").on_hover_text(
            "ReSTIR uses the guide (the row below): candidates from its learned proposal and \
             its visibility estimates in the resampling targets. Unbiased.",
        );
        egui::ComboBox::from_label("MIS weights")
            .selected_text(r.mis.name())
            .show_ui(ui, |ui| {
                for m in Mis::ALL {
                    let tip = match m {
                        Mis::Uniform => "c/Σc: biased where supports differ (darkens shadows)",
                        Mis::Balance => "generalized balance heuristic: unbiased, O(k²)",
                        Mis::Pairwise => "pairwise MIS: unbiased, O(k)",
                    };
                    ui.selectable_value(&mut r.mis, m, m.name())
                        .on_hover_text(tip);
                }
            });
    });
}

/// The guide's controls.
fn guide_ui(ui: &mut Ui, g: &mut GuideSettings) {
    ui.horizontal_wrapped(|ui| {
        let l = ui.label("guide bins");
        ui.add(egui::DragValue::new(&mut g.bins).range(1..=64))
            .labelled_by(l.id)
            .on_hover_text(
                "Each pixel learns from its own shadow rays how visible each of this many \
                 pieces of every light is.",
            );
        let l = ui.label("defensive share");
        ui.add(
            egui::DragValue::new(&mut g.defensive)
                .range(0.01..=1.0)
                .speed(0.01),
        )
        .labelled_by(l.id)
        .on_hover_text(
            "The share of candidates from the power proposal; the rest come from the \
                 learned one (1: the guide only weighs the targets). Positive, so the \
                 estimate stays unbiased.",
        );
    });
}

/// What the view shows: the accumulated rendering, or Play mode's frame.
#[derive(Clone, Copy)]
enum Shown<'a> {
    Still(&'a SceneOutput),
    Frame(&'a PlayFrame, &'a Player),
}

/// The receiver as the view draws it: the reference, each method's image and signed error.
struct Picture<'a> {
    scene: &'a Scene,
    reference: &'a [f64],
    /// (method, M, radiance of each pixel).
    images: Vec<(SceneMethod, u64, &'a [f64])>,
    /// (method, signed error of each pixel).
    errors: Vec<(SceneMethod, &'a [f64])>,
    /// What the signed errors are.
    errors_are: String,
}

impl<'a> Shown<'a> {
    /// The scene drawn (in Play mode, the frame's).
    fn scene(self) -> &'a Scene {
        match self {
            Shown::Still(o) => &o.scene,
            Shown::Frame(f, _) => &f.scene,
        }
    }

    fn picture(self) -> Picture<'a> {
        match self {
            Shown::Still(o) => {
                let runs = o.runs.first().map_or(1, |r| r.scored.runs);
                Picture {
                    scene: &o.scene,
                    reference: &o.reference,
                    images: o
                        .runs
                        .iter()
                        .map(|r| {
                            let img = &r.scored.image;
                            (img.method, img.m, img.radiance.as_slice())
                        })
                        .collect(),
                    errors: o
                        .runs
                        .iter()
                        .map(|r| (r.scored.image.method, r.signed_error.as_slice()))
                        .collect(),
                    errors_are: format!(
                        "signed error (image − exact) averaged over {runs} run{}",
                        if runs == 1 { "" } else { "s" }
                    ),
                }
            }
            Shown::Frame(f, _) => Picture {
                scene: &f.scene,
                reference: &f.reference,
                images: f
                    .methods
                    .iter()
                    .map(|m| (m.method, m.m, m.image.radiance.as_slice()))
                    .collect(),
                errors: f
                    .methods
                    .iter()
                    .map(|m| (m.method, m.signed_error.as_slice()))
                    .collect(),
                errors_are: format!("signed error (image − exact) of frame {}", f.frame()),
            },
        }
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
        let started = if compact && shown.is_some() {
            // Short of room: the options fold away, and the table, the plots and the strips
            // are shown one at a time.
            ui.collapsing(format!("scene {}, M = {}", s.scene, s.m), |ui| {
                options_ui(ui, s)
            })
            .body_returned
            .unwrap_or(false)
        } else {
            options_ui(ui, s)
        };
        if started {
            s.play.on = true;
            play = Some(PlayAction::TogglePlay);
        } else if s.play.on {
            let scene = shown.map(Shown::scene);
            play = scene_play::controls(ui, &mut s.play, p, scene, timed);
        }
        match shown {
            Some(v) => show_parts(ui, s, v, timed, compact),
            None => {
                ui.label("Rendering…");
                SceneResponse::default()
            }
        }
    };
    for a in [play, response.play].into_iter().flatten() {
        play_action(player, s, a, base);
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
            // Two plots and the spacing between them in the drawing's height.
            let half = ((drawing_h - ui.spacing().item_spacing.y) / 2.0 - 4.0).max(60.0);
            (action, play, drawing) = drawing_part(ui, v, &picture, s, half);
            mse_part(ui, v, timed, half);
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
    }
}

/// The least width of half the view for the scene drawing and the MSE plot side by side, in
/// points (a plot of 140 beside its axis labels).
const HALF_MIN_WIDTH: f32 = 200.0;

/// The scene drawing (in Play mode the frame's, its end points draggable) `height` tall: a
/// click on the floor, a drag, and how it maps the scene to the screen.
fn drawing_part(
    ui: &mut Ui,
    v: Shown,
    picture: &Picture,
    s: &SceneSettings,
    height: f32,
) -> (
    Option<SceneAction>,
    Option<PlayAction>,
    Option<egui_plot::PlotTransform>,
) {
    let frame = match v {
        Shown::Frame(f, _) => Some(f),
        Shown::Still(_) => None,
    };
    if let Some(why) = frame.and_then(|f| f.refused.as_deref()) {
        let colour = super::side_panel::error_color(ui);
        ui.colored_label(colour, format!("the dragged scene is refused: {why}"));
    }
    let draggable = frame.is_some();
    let resp = scene_plot(ui, picture.scene, s.point, height, draggable);
    let action = clicked_x(&resp).map(SceneAction::OpenPoint);
    let play = draggable
        .then(|| scene_play::drag_action(ui, &resp, picture.scene))
        .flatten();
    (action, play, Some(resp.transform))
}

/// The table of a still rendering or of the frame shown.
fn table(ui: &mut Ui, v: Shown, timed: bool) {
    match v {
        Shown::Still(o) => numbers(ui, o, timed),
        Shown::Frame(f, player) => scene_play::numbers(ui, f, player, timed),
    }
}

/// The MSE plot `height` tall: against time (still), or against the frame (Play mode).
fn mse_part(ui: &mut Ui, v: Shown, timed: bool, height: f32) {
    match v {
        Shown::Frame(f, player) => scene_play::mse_plot(ui, f, player, height),
        Shown::Still(o) if timed => error_plot(ui, o, height),
        Shown::Still(_) => {
            ui.label(
                "(MSE against time is hidden in reproducible renders: it depends on the clock.)",
            );
        }
    }
}

fn numbers(ui: &mut Ui, o: &SceneOutput, timed: bool) {
    let is_eff = o
        .runs
        .iter()
        .find(|r| r.scored.image.method == SceneMethod::Is)
        .and_then(|r| r.scored.efficiency);
    let mono = |t: String| RichText::new(t).monospace();
    let rows: Vec<Vec<RichText>> = o
        .runs
        .iter()
        .map(|r| &r.scored)
        .map(|r| {
            let img = &r.image;
            let mut row = vec![
                RichText::new(img.method.name()).color(method_color(img.method)),
                RichText::new(img.m.to_string()),
                RichText::new(img.spp.to_string()),
                mono(crate::report::or_dash(Some(r.mse), |v| format!("{v:.3e}"))),
                mono(match r.bias_se {
                    Some(se) => format!("{:+.2e} ± {se:.1e}", r.bias),
                    None => format!("{:+.2e}", r.bias),
                }),
                mono(img.shadow_tests.to_string()),
            ];
            if timed {
                row.push(mono(format!("{:.2}", r.seconds)));
                row.push(mono(crate::report::or_dash(r.efficiency, |v| {
                    format!("{v:.3e}")
                })));
                row.push(match (r.efficiency, is_eff) {
                    (Some(v), Some(e)) if e > 0.0 => mono(format!("{:.2}×", v / e)),
                    _ => RichText::new("—"),
                });
            } else {
                // Timings differ from run to run; reproducible renders leave them out.
                row.extend(std::iter::repeat_n(RichText::new("—"), 3));
            }
            row
        })
        .collect();
    // A method that failed has its row, saying why; the others are shown.
    let failed = o.failed.iter().map(|(method, error)| {
        let mut row = vec![
            RichText::new(method.name()).color(method_color(*method)),
            RichText::new(format!("failed: {error}")).color(ui.visuals().error_fg_color),
        ];
        row.extend(std::iter::repeat_n(RichText::new(""), 7));
        row
    });
    let rows: Vec<Vec<RichText>> = rows.into_iter().chain(failed).collect();
    let head = [
        "method",
        "M",
        "spp",
        "MSE",
        "bias ± se",
        "shadow tests",
        "seconds",
        "efficiency 1/(MSE·s)",
        "vs IS",
    ]
    .map(|h| (h, ""));
    style::fitted_table(ui, "scene numbers", &head, &rows);
    style::caption(
        ui,
        RichText::new(
            "RIS draws M candidates by light power, weighs them by the unshadowed contribution \
             g and traces one shadow ray for the one it keeps: it pays off when shadow rays \
             cost much more than candidates. Guided sampling draws them where the pixel's own \
             shadow rays found light. ReSTIR combines each pixel's reservoir with its \
             neighbours' (spatial) and its own from the last frame (temporal). Click the floor \
             to see one point's problem.",
        )
        .small()
        .weak(),
    );
}

/// The marker of the receiver point whose problem was opened.
fn chosen_point(x: f64) -> VLine {
    VLine::new("chosen point", x)
        .color(super::style::SELECTED)
        .style(LineStyle::dashed_dense())
}

/// Receiver x of a click on a plot whose x axis is the floor.
fn clicked_x(resp: &egui_plot::PlotResponse<()>) -> Option<f64> {
    if !resp.response.clicked() {
        return None;
    }
    let pos = resp.response.interact_pointer_pos()?;
    let x = resp.transform.value_from_position(pos).x;
    (0.0..=1.0).contains(&x).then_some(x)
}

/// The scene to scale; `draggable`: its end points are dragged, not the view.
fn scene_plot(
    ui: &mut Ui,
    scene: &Scene,
    point: Option<f64>,
    height: f32,
    draggable: bool,
) -> egui_plot::PlotResponse<()> {
    let powers: Vec<f64> = scene.emitters.iter().map(|e| e.power()).collect();
    let lo = powers
        .iter()
        .copied()
        .filter(|p| *p > 0.0)
        .fold(f64::INFINITY, f64::min);
    let hi = powers.iter().copied().fold(0.0f64, f64::max);
    let entries = [
        LegendEntry::new("occluders", OCCLUDER, Swatch::Solid),
        LegendEntry::new(
            "emitters (red … yellow by power)",
            power_color(hi, lo, hi),
            Swatch::Solid,
        ),
        LegendEntry::new(
            if draggable {
                "receiver (click a point; drag an end point of a part)"
            } else {
                "receiver (click a point)"
            },
            REFERENCE,
            Swatch::Solid,
        ),
    ];
    let plot = Plot::new("scene drawing")
        .data_aspect(1.0)
        .allow_scroll(false)
        .allow_drag(!draggable)
        .allow_double_click_reset(true);
    style::plot_with_legend(ui, "scene drawing", plot, Some(height), &entries, |plot| {
        for (k, o) in scene.occluders.iter().enumerate() {
            let name = if k == 0 { "occluders" } else { "" };
            plot.line(Line::new(name, vec![o.a, o.b]).color(OCCLUDER).width(1.5));
        }
        for (k, e) in scene.emitters.iter().enumerate() {
            let name = if k == 0 { "emitters (by power)" } else { "" };
            plot.line(
                Line::new(name, vec![e.segment.a, e.segment.b])
                    .color(power_color(powers[k], lo, hi))
                    .width(3.0),
            );
        }
        plot.line(
            Line::new("receiver (click a point)", vec![[0.0, 0.0], [1.0, 0.0]])
                .color(REFERENCE)
                .width(4.0),
        );
        if let Some(x) = point {
            plot.vline(chosen_point(x));
        }
    })
}

fn radiance_plot(
    ui: &mut Ui,
    p: &Picture,
    point: Option<f64>,
    height: f32,
) -> (Option<SceneAction>, egui_plot::PlotTransform) {
    let pixels = p.reference.len();
    let xs: Vec<f64> = (0..pixels)
        .map(|i| Scene::pixel_centre(i, pixels)[0])
        .collect();
    let series = |ys: &[f64]| -> PlotPoints<'static> {
        xs.iter()
            .zip(ys)
            .map(|(&x, &y)| [x, y])
            .collect::<Vec<_>>()
            .into()
    };
    let mut entries: Vec<LegendEntry> = p
        .images
        .iter()
        .map(|&(method, m, _)| {
            LegendEntry::new(
                format!("{} (M = {m})", method.name()),
                method_color(method),
                Swatch::Solid,
            )
        })
        .collect();
    entries.push(LegendEntry::new(
        "reference (exact)",
        REFERENCE,
        Swatch::Solid,
    ));
    let plot = Plot::new("scene radiance")
        .x_axis_label("receiver x")
        .include_y(0.0)
        .allow_scroll(false);
    let y = ("outgoing radiance", "radiance");
    let resp = style::plot_with_y_label(
        ui,
        "scene radiance",
        plot,
        y,
        Some(height),
        &entries,
        |plot| {
            for &(method, m, radiance) in &p.images {
                plot.line(
                    Line::new(format!("{} (M = {m})", method.name()), series(radiance))
                        .color(method_color(method))
                        .width(1.0),
                );
            }
            plot.line(
                Line::new("reference (exact)", series(p.reference))
                    .color(REFERENCE)
                    .width(2.0),
            );
            if let Some(x) = point {
                plot.vline(chosen_point(x));
            }
        },
    );
    (clicked_x(&resp).map(SceneAction::OpenPoint), resp.transform)
}

fn error_plot(ui: &mut Ui, o: &SceneOutput, height: f32) {
    let entries: Vec<LegendEntry> = o
        .runs
        .iter()
        .map(|r| {
            let m = r.scored.image.method;
            LegendEntry::new(m.name(), method_color(m), Swatch::Solid)
        })
        .collect();
    let plot = Plot::new("scene mse vs time")
        .x_axis_label("seconds (log)")
        .y_axis_label("MSE (log)")
        .x_axis_formatter(log_label)
        .y_axis_formatter(log_label)
        .allow_scroll(false);
    style::plot_with_legend(
        ui,
        "scene mse vs time",
        plot,
        Some(height),
        &entries,
        |plot| {
            for r in &o.runs {
                let pts: Vec<[f64; 2]> = r
                    .curve
                    .iter()
                    .filter(|(t, e)| *t > 0.0 && *e > 0.0)
                    .map(|(t, e)| [t.log10(), e.log10()])
                    .collect();
                plot.line(
                    Line::new(r.scored.image.method.name(), pts)
                        .color(method_color(r.scored.image.method))
                        .width(2.0),
                );
            }
        },
    );
}

/// The colour of a signed error `e` on a scale of ±`scale`: blue below 0 (too dark), red
/// above (too bright), grey at 0.
fn signed_color(e: f64, scale: f64) -> Color32 {
    let t = if scale > 0.0 {
        (e / scale).clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let grey = 128.0;
    let (r, g, b) = if t < 0.0 {
        (
            grey * (1.0 + t),
            grey * (1.0 + t),
            grey + (255.0 - grey) * -t,
        )
    } else {
        (
            grey + (255.0 - grey) * t,
            grey * (1.0 - t),
            grey * (1.0 - t),
        )
    };
    Color32::from_rgb(r.round() as u8, g.round() as u8, b.round() as u8)
}

/// The least height the plots need, in points (their floors of 130 each and spacing).
const PLOTS_MIN_HEIGHT: f32 = 275.0;

/// The least height the strips are shown in beside the plots (they scroll in it), in
/// points: below it the view shows the table, the plots or the strips, picked by the user.
const STRIPS_MIN_HEIGHT: f32 = 4.0 * STRIP_ROW;

/// The height of one strip row with its spacing, in points (its name in the small text).
const STRIP_ROW: f32 = 16.0;

/// A row of cells: `name`, then one cell per pixel coloured by `color`.
fn strip_row(ui: &mut Ui, name: String, values: &[f64], color: impl Fn(f64) -> Color32) {
    ui.horizontal(|ui| {
        let h = STRIP_ROW - 2.0;
        ui.add_sized([110.0, h], egui::Label::new(RichText::new(name).small()));
        let w = ui.available_width().max(16.0);
        let (rect, _) = ui.allocate_exact_size(egui::vec2(w, h), egui::Sense::hover());
        let n = values.len().max(1);
        let cell = rect.width() / n as f32;
        let painter = ui.painter_at(rect);
        for (i, &v) in values.iter().enumerate() {
            let x0 = rect.left() + cell * i as f32;
            let r = egui::Rect::from_min_max(
                egui::pos2(x0, rect.top()),
                egui::pos2(x0 + cell + 0.5, rect.bottom()),
            );
            painter.rect_filled(r, 0.0, color(v));
        }
    });
}

/// The signed error of every method per pixel (averaged over the runs, or of one frame):
/// noise that shrinks as runs are added, and bias that does not (ReSTIR's uniform weights
/// with visibility reuse: blue, too dark, near shadow boundaries).
fn bias_strips(ui: &mut Ui, p: &Picture) {
    // One scale for all methods: a tenth of the brightest reference pixel.
    let scale = 0.1 * p.reference.iter().copied().fold(0.0f64, f64::max);
    ui.label(
        RichText::new(format!(
            "{}: blue too dark, red too bright, full colour at ±{:.2e} (a tenth of the \
             brightest pixel)",
            p.errors_are, scale
        ))
        .small()
        .weak(),
    );
    for &(method, errors) in &p.errors {
        let name = format!("{} error", method.name());
        strip_row(ui, name, errors, |e| signed_color(e, scale));
    }
}

/// One row of coloured cells per method and for the reference: the receiver as it looks.
fn strips(ui: &mut Ui, p: &Picture) {
    // The strips come last in the view: their tight spacing changes nothing after them.
    ui.spacing_mut().item_spacing.y = 2.0;
    ui.spacing_mut().interact_size.y = STRIP_ROW - 2.0;
    let peak = p.reference.iter().copied().fold(0.0f64, f64::max);
    let tone = |v: f64| -> Color32 {
        let t = if peak > 0.0 {
            (v / peak).clamp(0.0, 1.0)
        } else {
            0.0
        };
        // Display gamma so that the penumbra's gradations stay visible.
        Color32::from_gray((255.0 * t.powf(1.0 / 2.2)).round() as u8)
    };
    strip_row(ui, "reference".into(), p.reference, tone);
    for &(method, _, radiance) in &p.images {
        strip_row(ui, method.name().to_string(), radiance, tone);
    }
    bias_strips(ui, p);
}
