//! End-to-end tests of `ris-lab integrate`, `ris-lab tradeoff` and `ris-lab stability`: they
//! run the binary and check its output formats, its reproducibility and its exit codes.
//!
//! The only statistical checks are the estimates of ∫(x − 1) on [0, 2] = 0 (4 estimates
//! within 6 reported standard errors: 4 · 2·10⁻⁹ < 10⁻⁸ for a correct implementation).

use serde_json::Value;

use crate::common;
use common::{json, ok, run, stdout};

const EXACT_X2SINX: f64 = 2.469_483_380_397_012;
const METHODS: [&str; 4] = ["uniform", "is", "ris", "streaming-ris"];

/// Runs `ris-lab ARGS`, expects exit code 2, no panic, nothing on stdout and exactly one line
/// starting with `error:` (the first); returns stderr. Usage errors found by the argument
/// parser may add hint lines (`Usage: …`, `For more information …`).
fn fails(args: &[&str]) -> String {
    let o = run(args);
    let err = common::exited_with_2(args, &o);
    assert!(
        o.stdout.is_empty(),
        "ris-lab {args:?} printed: {}",
        stdout(&o)
    );
    assert!(err.starts_with("error:"), "ris-lab {args:?}: {err}");
    assert_eq!(
        err.lines().filter(|l| l.starts_with("error:")).count(),
        1,
        "ris-lab {args:?}: {err}"
    );
    err
}

/// Like [`fails`], and stderr is exactly that one `error:` line, which mentions `words`.
fn fails_one_line(args: &[&str], words: &[&str]) -> String {
    let err = fails(args);
    let line = err.strip_suffix('\n').unwrap_or(&err);
    assert!(
        !line.contains('\n'),
        "ris-lab {args:?}: stderr should be one line, got:\n{err}"
    );
    for w in words {
        assert!(
            line.contains(w),
            "ris-lab {args:?}: `{line}` should mention `{w}`"
        );
    }
    line.to_string()
}

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("`{key}` is not a number in {v}"))
}

/// The textual value of `"key": VALUE` in each object of pretty-printed JSON, for
/// bit-for-bit comparisons that do not depend on float parsing.
fn raw_values(text: &str, key: &str) -> Vec<String> {
    let pat = format!("\"{key}\": ");
    text.lines()
        .filter_map(|l| l.trim().strip_prefix(&pat))
        .map(|v| v.trim_end_matches(',').to_string())
        .collect()
}

// ---------------------------------------------------------------------------------------------
// integrate
// ---------------------------------------------------------------------------------------------

#[test]
fn default_table_shows_four_methods() {
    let out = ok(&["integrate"]);
    let lines: Vec<&str> = out.lines().collect();
    assert!(lines[0].contains("x^2*sin(x)"), "{out}");
    assert!(lines[0].contains("exact 2.46948338"), "{out}");
    let header = lines[1].split_whitespace().collect::<Vec<_>>();
    assert_eq!(header[0], "method", "{out}");
    assert!(
        header.contains(&"estimate") && header.contains(&"N"),
        "{out}"
    );
    let rows: Vec<Vec<&str>> = lines[2..]
        .iter()
        .map(|l| l.split_whitespace().collect())
        .collect();
    assert_eq!(rows.len(), 4, "{out}");
    for (row, method) in rows.iter().zip(METHODS) {
        assert_eq!(row[0], method, "{out}");
        let estimate: f64 = row[1].parse().unwrap();
        assert!((estimate - EXACT_X2SINX).abs() < 0.1, "{out}");
        // Defaults: N = 10⁵, M = 100 (the x2sinx preset's) for RIS.
        assert_eq!(row[4], "100000", "{out}");
        let m = if method.contains("ris") { "100" } else { "1" };
        assert_eq!(row[5], m, "{out}");
    }
}

#[test]
fn json_lists_four_methods_with_the_documented_keys() {
    let out = ok(&["integrate", "--format", "json"]);
    let v: Value = serde_json::from_str(&out).unwrap();
    let rows = v.as_array().expect("a JSON list");
    assert_eq!(rows.len(), 4);
    for (r, method) in rows.iter().zip(METHODS) {
        for key in [
            "method",
            "estimate",
            "std_error",
            "n",
            "m",
            "seconds",
            "null_samples",
            "exact",
            "warnings",
        ] {
            assert!(r.get(key).is_some(), "no `{key}` in {r}");
        }
        assert_eq!(r["method"], method);
        assert_eq!(r["n"], 100_000);
        assert_eq!(r["m"], if method.contains("ris") { 100 } else { 1 });
        assert_eq!(r["null_samples"], 0);
        assert!((num(r, "exact") - 2.469_483_4).abs() < 1e-7, "{r}");
        assert!(num(r, "std_error") > 0.0 && num(r, "seconds") >= 0.0, "{r}");
        assert!((num(r, "estimate") - EXACT_X2SINX).abs() < 0.1, "{r}");
        assert_eq!(r["warnings"], Value::Array(vec![]), "{r}");
    }
}

