//! Plots, legends and tables laid out in the room there is, and the record of what was drawn
//! where in each frame.
//!
//! Legends sit in a row above their plot ([`plot_with_legend`]), never inside it, so they
//! cannot cover data at any window size; every plot drawn through it records its screen
//! rectangle and its legend's ([`frame_plots`]) for the layout tests.

use egui::{Color32, Id, Rect, RichText, Stroke, Ui};
use egui_plot::{Plot, PlotResponse, PlotUi};

/// How a legend entry's line is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Swatch {
    Solid,
    Dashed,
    Dotted,
    /// A filled square (bars, points).
    Block,
}

/// One entry of a legend.
#[derive(Debug, Clone)]
pub struct LegendEntry {
    pub name: String,
    pub colour: Color32,
    pub swatch: Swatch,
}

impl LegendEntry {
    pub fn new(name: impl Into<String>, colour: Color32, swatch: Swatch) -> LegendEntry {
        LegendEntry {
            name: name.into(),
            colour,
            swatch,
        }
    }
}

/// Where a plot and its legend were drawn this frame (screen points).
#[derive(Debug, Clone, PartialEq)]
pub struct PlotPlacement {
    pub name: String,
    pub plot: Rect,
    pub legend: Option<Rect>,
    /// The plot's y range (its bounds this frame; None when not recorded by the helper).
    pub y_range: Option<(f64, f64)>,
}

/// What the views drew this frame, for "save plot" and the layout tests: the plots, the
/// tables (grids of numbers) and the choices of every pick row ([`pick_one`]).
#[derive(Debug, Clone, Default)]
pub struct FrameLayout {
    pub plots: Vec<PlotPlacement>,
    pub tables: Vec<(String, Rect)>,
    pub picks: Vec<Vec<String>>,
    /// The viewports of the vertical scroll areas ([`scroll_down`]): what they cut at
    /// their top and bottom is a scroll away.
    pub scrolls: Vec<Rect>,
}

fn registry_id() -> Id {
    Id::unique("ris-lab layout of this frame")
}

/// Forgets the plots of the previous frame (the app calls it before drawing).
pub fn begin_frame(ctx: &egui::Context) {
    ctx.data_mut(|d| d.insert_temp(registry_id(), FrameLayout::default()));
}

/// Adds to the frame's layout what `ui` drew (nothing for a sizing pass, see [`measure`]).
fn record(ui: &Ui, add: impl FnOnce(&mut FrameLayout)) {
    if !ui.is_visible() || ui.is_sizing_pass() {
        return;
    }
    ui.ctx()
        .data_mut(|d| add(d.get_temp_mut_or_default::<FrameLayout>(registry_id())));
}

/// Records a plot drawn this frame (for the layout tests and "save plot").
pub fn record_plot(ui: &Ui, name: &str, plot: Rect, legend: Option<Rect>) {
    let p = PlotPlacement {
        name: name.to_string(),
        plot,
        legend,
        y_range: None,
    };
    record(ui, |l| l.plots.push(p));
}

/// Records a table drawn this frame (for the layout tests).
pub fn record_table(ui: &Ui, name: &str, rect: Rect) {
    record(ui, |l| l.tables.push((name.to_string(), rect)));
}

/// What was drawn in the last frame, in drawing order.
pub fn frame_layout(ctx: &egui::Context) -> FrameLayout {
    ctx.data(|d| d.get_temp::<FrameLayout>(registry_id()))
        .unwrap_or_default()
}

/// The plots drawn in the last frame, in drawing order.
pub fn frame_plots(ctx: &egui::Context) -> Vec<PlotPlacement> {
    frame_layout(ctx).plots
}

/// Draws a legend as a wrapped row of swatches and names; returns its rectangle (None
/// when there are no entries).
pub fn legend_row(ui: &mut Ui, entries: &[LegendEntry]) -> Option<Rect> {
    if entries.is_empty() {
        return None;
    }
    let r = ui.horizontal_wrapped(|ui| {
        ui.spacing_mut().item_spacing.x = 4.0;
        let h = ui.text_style_height(&egui::TextStyle::Small);
        let font = egui::TextStyle::Small.resolve(ui.style());
        let text_colour = ui.visuals().text_color();
        for (k, e) in entries.iter().enumerate() {
            // Swatch, name and the space after them are one widget, so that a row wraps
            // between entries only and never passes its right edge.
            let galley = ui
                .painter()
                .layout_no_wrap(e.name.clone(), font.clone(), text_colour);
            let gap = ui.spacing().item_spacing.x;
            let after = if k + 1 < entries.len() { 8.0 } else { 0.0 };
            let size = egui::vec2(
                2.0 * h + gap + galley.size().x + after,
                h.max(galley.size().y),
            );
            let (rect, _) = ui.allocate_exact_size(size, egui::Sense::hover());
            let swatch = egui::Rect::from_min_size(rect.min, egui::vec2(2.0 * h, rect.height()));
            let p = ui.painter();
            let y = swatch.center().y;
            let stroke = Stroke::new(2.0, e.colour);
            let ends = [egui::pos2(swatch.left(), y), egui::pos2(swatch.right(), y)];
            match e.swatch {
                Swatch::Solid => {
                    p.line_segment(ends, stroke);
                }
                Swatch::Dashed => {
                    p.extend(egui::Shape::dashed_line(&ends, stroke, 5.0, 3.0));
                }
                Swatch::Dotted => {
                    p.extend(egui::Shape::dashed_line(&ends, stroke, 1.5, 2.5));
                }
                Swatch::Block => {
                    p.rect_filled(swatch.shrink2(egui::vec2(h * 0.5, h * 0.15)), 1.0, e.colour);
                }
            }
            let text_pos = egui::pos2(
                swatch.right() + gap,
                rect.center().y - galley.size().y / 2.0,
            );
            p.galley(text_pos, galley, text_colour);
        }
    });
    Some(r.response.rect)
}

