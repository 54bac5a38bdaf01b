//! The scene view's table: per method M, spp, MSE, bias, shadow tests, time and efficiency
//! (in Play mode, the frame's table).

use egui::{RichText, Ui};

use super::play;
use super::shown::Shown;
use crate::app::style;
use crate::core::scene::SceneMethod;
use crate::worker::SceneOutput;

/// The table of a still rendering or of the frame shown.
pub(super) fn table(ui: &mut Ui, v: Shown, timed: bool) {
    match v {
        Shown::Still(o) => numbers(ui, o, timed),
        Shown::Frame(f, player) => play::numbers(ui, f, player, timed),
    }
}

fn numbers(ui: &mut Ui, o: &SceneOutput, timed: bool) {
    let is_eff = o
        .runs
        .iter()
        .find(|r| r.scored.image.method == SceneMethod::Is)
        .and_then(|r| r.scored.efficiency);
    let mono = |t: String| RichText::new(t).monospace();
    let rows: Vec<Vec<RichText>> = o
        .runs
        .iter()
        .map(|r| &r.scored)
        .map(|r| {
            let img = &r.image;
            let mut row = vec![
                RichText::new(img.method.name()).color(style::scene_method_colour(img.method)),
                RichText::new(img.m.to_string()),
                RichText::new(img.spp.to_string()),
                mono(crate::report::or_dash(Some(r.mse), |v| format!("{v:.3e}"))),
                mono(match r.bias_se {
                    Some(se) => format!("{:+.2e} ± {se:.1e}", r.bias),
                    None => format!("{:+.2e}", r.bias),
                }),
                mono(img.shadow_tests.to_string()),
            ];
            if timed {
                row.push(mono(format!("{:.2}", r.seconds)));
                row.push(mono(crate::report::or_dash(r.efficiency, |v| {
                    format!("{v:.3e}")
                })));
                row.push(match (r.efficiency, is_eff) {
                    (Some(v), Some(e)) if e > 0.0 => mono(format!("{:.2}×", v / e)),
                    _ => RichText::new("—"),
                });
            } else {
                // Timings differ from run to run; reproducible renders leave them out.
                row.extend(std::iter::repeat_n(RichText::new("—"), 3));
            }
            row
        })
        .collect();
    // A method that failed has its row, saying why; the others are shown.
    let failed = o.failed.iter().map(|(method, error)| {
        let mut row = vec![
            RichText::new(method.name()).color(style::scene_method_colour(*method)),
            RichText::new(format!("failed: {error}")).color(ui.visuals().error_fg_color),
        ];
        row.extend(std::iter::repeat_n(RichText::new(""), 7));
        row
    });
    let rows: Vec<Vec<RichText>> = rows.into_iter().chain(failed).collect();
    let head = [
        "method",
        "M",
        "spp",
        "MSE",
        "bias ± se",
        "shadow tests",
        "seconds",
        "efficiency 1/(MSE·s)",
        "vs IS",
    ]
    .map(|h| (h, ""));
    style::fitted_table(ui, "scene numbers", &head, &rows);
    style::caption(
        ui,
        RichText::new(
            "RIS draws M candidates by light power, weighs them by the unshadowed contribution \
             g and traces one shadow ray for the one it keeps: it pays off when shadow rays \
             cost much more than candidates. Guided sampling draws them where the pixel's own \
             shadow rays found light. ReSTIR combines each pixel's reservoir with its \
             neighbours' (spatial) and its own from the last frame (temporal). Click the floor \
             to see one point's problem.",
        )
        .small()
        .weak(),
    );
}
