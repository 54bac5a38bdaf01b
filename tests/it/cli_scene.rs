//! End-to-end tests of `ris-lab scene`: the table and JSON outputs, reproducibility for a
//! seed, RIS with M = 1 equal to IS, the sweeps, and one clear line with exit code 2 for
//! every kind of bad input.

use serde_json::Value;

use crate::common;
use common::{assert_mentions, fails_one_line, json, ok};

fn runs(doc: &Value) -> &Vec<Value> {
    doc["runs"].as_array().expect("runs")
}

#[test]
fn table_lists_every_method() {
    let out = ok(&["scene", "--spp", "8", "--pixels", "32"]);
    let lines: Vec<&str> = out.lines().collect();
    assert!(
        lines[0].starts_with("scene many-lights: 64 emitters"),
        "{out}"
    );
    assert!(lines[0].contains("equal samples, 8 per pixel"), "{out}");
    // With ReSTIR among the methods, its reuse settings come before the header, and the
    // guide's with guided sampling.
    assert!(lines[1].starts_with("restir: spatial 2,8,1"), "{out}");
    assert!(
        lines[2].starts_with("guided: guide 32 bins · defensive 0.1"),
        "{out}"
    );
    let lines = &lines[2..];
    for col in [
        "method",
        "M",
        "spp",
        "mse",
        "bias",
        "± se",
        "seconds",
        "shadow tests",
        "efficiency",
        "vs IS",
    ] {
        assert!(lines[1].contains(col), "{col}: {out}");
    }
    let methods: Vec<&str> = lines[2..]
        .iter()
        .map(|l| l.split_whitespace().next().unwrap())
        .collect();
    assert_eq!(methods, ["is", "ris", "streaming-ris", "guided", "restir"]);
    assert!(lines[2].ends_with("1.00×"), "{out}");
    let ris: Vec<&str> = lines[3].split_whitespace().collect();
    assert_eq!((ris[1], ris[2]), ("8", "8"), "{out}");
    // Without -m, guided sampling takes its own M = 1.
    let guided: Vec<&str> = lines[5].split_whitespace().collect();
    assert_eq!(guided[1], "1", "{out}");
}

#[test]
fn json_has_the_documented_keys() {
    let doc = json(&[
        "scene", "--scene", "penumbra", "--spp", "16", "--pixels", "8", "-m", "4", "--format",
        "json",
    ]);
    assert_eq!(doc["scene"], "penumbra");
    assert_eq!(doc["pixels"], 8);
    assert_eq!(doc["equal_time"], false);
    assert_eq!(doc["spp"], 16);
    let r = runs(&doc);
    assert_eq!(r.len(), 5);
    assert_eq!(doc["restir"]["mis"], "pairwise");
    assert_eq!(doc["restir"]["guide"], false);
    assert_eq!(doc["guide"]["bins"], 32);
    assert_eq!(doc["restir"]["spatial"]["k"], 2);
    assert_eq!(doc["restir"]["temporal"], false);
    assert!(doc["restir"]["confidence_cap"].is_null());
    for (run, method) in r
        .iter()
        .zip(["is", "ris", "streaming-ris", "guided", "restir"])
    {
        assert_eq!(run["method"], method);
        assert_eq!(run["runs"], 1);
        // One run: the bias is there, its standard error is absent.
        assert!(run["bias"].is_f64() && run["bias_se"].is_null(), "{run}");
        for key in [
            "m",
            "spp",
            "mse",
            "bias",
            "seconds",
            "shadow_tests",
            "efficiency",
            "efficiency_vs_is",
        ] {
            assert!(run.get(key).is_some(), "{key} missing in {run}");
        }
        assert_eq!(run["spp"], 16);
        assert!(run["mse"].as_f64().unwrap() > 0.0);
        let eff = run["efficiency"].as_f64().unwrap();
        let want = 1.0 / (run["mse"].as_f64().unwrap() * run["seconds"].as_f64().unwrap());
        assert!((eff - want).abs() <= 1e-9 * want, "{eff} vs {want}");
    }
    assert_eq!(r[0]["m"], 1);
    assert_eq!(r[1]["m"], 4);
    assert_eq!(r[0]["efficiency_vs_is"], 1.0);
    // Without IS there is nothing to compare with.
    let doc = json(&[
        "scene", "--scene", "penumbra", "--method", "ris", "--spp", "4", "--pixels", "8",
        "--format", "json",
    ]);
    assert_eq!(runs(&doc).len(), 1);
    assert!(runs(&doc)[0]["efficiency_vs_is"].is_null());
}

