//! EGSR 2005 Figure 1: the SIR output density for M = 1, 2, 8 and ∞, overlaid and named in a
//! legend above the plot (a label on the plot would be crossed by the other curves),
//! estimated exactly, by histogram, or by a fixed-bandwidth KDE as the paper's plot was.

use egui::{RichText, Ui};
use egui_plot::{Line, Plot, PlotPoints};
use serde::{Deserialize, Serialize};

use super::animation::Animation;
pub use super::export_flags::FigureEstimate;
use super::export_flags::{ExportFlags, m_animation};
use super::settings::{Settings, parse_m_list};
use super::shortcuts::Command;
use super::style::{LegendEntry, Swatch, figure1_m_colour, foreground, plot_with_y_label};
use super::view::{View, ViewCtx, ViewResponse};
use super::widgets::{real_box, refusal};
use crate::core::density::kde::KdeOptions;
use crate::core::limits::RealLimit;
use crate::core::num::Count;
use crate::core::sample::FINE_BINS;
use crate::core::{CoreError, Preset, limits};
use crate::worker::{Curve, FigureJob, FigureOutput, Job, Output};

/// Settings of the figure view.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct FigureSettings {
    pub estimate: FigureEstimate,
    /// Reflect samples at the domain ends in the KDE (removes the boundary artifact).
    pub reflect: bool,
    /// The finite M values, as typed ("1, 2, 8").
    pub m_values: String,
    /// Samples per M for histogram and KDE.
    pub n: u64,
    /// Kernel bandwidth for the KDE mode (0.045 reproduces the paper's curves).
    pub bandwidth: f64,
}

impl Default for FigureSettings {
    fn default() -> Self {
        FigureSettings {
            estimate: FigureEstimate::Exact,
            reflect: false,
            m_values: "1, 2, 8".into(),
            n: 1_000_000,
            bandwidth: PAPER_BANDWIDTH,
        }
    }
}

/// The Gaussian kernel bandwidth whose estimates reproduce the paper's M = 2 and M = 8
/// peak heights (≈ 0.85 and ≈ 1.07 at θ ≈ π/12).
pub const PAPER_BANDWIDTH: f64 = 0.045;

/// The Figure 1 view and its latest result.
#[derive(Default)]
pub struct Figure1View {
    pub result: Option<Box<FigureOutput>>,
}

impl View for Figure1View {
    type Settings = FigureSettings;
    const TITLE: &'static str = "Figure 1 (EGSR 2005)";
    const CLI_NAME: &'static str = "figure1";

    fn apply_preset(own: &mut FigureSettings, p: &Preset) {
        own.m_values = p
            .figure_m
            .iter()
            .map(|m| m.to_string())
            .collect::<Vec<_>>()
            .join(", ");
    }

    fn job(
        &self,
        own: &FigureSettings,
        s: &Settings,
        ctx: &ViewCtx,
    ) -> Result<Option<Job>, String> {
        let m_values = m_values(own)?;
        let sampled = own.estimate != FigureEstimate::Exact;
        if own.estimate == FigureEstimate::Kde {
            bandwidth_limit(ctx)
                .check(own.bandwidth)
                .map_err(|e| e.to_string())?;
        }
        Ok(Some(Job::new(FigureJob {
            problem: ctx.problem.clone()?,
            m_values,
            n: if sampled { own.n.max(1) } else { 0 },
            seed: s.seed,
            bins: s.bins.max(1),
            kde: KdeOptions {
                bandwidth: Some(own.bandwidth),
                reflect: own.reflect,
                points: 512,
            },
        })))
    }

    fn receive(&mut self, output: Output) {
        if let Ok(f) = output.take::<FigureOutput>() {
            self.result = Some(f);
        }
    }

    fn show(
        &mut self,
        ui: &mut Ui,
        own: &mut FigureSettings,
        _s: &Settings,
        ctx: &ViewCtx,
    ) -> ViewResponse {
        ViewResponse {
            plot_rect: show(ui, own, self.result.as_deref(), bandwidth_limit(ctx)),
            ..ViewResponse::default()
        }
    }

    fn csv(&self, _own: &FigureSettings, _s: &Settings) -> Option<String> {
        self.result.as_deref().and_then(crate::report::figure_csv)
    }

    fn command(&mut self, cmd: Command, own: &mut FigureSettings, _s: &mut Settings) -> bool {
        match cmd {
            Command::MoreN => own.n = limits::N.clamp(own.n.saturating_mul(10)),
            Command::FewerN => own.n = (own.n / 10).max(1_000),
            _ => return false,
        }
        true
    }

    const GIF: Option<&'static str> = Some("M = 1, 2, 4 … 256");

    fn gif(_own: &FigureSettings) -> Option<Animation> {
        Some(Animation::doubling_m())
    }

