//! Hostile inputs at the command line: every refusal is exit code 2 with one short `error:`
//! line that echoes the user's text shortened and writes numbers as `Num` does.

use crate::common;

use common::{assert_mentions, fails_one_line, ok};

/// Longest refusal line allowed: a message plus a few shortened echoes.
const LINE: usize = 400;

fn short(line: &str) {
    assert!(
        line.chars().count() < LINE,
        "{} characters: {}…",
        line.chars().count(),
        line.chars().take(200).collect::<String>()
    );
}

/// A file under the temporary directory, unique to this test process.
fn temp(name: &str, text: &str) -> String {
    let path = common::kept_dir("inputs").join(name);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

fn preset_file(name: &str, extra: &str) -> String {
    let domain = if extra.contains("domain") {
        ""
    } else {
        "domain = [\"0\", \"1\"]\n"
    };
    temp(
        name,
        &format!(
            "[[preset]]\nname = \"mine\"\ntitle = \"t\"\ndescription = \"d\"\ntarget = \"x+1\"\n\
             proposal = \"uniform\"\n{domain}{extra}\n"
        ),
    )
}

#[test]
fn seeds_are_whole_numbers_from_0_to_2_pow_64_minus_1() {
    for cmd in [&["sample", "-n", "10"][..], &["integrate", "-n", "10"][..]] {
        for bad in ["18446744073709551616", "1e30", "1.5", "-1", "x", "nan"] {
            let arg = format!("--seed={bad}");
            let args = [cmd, &[arg.as_str()]].concat();
            let line = fails_one_line(&args);
            assert_mentions(&line, &["seed", "whole number", "2^64 − 1", bad]);
            // Written with a space too (negative numbers are values, not flags).
            let line = fails_one_line(&[cmd, &["--seed", bad]].concat());
            assert_mentions(&line, &["seed", "whole number"]);
        }
        for good in ["0", "18446744073709551615", "1e6", "10^6", "1_000"] {
            ok(&[cmd, &["--seed", good]].concat());
        }
    }
}

#[test]
fn echoed_text_is_shortened() {
    let minus = format!("{}x", "-".repeat(9999));
    let nines = format!("1e{}", "9".repeat(5000));
    for target in [minus.as_str(), nines.as_str()] {
        let line = fails_one_line(&["sample", "-n", "10", "--target", target]);
        short(&line);
        assert!(line.contains("characters"), "{line}");
    }
    let long = "q".repeat(5000);
    for args in [
        &["sample", "--preset", long.as_str()][..],
        &["sample", "-m", long.as_str()][..],
        &["sample", "--proposal", long.as_str()][..],
        &["sample", "--domain", long.as_str()][..],
        &["integrate", "--method", long.as_str()][..],
        &["stability", "--case", long.as_str()][..],
    ] {
        short(&fails_one_line(args));
    }
}

#[test]
fn numbers_in_messages_are_short() {
    let line = fails_one_line(&["sample", "-n", "10", "--proposal", "gauss:0.5,1e300"]);
    assert_mentions(&line, &["1e300"]);
    short(&line);
    let pf = preset_file("big.toml", "integrand = \"1e300\"\nexact = \"1e300\"");
    let table = ok(&[
        "integrate",
        "-n",
        "1000",
        "-m",
        "2",
        "--preset-file",
        &pf,
        "--target",
        "1",
    ]);
    assert!(table.contains("exact 1e300"), "{table}");
    assert!(table.lines().all(|l| l.len() < 200), "{table}");
}

#[test]
fn the_length_of_an_expression_is_that_of_its_raw_text() {
    let spaced = format!("{}x", " ".repeat(100_000));
    let line = fails_one_line(&["sample", "-n", "10", "--target", &spaced]);
    assert_mentions(&line, &["100001 characters", "10000"]);
    short(&line);
    let line = fails_one_line(&[
        "sample",
        "-n",
        "10",
        "--proposal",
        &format!("expr:{spaced}"),
    ]);
    assert_mentions(&line, &["characters", "10000"]);
}

#[test]
fn preset_values_are_refused_at_load_with_their_line() {
    for (extra, words) in [
        (
            "exact = \"1e308*10\"",
            &["line 8", "exact", "inf", "finite"][..],
        ),
        ("exact = \"0/0\"", &["line 8", "exact", "NaN", "finite"]),
        (
            "domain = [\"0\", \"1\", \"2\"]",
            &["line 7", "exactly two ends"],
        ),
        ("figure_m = [0]", &["line 8", "figure_m", "M = 0"]),
    ] {
        let pf = preset_file("bad.toml", extra);
        let line = fails_one_line(&["presets", "--preset-file", &pf]);
        assert_mentions(&line, words);
        assert_mentions(&line, &["bad.toml", "preset `mine`"]);
    }
}

#[cfg(feature = "gui")]
#[test]
fn export_refusals_exit_2() {
    let dir = common::temp_dir("inputs");
    let out = dir.path().join("out.png");
    let out = out.to_str().unwrap();
    for side in ["--width", "--height"] {
        let line = fails_one_line(&["export", "--out", out, side, "8192"]);
        assert_mentions(&line, &["image size = 8192", "256 … 4096"]);
    }
    // A figure whose M·N is beyond the limit is the user's input, refused before rendering.
    let pf = preset_file("figure.toml", "figure_m = [10000000000]");
    let line = fails_one_line(&[
        "export",
        "--out",
        out,
        "--view",
        "figure1",
        "--estimate",
        "histogram",
        "--preset-file",
        &pf,
        "--preset",
        "mine",
    ]);
    assert_mentions(&line, &["M·N (candidates)", "10^14"]);
    assert!(!std::path::Path::new(out).exists());
}

/// Figure 1 draws its own M values: the side panel's M (here 10¹⁰, with the default
/// N = 20 000 far beyond the M·N limit) does not stop an export of its exact curves.
#[cfg(feature = "gui")]
#[test]
fn figure1_export_ignores_the_side_panels_m() {
    let dir = common::temp_dir("fig1-m");
    let out = dir.path().join("out.png");
    let o = common::bin()
        .args([
            "export",
            "--view",
            "figure1",
            "--estimate",
            "exact",
            "-m",
            "1e10",
        ])
        .args(["--width", "256", "--height", "256", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.exists());
    let _ = std::fs::remove_file(&out);
}

#[cfg(feature = "gui")]
#[test]
fn gui_without_a_display_exits_2_with_one_line() {
    let o = common::bin()
        .arg("gui")
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    let err = common::exited_with_2(&["gui"], &o);
    let line = err.strip_suffix('\n').unwrap_or(&err);
    assert!(!line.contains('\n') && line.starts_with("error:"), "{err}");
    assert_mentions(line, &["no display", "export"]);
}

/// ReSTIR's options at the edges (hostile review): negative numbers and missing values are
/// one line like every other refusal; a radiance whose resampling weights overflow f64 is
/// an error naming the pixel, not an image of silent zeros; a visibility cache is sized
/// (and refused) only for ReSTIR, which uses it, and the JSON says what was used.
#[test]
fn restir_and_guide_options_at_the_edges() {
    for (args, words) in [
        (&["--bins", "-1"][..], &["--bins", "-1", "1 … 1024"][..]),
        (&["--bins", "0"], &["guide bins", "1 … 1024"]),
        (&["--bins"], &["--bins", "needs a value"]),
        (&["--defensive", "0"], &["defensive share", "(0, 1]"]),
        (&["--defensive", "nan"], &["defensive share"]),
        (&["--defensive", "1.5"], &["defensive share", "(0, 1]"]),
        (&["--rebuild", "0"], &["rebuild interval", "1 … 10^6"]),
        (&["--confidence-cap", "-1"], &["--confidence-cap", "-1"]),
        (&["--spatial", "-1"], &["--spatial", "K,RADIUS,ITERATIONS"]),
        (&["--mis", "-1"], &["--mis", "pairwise"]),
        (&["--method"], &["needs a value", "restir", "guided"]),
        (&["--guide", "maybe"], &["--guide", "maybe"]),
    ] {
        let mut all = vec!["scene", "--method", "restir"];
        all.extend(args);
        let line = fails_one_line(&all);
        assert_mentions(&line, words);
        short(&line);
    }
    let scene = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/scenes/penumbra.toml"
    ))
    .unwrap()
    .replace("radiance = 10.0", "radiance = 1e308");
    let hot = temp("hot.toml", &scene);
    let line = fails_one_line(&["scene", "--scene", &hot, "--method", "restir", "--spp", "4"]);
    assert_mentions(&line, &["contribution to pixel", "penumbra"]);
    // The proposal's weights overflow there too: it falls back to the power proposal, and
    // the combination's sum is the same one-line error, not a NaN.
    let line = fails_one_line(&[
        "scene", "--scene", &hot, "--method", "restir", "--guide", "--spp", "4", "--bins", "4",
    ]);
    assert_mentions(&line, &["contribution to pixel", "penumbra"]);
    // Guided sampling combines nothing: its radiance is finite, and the MSE that overflows
    // is absent with a warning saying so.
    let o = common::run(&[
        "scene", "--scene", &hot, "--method", "guided", "--spp", "4", "--bins", "4",
    ]);
    let err = common::stderr(&o);
    assert!(o.status.success(), "{err}");
    assert_mentions(
        &err,
        &["MSE of guided is not shown", "exceeds the largest number"],
    );
    assert!(!common::stdout(&o).contains("NaN"));
    // 256 pixels × 64 lights × 1024 bins is beyond the guide's cells: RIS does not care.
    ok(&["scene", "--method", "ris", "--spp", "1", "--bins", "1024"]);
    let line = fails_one_line(&[
        "scene", "--method", "guided", "--spp", "1", "--bins", "1024",
    ]);
    assert_mentions(&line, &["guide cells", "2097152"]);
    let json = ok(&[
        "scene", "--scene", "penumbra", "--method", "restir", "--guide", "--spp", "2", "--pixels",
        "8", "--bins", "8", "--format", "json",
    ]);
    let doc: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(doc["restir"]["guide"], true, "{json}");
    assert_eq!(doc["guide"]["bins"], 8, "{json}");
    assert_eq!(doc["guide"]["defensive"], 0.1, "{json}");
}

/// Every usage error is one `error:` line with exit code 2, not only a refused value: an
/// unknown flag, a misspelt subcommand, a flag of another subcommand, and an unknown flag
/// of 10 000 characters (echoed, but cut).
#[test]
fn every_usage_error_is_one_line() {
    let long = format!("--{}", "x".repeat(10_000));
    for (args, words) in [
        (&["scene", "--bogus"][..], &["--bogus", "--help"][..]),
        (&["scenery"], &["scenery"]),
        (&["sample", "--frames", "3"], &["--frames"]),
        (
            &["scene", "--method", "restir", "--spatial"],
            &["--spatial"],
        ),
        (&["sample", long.as_str()], &["--xxxx", "…"]),
    ] {
        let line = fails_one_line(args);
        assert_mentions(&line, words);
        assert!(line.chars().count() < 300, "{} characters", line.len());
    }
}
