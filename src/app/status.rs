//! The status bar: progress, samples, rate, null samples, warnings, errors, export path.

use egui::{RichText, Ui};

use super::Status;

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
        if !s.warnings.is_empty() {
            // One line (the rest of the row), the whole text on hover: a long warning must
            // not take the plots' height.
            let text = format!(
                "warning: {}",
                crate::core::warning::messages(&s.warnings).join("; ")
            );
            ui.add(
                egui::Label::new(RichText::new(&text).color(ui.visuals().warn_fg_color)).truncate(),
            )
            .on_hover_text(format!(
                "{text}\n\nConditions that bias the result (e.g. p = 0 where f ≠ 0)."
            ));
        }
        if let Some(e) = &s.error {
            ui.label(RichText::new(format!("error: {e}")).color(ui.visuals().error_fg_color));
        }
        if let Some(m) = &s.message {
            ui.label(m);
        }
    });
}
