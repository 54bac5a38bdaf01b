//! The one palette of the app, keyed by what a colour means, and the legend every plot
//! draws outside its data.
//!
//! Colours come from the Okabe–Ito palette (distinguishable with the common forms of colour
//! blindness) and are mid-luminance, so that 2-pixel lines read on the light and on the dark
//! theme alike. A meaning has one colour everywhere: `is` is the same blue in Integrate,
//! Trade-off and Scene, an exact density is vermillion in Distribution and in the Explainer.
//! The one exception is Figure 1, whose M curves keep the paper's colours
//! ([`figure1_m_colour`]), because the figure is compared with the paper.
//!
//! Legends sit in a row above their plot ([`plot_with_legend`]), never inside it, so they
//! cannot cover data at any window size; every plot drawn through it records its screen
//! rectangle and its legend's ([`frame_plots`]) for the layout tests.

use egui::{Color32, Id, Rect, RichText, Stroke, Ui};
use egui_plot::{Plot, PlotResponse, PlotUi};

use crate::core::estimators::Estimator;
use crate::core::scene::SceneMethod;

/// Okabe–Ito orange.
pub const ORANGE: Color32 = Color32::from_rgb(0xe6, 0x9f, 0x00);
/// Okabe–Ito sky blue.
pub const SKY_BLUE: Color32 = Color32::from_rgb(0x56, 0xb4, 0xe9);
/// Okabe–Ito bluish green.
pub const BLUISH_GREEN: Color32 = Color32::from_rgb(0x00, 0x9e, 0x73);
/// Okabe–Ito blue.
pub const BLUE: Color32 = Color32::from_rgb(0x00, 0x72, 0xb2);
/// Okabe–Ito vermillion.
pub const VERMILLION: Color32 = Color32::from_rgb(0xd5, 0x5e, 0x00);
/// Okabe–Ito reddish purple.
pub const REDDISH_PURPLE: Color32 = Color32::from_rgb(0xcc, 0x79, 0xa7);
/// Okabe–Ito yellow darkened to mid luminance (the palette's own #f0e442 does not read on
/// the light theme).
pub const OLIVE_YELLOW: Color32 = Color32::from_rgb(0xa0, 0x9a, 0x00);
/// A neutral grey (Okabe–Ito's black does not read on the dark theme).
pub const GREY: Color32 = Color32::from_rgb(0x99, 0x99, 0x99);
/// A darker grey, for what stays in the background.
pub const DARK_GREY: Color32 = Color32::from_rgb(0x7a, 0x7a, 0x7a);

/// Uniform Monte Carlo.
pub const UNIFORM: Color32 = GREY;
/// Importance sampling.
pub const IS: Color32 = BLUE;
/// Resampled importance sampling (batch).
pub const RIS: Color32 = ORANGE;
/// RIS through a streaming reservoir.
pub const STREAMING_RIS: Color32 = BLUISH_GREEN;
/// ReSTIR (spatiotemporal reservoir reuse).
pub const RESTIR: Color32 = REDDISH_PURPLE;
/// Guided sampling (the scene's learned proposal).
pub const GUIDED: Color32 = OLIVE_YELLOW;

/// The target g/∫g (the M = ∞ density).
pub const TARGET: Color32 = SKY_BLUE;
/// The proposal density p.
pub const PROPOSAL: Color32 = DARK_GREY;
/// Histograms of resampled outputs (what SIR produced).
pub const HISTOGRAM: Color32 = ORANGE;
/// Exact values: the exact finite-M density, the exact integral, the scene's reference.
pub const EXACT: Color32 = VERMILLION;
/// Kernel density estimates.
pub const KDE: Color32 = BLUISH_GREEN;
/// The scene's receiver and its exact reference radiance (drawn on the receiver's colour;
/// the scene's plots hold the estimators' colours and the selected point's vermillion).
pub const REFERENCE: Color32 = SKY_BLUE;
/// The scene's occluders.
pub const OCCLUDER: Color32 = DARK_GREY;
/// The integrand f (when it differs from g).
pub const INTEGRAND: Color32 = REDDISH_PURPLE;
/// The candidates of a draw (the explainer's stems).
pub const CANDIDATE: Color32 = BLUE;
/// The selected candidate (and the bin it falls into, the chosen receiver point).
pub const SELECTED: Color32 = VERMILLION;
/// The candidate a streaming reservoir just received.
pub const NEWCOMER: Color32 = BLUISH_GREEN;

