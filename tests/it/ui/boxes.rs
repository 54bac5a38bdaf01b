//! Number boxes refuse what the command line refuses: each hostile value typed into a box
//! shows the command line's own message next to it, keeps the last valid value and starts
//! no job; the valid text typed back clears the refusal. The helpers serve every view's
//! boxes (the Scene view's in `scene.rs`); the tests here cover the other views.

use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use ris_lab::app::RisLabApp;
use ris_lab::app::figure1::FigureEstimate;
use ris_lab::app::{AppSettings, ViewKind};
use ris_lab::core::limits;

use super::{logic_harness, settings, settle};
use crate::common;

/// The text in the box labelled `label`.
pub fn box_text(h: &Harness<'static, RisLabApp>, label: &str) -> String {
    h.get_by_role_and_label(Role::TextInput, label)
        .accesskit_node()
        .value()
        .unwrap_or_default()
}

/// Values no count, time or size of the command line takes (a box whose quantity takes one
/// of them lists it in [`NumberBox::takes`]).
fn hostile() -> Vec<String> {
    let mut v: Vec<String> = ["0", "-1", "1e30", "NaN", "10^12", "abc"]
        .map(String::from)
        .to_vec();
    v.push("9".repeat(5000));
    v
}

/// A number box: its label, the command line that takes its quantity (the subcommand, any
/// flags it needs, and last the quantity's flag), the values of [`hostile`] that quantity
/// takes, and the value the box sets, printed.
pub struct NumberBox {
    pub label: &'static str,
    pub cli: &'static [&'static str],
    pub takes: &'static [&'static str],
    pub value: fn(&AppSettings) -> String,
}

/// The refusal `ris-lab … FLAG=VALUE` prints: after clap's framing of the value when the
/// flag's parser refused it, else after `error: `.
fn cli_refusal(cli: &[&str], value: &str) -> String {
    let (flag, before) = cli.split_last().expect("a flag");
    let mut args = before.to_vec();
    let last = format!("{flag}={value}");
    args.push(&last);
    let line = common::fails_one_line(&args);
    match line.split_once("': ") {
        Some((_, message)) => message.to_string(),
        None => line["error: ".len()..].to_string(),
    }
}

/// Types each hostile value into each box: the command line's refusal appears in the view,
/// the value stays as it was, no job starts, nothing panics; the last valid text brings
/// the box back without a refusal.
pub fn refuses_what_the_cli_refuses(h: &mut Harness<'static, RisLabApp>, boxes: &[NumberBox]) {
    assert_eq!(h.state().shown_status().error, None);
    for b in boxes {
        let good = (b.value)(&h.state().settings);
        assert_eq!(box_text(h, b.label), good, "{}", b.label);
        for bad in hostile()
            .into_iter()
            .filter(|v| !b.takes.contains(&v.as_str()))
        {
            let generation = h.state().generation();
            h.get_by_role_and_label(Role::TextInput, b.label)
                .set_text_value_accesskit(&bad);
            h.run_steps(3);
            let cli = cli_refusal(b.cli, &bad);
            let shown = &bad[..bad.len().min(12)];
            assert!(
                h.query_all_by_label_contains(&cli).count() >= 1,
                "{} = {shown}…: the view does not show `{cli}`",
                b.label
            );
            assert_eq!((b.value)(&h.state().settings), good, "{}", b.label);
            assert_eq!(
                h.state().generation(),
                generation,
                "{}: a job started",
                b.label
            );
        }
        h.get_by_role_and_label(Role::TextInput, b.label)
            .set_text_value_accesskit(&good);
        h.run_steps(3);
        assert_eq!(box_text(h, b.label), good);
        assert!(
            h.query_all_by_label_contains("is out of range").count() == 0
                && h.query_all_by_label_contains("is not a").count() == 0,
            "{}: a refusal stays",
            b.label
        );
    }
    h.state_mut().worker_cancel();
}

