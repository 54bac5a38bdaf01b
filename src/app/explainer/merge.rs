//! The explainer's merge step: three reservoirs from different proposals merged one step at
//! a time ([`crate::core::merge`]), each input's numbers and the merged W written out, the
//! running estimate against ∫f, and two switches that reproduce published bugs.

use std::sync::Arc;
use std::time::Instant;

use egui::{Color32, RichText, Ui};
use egui_plot::{Line, Plot, Points};

use super::super::style::{self, SELECTED, TARGET};
use super::step_panel::{self, FRAME_BUDGET, PlayClock, f4};
use crate::core::Problem;
use crate::core::merge::{InputReservoir, MergeBugs, MergeDraw, MergeStep, Merger};

/// One colour per input, from the palette (none is the target's or the merged sample's).
const INPUT_COLORS: [Color32; 3] = [style::REDDISH_PURPLE, style::ORANGE, style::BLUISH_GREEN];

/// One input as drawn: its candidates (x, w) and its kept sample.
type InputMarks = (Vec<[f64; 2]>, Option<(f64, f64)>);

/// What the merger was built from (the problem by identity; M, the switches, the seed and
/// the merges made at the start).
#[derive(Debug, Clone)]
struct Key(Arc<Problem>, u64, MergeBugs, u64, u64);

impl PartialEq for Key {
    fn eq(&self, o: &Self) -> bool {
        Arc::ptr_eq(&self.0, &o.0) && (self.1, self.2, self.3, self.4) == (o.1, o.2, o.3, o.4)
    }
}

/// The merge demonstration's state: the merger, ∫f to compare with, and play.
#[derive(Debug, Default)]
pub struct MergeState {
    pub engine: Option<Result<Merger, String>>,
    key: Option<Key>,
    /// ∫f: the problem's exact value, or a quadrature of f.
    exact: Option<f64>,
    pub playing: bool,
    clock: PlayClock,
    pub error: Option<String>,
}

/// What the user asked of the merge this frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MergeAction {
    Next,
    TogglePlay,
    Reset,
}

impl MergeState {
    /// Rebuilds the merger when the problem, M, the switches or the seed changed, and makes
    /// `start` merges at once (`ris-lab export --merge --draws`), within `budget` when given.
    pub fn sync(
        &mut self,
        problem: &Result<Arc<Problem>, String>,
        m: u64,
        bugs: MergeBugs,
        seed: u64,
        (start, budget): (u64, Option<std::time::Duration>),
    ) {
        let Ok(p) = problem else {
            self.key = None;
            self.engine = problem.as_ref().err().map(|e| Err(e.clone()));
            return;
        };
        let key = Some(Key(p.clone(), m, bugs, seed, start));
        if self.key == key && self.engine.is_some() {
            return;
        }
        self.key = key;
        self.error = None;
        self.clock.restart();
        let (a, b) = (p.domain.a(), p.domain.b());
        // 64 panels of an 8-point rule: 512 evaluations, well under a millisecond.
        self.exact = p
            .exact
            .or_else(|| {
                let f = &p.integrand;
                Some(crate::core::quadrature::integrate(
                    |x| f.eval(x),
                    a,
                    b,
                    64,
                    8,
                ))
            })
            .filter(|v| v.is_finite());
        self.engine = Some(
            Merger::new(Problem::clone(p), m, bugs, seed)
                .map_err(|e| e.to_string())
                .and_then(|mut merger| {
                    let made = merger.run(start, budget).map_err(|e| e.to_string())?;
                    if made < start {
                        return Err(format!(
                            "only {made} of the {start} merges fit in the time allowed ({:.1} s)",
                            budget.unwrap_or_default().as_secs_f64()
                        ));
                    }
                    Ok(merger)
                }),
        );
    }

    /// `k` more merges at once (the frames of an exported animation); returns `k`.
    pub fn advance(&mut self, k: u64) -> Result<u64, String> {
        self.playing = false;
        match &mut self.engine {
            Some(Ok(m)) => m.run(k, None).map_err(|e| e.to_string()),
            Some(Err(e)) => Err(e.clone()),
            None => Err("the merge has not started".into()),
        }
    }

    pub fn act(&mut self, action: MergeAction) {
        match action {
            MergeAction::TogglePlay => {
                self.playing = !self.playing;
                self.clock.restart();
            }
            MergeAction::Reset => {
                self.key = None;
                self.playing = false;
            }
            MergeAction::Next => {
                self.playing = false;
                if let Some(Ok(m)) = &mut self.engine {
                    self.error = m.next_merge().err().map(|e| e.to_string());
                }
            }
        }
    }

