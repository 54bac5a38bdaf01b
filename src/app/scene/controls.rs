//! The scene view's option rows above the plots: the scene, pixels, M, the goal, runs, and
//! ReSTIR's reuse and the guide's controls.

use egui::Ui;

use super::settings::SceneSettings;
use crate::app::widgets::{box_width, count_box, count_box_as, real_box, refusal};
use crate::core::limits;
use crate::core::scene::{GuideSettings, Mis, Reuse, Scene, Spatial, TemporalMis};

/// What the option rows report.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Options {
    /// Play was pressed.
    pub(super) play: bool,
    /// A box holds a refused text (shown next to it; its last valid value stays).
    pub(super) refused: bool,
}

/// Options above the plots. Every number is typed into a box read as `ris-lab scene` reads
/// it (the one parser per quantity and the table of limits): a refused text stays in its box
/// with the command line's refusal next to it, and nothing is clamped.
pub(super) fn options_ui(ui: &mut Ui, sc: &mut SceneSettings) -> Options {
    let mut play = false;
    let refused = ui
        .horizontal_wrapped(|ui| {
            if !sc.play.on {
                play = ui
                    .button("Play frames")
                    .on_hover_text(
                        "Play mode: render the moving scene frame by frame, each frame from its \
                         own samples (and the reservoirs carried over), against its exact \
                         reference.",
                    )
                    .clicked();
            }
            ui.label("scene");
            egui::ComboBox::from_id_salt("scene name")
                .selected_text(sc.scene.clone())
                .show_ui(ui, |ui| {
                    for name in Scene::builtin_names() {
                        ui.selectable_value(&mut sc.scene, name.to_string(), name);
                    }
                })
                .response
                .on_hover_text("A shipped scene (assets/scenes/).");
            let label = ui.label("or file");
            ui.add(crate::app::widgets::line_edit(&mut sc.scene).desired_width(160.0))
                .labelled_by(label.id)
                .on_hover_text("A scene name or the path of a scene TOML file.");
            let mut pixels = sc.pixels as u64;
            let refused = count_box(
                ui,
                "pixels",
                &mut pixels,
                &limits::PIXELS,
                "Receiver pixels along the floor, up to 65536 (--pixels).",
            );
            // At most PIXELS.max: it fits a usize.
            sc.pixels = pixels as usize;
            refused
        })
        .inner;
    let mut refusals = vec![refused];
    // Sliders do not wrap inside a wrapped row: the rest goes on a row of its own.
    ui.horizontal_wrapped(|ui| {
        ui.spacing_mut().slider_width = 120.0;
        ui.add(
            egui::Slider::new(&mut sc.m, 1..=256)
                // The range is the slider's, not a limit: a value typed in the box, a preset
                // or `ris-lab export` stays as it is. No value box of its own (it would clamp
                // what is typed into it to the slider's range).
                .clamping(egui::SliderClamping::Edits)
                .logarithmic(true)
                .show_value(false)
                .text("scene M"),
        )
        .on_hover_text("Candidates per sample for RIS (one shadow test per sample either way).");
        refusals.push(count_box(
            ui,
            "scene M =",
            &mut sc.m,
            &limits::M,
            "Candidates per sample, up to 10¹⁰ (-m; Left / Right halve / double it).",
        ));
        if sc.play.on {
            return;
        }
        ui.radio_value(&mut sc.equal_time, true, "equal time")
            .on_hover_text("Every method renders for the same time.");
        ui.radio_value(&mut sc.equal_time, false, "equal samples")
            .on_hover_text("Every method takes the same number of samples per pixel.");
        let width = box_width(ui);
        refusals.push(if sc.equal_time {
            real_box(
                ui,
                "s per method",
                &mut sc.seconds,
                &limits::SECONDS,
                "Rendering time of each method, up to 600 s (--time-budget).",
                width,
            )
        } else {
            count_box(
                ui,
                "spp",
                &mut sc.spp,
                &limits::SPP,
                "Samples per pixel of each method (--spp).",
            )
        });
    });
    let typed = refusals.iter().any(Option::is_some);
    // What a box took but the command line refuses with another value (pixels × spp).
    refusals.push(sc.check_samples().err().map(|e| e.to_string()));
    show_refusals(ui, refusals);
    let refused = reuse_ui(ui, sc);
    Options {
        play,
        refused: typed || refused,
    }
}

/// The refusals of a row, one line each, under it.
fn show_refusals(ui: &mut Ui, refusals: Vec<Option<String>>) {
    for r in refusals.into_iter().flatten() {
        refusal(ui, Some(r));
    }
}

/// The runs and the methods rendered besides IS, RIS and streaming RIS, then the guide's
/// and ReSTIR's rows; returns whether a box of them holds a refused text.
fn reuse_ui(ui: &mut Ui, sc: &mut SceneSettings) -> bool {
    let typed = ui
        .horizontal_wrapped(|ui| {
            let mut refused = None;
            if !sc.play.on {
                refused = count_box(
                    ui,
                    "runs",
                    &mut sc.runs,
                    &limits::RUNS,
                    "Independent renderings of every method (sharing its time), up to 16 here \
                 (--runs). The error strips show their signed error averaged: noise shrinks \
                 with more runs, bias stays.",
                );
                ui.separator();
            }
            ui.checkbox(&mut sc.guided, "guided").on_hover_text(
                "Also render with guided sampling: candidates from a proposal learned from the \
                 rendering's own shadow rays, no reservoir reused.",
            );
            ui.checkbox(&mut sc.restir, "ReSTIR")
                .on_hover_text("Also render with reservoir reuse across pixels and frames.");
            refused
        })
        .inner;
    let typed_refused = typed.is_some();
    // A count the command line takes but the app does not (more than 16 runs).
    let capped = (!sc.play.on && typed.is_none())
        .then(|| sc.check_runs().err().map(|e| e.to_string()))
        .flatten();
    show_refusals(ui, vec![typed, capped]);
    let r = if sc.play.on {
        &mut sc.play.reuse
    } else {
        &mut sc.reuse
    };
    let mut refused = typed_refused;
    if sc.guided || (sc.restir && r.guide) {
        refused |= guide_ui(ui, &mut sc.guide);
    }
    if sc.restir {
        refused |= restir_row(ui, r);
    }
    refused
}

