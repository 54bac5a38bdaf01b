//! The distribution view: target, proposal, histogram, exact finite-M density and KDE.

use super::style::{
    EXACT, HISTOGRAM, INTEGRAND, KDE, LegendEntry, PROPOSAL, Swatch, TARGET, plot_with_legend,
};
use egui::{RichText, Ui};
use egui_plot::{Bar, BarChart, Line, LineStyle, Plot, PlotPoints};
use serde::{Deserialize, Serialize};

use super::settings::Settings;
use super::view::{View, ViewCtx, ViewResponse};
use crate::core::density::kde::KdeOptions;
use crate::worker::{DistributionOutput, Job, Output};

/// What the distribution view draws besides the histogram, target and exact density.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DistributionSettings {
    pub show_proposal: bool,
    pub show_kde: bool,
    /// Reflect the samples at the domain ends in the KDE.
    pub kde_reflect: bool,
}

impl Default for DistributionSettings {
    fn default() -> Self {
        DistributionSettings {
            show_proposal: true,
            show_kde: false,
            kde_reflect: false,
        }
    }
}

/// The distribution view and its latest result.
#[derive(Default)]
pub struct DistributionView {
    pub result: Option<Box<DistributionOutput>>,
}

impl View for DistributionView {
    type Settings = DistributionSettings;
    const TITLE: &'static str = "Distribution";
    const CLI_NAME: &'static str = "distribution";

    fn job(
        &self,
        own: &Self::Settings,
        s: &Settings,
        ctx: &ViewCtx,
    ) -> Result<Option<Job>, String> {
        let config = s.sample_config();
        // Refused as `ris-lab sample` refuses it (M·N above all; shown next to M and N).
        config.validate().map_err(|e| e.to_string())?;
        Ok(Some(Job::Distribution {
            problem: ctx.problem.clone()?,
            config,
            kde: own.show_kde.then_some(KdeOptions {
                bandwidth: None,
                reflect: own.kde_reflect,
                points: 512,
            }),
        }))
    }

    fn receive(&mut self, output: Output) {
        if let Output::Distribution(d) = output {
            self.result = Some(d);
        }
    }

    fn show(
        &mut self,
        ui: &mut Ui,
        own: &mut Self::Settings,
        _s: &Settings,
        _ctx: &ViewCtx,
    ) -> ViewResponse {
        ViewResponse {
            plot_rect: show(ui, own, self.result.as_deref()),
            ..ViewResponse::default()
        }
    }

    fn csv(&self, _own: &Self::Settings, _s: &Settings) -> Option<String> {
        let d = self.result.as_ref()?;
        Some(
            crate::report::Distribution {
                result: &d.sample,
                exact: d.exact_bins.as_deref(),
                target: d.target_bins.as_deref(),
                warnings: &[],
            }
            .csv(),
        )
    }
}

/// Above this many bins the histogram is drawn as a step line instead of bars.
pub const STEP_LINE_BINS: usize = 2000;

fn points(xs: &[f64], ys: &[f64]) -> PlotPoints<'static> {
    xs.iter()
        .zip(ys)
        .map(|(&x, &y)| [x, y])
        .collect::<Vec<_>>()
        .into()
}

/// Options above the plot.
pub fn options_ui(ui: &mut Ui, s: &mut DistributionSettings) {
    ui.horizontal(|ui| {
        ui.checkbox(&mut s.show_proposal, "proposal p")
            .on_hover_text("Draw the proposal density p.");
        ui.checkbox(&mut s.show_kde, "kernel density estimate")
            .on_hover_text("Draw a Gaussian kernel density estimate of the samples.");
        ui.add_enabled(
            s.show_kde,
            egui::Checkbox::new(&mut s.kde_reflect, "reflect at ends"),
        )
        .on_hover_text(
            "Reflect the samples at the domain ends, removing the KDE's boundary roll-off.",
        );
    });
}