    /// While playing, makes the merges `speed` per second calls for (within a few
    /// milliseconds a frame); returns whether to repaint.
    pub fn tick(&mut self, speed: f64) -> bool {
        if !self.playing {
            return false;
        }
        let due = self.clock.due(speed);
        if let Some(Ok(m)) = &mut self.engine {
            let start = Instant::now();
            let mut done = 0;
            while done < due && start.elapsed() < FRAME_BUDGET {
                if let Err(e) = m.next_merge() {
                    self.error = Some(e.to_string());
                    self.playing = false;
                    break;
                }
                done += 1;
            }
            self.clock.made(done);
        }
        true
    }
}

/// The merge panel: buttons and switches, the numbers and the plot; returns the plot's rect.
/// When the window is too short for both, the numbers and the plot are shown one at a time.
pub fn show(
    ui: &mut Ui,
    merge: &mut bool,
    bugs: &mut MergeBugs,
    state: &mut MergeState,
) -> Option<egui::Rect> {
    if let Some(a) = controls_ui(ui, merge, bugs, state.playing) {
        state.act(a);
    }
    let exact = state.exact;
    let merger = match &state.engine {
        None => {
            ui.label("Preparing…");
            return None;
        }
        Some(Err(e)) => {
            ui.label(
                RichText::new(format!("The merge cannot run: {e}."))
                    .color(ui.visuals().error_fg_color),
            );
            return None;
        }
        Some(Ok(m)) => m,
    };
    if let Some(e) = &state.error {
        ui.label(RichText::new(e).color(ui.visuals().error_fg_color));
    }
    let Some(d) = merger.last() else {
        ui.label(format!(
            "Press Next merge. Three inputs each draw M = {} candidates from their own proposal \
             towards g and keep one in a reservoir; merging adds each input's kept sample with \
             the weight w_sum of its reservoir. A candidate x of input q weighs \
             g(x) / (Z(x) p_q(x)), with Z(x) the confidence of the inputs that could have drawn \
             x, so the inputs' MIS weights M_q / Z add up to 1.",
            merger.m()
        ));
        return None;
    };
    let numbers = Numbers {
        merger,
        d,
        wsum_bug: bugs.wsum_as_weight,
        exact,
    };
    let need = style::measure(ui, |ui| numbers.show(ui, "sizing")).y;
    let rest = ui.available_height() - need - ui.spacing().item_spacing.y;
    if rest >= BOTH_MIN_PLOT_HEIGHT {
        numbers.show(ui, "shown");
        return Some(merge_plot(ui, merger, d));
    }
    match style::pick_one(ui, "merge part shown", &["numbers", "plot"]) {
        0 => {
            style::scroll_down(ui, "merge numbers", |ui| numbers.show(ui, "shown"));
            None
        }
        _ => Some(merge_plot(ui, merger, d)),
    }
}

/// Below this height left under the numbers (legend included) the plot is shown on its own.
const BOTH_MIN_PLOT_HEIGHT: f32 = 170.0;

/// The buttons and the bug switches; returns the action clicked.
fn controls_ui(
    ui: &mut Ui,
    merge: &mut bool,
    bugs: &mut MergeBugs,
    playing: bool,
) -> Option<MergeAction> {
    let mut action = None;
    ui.horizontal_wrapped(|ui| {
        step_panel::merge_toggle(ui, merge);
        if ui
            .button("Next merge")
            .on_hover_text("Fill three reservoirs from their proposals, then merge them (. key).")
            .clicked()
        {
            action = Some(MergeAction::Next);
        }
        match step_panel::transport(
            ui,
            playing,
            "Merge continuously (Space).",
            "Start again from the seed (Home).",
        ) {
            Some(step_panel::Transport::TogglePlay) => action = Some(MergeAction::TogglePlay),
            Some(step_panel::Transport::Reset) => action = Some(MergeAction::Reset),
            None => {}
        }
        ui.separator();
        ui.checkbox(&mut bugs.count_unsupported, "bug: count M where p = 0")
            .on_hover_text(
                "Counts the confidence M of inputs that could not have drawn the sample \
                 (in ReSTIR: neighbours whose target is 0 there) — NVIDIA-RTX/RTXDI issue 42. \
                 The estimate darkens.",
            );
        ui.checkbox(
            &mut bugs.wsum_as_weight,
            "bug: keep w_sum as the sample's weight",
        )
        .on_hover_text(
            "On merge, stores the input's w_sum as the kept sample's weight, so P(y) is \
                 the input's probability, not the sample's — mmp/pbrt-v4 issue 250. The \
                 estimate darkens.",
        );
    });
    action
}

/// The numbers of the last merge: each input's, the merged sample's and the running
/// estimate's.
struct Numbers<'a> {
    merger: &'a Merger,
    d: &'a MergeDraw,
    wsum_bug: bool,
    exact: Option<f64>,
}

