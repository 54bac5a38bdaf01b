//! The status bar: progress, samples, rate, null samples, warnings, errors, export path.

use egui::{RichText, Ui};

use crate::core::warning::Warning;

/// What the status bar shows.
#[derive(Debug, Default, Clone)]
pub struct Status {
    pub progress: f32,
    pub busy: bool,
    pub job: &'static str,
    pub samples: u64,
    pub samples_per_second: f64,
    pub null_samples: u64,
    pub warnings: Vec<Warning>,
    /// The last job's error, or an input error that keeps a job from starting.
    pub error: Option<String>,
    /// The last export's outcome.
    pub message: Option<String>,
    /// Seconds from the last submission to its first result.
    pub first_result_seconds: Option<f64>,
    /// Shown instead of the job's progress (the explainer has no job).
    pub label: Option<String>,
    /// The options that differ from the preset's (or the lesson step's) defaults.
    pub changed_options: Vec<String>,
    /// Candidates drawn and to draw, for a job that counts its work in candidates.
    pub candidates: Option<(u64, u64)>,
}

/// Formats a count compactly (1.2k, 3.4M).
pub fn compact(n: f64) -> String {
    let a = n.abs();
    if a >= 1e9 {
        format!("{:.2}G", n / 1e9)
    } else if a >= 1e6 {
        format!("{:.2}M", n / 1e6)
    } else if a >= 1e3 {
        format!("{:.1}k", n / 1e3)
    } else {
        format!("{n:.0}")
    }
}

pub fn show(ui: &mut Ui, s: &Status, reproducible: bool) {
    ui.horizontal_wrapped(|ui| {
        let label = if let Some(l) = &s.label {
            l.clone()
        } else if s.busy {
            format!("{} {:.0}%", s.job, s.progress * 100.0)
        } else if s.job.is_empty() {
            "idle".into()
        } else {
            format!("{} done", s.job)
        };
        ui.add(
            egui::ProgressBar::new(if s.busy { s.progress } else { 1.0 })
                .desired_width(160.0)
                .text(label),
        )
        .on_hover_text("Progress of the running job (results refine as it goes).");
        ui.label(format!("samples {}", compact(s.samples as f64)))
            .on_hover_text("Output samples drawn by the current job.");
        if let Some((done, total)) = s.candidates {
            ui.label(format!(
                "candidates {} of {}",
                compact(done as f64),
                compact(total as f64)
            ))
            .on_hover_text(
                "Candidates drawn by the current job out of M·N: the work, which the progress \
                 bar counts (one output of many candidates moves it too).",
            );
        }
        if !reproducible {
            ui.label(format!("{}/s", compact(s.samples_per_second)))
                .on_hover_text("Output samples per second.");
        }
        ui.label(format!("null {}", s.null_samples))
            .on_hover_text("Draws whose M weights were all zero: counted, never shown as samples.");
        if let Some(t) = s.first_result_seconds.filter(|_| !reproducible) {
            ui.label(format!("first result {:.0} ms", t * 1e3))
                .on_hover_text("Time from the last parameter change to its first picture.");
        }
        if let Some(m) = &s.message {
            ui.label(m);
        }
        if !s.changed_options.is_empty() {
            changed_label(ui, &s.changed_options);
        }
    });
    // Warnings and errors get rows of their own and wrap at the window's edge (two rows at
    // most, one in a short window such as 1024×768 at zoom 2: the rest on hover, so that
    // the plots keep their height).
    let rows = if ui.ctx().content_rect().height() < SHORT_WINDOW {
        1
    } else {
        2
    };
    if !s.warnings.is_empty() {
        let text = format!(
            "warning: {}",
            crate::core::warning::messages(&s.warnings).join("; ")
        );
        super::style::wrapped_rows(ui, &text, ui.visuals().warn_fg_color, rows);
    }
    if let Some(e) = &s.error {
        let text = format!("error: {e}");
        super::style::wrapped_rows(ui, &text, ui.visuals().error_fg_color, rows);
    }
}

/// Below this window height (in points) a warning keeps to one row: a projector at 1024×768
/// or 1280×720 keeps its plots (the merge step with a bug switch on had no room for them).
const SHORT_WINDOW: f32 = 800.0;

/// Options shown by name before the rest are counted.
const CHANGED_SHOWN: usize = 3;

/// "changed: m, n, scene.restir (+2)": the options that differ from the preset's defaults,
/// all of them on hover.
fn changed_label(ui: &mut Ui, changed: &[String]) {
    let mut text = changed
        .iter()
        .take(CHANGED_SHOWN)
        .map(|c| crate::core::text::shorten(c))
        .collect::<Vec<_>>()
        .join(", ");
    if changed.len() > CHANGED_SHOWN {
        text.push_str(&format!(" (+{})", changed.len() - CHANGED_SHOWN));
    }
    ui.add(egui::Label::new(RichText::new(format!("changed: {text}")).weak()).truncate())
        .on_hover_text(format!(
            "Options that differ from the preset's defaults (the lesson step's, in a \
             lesson): {}. Reset to defaults (Ctrl+R) restores them.",
            changed.join(", ")
        ));
}