/// The colour of an estimator, the same in every plot and table.
pub fn estimator_colour(e: Estimator) -> Color32 {
    match e {
        Estimator::Uniform => UNIFORM,
        Estimator::Is => IS,
        Estimator::Ris => RIS,
        Estimator::StreamingRis => STREAMING_RIS,
    }
}

/// The colour of a scene method: the 1-D estimators' colours for IS and RIS, its own for
/// guided sampling and ReSTIR.
pub fn scene_method_colour(m: SceneMethod) -> Color32 {
    match m {
        SceneMethod::Is => IS,
        SceneMethod::Ris => RIS,
        SceneMethod::StreamingRis => STREAMING_RIS,
        SceneMethod::Guided => GUIDED,
        SceneMethod::Restir => RESTIR,
    }
}

/// Figure 1's M curves in the paper's colours: M = 1 orange, M = 2 red, M = 8 purple (then
/// green, blue, brown, cycling), by position in the figure's list of M.
pub fn figure1_m_colour(index: usize) -> Color32 {
    const C: [Color32; 6] = [
        Color32::from_rgb(0xf0, 0x8c, 0x00),
        Color32::from_rgb(0xd6, 0x1f, 0x1f),
        Color32::from_rgb(0x8e, 0x3c, 0xc8),
        Color32::from_rgb(0x1f, 0x8f, 0x4f),
        Color32::from_rgb(0x1f, 0x6f, 0xd6),
        Color32::from_rgb(0x8c, 0x6d, 0x31),
    ];
    C[index % C.len()]
}

/// Marks that are not data (the M = ∞ curve of Figure 1, predicted and measured optima): the
/// text colour, black on light backgrounds and near-white on dark ones.
pub fn foreground(ui: &Ui) -> Color32 {
    if ui.visuals().dark_mode {
        Color32::from_gray(235)
    } else {
        Color32::BLACK
    }
}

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
}

fn registry_id() -> Id {
    Id::unique("ris-lab plots of this frame")
}

/// Forgets the plots of the previous frame (the app calls it before drawing).
pub fn begin_frame(ctx: &egui::Context) {
    ctx.data_mut(|d| d.insert_temp(registry_id(), Vec::<PlotPlacement>::new()));
}

/// Records a plot drawn this frame (for the layout tests and "save plot").
pub fn record_plot(ui: &Ui, name: &str, plot: Rect, legend: Option<Rect>) {
    let p = PlotPlacement {
        name: name.to_string(),
        plot,
        legend,
    };
    ui.ctx().data_mut(|d| {
        d.get_temp_mut_or_default::<Vec<PlotPlacement>>(registry_id())
            .push(p)
    });
}

