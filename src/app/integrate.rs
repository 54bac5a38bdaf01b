//! The integrate view: every estimator's estimate ± standard error against the exact value,
//! and how |error| and the standard error fall with N (log–log).

use egui::{RichText, Ui};
use egui_plot::{Line, LineStyle, Plot};
use serde::{Deserialize, Serialize};

use super::animation::Animation;
use super::export_flags::{ExportFlags, check_sampling};
use super::settings::Settings;
use super::shortcuts::Command;
use super::style::{LegendEntry, Swatch, estimator_colour, foreground, plot_with_legend};
use super::view::{View, ViewCtx, ViewResponse};
use super::widgets::{count_box, log_label, refusal};
use crate::core::{CoreError, limits};
use crate::worker::{IntegrateJob, IntegrateOutput, Job, Output};

/// Settings of the integrate view.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct IntegrateSettings {
    pub n: u64,
}

impl Default for IntegrateSettings {
    fn default() -> Self {
        IntegrateSettings { n: 100_000 }
    }
}

/// The integrate view and its latest result.
#[derive(Default)]
pub struct IntegrateView {
    pub result: Option<Box<IntegrateOutput>>,
}

impl View for IntegrateView {
    type Settings = IntegrateSettings;
    const TITLE: &'static str = "Integrate";
    const CLI_NAME: &'static str = "integrate";

    fn job(
        &self,
        own: &IntegrateSettings,
        s: &Settings,
        ctx: &ViewCtx,
    ) -> Result<Option<Job>, String> {
        // Refused as `ris-lab integrate -m M -n N` refuses it (shown next to the N box).
        limits::candidates(s.m.max(1), own.n.max(1)).map_err(|e| e.to_string())?;
        Ok(Some(Job::new(IntegrateJob {
            problem: ctx.problem.clone()?,
            m: s.m.max(1),
            n: own.n.max(1),
            seed: s.seed,
        })))
    }

    fn receive(&mut self, output: Output) {
        if let Ok(i) = output.take::<IntegrateOutput>() {
            self.result = Some(i);
        }
    }

    fn show(
        &mut self,
        ui: &mut Ui,
        own: &mut IntegrateSettings,
        s: &Settings,
        _ctx: &ViewCtx,
    ) -> ViewResponse {
        ViewResponse {
            plot_rect: show(ui, own, s, self.result.as_deref()),
            ..ViewResponse::default()
        }
    }

    fn csv(&self, _own: &IntegrateSettings, _s: &Settings) -> Option<String> {
        let r = self.result.as_ref()?;
        Some(crate::report::estimates_csv(
            r.series.iter().flat_map(|s| &s.steps),
            r.exact,
        ))
    }

    fn command(&mut self, cmd: Command, own: &mut IntegrateSettings, _s: &mut Settings) -> bool {
        match cmd {
            Command::MoreN => own.n = limits::N.clamp(own.n.saturating_mul(10)),
            Command::FewerN => own.n = (own.n / 10).max(1_000),
            _ => return false,
        }
        true
    }

    fn export(
        own: &mut IntegrateSettings,
        s: &mut Settings,
        flags: &ExportFlags,
    ) -> Result<Option<Animation>, CoreError> {
        if let Some(n) = flags.n {
            own.n = n;
        }
        check_sampling(s, &[])?;
        Ok(None)
    }
}

fn options_ui(ui: &mut Ui, own: &mut IntegrateSettings, s: &Settings) {
    let refused = ui
        .horizontal_wrapped(|ui| {
            ui.add(
                egui::Slider::new(&mut own.n, 1_000..=10_000_000)
                    // The range is the slider's, not a limit: a value typed in the box, a
                    // preset or `ris-lab export` stays as it is (no value box of its own,
                    // which would clamp what is typed into it).
                    .clamping(egui::SliderClamping::Edits)
                    .logarithmic(true)
                    .show_value(false)
                    .text("N (largest)"),
            )
            .on_hover_text("The largest N of the convergence study (N = 100, 1000, … up to this).");
            let refused = count_box(
                ui,
                "N =",
                &mut own.n,
                &limits::N,
                "The largest N: 1000, 1e6, 10^6 or 1_000_000.",
            );
            ui.label(format!("M = {} (side panel)", s.m));
            refused
        })
        .inner;
    refusal(ui, refused);
    refusal(
        ui,
        limits::candidates(s.m.max(1), own.n.max(1))
            .err()
            .map(|e| e.to_string()),
    );
}

