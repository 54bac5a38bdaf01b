//! End-to-end tests of the `ris-lab sample` and `ris-lab presets` commands: they run the
//! binary and check its output, its exit codes and its error messages.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
use std::path::PathBuf;

use serde_json::Value;

use crate::common;
use common::{assert_mentions, fails, fails_one_line, ok};

const PRESETS: [&str; 6] = [
    "egsr2005-fig1",
    "cos-sin2",
    "x2sinx",
    "gauss-to-uniform",
    "missing-support",
    "too-few-candidates",
];

/// One CSV row of `sample`.
#[derive(Debug, Clone, Copy)]
struct Row {
    lo: f64,
    hi: f64,
    count: u64,
    density: f64,
    exact: f64,
    target: f64,
}

impl Row {
    fn width(&self) -> f64 {
        self.hi - self.lo
    }
    fn mid(&self) -> f64 {
        0.5 * (self.lo + self.hi)
    }
}

fn parse_csv(text: &str) -> Vec<Row> {
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("lo,hi,count,density,exact,target"));
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), 6, "row `{l}` should have 6 fields");
            let num = |i: usize| -> f64 {
                f[i].parse()
                    .unwrap_or_else(|_| panic!("field {i} of `{l}` is not a number"))
            };
            Row {
                lo: num(0),
                hi: num(1),
                count: f[2].parse().expect("count is an integer"),
                density: num(3),
                exact: num(4),
                target: num(5),
            }
        })
        .collect()
}

/// `ris-lab sample ARGS` as CSV rows.
fn sample_csv(args: &[&str]) -> Vec<Row> {
    let mut all = vec!["sample"];
    all.extend_from_slice(args);
    parse_csv(&ok(&all))
}

/// `ris-lab sample ARGS --format json` parsed.
fn sample_json(args: &[&str]) -> Value {
    let mut all = vec!["sample"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--format", "json"]);
    serde_json::from_str(&ok(&all)).expect("sample --format json prints JSON")
}

fn integral(rows: &[Row], col: impl Fn(&Row) -> f64) -> f64 {
    rows.iter().map(|r| col(r) * r.width()).sum()
}

fn total_count(rows: &[Row]) -> u64 {
    rows.iter().map(|r| r.count).sum()
}

/// Bins are contiguous, increasing and cover [a, b].
fn assert_tiles(rows: &[Row], a: f64, b: f64) {
    let first = rows.first().expect("at least one bin");
    let last = rows.last().unwrap();
    assert!(
        (first.lo - a).abs() < 1e-12,
        "first bin starts at {}",
        first.lo
    );
    assert!((last.hi - b).abs() < 1e-12, "last bin ends at {}", last.hi);
    for r in rows {
        assert!(r.hi > r.lo, "empty bin {r:?}");
    }
    for w in rows.windows(2) {
        assert_eq!(
            w[0].hi, w[1].lo,
            "bins {:?} and {:?} do not touch",
            w[0], w[1]
        );
    }
}

fn assert_close(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol,
        "{what}: got {got}, want {want} (± {tol})"
    );
}

/// A file under the temp dir with a name unique to this process and `tag`.
struct TempFile(PathBuf);

