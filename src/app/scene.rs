//! The scene view: flatland direct lighting. The scene to scale, the receiver's radiance by
//! importance sampling, RIS, streaming RIS, guided sampling and ReSTIR against the exact
//! reference (as curves
//! and as colour strips), their signed errors averaged over independent runs (bias strips),
//! their errors against time, and the numbers. Clicking the receiver
//! opens that point's 1-D resampling problem in the distribution view.

use std::sync::Arc;

use egui::{Color32, RichText, Ui};
use egui_plot::{Line, LineStyle, Plot, PlotPoints, VLine};

use super::style::{self, LegendEntry, OCCLUDER, Swatch};
use serde::{Deserialize, Serialize};

use super::integrate::log_label;
use super::settings::Settings;
use super::view::{View, ViewCtx, ViewResponse};
use crate::core::limits;
use crate::core::scene::{
    Goal, GuideSettings, MethodSettings, Mis, Reuse, Scene, SceneMethod, Scored, Spatial,
};
use crate::worker::{Job, Output, SceneOutput, SceneSource};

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
        let methods = SceneMethod::ALL
            .into_iter()
            .filter(|m| match m {
                SceneMethod::Is | SceneMethod::Ris | SceneMethod::StreamingRis => true,
                SceneMethod::Guided => own.guided,
                SceneMethod::Restir => own.restir,
            })
            .collect();
        Ok(Some(Job::Scene {
            scene: SceneSource::Named(own.scene.trim().to_string()),
            methods,
            settings: MethodSettings {
                m: Some(limits::M.clamp(own.m)),
                guide: own.guide,
                reuse: own.reuse,
            },
            runs: limits::RUNS.clamp(own.runs).min(MAX_APP_RUNS),
            spp: limits::SPP.clamp(own.spp),
            pixels: limits::PIXELS.clamp(own.pixels as u64) as usize,
            seed: s.seed,
            equal_time: own.equal_time.then_some(limits::SECONDS.clamp(own.seconds)),
        }))
    }

    fn receive(&mut self, output: Output) {
        match output {
            Output::Scene(sc) => self.scene = Some(sc),
            Output::Render(o) => self.result = Some(o),
            _ => {}
        }
    }

    fn show(
        &mut self,
        ui: &mut Ui,
        own: &mut SceneSettings,
        s: &Settings,
        _ctx: &ViewCtx,
    ) -> ViewResponse {
        let r = show(ui, own, s.reproducible_display, self.result.as_deref());
        self.floor = r.floor;
        ViewResponse {
            plot_rect: r.rect,
            open_point: r.action.map(|SceneAction::OpenPoint(x)| x),
        }
    }

    fn csv(&self, own: &SceneSettings, s: &Settings) -> Option<String> {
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

/// Options above the plots.
fn options_ui(ui: &mut Ui, sc: &mut SceneSettings) {
    ui.horizontal_wrapped(|ui| {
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
        number(
            ui,
            "runs",
            &mut sc.runs,
            1..=MAX_APP_RUNS,
            "Independent renderings of every method (sharing its time). The error strips show \
             their signed error averaged: noise shrinks with more runs, bias stays.",
        );
        ui.separator();
        ui.checkbox(&mut sc.guided, "guided").on_hover_text(
            "Also render with guided sampling: candidates from a proposal learned from the \
                 rendering's own shadow rays, no reservoir reused.",
        );
        ui.checkbox(&mut sc.restir, "ReSTIR")
            .on_hover_text("Also render with reservoir reuse across pixels and frames.");
    });
    if sc.guided || (sc.restir && sc.reuse.guide) {
        guide_ui(ui, &mut sc.guide);
    }
    if !sc.restir {
        return;
    }
    ui.horizontal_wrapped(|ui| {
        let r = &mut sc.reuse;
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
            )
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

/// Draws the view; returns the plots' screen rectangle and what the user did.
fn show(
    ui: &mut Ui,
    s: &mut SceneSettings,
    reproducible: bool,
    out: Option<&SceneOutput>,
) -> SceneResponse {
    let compact = style::compact(ui);
    if compact && out.is_some() {
        // Short of room: the options fold away, and the table, the plots and the strips
        // are shown one at a time.
        ui.collapsing(format!("scene {}, M = {}", s.scene, s.m), |ui| {
            options_ui(ui, s)
        });
    } else {
        options_ui(ui, s);
    }
    let Some(o) = out else {
        ui.label("Rendering…");
        return SceneResponse::default();
    };
    let mut action = None;
    let timed = !reproducible;
    // The table (a header, a row per method and a two-line caption), the plots and a few
    // strip rows: when they do not fit (a short window or a projector's zoom), the table,
    // the plots and the strips are shown one at a time.
    let table_h = style::measure(ui, |ui| numbers(ui, o, timed)).y;
    // The drawing and the MSE plot stand side by side, or in a narrow window one above the
    // other (shown on their own).
    let narrow = ui.available_width() < 2.0 * SIDE_BY_SIDE_MIN_WIDTH;
    let fits = !narrow && ui.available_height() >= table_h + PLOTS_MIN_HEIGHT + STRIPS_MIN_HEIGHT;
    // Narrow, the drawing and the MSE plot are shown one at a time too.
    let names: &[&str] = if narrow {
        &["table", "radiance", "scene", "MSE vs time", "strips"]
    } else {
        &["table", "radiance", "scene and MSE", "strips"]
    };
    let shown = (compact || !fits).then(|| names[style::pick_one(ui, "scene shown", names)]);
    let part = |names: &[&str]| shown.is_none_or(|p| names.contains(&p));
    if shown == Some("table") {
        style::scroll_down(ui, "scene numbers", |ui| numbers(ui, o, timed));
    } else if part(&["table"]) {
        numbers(ui, o, timed);
    }
    let top = ui.cursor().min;
    // Together, the plots get PLOTS_MIN_HEIGHT first and the strips (reference, each
    // method's radiance and signed error, a caption) what is left, scrolling when it is less
    // than all their rows; one at a time, each gets the whole height.
    let strips_h = STRIP_ROW * (2 * o.runs.len() + 2) as f32 + 8.0;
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
    if narrow && part(&["scene"]) {
        if let Some(a) = scene_plot(ui, &o.scene, s.point, drawing_h) {
            action = Some(a);
        }
    } else if narrow && part(&["MSE vs time"]) {
        if timed {
            error_plot(ui, o, drawing_h);
        } else {
            ui.label(
                "(MSE against time is hidden in reproducible renders: it depends on the clock.)",
            );
        }
    } else if part(&["scene and MSE"]) {
        ui.columns(2, |cols| {
            if let Some(a) = scene_plot(&mut cols[0], &o.scene, s.point, drawing_h) {
                action = Some(a);
            }
            if timed {
                error_plot(&mut cols[1], o, drawing_h);
            } else {
                cols[1].label(
                    "(MSE against time is hidden in reproducible renders: it depends on the \
                     clock.)",
                );
            }
        });
    }
    let mut floor = None;
    if part(&["radiance"]) {
        let (a, f) = radiance_plot(ui, o, s.point, radiance_h);
        if a.is_some() {
            action = a;
        }
        floor = Some(f);
    }
    if part(&["strips"]) {
        style::scroll_down(ui, "scene strips", |ui| {
            let r = ui.scope(|ui| strips(ui, o)).response.rect;
            style::record_table(ui, "scene strips", r);
        });
    }
    // Only the table: nothing to save as a plot.
    let rect = (shown != Some("table")).then(|| egui::Rect::from_min_max(top, ui.min_rect().max));
    SceneResponse {
        rect,
        action,
        floor,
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

fn scene_plot(ui: &mut Ui, scene: &Scene, point: Option<f64>, height: f32) -> Option<SceneAction> {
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
        LegendEntry::new("receiver (click a point)", REFERENCE, Swatch::Solid),
    ];
    let plot = Plot::new("scene drawing")
        .data_aspect(1.0)
        .allow_scroll(false)
        .allow_double_click_reset(true);
    let resp = style::plot_with_legend(ui, "scene drawing", plot, Some(height), &entries, |plot| {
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
    });
    clicked_x(&resp).map(SceneAction::OpenPoint)
}

fn radiance_plot(
    ui: &mut Ui,
    o: &SceneOutput,
    point: Option<f64>,
    height: f32,
) -> (Option<SceneAction>, egui_plot::PlotTransform) {
    let xs: Vec<f64> = (0..o.pixels)
        .map(|i| Scene::pixel_centre(i, o.pixels)[0])
        .collect();
    let series = |ys: &[f64]| -> PlotPoints<'static> {
        xs.iter()
            .zip(ys)
            .map(|(&x, &y)| [x, y])
            .collect::<Vec<_>>()
            .into()
    };
    let mut entries: Vec<LegendEntry> = o
        .runs
        .iter()
        .map(|r| {
            let img = &r.scored.image;
            LegendEntry::new(
                format!("{} (M = {})", img.method.name(), img.m),
                method_color(img.method),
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
            for img in o.runs.iter().map(|r| &r.scored.image) {
                plot.line(
                    Line::new(
                        format!("{} (M = {})", img.method.name(), img.m),
                        series(&img.radiance),
                    )
                    .color(method_color(img.method))
                    .width(1.0),
                );
            }
            plot.line(
                Line::new("reference (exact)", series(&o.reference))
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

/// The least width of the drawing and the MSE plot side by side, each.
const SIDE_BY_SIDE_MIN_WIDTH: f32 = 230.0;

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

/// The signed error of every method per pixel, averaged over the runs: noise that shrinks
/// as runs are added, and bias that does not (ReSTIR's uniform weights with visibility
/// reuse: blue, too dark, near shadow boundaries).
fn bias_strips(ui: &mut Ui, o: &SceneOutput) {
    let Some(runs) = o.runs.first().map(|r| r.scored.runs) else {
        return;
    };
    // One scale for all methods: a tenth of the brightest reference pixel.
    let scale = 0.1 * o.reference.iter().copied().fold(0.0f64, f64::max);
    ui.label(
        RichText::new(format!(
            "signed error (image − exact) averaged over {runs} run{}: blue too dark, red too \
             bright, full colour at ±{:.2e} (a tenth of the brightest pixel)",
            if runs == 1 { "" } else { "s" },
            scale
        ))
        .small()
        .weak(),
    );
    for r in &o.runs {
        let name = format!("{} error", r.scored.image.method.name());
        strip_row(ui, name, &r.signed_error, |e| signed_color(e, scale));
    }
}

/// One row of coloured cells per method and for the reference: the receiver as it looks.
fn strips(ui: &mut Ui, o: &SceneOutput) {
    // The strips come last in the view: their tight spacing changes nothing after them.
    ui.spacing_mut().item_spacing.y = 2.0;
    ui.spacing_mut().interact_size.y = STRIP_ROW - 2.0;
    let peak = o.reference.iter().copied().fold(0.0f64, f64::max);
    let tone = |v: f64| -> Color32 {
        let t = if peak > 0.0 {
            (v / peak).clamp(0.0, 1.0)
        } else {
            0.0
        };
        // Display gamma so that the penumbra's gradations stay visible.
        Color32::from_gray((255.0 * t.powf(1.0 / 2.2)).round() as u8)
    };
    let mut rows: Vec<(String, &[f64])> = vec![("reference".into(), &o.reference)];
    for r in &o.runs {
        rows.push((
            r.scored.image.method.name().to_string(),
            &r.scored.image.radiance,
        ));
    }
    for (name, values) in rows {
        strip_row(ui, name, values, tone);
    }
    bias_strips(ui, o);
}