/// Draws the view; returns the plot's screen rectangle.
fn show(
    ui: &mut Ui,
    s: &mut DistributionSettings,
    out: Option<&DistributionOutput>,
) -> Option<egui::Rect> {
    options_ui(ui, s);
    let Some(d) = out else {
        ui.label("Sampling: the first picture comes within a second (change M, N or the problem in the side panel at any time).");
        return None;
    };
    let r = &d.sample;
    ui.horizontal_wrapped(|ui| {
        let tv = d
            .tv_histogram
            .map(|tv| format!("{tv:.4}"))
            // Undefined (every output a null sample, or ∫g unresolved): not a number.
            .unwrap_or_else(|| "—".into());
        ui.label(
            RichText::new(format!(
                "M = {}   N = {}   TV(histogram, g/∫g) = {tv}",
                r.config.m, r.n_done
            ))
            .monospace(),
        )
        .on_hover_text("Total-variation distance ½∫|h − g/∫g| of the histogram to the normalised target.");
        if let Some(tv) = d.tv_exact {
            ui.label(RichText::new(format!("   TV(exact p_M, g/∫g) = {tv:.4}")).monospace())
                .on_hover_text("Distance of the exact finite-M output density to the target: what M costs in accuracy.");
        }
        if r.null_samples > 0 {
            ui.label(format!("   null samples {:.2}%", 100.0 * r.null_samples as f64 / r.n_done.max(1) as f64));
        }
    });
    let density = r.density();
    let width = r.hist.width();
    let mut legend = vec![LegendEntry::new("histogram", HISTOGRAM, Swatch::Block)];
    if s.show_proposal {
        legend.push(LegendEntry::new("proposal p", PROPOSAL, Swatch::Dashed));
    }
    if d.integrand.is_some() {
        legend.push(LegendEntry::new(
            "integrand f/∫g",
            INTEGRAND,
            Swatch::Dotted,
        ));
    }
    if d.target.is_some() {
        legend.push(LegendEntry::new(
            "target g/∫g (M = ∞)",
            TARGET,
            Swatch::Solid,
        ));
    }
    if d.exact.is_some() {
        legend.push(LegendEntry::new(
            format!("exact p_M, M = {}", r.config.m),
            EXACT,
            Swatch::Solid,
        ));
    }
    if let Some(k) = d.kde.as_ref().filter(|_| s.show_kde) {
        legend.push(LegendEntry::new(
            format!("KDE (h = {:.3})", k.bandwidth),
            KDE,
            Swatch::Solid,
        ));
    }
    let plot = Plot::new("distribution")
        .x_axis_label("x")
        .y_axis_label("density")
        .include_y(0.0);
    let resp = plot_with_legend(ui, "distribution", plot, None, &legend, |plot| {
        if r.hist.bins() <= STEP_LINE_BINS {
            let bars: Vec<Bar> = density
                .iter()
                .enumerate()
                .map(|(k, &y)| Bar::new(r.hist.center(k), y).width(width))
                .collect();
            plot.bar_chart(BarChart::new("histogram", bars).color(HISTOGRAM.gamma_multiply(0.6)));
        } else {
            let mut pts = Vec::with_capacity(2 * density.len() + 2);
            for (k, &y) in density.iter().enumerate() {
                pts.push([r.hist.edge(k), y]);
                pts.push([r.hist.edge(k + 1), y]);
            }
            plot.line(Line::new("histogram", pts).color(HISTOGRAM).width(1.0));
        }
        if s.show_proposal {
            plot.line(
                Line::new("proposal p", points(&d.proposal.xs, &d.proposal.ys))
                    .color(PROPOSAL)
                    .style(LineStyle::dashed_loose())
                    .width(1.5),
            );
        }
        if let Some(f) = &d.integrand {
            plot.line(
                Line::new("integrand f/∫g", points(&f.xs, &f.ys))
                    .color(INTEGRAND)
                    .style(LineStyle::dotted_dense())
                    .width(1.5),
            );
        }
        if let Some(t) = &d.target {
            plot.line(
                Line::new("target g/∫g (M = ∞)", points(&t.xs, &t.ys))
                    .color(TARGET)
                    .width(2.0),
            );
        }
        if let Some(e) = &d.exact {
            plot.line(
                Line::new(
                    format!("exact p_M, M = {}", r.config.m),
                    points(&e.xs, &e.ys),
                )
                .color(EXACT)
                .width(2.0),
            );
        }
        if let Some(k) = d.kde.as_ref().filter(|_| s.show_kde) {
            plot.line(
                Line::new(
                    format!("KDE (h = {:.3})", k.bandwidth),
                    points(&k.xs, &k.ys),
                )
                .color(KDE)
                .width(1.5),
            );
        }
    });
    Some(resp.response.rect)
}
