//! The explainer's drawings: the draw's numbers written out, the stems of the candidates,
//! the running histogram the selected point falls into, and the running estimate.

use egui::{RichText, Ui};
use egui_plot::{Bar, BarChart, HLine, Line, LineStyle, Plot, PlotPoints, Points, VLine};

use super::super::style::{
    CANDIDATE, EXACT, HISTOGRAM, LegendEntry, NEWCOMER, PROPOSAL, SELECTED, Swatch, TARGET,
    estimator_colour, plot_with_legend, plot_with_y_label, unbroken,
};
use super::step_panel::f4;
use super::{ExplainerSettings, LEGEND_MIN_HEIGHT, LEGIBLE_M, StemHeights};
use crate::core::estimators::Estimator;
use crate::core::explainer::{ExplainedDraw, Explainer};
use crate::core::sir::Method;

fn points(xs: &[f64], ys: &[f64], scale: f64) -> PlotPoints<'static> {
    xs.iter()
        .zip(ys)
        .map(|(&x, &y)| [x, y * scale])
        .collect::<Vec<_>>()
        .into()
}

/// The draw's numbers written out.
pub(super) fn draw_text(ui: &mut Ui, ex: &Explainer) {
    let m = ex.m();
    let mono = |t: String| RichText::new(t).monospace();
    let Some(d) = ex.last() else {
        ui.label(format!(
            "No draw yet: press Next draw (or the . key) for the first, Play (Space) to keep \
             drawing. Each draw takes M = {m} candidates X_j from p, weighs them by \
             w_j = g(X_j)/p(X_j) and selects one with probability w_j/Σw."
        ));
        return;
    };
    let revealed = ex.revealed();
    if d.method == Method::Streaming && !ex.is_committed() {
        let j = revealed - 1;
        let c = d.candidates[j];
        let st = d.steps[j];
        let pick = st
            .pick
            .map(|k| format!("X_{} = {}", k + 1, f4(d.candidates[k].x)))
            .unwrap_or_else(|| "none yet (all weights 0)".into());
        unbroken(
            ui,
            &[
                format!("Draw {}: ", d.index + 1),
                format!("candidate {} of {m}: ", j + 1),
                format!("X = {}, ", f4(c.x)),
                format!("w = {}, ", f4(c.w)),
                format!("w_sum = {}, ", f4(st.weight_sum)),
                format!(
                    "replace with probability w/w_sum = {:.4}; ",
                    st.replace_probability
                ),
                format!(
                    "u = {:.4} -> {}; ",
                    st.u,
                    if st.replaced { "replaced" } else { "kept" }
                ),
                format!("current pick {pick}"),
            ],
        );
        return;
    }
    match d.selected {
        Some(k) => {
            let c = d.candidates[k];
            let prob = c.w / d.weight_sum;
            unbroken(
                ui,
                &[
                    format!("Draw {}: ", d.index + 1),
                    format!("M = {m}, "),
                    format!("Σw = {}; ", f4(d.weight_sum)),
                    format!("selected X_{} = {} ", k + 1, f4(c.x)),
                    format!("(w = {}, ", f4(c.w)),
                    format!("probability w/Σw = {prob:.4})"),
                ],
            );
            unbroken(
                ui,
                &[
                    "RIS estimate of this draw: ".into(),
                    "f(Y)/g(Y) · (1/M)Σw ".into(),
                    format!("= {} / {} · {} ", f4(d.f_y), f4(c.g), f4(d.mean_weight())),
                    format!("= {}", f4(d.estimate)),
                ],
            );
        }
        None => {
            ui.label(mono(format!(
                "Draw {}: every weight is 0 (no candidate where g > 0): a null sample, estimate 0.",
                d.index + 1
            )));
        }
    }
    let r = ex.estimate();
    let mut pieces = vec![
        format!("Running estimate after {} draws: ", r.draws),
        running(&r),
    ];
    if let Some(v) = ex.exact() {
        pieces.push(format!(", exact ∫f = {}", f4(v)));
    }
    unbroken(ui, &pieces);
}

/// The running estimate as far as it is known: nothing before the first completed draw,
/// no error bar before the second (one draw has no spread to measure).
fn running(r: &crate::core::explainer::RunningEstimate) -> String {
    match r.draws {
        0 => "none yet (no draw completed)".into(),
        1 => format!("{} (one draw: no error bar yet)", f4(r.mean)),
        _ => format!("{} ± {}", f4(r.mean), f4(r.std_error)),
    }
}

