//! The parameter panel: preset, target, proposal, domain, M, N, bins, seed, method.

use egui::{RichText, Ui};

use super::settings::{ProposalKind, Settings};
use super::views::{AppSettings, ViewKind};
use super::widgets::{box_width, count_box, count_box_as, error_color, refusal};
use crate::core::limits;
use crate::core::proposal_spec::exact;
use crate::core::{Expr, Func, Presets, Problem, ProposalSpec};

/// A one-line expression box that shows its own parse error under it.
/// Returns (edited, has_error).
fn expression_box(
    ui: &mut Ui,
    label: &str,
    text: &mut String,
    hint: &str,
    constant: bool,
) -> (bool, bool) {
    let label_id = ui.label(label).id;
    let r = ui
        .add(
            crate::app::widgets::line_edit(text)
                .desired_width(f32::INFINITY)
                .hint_text("expression in x")
                .font(egui::TextStyle::Monospace),
        )
        .labelled_by(label_id)
        .on_hover_text(hint);
    // Parsed again only when the text changed (a 10⁴-character expression is not parsed
    // every frame).
    let id = r.id.with("parse error");
    let key = egui::util::hash(text.as_str());
    let cached: Option<(u64, Option<String>)> = ui.data(|d| d.get_temp(id));
    let err = match cached {
        Some((k, e)) if k == key => e,
        _ => {
            let e = if constant {
                Expr::constant(text).err()
            } else if text.trim().is_empty() {
                None
            } else {
                Func::parse(text).err()
            }
            .map(|e| e.to_string());
            ui.data_mut(|d| d.insert_temp(id, (key, e.clone())));
            e
        }
    };
    let has_error = err.is_some();
    if let Some(e) = err {
        ui.label(RichText::new(e).color(error_color(ui)).small());
    }
    (r.changed(), has_error)
}

/// A proposal parameter's box: drag it, or type a number or a constant expression
/// (`pi/4`, refused unless finite); shown with the digits that read back to it.
fn number_box(ui: &mut Ui, label: &str, value: &mut f64, hint: &str) -> bool {
    let label_id = ui.label(label).id;
    ui.add(
        egui::DragValue::new(value)
            .speed(0.01)
            .custom_parser(|t| Expr::constant(t).ok().filter(|v| v.is_finite()))
            .custom_formatter(|v, _| exact(v)),
    )
    .labelled_by(label_id)
    .on_hover_text(hint)
    .changed()
}

/// The mixture's components as text, `W1*P1, W2*P2, …`: what is typed replaces `parts`
/// once it parses; until then its error shows under the box and `parts` stays. The text is
/// kept as typed while it is the mixture's (a preset or another kind replaces it).
/// Returns (edited, has_error).
fn mixture_box(ui: &mut Ui, parts: &mut Vec<(f64, ProposalSpec)>) -> (bool, bool) {
    let id = egui::Id::unique("mixture components");
    let printed = |parts: &[(f64, ProposalSpec)]| ProposalSpec::Mix(parts.to_vec()).to_string();
    let now = printed(parts);
    let mut text = ui
        .data(|d| d.get_temp::<(String, String)>(id))
        .filter(|(_, of)| *of == now)
        .map_or_else(|| now["mix:".len()..].to_string(), |(t, _)| t);
    let label_id = ui.label("components W·P, …").id;
    let changed = ui
        .add(
            crate::app::widgets::line_edit(&mut text)
                .code_editor()
                .desired_width(f32::INFINITY),
        )
        .labelled_by(label_id)
        .on_hover_text(
            "Weights and proposals, e.g. 0.5*uniform, 0.5*gauss:0.3,0.1: a candidate comes \
             from component i with probability w / Σw, and its weight is g / Σ c·p over the \
             components (the balance heuristic).",
        )
        .changed();
    // The components with or without the `mix:` that a pasted proposal carries.
    let body = text.trim_start();
    let body = body.strip_prefix("mix:").unwrap_or(body);
    let (edited, error) = match format!("mix:{body}").parse::<ProposalSpec>() {
        Ok(ProposalSpec::Mix(typed)) => {
            let edited = changed && typed != *parts;
            *parts = typed;
            (edited, None)
        }
        Ok(_) => (false, None),
        Err(e) => (false, Some(e)),
    };
    if let Some(e) = &error {
        ui.label(RichText::new(e.to_string()).color(error_color(ui)).small());
    }
    ui.data_mut(|d| d.insert_temp(id, (text, printed(parts))));
    (edited, error.is_some())
}

