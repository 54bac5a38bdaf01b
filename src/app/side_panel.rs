//! The parameter panel: preset, target, proposal, domain, M, N, bins, seed, method.

use egui::{RichText, Ui};

use super::settings::{ProposalKind, Settings};
use crate::core::{Expr, Func, Presets, Problem};

/// Colour of error text.
pub fn error_color(ui: &Ui) -> egui::Color32 {
    ui.visuals().error_fg_color
}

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
            egui::TextEdit::singleline(text)
                .desired_width(f32::INFINITY)
                .hint_text("expression in x")
                .font(egui::TextStyle::Monospace),
        )
        .labelled_by(label_id)
        .on_hover_text(hint);
    let err = if constant {
        Expr::constant(text).err()
    } else if text.trim().is_empty() {
        None
    } else {
        Func::parse(text).err()
    };
    let has_error = err.is_some();
    if let Some(e) = err {
        ui.label(RichText::new(e.to_string()).color(error_color(ui)).small());
    }
    (r.changed(), has_error)
}

/// Draws the panel; edits go straight into `settings`.
pub fn show(
    ui: &mut Ui,
    s: &mut Settings,
    presets: &Presets,
    problem: &Result<std::sync::Arc<Problem>, String>,
) {
    ui.heading("ris-lab");
    ui.add_space(4.0);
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
    if let Some(p) = chosen {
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
    egui::ComboBox::from_id_salt("proposal kind")
        .selected_text(s.proposal.kind.label())
        .show_ui(ui, |ui| {
            for k in ProposalKind::ALL {
                edited |= ui
                    .selectable_value(&mut s.proposal.kind, k, k.label())
                    .changed();
            }
        })
        .response
        .on_hover_text("The density candidates are drawn from.");
    match s.proposal.kind {
        ProposalKind::UniformSub => {
            ui.horizontal(|ui| {
                let l = ui.label("lo").id;
                edited |= ui
                    .add(egui::TextEdit::singleline(&mut s.proposal.lo).desired_width(60.0))
                    .labelled_by(l)
                    .on_hover_text("Lower end of the proposal's interval (inside the domain).")
                    .changed();
                let l = ui.label("hi").id;
                edited |= ui
                    .add(egui::TextEdit::singleline(&mut s.proposal.hi).desired_width(60.0))
                    .labelled_by(l)
                    .on_hover_text("Upper end of the proposal's interval (inside the domain).")
                    .changed();
            });
        }
        ProposalKind::Gauss => {
            ui.horizontal(|ui| {
                let l = ui.label("μ").id;
                edited |= ui
                    .add(egui::TextEdit::singleline(&mut s.proposal.mu).desired_width(60.0))
                    .labelled_by(l)
                    .on_hover_text("Mean of the Gaussian before truncation to the domain.")
                    .changed();
                let l = ui.label("σ").id;
                edited |= ui
                    .add(egui::TextEdit::singleline(&mut s.proposal.sigma).desired_width(60.0))
                    .labelled_by(l)
                    .on_hover_text("Standard deviation of the Gaussian (> 0).")
                    .changed();
            });
        }
        ProposalKind::Expr => {
            let r = expression_box(
                ui,
                "p(x) proportional to",
                &mut s.proposal.expr,
                "An unnormalised proposal density ≥ 0; it is normalised and tabulated.",
                false,
            );
            edited |= r.0;
            field_error |= r.1;
        }
        ProposalKind::Mix => {
            let l = ui.label("components W·P, …").id;
            edited |= ui
                .add(
                    egui::TextEdit::singleline(&mut s.proposal.mix)
                        .code_editor()
                        .desired_width(f32::INFINITY),
                )
                .labelled_by(l)
                .on_hover_text(
                    "Weights and proposals, e.g. 0.5*uniform, 0.5*gauss:0.3,0.1: a candidate \
                     comes from component i with probability w / Σw, and its weight is \
                     g / Σ c·p over the components (the balance heuristic).",
                )
                .changed();
        }
        _ => {}
    }

    ui.horizontal(|ui| {
        ui.label("Domain [");
        let named = |r: egui::Response, name: &'static str| {
            r.widget_info(|| egui::WidgetInfo::labeled(egui::Role::TextInput, true, name));
            r
        };
        edited |= named(
            ui.add(egui::TextEdit::singleline(&mut s.domain_a).desired_width(50.0)),
            "domain lower end",
        )
        .on_hover_text("Lower end of the domain (an expression such as 0 or -pi).")
        .changed();
        ui.label(",");
        edited |= named(
            ui.add(egui::TextEdit::singleline(&mut s.domain_b).desired_width(50.0)),
            "domain upper end",
        )
        .on_hover_text("Upper end of the domain (an expression such as pi/2).")
        .changed();
        ui.label("]");
    });
    if edited {
        s.views.scene.point = None;
        // A hand-edited problem is no longer the preset's; its exact value may not hold.
        if presets
            .get(&s.preset)
            .map(|p| p.spec != s.spec())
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

    // Six decades: the slider spans the panel (less its value box and name), and its hint
    // opens at its right, over the plot, not over the rows below.
    let m_slider = ui.scope(|ui| {
        ui.spacing_mut().slider_width = (ui.available_width() - 90.0).max(100.0);
        ui.add(
            egui::Slider::new(&mut s.m, 1..=1_000_000)
                // The range is the slider's, not a limit: a value set elsewhere (M exactly,
                // a preset, `ris-lab export`) stays as it is.
                .clamping(egui::SliderClamping::Edits)
                .logarithmic(true)
                .text("M"),
        )
    });
    let mut hint = egui::Tooltip::for_enabled(&m_slider.inner);
    hint.popup = hint.popup.align(egui::RectAlign::RIGHT_START);
    hint.show(|ui| ui.label("Candidates drawn per output sample (logarithmic slider)."));
    ui.horizontal(|ui| {
        ui.label("M exactly");
        ui.add(egui::DragValue::new(&mut s.m).range(1..=super::settings::MAX_M))
            .on_hover_text("Type an exact number of candidates (up to 10¹⁰).");
        if ui.small_button("½").on_hover_text("Halve M.").clicked() {
            s.halve_m();
        }
        if ui.small_button("×2").on_hover_text("Double M.").clicked() {
            s.double_m();
        }
    });
    ui.add(
        egui::Slider::new(&mut s.n, 1_000..=100_000_000)
            .clamping(egui::SliderClamping::Edits)
            .logarithmic(true)
            .text("N"),
    )
    .on_hover_text("Output samples per run (refined progressively up to this many).");
    ui.add(
        egui::Slider::new(&mut s.bins, 4..=crate::core::limits::BINS.max as usize)
            .clamping(egui::SliderClamping::Edits)
            .logarithmic(true)
            .text("bins"),
    )
    .on_hover_text("Histogram bins over the domain.");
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
        ui.add(egui::TextEdit::singleline(&mut s.save_name).desired_width(110.0))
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
        ui.add(egui::TextEdit::singleline(&mut s.export_dir).desired_width(150.0))
            .labelled_by(label.id)
            .on_hover_text("Where Save window, Save plot and Save CSV write their files.");
    });
}
