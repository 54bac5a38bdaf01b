//! The scene view's plots: the receiver's radiance of every method against the exact
//! reference, and the MSE against time (in Play mode, against the frame).

use egui::Ui;
use egui_plot::{Line, Plot, PlotPoints};

use super::drawing::{REFERENCE, chosen_point, clicked_x};
use super::play;
use super::shown::{Picture, SceneAction, Shown};
use crate::app::style::{self, LegendEntry, Swatch};
use crate::app::widgets::log_label;
use crate::core::scene::Scene;
use crate::worker::SceneOutput;

/// The MSE plot `height` tall: against time (still), or against the frame (Play mode).
pub(super) fn mse_part(ui: &mut Ui, v: Shown, timed: bool, height: f32) {
    match v {
        Shown::Frame(f, player) => play::mse_plot(ui, f, player, height),
        Shown::Still(o) if timed => error_plot(ui, o, height),
        Shown::Still(_) => {
            ui.label(
                "(MSE against time is hidden in reproducible renders: it depends on the clock.)",
            );
        }
    }
}

pub(super) fn radiance_plot(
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
                style::scene_method_colour(method),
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
                        .color(style::scene_method_colour(method))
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
            LegendEntry::new(m.name(), style::scene_method_colour(m), Swatch::Solid)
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
                        .color(style::scene_method_colour(r.scored.image.method))
                        .width(2.0),
                );
            }
        },
    );
}
