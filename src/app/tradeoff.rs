//! The trade-off view: variance, cost and efficiency against M with the fitted models, the
//! predicted and measured best M, and the standard error each method reaches in time.

mod plots;

use egui::{RichText, Ui};
use serde::{Deserialize, Serialize};

use super::settings::{Settings, parse_m_list};
use super::style::{compact, estimator_colour, pick_one, unbroken};
use super::view::{View, ViewCtx, ViewResponse};
// The plots' log axes label their marks as powers of ten (also for `plots`).
use super::widgets::log_label;
use super::widgets::{optional_real_box, real_box, refusal};
use crate::core::estimators::Estimator;
use crate::core::limits;
use crate::core::tradeoff::{Tradeoff, TradeoffConfig};
use crate::report::or_dash;
use crate::worker::{Job, Output, TradeoffJob};
use plots::{PLOT_NAMES, one_plot};

/// Settings of the trade-off view.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct TradeoffSettings {
    pub m_values: String,
    pub seconds_per_point: f64,
    /// `--budget`: None when not asked.
    #[serde(deserialize_with = "number_or_option")]
    pub budget: Option<f64>,
    /// `--target-error`: None when not asked.
    #[serde(deserialize_with = "number_or_option")]
    pub target_error: Option<f64>,
}

/// Reads an optional number also from a bare number: settings saved before these were
/// optional held `budget: 1.0`, with 0 for not asked, which RON does not read as an
/// `Option` (the whole state would fail to load and every setting reset). Read through
/// serde's untagged buffer, a bare number is `Some`; 0 (never saved since) is `None`.
fn number_or_option<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Saved {
        Either(Option<f64>),
    }
    let Saved::Either(v) = Saved::deserialize(d)?;
    Ok(v.filter(|v| *v > 0.0))
}

impl Default for TradeoffSettings {
    fn default() -> Self {
        TradeoffSettings {
            m_values: "1, 2, 4, 8, 16, 32, 64, 128".into(),
            seconds_per_point: 0.1,
            budget: Some(1.0),
            target_error: Some(1e-3),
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
            seconds_per_point: limits::SECONDS
                .check(own.seconds_per_point)
                .map_err(|e| e.to_string())?,
            budget: own.budget,
            target_error: own.target_error,
            ..TradeoffConfig::default()
        };
        Ok(Some(Job::new(TradeoffJob {
            problem: ctx.problem.clone()?,
            config,
        })))
    }