/// The per-pixel CSV: pixel centres, the exact reference (checked against the core's, which
/// is independent of any sampling) and each method's mean, then the totals of the JSON.
#[test]
fn csv_has_one_row_per_pixel_and_the_totals_of_the_json() {
    let args = [
        "scene", "--scene", "penumbra", "--spp", "16", "--pixels", "8", "-m", "4",
    ];
    let out = ok(&[&args[..], &["--format", "csv"]].concat());
    let doc = json(&[&args[..], &["--format", "json"]].concat());
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(
        lines[0],
        "x,reference,is_m1,is_m1_std_error,ris_m4,ris_m4_std_error,\
         streaming-ris_m4,streaming-ris_m4_std_error,guided_m4,guided_m4_std_error,\
         restir_m4,restir_m4_std_error"
    );
    let scene = ris_lab::core::scene::Scene::builtin("penumbra").unwrap();
    let reference =
        ris_lab::core::scene::reference(&scene, 8, &ris_lab::core::parallel::Control::new())
            .unwrap();
    for (i, line) in lines[1..9].iter().enumerate() {
        let cells: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        assert_eq!(cells.len(), 12, "{line}");
        assert_eq!(cells[0], (i as f64 + 0.5) / 8.0, "{line}");
        assert_eq!(cells[1], reference[i], "{line}");
        assert!(
            cells[2..].iter().all(|v| v.is_finite() && *v >= 0.0),
            "{line}"
        );
    }
    assert!(
        lines[9].starts_with("# scene=penumbra,emitters=1,occluders=1,seed="),
        "{out}"
    );
    for (line, run) in lines[10..].iter().zip(runs(&doc)) {
        let mse = run["mse"].as_f64().unwrap();
        let name = run["method"].as_str().unwrap();
        assert!(line.starts_with(&format!("# {name},m=")), "{line}");
        // serde_json's float parser may be an ulp off; Rust's reads the CSV exactly.
        let csv_mse: f64 = line
            .split(",mse=")
            .nth(1)
            .and_then(|r| r.split(',').next())
            .and_then(|v| v.parse().ok())
            .unwrap_or(f64::NAN);
        assert!((csv_mse - mse).abs() <= 1e-15 * mse, "{line} vs {mse}");
    }
    assert!(lines[15].starts_with("# restir,\"spatial 2,8,1"), "{out}");
    assert!(lines[16].starts_with("# guide,\"guide 32 bins"), "{out}");
    assert_eq!(lines.len(), 17, "{out}");
}

#[test]
fn equal_samples_are_reproducible() {
    let args = |seed: &'static str| {
        vec![
            "scene", "--spp", "8", "--pixels", "32", "--seed", seed, "--format", "json",
        ]
    };
    let strip = |doc: &Value| {
        runs(doc)
            .iter()
            .map(|r| {
                (
                    r["mse"].as_f64().unwrap().to_bits(),
                    r["shadow_tests"].as_u64().unwrap(),
                    r["spp"].as_u64().unwrap(),
                )
            })
            .collect::<Vec<_>>()
    };
    let a = strip(&json(&args("7")));
    let b = strip(&json(&args("7")));
    assert_eq!(a, b);
    // Nor does the thread count change anything.
    let mut one = args("7");
    one.extend(["--threads", "1"]);
    assert_eq!(strip(&json(&one)), a);
    let c = strip(&json(&args("8")));
    assert_ne!(a, c);
}

#[test]
fn ris_with_one_candidate_reproduces_is() {
    let doc = json(&[
        "scene", "-m", "1", "--spp", "16", "--pixels", "32", "--method", "all", "--format", "json",
    ]);
    let r = runs(&doc);
    assert_eq!(r[1]["m"], 1);
    assert_eq!(r[0]["mse"], r[1]["mse"]);
    assert_eq!(r[0]["shadow_tests"], r[1]["shadow_tests"]);
    assert_eq!(r[0]["occluder_tests"], r[1]["occluder_tests"]);
}

#[test]
fn equal_time_fills_the_budget() {
    let doc = json(&[
        "scene",
        "--scene",
        "penumbra",
        "--time-budget",
        "0.1",
        "--pixels",
        "16",
        "--format",
        "json",
    ]);
    assert_eq!(doc["equal_time"], true);
    assert!(doc["spp"].is_null());
    for r in runs(&doc) {
        let s = r["seconds"].as_f64().unwrap();
        assert!(s > 0.03 && s < 1.0, "{r}");
        assert!(r["spp"].as_u64().unwrap() > 1, "{r}");
    }
}

