//! The receiver as colour strips: the reference and every method's radiance, and their
//! signed errors (blue too dark, red too bright).

use egui::{Color32, RichText, Ui};

use super::shown::Picture;

/// The colour of a signed error `e` on a scale of ±`scale`: blue below 0 (too dark), red
/// above (too bright), grey at 0.
fn signed_color(e: f64, scale: f64) -> Color32 {
    let t = if scale > 0.0 {
        (e / scale).clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let grey = 128.0;
    let (r, g, b) = if t < 0.0 {
        (
            grey * (1.0 + t),
            grey * (1.0 + t),
            grey + (255.0 - grey) * -t,
        )
    } else {
        (
            grey + (255.0 - grey) * t,
            grey * (1.0 - t),
            grey * (1.0 - t),
        )
    };
    Color32::from_rgb(r.round() as u8, g.round() as u8, b.round() as u8)
}

/// The least height the strips are shown in beside the plots (they scroll in it), in
/// points: below it the view shows the table, the plots or the strips, picked by the user.
pub(super) const STRIPS_MIN_HEIGHT: f32 = 4.0 * STRIP_ROW;

/// The height of one strip row with its spacing, in points (its name in the small text).
pub(super) const STRIP_ROW: f32 = 16.0;

/// A row of cells: `name`, then one cell per pixel coloured by `color`.
fn strip_row(ui: &mut Ui, name: String, values: &[f64], color: impl Fn(f64) -> Color32) {
    ui.horizontal(|ui| {
        let h = STRIP_ROW - 2.0;
        ui.add_sized([110.0, h], egui::Label::new(RichText::new(name).small()));
        let w = ui.available_width().max(16.0);
        let (rect, _) = ui.allocate_exact_size(egui::vec2(w, h), egui::Sense::hover());
        let n = values.len().max(1);
        let cell = rect.width() / n as f32;
        let painter = ui.painter_at(rect);
        for (i, &v) in values.iter().enumerate() {
            let x0 = rect.left() + cell * i as f32;
            let r = egui::Rect::from_min_max(
                egui::pos2(x0, rect.top()),
                egui::pos2(x0 + cell + 0.5, rect.bottom()),
            );
            painter.rect_filled(r, 0.0, color(v));
        }
    });
}

/// The signed error of every method per pixel (averaged over the runs, or of one frame):
/// noise that shrinks as runs are added, and bias that does not (ReSTIR's uniform weights
/// with visibility reuse: blue, too dark, near shadow boundaries).
fn bias_strips(ui: &mut Ui, p: &Picture) {
    // One scale for all methods: a tenth of the brightest reference pixel.
    let scale = 0.1 * p.reference.iter().copied().fold(0.0f64, f64::max);
    ui.label(
        RichText::new(format!(
            "{}: blue too dark, red too bright, full colour at ±{:.2e} (a tenth of the \
             brightest pixel)",
            p.errors_are, scale
        ))
        .small()
        .weak(),
    );
    for &(method, errors) in &p.errors {
        let name = format!("{} error", method.name());
        strip_row(ui, name, errors, |e| signed_color(e, scale));
    }
}

/// One row of coloured cells per method and for the reference: the receiver as it looks.
pub(super) fn strips(ui: &mut Ui, p: &Picture) {
    // The strips come last in the view: their tight spacing changes nothing after them.
    ui.spacing_mut().item_spacing.y = 2.0;
    ui.spacing_mut().interact_size.y = STRIP_ROW - 2.0;
    let peak = p.reference.iter().copied().fold(0.0f64, f64::max);
    let tone = |v: f64| -> Color32 {
        let t = if peak > 0.0 {
            (v / peak).clamp(0.0, 1.0)
        } else {
            0.0
        };
        // Display gamma so that the penumbra's gradations stay visible.
        Color32::from_gray((255.0 * t.powf(1.0 / 2.2)).round() as u8)
    };
    strip_row(ui, "reference".into(), p.reference, tone);
    for &(method, _, radiance) in &p.images {
        strip_row(ui, method.name().to_string(), radiance, tone);
    }
    bias_strips(ui, p);
}
