//! The trade-off view's four plots against M and time: variance, cost and efficiency with
//! the fitted models, the predicted and measured best M, and the standard error each method
//! reaches in time.

use egui::Ui;
use egui_plot::{Line, LineStyle, Plot, Points, VLine};

use super::super::style::{LegendEntry, Swatch, estimator_colour, foreground, plot_with_y_label};
use super::log_label;
use crate::core::estimators::Estimator;
use crate::core::tradeoff::Tradeoff;

/// A plot against log10 M with log axes; its x range holds the predicted M*.
fn log_plot<'a>(id: &'a str, t: &Tradeoff) -> Plot<'a> {
    let plot = Plot::new(id);
    // The predicted M* is on the plot even when it lies beyond the swept M.
    let plot = match t.predicted_optimal_m.filter(|m| m.is_finite() && *m > 0.0) {
        Some(m) => plot.include_x(m.log10() + 0.1),
        None => plot,
    };
    plot.x_axis_label("log10 M")
        .x_axis_formatter(log_label)
        .y_axis_formatter(log_label)
}

/// The four plots, in the order of the grid.
pub(super) const PLOT_NAMES: [&str; 4] = ["variance", "cost", "efficiency", "error vs time"];

/// Draws plot `k` of [`PLOT_NAMES`] `h` tall (legend included); returns its rectangle.
pub(super) fn one_plot(ui: &mut Ui, k: usize, h: f32, t: &Tradeoff) -> egui::Rect {
    let c = PlotCtx {
        t,
        lm: t.sweep.iter().map(|p| (p.m as f64).log10()).collect(),
        fg: foreground(ui),
        ris: estimator_colour(Estimator::Ris),
    };
    match k {
        0 => variance_plot(ui, &c, h),
        1 => cost_plot(ui, &c, h),
        2 => efficiency_plot(ui, &c, h),
        _ => error_time_plot(ui, t, h),
    }
}

/// What the plots against M share: the result, its log M, and the colours of RIS and of
/// the M marks.
struct PlotCtx<'a> {
    t: &'a Tradeoff,
    lm: Vec<f64>,
    fg: egui::Color32,
    ris: egui::Color32,
}

impl PlotCtx<'_> {
    /// The predicted M* (dashed) and the measured best M.
    fn marks(&self, plot: &mut egui_plot::PlotUi) {
        if let Some(m) = self.t.predicted_optimal_m {
            plot.vline(
                VLine::new("predicted M*", m.log10())
                    .color(self.fg)
                    .style(LineStyle::dashed_loose()),
            );
        }
        if let Some(m) = self.t.measured_optimal_m {
            plot.vline(VLine::new("measured best M", (m as f64).log10()).color(self.fg));
        }
    }

    /// `v` and the marks' legend entries.
    fn mark_entries(&self, mut v: Vec<LegendEntry>) -> Vec<LegendEntry> {
        if self.t.predicted_optimal_m.is_some() {
            v.push(LegendEntry::new("predicted M*", self.fg, Swatch::Dashed));
        }
        if self.t.measured_optimal_m.is_some() {
            v.push(LegendEntry::new("best M", self.fg, Swatch::Solid));
        }
        v
    }

    /// `v` and the baselines' entries (those with an efficiency, for the efficiency plot).
    fn baseline_entries(&self, mut v: Vec<LegendEntry>, efficiency: bool) -> Vec<LegendEntry> {
        for b in self
            .t
            .baselines
            .iter()
            .filter(|b| !efficiency || b.efficiency.is_some())
        {
            v.push(LegendEntry::new(
                b.estimator.name(),
                estimator_colour(b.estimator),
                Swatch::Dotted,
            ));
        }
        v
    }

    /// (log10 M, log10 f) of every swept point with a value.
    fn measured(&self, f: &dyn Fn(&crate::core::tradeoff::Point) -> Option<f64>) -> Vec<[f64; 2]> {
        self.lm
            .iter()
            .zip(&self.t.sweep)
            .filter_map(|(x, p)| f(p).map(|y| [*x, y.log10()]))
            .collect()
    }

    /// (log10 M, log10 model(M)) at the swept M.
    fn model(&self, f: &dyn Fn(f64) -> Option<f64>) -> Vec<[f64; 2]> {
        self.lm
            .iter()
            .filter_map(|x| f(10f64.powf(*x)).map(|y| [*x, y.log10()]))
            .collect()
    }

    /// The measured points and the model line of RIS.
    fn ris_lines(
        &self,
        plot: &mut egui_plot::PlotUi,
        pts: Vec<[f64; 2]>,
        model: (&str, Vec<[f64; 2]>),
    ) {
        plot.points(Points::new("ris measured", pts).radius(3.0).color(self.ris));
        plot.line(Line::new(model.0, model.1).color(self.ris));
    }
}

