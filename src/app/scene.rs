//! The scene view: flatland direct lighting. The scene to scale, the receiver's radiance by
//! importance sampling, RIS and streaming RIS against the exact reference (as curves and
//! as colour strips), their errors against time, and the numbers. Clicking the receiver
//! opens that point's 1-D resampling problem in the distribution view.

use std::sync::Arc;

use egui::{Color32, RichText, Ui};
use egui_plot::{Legend, Line, LineStyle, Plot, PlotPoints, VLine};
use serde::{Deserialize, Serialize};

use super::integrate::log_label;
use super::settings::Settings;
use super::view::{View, ViewCtx, ViewResponse};
use crate::core::estimators::Estimator;
use crate::core::limits;
use crate::core::scene::{Goal, Scene, Scored};
use crate::worker::{Job, Output, SceneOutput, SceneSource};

/// Colour of each method's curves: the app's one estimator palette.
pub fn method_color(m: Estimator) -> Color32 {
    super::style::estimator_colour(m)
}

/// Settings of the scene view.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SceneSettings {
    /// A built-in scene's name or a scene file's path.
    pub scene: String,
    /// Candidates per sample of RIS and streaming RIS.
    pub m: u64,
    /// Equal time (each method renders for `seconds`) instead of equal samples (`spp`).
    pub equal_time: bool,
    pub seconds: f64,
    pub spp: u64,
    pub pixels: usize,
    /// The receiver point whose 1-D problem the distribution view shows, if one was clicked.
    pub point: Option<f64>,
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
        Ok(Some(Job::Scene {
            scene: SceneSource::Named(own.scene.trim().to_string()),
            methods: vec![Estimator::Is, Estimator::Ris, Estimator::StreamingRis],
            m: limits::M.clamp(own.m),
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
                    .logarithmic(true)
                    .text("s per method"),
            )
            .on_hover_text("Rendering time of each method.");
        } else {
            ui.add(
                egui::Slider::new(&mut sc.spp, 1..=4096)
                    .logarithmic(true)
                    .text("spp"),
            )
            .on_hover_text("Samples per pixel of each method.");
        }
    });
}

/// Draws the view; returns the plots' screen rectangle and what the user did.
fn show(
    ui: &mut Ui,
    s: &mut SceneSettings,
    reproducible: bool,
    out: Option<&SceneOutput>,
) -> SceneResponse {
    options_ui(ui, s);
    let Some(o) = out else {
        ui.label("Rendering…");
        return SceneResponse::default();
    };
    let mut action = None;
    let timed = !reproducible;
    numbers(ui, o, timed);
    let top = ui.cursor().min;
    let avail = ui.available_height();
    let plots_h = (avail * 0.5).max(120.0);
    ui.columns(2, |cols| {
        if let Some(a) = scene_plot(&mut cols[0], &o.scene, s.point, plots_h) {
            action = Some(a);
        }
        if timed {
            error_plot(&mut cols[1], o, plots_h);
        } else {
            cols[1].label(
                "(MSE against time is hidden in reproducible renders: it depends on the clock.)",
            );
        }
    });
    let (a, floor) = radiance_plot(ui, o, s.point, (avail * 0.32).max(100.0));
    if a.is_some() {
        action = a;
    }
    strips(ui, o);
    let rect = egui::Rect::from_min_max(top, ui.min_rect().max);
    SceneResponse {
        rect: Some(rect),
        action,
        floor: Some(floor),
    }
}

fn numbers(ui: &mut Ui, o: &SceneOutput, timed: bool) {
    let is_eff = o
        .runs
        .iter()
        .find(|r| r.scored.image.method == Estimator::Is)
        .and_then(|r| r.scored.efficiency);
    egui::Grid::new("scene numbers")
        .striped(true)
        .show(ui, |ui| {
            for h in [
                "method",
                "M",
                "spp",
                "MSE",
                "shadow tests",
                "seconds",
                "efficiency 1/(MSE·s)",
                "vs IS",
            ] {
                ui.label(RichText::new(h).strong());
            }
            ui.end_row();
            for r in o.runs.iter().map(|r| &r.scored) {
                let img = &r.image;
                let mono = |t: String| RichText::new(t).monospace();
                ui.label(RichText::new(img.method.name()).color(method_color(img.method)));
                ui.label(img.m.to_string());
                ui.label(img.spp.to_string());
                ui.label(mono(crate::report::or_dash(Some(r.mse), |v| {
                    format!("{v:.3e}")
                })));
                ui.label(mono(img.shadow_tests.to_string()));
                if timed {
                    ui.label(mono(format!("{:.2}", img.seconds)));
                    ui.label(mono(crate::report::or_dash(r.efficiency, |v| {
                        format!("{v:.3e}")
                    })));
                    match (r.efficiency, is_eff) {
                        (Some(v), Some(e)) if e > 0.0 => ui.label(mono(format!("{:.2}×", v / e))),
                        _ => ui.label("—"),
                    };
                } else {
                    // Timings differ from run to run; reproducible renders leave them out.
                    for _ in 0..3 {
                        ui.label("—");
                    }
                }
                ui.end_row();
            }
        });
    ui.label(
        RichText::new(
            "RIS draws M candidates by light power, weighs them by the unshadowed contribution \
             g and traces one shadow ray for the one it keeps: it pays off when shadow rays \
             cost much more than candidates. Click the floor to see one point's problem.",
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
    let resp = Plot::new("scene drawing")
        .height(height)
        .data_aspect(1.0)
        .legend(Legend::default())
        .allow_scroll(false)
        .allow_double_click_reset(true)
        .show(ui, |plot| {
            for (k, o) in scene.occluders.iter().enumerate() {
                let name = if k == 0 { "occluders" } else { "" };
                plot.line(
                    Line::new(name, vec![o.a, o.b])
                        .color(Color32::from_gray(110))
                        .width(1.5),
                );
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
    let resp = Plot::new("scene radiance")
        .height(height)
        .legend(Legend::default())
        .x_axis_label("receiver x")
        .y_axis_label("outgoing radiance")
        .include_y(0.0)
        .allow_scroll(false)
        .show(ui, |plot| {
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
        });
    (clicked_x(&resp).map(SceneAction::OpenPoint), resp.transform)
}

fn error_plot(ui: &mut Ui, o: &SceneOutput, height: f32) {
    Plot::new("scene mse vs time")
        .height(height)
        .legend(Legend::default())
        .x_axis_label("seconds (log)")
        .y_axis_label("MSE (log)")
        .x_axis_formatter(log_label)
        .y_axis_formatter(log_label)
        .allow_scroll(false)
        .show(ui, |plot| {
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
        });
}

/// One row of coloured cells per method and for the reference: the receiver as it looks.
fn strips(ui: &mut Ui, o: &SceneOutput) {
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
        ui.horizontal(|ui| {
            ui.add_sized([110.0, 16.0], egui::Label::new(RichText::new(name).small()));
            let w = ui.available_width().max(16.0);
            let (rect, _) = ui.allocate_exact_size(egui::vec2(w, 16.0), egui::Sense::hover());
            let n = values.len().max(1);
            let cell = rect.width() / n as f32;
            let painter = ui.painter_at(rect);
            for (i, &v) in values.iter().enumerate() {
                let x0 = rect.left() + cell * i as f32;
                let r = egui::Rect::from_min_max(
                    egui::pos2(x0, rect.top()),
                    egui::pos2(x0 + cell + 0.5, rect.bottom()),
                );
                painter.rect_filled(r, 0.0, tone(v));
            }
        });
    }
}