/// Draws `entries` as a legend row above `plot` (whose own legend must be off), then the
/// plot, `height` tall in all (legend included; None: the room left); records both
/// rectangles under `name`.
pub fn plot_with_legend<'a, R>(
    ui: &mut Ui,
    name: &str,
    plot: Plot<'a>,
    height: Option<f32>,
    entries: &[LegendEntry],
    add: impl FnOnce(&mut PlotUi<'a>) -> R + 'a,
) -> PlotResponse<R> {
    labelled_plot(ui, name, (plot, None), height, entries, add)
}

/// [`plot_with_legend`] with a y-axis label, `long` or, when the plot is too short for it,
/// `short` (a y label longer than its plot runs onto what is above it).
pub fn plot_with_y_label<'a, R>(
    ui: &mut Ui,
    name: &str,
    plot: Plot<'a>,
    (long, short): (&'a str, &'a str),
    height: Option<f32>,
    entries: &[LegendEntry],
    add: impl FnOnce(&mut PlotUi<'a>) -> R + 'a,
) -> PlotResponse<R> {
    labelled_plot(ui, name, (plot, Some((long, short))), height, entries, add)
}

fn labelled_plot<'a, R>(
    ui: &mut Ui,
    name: &str,
    (plot, y_label): (Plot<'a>, Option<(&'a str, &'a str)>),
    height: Option<f32>,
    entries: &[LegendEntry],
    add: impl FnOnce(&mut PlotUi<'a>) -> R + 'a,
) -> PlotResponse<R> {
    let top = ui.cursor().min.y;
    let total = height.unwrap_or_else(|| ui.available_height());
    // Short of room (a projector's zoom in a small window), the legend folds into one line
    // that shows it on hover, rather than squeezing the plot.
    let full = measure(ui, |ui| {
        legend_row(ui, entries);
    })
    .y;
    let legend = if total - full >= FOLDED_LEGEND_MIN_PLOT_HEIGHT || entries.is_empty() {
        legend_row(ui, entries)
    } else {
        let r = ui
            .label(RichText::new("legend (hover)").small().underline())
            .on_hover_ui(|ui| {
                legend_row(ui, entries);
            });
        Some(r.rect)
    };
    let used = ui.cursor().min.y - top;
    let plot_h = (total - used).max(MIN_PLOT_HEIGHT);
    let plot = match y_label {
        // The x axis and its label take about three lines of the height.
        Some((long, short)) => {
            let room = plot_h - 3.0 * ui.text_style_height(&egui::TextStyle::Body);
            let fits = |label: &str| text_width(ui, label) <= room;
            // Too short even for the short label: the plot's name (its legend, its pick)
            // says what it shows.
            let label = [long, short].into_iter().find(|l| fits(l)).unwrap_or("");
            plot.y_axis_label(label)
        }
        None => plot,
    };
    // A tick label is centred on its tick: the last one of the x axis needs room past the
    // plot's right edge, or it is cut.
    let width = (ui.available_width() - X_TICK_MARGIN).max(MIN_PLOT_WIDTH);
    let resp = plot.height(plot_h).width(width).show(ui, add);
    let (lo, hi) = (resp.transform.bounds().min(), resp.transform.bounds().max());
    let p = PlotPlacement {
        name: name.to_string(),
        plot: resp.response.rect,
        legend,
        y_range: Some((lo[1], hi[1])),
    };
    record(ui, |l| l.plots.push(p));
    resp
}

/// Below this height left for a plot under its full legend, the legend folds into a line.
const FOLDED_LEGEND_MIN_PLOT_HEIGHT: f32 = 110.0;

/// Room left right of a plot for the half of its last x tick label that passes its edge.
pub const X_TICK_MARGIN: f32 = 18.0;

/// The width of `text` in the body font.
pub fn text_width(ui: &Ui, text: &str) -> f32 {
    let font = egui::TextStyle::Body.resolve(ui.style());
    ui.painter()
        .layout_no_wrap(text.to_string(), font, Color32::PLACEHOLDER)
        .size()
        .x
}

/// A row of `names` to pick one plot (or table) from, when the room is short for all;
/// returns the one picked (remembered under `id`).
pub fn pick_one(ui: &mut Ui, id: &str, names: &[&str]) -> usize {
    let id = Id::unique(id);
    let mut k: usize = ui.data(|d| d.get_temp(id)).unwrap_or(0);
    ui.horizontal_wrapped(|ui| {
        ui.label("show:");
        for (i, name) in names.iter().enumerate() {
            ui.selectable_value(&mut k, i, *name);
        }
    });
    ui.data_mut(|d| d.insert_temp(id, k));
    record(ui, |l| {
        l.picks.push(names.iter().map(|n| n.to_string()).collect())
    });
    k.min(names.len().saturating_sub(1))
}

/// The size `add` takes at the width left in `ui`, measured in an invisible sizing pass
/// (nothing is drawn, nothing reacts): to choose a layout before drawing it.
pub fn measure(ui: &mut Ui, add: impl FnOnce(&mut Ui)) -> egui::Vec2 {
    let room = Rect::from_min_size(ui.cursor().min, egui::vec2(ui.available_width(), 100_000.0));
    let mut child = ui.new_child(
        egui::UiBuilder::new()
            .max_rect(room)
            .layout(egui::Layout::top_down(egui::Align::Min))
            .invisible()
            .sizing_pass(),
    );
    add(&mut child);
    child.min_rect().size()
}

/// Text and tables in the height left in `ui`, scrolling down when they need more (never
/// sideways: what they hold must wrap or stack at the width they have); the viewport is
/// recorded for the layout tests.
pub fn scroll_down<R>(ui: &mut Ui, id: &str, add: impl FnOnce(&mut Ui) -> R) -> R {
    let out = egui::ScrollArea::vertical()
        .id_salt(id)
        .max_height(ui.available_height())
        // Never taller than the room (egui's least scrolled height is 64 points).
        .min_scrolled_height(ui.available_height().min(64.0))
        .auto_shrink([false, true])
        .show(ui, add);
    let viewport = out.inner_rect;
    record(ui, |l| l.scrolls.push(viewport));
    out.inner
}

/// A table that fits the width it has: its columns in as many stacked grids as the width
/// needs (never cut at the side, never scrolled sideways), each grid led by the first column,
/// which names the rows; recorded under `name`. `head` holds each column's name and hover
/// text (empty: none); every row has a cell per column.
pub fn fitted_table(ui: &mut Ui, name: &str, head: &[(&str, &str)], rows: &[Vec<RichText>]) {
    let width = |ui: &Ui, t: &RichText| {
        egui::WidgetText::from(t.clone())
            .into_galley(
                ui,
                Some(egui::TextWrapMode::Extend),
                f32::INFINITY,
                egui::TextStyle::Body,
            )
            .size()
            .x
    };
    // A grid's column is at least as wide as a control.
    let least = ui.spacing().interact_size.x;
    let widths: Vec<f32> = (0..head.len())
        .map(|c| {
            rows.iter()
                .filter_map(|r| r.get(c))
                .map(|t| width(ui, t))
                .fold(width(ui, &RichText::new(head[c].0).strong()), f32::max)
                .max(least)
        })
        .collect();
    let gap = ui.spacing().item_spacing.x;
    let room = ui.available_width();
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut group: Vec<usize> = Vec::new();
    let mut used = widths.first().copied().unwrap_or(0.0);
    for (c, w) in widths.iter().enumerate().skip(1) {
        if !group.is_empty() && used + gap + w > room {
            groups.push(std::mem::take(&mut group));
            used = widths[0];
        }
        group.push(c);
        used += gap + w;
    }
    if !group.is_empty() || groups.is_empty() {
        groups.push(group);
    }
    let r = ui.scope(|ui| {
        for (g, cols) in groups.iter().enumerate() {
            let cols: Vec<usize> = std::iter::once(0).chain(cols.iter().copied()).collect();
            egui::Grid::new((name, g)).striped(true).show(ui, |ui| {
                for &c in &cols {
                    let l = ui.label(RichText::new(head[c].0).strong());
                    if !head[c].1.is_empty() {
                        l.on_hover_text(head[c].1);
                    }
                }
                ui.end_row();
                for row in rows {
                    for &c in &cols {
                        ui.label(row.get(c).cloned().unwrap_or_default());
                    }
                    ui.end_row();
                }
            });
        }
    });
    record_table(ui, name, r.response.rect);
}

/// The least height a plot is given (below it, axes and labels leave no room for data).
pub const MIN_PLOT_HEIGHT: f32 = 60.0;

/// The least width a plot is given.
pub const MIN_PLOT_WIDTH: f32 = 140.0;