/// Draws the panel; edits go straight into `settings`.
pub fn show(
    ui: &mut Ui,
    s: &mut AppSettings,
    presets: &Presets,
    problem: &Result<std::sync::Arc<Problem>, String>,
) {
    ui.heading("ris-lab");
    ui.add_space(4.0);
    if let Some(p) = preset_ui(ui, s, presets) {
        s.apply_preset(&p);
    }
    ui.separator();
    if let Some(x) = s.views.scene.point {
        ui.label(
            RichText::new(format!(
                "Showing the scene's receiver point x = {x}; editing a box below returns to \
                 your own problem."
            ))
            .small()
            .weak(),
        );
    }
    let (edited, field_error) = problem_ui(ui, s);
    if edited {
        s.views.scene.point = None;
        // A hand-edited problem is no longer the preset's; its exact value may not hold.
        if presets
            .get(&s.preset)
            .map(|p| !p.spec.same_problem(&s.spec()))
            .unwrap_or(true)
        {
            s.exact = None;
        }
    }
    // Parse errors are shown under their box; the rest (negative or NaN values, domain
    // and proposal errors) here.
    if let Err(e) = problem
        && !field_error
    {
        ui.label(RichText::new(e).color(error_color(ui)));
    }
    ui.separator();
    // One M per view, shown where it acts: the Scene view renders with its own M (in its
    // options, and the keys change that one there); these rows are the 1-D problem's.
    let scene = s.view == ViewKind::Scene;
    if scene {
        ui.label(
            RichText::new(format!(
                "The Scene view renders with its own M ({}, in its options; the Left and Right \
                 keys change it there). M, N and the sampling below are the 1-D problem's.",
                s.views.scene.m
            ))
            .small()
            .weak(),
        );
    }
    ui.add_enabled_ui(!scene, |ui| {
        m_ui(ui, s);
        n_ui(ui, s);
        sampling_ui(ui, s);
    });
}

/// The preset box; returns the preset chosen in it.
fn preset_ui(ui: &mut Ui, s: &Settings, presets: &Presets) -> Option<crate::core::Preset> {
    let current = presets
        .get(&s.preset)
        .map(|p| p.title.clone())
        .unwrap_or_else(|_| "custom".into());
    let mut chosen = None;
    ui.label("Preset");
    egui::ComboBox::from_id_salt("preset")
        .selected_text(current)
        .width(ui.available_width() - 8.0)
        .show_ui(ui, |ui| {
            for p in presets.all() {
                if ui
                    .selectable_label(s.preset == p.name, &p.title)
                    .on_hover_text(&p.description)
                    .clicked()
                {
                    chosen = Some(p.clone());
                }
            }
        })
        .response
        .on_hover_text("Load a prepared problem: target, proposal, domain and M.");
    chosen
}

/// The problem's boxes: target, integrand, proposal, domain. Returns (edited, a box shows
/// its own error).
fn problem_ui(ui: &mut Ui, s: &mut Settings) -> (bool, bool) {
    let mut edited = false;
    let mut field_error = false;
    let mut boxed = |r: (bool, bool)| {
        edited |= r.0;
        field_error |= r.1;
    };
    boxed(expression_box(
        ui,
        "Target g(x) ≥ 0",
        &mut s.target,
        "The density SIR resamples towards, e.g. cos(x)+sin(6*x)^4.",
        false,
    ));
    boxed(expression_box(
        ui,
        "Integrand f(x) (empty: f = g)",
        &mut s.integrand,
        "The function the Integrate and Trade-off views integrate; may change sign.",
        false,
    ));

    ui.label("Proposal p");
    let mut kind = ProposalKind::of(&s.proposal);
    egui::ComboBox::from_id_salt("proposal kind")
        .selected_text(kind.label())
        .show_ui(ui, |ui| {
            for k in ProposalKind::ALL {
                ui.selectable_value(&mut kind, k, k.label());
            }
        })
        .response
        .on_hover_text("The density candidates are drawn from.");
    if kind != ProposalKind::of(&s.proposal) {
        s.proposal = kind.default_spec();
        edited = true;
    }
    let (e, f) = proposal_ui(ui, &mut s.proposal);
    edited |= e;
    field_error |= f;
    edited |= domain_ui(ui, s);
    (edited, field_error)
}