    const EXPORT_FLAGS: &'static [&'static str] = &["--animate-m"];

    /// Its own M values, not the side panel's M: the sampled curves draw N outputs at each
    /// (the preset's and the animation's), refused here rather than by the job.
    fn export(
        own: &mut FigureSettings,
        _s: &mut Settings,
        flags: &ExportFlags,
    ) -> Result<Option<Animation>, CoreError> {
        if let Some(n) = flags.n {
            own.n = n;
        }
        own.estimate = flags.estimate;
        own.reflect = flags.reflect;
        let animation = m_animation(flags)?;
        if own.estimate != FigureEstimate::Exact {
            let mut ms = parse_m_list(&own.m_values).map_err(CoreError::Preset)?;
            ms.extend(flags.animate_m.iter().flatten());
            for m in ms {
                limits::candidates(m, own.n).map_err(|e| match e {
                    CoreError::OutOfRange {
                        name,
                        value,
                        range,
                        why,
                    } => CoreError::OutOfRange {
                        name: format!("{name} of the figure's curve at M = {}", Count(m)),
                        value,
                        range,
                        why,
                    },
                    other => other,
                })?;
            }
        }
        Ok(animation)
    }

    /// One finite M at a time, drawn against M = ∞.
    fn animate(own: &mut FigureSettings, _s: &mut Settings, animation: &Animation, k: usize) {
        if let Animation::M(ms) = animation {
            own.m_values = ms.get(k).copied().unwrap_or(1).to_string();
        }
    }
}

/// Below this plot height the caption gives way to a hover text.
const CAPTION_MIN_PLOT_HEIGHT: f32 = 220.0;

/// Two sentences on where the paper's M = 2 and M = 8 artifacts come from.
pub const CAPTION: &str = "The paper's finite-M curves are kernel density estimates of samples: \
a Gaussian kernel of fixed width (h ≈ 0.045 reproduces them) spills mass past θ = 0 and π/2, \
where the true density stops abruptly, so the curves roll off to zero outside [0, π/2] instead \
of ending at ≈ 0.68 and ≈ 0.65. The same kernel averages each peak with its valleys, lowering \
the M = 2 and M = 8 peaks to ≈ 0.85 and ≈ 1.07 from the exact 0.864 and 1.130; reflecting the \
samples at the ends removes the roll-off, a narrower kernel (more samples) the flattening.";

fn points(c: &Curve) -> PlotPoints<'static> {
    c.xs.iter()
        .zip(&c.ys)
        .map(|(&x, &y)| [x, y])
        .collect::<Vec<_>>()
        .into()
}

/// The figure's M values, each with N outputs within [`limits::CANDIDATES`] when sampled
/// (refused as `ris-lab sample -m M -n N` refuses it).
fn m_values(s: &FigureSettings) -> Result<Vec<u64>, String> {
    let m_values = parse_m_list(&s.m_values)?;
    if s.estimate != FigureEstimate::Exact {
        for &m in &m_values {
            limits::candidates(m, s.n.max(1)).map_err(|e| e.to_string())?;
        }
    }
    Ok(m_values)
}

/// Options above the plot.
fn options_ui(ui: &mut Ui, s: &mut FigureSettings, bandwidth: RealLimit) {
    // The KDE's own controls come last in the row: choosing the estimate moves nothing.
    let refused = ui.horizontal_wrapped(|ui| {
        ui.label("M values");
        ui.add(crate::app::widgets::line_edit(&mut s.m_values).desired_width(90.0))
            .on_hover_text("The finite M to overlay, comma separated (∞ is always drawn).");
        if let Err(e) = m_values(s) {
            ui.label(RichText::new(e).color(ui.visuals().error_fg_color));
        }
        ui.label("finite-M curves:");
        ui.selectable_value(&mut s.estimate, FigureEstimate::Exact, "exact")
            .on_hover_text("The exact finite-M density, by quadrature (the truth).");
        ui.selectable_value(&mut s.estimate, FigureEstimate::Histogram, "histogram")
            .on_hover_text("A histogram of N samples at each M.");
        ui.selectable_value(&mut s.estimate, FigureEstimate::Kde, "KDE as the paper")
            .on_hover_text("A Gaussian kernel density estimate with a fixed bandwidth, as the paper's plot: shows its artifacts.");
        ui.add_enabled(
            s.estimate == FigureEstimate::Kde,
            egui::Checkbox::new(&mut s.reflect, "boundary reflection"),
        )
        .on_hover_text("Reflect samples at θ = 0 and π/2: removes the roll-off artifact.");
        // Read as `ris-lab sample --kde --bandwidth` reads it, on this problem's domain.
        let refused = (s.estimate == FigureEstimate::Kde).then(|| {
            real_box(
                ui,
                "h =",
                &mut s.bandwidth,
                &bandwidth,
                "Kernel bandwidth; 0.045 reproduces the paper's curves (--bandwidth).",
                60.0,
            )
        });
        if s.estimate == FigureEstimate::Kde
            && s.bandwidth != PAPER_BANDWIDTH
            && ui
                .small_button("paper's h")
                .on_hover_text("Reset the bandwidth to 0.045.")
                .clicked()
        {
            s.bandwidth = PAPER_BANDWIDTH;
        }
        refused
    });
    refusal(ui, refused.inner.flatten());
}

