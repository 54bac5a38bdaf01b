//! Ctrl+C (SIGINT) stops every long-running command with exit code 130 and one
//! `error: cancelled` line, also when SIGINT was inherited as ignored.

use crate::common;

use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// How the command is started: directly, or with SIGINT ignored (as `nohup` or a shell's
/// background job would leave it).
#[derive(Clone, Copy)]
enum Start {
    Plain,
    SigintIgnored,
}

/// Whether process `pid` catches SIGINT (bit 2 − 1 of SigCgt in /proc/PID/status).
fn catches_sigint(pid: u32) -> bool {
    let Ok(status) = std::fs::read_to_string(format!("/proc/{pid}/status")) else {
        return false;
    };
    status
        .lines()
        .find_map(|l| l.strip_prefix("SigCgt:"))
        .and_then(|m| u64::from_str_radix(m.trim(), 16).ok())
        .is_some_and(|mask| mask & (1 << 1) != 0)
}

/// Runs `ris-lab ARGS`, sends SIGINT `after` its handler is installed, and returns its
/// output; fails if the process has not ended 60 s later.
fn interrupted(args: &[&str], after: Duration, start: Start) -> Output {
    let mut cmd = match start {
        Start::Plain => common::bin(),
        Start::SigintIgnored => {
            let mut c = Command::new("sh");
            c.arg("-c")
                .arg("trap '' INT; exec \"$0\" \"$@\"")
                .arg(env!("CARGO_BIN_EXE_ris-lab"));
            c
        }
    };
    let mut child = cmd
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts");
    let deadline = Instant::now() + Duration::from_secs(30);
    while !catches_sigint(child.id()) {
        assert!(
            child.try_wait().unwrap().is_none(),
            "ris-lab {args:?} ended before it caught SIGINT"
        );
        assert!(
            Instant::now() < deadline,
            "ris-lab {args:?} never caught SIGINT"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    std::thread::sleep(after);
    let pid = child.id().to_string();
    let sent = Command::new("kill").args(["-INT", &pid]).status().unwrap();
    assert!(sent.success(), "kill -INT {pid} failed");
    let deadline = Instant::now() + Duration::from_secs(60);
    while child.try_wait().unwrap().is_none() {
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("ris-lab {args:?} did not stop within 60 s of SIGINT");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

/// Exit code 130, no panic, and exactly one error line: `error: cancelled`.
fn assert_cancelled(args: &[&str], o: &Output) {
    let err = common::stderr(o);
    assert!(
        !err.contains("panicked"),
        "ris-lab {args:?} panicked: {err}"
    );
    assert_eq!(
        o.status.code(),
        Some(130),
        "ris-lab {args:?} should exit with 130; stderr: {err}"
    );
    let errors: Vec<&str> = err.lines().filter(|l| l.starts_with("error")).collect();
    assert_eq!(
        errors,
        ["error: cancelled"],
        "ris-lab {args:?}: stderr {err}"
    );
}

fn check(args: &[&str], after: Duration) {
    for start in [Start::Plain, Start::SigintIgnored] {
        let o = interrupted(args, after, start);
        assert_cancelled(args, &o);
    }
}

#[test]
fn stability_stops_on_sigint() {
    // The whole battery takes about half a second: SIGINT arrives in its first cases.
    check(&["stability"], Duration::from_millis(20));
}

#[test]
fn bench_stops_on_sigint() {
    check(&["bench", "-n", "1e9"], Duration::from_millis(1500));
}

#[cfg(feature = "gui")]
#[test]
fn export_stops_on_sigint() {
    let dir = common::temp_dir("sigint");
    let dir = dir.path();
    let out = dir.join("f.png");
    let out = out.to_str().unwrap();
    let args = [
        "export",
        "--out",
        out,
        "--view",
        "figure1",
        "--estimate",
        "histogram",
        "-n",
        "1e10",
    ];
    check(&args, Duration::from_millis(3000));
    assert!(!std::path::Path::new(out).exists(), "nothing is written");
}