/// The boxes of the proposal's parameters. Returns (edited, a box shows its own error).
fn proposal_ui(ui: &mut Ui, proposal: &mut ProposalSpec) -> (bool, bool) {
    let (mut edited, mut field_error) = (false, false);
    match proposal {
        ProposalSpec::UniformOn { lo, hi } => {
            ui.horizontal(|ui| {
                edited |= number_box(
                    ui,
                    "lo",
                    lo,
                    "Lower end of the proposal's interval (inside the domain).",
                );
                edited |= number_box(
                    ui,
                    "hi",
                    hi,
                    "Upper end of the proposal's interval (inside the domain).",
                );
            });
        }
        ProposalSpec::Gauss { mu, sigma } => {
            ui.horizontal(|ui| {
                edited |= number_box(
                    ui,
                    "μ",
                    mu,
                    "Mean of the Gaussian before truncation to the domain.",
                );
                edited |= number_box(ui, "σ", sigma, "Standard deviation of the Gaussian (> 0).");
            });
        }
        ProposalSpec::Expr(text) => {
            let r = expression_box(
                ui,
                "p(x) proportional to",
                text,
                "An unnormalised proposal density ≥ 0; it is normalised and tabulated.",
                false,
            );
            edited |= r.0;
            field_error |= r.1;
        }
        ProposalSpec::Mix(parts) => {
            let r = mixture_box(ui, parts);
            edited |= r.0;
            field_error |= r.1;
        }
        ProposalSpec::Uniform | ProposalSpec::Linear => {}
    }
    (edited, field_error)
}

/// The domain's two boxes; returns whether one was edited.
fn domain_ui(ui: &mut Ui, s: &mut Settings) -> bool {
    let mut edited = false;
    ui.horizontal(|ui| {
        ui.label("Domain [");
        let named = |r: egui::Response, name: &'static str| {
            r.widget_info(|| egui::WidgetInfo::labeled(egui::Role::TextInput, true, name));
            r
        };
        edited |= named(
            ui.add(crate::app::widgets::line_edit(&mut s.domain_a).desired_width(50.0)),
            "domain lower end",
        )
        .on_hover_text("Lower end of the domain (an expression such as 0 or -pi).")
        .changed();
        ui.label(",");
        edited |= named(
            ui.add(crate::app::widgets::line_edit(&mut s.domain_b).desired_width(50.0)),
            "domain upper end",
        )
        .on_hover_text("Upper end of the domain (an expression such as pi/2).")
        .changed();
        ui.label("]");
    });
    edited
}

/// M: its slider, its box, halve and double.
fn m_ui(ui: &mut Ui, s: &mut Settings) {
    // Six decades: the slider spans the panel (less its name), and its hint opens at its
    // right, over the plot, not over the rows below.
    let m_slider = ui.scope(|ui| {
        ui.spacing_mut().slider_width = (ui.available_width() - 40.0).max(100.0);
        ui.add(
            egui::Slider::new(&mut s.m, 1..=1_000_000)
                // The range is the slider's, not a limit: a value typed in the box below, a
                // preset or `ris-lab export` stays as it is. The slider shows no value box of
                // its own (it would clamp what is typed into it to the slider's range).
                .clamping(egui::SliderClamping::Edits)
                .logarithmic(true)
                .show_value(false)
                .text("M"),
        )
    });
    let mut hint = egui::Tooltip::for_enabled(&m_slider.inner);
    hint.popup = hint.popup.align(egui::RectAlign::RIGHT_START);
    hint.show(|ui| ui.label("Candidates drawn per output sample (logarithmic slider)."));
    let refused = ui
        .horizontal_wrapped(|ui| {
            let refused = count_box(
                ui,
                "M =",
                &mut s.m,
                &limits::M,
                "Candidates per output, up to 10¹⁰: 1000, 1e6, 10^6 or 1_000_000.",
            );
            if ui.small_button("½").on_hover_text("Halve M.").clicked() {
                s.halve_m();
            }
            if ui.small_button("×2").on_hover_text("Double M.").clicked() {
                s.double_m();
            }
            refused
        })
        .inner;
    refusal(ui, refused);
}

