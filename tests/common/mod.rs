//! Running the `ris-lab` binary from integration tests.

#![allow(dead_code)] // each test file uses a different part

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