/// The kernel bandwidths allowed on the problem's domain (Figure 1's [0, π/2] while the
/// problem is being built or is refused).
fn bandwidth_limit(ctx: &ViewCtx) -> RealLimit {
    let width = match ctx.built {
        Ok(p) => p.domain.width(),
        Err(_) => std::f64::consts::FRAC_PI_2,
    };
    limits::bandwidth(width, FINE_BINS)
}

/// Draws the view; returns the plot's screen rectangle.
fn show(
    ui: &mut Ui,
    s: &mut FigureSettings,
    out: Option<&FigureOutput>,
    bandwidth: RealLimit,
) -> Option<egui::Rect> {
    options_ui(ui, s, bandwidth);
    let Some(f) = out else {
        ui.label("Computing the exact densities (a second or two)…");
        return None;
    };
    let Some(grid) = f
        .target
        .as_ref()
        .or_else(|| f.curves.iter().find_map(|c| c.exact.as_ref()))
    else {
        ui.label("Neither g/∫g nor an exact density could be computed: see the warnings.");
        return None;
    };
    let (a, b) = match (grid.xs.first(), grid.xs.last()) {
        (Some(a), Some(b)) => (*a, *b),
        _ => return None,
    };
    let pad = if s.estimate == FigureEstimate::Kde && !s.reflect {
        3.0 * s.bandwidth
    } else {
        0.0
    };
    let ymax = f
        .target
        .iter()
        .chain(f.curves.iter().filter_map(|c| c.exact.as_ref()))
        .flat_map(|c| c.ys.iter())
        .cloned()
        .fold(0.0, f64::max);
    // Caption below the plot: its height is reserved first (laid out at this width, so
    // that it is never cut at a projector's zoom); short of room it becomes a hover text.
    let caption = RichText::new(CAPTION).small();
    let caption_h = egui::WidgetText::from(caption.clone())
        .into_galley(
            ui,
            Some(egui::TextWrapMode::Wrap),
            ui.available_width(),
            egui::TextStyle::Small,
        )
        .size()
        .y
        + 2.0 * ui.spacing().item_spacing.y;
    let full_caption = ui.available_height() - caption_h >= CAPTION_MIN_PLOT_HEIGHT;
    let caption_h = if full_caption {
        caption_h
    } else {
        ui.text_style_height(&egui::TextStyle::Body) + 2.0 * ui.spacing().item_spacing.y
    };
    let plot = Plot::new("figure1")
        .x_axis_label("θ")
        .default_x_bounds(a - pad, b + pad)
        .default_y_bounds(0.0, (ymax * 1.2).max(1e-12));
    let rect = curves_plot(ui, s.estimate, f, plot, ui.available_height() - caption_h);
    if full_caption {
        ui.label(caption);
    } else {
        ui.label(
            RichText::new("Why the paper's curves differ (hover)")
                .small()
                .underline(),
        )
        .on_hover_text(CAPTION);
    }
    Some(rect)
}

/// The finite-M curves as `estimate` says and the M = ∞ curve, `height` tall with their
/// legend above (the curves are named there, never on the data); returns the plot's
/// rectangle.
fn curves_plot(
    ui: &mut Ui,
    estimate: FigureEstimate,
    f: &FigureOutput,
    plot: Plot<'_>,
    height: f32,
) -> egui::Rect {
    let inf_color = foreground(ui);
    let mut legend: Vec<LegendEntry> = f
        .curves
        .iter()
        .enumerate()
        .map(|(i, c)| LegendEntry::new(format!("M = {}", c.m), figure1_m_colour(i), Swatch::Solid))
        .collect();
    if f.target.is_some() {
        legend.push(LegendEntry::new("M = ∞", inf_color, Swatch::Solid));
    }
    let y = ("density of Y", "density");
    let resp = plot_with_y_label(ui, "figure1", plot, y, Some(height), &legend, |plot| {
        for (i, c) in f.curves.iter().enumerate() {
            let curve = match estimate {
                FigureEstimate::Exact => c.exact.clone(),
                FigureEstimate::Histogram => c.histogram.clone(),
                FigureEstimate::Kde => c.kde.as_ref().map(|k| Curve {
                    xs: k.xs.clone(),
                    ys: k.ys.clone(),
                }),
            };
            let Some(curve) = curve else { continue };
            plot.line(
                Line::new(format!("M = {}", c.m), points(&curve))
                    .color(figure1_m_colour(i))
                    .width(2.0),
            );
        }
        if let Some(target) = &f.target {
            plot.line(
                Line::new("M = ∞", points(target))
                    .color(inf_color)
                    .width(2.0),
            );
        }
    });
    resp.response.rect
}