/// N: its slider and its box, and the refusal of M·N.
fn n_ui(ui: &mut Ui, s: &mut Settings) {
    ui.add(
        egui::Slider::new(&mut s.n, 1_000..=100_000_000)
            .clamping(egui::SliderClamping::Edits)
            .logarithmic(true)
            .show_value(false)
            .text("N"),
    )
    .on_hover_text("Output samples per run (refined progressively up to this many).");
    let refused = ui
        .horizontal(|ui| {
            count_box(
                ui,
                "N =",
                &mut s.n,
                &limits::N,
                "Output samples per run, up to 10¹²: 1000, 1e6, 10^6 or 1_000_000.",
            )
        })
        .inner;
    refusal(ui, refused);
    // What `ris-lab sample -m M -n N` refuses is refused here, with its message.
    refusal(
        ui,
        limits::candidates(s.m, s.n).err().map(|e| e.to_string()),
    );
}

/// Bins, seed and the resampling method.
fn sampling_ui(ui: &mut Ui, s: &mut Settings) {
    ui.add(
        egui::Slider::new(&mut s.bins, 4..=limits::BINS.max as usize)
            // The slider's range, not a limit; no value box of its own (it would clamp
            // what is typed into it): the box below reads `ris-lab sample --bins`.
            .clamping(egui::SliderClamping::Edits)
            .logarithmic(true)
            .show_value(false)
            .text("bins"),
    )
    .on_hover_text("Histogram bins over the domain.");
    let refused = ui
        .horizontal(|ui| {
            let width = box_width(ui);
            count_box_as(
                ui,
                ("bins =", "Histogram bins, up to 65536 (--bins).", width),
                &mut s.bins,
                &limits::BINS,
            )
        })
        .inner;
    refusal(ui, refused);
    ui.horizontal(|ui| {
        ui.label("seed");
        ui.add(egui::DragValue::new(&mut s.seed))
            .on_hover_text("Random seed: the same seed gives the same samples.");
        if ui
            .button("new seed")
            .on_hover_text("Draw a fresh random seed.")
            .clicked()
        {
            s.seed = fresh_seed(s.seed);
        }
    });
    ui.horizontal(|ui| {
        ui.radio_value(&mut s.method, crate::core::sir::Method::Batch, "batch")
            .on_hover_text("Weights in a buffer, one uniform number per output.");
        ui.radio_value(
            &mut s.method,
            crate::core::sir::Method::Streaming,
            "streaming",
        )
        .on_hover_text("Weighted reservoir: O(1) memory, one uniform number per candidate.");
    });
}

/// A new seed different from `old`, from the clock.
pub fn fresh_seed(old: u64) -> u64 {
    let t = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(old.wrapping_add(1));
    let s = (t ^ old.rotate_left(17)).wrapping_mul(0x9E37_79B9_7F4A_7C15) % 1_000_000_000;
    if s == old { s + 1 } else { s }
}

/// The "save as preset" row; returns whether the button was clicked.
pub fn save_preset_ui(ui: &mut Ui, s: &mut Settings) -> bool {
    ui.separator();
    ui.horizontal_wrapped(|ui| {
        let label = ui.label("Preset name");
        ui.add(crate::app::widgets::line_edit(&mut s.save_name).desired_width(110.0))
            .labelled_by(label.id)
            .on_hover_text("Letters, digits, - and _.");
        ui.button("Save as preset")
            .on_hover_text(
                "Write the current g, f, p, domain and M to NAME.toml in the export folder, \
                 for `ris-lab sample --preset-file NAME.toml`.",
            )
            .clicked()
    })
    .inner
}

/// The export folder box (under the parameters).
pub fn export_ui(ui: &mut Ui, s: &mut Settings) {
    ui.separator();
    ui.horizontal_wrapped(|ui| {
        let label = ui.label("Export folder");
        ui.add(crate::app::widgets::line_edit(&mut s.export_dir).desired_width(150.0))
            .labelled_by(label.id)
            .on_hover_text("Where Save window, Save plot and Save CSV write their files.");
    });
}
