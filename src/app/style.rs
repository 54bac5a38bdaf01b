//! The one palette of the app, keyed by what a colour means, its text sizes, and the lines
//! of text every view echoes (captions, user text cut to the room, wrapped messages).
//!
//! Colours come from the Okabe–Ito palette (distinguishable with the common forms of colour
//! blindness) and are mid-luminance, so that 2-pixel lines read on the light and on the dark
//! theme alike. A meaning has one colour everywhere: `is` is the same blue in Integrate,
//! Trade-off and Scene, an exact density is vermillion in Distribution and in the Explainer.
//! The one exception is Figure 1, whose M curves keep the paper's colours
//! ([`figure1_m_colour`]), because the figure is compared with the paper.
//!
//! How plots, legends and tables are laid out in the room there is, and the record of where
//! they went, is [`layout`]'s (re-exported here: one `style` for the views to use).

mod layout;

use egui::{Color32, RichText, Ui};

pub use layout::{
    FrameLayout, LegendEntry, MIN_PLOT_HEIGHT, MIN_PLOT_WIDTH, PlotPlacement, Swatch,
    X_TICK_MARGIN, begin_frame, fitted_table, frame_layout, frame_plots, legend_row, measure,
    pick_one, plot_with_legend, plot_with_y_label, record_plot, record_table, scroll_down,
    text_width,
};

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
/// A mid-luminance violet, outside Okabe–Ito (whose eight colours are taken): of a search over
/// RGB at relative luminance 0.14–0.40, the colour farthest from the scene's others (and the
/// estimators') under normal vision, protanopia, deuteranopia and tritanopia, at CIEDE2000
/// ≥ 11.9 from each (the palette test's simulation).
pub const VIOLET: Color32 = Color32::from_rgb(0x87, 0x78, 0xff);
/// A neutral grey (Okabe–Ito's black does not read on the dark theme).
pub const GREY: Color32 = Color32::from_rgb(0x99, 0x99, 0x99);
/// A darker grey, for what stays in the background.
pub const DARK_GREY: Color32 = Color32::from_rgb(0x66, 0x66, 0x66);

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
pub const GUIDED: Color32 = VIOLET;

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

/// The smallest text the app draws, in points (a pixel at zoom 1): egui's small style
/// (9 points) cannot be read on a projector.
pub const MIN_TEXT_SIZE: f32 = 11.0;

