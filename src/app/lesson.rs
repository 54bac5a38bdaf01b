//! The header above the plot: the lesson step being taught (with previous / next) or the
//! preset's title and caption.

use egui::{RichText, Ui};

use super::settings::{Settings, ViewKind};
use crate::core::Presets;
use crate::core::lesson::{Lesson, LessonStep};

/// What the user asked of the lesson.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LessonNav {
    Start,
    Previous,
    Next,
    End,
}

/// Sets in `s` (a clean start on the step's preset) what `step` sets: its view, M, method,
/// the explainer's merge switches, and the scene view's scene, Play mode and temporal reuse.
pub fn apply_step(step: &LessonStep, s: &mut Settings) {
    if let Some(v) = ViewKind::from_cli_name(&step.view) {
        s.view = v;
    }
    if let Some(m) = step.m {
        s.m = m;
    }
    if let Some(method) = step.method {
        s.method = method;
    }
    let ex = &mut s.views.explainer;
    ex.merge = step.merge;
    ex.merge_bugs = step.bugs;
    // A merge step opens on its first merge: before one, the view has only how to start to
    // show, not the inputs' table and the plot that the step's text points at.
    ex.start_draws = u64::from(step.merge);
    let sc = &mut s.views.scene;
    if let Some(name) = &step.scene {
        sc.scene = name.clone();
    }
    sc.play.on = step.play;
    // The cap and the weights are those of the mode shown: Play mode has its own reuse.
    let reuse = if step.play {
        &mut sc.play.reuse
    } else {
        &mut sc.reuse
    };
    if let Some(cap) = step.confidence_cap {
        reuse.temporal = Some(cap);
    }
    if let Some(mis) = step.temporal_mis {
        reuse.temporal_mis = mis;
    }
}

/// Draws the header; returns the navigation clicked.
pub fn header(ui: &mut Ui, s: &Settings, presets: &Presets, lesson: &Lesson) -> Option<LessonNav> {
    let mut nav = None;
    match s.lesson_step.filter(|&k| k < lesson.len()) {
        Some(k) => {
            let step = &lesson.steps()[k];
            ui.horizontal_wrapped(|ui| {
                if ui
                    .add_enabled(k > 0, egui::Button::new("Previous"))
                    .on_hover_text("The previous lesson step (PageUp).")
                    .clicked()
                {
                    nav = Some(LessonNav::Previous);
                }
                if ui
                    .add_enabled(k + 1 < lesson.len(), egui::Button::new("Next"))
                    .on_hover_text("The next lesson step (PageDown).")
                    .clicked()
                {
                    nav = Some(LessonNav::Next);
                }
                if ui
                    .button("End lesson")
                    .on_hover_text("Leave the lesson; the current problem stays.")
                    .clicked()
                {
                    nav = Some(LessonNav::End);
                }
                ui.label(
                    RichText::new(format!("Lesson step {} of {}", k + 1, lesson.len())).weak(),
                );
            });
            ui.heading(&step.title);
            super::style::caption(ui, &step.text);
        }
        None => {
            if let Ok(p) = presets.get(&s.preset)
                && p.spec.same_problem(&s.spec())
            {
                ui.heading(&p.title);
                if !p.caption.is_empty() {
                    super::style::caption(ui, &p.caption);
                }
            } else {
                ui.heading("Your own problem");
                // Expressions of thousands of characters: one line, cut at the edge.
                super::style::elided_line(
                    ui,
                    &format!(
                        "g = {}, p = {}, on [{}, {}]",
                        s.target.trim(),
                        s.proposal,
                        s.domain_a.trim(),
                        s.domain_b.trim()
                    ),
                    true,
                );
            }
        }
    }
    ui.separator();
    nav
}
