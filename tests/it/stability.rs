//! The extreme cases of `ris_lab::core::stability`, one `#[test]` each, and the
//! `ris-lab stability` command end to end.

use ris_lab::core::parallel::Control;
use ris_lab::core::stability::{self, Case};
use serde_json::Value;

fn check(run: fn(&Control) -> Case, name: &str) {
    let c = run(&Control::new());
    assert_eq!(c.name, name);
    assert!(
        c.pass,
        "{name} failed\n  expected: {}\n  observed: {}",
        c.expected, c.observed
    );
}

#[test]
fn pdf_zero_candidate() {
    check(stability::pdf_zero_candidate, "pdf-zero-candidate");
}

#[test]
fn all_weights_zero() {
    check(stability::all_weights_zero, "all-weights-zero");
}

#[test]
fn m_equals_1() {
    check(stability::m_equals_1, "m-equals-1");
}

#[test]
fn m_1e6() {
    check(stability::m_1e6, "m-1e6");
}

#[test]
fn n_equals_1() {
    check(stability::n_equals_1, "n-equals-1");
}

#[test]
fn huge_tiny_weights() {
    check(stability::huge_tiny_weights, "huge-tiny-weights");
}

#[test]
fn target_zero_on_half() {
    check(stability::target_zero_on_half, "target-zero-on-half");
}

#[test]
fn proposal_misses_support() {
    check(
        stability::proposal_misses_support,
        "proposal-misses-support",
    );
}

#[test]
fn signed_integrand() {
    check(stability::signed_integrand, "signed-integrand");
}

#[test]
fn nan_at_isolated_point() {
    check(stability::nan_at_isolated_point, "nan-at-isolated-point");
}

#[test]
fn domain_width_1e_minus_12() {
    check(stability::domain_width_1e_minus_12, "domain-width-1e-12");
}

#[test]
fn domain_width_1e12() {
    check(stability::domain_width_1e12, "domain-width-1e12");
}

#[test]
fn f32_weight_sum() {
    check(stability::f32_weight_sum, "f32-weight-sum");
}

#[test]
fn every_case_has_a_test_and_a_name() {
    let names = stability::names();
    assert_eq!(names.len(), 13, "{names:?}");
    for n in &names {
        let c = stability::run_one(n, &Control::new()).unwrap();
        assert_eq!(c.name, *n);
        assert!(!c.expected.is_empty() && !c.observed.is_empty());
    }
}

fn bin() -> assert_cmd::Command {
    assert_cmd::cargo::cargo_bin_cmd!("ris-lab")
}

#[test]
fn command_reports_every_case_as_json() {
    let o = bin()
        .args(["stability", "--format", "json"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    let rows: Value = serde_json::from_slice(&o.stdout).expect("stdout is JSON");
    let rows = rows.as_array().expect("a JSON array");
    assert_eq!(rows.len(), 13, "{rows:?}");
    for (row, name) in rows.iter().zip(stability::names()) {
        assert_eq!(row["name"], name);
        assert!(row["expected"].is_string() && row["observed"].is_string());
        assert_eq!(row["pass"], true, "{row}");
    }
    assert_eq!(o.status.code(), Some(0), "stderr: {err}");
}

#[test]
fn command_table_and_unknown_case() {
    let o = bin()
        .args(["stability", "--case", "nan-at-isolated-point,m-equals-1"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    let out = String::from_utf8(o.stdout).unwrap();
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 4, "{out}");
    assert!(lines[1].starts_with("nan-at-isolated-point") && lines[1].ends_with("| PASS"));
    assert!(lines[2].starts_with("m-equals-1") && lines[2].ends_with("| PASS"));
    assert_eq!(lines[3], "2 of 2 cases passed");
    let o = bin()
        .args(["stability", "--case", "nope"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8(o.stderr).unwrap();
    assert!(err.contains("unknown case `nope`"), "{err}");
}
