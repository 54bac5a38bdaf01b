//! The toolbar: one tab per view, saving pictures and data, theme, panel, presentation mode,
//! lesson and the shortcuts list.

use super::RisLabApp;
use super::lesson::LessonNav;
use super::settings::ZOOM_RANGE;
use super::shortcuts::Command;
use super::views::ViewKind;

impl RisLabApp {
    /// The row above the views: the tabs, export, theme, panel, presentation, lesson.
    pub(super) fn toolbar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            for (k, &v) in ViewKind::ALL.iter().enumerate() {
                ui.selectable_value(&mut self.settings.view, v, v.title())
                    .on_hover_text(format!("Show the {} view (key {}).", v.title(), k + 1));
            }
            ui.separator();
            if ui.max_rect().width() >= COMPACT_BELOW {
                self.tools(ui);
            } else {
                // A narrow window (a projector's zoom): the tools go into a menu, so that the
                // toolbar keeps to one or two rows and leaves the height to the plots.
                if ui
                    .selectable_label(self.settings.presentation.on, "Presentation")
                    .on_hover_text("Full screen with larger text, for a projector (F11).")
                    .clicked()
                {
                    self.run(Command::TogglePresentation, ui.ctx());
                }
                ui.menu_button("More…", |ui| self.tools(ui))
                    .response
                    .on_hover_text("Save, theme, panel, zoom, lesson and shortcuts.");
            }
        });
    }

    /// Saving pictures and data, theme, panel, presentation mode, lesson, shortcuts.
    fn tools(&mut self, ui: &mut egui::Ui) {
        if ui
            .button("Save window")
            .on_hover_text("Save a PNG screenshot of the whole window (Ctrl+S).")
            .clicked()
        {
            self.run(Command::Screenshot, ui.ctx());
        }
        if ui
            .button("Save plot")
            .on_hover_text("Save a PNG of the current plot alone.")
            .clicked()
        {
            self.exporter
                .request_screenshot(ui.ctx(), self.plot_rect, &self.settings);
        }
        if ui
            .add_enabled(
                self.settings.gif().is_some(),
                egui::Button::new("Record GIF"),
            )
            .on_hover_text(format!(
                "Save an animated GIF, rendered in the background: {}.",
                gif_hints()
            ))
            .on_disabled_hover_text(format!("Record GIF records {}.", gif_hints()))
            .clicked()
        {
            self.status.message = Some(self.exporter.record_gif(&self.settings));
        }
        if ui
            .button("Save CSV")
            .on_hover_text("Save the data of the current view as CSV (Ctrl+E).")
            .clicked()
        {
            self.run(Command::ExportCsv, ui.ctx());
        }
        ui.separator();
        let label = if self.settings.dark {
            "Light theme"
        } else {
            "Dark theme"
        };
        if ui
            .button(label)
            .on_hover_text("Switch between the dark and the light theme.")
            .clicked()
        {
            self.settings.dark = !self.settings.dark;
            ui.ctx().set_theme(if self.settings.dark {
                egui::Theme::Dark
            } else {
                egui::Theme::Light
            });
        }
        let panel = if !self.settings.panel_visible() {
            "Show panel"
        } else {
            "Hide panel"
        };
        if ui
            .button(panel)
            .on_hover_text("Collapse or restore the parameter panel (H).")
            .clicked()
        {
            self.run(Command::TogglePanel, ui.ctx());
        }
        if ui
            .selectable_label(self.settings.presentation.on, "Presentation")
            .on_hover_text("Full screen with larger text, for a projector (F11).")
            .clicked()
        {
            self.run(Command::TogglePresentation, ui.ctx());
        }
        if self.settings.presentation.on {
            zoom_buttons(ui, &mut self.settings.presentation.zoom);
        }
        if self.settings.lesson_step.is_none()
            && !self.lesson.is_empty()
            && ui
                .button("Lesson")
                .on_hover_text(
                    "Step through the lesson: uniform Monte Carlo, importance sampling, SIR \
                     as M grows, RIS, and where it fails (PageDown / PageUp).",
                )
                .clicked()
        {
            self.navigate(LessonNav::Start);
        }
        if ui
            .button("Reset to defaults")
            .on_hover_text(
                "Every option back to the preset's defaults (the lesson step's, in a lesson): \
                 M, N, the view options, ReSTIR, the bug switches. Theme, presentation and \
                 saved presets stay (Ctrl+R).",
            )
            .clicked()
        {
            self.run(Command::ResetToDefaults, ui.ctx());
        }
        if ui
            .button("Shortcuts")
            .on_hover_text("List the keyboard shortcuts (? or F1).")
            .clicked()
        {
            self.run(Command::ToggleShortcuts, ui.ctx());
        }
    }
}

/// What Record GIF records in each view that records one ("M = 1, 2, 4 … 256 in Figure 1,
/// …"), from the views ([`super::view::View::GIF`]).
pub fn gif_hints() -> String {
    let hints: Vec<String> = ViewKind::GIFS
        .iter()
        .filter_map(|(title, gif)| gif.map(|g| format!("{g} in {title}")))
        .collect();
    hints.join("; ")
}

/// Below this toolbar width (in points) the tools go into a menu.
const COMPACT_BELOW: f32 = 1000.0;

/// One step of the zoom buttons.
pub const ZOOM_STEP: f32 = 0.25;

/// The zoom `steps` steps of [`ZOOM_STEP`] from `zoom` (on the steps' grid, in
/// [`ZOOM_RANGE`]).
pub fn step_zoom(zoom: f32, steps: f32) -> f32 {
    (((zoom / ZOOM_STEP).round() + steps) * ZOOM_STEP).clamp(*ZOOM_RANGE.start(), *ZOOM_RANGE.end())
}

/// The presentation zoom as − and + buttons around its value. Not a slider: egui applies a
/// zoom at once, so a slider rescales under the pointer while it is dragged and the value
/// jumps (1.5 to 0.5).
fn zoom_buttons(ui: &mut egui::Ui, zoom: &mut f32) {
    let named = |r: egui::Response, name: &'static str| {
        r.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Button, true, name));
        r
    };
    let smaller = ui.add_enabled(*zoom > *ZOOM_RANGE.start() + 1e-3, egui::Button::new("−"));
    if named(smaller, "zoom out")
        .on_hover_text("Smaller text and widgets (Ctrl+Minus).")
        .clicked()
    {
        *zoom = step_zoom(*zoom, -1.0);
    }
    ui.label(format!("zoom {:.0} %", *zoom * 100.0))
        .on_hover_text("Text and widget size in presentation mode (Ctrl+Plus / Ctrl+Minus).");
    let larger = ui.add_enabled(*zoom < *ZOOM_RANGE.end() - 1e-3, egui::Button::new("+"));
    if named(larger, "zoom in")
        .on_hover_text("Larger text and widgets (Ctrl+Plus).")
        .clicked()
    {
        *zoom = step_zoom(*zoom, 1.0);
    }
}
