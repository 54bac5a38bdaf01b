//! The scene to scale: occluders, emitters coloured by power and the receiver; a click on
//! the floor opens that point's problem, and in Play mode an end point is dragged.

use egui::{Color32, Ui};
use egui_plot::{Line, LineStyle, Plot, VLine};

use super::play::{self, PlayAction};
use super::settings::SceneSettings;
use super::shown::{Picture, SceneAction, Shown};
use crate::app::style::{self, LegendEntry, OCCLUDER, Swatch};
use crate::core::scene::Scene;

/// Colour of the exact reference.
pub const REFERENCE: Color32 = style::REFERENCE;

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

/// The scene drawing (in Play mode the frame's, its end points draggable) `height` tall: a
/// click on the floor, a drag, and how it maps the scene to the screen.
pub(super) fn drawing_part(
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
        let colour = crate::app::widgets::error_color(ui);
        ui.colored_label(colour, format!("the dragged scene is refused: {why}"));
    }
    let draggable = frame.is_some();
    let resp = scene_plot(ui, picture.scene, s.point, height, draggable);
    let action = clicked_x(&resp).map(SceneAction::OpenPoint);
    let play = draggable
        .then(|| play::drag_action(ui, &resp, picture.scene))
        .flatten();
    (action, play, Some(resp.transform))
}

/// The marker of the receiver point whose problem was opened.
pub(super) fn chosen_point(x: f64) -> VLine {
    VLine::new("chosen point", x)
        .color(style::SELECTED)
        .style(LineStyle::dashed_dense())
}

/// Receiver x of a click on a plot whose x axis is the floor.
pub(super) fn clicked_x(resp: &egui_plot::PlotResponse<()>) -> Option<f64> {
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
        // Play mode says beside its controls that end points are dragged: a legend entry
        // does not wrap, and a longer one ran past a narrow column.
        LegendEntry::new("receiver (click a point)", REFERENCE, Swatch::Solid),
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