    fn receive(&mut self, output: Output) {
        if let Ok(t) = output.take::<Tradeoff>() {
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
    let refusals = ui
        .horizontal_wrapped(|ui| {
            ui.label("M values");
            ui.add(crate::app::widgets::line_edit(&mut s.m_values).desired_width(180.0))
                .on_hover_text("The M of the sweep, comma separated.");
            if let Err(e) = parse_m_list(&s.m_values) {
                ui.label(RichText::new(e).color(ui.visuals().error_fg_color));
            }
            // Read as `ris-lab tradeoff` reads --seconds-per-point, --budget and
            // --target-error: a refused value stays in its box, its message under the row.
            [
                real_box(
                    ui,
                    "s/point",
                    &mut s.seconds_per_point,
                    &limits::SECONDS,
                    "Sampling time per measured point, up to 600 s: longer is more precise \
                     (--seconds-per-point).",
                    44.0,
                ),
                optional_real_box(
                    ui,
                    (
                        "budget s",
                        "A time budget in seconds: the standard error each method reaches in \
                         it (--budget; empty: not asked).",
                        44.0,
                    ),
                    &mut s.budget,
                    &limits::BUDGET,
                ),
                optional_real_box(
                    ui,
                    (
                        "goal se",
                        "A standard-error goal: the time each method needs for it \
                         (--target-error; empty: not asked).",
                        60.0,
                    ),
                    &mut s.target_error,
                    &limits::TARGET_ERROR,
                ),
            ]
        })
        .inner;
    for r in refusals {
        refusal(ui, r);
    }
}

/// Where the predicted M* stands against the swept M values.
#[derive(Debug, Clone, PartialEq)]
pub enum MStarPlace {
    /// Within the swept range: the sweep can confirm it.
    Inside,
    /// Above the largest swept M; `extended` is the sweep with powers of two added up to
    /// at least 2·M* (None when that would pass the limits on M or on the number of values).
    Above {
        largest: u64,
        extended: Option<Vec<u64>>,
    },
    /// Below the smallest swept M (M* < 1 when the smallest is 1: more candidates never pay).
    Below { smallest: u64 },
}

/// Where `m_star` lies against `swept` (which must not be empty; None when it is).
pub fn m_star_place(swept: &[u64], m_star: f64) -> Option<MStarPlace> {
    let lo = *swept.iter().min()?;
    let hi = *swept.iter().max()?;
    if !m_star.is_finite() || m_star > hi as f64 {
        let goal = if m_star.is_finite() {
            2.0 * m_star
        } else {
            // Unbounded (A = 0): a decade more shows the trend.
            10.0 * hi as f64
        };
        let mut out = swept.to_vec();
        let mut m = hi.max(1);
        let extended = loop {
            if m as f64 >= goal {
                break Some(out);
            }
            let Some(next) = m.checked_mul(2).filter(|n| limits::M.contains(*n)) else {
                break None;
            };
            m = next;
            out.push(m);
            if out.len() as u64 > limits::M_VALUES.max {
                break None;
            }
        };
        Some(MStarPlace::Above {
            largest: hi,
            extended,
        })
    } else if m_star < lo as f64 {
        Some(MStarPlace::Below { smallest: lo })
    } else {
        Some(MStarPlace::Inside)
    }
}

/// Per method, what the budget and the error goal come to.
fn answer_lines(s: &TradeoffSettings, t: &Tradeoff) -> Vec<(Estimator, String)> {
    t.answers
        .iter()
        .map(|a| {
            let mut line = format!("{:<14} M = {:<5}", a.estimator.name(), a.m);
            if let Some(se) = a.std_error_at_budget {
                let b = s.budget.map_or("—".into(), |b| b.to_string());
                line += &format!("  se in {b} s ≈ {se:.3e}");
            }
            if let Some(sec) = a.seconds_for_target {
                let e = s.target_error.map_or("—".into(), |e| format!("{e:.1e}"));
                line += &format!("  time to se {e} ≈ {sec:.3} s");
            }
            (a.estimator, line)
        })
        .collect()
}

/// The headline: measured best M, predicted M* and where M* lies, the fitted models and
/// the budget's answers; returns a new sweep when the user asked to extend it.
fn headline(ui: &mut Ui, s: &TradeoffSettings, t: &Tradeoff) -> Option<Vec<u64>> {
    let predicted = match (t.predicted_optimal_m, t.a) {
        (Some(m), _) => format!("{m:.1}"),
        (None, Some(0.0)) => "∞".into(),
        _ => "-".into(),
    };
    best_m_line(ui, t, &predicted);
    let extend = m_star_notes(ui, s, t, &predicted);
    models(ui, s, t);
    extend
}

/// The measured best M and the predicted M*, large.
fn best_m_line(ui: &mut Ui, t: &Tradeoff, predicted: &str) {
    let measured = t
        .measured_optimal_m
        .map_or("-".to_string(), |m| m.to_string());
    ui.horizontal_wrapped(|ui| {
        ui.add(
            egui::Label::new(
                RichText::new(format!("best M measured: {measured}"))
                    .heading()
                    .strong(),
            )
            .wrap_mode(egui::TextWrapMode::Extend),
        );
        ui.add_space(16.0);
        ui.add(
            egui::Label::new(RichText::new(format!("predicted M* = {predicted}")).heading())
                .wrap_mode(egui::TextWrapMode::Extend),
        );
    });
}

/// Where M* lies against the sweep (with a button to extend it), and a warning when the
/// best measured M is the largest swept; returns the extended sweep when asked for.
fn m_star_notes(
    ui: &mut Ui,
    s: &TradeoffSettings,
    t: &Tradeoff,
    predicted: &str,
) -> Option<Vec<u64>> {
    let mut extend = None;
    let swept: Vec<u64> =
        parse_m_list(&s.m_values).unwrap_or_else(|_| t.sweep.iter().map(|p| p.m).collect());
    let m_star = match (t.predicted_optimal_m, t.a) {
        (Some(m), _) => Some(m),
        (None, Some(0.0)) => Some(f64::INFINITY),
        _ => None,
    };
    let warn = ui.visuals().warn_fg_color;
    match m_star.and_then(|m| m_star_place(&swept, m)) {
        Some(MStarPlace::Above { largest, extended }) => {
            ui.horizontal_wrapped(|ui| {
                ui.label(
                    RichText::new(format!(
                        "M* = {predicted} lies above the swept M (largest {largest}): the sweep cannot confirm it."
                    ))
                    .color(warn),
                );
                match extended {
                    Some(e) => {
                        let last = e.last().copied().unwrap_or(largest);
                        if ui
                            .button(format!("Extend the sweep to M = {last}"))
                            .on_hover_text("Adds powers of two up to twice M* and measures again.")
                            .clicked()
                        {
                            extend = Some(e);
                        }
                    }
                    None => {
                        ui.label("(extending it would pass the limits on M: add larger M by hand)");
                    }
                }
            });
        }
        Some(MStarPlace::Below { smallest }) => {
            ui.label(
                RichText::new(format!(
                    "M* = {predicted} lies below the swept M (smallest {smallest}){}",
                    if smallest <= 1 {
                        ": more candidates do not pay for their cost here."
                    } else {
                        ": add smaller M to the sweep."
                    }
                ))
                .color(warn),
            );
        }
        Some(MStarPlace::Inside) | None => {}
    }
    if let (Some(best), Some(hi)) = (t.measured_optimal_m, swept.iter().max())
        && best == *hi
        && swept.len() > 1
    {
        ui.label(
            RichText::new(
                "The best measured M is the largest swept: the optimum may lie beyond it.",
            )
            .color(warn),
        );
    }
    extend
}

/// The fitted cost and variance models and, per method, what the budget and the error goal
/// come to: written out, or in a short window behind a hover.
fn models(ui: &mut Ui, s: &TradeoffSettings, t: &Tradeoff) {
    let e = |v: Option<f64>| or_dash(v, |v| format!("{v:.3e}"));
    let model = [
        "T = N·(M·T_x + T_y): ".to_string(),
        format!("T_x = {} s, ", e(t.t_x)),
        format!("T_y = {} s    ", e(t.t_y)),
        "V = (A + B/M)/N: ".into(),
        format!("A = {}, ", e(t.a)),
        format!("B = {}    ", e(t.b)),
        "M* = √(B·T_y / (A·T_x))".into(),
    ];
    if compact(ui) {
        let mut hover = model.concat();
        for line in answer_lines(s, t) {
            hover += "\n";
            hover += &line.1;
        }
        ui.label(
            RichText::new("the fitted models and the budget's answers (hover)")
                .small()
                .underline(),
        )
        .on_hover_text(RichText::new(hover).monospace());
        return;
    }
    unbroken(ui, &model);
    for (estimator, line) in answer_lines(s, t) {
        ui.add(
            egui::Label::new(
                RichText::new(line)
                    .monospace()
                    .color(estimator_colour(estimator)),
            )
            .wrap_mode(egui::TextWrapMode::Wrap),
        );
    }
}

/// Draws `out` with the view's options (also for pictures of a fixed result); returns the
/// plots' screen rectangle.
pub fn show(ui: &mut Ui, s: &mut TradeoffSettings, out: Option<&Tradeoff>) -> Option<egui::Rect> {
    if compact(ui) && out.is_some() {
        // Short of room: the sweep's options fold away, the headline and a plot stay.
        ui.collapsing(format!("sweep: M = {}", s.m_values), |ui| options_ui(ui, s));
    } else {
        options_ui(ui, s);
    }
    let Some(t) = out else {
        ui.label(format!(
            "Measuring RIS at M = {} ({} s per point, then uniform MC and IS): the plots appear when the sweep ends.",
            s.m_values, s.seconds_per_point
        ));
        return None;
    };
    if let Some(e) = headline(ui, s, t) {
        s.m_values = e.iter().map(u64::to_string).collect::<Vec<_>>().join(", ");
    }
    let avail = ui.available_height();
    let row_h = (avail - ui.spacing().item_spacing.y) / 2.0;
    let mut rect: Option<egui::Rect> = None;
    let mut grow = |r: egui::Rect| rect = Some(rect.map_or(r, |old| old.union(r)));
    let two_columns = ui.available_width() >= 2.0 * TWO_COLUMNS_MIN_CELL_WIDTH;
    if row_h >= TWO_ROWS_MIN_HEIGHT && two_columns && !compact(ui) {
        // A 2×2 grid of fixed cells: a wide axis label or legend in one cell cannot widen
        // the others past the window.
        let area = ui.available_rect_before_wrap();
        let gap = ui.spacing().item_spacing;
        let cell = egui::vec2((area.width() - gap.x) / 2.0, row_h);
        for k in 0..PLOT_NAMES.len() {
            let (row, col) = ((k / 2) as f32, (k % 2) as f32);
            let min = area.min + egui::vec2(col * (cell.x + gap.x), row * (cell.y + gap.y));
            let mut child = ui.new_child(
                egui::UiBuilder::new()
                    .max_rect(egui::Rect::from_min_size(min, cell))
                    .layout(egui::Layout::top_down(egui::Align::Min)),
            );
            // Half the gap on each side: a y label stands a little left of its cell.
            let clip = child.max_rect().expand2(gap * 0.5);
            child.set_clip_rect(clip.intersect(ui.clip_rect()));
            grow(one_plot(&mut child, k, row_h, t));
        }
        ui.advance_cursor_after_rect(area);
    } else {
        // Short of room (a projector's zoom): one plot at a time, the others a click away.
        let k = pick_one(ui, "tradeoff plot shown", &PLOT_NAMES);
        let h = ui.available_height();
        grow(one_plot(ui, k, h, t));
    }
    rect
}

/// Below this height a row of two plots (legend included) is too short: the view shows one
/// plot at a time.
const TWO_ROWS_MIN_HEIGHT: f32 = 150.0;

/// Below this width of a cell (the y axis and its labels, and the data) the view shows one
/// plot at a time.
const TWO_COLUMNS_MIN_CELL_WIDTH: f32 = 240.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn m_star_outside_the_sweep_is_noticed_and_the_sweep_extended() {
        let swept = [1, 2, 4, 8, 16, 32, 64, 128];
        assert_eq!(m_star_place(&swept, 12.3), Some(MStarPlace::Inside));
        assert_eq!(
            m_star_place(&swept, 147.0),
            Some(MStarPlace::Above {
                largest: 128,
                extended: Some(vec![1, 2, 4, 8, 16, 32, 64, 128, 256, 512]),
            })
        );
        assert_eq!(
            m_star_place(&[4, 8], 2.0),
            Some(MStarPlace::Below { smallest: 4 })
        );
        match m_star_place(&swept, f64::INFINITY) {
            Some(MStarPlace::Above {
                extended: Some(e), ..
            }) => assert_eq!(e.last(), Some(&2048)),
            other => panic!("{other:?}"),
        }
        // Past the limit on M: no automatic extension.
        assert_eq!(
            m_star_place(&[limits::M.max], 1e12),
            Some(MStarPlace::Above {
                largest: limits::M.max,
                extended: None
            })
        );
        assert_eq!(m_star_place(&[], 3.0), None);
    }
}
