//! The trade-off view: variance, cost and efficiency against M with the fitted models, the
//! predicted and measured best M, and the standard error each method reaches in time.

use egui::{RichText, Ui};
use egui_plot::{Legend, Line, LineStyle, Plot, Points, VLine};

use super::figure1::color_for;
use super::integrate::log_label;
use super::settings::Settings;
use crate::core::tradeoff::Tradeoff;

pub fn options_ui(ui: &mut Ui, s: &mut Settings) {
    ui.horizontal_wrapped(|ui| {
        ui.label("M values");
        ui.add(egui::TextEdit::singleline(&mut s.tradeoff.m_values).desired_width(180.0))
            .on_hover_text("The M of the sweep, comma separated.");
        if let Err(e) = super::settings::parse_m_list(&s.tradeoff.m_values) {
            ui.label(RichText::new(e).color(ui.visuals().error_fg_color));
        }
        ui.add(
            egui::DragValue::new(&mut s.tradeoff.seconds_per_point)
                .range(0.01..=10.0)
                .speed(0.01)
                .prefix("s/point "),
        )
        .on_hover_text("Sampling time per measured point: longer is more precise.");
        ui.add(
            egui::DragValue::new(&mut s.tradeoff.budget)
                .range(0.0..=1e6)
                .speed(0.1)
                .prefix("budget s "),
        )
        .on_hover_text("A time budget: the standard error each method reaches in it.");
        ui.add(
            egui::DragValue::new(&mut s.tradeoff.target_error)
                .range(0.0..=1e6)
                .speed(1e-5)
                .prefix("goal se "),
        )
        .on_hover_text("A standard-error goal: the time each method needs for it.");
    });
}

fn log_plot<'a>(id: &'a str, y: &'a str, height: f32) -> Plot<'a> {
    Plot::new(id)
        .height(height)
        .legend(Legend::default())
        .x_axis_label("log10 M")
        .y_axis_label(y)
        .x_axis_formatter(log_label)
        .y_axis_formatter(log_label)
}