/// The variance per sample against M, the model A + B/M and the baselines.
fn variance_plot(ui: &mut Ui, c: &PlotCtx, h: f32) -> egui::Rect {
    let legend = c.mark_entries(c.baseline_entries(
        vec![
            LegendEntry::new("ris measured", c.ris, Swatch::Block),
            LegendEntry::new("A + B/M", c.ris, Swatch::Solid),
        ],
        false,
    ));
    let pts = c.measured(&|p| Some(p.variance_per_sample));
    let line = c.model(&|m| c.t.model_variance(m));
    let y = ("log10 variance per sample", "log10 V");
    let plot = log_plot("variance", c.t);
    plot_with_y_label(ui, "variance", plot, y, Some(h), &legend, move |plot| {
        c.ris_lines(plot, pts, ("A + B/M", line));
        for b in &c.t.baselines {
            plot.hline(
                egui_plot::HLine::new(b.estimator.name(), b.variance_per_sample.log10())
                    .color(estimator_colour(b.estimator))
                    .style(LineStyle::dotted_dense()),
            );
        }
        c.marks(plot);
    })
    .response
    .rect
}

/// The seconds per sample against M and the model M·T_x + T_y.
fn cost_plot(ui: &mut Ui, c: &PlotCtx, h: f32) -> egui::Rect {
    let legend = c.mark_entries(vec![
        LegendEntry::new("ris measured", c.ris, Swatch::Block),
        LegendEntry::new("M·T_x + T_y", c.ris, Swatch::Solid),
    ]);
    let pts = c.measured(&|p| Some(p.seconds_per_sample));
    let line = c.model(&|m| c.t.model_seconds(m));
    let y = ("log10 seconds per sample", "log10 s/sample");
    let plot = log_plot("cost", c.t);
    plot_with_y_label(ui, "cost", plot, y, Some(h), &legend, move |plot| {
        c.ris_lines(plot, pts, ("M·T_x + T_y", line));
        c.marks(plot);
    })
    .response
    .rect
}

/// The efficiency 1/(V·T) against M, its model and the baselines'.
fn efficiency_plot(ui: &mut Ui, c: &PlotCtx, h: f32) -> egui::Rect {
    let legend = c.mark_entries(c.baseline_entries(
        vec![
            LegendEntry::new("ris measured", c.ris, Swatch::Block),
            LegendEntry::new("model", c.ris, Swatch::Solid),
        ],
        true,
    ));
    let pts = c.measured(&|p| p.efficiency);
    let line = c.model(&|m| c.t.model_efficiency(m));
    let y = ("log10 efficiency 1/(V·T)", "log10 1/(V·T)");
    let plot = log_plot("efficiency", c.t);
    plot_with_y_label(ui, "efficiency", plot, y, Some(h), &legend, move |plot| {
        c.ris_lines(plot, pts, ("model", line));
        for b in &c.t.baselines {
            if let Some(e) = b.efficiency {
                plot.hline(
                    egui_plot::HLine::new(b.estimator.name(), e.log10())
                        .color(estimator_colour(b.estimator))
                        .style(LineStyle::dotted_dense()),
                );
            }
        }
        c.marks(plot);
    })
    .response
    .rect
}

/// The standard error each method (and RIS at its best M) reaches against time.
fn error_time_plot(ui: &mut Ui, t: &Tradeoff, h: f32) -> egui::Rect {
    let mut rows: Vec<(String, Estimator, f64, f64)> = t
        .baselines
        .iter()
        .map(|b| {
            (
                b.estimator.name().to_string(),
                b.estimator,
                b.variance_per_sample,
                b.seconds_per_sample,
            )
        })
        .collect();
    if let Some(p) = t.sweep.iter().find(|p| Some(p.m) == t.measured_optimal_m) {
        rows.push((
            format!("ris, M = {}", p.m),
            Estimator::Ris,
            p.variance_per_sample,
            p.seconds_per_sample,
        ));
    }
    let legend: Vec<LegendEntry> = rows
        .iter()
        .map(|(name, e, _, _)| LegendEntry::new(name.clone(), estimator_colour(*e), Swatch::Solid))
        .collect();
    let y = ("log10 standard error", "log10 se");
    let plot = Plot::new("error vs time")
        .x_axis_label("log10 seconds")
        .x_axis_formatter(log_label)
        .y_axis_formatter(log_label);
    plot_with_y_label(
        ui,
        "error vs time",
        plot,
        y,
        Some(h),
        &legend,
        move |plot| {
            let ts: Vec<f64> = (0..=50).map(|i| -3.0 + 5.0 * i as f64 / 50.0).collect();
            for (name, e, v, sps) in rows {
                // se(T) = √(v · s_per_sample / T)
                let pts: Vec<[f64; 2]> = ts
                    .iter()
                    .map(|lt| [*lt, 0.5 * (v * sps / 10f64.powf(*lt)).log10()])
                    .collect();
                plot.line(Line::new(name, pts).color(estimator_colour(e)).width(2.0));
            }
        },
    )
    .response
    .rect
}