/// Gives both themes the app's text sizes: the small style at [`MIN_TEXT_SIZE`].
pub fn install(ctx: &egui::Context) {
    ctx.all_styles_mut(|s| {
        s.text_styles.insert(
            egui::TextStyle::Small,
            egui::FontId::proportional(MIN_TEXT_SIZE),
        );
    });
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

/// Characters of one line of user text laid out at most: more than the widest window shows
/// in one line, so that a 10⁴-character expression costs a frame no more than a short one.
pub const LINE_CHARS: usize = 300;

/// Characters of user text a tooltip shows at most (some thirty lines).
pub const TOOLTIP_CHARS: usize = 2000;

/// `text` cut after `max` characters, with `…` and the length when cut (None: it fits).
fn cut(text: &str, max: usize) -> Option<String> {
    let (at, _) = text.char_indices().nth(max)?;
    Some(format!(
        "{}… ({} characters)",
        &text[..at],
        text.chars().count()
    ))
}

/// One line of user text (an expression, a problem written out): never wider than the room
/// there is — cut with an ellipsis where it meets the edge — with the whole text on hover
/// (up to [`TOOLTIP_CHARS`] characters). The one routine for echoing user text in a
/// header or a message line; the command line's echoes use [`crate::core::text::shorten`].
pub fn elided_line(ui: &mut Ui, text: &str, monospace: bool) -> egui::Response {
    let style = |t: String| {
        let t = RichText::new(t);
        if monospace { t.monospace() } else { t }
    };
    match cut(text, LINE_CHARS) {
        // Short enough to lay out whole: egui elides it to the width, whole on hover.
        None => ui.add(egui::Label::new(style(text.to_string())).truncate()),
        Some(line) => ui
            .add(
                egui::Label::new(style(line))
                    .truncate()
                    .show_tooltip_when_elided(false),
            )
            .on_hover_ui(|ui| {
                let whole = cut(text, TOOLTIP_CHARS).unwrap_or_else(|| text.to_string());
                ui.add(egui::Label::new(style(whole)).wrap());
            }),
    }
}

/// A message (a warning, an error) wrapped to the width there is in at most `rows` rows, cut
/// with an ellipsis beyond them, the whole message on hover: long warnings wrap instead of
/// running off the window, and never take the plots' height.
pub fn wrapped_rows(ui: &mut Ui, text: &str, color: Color32, rows: usize) -> egui::Response {
    let shown = cut(text, LINE_CHARS * rows).unwrap_or_else(|| text.to_string());
    let mut job = egui::text::LayoutJob::simple(
        shown,
        egui::TextStyle::Body.resolve(ui.style()),
        color,
        ui.available_width(),
    );
    job.wrap.max_rows = rows;
    job.wrap.overflow_character = Some('…');
    let galley = ui.fonts_mut(|f| f.layout_job(job));
    let elided = galley.elided || text.chars().count() > LINE_CHARS * rows;
    let r = ui.add(egui::Label::new(galley));
    if elided {
        r.on_hover_ui(|ui| {
            let whole = cut(text, TOOLTIP_CHARS).unwrap_or_else(|| text.to_string());
            ui.add(egui::Label::new(whole).wrap());
        })
    } else {
        r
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

    /// The groups of colours that meet on one plot (one per view), each of which must stay
    /// distinguishable; figure 1 keeps the paper's colours and is checked apart.
    fn plot_groups() -> Vec<(&'static str, Vec<(&'static str, Color32)>)> {
        let mut estimators: Vec<(&'static str, Color32)> = Estimator::ALL
            .iter()
            .map(|e| (e.name(), estimator_colour(*e)))
            .collect();
        estimators.extend([("guided", GUIDED), ("restir", RESTIR)]);
        vec![
            ("estimators", estimators),
            (
                "distribution",
                vec![
                    ("target", TARGET),
                    ("proposal", PROPOSAL),
                    ("histogram", HISTOGRAM),
                    ("exact", EXACT),
                    ("kde", KDE),
                    ("integrand", INTEGRAND),
                ],
            ),
            (
                "explainer stems",
                vec![
                    ("target", TARGET),
                    ("proposal", PROPOSAL),
                    ("candidate", CANDIDATE),
                    ("selected", SELECTED),
                    ("newcomer", NEWCOMER),
                ],
            ),
            (
                "explainer histogram",
                vec![
                    ("target", TARGET),
                    ("proposal", PROPOSAL),
                    ("histogram", HISTOGRAM),
                    ("selected", SELECTED),
                ],
            ),
            (
                "explainer estimate",
                vec![
                    ("ris", RIS),
                    ("streaming-ris", STREAMING_RIS),
                    ("exact", EXACT),
                ],
            ),
            (
                "scene radiance",
                vec![
                    ("is", IS),
                    ("ris", RIS),
                    ("streaming-ris", STREAMING_RIS),
                    ("guided", GUIDED),
                    ("restir", RESTIR),
                    ("reference", REFERENCE),
                    ("selected", SELECTED),
                ],
            ),
        ]
    }

    /// sRGB (IEC 61966-2-1) to linear RGB, one channel.
    fn linear(c: u8) -> f64 {
        let c = f64::from(c) / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    }

    /// A colour as a viewer with `deficiency` sees it, in linear RGB: the matrices of
    /// Machado, Oliveira & Fernandes (2009), "A physiologically-based model for simulation
    /// of color vision deficiency", IEEE TVCG 15(6), Table 1 at severity 1.0 (dichromacy),
    /// applied to linear RGB, the result clamped to the displayable [0, 1].
    fn simulate(deficiency: Deficiency, c: Color32) -> [f64; 3] {
        let m: [[f64; 3]; 3] = match deficiency {
            Deficiency::None => [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            Deficiency::Protanopia => [
                [0.152286, 1.052583, -0.204868],
                [0.114503, 0.786281, 0.099216],
                [-0.003882, -0.048116, 1.051998],
            ],
            Deficiency::Deuteranopia => [
                [0.367322, 0.860646, -0.227968],
                [0.280085, 0.672501, 0.047413],
                [-0.011820, 0.042940, 0.968881],
            ],
            Deficiency::Tritanopia => [
                [1.255528, -0.076749, -0.178779],
                [-0.078411, 0.930809, 0.147602],
                [0.004733, 0.691367, 0.303900],
            ],
        };
        let [r, g, b, _] = c.to_array();
        let v = [linear(r), linear(g), linear(b)];
        m.map(|row| (row[0] * v[0] + row[1] * v[1] + row[2] * v[2]).clamp(0.0, 1.0))
    }

    #[derive(Debug, Clone, Copy, PartialEq)]
    enum Deficiency {
        None,
        Protanopia,
        Deuteranopia,
        Tritanopia,
    }

    /// Linear RGB (sRGB primaries) to CIELAB under D65.
    fn lab(rgb: [f64; 3]) -> [f64; 3] {
        let [r, g, b] = rgb;
        let x = (0.4124564 * r + 0.3575761 * g + 0.1804375 * b) / 0.95047;
        let y = 0.2126729 * r + 0.7151522 * g + 0.0721750 * b;
        let z = (0.0193339 * r + 0.1191920 * g + 0.9503041 * b) / 1.08883;
        let f = |t: f64| {
            if t > (6.0f64 / 29.0).powi(3) {
                t.cbrt()
            } else {
                t / (3.0 * (6.0f64 / 29.0).powi(2)) + 4.0 / 29.0
            }
        };
        let (fx, fy, fz) = (f(x), f(y), f(z));
        [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
    }

    /// The CIEDE2000 colour difference (Sharma, Wu & Dalal 2005, with k_L = k_C = k_H = 1).
    fn ciede2000(a: [f64; 3], b: [f64; 3]) -> f64 {
        use std::f64::consts::PI;
        let deg = PI / 180.0;
        let [l1, a1, b1] = a;
        let [l2, a2, b2] = b;
        let c_bar = ((a1.hypot(b1)) + (a2.hypot(b2))) / 2.0;
        let g = 0.5 * (1.0 - (c_bar.powi(7) / (c_bar.powi(7) + 25f64.powi(7))).sqrt());
        let (a1p, a2p) = ((1.0 + g) * a1, (1.0 + g) * a2);
        let (c1p, c2p) = (a1p.hypot(b1), a2p.hypot(b2));
        let hue = |b: f64, a: f64| {
            if b == 0.0 && a == 0.0 {
                0.0
            } else {
                b.atan2(a).rem_euclid(2.0 * PI)
            }
        };
        let (h1p, h2p) = (hue(b1, a1p), hue(b2, a2p));
        let dl = l2 - l1;
        let dc = c2p - c1p;
        let dh = if c1p * c2p == 0.0 {
            0.0
        } else {
            let d = h2p - h1p;
            if d.abs() <= PI {
                d
            } else if d > PI {
                d - 2.0 * PI
            } else {
                d + 2.0 * PI
            }
        };
        let d_big_h = 2.0 * (c1p * c2p).sqrt() * (dh / 2.0).sin();
        let l_bar = (l1 + l2) / 2.0;
        let c_bar_p = (c1p + c2p) / 2.0;
        let h_bar = if c1p * c2p == 0.0 {
            h1p + h2p
        } else if (h1p - h2p).abs() <= PI {
            (h1p + h2p) / 2.0
        } else if h1p + h2p < 2.0 * PI {
            (h1p + h2p + 2.0 * PI) / 2.0
        } else {
            (h1p + h2p - 2.0 * PI) / 2.0
        };
        let t = 1.0 - 0.17 * (h_bar - 30.0 * deg).cos()
            + 0.24 * (2.0 * h_bar).cos()
            + 0.32 * (3.0 * h_bar + 6.0 * deg).cos()
            - 0.20 * (4.0 * h_bar - 63.0 * deg).cos();
        let d_theta = 30.0 * deg * (-((h_bar / deg - 275.0) / 25.0).powi(2)).exp();
        let r_c = 2.0 * (c_bar_p.powi(7) / (c_bar_p.powi(7) + 25f64.powi(7))).sqrt();
        let s_l = 1.0 + 0.015 * (l_bar - 50.0).powi(2) / (20.0 + (l_bar - 50.0).powi(2)).sqrt();
        let s_c = 1.0 + 0.045 * c_bar_p;
        let s_h = 1.0 + 0.015 * c_bar_p * t;
        let r_t = -(2.0 * d_theta).sin() * r_c;
        ((dl / s_l).powi(2)
            + (dc / s_c).powi(2)
            + (d_big_h / s_h).powi(2)
            + r_t * (dc / s_c) * (d_big_h / s_h))
            .sqrt()
    }

    /// The CIEDE2000 implementation against Sharma, Wu & Dalal's (2005) test pairs 1, 7, 17
    /// and 25 (their Table 1, to 4 decimals), and the CIELAB conversion at white and black.
    #[test]
    fn ciede2000_matches_the_published_test_data() {
        let pairs = [
            ([50.0, 2.6772, -79.7751], [50.0, 0.0, -82.7485], 2.0425),
            ([50.0, 0.0, 0.0], [50.0, -1.0, 2.0], 2.3669),
            ([50.0, 2.5, 0.0], [73.0, 25.0, -18.0], 27.1492),
            (
                [60.2574, -34.0099, 36.2677],
                [60.4626, -34.1751, 39.4387],
                1.2644,
            ),
        ];
        for (a, b, want) in pairs {
            let d = ciede2000(a, b);
            assert!((d - want).abs() < 5e-5, "{a:?} {b:?}: {d} vs {want}");
            assert!((ciede2000(b, a) - d).abs() < 1e-12);
        }
        let white = lab([1.0, 1.0, 1.0]);
        assert!((white[0] - 100.0).abs() < 1e-3 && white[1].abs() < 1e-2 && white[2].abs() < 1e-2);
        assert!(lab([0.0, 0.0, 0.0])[0].abs() < 1e-12);
    }

    /// Smallest CIEDE2000 difference allowed between two colours of one plot, as seen by a
    /// viewer with each deficiency. ΔE₀₀ ≈ 1 is a just-noticeable difference for large
    /// patches side by side; the plots' marks are 2-pixel lines and small bars, apart, on
    /// either theme, and small fields need several times the large-field difference (and lose
    /// blue–yellow contrast first), so a difference that names two lines apart at a glance
    /// is asked for: 10 JNDs.
    const MIN_DELTA_E: f64 = 10.0;

    /// The pairs below `MIN_DELTA_E` in the current palette, with their ΔE₀₀ (to 0.1): listed
    /// so that the test states them instead of hiding them; a palette change that moves them
    /// must update this list (each is asserted to its value).
    /// * uniform (GREY) and ReSTIR (reddish purple) under deuteranopia: 6.2. The estimators'
    ///   colours are one legend across views, but these two never share a plot (uniform:
    ///   Integrate and Trade-off; ReSTIR: Scene only). GREY has no lightness that clears 10
    ///   against the reddish purple (best 9.3 at 0xb0b0b0).
    ///
    /// (The proposal's DARK_GREY was 0x7a7a7a, 9.0 from the KDE and the newcomer under
    /// deuteranopia; 0x666666 gives 14.8.)
    const KNOWN_CLOSE: [(Deficiency, &str, &str, f64); 1] =
        [(Deficiency::Deuteranopia, "uniform", "restir", 6.2)];

    /// Every pair of colours that share a plot (and every pair of estimators) stays
    /// ≥ `MIN_DELTA_E` apart (CIEDE2000) for normal vision and under simulated protanopia,
    /// deuteranopia and tritanopia (Machado et al. 2009, severity 1, the complete
    /// dichromacies: the anomalous trichromacies, far more common, see less of a change),
    /// except the reported [`KNOWN_CLOSE`] pairs. Measured closest pairs: normal vision 22.1
    /// (proposal, candidate); protanopia 12.2 (IS, ReSTIR); deuteranopia 12.5 apart from the
    /// known pairs; tritanopia 10.9 (RIS, ReSTIR and histogram, integrand). Shown to fail:
    /// without the list it rejects exactly the three known pairs.
    #[test]
    fn plot_colours_stay_apart_for_colour_blind_viewers() {
        let mut failures = Vec::new();
        for deficiency in [
            Deficiency::None,
            Deficiency::Protanopia,
            Deficiency::Deuteranopia,
            Deficiency::Tritanopia,
        ] {
            for (group, colours) in plot_groups() {
                let mut worst = (f64::INFINITY, "", "");
                for (i, (na, a)) in colours.iter().enumerate() {
                    for (nb, b) in &colours[i + 1..] {
                        let d =
                            ciede2000(lab(simulate(deficiency, *a)), lab(simulate(deficiency, *b)));
                        if d < worst.0 {
                            worst = (d, na, nb);
                        }
                        let known = KNOWN_CLOSE.iter().find(|k| {
                            k.0 == deficiency
                                && ((k.1, k.2) == (*na, *nb) || (k.2, k.1) == (*na, *nb))
                        });
                        match known {
                            Some(k) => assert!(
                                (d - k.3).abs() < 0.05,
                                "{deficiency:?}, {na} and {nb}: ΔE₀₀ = {d:.2}, listed as {}",
                                k.3
                            ),
                            None if d < MIN_DELTA_E => failures.push(format!(
                                "{deficiency:?}, {group}: {na} and {nb}, ΔE₀₀ = {d:.1}"
                            )),
                            None => {}
                        }
                    }
                }
                println!(
                    "{deficiency:?}, {group}: closest {} and {}, ΔE₀₀ = {:.1}",
                    worst.1, worst.2, worst.0
                );
            }
        }
        assert!(failures.is_empty(), "too close:\n{}", failures.join("\n"));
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