pub fn show(ui: &mut Ui, s: &mut Settings, out: Option<&Tradeoff>) -> Option<egui::Rect> {
    options_ui(ui, s);
    let Some(t) = out else {
        ui.label("Measuring (the sweep takes a few seconds)…");
        return None;
    };
    ui.label(
        RichText::new(format!(
            "T = N·(M·T_x + T_y): T_x = {:.3e} s, T_y = {:.3e} s    V = (A + B/M)/N: A = {:.3e}, B = {:.3e}    M* predicted = {}, measured best = {}",
            t.t_x,
            t.t_y,
            t.a,
            t.b,
            t.predicted_optimal_m.map(|m| format!("{m:.1}")).unwrap_or_else(|| "∞".into()),
            t.measured_optimal_m
        ))
        .monospace(),
    );
    for a in &t.answers {
        let mut line = format!("{:<14} M = {:<5}", a.estimator.name(), a.m);
        if let Some(se) = a.std_error_at_budget {
            line += &format!("  se in {} s ≈ {:.3e}", s.tradeoff.budget, se);
        }
        if let Some(sec) = a.seconds_for_target {
            line += &format!(
                "  time to se {:.1e} ≈ {:.3} s",
                s.tradeoff.target_error, sec
            );
        }
        ui.label(RichText::new(line).monospace().small());
    }
    let lm: Vec<f64> = t.sweep.iter().map(|p| (p.m as f64).log10()).collect();
    let h = ((ui.available_height() - 20.0) / 2.0).max(120.0);
    let mut rect = None;
    let marks = |plot: &mut egui_plot::PlotUi| {
        if let Some(m) = t.predicted_optimal_m {
            plot.vline(VLine::new("predicted M*", m.log10()).style(LineStyle::dashed_loose()));
        }
        plot.vline(VLine::new(
            "measured best M",
            (t.measured_optimal_m as f64).log10(),
        ));
    };
    ui.columns(2, |cols| {
        let r = log_plot("variance", "log10 variance per sample", h).show(&mut cols[0], |plot| {
            let pts: Vec<[f64; 2]> = lm
                .iter()
                .zip(&t.sweep)
                .map(|(x, p)| [*x, p.variance_per_sample.log10()])
                .collect();
            plot.points(Points::new("measured", pts).radius(3.0).color(color_for(1)));
            let model: Vec<[f64; 2]> = lm
                .iter()
                .map(|x| [*x, t.model_variance(10f64.powf(*x)).log10()])
                .collect();
            plot.line(Line::new("A + B/M", model).color(color_for(1)));
            for b in &t.baselines {
                plot.hline(
                    egui_plot::HLine::new(b.estimator.name(), b.variance_per_sample.log10())
                        .style(LineStyle::dotted_dense()),
                );
            }
            marks(plot);
        });
        rect = Some(r.response.rect);
        log_plot("cost", "log10 seconds per sample", h).show(&mut cols[1], |plot| {
            let pts: Vec<[f64; 2]> = lm
                .iter()
                .zip(&t.sweep)
                .map(|(x, p)| [*x, p.seconds_per_sample.log10()])
                .collect();
            plot.points(Points::new("measured", pts).radius(3.0).color(color_for(0)));
            let model: Vec<[f64; 2]> = lm
                .iter()
                .map(|x| [*x, t.model_seconds(10f64.powf(*x)).log10()])
                .collect();
            plot.line(Line::new("M·T_x + T_y", model).color(color_for(0)));
            marks(plot);
        });
    });
    ui.columns(2, |cols| {
        log_plot("efficiency", "log10 efficiency 1/(V·T)", h).show(&mut cols[0], |plot| {
            let pts: Vec<[f64; 2]> = lm
                .iter()
                .zip(&t.sweep)
                .filter_map(|(x, p)| p.efficiency.map(|e| [*x, e.log10()]))
                .collect();
            plot.points(Points::new("measured", pts).radius(3.0).color(color_for(2)));
            let model: Vec<[f64; 2]> = lm
                .iter()
                .map(|x| [*x, t.model_efficiency(10f64.powf(*x)).log10()])
                .collect();
            plot.line(Line::new("model", model).color(color_for(2)));
            for b in &t.baselines {
                if let Some(e) = b.efficiency {
                    plot.hline(
                        egui_plot::HLine::new(b.estimator.name(), e.log10())
                            .style(LineStyle::dotted_dense()),
                    );
                }
            }
            marks(plot);
        });
        Plot::new("error vs time")
            .height(h)
            .legend(Legend::default())
            .x_axis_label("log10 seconds")
            .y_axis_label("log10 standard error")
            .x_axis_formatter(log_label)
            .y_axis_formatter(log_label)
            .show(&mut cols[1], |plot| {
                let ts: Vec<f64> = (0..=50).map(|i| -3.0 + 5.0 * i as f64 / 50.0).collect();
                let mut rows: Vec<(String, f64, f64)> = t
                    .baselines
                    .iter()
                    .map(|b| {
                        (
                            b.estimator.name().to_string(),
                            b.variance_per_sample,
                            b.seconds_per_sample,
                        )
                    })
                    .collect();
                let best = t.sweep.iter().find(|p| p.m == t.measured_optimal_m);
                if let Some(p) = best {
                    rows.push((
                        format!("RIS, M = {}", p.m),
                        p.variance_per_sample,
                        p.seconds_per_sample,
                    ));
                }
                for (i, (name, v, sps)) in rows.into_iter().enumerate() {
                    // se(T) = √(v · s_per_sample / T)
                    let pts: Vec<[f64; 2]> = ts
                        .iter()
                        .map(|lt| [*lt, 0.5 * (v * sps / 10f64.powf(*lt)).log10()])
                        .collect();
                    plot.line(Line::new(name, pts).color(color_for(i)).width(2.0));
                }
            });
    });
    rect
}