/// The Trade-off view's seconds per point, budget and error goal are read as `ris-lab
/// tradeoff` reads them (they were drag values that set 1e30 to their range's end).
#[test]
fn the_tradeoff_boxes_refuse_what_the_command_line_refuses() {
    let mut s = settings("egsr2005-fig1", 10_000);
    s.view = ViewKind::Tradeoff;
    s.views.tradeoff.m_values = "1, 2".into();
    s.views.tradeoff.seconds_per_point = 0.01;
    let seconds = NumberBox {
        label: "s/point",
        cli: &["tradeoff", "--seconds-per-point"],
        takes: &[],
        value: |s| s.views.tradeoff.seconds_per_point.to_string(),
    };
    let budget = NumberBox {
        label: "budget s",
        cli: &["tradeoff", "--budget"],
        takes: &[],
        value: |s| {
            s.views
                .tradeoff
                .budget
                .map_or_else(String::new, |b| b.to_string())
        },
    };
    // A standard error of 1e30 is a goal (the largest is f64's).
    let goal = NumberBox {
        label: "goal se",
        cli: &["tradeoff", "--target-error"],
        takes: &["1e30"],
        value: |s| (s.views.tradeoff.target_error).map_or_else(String::new, |e| e.to_string()),
    };
    let mut h = logic_harness(s);
    settle(&mut h);
    refuses_what_the_cli_refuses(&mut h, &[seconds, budget, goal]);
}

/// An empty budget or error goal is a question not asked, as a flag not given.
#[test]
fn an_empty_tradeoff_budget_asks_nothing() {
    let mut s = settings("egsr2005-fig1", 10_000);
    s.view = ViewKind::Tradeoff;
    s.views.tradeoff.m_values = "1, 2".into();
    s.views.tradeoff.seconds_per_point = 0.01;
    let mut h = logic_harness(s);
    settle(&mut h);
    for label in ["budget s", "goal se"] {
        h.get_by_role_and_label(Role::TextInput, label)
            .set_text_value_accesskit("");
        h.run_steps(2);
    }
    settle(&mut h);
    let app = h.state();
    assert_eq!(app.settings.views.tradeoff.budget, None);
    assert_eq!(app.settings.views.tradeoff.target_error, None);
    let t = app.views.tradeoff.result.as_ref().expect("a trade-off");
    assert!(
        t.answers
            .iter()
            .all(|a| a.std_error_at_budget.is_none() && a.seconds_for_target.is_none()),
        "a question was answered that was not asked"
    );
    assert_eq!(app.shown_status().error, None);
}

/// The side panel's bins and Figure 1's KDE bandwidth are read as `ris-lab sample --bins`
/// and `ris-lab sample --kde --bandwidth` read them (on the same problem's domain, [0, π/2]).
#[test]
fn the_bins_and_bandwidth_boxes_refuse_what_the_command_line_refuses() {
    let mut s = settings("egsr2005-fig1", 10_000);
    s.view = ViewKind::Figure1;
    s.views.figure.estimate = FigureEstimate::Kde;
    let bins = NumberBox {
        label: "bins =",
        cli: &["sample", "--bins"],
        takes: &[],
        value: |s| s.bins.to_string(),
    };
    let bandwidth = NumberBox {
        label: "h =",
        cli: &["sample", "--kde", "--bandwidth"],
        takes: &[],
        value: |s| s.views.figure.bandwidth.to_string(),
    };
    let mut h = logic_harness(s);
    settle(&mut h);
    refuses_what_the_cli_refuses(&mut h, &[bins, bandwidth]);
}

/// The explainer's bins (no flag of the command line) are refused by the limits table's
/// message, not set to 4 or 200 as the drag value did.
#[test]
fn the_explainer_bins_box_refuses_beyond_its_limit() {
    let mut s = settings("egsr2005-fig1", 10_000);
    s.view = ViewKind::Explainer;
    s.m = 8;
    let mut h = logic_harness(s);
    h.run_steps(3);
    for bad in hostile() {
        h.get_by_role_and_label(Role::TextInput, "bins")
            .set_text_value_accesskit(&bad);
        h.run_steps(2);
        let want = limits::EXPLAINER_BINS.parse(&bad).unwrap_err().to_string();
        assert!(
            h.query_all_by_label_contains(&want).count() >= 1,
            "bins = {}…: `{want}` not shown",
            &bad[..bad.len().min(12)]
        );
        assert_eq!(h.state().settings.views.explainer.bins, 32);
    }
    h.get_by_role_and_label(Role::TextInput, "bins")
        .set_text_value_accesskit("1000");
    h.run_steps(2);
    assert_eq!(h.state().settings.views.explainer.bins, 1000);
    assert!(h.query_all_by_label_contains("is out of range").count() == 0);
}