/// The plots drawn in the last frame, in drawing order.
pub fn frame_plots(ctx: &egui::Context) -> Vec<PlotPlacement> {
    ctx.data(|d| d.get_temp::<Vec<PlotPlacement>>(registry_id()))
        .unwrap_or_default()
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
        for e in entries {
            // Swatch and name are one widget, so that a row wraps between entries only.
            let galley = ui
                .painter()
                .layout_no_wrap(e.name.clone(), font.clone(), text_colour);
            let gap = ui.spacing().item_spacing.x;
            let size = egui::vec2(2.0 * h + gap + galley.size().x, h.max(galley.size().y));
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
            ui.add_space(8.0);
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
    let top = ui.cursor().min.y;
    let legend = legend_row(ui, entries);
    let used = ui.cursor().min.y - top;
    let total = height.unwrap_or_else(|| ui.available_height() + used);
    let plot_h = (total - used).max(MIN_PLOT_HEIGHT);
    let resp = plot.height(plot_h).show(ui, add);
    record_plot(ui, name, resp.response.rect, legend);
    resp
}

/// Below this window height (in points: a projector's zoom) captions shrink to one line
/// (the whole text on hover) and views show one plot at a time.
pub const COMPACT_HEIGHT: f32 = 560.0;

/// Whether the window is short of height (see [`COMPACT_HEIGHT`]).
pub fn compact(ui: &Ui) -> bool {
    ui.ctx().content_rect().height() < COMPACT_HEIGHT
}

/// A caption: in full, or in a short window one truncated line with the whole text on hover.
pub fn caption(ui: &mut Ui, text: impl Into<egui::WidgetText>) {
    if compact(ui) {
        ui.add(egui::Label::new(text).truncate());
    } else {
        ui.label(text);
    }
}

/// Pieces of text (formulas, `name = value` pairs) that must not be broken inside: the row
/// wraps between them.
pub fn unbroken(ui: &mut Ui, pieces: &[String]) {
    ui.horizontal_wrapped(|ui| {
        ui.spacing_mut().item_spacing.x = 0.0;
        for p in pieces {
            ui.add(
                egui::Label::new(RichText::new(p).monospace())
                    .wrap_mode(egui::TextWrapMode::Extend),
            );
        }
    });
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
    k.min(names.len().saturating_sub(1))
}

/// The least height a plot is given (below it, axes and labels leave no room for data).
pub const MIN_PLOT_HEIGHT: f32 = 60.0;

#[cfg(test)]
mod tests {
    use super::*;

    fn distinct(name: &str, cs: &[Color32]) {
        for (i, a) in cs.iter().enumerate() {
            for b in &cs[i + 1..] {
                // At least a clear step in one channel, not just a rounding difference.
                let d = a
                    .to_array()
                    .iter()
                    .zip(b.to_array())
                    .map(|(x, y)| (i32::from(*x) - i32::from(y)).abs())
                    .max()
                    .unwrap_or(0);
                assert!(d >= 40, "{name}: {a:?} and {b:?} are too close");
            }
        }
    }

    #[test]
    fn estimators_have_distinct_colours() {
        let mut cs: Vec<Color32> = Estimator::ALL
            .iter()
            .map(|e| estimator_colour(*e))
            .collect();
        cs.extend([GUIDED, RESTIR]);
        distinct("estimators", &cs);
        let scene: Vec<Color32> = SceneMethod::ALL.map(scene_method_colour).to_vec();
        distinct("scene methods", &scene);
    }

    #[test]
    fn the_colours_of_one_plot_are_distinct() {
        distinct(
            "distribution",
            &[TARGET, PROPOSAL, HISTOGRAM, EXACT, KDE, INTEGRAND],
        );
        distinct(
            "explainer stems",
            &[TARGET, PROPOSAL, CANDIDATE, SELECTED, NEWCOMER],
        );
        distinct(
            "explainer histogram",
            &[TARGET, PROPOSAL, HISTOGRAM, SELECTED],
        );
        distinct("explainer estimate", &[RIS, STREAMING_RIS, EXACT]);
        distinct(
            "scene radiance",
            &[IS, RIS, STREAMING_RIS, GUIDED, RESTIR, REFERENCE, SELECTED],
        );
        distinct(
            "figure 1",
            &(0..6).map(figure1_m_colour).collect::<Vec<_>>(),
        );
    }

    /// Every colour of the app comes from this file: no literal RGB colour and no named
    /// egui colour elsewhere in src/app (the scene's power gradient and grey levels are
    /// computed from data, not literals).
    #[test]
    fn colours_are_named_only_here() {
        fn walk(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
            for e in std::fs::read_dir(dir).unwrap().flatten() {
                let p = e.path();
                if p.is_dir() {
                    walk(&p, out);
                } else if p.extension().is_some_and(|x| x == "rs") {
                    out.push(p);
                }
            }
        }
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src/app");
        let mut files = Vec::new();
        walk(&root, &mut files);
        assert!(files.len() > 10);
        let forbidden = [
            "from_rgb(0x",
            "Color32::RED",
            "Color32::GREEN",
            "Color32::BLUE",
            "Color32::YELLOW",
            "Color32::LIGHT_BLUE",
            "Color32::ORANGE",
        ];
        for f in files.iter().filter(|f| !f.ends_with("style.rs")) {
            let text = std::fs::read_to_string(f).unwrap();
            for w in forbidden {
                assert!(
                    !text.contains(w),
                    "{}: `{w}`: take the colour from app::style",
                    f.display()
                );
            }
        }
    }

    #[test]
    fn colours_are_mid_luminance_for_both_themes() {
        // Neither near white (lost on the light theme) nor near black (lost on the dark).
        let all = [
            UNIFORM,
            IS,
            RIS,
            STREAMING_RIS,
            RESTIR,
            TARGET,
            PROPOSAL,
            HISTOGRAM,
            EXACT,
            REFERENCE,
            KDE,
            INTEGRAND,
            CANDIDATE,
            SELECTED,
            NEWCOMER,
        ];
        for c in all {
            let [r, g, b, _] = c.to_array();
            let l = 0.2126 * f64::from(r) + 0.7152 * f64::from(g) + 0.0722 * f64::from(b);
            assert!((60.0..=200.0).contains(&l), "{c:?}: luminance {l:.0}");
        }
    }
}