/// How the inputs' numbers are laid out, widest first: the one that fits is used.
#[derive(Debug, Clone, Copy, PartialEq)]
enum InputsLayout {
    /// One row per input with the merge step in its last column.
    Table,
    /// One row per input; the merge steps as lines under the table.
    TableAndSteps,
    /// A few wrapped lines per input.
    Lines,
}

impl Numbers<'_> {
    /// Draws them; `salt` keeps a sizing pass's table apart from the one shown.
    fn show(&self, ui: &mut Ui, salt: &str) {
        let r = ui.scope(|ui| self.inputs(ui, salt)).response.rect;
        style::record_table(ui, "merge inputs", r);
        self.merged(ui);
        self.estimate(ui);
    }

    fn inputs(&self, ui: &mut Ui, salt: &str) {
        let width = ui.available_width();
        let fits = |ui: &mut Ui, steps: bool| {
            style::measure(ui, |ui| {
                self.table(ui, steps, &format!("{salt} fit {steps}"))
            })
            .x <= width
        };
        let layout = if fits(ui, true) {
            InputsLayout::Table
        } else if fits(ui, false) {
            InputsLayout::TableAndSteps
        } else {
            InputsLayout::Lines
        };
        match layout {
            InputsLayout::Table => self.table(ui, true, salt),
            InputsLayout::TableAndSteps => {
                self.table(ui, false, salt);
                self.step_lines(ui);
            }
            InputsLayout::Lines => self.input_lines(ui),
        }
    }

    /// The inputs as a table (with the merge steps in its last column when `steps`).
    fn table(&self, ui: &mut Ui, steps: bool, salt: &str) {
        let d = self.d;
        egui::Grid::new(("merge inputs", salt))
            .striped(true)
            .show(ui, |ui| {
                let heads = [
                    "input",
                    "confidence M",
                    "w_sum",
                    "kept y",
                    "w(y)",
                    "MIS m(y)",
                    "merge step",
                ];
                for h in &heads[..if steps { 7 } else { 6 }] {
                    ui.label(RichText::new(*h).strong());
                }
                ui.end_row();
                for (q, input) in d.inputs.iter().enumerate() {
                    ui.label(RichText::new(&input.label).color(INPUT_COLORS[q % 3]));
                    let (y, w) = match input.sample() {
                        Some((y, w)) => (f4(y), f4(w)),
                        None => ("none".into(), "—".into()),
                    };
                    for v in [input.m.to_string(), f4(input.w_sum), y, w, mis(input)] {
                        ui.label(mono(v));
                    }
                    if steps {
                        ui.label(mono(step_text(input, &d.steps[q])));
                    }
                    ui.end_row();
                }
            });
    }

    /// The merge step of each input, a line each in its colour.
    fn step_lines(&self, ui: &mut Ui) {
        for (q, input) in self.d.inputs.iter().enumerate() {
            ui.label(
                mono(format!(
                    "input {}: {}",
                    q + 1,
                    step_text(input, &self.d.steps[q])
                ))
                .color(INPUT_COLORS[q % 3]),
            );
        }
    }

    /// Each input in wrapped lines (a narrow window).
    fn input_lines(&self, ui: &mut Ui) {
        for (q, input) in self.d.inputs.iter().enumerate() {
            ui.label(
                RichText::new(format!("input {}: {}", q + 1, input.label))
                    .color(INPUT_COLORS[q % 3])
                    .strong(),
            );
            let (y, w) = match input.sample() {
                Some((y, w)) => (f4(y), f4(w)),
                None => ("none".into(), "—".into()),
            };
            style::unbroken(
                ui,
                &[
                    format!("M = {}, ", input.m),
                    format!("w_sum = {}, ", f4(input.w_sum)),
                    format!("kept y = {y}, "),
                    format!("w(y) = {w}, "),
                    format!("MIS m(y) = {}", mis(input)),
                ],
            );
            ui.label(mono(step_text(input, &self.d.steps[q])));
        }
    }

    /// The merged sample and its weight.
    fn merged(&self, ui: &mut Ui) {
        let d = self.d;
        match d.sample {
            Some((y, q, stored)) => {
                style::unbroken(
                    ui,
                    &[
                        format!("merged: y = {} from input {}, ", f4(y), q + 1),
                        format!("w_sum = {}, ", f4(d.w_sum)),
                        format!("stored weight {}, ", f4(stored)),
                        format!(
                            "P(y) = {}/{} = {:.4}, ",
                            f4(stored),
                            f4(d.w_sum),
                            d.p_selected
                        ),
                        format!("W = w(y)/(P(y) g(y)) = {}", f4(d.ucw)),
                        if self.wsum_bug {
                            ", "
                        } else {
                            " (= w_sum / g(y)), "
                        }
                        .into(),
                        format!("f(y)·W = {}", f4(d.estimate)),
                    ],
                );
            }
            None => {
                ui.label("merged: no sample (every weight was 0): the estimate is 0.");
            }
        }
    }

    /// The running estimate against ∫f, and whether it is biased.
    fn estimate(&self, ui: &mut Ui) {
        let (mean, se) = self.merger.estimate();
        let mut pieces = vec![
            format!("{} merges: ", self.merger.draws()),
            format!(
                "mean estimate {} ± {}; ",
                f4(mean),
                if se.is_finite() { f4(se) } else { "—".into() }
            ),
            format!("∫f = {}", self.exact.map_or("unknown".to_string(), f4)),
        ];
        if let Some(e) = self.exact.filter(|_| se.is_finite() && se > 0.0) {
            let z = (mean - e) / se;
            pieces.push(format!(
                "; bias {}{} ",
                if mean >= e { "+" } else { "" },
                f4(mean - e)
            ));
            pieces.push(format!("= {z:+.1} standard errors"));
            pieces.push(
                if z.abs() <= 5.0 {
                    " (consistent with none)"
                } else if z < 0.0 {
                    " — darker than ∫f: biased"
                } else {
                    " — brighter than ∫f: biased"
                }
                .into(),
            );
        }
        style::unbroken(ui, &pieces);
    }
}

