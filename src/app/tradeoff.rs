//! The trade-off view: variance, cost and efficiency against M with the fitted models, the
//! predicted and measured best M, and the standard error each method reaches in time.

use egui::{RichText, Ui};
use egui_plot::{Legend, Line, LineStyle, Plot, Points, VLine};
use serde::{Deserialize, Serialize};

use super::figure1::color_for;
use super::integrate::log_label;
use super::settings::{Settings, parse_m_list};
use super::view::{View, ViewCtx, ViewResponse};
use crate::core::limits;
use crate::core::tradeoff::{Tradeoff, TradeoffConfig};
use crate::report::or_dash;
use crate::worker::{Job, Output};

/// Settings of the trade-off view.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct TradeoffSettings {
    pub m_values: String,
    pub seconds_per_point: f64,
    pub budget: f64,
    pub target_error: f64,
}

impl Default for TradeoffSettings {
    fn default() -> Self {
        TradeoffSettings {
            m_values: "1, 2, 4, 8, 16, 32, 64, 128".into(),
            seconds_per_point: 0.1,
            budget: 1.0,
            target_error: 1e-3,
        }
    }
}

/// The trade-off view and its latest result.
#[derive(Default)]
pub struct TradeoffView {
    pub result: Option<Box<Tradeoff>>,
}

impl View for TradeoffView {
    type Settings = TradeoffSettings;
    const TITLE: &'static str = "Trade-off";
    const CLI_NAME: &'static str = "tradeoff";

    fn job(
        &self,
        own: &TradeoffSettings,
        s: &Settings,
        ctx: &ViewCtx,
    ) -> Result<Option<Job>, String> {
        let config = TradeoffConfig {
            m_values: parse_m_list(&own.m_values)?,
            seed: s.seed,
            seconds_per_point: limits::SECONDS.clamp(own.seconds_per_point),
            budget: Some(own.budget).filter(|b| *b > 0.0),
            target_error: Some(own.target_error).filter(|e| *e > 0.0),
            ..TradeoffConfig::default()
        };
        Ok(Some(Job::Tradeoff {
            problem: ctx.problem.clone()?,
            config,
        }))
    }

    fn receive(&mut self, output: Output) {
        if let Output::Tradeoff(t) = output {
            self.result = Some(t);
        }
    }

    fn show(
        &mut self,
        ui: &mut Ui,
        own: &mut TradeoffSettings,
        _s: &Settings,
        _ctx: &ViewCtx,
    ) -> ViewResponse {
        ViewResponse {
            plot_rect: show(ui, own, self.result.as_deref()),
            ..ViewResponse::default()
        }
    }

    fn csv(&self, _own: &TradeoffSettings, _s: &Settings) -> Option<String> {
        self.result.as_deref().map(crate::report::tradeoff_csv)
    }
}

fn options_ui(ui: &mut Ui, s: &mut TradeoffSettings) {
    ui.horizontal_wrapped(|ui| {
        ui.label("M values");
        ui.add(egui::TextEdit::singleline(&mut s.m_values).desired_width(180.0))
            .on_hover_text("The M of the sweep, comma separated.");
        if let Err(e) = parse_m_list(&s.m_values) {
            ui.label(RichText::new(e).color(ui.visuals().error_fg_color));
        }
        ui.add(
            egui::DragValue::new(&mut s.seconds_per_point)
                .range(0.01..=10.0)
                .speed(0.01)
                .prefix("s/point "),
        )
        .on_hover_text("Sampling time per measured point: longer is more precise.");
        ui.add(
            egui::DragValue::new(&mut s.budget)
                .range(0.0..=1e6)
                .speed(0.1)
                .prefix("budget s "),
        )
        .on_hover_text("A time budget: the standard error each method reaches in it.");
        ui.add(
            egui::DragValue::new(&mut s.target_error)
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

/// Draws `out` with the view's options (also for pictures of a fixed result); returns the
/// plots' screen rectangle.
pub fn show(ui: &mut Ui, s: &mut TradeoffSettings, out: Option<&Tradeoff>) -> Option<egui::Rect> {
    options_ui(ui, s);
    let Some(t) = out else {
        ui.label("Measuring (the sweep takes a few seconds)…");
        return None;
    };
    let e = |v: Option<f64>| or_dash(v, |v| format!("{v:.3e}"));
    let predicted = match (t.predicted_optimal_m, t.a) {
        (Some(m), _) => format!("{m:.1}"),
        (None, Some(0.0)) => "∞".into(),
        _ => "-".into(),
    };
    ui.label(
        RichText::new(format!(
            "T = N·(M·T_x + T_y): T_x = {} s, T_y = {} s    V = (A + B/M)/N: A = {}, B = {}    M* predicted = {predicted}, measured best = {}",
            e(t.t_x),
            e(t.t_y),
            e(t.a),
            e(t.b),
            t.measured_optimal_m.map_or("-".into(), |m| m.to_string())
        ))
        .monospace(),
    );
    for a in &t.answers {
        let mut line = format!("{:<14} M = {:<5}", a.estimator.name(), a.m);
        if let Some(se) = a.std_error_at_budget {
            line += &format!("  se in {} s ≈ {:.3e}", s.budget, se);
        }
        if let Some(sec) = a.seconds_for_target {
            line += &format!("  time to se {:.1e} ≈ {:.3} s", s.target_error, sec);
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
        if let Some(m) = t.measured_optimal_m {
            plot.vline(VLine::new("measured best M", (m as f64).log10()));
        }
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
                .filter_map(|x| t.model_variance(10f64.powf(*x)).map(|y| [*x, y.log10()]))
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
                .filter_map(|x| t.model_seconds(10f64.powf(*x)).map(|y| [*x, y.log10()]))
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
                .filter_map(|x| t.model_efficiency(10f64.powf(*x)).map(|y| [*x, y.log10()]))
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
                let best = t.sweep.iter().find(|p| Some(p.m) == t.measured_optimal_m);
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