/// ReSTIR's row: spatial and temporal reuse, visibility reuse, the guide, the MIS weights;
/// its counts and the cap are boxes read as `ris-lab scene` reads them. Returns whether a
/// box holds a refused text (the refusals are shown under the row).
fn restir_row(ui: &mut Ui, r: &mut Reuse) -> bool {
    let refusals = ui.horizontal_wrapped(|ui| {
        let mut refusals = Vec::new();
        let mut spatial = r.spatial.unwrap_or(Spatial {
            k: 0,
            radius: 8,
            iterations: 1,
        });
        refusals.push(count_box_as(
            ui,
            (
                "neighbours k",
                "Spatial reuse: neighbours combined per iteration (0: none).",
                SMALL_BOX,
            ),
            &mut spatial.k,
            &limits::REUSE_NEIGHBOURS,
        ));
        refusals.push(count_box_as(
            ui,
            (
                "radius (pixels)",
                "Neighbours are picked uniformly within this many pixels.",
                SMALL_BOX,
            ),
            &mut spatial.radius,
            &limits::REUSE_RADIUS,
        ));
        refusals.push(count_box_as(
            ui,
            ("iterations", "Spatial reuse passes per frame.", SMALL_BOX),
            &mut spatial.iterations,
            &limits::REUSE_ITERATIONS,
        ));
        r.spatial = (spatial.k > 0).then_some(spatial);
        let mut temporal = r.temporal.is_some();
        ui.checkbox(&mut temporal, "temporal")
            .on_hover_text("Combine each pixel's reservoir with its own from the previous frame.");
        // The cap is always there (greyed out without temporal reuse): ticking temporal
        // must not move the controls after it.
        let mut cap = r
            .temporal
            .unwrap_or(crate::core::scene::DEFAULT_CONFIDENCE_CAP);
        ui.add_enabled_ui(temporal, |ui| {
            refusals.push(real_box(
                ui,
                "cap ×M",
                &mut cap,
                &limits::CONFIDENCE_CAP,
                "The previous reservoir counts for at most this many times M.",
                SMALL_BOX,
            ));
            egui::ComboBox::from_label("temporal MIS")
                .selected_text(r.temporal_mis.name())
                .show_ui(ui, |ui| {
                    for m in TemporalMis::ALL {
                        let tip = match m {
                            TemporalMis::Prior => {
                                "the previous frame's target in the weights: unbiased"
                            }
                            TemporalMis::Current => {
                                "the current target only: cheaper, biased where the lighting \
                                 changes"
                            }
                            TemporalMis::Uniform => "c/Σc: the cheapest, biased",
                        };
                        ui.selectable_value(&mut r.temporal_mis, m, m.name())
                            .on_hover_text(tip);
                    }
                });
        });
        r.temporal = temporal.then_some(cap);
        ui.checkbox(&mut r.visibility, "visibility reuse")
            .on_hover_text(
                "Trace each initial sample's shadow ray before reuse, so occluded samples do not \
                 spread (the unbiased weights then trace rays from the neighbours too).",
            );
        ui.checkbox(&mut r.guide, "guide").on_hover_text(
            "ReSTIR uses the guide (the row below): candidates from its learned proposal and \
             its visibility estimates in the resampling targets. Unbiased.",
        );
        egui::ComboBox::from_label("MIS weights")
            .selected_text(r.mis.name())
            .show_ui(ui, |ui| {
                for m in Mis::ALL {
                    let tip = match m {
                        Mis::Uniform => "c/Σc: biased where supports differ (darkens shadows)",
                        Mis::Balance => "generalized balance heuristic: unbiased, O(k²)",
                        Mis::Pairwise => "pairwise MIS: unbiased, O(k)",
                    };
                    ui.selectable_value(&mut r.mis, m, m.name())
                        .on_hover_text(tip);
                }
            });
        refusals
    });
    let refused = refusals.inner.iter().any(Option::is_some);
    show_refusals(ui, refusals.inner);
    refused
}

/// The width of the reuse and guide rows' boxes (short numbers, many to a row).
const SMALL_BOX: f32 = 44.0;

/// The guide's controls, boxes read as `ris-lab scene` reads them; returns whether one holds
/// a refused text (shown under the row).
fn guide_ui(ui: &mut Ui, g: &mut GuideSettings) -> bool {
    let refusals = ui.horizontal_wrapped(|ui| {
        vec![
            count_box_as(
                ui,
                (
                    "guide bins",
                    "Each pixel learns from its own shadow rays how visible each of this many \
                 pieces of every light is.",
                    SMALL_BOX,
                ),
                &mut g.bins,
                &limits::GUIDE_BINS,
            ),
            real_box(
                ui,
                "defensive share",
                &mut g.defensive,
                &limits::GUIDE_DEFENSIVE,
                "The share of candidates from the power proposal; the rest come from the \
                 learned one (1: the guide only weighs the targets). Positive, so the \
                 estimate stays unbiased.",
                SMALL_BOX,
            ),
        ]
    });
    let refused = refusals.inner.iter().any(Option::is_some);
    show_refusals(ui, refusals.inner);
    refused
}