/// The draw in one line (a short window): the whole text on hover, or as the "numbers"
/// choice when one plot is shown at a time. A streamed draw still taking candidates shows
/// its current pick, not the Y it will end with.
pub(super) fn summary_line(ui: &mut Ui, ex: &Explainer) {
    let r = ex.estimate();
    let text = match ex.last() {
        None => "No draw yet: press Next draw (the . key) or Play (Space).".to_string(),
        Some(d) if d.method == Method::Streaming && !ex.is_committed() => {
            let j = ex.revealed().max(1) - 1;
            let pick = d
                .steps
                .get(j)
                .and_then(|st| st.pick)
                .map(|k| format!("X_{} = {}", k + 1, f4(d.candidates[k].x)))
                .unwrap_or_else(|| "none yet".into());
            format!(
                "Draw {}: candidate {} of {}, current pick {pick}; running {}",
                d.index + 1,
                j + 1,
                ex.m(),
                running(&r)
            )
        }
        Some(d) => {
            let y = d
                .y()
                .map(|y| format!("Y = {}", f4(y)))
                .unwrap_or_else(|| "a null sample".into());
            format!(
                "Draw {}: {y}, estimate {}; running {}",
                d.index + 1,
                f4(d.estimate),
                running(&r)
            )
        }
    };
    ui.add(egui::Label::new(RichText::new(text).monospace()).truncate())
        .on_hover_ui(|ui| draw_text(ui, ex));
}

pub(super) fn stems_plot(
    ui: &mut Ui,
    own: &ExplainerSettings,
    ex: &Explainer,
    height: f32,
    x: (f64, f64),
) {
    let d = ex.last();
    let revealed = ex.revealed();
    let probability = own.heights == StemHeights::Probability;
    let (heights, selected, newcomer) = match d {
        Some(d) => stem_heights(d, revealed, ex.is_committed(), probability),
        None => (Vec::new(), None, None),
    };
    let max_h = heights.iter().map(|h| h.1).fold(0.0f64, f64::max);
    let curve_max = ex
        .target_curve()
        .ys
        .iter()
        .chain(&ex.proposal_curve().ys)
        .fold(0.0f64, |a, &b| a.max(b));
    // p and g/∫g are drawn to the stems' scale (their shapes matter here, not their units).
    let scale = if max_h > 0.0 && curve_max > 0.0 {
        max_h / curve_max
    } else {
        1.0
    };
    let dense = ex.m() > LEGIBLE_M;
    let bar_width = (x.1 - x.0) / if dense { 800.0 } else { 300.0 };
    let y_label = if probability {
        ("w_j / Σw", "w/Σw")
    } else {
        ("w_j = g(X_j)/p(X_j)", "w_j")
    };
    let mut legend = vec![
        LegendEntry::new("p (shape)", PROPOSAL, Swatch::Dashed),
        LegendEntry::new("g/∫g (shape)", TARGET, Swatch::Solid),
        LegendEntry::new("candidates", CANDIDATE, Swatch::Block),
    ];
    if newcomer.is_some() {
        legend.push(LegendEntry::new("newcomer", NEWCOMER, Swatch::Block));
    }
    if selected.is_some() {
        let name = if ex.is_committed() {
            "selected"
        } else {
            "current pick"
        };
        legend.push(LegendEntry::new(name, SELECTED, Swatch::Block));
    }
    if height < LEGEND_MIN_HEIGHT {
        legend.clear();
    }
    let plot = x_linked_plot("explainer stems", x);
    let name = "explainer stems";
    plot_with_y_label(ui, name, plot, y_label, Some(height), &legend, |plot| {
        plot.line(
            Line::new(
                "p (shape)",
                points(&ex.proposal_curve().xs, &ex.proposal_curve().ys, scale),
            )
            .color(PROPOSAL)
            .style(LineStyle::dashed_loose())
            .width(1.5),
        );
        plot.line(
            Line::new(
                "g/∫g (shape)",
                points(&ex.target_curve().xs, &ex.target_curve().ys, scale),
            )
            .color(TARGET.gamma_multiply(0.6))
            .width(1.5),
        );
        let alpha = if dense { 0.35 } else { 1.0 };
        let bars: Vec<Bar> = heights
            .iter()
            .enumerate()
            .filter(|(j, _)| Some(*j) != selected && Some(*j) != newcomer)
            .map(|(_, &(xj, h))| Bar::new(xj, h).width(bar_width))
            .collect();
        plot.bar_chart(BarChart::new("candidates", bars).color(CANDIDATE.gamma_multiply(alpha)));
        if let Some(j) = newcomer {
            let (xj, h) = heights[j];
            plot.bar_chart(
                BarChart::new("newcomer", vec![Bar::new(xj, h).width(bar_width * 1.5)])
                    .color(NEWCOMER),
            );
            plot.points(
                Points::new("newcomer", vec![[xj, h]])
                    .radius(4.0)
                    .color(NEWCOMER),
            );
        }
        if let Some(k) = selected {
            let (xk, h) = heights[k];
            let name = if ex.is_committed() {
                "selected"
            } else {
                "current pick"
            };
            plot.bar_chart(
                BarChart::new(name, vec![Bar::new(xk, h).width(bar_width * 2.0)]).color(SELECTED),
            );
            plot.points(Points::new(name, vec![[xk, h]]).radius(5.0).color(SELECTED));
        }
        if !dense {
            let tops: Vec<[f64; 2]> = heights
                .iter()
                .enumerate()
                .filter(|(j, _)| Some(*j) != selected && Some(*j) != newcomer)
                .map(|(_, &(xj, h))| [xj, h])
                .collect();
            plot.points(Points::new("candidates", tops).radius(3.0).color(CANDIDATE));
        }
    });
}