impl TempFile {
    fn new(tag: &str, contents: &str) -> TempFile {
        let path = common::kept_dir("cli-sample").join(format!("{tag}.toml"));
        std::fs::write(&path, contents).expect("writing a temp file");
        TempFile(path)
    }
    fn path(&self) -> &str {
        self.0.to_str().expect("temp path is UTF-8")
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

// ---------------------------------------------------------------- happy paths

#[test]
fn presets_lists_the_shipped_presets_with_descriptions() {
    let out = ok(&["presets"]);
    for name in PRESETS {
        let line = out
            .lines()
            .find(|l| l.split_whitespace().next() == Some(name))
            .unwrap_or_else(|| panic!("`{name}` is not listed in:\n{out}"));
        let description = line[name.len()..].trim();
        assert!(
            !description.is_empty(),
            "`{name}` has no description: `{line}`"
        );
    }
}

#[test]
fn default_csv_is_a_normalised_histogram_on_the_preset_domain() {
    let rows = sample_csv(&["-n", "20000"]);
    assert_eq!(rows.len(), 64);
    assert_eq!(total_count(&rows), 20000, "no null samples for this preset");
    assert_tiles(&rows, 0.0, FRAC_PI_2);
    assert_close(integral(&rows, |r| r.density), 1.0, 1e-12, "∫ density");
    assert_close(integral(&rows, |r| r.exact), 1.0, 1e-6, "∫ exact");
    assert_close(integral(&rows, |r| r.target), 1.0, 1e-6, "∫ target");
    for r in &rows {
        assert!(r.exact > 0.0 && r.target > 0.0, "bad row {r:?}");
        let from_count = r.count as f64 / (20000.0 * r.width());
        assert_close(r.density, from_count, 1e-12, "density = count/(N·width)");
    }
}

#[test]
fn json_has_the_documented_keys_and_equal_length_arrays() {
    let doc = sample_json(&["-n", "5000", "--seed", "7"]);
    for key in ["m", "n", "seed", "null_samples", "seconds"] {
        assert!(doc.get(key).is_some(), "key `{key}` missing from {doc}");
    }
    assert_eq!(doc["m"], 8, "the preset's M");
    assert_eq!(doc["n"], 5000);
    assert_eq!(doc["seed"], 7);
    assert_eq!(doc["null_samples"], 0);
    assert!(doc["seconds"].as_f64().is_some_and(|s| s >= 0.0));
    for key in ["lo", "hi", "count", "density", "exact", "target"] {
        let arr = doc[key]
            .as_array()
            .unwrap_or_else(|| panic!("`{key}` is not an array"));
        assert_eq!(arr.len(), 64, "`{key}` has one entry per bin");
    }
    let counts: u64 = doc["count"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_u64().unwrap())
        .sum();
    assert_eq!(counts, 5000);

    let doc = sample_json(&["-n", "5000", "--bins", "10"]);
    for key in ["lo", "hi", "count", "density", "exact", "target"] {
        assert_eq!(
            doc[key].as_array().unwrap().len(),
            10,
            "`{key}` with --bins 10"
        );
    }
}

#[test]
fn bins_option_sets_the_csv_rows() {
    let rows = sample_csv(&["-n", "2000", "--bins", "10"]);
    assert_eq!(rows.len(), 10);
    assert_tiles(&rows, 0.0, FRAC_PI_2);
}

#[test]
fn same_seed_gives_identical_output_whatever_the_thread_count() {
    for method in ["batch", "streaming"] {
        let run_with = |threads: &str, seed: &str| {
            ok(&[
                "sample",
                "-n",
                "20000",
                "--seed",
                seed,
                "--method",
                method,
                "--threads",
                threads,
            ])
        };
        let one = run_with("1", "42");
        let two = run_with("2", "42");
        assert_eq!(one, two, "{method}: --threads 1 and 2 differ");
        let other = run_with("2", "43");
        let counts = |t: &str| parse_csv(t).iter().map(|r| r.count).collect::<Vec<_>>();
        assert_ne!(
            counts(&one),
            counts(&other),
            "{method}: seeds 42 and 43 give the same counts"
        );
    }
}

#[test]
fn preset_option_chooses_the_domain() {
    let rows = sample_csv(&["-n", "5000", "--preset", "x2sinx"]);
    assert_tiles(&rows, 0.0, 2.0);
    assert_eq!(total_count(&rows), 5000);
    assert_close(integral(&rows, |r| r.exact), 1.0, 1e-6, "∫ exact");
    let doc = sample_json(&["-n", "1000", "--preset", "x2sinx"]);
    assert_eq!(doc["m"], 100);
    assert_eq!(doc["preset"], "x2sinx");
}

#[test]
fn domain_option_overrides_the_preset() {
    let rows = sample_csv(&["-n", "5000", "--domain", "0,pi/4"]);
    assert_tiles(&rows, 0.0, FRAC_PI_4);
    assert_eq!(total_count(&rows), 5000);
    assert_close(integral(&rows, |r| r.target), 1.0, 1e-6, "∫ target");
}

#[test]
fn target_option_overrides_the_preset() {
    let rows = sample_csv(&["-n", "5000", "--target", "x^2"]);
    let l3 = FRAC_PI_2.powi(3);
    for r in &rows {
        // Bin average of 3x²/L³ on [lo, hi].
        let want = (r.hi.powi(3) - r.lo.powi(3)) / (r.width() * l3);
        assert_close(r.target, want, 1e-6, "normalised x² bin average");
    }
    assert_close(integral(&rows, |r| r.exact), 1.0, 1e-6, "∫ exact");
    let doc = sample_json(&["-n", "1000", "--target", "x^2"]);
    assert_eq!(doc["target_expression"], "x^2");
}

#[test]
fn proposal_on_part_of_the_domain_never_reaches_the_rest() {
    let rows = sample_csv(&["-n", "5000", "--proposal", "uniform:0,0.5"]);
    assert_tiles(&rows, 0.0, FRAC_PI_2);
    assert_eq!(total_count(&rows), 5000);
    for r in rows.iter().filter(|r| r.lo >= 0.5) {
        assert_eq!(r.count, 0, "bin {r:?} lies above 0.5");
        assert_eq!(r.exact, 0.0, "exact density above 0.5: {r:?}");
    }
    assert!(rows.iter().any(|r| r.hi <= 0.5 && r.count > 0));
}

#[test]
fn m_1_reproduces_the_uniform_proposal() {
    let rows = sample_csv(&["-n", "5000", "-m", "1"]);
    for r in &rows {
        assert_close(
            r.exact,
            2.0 / PI,
            1e-9,
            "M = 1: exact = proposal density 2/π",
        );
    }
}

#[test]
fn linear_proposal() {
    let rows = sample_csv(&["-n", "5000", "-m", "1", "--proposal", "linear"]);
    assert_eq!(total_count(&rows), 5000);
    let l2 = FRAC_PI_2 * FRAC_PI_2;
    for r in &rows {
        // Bin average of 2x/L².
        assert_close(r.exact, 2.0 * r.mid() / l2, 1e-6, "M = 1, linear proposal");
    }
    // Candidates near 0 are rare: the first quarter gets about 1/16 of them.
    let low: u64 = rows[..16].iter().map(|r| r.count).sum();
    assert!(low < 5000 / 8, "{low} outputs in the first quarter");
}

#[test]
fn gauss_proposal() {
    let rows = sample_csv(&["-n", "5000", "-m", "1", "--proposal", "gauss:0.7,0.3"]);
    assert_eq!(total_count(&rows), 5000);
    assert_close(integral(&rows, |r| r.exact), 1.0, 1e-6, "∫ exact");
    let peak = rows
        .iter()
        .max_by(|a, b| a.exact.total_cmp(&b.exact))
        .unwrap();
    assert!(
        peak.lo <= 0.7 + 1e-9 && 0.7 <= peak.hi + 1e-9,
        "M = 1: the exact density should peak at μ = 0.7, peaks in {peak:?}"
    );
    // With the default M the run works as well.
    let rows = sample_csv(&["-n", "5000", "--proposal", "gauss:0.7,0.3"]);
    assert_eq!(total_count(&rows), 5000);
    assert_close(integral(&rows, |r| r.exact), 1.0, 1e-6, "∫ exact");
}

#[test]
fn expr_proposal() {
    let rows = sample_csv(&["-n", "5000", "-m", "1", "--proposal", "expr:1+x"]);
    assert_eq!(total_count(&rows), 5000);
    let norm = FRAC_PI_2 + FRAC_PI_2 * FRAC_PI_2 / 2.0;
    for r in &rows {
        assert_close(r.exact, (1.0 + r.mid()) / norm, 1e-6, "M = 1, p ∝ 1 + x");
    }
    let rows = sample_csv(&["-n", "5000", "--proposal", "expr:1+x"]);
    assert_eq!(total_count(&rows), 5000);
}

#[test]
fn target_zero_on_part_of_the_domain_gives_null_samples() {
    let n = 20000;
    let doc = sample_json(&["-n", "20000", "-m", "1", "--target", "max(x-1,0)"]);
    let nulls = doc["null_samples"]
        .as_u64()
        .expect("null_samples is a count");
    assert!(nulls > 0, "g = 0 on [0, 1): some outputs must be null");
    let counts: Vec<u64> = doc["count"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_u64().unwrap())
        .collect();
    assert_eq!(counts.iter().sum::<u64>(), n - nulls);
    // With M = 1 a candidate is kept when g > 0: about (π/2 − 1)/(π/2) of them.
    let kept = (n - nulls) as f64 / n as f64;
    assert_close(
        kept,
        1.0 - 1.0 / FRAC_PI_2,
        0.03,
        "fraction of non-null outputs",
    );
    // No output where g = 0.
    let lo = doc["lo"].as_array().unwrap();
    let hi = doc["hi"].as_array().unwrap();
    for k in 0..counts.len() {
        if hi[k].as_f64().unwrap() <= 1.0 {
            assert_eq!(counts[k], 0, "output in [{}, {}] where g = 0", lo[k], hi[k]);
        }
    }
}

#[test]
fn counts_in_scientific_and_power_notation() {
    for n in ["1e4", "10^4", "10_000"] {
        let doc = sample_json(&["-n", n, "--bins", "8"]);
        assert_eq!(doc["n"], 10000, "-n {n}");
        let counts: u64 = doc["count"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c.as_u64().unwrap())
            .sum();
        assert_eq!(counts, 10000, "-n {n}");
    }
}

#[test]
fn help_succeeds() {
    let top = ok(&["--help"]);
    assert!(top.contains("sample") && top.contains("presets"), "{top}");
    let sub = ok(&["sample", "--help"]);
    for opt in [
        "--preset",
        "--target",
        "--proposal",
        "--domain",
        "--seed",
        "--format",
    ] {
        assert!(sub.contains(opt), "sample --help should mention {opt}");
    }
}

// ---------------------------------------------------------------- bad input

#[test]
fn zero_m_n_or_bins_are_rejected() {
    let e = fails_one_line(&["sample", "-n", "100", "-m", "0"]);
    assert_mentions(&e, &["M"]);
    let e = fails_one_line(&["sample", "-n", "0"]);
    assert_mentions(&e, &["N"]);
    let e = fails_one_line(&["sample", "-n", "100", "--bins", "0"]);
    assert_mentions(&e, &["bins"]);
}

#[test]
fn unknown_preset_lists_the_known_ones() {
    let e = fails_one_line(&["sample", "-n", "100", "--preset", "nope"]);
    assert_mentions(&e, &["nope"]);
    assert_mentions(&e, &PRESETS);
}

#[test]
fn bad_domains_are_rejected() {
    let e = fails_one_line(&["sample", "-n", "100", "--domain", "1,0"]);
    assert_mentions(&e, &["domain"]);
    let e = fails_one_line(&["sample", "-n", "100", "--domain", "0,1/0"]);
    assert_mentions(&e, &["domain", "finite"]);
    let e = fails_one_line(&["sample", "-n", "100", "--domain", "0,inf"]);
    assert_mentions(&e, &["inf"]);
    let e = fails_one_line(&["sample", "-n", "100", "--domain", "5"]);
    assert_mentions(&e, &["domain", "A,B"]);
}

#[test]
fn bad_proposals_are_rejected() {
    let e = fails_one_line(&["sample", "-n", "100", "--proposal", "gauss:1"]);
    assert_mentions(&e, &["proposal", "gauss"]);
    let e = fails_one_line(&["sample", "-n", "100", "--proposal", "nope"]);
    assert_mentions(&e, &["proposal", "nope"]);
    let e = fails_one_line(&["sample", "-n", "100", "--proposal", "uniform:2,3"]);
    assert_mentions(&e, &["proposal", "domain"]);
}

#[test]
fn bad_targets_are_rejected() {
    let e = fails_one_line(&["sample", "-n", "100", "--target", "cos(y)"]);
    assert_mentions(&e, &["cos(y)", "position"]);
    let e = fails_one_line(&["sample", "-n", "100", "--target", "sin(x"]);
    assert_mentions(&e, &["sin(x"]);
    let e = fails_one_line(&["sample", "-n", "100", "--target", "x-1"]);
    assert_mentions(&e, &["negative", "x ="]);
    let e = fails_one_line(&["sample", "-n", "100", "--target", "1/x", "--domain", "0,1"]);
    assert_mentions(&e, &["x = 0"]);
    assert!(
        ["inf", "NaN", "∞"].iter().any(|w| e.contains(w)),
        "`{e}` should say the value is not finite"
    );
}

#[test]
fn unknown_method_is_a_usage_error() {
    let e = fails(&["sample", "-n", "100", "--method", "fast"]);
    assert!(e.starts_with("error:"), "{e}");
    assert!(e.contains("fast"), "{e}");
}

#[test]
fn missing_preset_file_is_rejected() {
    let e = fails_one_line(&["sample", "-n", "100", "--preset-file", "/nonexistent.toml"]);
    assert_mentions(&e, &["/nonexistent.toml"]);
}

const BROKEN_TOML: &str = "[[preset]]\nname = \"broken\"\ntitle = \n";

/// Exit code, prefix and no panic; the one-line rule is checked by the test below.
#[test]
fn broken_preset_file_is_rejected() {
    let f = TempFile::new("broken", BROKEN_TOML);
    let e = fails(&["sample", "-n", "100", "--preset-file", f.path()]);
    assert!(e.starts_with("error:"), "{e}");
    assert_mentions(&e, &[f.path(), "TOML"]);
}

#[test]
fn broken_preset_file_error_is_one_line() {
    let f = TempFile::new("broken-one-line", BROKEN_TOML);
    let e = fails_one_line(&["sample", "-n", "100", "--preset-file", f.path()]);
    assert_mentions(&e, &[f.path(), "TOML"]);
}

#[test]
fn preset_file_with_a_bad_expression_is_rejected() {
    let f = TempFile::new(
        "bad-expr",
        "[[preset]]\nname = \"bad-expr\"\ntitle = \"t\"\ndescription = \"d\"\n\
         target = \"sin(x\"\nproposal = \"uniform\"\ndomain = [\"0\", \"1\"]\nm = 4\n",
    );
    // Alone (its first preset is used) and named.
    for args in [
        vec!["sample", "-n", "100", "--preset-file", f.path()],
        vec![
            "sample",
            "-n",
            "100",
            "--preset-file",
            f.path(),
            "--preset",
            "bad-expr",
        ],
        vec![
            "sample",
            "-n",
            "100",
            "--preset-file",
            f.path(),
            "--preset",
            "cos-sin2",
        ],
    ] {
        let e = fails_one_line(&args);
        assert_mentions(&e, &[f.path(), "bad-expr", "sin(x"]);
    }
}

#[test]
fn good_preset_file_is_used() {
    let f = TempFile::new(
        "good",
        "[[preset]]\nname = \"mine\"\ntitle = \"t\"\ndescription = \"my own preset\"\n\
         target = \"x\"\nproposal = \"uniform\"\ndomain = [\"0\", \"3\"]\nm = 2\n",
    );
    let listed = ok(&["presets", "--preset-file", f.path()]);
    assert!(
        listed
            .lines()
            .any(|l| l.starts_with("mine") && l.contains("my own preset")),
        "{listed}"
    );
    let doc = sample_json(&["-n", "1000", "--preset-file", f.path()]);
    assert_eq!(doc["preset"], "mine");
    assert_eq!(doc["m"], 2);
    assert_eq!(doc["domain"][1], 3.0);
}

/// The binary gives the same samples at every vector level, forced with `RIS_LAB_SIMD`
/// (so a CPU without AVX2 runs the baseline and gets what this one gets): a built-in
/// target and a user expression, batch and streaming, byte for byte.
#[test]
fn every_vector_level_samples_the_same() {
    let cases: [&[&str]; 3] = [
        &["sample", "-n", "20000", "-m", "32", "--format", "csv"],
        &[
            "sample",
            "-n",
            "5000",
            "-m",
            "300",
            "--method",
            "streaming",
            "--format",
            "csv",
        ],
        &[
            "sample",
            "-n",
            "5000",
            "-m",
            "16",
            "--target",
            "exp(-x^2)*cos(3*x)^2+0.1",
            "--domain",
            "-2,2",
            "--proposal",
            "gauss:0.2,0.8",
            "--format",
            "csv",
        ],
    ];
    for args in cases {
        let at = |level: &str| {
            let o = common::bin()
                .args(args)
                .env("RIS_LAB_SIMD", level)
                .output()
                .unwrap();
            assert!(o.status.success(), "{level}: {}", common::stderr(&o));
            common::stdout(&o)
        };
        let want = at("baseline");
        for level in ["avx2", "avx512", "auto"] {
            assert_eq!(at(level), want, "{args:?} at {level}");
        }
    }
}
// ---------------------------------------------------------------------------------------------
// Targets at the ends of f64: far domains, subnormal values, spikes, narrow proposals
// ---------------------------------------------------------------------------------------------

fn column(v: &Value, key: &str) -> Vec<f64> {
    v[key]
        .as_array()
        .unwrap_or_else(|| panic!("no `{key}` column in {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn warnings_of(v: &Value) -> Vec<String> {
    v["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap().to_string())
        .collect()
}

#[test]
fn a_domain_far_from_0_is_normalised() {
    let v: Value = serde_json::from_str(&ok(&[
        "sample",
        "-n",
        "2000",
        "-m",
        "4",
        "--bins",
        "4",
        "--target",
        "1",
        "--proposal",
        "uniform",
        "--domain",
        "1e300,1.0000000000001e300",
        "--format",
        "json",
    ]))
    .unwrap();
    let w = warnings_of(&v);
    assert!(w.iter().all(|w| !w.contains("is 0 at all")), "{w:?}");
    let width = 1.0000000000001e300 - 1e300;
    for key in ["target", "exact"] {
        let col = column(&v, key);
        let mass: f64 = col.iter().map(|d| d * width / 4.0).sum();
        assert!((mass - 1.0).abs() < 1e-6, "{key}: mass {mass}: {col:?}");
    }
}

#[test]
fn a_positive_target_too_small_to_normalise_is_not_called_0() {
    for target in ["1e-320", "5e-324*x"] {
        let v: Value = serde_json::from_str(&ok(&[
            "sample",
            "-n",
            "2000",
            "-m",
            "4",
            "--bins",
            "4",
            "--target",
            target,
            "--proposal",
            "uniform",
            "--domain",
            "0,1",
            "--format",
            "json",
        ]))
        .unwrap();
        assert!(v["target"].is_null(), "{v}");
        let w = warnings_of(&v);
        assert!(
            w.iter().all(|w| !w.contains("is 0 at all")),
            "{target}: {w:?}"
        );
        assert!(
            w.iter()
                .any(|w| w.contains("positive") && w.contains("underflows")),
            "{target}: {w:?}"
        );
    }
}

#[test]
fn a_spike_narrower_than_a_bin_keeps_its_mass_in_the_bins() {
    for bins in ["3", "4", "64"] {
        let v: Value = serde_json::from_str(&ok(&[
            "sample",
            "-n",
            "2000",
            "-m",
            "4",
            "--bins",
            bins,
            "--target",
            "exp(-(x-0.5)^2/1e-14)",
            "--proposal",
            "uniform",
            "--domain",
            "0,1",
            "--format",
            "json",
        ]))
        .unwrap();
        let k: f64 = bins.parse().unwrap();
        let target = column(&v, "target");
        let mass: f64 = target.iter().map(|d| d / k).sum();
        assert!((mass - 1.0).abs() < 1e-6, "{bins} bins: target mass {mass}");
        // SIR output has the spike's small mass (nearly every draw is a null sample).
        let exact: f64 = column(&v, "exact").iter().map(|d| d / k).sum();
        assert!(
            exact > 0.0 && exact < 1e-3,
            "{bins} bins: exact mass {exact}"
        );
    }
}

#[test]
fn a_kde_bandwidth_below_the_limit_is_raised_and_said() {
    let v: Value = serde_json::from_str(&ok(&[
        "sample",
        "-n",
        "20000",
        "-m",
        "4",
        "--bins",
        "4",
        "--proposal",
        "gauss:0.5,1e-10",
        "--domain",
        "0,1",
        "--target",
        "1",
        "--kde",
        "--format",
        "json",
    ]))
    .unwrap();
    let h = v["kde"]["bandwidth"].as_f64().unwrap();
    // The documented minimum: a quarter of one of the 4096 fine bins.
    assert!(h >= 0.25 / 4096.0, "bandwidth {h}");
    let w = warnings_of(&v);
    assert!(
        w.iter().any(|w| w.contains("rule-of-thumb KDE bandwidth")),
        "{w:?}"
    );
    assert!(w.iter().any(|w| w.contains("fall between")), "{w:?}");
}