#[test]
fn csv_has_a_header_and_one_row_per_method() {
    let out = ok(&["integrate", "--format", "csv", "-n", "5000"]);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(
        lines[0],
        "method,estimate,std_error,n,m,seconds,null_samples,exact,warnings"
    );
    assert_eq!(lines.len(), 5, "{out}");
    for (line, method) in lines[1..].iter().zip(METHODS) {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), 9, "{line}");
        assert_eq!(cells[0], method);
        assert!(cells[1].parse::<f64>().is_ok() && cells[2].parse::<f64>().is_ok());
        assert_eq!(cells[3], "5000");
        assert_eq!(cells[4], if method.contains("ris") { "100" } else { "1" });
        assert!((cells[7].parse::<f64>().unwrap() - EXACT_X2SINX).abs() < 1e-12);
        assert_eq!(cells[8], "\"\"");
    }
}

#[test]
fn ris_with_one_candidate_is_importance_sampling_bit_for_bit() {
    let common = [
        "integrate",
        "--format",
        "json",
        "-n",
        "20000",
        "--seed",
        "77",
    ];
    let is = ok(&[&common[..], &["--method", "is"]].concat());
    let ris = ok(&[&common[..], &["--method", "ris", "-m", "1"]].concat());
    for key in ["estimate", "std_error", "variance"] {
        let (a, b) = (raw_values(&is, key), raw_values(&ris, key));
        assert_eq!(a.len(), 1, "{is}");
        assert_eq!(a, b, "{key}");
    }
    let (is_v, ris_v): (Value, Value) = (
        serde_json::from_str(&is).unwrap(),
        serde_json::from_str(&ris).unwrap(),
    );
    assert_eq!(is_v[0]["method"], "is");
    assert_eq!(ris_v[0]["method"], "ris");
    assert_eq!(ris_v[0]["m"], 1);
    assert_eq!(
        num(&is_v[0], "estimate").to_bits(),
        num(&ris_v[0], "estimate").to_bits()
    );
    // A different seed gives a different estimate (the seed is really used).
    let other = ok(&[&common[..5], &["--seed", "78", "--method", "is"]].concat());
    assert_ne!(raw_values(&other, "estimate"), raw_values(&ris, "estimate"));
}

#[test]
fn missing_support_warns_is_and_ris() {
    let v = json(&[
        "integrate",
        "--preset",
        "missing-support",
        "--format",
        "json",
        "-n",
        "4000",
    ]);
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 4);
    for r in rows {
        let warnings = r["warnings"].as_array().unwrap();
        if r["method"] == "uniform" {
            assert!(warnings.is_empty(), "{r}");
        } else {
            assert!(!warnings.is_empty(), "{r}");
            assert!(
                warnings.iter().any(|w| w.as_str().unwrap().contains("0.6")),
                "{r}"
            );
        }
    }
}

#[test]
fn signed_integrand_with_abs_target_and_no_exact_value() {
    let v = json(&[
        "integrate",
        "--f",
        "x-1",
        "--g-abs-f",
        "--domain",
        "0,2",
        "--preset",
        "cos-sin2",
        "--format",
        "json",
        "-n",
        "20000",
        "-m",
        "8",
    ]);
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 4);
    for r in rows {
        assert_eq!(r["exact"], Value::Null, "{r}");
        assert_eq!(r["null_samples"], 0, "{r}");
        // ∫_0^2 (x − 1) dx = 0: within 6 standard errors (p < 2·10⁻⁹ each).
        let z = num(r, "estimate") / num(r, "std_error");
        assert!(z.abs() < 6.0, "{r}");
    }
}