/// A plot over the domain whose x axis moves with the explainer's other x plot.
fn x_linked_plot(name: &str, x: (f64, f64)) -> Plot<'_> {
    Plot::new(name)
        .link_axis(egui::Id::unique("explainer x"), [true, false])
        .include_x(x.0)
        .include_x(x.1)
        .include_y(0.0)
        .allow_scroll(false)
}

/// (x, height) of every revealed candidate, the selected (or currently picked) one and the
/// newcomer of a streaming step.
fn stem_heights(
    d: &ExplainedDraw,
    revealed: usize,
    committed: bool,
    probability: bool,
) -> (Vec<(f64, f64)>, Option<usize>, Option<usize>) {
    let shown = &d.candidates[..revealed.min(d.candidates.len())];
    let sum = if d.method == Method::Streaming && !committed {
        d.steps[revealed - 1].weight_sum
    } else {
        d.weight_sum
    };
    let heights = shown
        .iter()
        .map(|c| {
            let h = if probability {
                if sum > 0.0 { c.w / sum } else { 0.0 }
            } else {
                c.w
            };
            (c.x, h)
        })
        .collect();
    if d.method == Method::Streaming && !committed {
        let st = d.steps[revealed - 1];
        (heights, st.pick, Some(revealed - 1))
    } else {
        (heights, d.selected, None)
    }
}

/// "1 selected point", "20 selected points".
fn selected_points(n: u64) -> String {
    if n == 1 {
        "1 selected point".into()
    } else {
        format!("{n} selected points")
    }
}