#[test]
fn sweeps_report_the_best_m() {
    let base = [
        "scene",
        "--scene",
        "penumbra",
        "--pixels",
        "16",
        "--time-budget",
        "0.04",
        "--sweep-m",
        "1,4",
    ];
    let mut args = base.to_vec();
    args.extend(["--format", "json"]);
    let doc = json(&args);
    assert_eq!(doc["is"]["method"], "is");
    assert_eq!(doc["ris"].as_array().unwrap().len(), 2);
    for key in [
        "t_x",
        "t_y",
        "t_y_over_t_x",
        "a",
        "b",
        "predicted_m",
        "best_m",
        "best_gain",
    ] {
        assert!(doc.get(key).is_some(), "{key} missing in {doc}");
    }
    let best = doc["best_m"].as_u64().unwrap();
    assert!(best == 1 || best == 4);
    let table = ok(&base);
    assert!(table.contains("best M = "), "{table}");
    let mut args = base.to_vec();
    args.extend(["--sweep-occluders", "0,1", "--format", "json"]);
    let doc = json(&args);
    let rows = doc["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0]["occluders"], 0);
    assert_eq!(rows[1]["occluders"], 1);
    let mut args = base.to_vec();
    args.extend(["--sweep-occluders", "0,1"]);
    let table = ok(&args);
    for col in [
        "occluders",
        "T_y/T_x",
        "predicted M*",
        "best M",
        "gain vs IS",
    ] {
        assert!(table.contains(col), "{col}: {table}");
    }
}

#[test]
fn bad_input_is_one_line_and_exit_2() {
    let e = fails_one_line(&["scene", "--scene", "nope"]);
    assert_mentions(&e, &["nope", "penumbra", "many-lights"]);
    let e = fails_one_line(&["scene", "-m", "0"]);
    assert_mentions(&e, &["M", "0"]);
    let e = fails_one_line(&["scene", "--pixels", "0"]);
    assert_mentions(&e, &["pixels", "0"]);
    let e = fails_one_line(&["scene", "--time-budget", "-1"]);
    assert_mentions(&e, &["time budget", "-1"]);
    let e = fails_one_line(&["scene", "--time-budget", "nan"]);
    assert_mentions(&e, &["time budget"]);
    let e = fails_one_line(&["scene", "--spp", "0"]);
    assert_mentions(&e, &["spp"]);
    let e = fails_one_line(&["scene", "--sweep-m", "1,0", "--time-budget", "0.01"]);
    assert_mentions(&e, &["M values"]);
    let e = fails_one_line(&["scene", "--scene", "penumbra", "--sweep-occluders", "5"]);
    assert_mentions(&e, &["occluder count", "5", "only 1"]);
    // ReSTIR's reuse options.
    let e = fails_one_line(&["scene", "--method", "restir", "--spatial", "3,8"]);
    assert_mentions(&e, &["3,8", "K,RADIUS,ITERATIONS"]);
    let e = fails_one_line(&["scene", "--method", "restir", "--spatial", "33,8,1"]);
    assert_mentions(&e, &["spatial neighbours", "33", "32"]);
    let e = fails_one_line(&["scene", "--method", "restir", "--spatial", "3,0,1"]);
    assert_mentions(&e, &["spatial radius", "0"]);
    let e = fails_one_line(&["scene", "--method", "restir", "--spatial", "3,8,99"]);
    assert_mentions(&e, &["spatial iterations", "99"]);
    let e = fails_one_line(&["scene", "--method", "restir", "--confidence-cap", "0"]);
    assert_mentions(&e, &["confidence cap", "0"]);
    let e = fails_one_line(&["scene", "--method", "restir", "--confidence-cap", "nan"]);
    assert_mentions(&e, &["confidence cap"]);
    let e = fails_one_line(&["scene", "--method", "restir", "--mis", "magic"]);
    assert_mentions(&e, &["magic", "pairwise"]);
    let e = fails_one_line(&["scene", "--runs", "0"]);
    assert_mentions(&e, &["runs", "0"]);
    let e = fails_one_line(&["scene", "--runs", "1e9"]);
    assert_mentions(&e, &["runs", "10000"]);

    let dir = common::temp_dir("cli-scene");
    let dir = dir.path();
    let unparsable = dir.join("unparsable.toml");
    std::fs::write(&unparsable, "albedo = 0.5\n[[emitter]\na = [0, 1]\n").unwrap();
    let e = fails_one_line(&["scene", "--scene", unparsable.to_str().unwrap()]);
    assert_mentions(&e, &["unparsable.toml", "invalid TOML", "line 2"]);
    let invalid = dir.join("invalid.toml");
    std::fs::write(
        &invalid,
        "albedo = 0.5\n[[emitter]]\na = [0.0, 1.0]\nb = [1.0, 1.0]\nradiance = 1.0\n\
         [[occluder]]\na = [0.3, 0.5]\nb = [0.3, 0.5]\n",
    )
    .unwrap();
    let e = fails_one_line(&["scene", "--scene", invalid.to_str().unwrap()]);
    assert_mentions(&e, &["invalid.toml", "occluder 1 (line 6)", "zero-length"]);
    let nan = dir.join("nan.toml");
    std::fs::write(
        &nan,
        "albedo = 0.5\n[[emitter]]\na = [nan, 1.0]\nb = [1.0, 1.0]\nradiance = 1.0\n",
    )
    .unwrap();
    let e = fails_one_line(&["scene", "--scene", nan.to_str().unwrap()]);
    assert_mentions(&e, &["nan.toml", "emitter 1", "NaN"]);
    // A valid file works.
    let good = dir.join("good.toml");
    std::fs::write(
        &good,
        "albedo = 0.5\n[[emitter]]\na = [0.0, 1.0]\nb = [1.0, 1.0]\nradiance = 1.0\n",
    )
    .unwrap();
    let out = ok(&["scene", "--scene", good.to_str().unwrap(), "--spp", "4"]);
    assert!(out.starts_with("scene good:"), "{out}");
}

/// `--at-frame T` renders the still scene of frame T: its CSV's reference column is that
/// frame's exact reference (computed here from the core's frame), not frame 0's.
#[test]
fn at_frame_renders_that_frames_still_scene() {
    use ris_lab::core::scene::{Scene, reference};
    let out = ok(&[
        "scene",
        "--scene",
        "swinging-lamp",
        "--at-frame",
        "48",
        "--method",
        "is",
        "--spp",
        "4",
        "--pixels",
        "8",
        "--format",
        "csv",
    ]);
    let scene = Scene::builtin("swinging-lamp").unwrap();
    let control = ris_lab::core::parallel::Control::new();
    let want = reference(&scene.at_frame(48), 8, &control).unwrap();
    let frame0 = reference(&scene, 8, &control).unwrap();
    let got: Vec<f64> = out
        .lines()
        .skip(1)
        .take(8)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert_eq!(got, want);
    assert_ne!(got, frame0);
    assert!(out.contains("# scene=swinging-lamp at frame 48"), "{out}");
}

/// `--frames F`: a row per method in the table, the documented keys in the JSON, and a CSV
/// row per frame and method.
#[test]
fn an_animation_reports_every_frame_and_method() {
    let args = [
        "scene",
        "--scene",
        "swinging-lamp",
        "--frames",
        "6",
        "--pixels",
        "8",
        "--runs",
        "2",
        "--method",
        "all",
    ];
    let table = ok(&args);
    assert!(
        table.starts_with("scene swinging-lamp: 6 frames of 8 pixels"),
        "{table}"
    );
    for method in ["is", "ris", "streaming-ris", "guided", "restir"] {
        assert!(
            table.lines().any(|l| l.starts_with(method)),
            "{method}: {table}"
        );
    }
    assert!(
        table.contains("restir: M = 8 · no spatial · temporal ×1 · visibility · pairwise"),
        "{table}"
    );
    let doc = json(&[&args[..], &["--format", "json"]].concat());
    assert_eq!(doc["frames"], 6);
    assert_eq!(doc["warmup"], 1);
    let runs = doc["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 5);
    for run in runs {
        for key in [
            "frame_mse",
            "frame_seconds",
            "frame_efficiency",
            "bias",
            "bias_se",
        ] {
            assert!(run[key].is_f64(), "{key}: {run}");
        }
    }
    assert_eq!(runs[0]["frame_efficiency_vs_is"], 1.0);
    let csv = ok(&[&args[..], &["--format", "csv"]].concat());
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "frame,method,m,mse,bias,seconds,spp");
    assert_eq!(lines.len(), 1 + 6 * 5);
    assert!(
        lines[1].starts_with("0,is,1,") && lines[30].starts_with("5,restir,8,"),
        "{csv}"
    );
}

#[test]
fn animation_options_out_of_place_or_range_are_one_line() {
    for (args, words) in [
        (&["--frames", "0"][..], &["frames = 0", "1 … 100000"][..]),
        (
            &["--frames", "4", "--frame-budget", "0"],
            &["frame budget", "(0, 60000]"],
        ),
        (
            &["--spp-per-frame", "4"],
            &["--spp-per-frame needs --frames"],
        ),
        (
            &["--frames", "4", "--at-frame", "2"],
            &["--at-frame", "does not go with --frames"],
        ),
        (
            &["--frames", "4", "--time-budget", "1"],
            &["--time-budget", "--frames"],
        ),
        (
            &["--frames", "4", "--warmup", "4"],
            &["warm-up", "leave none"],
        ),
        (
            &[
                "--frames",
                "4",
                "--spp-per-frame",
                "2",
                "--frame-budget",
                "5",
            ],
            &["not both"],
        ),
        (
            &["--at-frame", "2000000000"],
            &["frame = 2000000000", "0 … 10^9"],
        ),
        (
            &["--temporal-mis", "maybe"],
            &["--temporal-mis", "prior, current, uniform"],
        ),
    ] {
        let mut all = vec!["scene", "--scene", "swinging-lamp", "--pixels", "8"];
        all.extend(args);
        let line = fails_one_line(&all);
        assert_mentions(&line, words);
    }
}