fn show(
    ui: &mut Ui,
    own: &mut IntegrateSettings,
    s: &Settings,
    out: Option<&IntegrateOutput>,
) -> Option<egui::Rect> {
    options_ui(ui, own, s);
    let Some(r) = out else {
        ui.label("Estimating with every method at N = 100, 1000, … (a few seconds)…");
        return None;
    };
    // Short of room (a projector's zoom): the table or the plot, a click apart.
    let above = super::style::measure(ui, |ui| numbers(ui, r, s)).y;
    let short = ui.available_height() - above < PLOT_MIN_HEIGHT;
    let shown = if super::style::compact(ui) || short {
        Some(super::style::pick_one(
            ui,
            "integrate shown",
            &["table", "convergence plot"],
        ))
    } else {
        None
    };
    match shown {
        None => numbers(ui, r, s),
        Some(0) => {
            super::style::scroll_down(ui, "integrate numbers", |ui| numbers(ui, r, s));
            return None;
        }
        Some(_) => {}
    }
    let mut legend: Vec<LegendEntry> = r
        .series
        .iter()
        .map(|series| {
            LegendEntry::new(
                series.estimator.name(),
                estimator_colour(series.estimator),
                Swatch::Solid,
            )
        })
        .collect();
    legend.push(LegendEntry::new(
        "solid: |error|",
        foreground(ui),
        Swatch::Solid,
    ));
    legend.push(LegendEntry::new(
        "dashed: std error",
        foreground(ui),
        Swatch::Dashed,
    ));
    let plot = Plot::new("convergence")
        .x_axis_label("log10 N")
        .y_axis_label("log10 error")
        .x_axis_formatter(log_label)
        .y_axis_formatter(log_label);
    let resp = plot_with_legend(ui, "convergence", plot, None, &legend, |plot| {
        for series in &r.series {
            let color = estimator_colour(series.estimator);
            let name = series.estimator.name();
            let se: Vec<[f64; 2]> = series
                .steps
                .iter()
                .filter(|e| e.std_error > 0.0)
                .map(|e| [(e.n as f64).log10(), e.std_error.log10()])
                .collect();
            plot.line(
                Line::new(format!("{name} std error"), se)
                    .color(color)
                    .style(LineStyle::dashed_dense()),
            );
            if let Some(x) = r.exact {
                let err: Vec<[f64; 2]> = series
                    .steps
                    .iter()
                    .filter(|e| (e.estimate - x).abs() > 0.0)
                    .map(|e| [(e.n as f64).log10(), (e.estimate - x).abs().log10()])
                    .collect();
                plot.line(
                    Line::new(format!("{name} |error|"), err)
                        .color(color)
                        .width(2.0),
                );
            }
        }
    });
    Some(resp.response.rect)
}

/// The table of estimates (one row per method), the warnings and what the plot shows.
fn numbers(ui: &mut Ui, r: &IntegrateOutput, s: &Settings) {
    table(ui, r, s);
    for w in &r.warnings {
        ui.label(RichText::new(format!("warning: {w}")).color(ui.visuals().warn_fg_color));
    }
    ui.label(
        RichText::new("Solid: |estimate − exact|; dashed: the reported standard error. Both should fall as 1/√N.")
            .small(),
    );
}

/// Below this height left under the table, the table and the plot are a click apart.
const PLOT_MIN_HEIGHT: f32 = 170.0;

/// The table of estimates, one row per method (its columns stacked in a narrow window).
fn table(ui: &mut Ui, r: &IntegrateOutput, s: &Settings) {
    let mono = |t: String| RichText::new(t).monospace();
    let mut rows = Vec::new();
    for series in &r.series {
        let Some(e) = series.steps.last() else {
            continue;
        };
        let mut row = vec![
            RichText::new(e.estimator.name())
                .color(estimator_colour(e.estimator))
                .strong(),
            mono(format!("{:.8}", e.estimate)),
            mono(format!("{:.2e}", e.std_error)),
        ];
        match r.exact {
            Some(x) => {
                row.push(mono(format!("{x:.8}")));
                let z = (e.estimate - x).abs() / e.std_error;
                let txt = mono(format!("{z:.2}"));
                row.push(if z > 4.0 {
                    txt.color(ui.visuals().warn_fg_color)
                } else {
                    txt
                });
            }
            None => row.extend([RichText::new("—"), RichText::new("—")]),
        }
        row.push(RichText::new(e.n.to_string()));
        row.push(RichText::new(e.m.to_string()));
        row.push(RichText::new(if s.reproducible_display {
            "—".to_string()
        } else {
            format!("{:.4}", e.seconds)
        }));
        row.push(RichText::new(e.null_samples.to_string()));
        rows.push(row);
    }
    let head = [
        ("method", ""),
        ("estimate", ""),
        ("± std error", ""),
        ("exact", ""),
        (
            "|error|/se",
            "Above 4 the difference is not chance: the estimate is biased.",
        ),
        ("N", ""),
        ("M", ""),
        ("seconds", ""),
        ("null", ""),
    ];
    super::style::fitted_table(ui, "estimates", &head, &rows);
}
