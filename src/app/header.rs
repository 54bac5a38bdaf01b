//! What is above the plot: the lesson step being taught, the receiver point being looked at,
//! the scene, or the preset's title and caption.

use super::RisLabApp;
use super::lesson::{self, LessonNav};
use super::views::ViewKind;

/// What the user asked of the header.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HeaderAction {
    Lesson(LessonNav),
    /// Back from a receiver point to the scene view.
    BackToScene,
    /// Back from a receiver point to the preset's problem.
    BackToPreset,
}

/// Draws the header; returns what was clicked.
pub fn show(ui: &mut egui::Ui, app: &RisLabApp) -> Option<HeaderAction> {
    let s = &app.settings;
    let mut action = None;
    match (s.views.scene.point, app.scene()) {
        (Some(x), Ok(scene)) if s.view == ViewKind::Distribution => {
            ui.horizontal_wrapped(|ui| {
                ui.heading(format!(
                    "Receiver point x = {x} of the scene {}",
                    scene.name
                ));
                if ui
                    .button("Back to the scene")
                    .on_hover_text("Return to the scene view.")
                    .clicked()
                {
                    action = Some(HeaderAction::BackToScene);
                }
                if ui
                    .button("Back to the preset")
                    .on_hover_text("Show the preset's problem again.")
                    .clicked()
                {
                    action = Some(HeaderAction::BackToPreset);
                }
            });
            ui.label(crate::core::scene::receiver_problem_label(&scene, x));
            ui.label(
                "The target g (blue) is the unshadowed contribution that RIS resamples \
                 towards; the histogram follows it. The true integrand also has \
                 visibility: where occluders block the light, f = 0 though g > 0, and \
                 the shadow ray of the selected candidate finds that out.",
            );
            ui.separator();
        }
        (_, Ok(scene)) if s.view == ViewKind::Scene && s.lesson_step.is_none() => {
            ui.heading(format!("Direct lighting in flatland: {}", scene.name));
            ui.label(&scene.description);
            ui.separator();
        }
        _ => action = lesson::header(ui, s, &app.presets, &app.lesson).map(HeaderAction::Lesson),
    }
    if s.view == ViewKind::Scene
        && let Some(e) = app.scene_error()
    {
        ui.label(egui::RichText::new(e).color(ui.visuals().error_fg_color));
    }
    action
}