fn mono(t: String) -> RichText {
    RichText::new(t).monospace()
}

/// An input's MIS weight m(y), or a dash when it kept nothing.
fn mis(input: &InputReservoir) -> String {
    input.mis_weight.map_or("—".into(), |m| format!("{m:.3}"))
}

/// What the merge did with an input: kept its sample with probability w/w_sum, or not.
fn step_text(input: &InputReservoir, step: &MergeStep) -> String {
    if input.kept.is_none() {
        return "nothing to add".to_string();
    }
    format!(
        "keep with {}/{} = {:.3}; u = {:.3} → {}",
        f4(step.weight),
        f4(step.w_sum),
        step.p_keep,
        step.u,
        if step.kept_new { "kept" } else { "not kept" }
    )
}

/// The candidates of every input, their kept samples, the merged sample and the target's
/// shape, in the height left; returns the plot's rectangle.
fn merge_plot(ui: &mut Ui, merger: &Merger, d: &MergeDraw) -> egui::Rect {
    let (a, b) = (merger.problem().domain.a(), merger.problem().domain.b());
    let target = &merger.problem().target;
    let g: Vec<[f64; 2]> = (0..=200)
        .map(|i| {
            let x = a + (b - a) * i as f64 / 200.0;
            [x, target.eval(x)]
        })
        .collect();
    let gmax = g.iter().map(|p| p[1]).fold(0.0f64, f64::max).max(1e-300);
    let wmax = d
        .inputs
        .iter()
        .flat_map(|i| i.candidates.iter().map(|c| c.1))
        .fold(0.0f64, f64::max)
        .max(1e-300);
    let curve: Vec<[f64; 2]> = g.iter().map(|p| [p[0], p[1] / gmax * wmax]).collect();
    let inputs: Vec<InputMarks> = d
        .inputs
        .iter()
        .map(|i| {
            (
                i.candidates.iter().map(|&(x, w)| [x, w]).collect(),
                i.sample(),
            )
        })
        .collect();
    let merged = d.sample.map(|(y, _, _)| y);
    let mut entries = vec![style::LegendEntry::new(
        "target g (scaled)",
        TARGET,
        style::Swatch::Solid,
    )];
    for q in 0..inputs.len() {
        entries.push(style::LegendEntry::new(
            format!("input {} (candidates, kept)", q + 1),
            INPUT_COLORS[q % 3],
            style::Swatch::Block,
        ));
    }
    entries.push(style::LegendEntry::new(
        "merged sample",
        SELECTED,
        style::Swatch::Solid,
    ));
    let plot = Plot::new("merge plot")
        .x_axis_label("x")
        .y_axis_label("weight w")
        .include_y(0.0)
        .include_x(a)
        .include_x(b)
        .allow_scroll(false);
    let resp = style::plot_with_legend(ui, "merge plot", plot, None, &entries, move |plot| {
        plot.line(Line::new("target g", curve).color(TARGET).width(1.5));
        for (q, (pts, kept)) in inputs.into_iter().enumerate() {
            let c = INPUT_COLORS[q % 3];
            plot.points(
                Points::new(format!("input {} candidates", q + 1), pts)
                    .color(c.gamma_multiply(0.5))
                    .radius(2.5),
            );
            if let Some((y, w)) = kept {
                plot.line(Line::new("", vec![[y, 0.0], [y, w]]).color(c).width(3.0));
            }
        }
        if let Some(y) = merged {
            plot.vline(
                egui_plot::VLine::new("merged sample", y)
                    .color(SELECTED)
                    .width(2.0),
            );
        }
    });
    resp.response.rect
}
