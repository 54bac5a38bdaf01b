//! Running the `ris-lab` binary from integration tests.

use std::process::{Command, Output};

/// A command for the binary under test.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ris-lab"))
}

/// Runs the binary with `args` and returns its output, whatever the exit code.
pub fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("the binary runs")
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).expect("stdout is UTF-8")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).expect("stderr is UTF-8")
}

/// Runs `ris-lab ARGS`, expects success and no panic, and returns stdout.
pub fn ok(args: &[&str]) -> String {
    let o = run(args);
    let err = stderr(&o);
    assert!(
        o.status.success(),
        "ris-lab {args:?} failed with {:?}: {err}",
        o.status.code()
    );
    assert!(
        !err.contains("panicked"),
        "ris-lab {args:?} panicked: {err}"
    );
    stdout(&o)
}

/// Runs `ris-lab ARGS`, expects success, and parses stdout as JSON.
pub fn json(args: &[&str]) -> serde_json::Value {
    let out = ok(args);
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("ris-lab {args:?}: {e}\n{out}"))
}

/// Runs `ris-lab ARGS`, expects exit code 2 and no panic, and returns stderr.
pub fn fails(args: &[&str]) -> String {
    exited_with_2(args, &run(args))
}

/// Checks that the run of `ris-lab ARGS` exited with code 2 without a panic; returns stderr.
pub fn exited_with_2(args: &[&str], o: &Output) -> String {
    let err = stderr(o);
    assert!(
        !err.contains("panicked"),
        "ris-lab {args:?} panicked: {err}"
    );
    assert_eq!(
        o.status.code(),
        Some(2),
        "ris-lab {args:?} should exit with 2; stderr: {err}"
    );
    err
}

/// Like [`fails`], and stderr is exactly one line starting with `error:`; returns it.
pub fn fails_one_line(args: &[&str]) -> String {
    let err = fails(args);
    let line = err.strip_suffix('\n').unwrap_or(&err);
    assert!(
        !line.contains('\n'),
        "ris-lab {args:?}: stderr should be one line, got:\n{err}"
    );
    assert!(
        line.starts_with("error:"),
        "ris-lab {args:?}: stderr should start with `error:`, got: {line}"
    );
    line.to_string()
}

/// Asserts that `line` mentions every one of `words`.
pub fn assert_mentions(line: &str, words: &[&str]) {
    for w in words {
        assert!(line.contains(w), "`{line}` should mention `{w}`");
    }
}

/// A new empty directory of this test's own, removed when the value is dropped. The
/// tests share one process, so a directory named after the process id would be shared.
pub fn temp_dir(tag: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("ris-lab-{tag}-"))
        .tempdir()
        .expect("a temporary directory")
}

/// A new empty directory of this test's own that stays after the test (for files a helper
/// returns by path).
pub fn kept_dir(tag: &str) -> std::path::PathBuf {
    temp_dir(tag).keep()
}