pub(super) fn histogram_plot(
    ui: &mut Ui,
    ex: &Explainer,
    height: f32,
    x: (f64, f64),
    falling: Option<f32>,
) {
    let h = ex.histogram();
    let density = ex.density();
    let selected = ex.last().filter(|_| ex.is_committed()).and_then(|d| d.y());
    let landed = selected
        .and_then(|y| h.bin_of(y))
        .filter(|_| falling.is_none());
    let top = density
        .iter()
        .chain(&ex.target_curve().ys)
        .fold(0.0f64, |a, &b| a.max(b));
    let mut legend = vec![
        LegendEntry::new(selected_points(ex.draws()), HISTOGRAM, Swatch::Block),
        LegendEntry::new("g/∫g", TARGET, Swatch::Solid),
        LegendEntry::new("p", PROPOSAL, Swatch::Dashed),
    ];
    if selected.is_some() {
        legend.push(LegendEntry::new("last selected", SELECTED, Swatch::Solid));
    }
    if height < LEGEND_MIN_HEIGHT {
        legend.clear();
    }
    let plot = x_linked_plot("explainer histogram", x).y_axis_label("density");
    plot_with_legend(
        ui,
        "explainer histogram",
        plot,
        Some(height),
        &legend,
        |plot| {
            let bars: Vec<Bar> = density
                .iter()
                .enumerate()
                .map(|(k, &y)| {
                    let b = Bar::new(h.center(k), y).width(h.width());
                    if Some(k) == landed {
                        b.fill(SELECTED.gamma_multiply(0.8))
                    } else {
                        b
                    }
                })
                .collect();
            plot.bar_chart(
                BarChart::new(selected_points(ex.draws()), bars)
                    .color(HISTOGRAM.gamma_multiply(0.6)),
            );
            plot.line(
                Line::new(
                    "g/∫g",
                    points(&ex.target_curve().xs, &ex.target_curve().ys, 1.0),
                )
                .color(TARGET)
                .width(2.0),
            );
            plot.line(
                Line::new(
                    "p",
                    points(&ex.proposal_curve().xs, &ex.proposal_curve().ys, 1.0),
                )
                .color(PROPOSAL)
                .style(LineStyle::dashed_loose())
                .width(1.5),
            );
            if let Some(y) = selected {
                plot.vline(VLine::new("last selected", y).color(SELECTED).width(1.5));
                if let (Some(t), Some(k)) = (falling, h.bin_of(y)) {
                    // The point falls from the top of the plot onto its bin.
                    let t = f64::from(t);
                    let height = top * 1.05 * (1.0 - t * t) + density[k] * t * t;
                    plot.points(
                        Points::new("falling", vec![[y, height]])
                            .radius(6.0)
                            .color(SELECTED),
                    );
                }
            }
        },
    );
}

pub(super) fn estimate_plot(ui: &mut Ui, ex: &Explainer) {
    let hist = ex.history();
    let colour = estimator_colour(match ex.method() {
        Method::Batch => Estimator::Ris,
        Method::Streaming => Estimator::StreamingRis,
    });
    let mut legend = vec![
        LegendEntry::new("running estimate", colour, Swatch::Solid),
        LegendEntry::new("± 2 std errors", colour, Swatch::Dashed),
    ];
    if ex.exact().is_some() {
        legend.push(LegendEntry::new("exact ∫f", EXACT, Swatch::Solid));
    }
    // Before the first draws the axes start at 0 draws and show the exact value.
    let mut plot = Plot::new("explainer estimate")
        .x_axis_label("draws")
        .include_x(0.0)
        .include_x(10.0)
        .allow_scroll(false);
    if let Some(v) = ex.exact() {
        plot = plot.include_y(0.0).include_y(1.5 * v);
    }
    let empty = hist.is_empty();
    let y = ("running RIS estimate", "estimate");
    plot_with_y_label(ui, "explainer estimate", plot, y, None, &legend, |plot| {
        if empty {
            plot.text(egui_plot::Text::new(
                "",
                egui_plot::PlotPoint::new(5.0, ex.exact().unwrap_or(0.5) * 0.5),
                // Short lines: the text is centred in the plot, which may be narrow.
                RichText::new("press Next draw:\nthe draws' running\nmean appears here"),
            ));
        }
        let mean: Vec<[f64; 2]> = hist.iter().map(|r| [r.draws as f64, r.mean]).collect();
        let hi: Vec<[f64; 2]> = hist
            .iter()
            .filter(|r| r.draws > 1)
            .map(|r| [r.draws as f64, r.mean + 2.0 * r.std_error])
            .collect();
        let lo: Vec<[f64; 2]> = hist
            .iter()
            .filter(|r| r.draws > 1)
            .map(|r| [r.draws as f64, r.mean - 2.0 * r.std_error])
            .collect();
        plot.line(Line::new("estimate", mean).color(colour).width(2.0));
        plot.line(
            Line::new("± 2 std errors", hi)
                .color(colour.gamma_multiply(0.6))
                .style(LineStyle::dashed_dense()),
        );
        plot.line(
            Line::new("± 2 std errors", lo)
                .color(colour.gamma_multiply(0.6))
                .style(LineStyle::dashed_dense()),
        );
        if let Some(v) = ex.exact() {
            plot.hline(HLine::new("exact ∫f", v).color(EXACT).width(1.5));
        }
    });
}