#[test]
fn bad_integrate_inputs_exit_2_with_one_error_line() {
    let base = ["integrate", "-n", "1000"];
    let with = |extra: &[&'static str]| [&base[..], extra].concat();
    fails_one_line(&with(&["-m", "0"]), &["M"]);
    fails_one_line(&["integrate", "-n", "0"], &["N"]);
    fails_one_line(&with(&["--f", "x+"]), &["x+"]);
    fails_one_line(&with(&["--proposal", "gauss:0,-1"]), &["gauss:0,-1"]);
    fails_one_line(&with(&["--domain", "2,1"]), &["[2, 1]"]);
    // An unknown choice is one line that names the choices.
    fails_one_line(
        &with(&["--method", "nope"]),
        &[
            "nope",
            "--method",
            "expected one of",
            "uniform",
            "is",
            "ris",
        ],
    );
}

// ---------------------------------------------------------------------------------------------
// tradeoff
// ---------------------------------------------------------------------------------------------

const TRADEOFF: [&str; 9] = [
    "tradeoff",
    "--seconds-per-point",
    "0.02",
    "--m-values",
    "1,2,4",
    "--budget",
    "1",
    "--target-error",
    "0.01",
];

#[test]
fn tradeoff_json_has_the_models_sweep_and_answers() {
    let v = json(&[&TRADEOFF[..], &["--format", "json"]].concat());
    for key in [
        "t_x",
        "t_y",
        "predicted_optimal_m",
        "measured_optimal_m",
        "sweep",
        "answers",
    ] {
        assert!(v.get(key).is_some(), "no `{key}` in {v}");
    }
    assert!(num(&v, "t_x") > 0.0 && num(&v, "t_y") >= 0.0, "{v}");
    let sweep = v["sweep"].as_array().unwrap();
    assert_eq!(sweep.len(), 3);
    for (p, m) in sweep.iter().zip([1, 2, 4]) {
        assert_eq!(p["m"], m);
        assert_eq!(p["estimator"], "ris");
    }
    // The measured optimum is the swept M whose reported efficiency is the largest, and each
    // efficiency is 1/(variance per sample · seconds per sample) of its own point (both read
    // from the report: this holds whatever the timings were).
    let efficiency = |p: &Value| {
        let e = num(p, "efficiency");
        let direct = 1.0 / (num(p, "variance_per_sample") * num(p, "seconds_per_sample"));
        assert!((e - direct).abs() <= 1e-12 * direct, "{p}");
        e
    };
    let best = sweep
        .iter()
        .max_by(|a, b| efficiency(a).total_cmp(&efficiency(b)))
        .unwrap();
    assert_eq!(v["measured_optimal_m"], best["m"], "{v}");
    let answers = v["answers"].as_array().unwrap();
    assert!(!answers.is_empty());
    for a in answers {
        assert!(a["n_at_budget"].as_u64().is_some(), "{a}");
        assert!(a["std_error_at_budget"].as_f64().is_some(), "{a}");
        assert!(a["seconds_for_target"].as_f64().is_some(), "{a}");
        assert!(a["n_for_target"].as_u64().is_some(), "{a}");
    }
}

#[test]
fn tradeoff_csv_and_table() {
    let csv = ok(&[&TRADEOFF[..], &["--format", "csv"]].concat());
    let lines: Vec<&str> = csv.lines().collect();
    assert!(
        lines[0].starts_with("method,m,n,estimate,std_error"),
        "{csv}"
    );
    let rows: Vec<&str> = lines[1..]
        .iter()
        .copied()
        .filter(|l| !l.starts_with('#'))
        .collect();
    // Two baselines and the three swept M.
    assert_eq!(rows.len(), 5, "{csv}");
    let cols = lines[0].split(',').count();
    assert!(rows.iter().all(|r| r.split(',').count() == cols), "{csv}");
    for key in ["t_x", "t_y", "predicted_optimal_m", "measured_optimal_m"] {
        assert!(
            lines.iter().any(|l| l.starts_with(&format!("# {key},"))),
            "{csv}"
        );
    }

    let table = ok(&TRADEOFF);
    assert!(
        table.lines().next().unwrap().starts_with("method"),
        "{table}"
    );
    for w in [
        "uniform",
        "is",
        "ris",
        "predicted_optimal_m",
        "measured_optimal_m",
        "budget",
        "error",
    ] {
        assert!(table.contains(w), "table should mention `{w}`:\n{table}");
    }
}

#[test]
fn bad_tradeoff_inputs_exit_2_with_one_error_line() {
    let base = ["tradeoff", "--seconds-per-point", "0.02"];
    let with = |extra: &[&'static str]| [&base[..], extra].concat();
    fails_one_line(&with(&["--m-values", "0,2"]), &["M"]);
    fails_one_line(&with(&["--budget=-1"]), &["budget"]);
    fails_one_line(&with(&["--target-error", "0"]), &["target error"]);
    fails_one_line(&with(&["--domain", "2,1"]), &["[2, 1]"]);
    // Written with a space, `-1` is taken for an option by the argument parser: still a
    // usage error with exit code 2, but its message does not name the budget.
    let e = fails(&with(&["--budget", "-1"]));
    assert!(e.contains("-1"), "{e}");
}

// ---------------------------------------------------------------------------------------------
// stability
// ---------------------------------------------------------------------------------------------

/// `ris-lab stability` runs every case of the library's list, in its order, and each passes.
#[test]
fn stability_json_exits_0() {
    let help = ok(&["--help"]);
    assert!(
        help.lines()
            .any(|l| l.trim_start().starts_with("stability")),
        "no `stability` subcommand in\n{help}"
    );
    let v = json(&["stability", "--format", "json"]);
    let cases = v.as_array().expect("a JSON list of cases");
    let names: Vec<&str> = cases.iter().filter_map(|c| c["name"].as_str()).collect();
    assert_eq!(names, ris_lab::core::stability::names(), "{v}");
    for c in cases {
        assert_eq!(c["pass"], true, "{c}");
        for key in ["expected", "observed"] {
            assert!(c[key].as_str().is_some_and(|t| !t.is_empty()), "{c}");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Numbers that overflow, fits without points, questions beyond the limits
// ---------------------------------------------------------------------------------------------

/// Every `null` among `keys` of `v` is explained by a warning in `warnings` that mentions
/// `word`.
fn null_is_warned(v: &Value, keys: &[&str], warnings: &[String], word: &str) {
    for key in keys {
        if v[key].is_null() {
            assert!(
                warnings.iter().any(|w| w.contains(word)),
                "`{key}` is null in {v} without a warning about `{word}`: {warnings:?}"
            );
        }
    }
}

fn strings(v: &Value) -> Vec<String> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap().to_string())
        .collect()
}

#[test]
fn an_overflowed_variance_is_warned_about() {
    for f in ["1e200*x", "1e300*x"] {
        let args = [
            "integrate",
            "-n",
            "2000",
            "-m",
            "4",
            "--domain",
            "0,1",
            "--proposal",
            "uniform",
            "--target",
            "1",
            "--f",
            f,
        ];
        let v = json(&[&args[..], &["--format", "json"]].concat());
        for r in v.as_array().unwrap() {
            assert!(r["variance"].is_null(), "{r}");
            let w = strings(&r["warnings"]);
            null_is_warned(r, &["variance", "std_error"], &w, "variance");
            assert!(w.iter().any(|w| w.contains("1.8e308")), "{w:?}");
        }
        // The table shows `-` and says why on stderr; no hundreds of digits.
        let o = run(&args);
        let (out, err) = (stdout(&o), common::stderr(&o));
        assert!(o.status.success(), "{err}");
        assert!(
            err.contains("warning:") && err.contains("variance"),
            "{err}"
        );
        assert!(!out.contains("warning"), "warnings belong on stderr: {out}");
        assert!(out.lines().all(|l| l.len() < 200), "{out}");
        let csv = ok(&[&args[..], &["--format", "csv"]].concat());
        assert!(
            csv.contains("1.8e308"),
            "the CSV's warnings column says why: {csv}"
        );
    }
    let base = [
        "tradeoff",
        "--seconds-per-point",
        "0.05",
        "--m-values",
        "1,4",
    ];
    for extra in [
        &["--f", "1e200*x"][..],
        &[
            "--target",
            "1e300",
            "--f",
            "1e300",
            "--proposal",
            "gauss:0.5,0.02",
        ][..],
    ] {
        let v = json(&[&base[..], extra, &["--format", "json"]].concat());
        let w = strings(&v["warnings"]);
        for p in v["sweep"]
            .as_array()
            .unwrap()
            .iter()
            .chain(v["baselines"].as_array().unwrap())
        {
            null_is_warned(p, &["std_error", "variance_per_sample"], &w, "variance");
            null_is_warned(p, &["efficiency"], &w, "efficiency");
            assert!(
                p["efficiency"] != 0.0,
                "an overflow is not an efficiency of 0: {p}"
            );
        }
        null_is_warned(&v, &["a", "b", "predicted_optimal_m"], &w, "model");
        null_is_warned(&v, &["measured_optimal_m"], &w, "measured optimal M");
    }
}

#[test]
fn a_sweep_without_points_fits_nothing_and_says_why() {
    let args = [
        "tradeoff",
        "--seconds-per-point",
        "0.05",
        "--m-values",
        "1e10",
    ];
    let o = run(&args);
    let (out, err) = (stdout(&o), common::stderr(&o));
    assert!(o.status.success(), "{err}");
    assert!(!out.contains("warning"), "warnings belong on stderr: {out}");
    for bad in ["inf", "∞", "e-308"] {
        assert!(!out.contains(bad), "`{bad}` in {out}");
    }
    assert!(out.contains("t_x = - s, t_y = - s"), "{out}");
    assert!(out.contains("measured_optimal_m = -"), "{out}");
    assert!(
        err.contains("cost model") && err.contains("no measured point"),
        "{err}"
    );
    assert!(!err.contains("fitted as 0"), "{err}");
    let v = json(&[&args[..], &["--format", "json"]].concat());
    assert_eq!(v["sweep"], Value::Array(vec![]));
    for key in [
        "t_x",
        "t_y",
        "a",
        "b",
        "predicted_optimal_m",
        "measured_optimal_m",
    ] {
        assert!(v[key].is_null(), "`{key}` in {v}");
    }
    // One M value: a measured optimum, but no model through one point.
    let v = json(&[
        "tradeoff",
        "--seconds-per-point",
        "0.05",
        "--m-values",
        "4",
        "--format",
        "json",
    ]);
    assert_eq!(v["measured_optimal_m"], 4, "{v}");
    assert!(v["t_x"].is_null() && v["a"].is_null(), "{v}");
    let w = strings(&v["warnings"]);
    assert!(
        w.iter()
            .any(|w| w.contains("points at 1 M value and this needs 2")),
        "{w:?}"
    );
}

#[test]
fn the_budget_is_a_time() {
    let base = ["tradeoff", "--seconds-per-point", "0.02"];
    for b in ["0", "-1", "1e300", "nan"] {
        let arg = format!("--budget={b}");
        let e = fails_one_line(
            &[&base[..], &[arg.as_str()]].concat(),
            &["budget (seconds)"],
        );
        assert!(!e.contains("standard error"), "{e}");
    }
}

#[test]
fn questions_beyond_the_limit_of_n_are_not_answered() {
    let base = [
        "tradeoff",
        "--seconds-per-point",
        "0.02",
        "--m-values",
        "1,4",
    ];
    for extra in [&["--target-error", "1e-300"][..], &["--budget", "3e9"][..]] {
        let o = run(&[&base[..], extra].concat());
        let (out, err) = (stdout(&o), common::stderr(&o));
        assert!(o.status.success(), "{err}");
        assert!(!out.contains(&u64::MAX.to_string()), "a saturated N: {out}");
        assert!(!out.contains("N = "), "an answer beyond the limit: {out}");
        assert!(
            err.contains("not answered") && err.contains("10^12"),
            "{err}"
        );
        let v = json(&[&base[..], extra, &["--format", "json"]].concat());
        for a in v["answers"].as_array().unwrap() {
            for key in ["n_at_budget", "n_for_target"] {
                assert!(a[key].is_null(), "{a}");
            }
        }
    }
    let e = strings(
        &json(&[&base[..], &["--target-error", "1e-300", "--format", "json"]].concat())["warnings"],
    );
    assert!(
        e.iter()
            .any(|w| w.contains("10^600") || w.contains("10^601")),
        "{e:?}"
    );
}

#[test]
fn the_sweep_reports_its_wall_time_and_what_the_seconds_per_point_cover() {
    let args = [
        "tradeoff",
        "--seconds-per-point",
        "0.01",
        "--m-values",
        "1,2,4",
    ];
    let v = json(&[&args[..], &["--format", "json"]].concat());
    let (wall, distance) = (num(&v, "wall_seconds"), num(&v, "distance_seconds"));
    // Five points of 0.01 s sampling each, plus the exact densities of three M values.
    assert!(
        wall >= 5.0 * 0.01 && distance > 0.0 && distance < wall,
        "{v}"
    );
    let table = ok(&args);
    assert!(
        table.contains("wall time") && table.contains("5 points × 0.01 s"),
        "{table}"
    );
    let help = ok(&["tradeoff", "--help"]);
    assert!(
        help.contains("exact output density") && help.contains("wall time"),
        "{help}"
    );
}
