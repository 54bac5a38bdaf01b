//! The draw panel's controls: Next draw, Next candidate, Play and Reset, and the row of
//! options (speed, stem heights, the running histogram's bins).

use egui::Ui;

use super::super::settings::Settings;
use super::super::style;
use super::super::widgets::{count_box_as, refusal};
use super::step_panel::{Transport, merge_toggle, transport};
use super::{ExplainerAction, ExplainerSettings, ExplainerState, StemHeights};
use crate::core::limits;
use crate::core::sir::Method;

/// Buttons and options above the plots; returns the action clicked.
pub(super) fn controls_ui(
    ui: &mut Ui,
    own: &mut ExplainerSettings,
    s: &Settings,
    state: &ExplainerState,
) -> Option<ExplainerAction> {
    let mut action = None;
    ui.horizontal_wrapped(|ui| {
        merge_toggle(ui, &mut own.merge);
        if ui
            .button("Next draw")
            .on_hover_text("Draw M candidates, select one and add it to the histogram (. key).")
            .clicked()
        {
            action = Some(ExplainerAction::NextDraw);
        }
        if ui
            .add_enabled(
                s.method == Method::Streaming,
                egui::Button::new("Next candidate"),
            )
            .on_hover_text("Streaming form: feed the reservoir one more candidate (, key).")
            .on_disabled_hover_text(
                "Choose the streaming method in the side panel to step through the reservoir.",
            )
            .clicked()
        {
            action = Some(ExplainerAction::NextCandidate);
        }
        match transport(
            ui,
            state.playing,
            "Draw continuously at the chosen speed (Space).",
            "Forget every draw and start again from the seed (Home).",
        ) {
            Some(Transport::TogglePlay) => action = Some(ExplainerAction::TogglePlay),
            Some(Transport::Reset) => action = Some(ExplainerAction::Reset),
            None => {}
        }
    });
    // A slider does not wrap inside a wrapped row: options go on a row of their own (folded
    // away in a short window).
    let mut options = |ui: &mut Ui| {
        ui.horizontal_wrapped(|ui| {
            ui.add(
                egui::Slider::new(&mut own.speed, 1.0..=1000.0)
                    .logarithmic(true)
                    .integer()
                    .text("draws/s"),
            )
            .on_hover_text("Playing speed in draws per second.");
            ui.separator();
            ui.label("stem height");
            ui.radio_value(&mut own.heights, StemHeights::Weight, "w = g/p")
                .on_hover_text("Stems as tall as the weights w_j = g(X_j)/p(X_j).");
            ui.radio_value(&mut own.heights, StemHeights::Probability, "w/Σw")
                .on_hover_text("Stems as tall as the selection probabilities w_j/Σw.");
            count_box_as(
                ui,
                ("bins", "Bins of the running histogram, 1 to 1000.", 44.0),
                &mut own.bins,
                &limits::EXPLAINER_BINS,
            )
        })
        .inner
    };
    let refused = if style::compact(ui) {
        ui.collapsing("speed, stem height, bins", options)
            .body_returned
            .flatten()
    } else {
        options(ui)
    };
    refusal(ui, refused);
    action
}
