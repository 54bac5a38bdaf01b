//! Small widgets the views and the panel share: count and real boxes with their refusal
//! under them, the error colour, log-axis labels. A leaf: it imports no other part of the app.

use egui::{RichText, Ui};

use crate::core::limits::{self, CountLimit, RealLimit};

/// A one-line text box that holds at most [`limits::TEXT_BOX_CHARS`] characters (typed or
/// pasted text past it is cut): the one way the app makes a text box, so that no box can be
/// made to lay out megabytes after every keystroke.
pub fn line_edit(text: &mut String) -> egui::TextEdit<'_> {
    egui::TextEdit::singleline(text).char_limit(limits::TEXT_BOX_CHARS.max as usize)
}

/// Colour of error text.
pub fn error_color(ui: &Ui) -> egui::Color32 {
    ui.visuals().error_fg_color
}

/// The width of a number box: at most 110 points, less in a narrow panel (what follows in
/// the row wraps).
pub fn box_width(ui: &Ui) -> f32 {
    (ui.available_width() - 60.0).clamp(40.0, 110.0)
}

/// A box for a count, read as the command line reads it ([`CountLimit::parse`]: 1000, 1e6,
/// 10^6, 1_000_000): a valid count is taken as it is typed; a refused one stays in the box
/// with the refusal under it (the last valid value stays in use) until it is corrected or
/// the value is changed elsewhere (a slider, a key). Nothing is clamped. Returns the
/// refusal, for the caller to show under the box's row ([`refusal`]).
pub fn count_box(
    ui: &mut Ui,
    label: &str,
    value: &mut u64,
    limit: &CountLimit,
    hint: &str,
) -> Option<String> {
    let width = box_width(ui);
    count_box_of_width(ui, label, value, limit, hint, width)
}

/// [`count_box`] with a box `width` points wide (a row of small counts).
pub fn count_box_of_width(
    ui: &mut Ui,
    label: &str,
    value: &mut u64,
    limit: &CountLimit,
    hint: &str,
    width: f32,
) -> Option<String> {
    parsed_box(
        ui,
        (label, hint, width),
        value,
        |t| limit.parse(t),
        ToString::to_string,
    )
}

/// [`count_box_of_width`] for a count held in a narrower type (bins as usize, reuse counts
/// as u32): the count typed is taken when it fits the type, which every limit it is used
/// with does.
pub fn count_box_as<T>(
    ui: &mut Ui,
    (label, hint, width): (&str, &str, f32),
    value: &mut T,
    limit: &CountLimit,
) -> Option<String>
where
    T: Copy + TryInto<u64> + TryFrom<u64>,
{
    let mut wide: u64 = (*value).try_into().unwrap_or(u64::MAX);
    let refused = count_box_of_width(ui, label, &mut wide, limit, hint, width);
    if let Ok(v) = T::try_from(wide) {
        *value = v;
    }
    refused
}

/// A box for a real quantity (seconds, the confidence cap, the defensive share), read as the
/// command line reads it ([`RealLimit::parse`]) and kept as [`count_box`] keeps a count.
/// Returns the refusal.
pub fn real_box(
    ui: &mut Ui,
    label: &str,
    value: &mut f64,
    limit: &RealLimit,
    hint: &str,
    width: f32,
) -> Option<String> {
    parsed_box(
        ui,
        (label, hint, width),
        value,
        |t| limit.parse(t),
        ToString::to_string,
    )
}

/// A box for a real quantity that may be left empty (`None`: the question is not asked),
/// as the command line's optional flags (`--budget`, `--target-error`); text in it is read
/// and kept as [`real_box`] reads and keeps it. Returns the refusal.
pub fn optional_real_box(
    ui: &mut Ui,
    (label, hint, width): (&str, &str, f32),
    value: &mut Option<f64>,
    limit: &RealLimit,
) -> Option<String> {
    parsed_box(
        ui,
        (label, hint, width),
        value,
        |t| {
            if t.trim().is_empty() {
                Ok(None)
            } else {
                limit.parse(t).map(Some)
            }
        },
        |v| v.map(|v| v.to_string()).unwrap_or_default(),
    )
}

/// The box of [`count_box`] and [`real_box`]: (label, hint, width); `parse` reads its text.
fn parsed_box<T, E: std::fmt::Display>(
    ui: &mut Ui,
    (label, hint, width): (&str, &str, f32),
    value: &mut T,
    parse: impl Fn(&str) -> Result<T, E>,
    show: impl Fn(&T) -> String,
) -> Option<String>
where
    T: Copy + PartialEq + Send + Sync + 'static,
{
    let id = ui.make_persistent_id(("number box", label));
    // (text being edited, the value it was typed over)
    let stored: Option<(String, T)> = ui.data(|d| d.get_temp(id));
    let mut text = match stored {
        Some((t, base)) if base == *value => t,
        _ => show(value),
    };
    let label_id = ui.label(label).id;
    let r = ui
        .add(line_edit(&mut text).desired_width(width))
        .labelled_by(label_id)
        .on_hover_text(hint);
    let parsed = parse(&text);
    if r.changed()
        && let Ok(v) = parsed
    {
        *value = v;
    }
    let keep = r.has_focus() || parsed.as_ref().map_or(true, |v| v != value);
    ui.data_mut(|d| {
        if keep {
            d.insert_temp(id, (text, *value));
        } else {
            d.remove::<(String, T)>(id);
        }
    });
    parsed.err().map(|e| e.to_string())
}

/// A refusal under the control it is about, wrapped to the panel's width.
pub fn refusal(ui: &mut Ui, message: Option<String>) {
    if let Some(e) = message {
        ui.add(egui::Label::new(RichText::new(e).color(error_color(ui)).small()).wrap());
    }
}

/// log10 axis labels: a grid mark at k shows 10^k.
pub fn log_label(mark: egui_plot::GridMark, _range: &std::ops::RangeInclusive<f64>) -> String {
    let k = mark.value;
    if (k - k.round()).abs() < 1e-9 {
        format!("1e{}", k.round() as i64)
    } else {
        let v = 10f64.powf(k);
        if (1e-2..1e4).contains(&v) {
            format!("{v:.3}")
        } else {
            format!("{v:.2e}")
        }
    }
}
