//! The distribution view: target, proposal, histogram, exact finite-M density and KDE.

use super::style::{
    EXACT, HISTOGRAM, INTEGRAND, KDE, LegendEntry, PROPOSAL, Swatch, TARGET, plot_with_y_label,
};
use super::widgets::log_label;
use egui::{Color32, RichText, Ui};
use egui_plot::{Bar, BarChart, Line, LineStyle, MarkerShape, Plot, Points};
use serde::{Deserialize, Serialize};

use super::animation::Animation;
use super::export_flags::{ExportFlags, check_sampling, m_animation};
use super::settings::Settings;
use super::view::{View, ViewCtx, ViewResponse};
use crate::core::CoreError;
use crate::core::density::kde::KdeOptions;
use crate::worker::{DistributionJob, DistributionOutput, Job, Output};

/// What the distribution view draws besides the histogram, target and exact density.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DistributionSettings {
    pub show_proposal: bool,
    pub show_kde: bool,
    /// Reflect the samples at the domain ends in the KDE.
    pub kde_reflect: bool,
    /// A logarithmic density axis.
    pub log_y: bool,
}

impl Default for DistributionSettings {
    fn default() -> Self {
        DistributionSettings {
            show_proposal: true,
            show_kde: false,
            kde_reflect: false,
            log_y: false,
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
        Ok(Some(Job::new(DistributionJob {
            problem: ctx.problem.clone()?,
            config,
            kde: own.show_kde.then_some(KdeOptions {
                bandwidth: None,
                reflect: own.kde_reflect,
                points: 512,
            }),
        })))
    }

    fn receive(&mut self, output: Output) {
        if let Ok(d) = output.take::<DistributionOutput>() {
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

    const GIF: Option<&'static str> = Some("M = 1, 2, 4 … 256");

    fn gif(_own: &DistributionSettings) -> Option<Animation> {
        Some(Animation::doubling_m())
    }

    const EXPORT_FLAGS: &'static [&'static str] = &["--animate-m"];

    fn export(
        own: &mut DistributionSettings,
        s: &mut Settings,
        flags: &ExportFlags,
    ) -> Result<Option<Animation>, CoreError> {
        own.show_kde = flags.kde;
        let animation = m_animation(flags)?;
        check_sampling(s, flags.animate_m.as_deref().unwrap_or(&[]))?;
        Ok(animation)
    }
}

/// Above this many bins the histogram is drawn as a step line instead of bars.
pub const STEP_LINE_BINS: usize = 2000;

/// Options above the plot.
pub fn options_ui(ui: &mut Ui, s: &mut DistributionSettings) {
    ui.horizontal_wrapped(|ui| {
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
        ui.checkbox(&mut s.log_y, "log y").on_hover_text(format!(
            "A logarithmic density axis: every curve whole, down to 10^-{LOG_DECADES} of the \
             highest (on the linear axis the target sets the range, and what rises above it \
             is clipped and marked)."
        ));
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
    stats_line(ui, d);
    Some(density_plot(ui, s, d))
}

/// M, N, the total-variation distances and the share of null samples.
fn stats_line(ui: &mut Ui, d: &DistributionOutput) {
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
}

/// Decades below the highest curve the log axis shows.
pub const LOG_DECADES: i32 = 4;

/// How densities map to the plot's y.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum YScale {
    /// Linear up to a ceiling set by the target's peak (the exact density's, the
    /// histogram's when there is no target): a narrow proposal's spike or a tall bin does
    /// not flatten the target; what rises above the ceiling is clipped there and marked.
    Linear { ceiling: f64 },
    /// log10 of the density, from `floor` up (every curve whole).
    Log { floor: f64 },
}

impl YScale {
    /// The scale of the view's curves.
    pub fn new(d: &DistributionOutput, log: bool) -> YScale {
        let peak = |ys: &[f64]| {
            ys.iter()
                .copied()
                .filter(|v| v.is_finite())
                .fold(0.0, f64::max)
        };
        let density = d.sample.density();
        let basis = [d.target.as_ref(), d.exact.as_ref()]
            .into_iter()
            .flatten()
            .map(|c| peak(&c.ys))
            .find(|p| *p > 0.0)
            .unwrap_or_else(|| peak(&density));
        if log {
            let all = [Some(&d.proposal), d.target.as_ref(), d.exact.as_ref()]
                .into_iter()
                .flatten()
                .map(|c| peak(&c.ys))
                .fold(peak(&density), f64::max);
            let top = if all > 0.0 { all } else { 1.0 };
            YScale::Log {
                floor: top * 10f64.powi(-LOG_DECADES),
            }
        } else {
            YScale::Linear {
                ceiling: if basis > 0.0 { 1.25 * basis } else { 1.0 },
            }
        }
    }

    /// Where density `v` is drawn.
    pub fn y(self, v: f64) -> f64 {
        match self {
            YScale::Linear { ceiling } => v.min(ceiling),
            YScale::Log { floor } => v.max(floor).log10(),
        }
    }

    /// Whether a curve peaking at `peak` is clipped.
    pub fn clips(self, peak: f64) -> bool {
        matches!(self, YScale::Linear { ceiling } if peak > ceiling)
    }
}

/// A curve of the plot as drawn: its points on the scale, and its peak when it is clipped.
struct Drawn {
    name: String,
    pts: Vec<[f64; 2]>,
    /// (x, y) of the clipped peak, marked at the ceiling.
    clipped: Option<[f64; 2]>,
}

impl Drawn {
    fn new(name: String, xs: &[f64], ys: &[f64], scale: YScale) -> Drawn {
        let top = xs
            .iter()
            .zip(ys)
            .filter(|(_, y)| y.is_finite())
            .max_by(|a, b| a.1.total_cmp(b.1));
        let clipped = top
            .filter(|(_, y)| scale.clips(**y))
            .map(|(x, _)| [*x, scale.y(f64::INFINITY)]);
        let name = match (clipped, top) {
            (Some(_), Some((_, peak))) => format!("{name} (clipped: peak {peak:.3})"),
            _ => name,
        };
        Drawn {
            name,
            pts: xs.iter().zip(ys).map(|(&x, &y)| [x, scale.y(y)]).collect(),
            clipped,
        }
    }

    /// Draws it as a line, and a triangle at the ceiling where its peak is clipped.
    fn line(self, plot: &mut egui_plot::PlotUi, style: (Color32, LineStyle, f32)) {
        let (colour, line_style, width) = style;
        if let Some(p) = self.clipped {
            plot.points(
                Points::new(self.name.clone(), vec![p])
                    .shape(MarkerShape::Up)
                    .filled(true)
                    .radius(6.0)
                    .color(colour),
            );
        }
        plot.line(
            Line::new(self.name, self.pts)
                .color(colour)
                .style(line_style)
                .width(width),
        );
    }
}

/// The histogram and the view's curves on the linear or the log axis, with their legend;
/// returns the plot's rectangle.
fn density_plot(ui: &mut Ui, s: &DistributionSettings, d: &DistributionOutput) -> egui::Rect {
    let r = &d.sample;
    let scale = YScale::new(d, s.log_y);
    let density = r.density();
    let centres: Vec<f64> = (0..density.len()).map(|k| r.hist.center(k)).collect();
    let hist = Drawn::new("histogram".into(), &centres, &density, scale);
    let solid = LineStyle::Solid;
    // (curve, colour, line style, width, legend swatch)
    let mut curves: Vec<(Drawn, Color32, LineStyle, f32, Swatch)> = Vec::new();
    if s.show_proposal {
        let c = &d.proposal;
        let p = Drawn::new("proposal p".into(), &c.xs, &c.ys, scale);
        curves.push((p, PROPOSAL, LineStyle::dashed_loose(), 1.5, Swatch::Dashed));
    }
    if let Some(c) = &d.integrand {
        let f = Drawn::new("integrand f/∫g".into(), &c.xs, &c.ys, scale);
        curves.push((f, INTEGRAND, LineStyle::dotted_dense(), 1.5, Swatch::Dotted));
    }
    if let Some(c) = &d.target {
        let t = Drawn::new("target g/∫g (M = ∞)".into(), &c.xs, &c.ys, scale);
        curves.push((t, TARGET, solid, 2.0, Swatch::Solid));
    }
    if let Some(c) = &d.exact {
        let name = format!("exact p_M, M = {}", r.config.m);
        curves.push((
            Drawn::new(name, &c.xs, &c.ys, scale),
            EXACT,
            solid,
            2.0,
            Swatch::Solid,
        ));
    }
    if let Some(k) = d.kde.as_ref().filter(|_| s.show_kde) {
        let name = format!("KDE (h = {:.3})", k.bandwidth);
        curves.push((
            Drawn::new(name, &k.xs, &k.ys, scale),
            KDE,
            solid,
            1.5,
            Swatch::Solid,
        ));
    }
    let mut legend = vec![LegendEntry::new(
        hist.name.clone(),
        HISTOGRAM,
        Swatch::Block,
    )];
    for (c, colour, _, _, swatch) in &curves {
        legend.push(LegendEntry::new(c.name.clone(), *colour, *swatch));
    }
    let mut plot = Plot::new("distribution").x_axis_label("x");
    plot = match scale {
        YScale::Linear { .. } => plot.include_y(0.0),
        YScale::Log { floor } => plot.include_y(floor.log10()).y_axis_formatter(log_label),
    };
    let y = match scale {
        YScale::Linear { .. } => ("density", "density"),
        YScale::Log { .. } => ("density (log)", "log"),
    };
    let bars = !s.log_y && r.hist.bins() <= STEP_LINE_BINS;
    let resp = plot_with_y_label(ui, "distribution", plot, y, None, &legend, move |plot| {
        if bars {
            let width = r.hist.width();
            let bars: Vec<Bar> = hist
                .pts
                .iter()
                .map(|p| Bar::new(p[0], p[1]).width(width))
                .collect();
            plot.bar_chart(
                BarChart::new(hist.name.clone(), bars).color(HISTOGRAM.gamma_multiply(0.6)),
            );
            if let Some(p) = hist.clipped {
                plot.points(
                    Points::new(hist.name, vec![p])
                        .shape(MarkerShape::Up)
                        .filled(true)
                        .radius(6.0)
                        .color(HISTOGRAM),
                );
            }
        } else {
            // A step line; on the log axis, bars would stand on the floor.
            let mut pts = Vec::with_capacity(2 * hist.pts.len());
            for (k, p) in hist.pts.iter().enumerate() {
                pts.push([r.hist.edge(k), p[1]]);
                pts.push([r.hist.edge(k + 1), p[1]]);
            }
            let step = Drawn { pts, ..hist };
            step.line(plot, (HISTOGRAM, solid, 1.0));
        }
        for (c, colour, style, width, _) in curves {
            c.line(plot, (colour, style, width));
        }
    });
    resp.response.rect
}
