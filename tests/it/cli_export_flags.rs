//! Property tests of `ris-lab export`'s flags (issue 26): random and hostile values and
//! combinations of `--view`, `--animate`, `--animate-m`, `--frames`, `--draws`, the merge
//! step's flags and the rest. Each case runs the binary with `--check` (the flags, the
//! preset, the problem and the scene checked as an export checks them, nothing rendered), so
//! that a case costs one start of the binary: every refusal is exit code 2 with one `error:`
//! line, an accepted case exits 0, nothing panics, and every run ends within
//! [`RUN_LIMIT`] (it is killed, and the case fails, past it).

use std::process::Stdio;
use std::time::{Duration, Instant};

use proptest::prelude::*;

use super::common;
use super::properties::cases;

/// How long one `ris-lab export --check` may take before it counts as hanging.
const RUN_LIMIT: Duration = Duration::from_secs(30);

/// Runs `ris-lab ARGS`; (exit code, stderr), or a failure if it hangs or was killed.
fn run_bounded(args: &[String]) -> Result<(i32, String), TestCaseError> {
    let mut child = common::bin()
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| TestCaseError::fail(format!("the binary runs: {e}")))?;
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("the child can be waited for") {
            break status;
        }
        if started.elapsed() > RUN_LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            return Err(TestCaseError::fail(format!(
                "ris-lab {args:?} ran longer than {RUN_LIMIT:?}"
            )));
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let mut err = String::new();
    if let Some(mut e) = child.stderr.take() {
        use std::io::Read;
        e.read_to_string(&mut err).expect("stderr is UTF-8");
    }
    let code = status
        .code()
        .ok_or_else(|| TestCaseError::fail(format!("ris-lab {args:?} was killed: {err}")))?;
    Ok((code, err))
}

/// Checks the contract of one run: exit 0, or exit 2 with exactly one `error:` line; never
/// a panic. Returns whether it was refused.
fn refused_in_one_line(args: &[String]) -> Result<bool, TestCaseError> {
    let (code, err) = run_bounded(args)?;
    prop_assert!(
        !err.contains("panicked"),
        "ris-lab {:?} panicked: {}",
        args,
        err
    );
    match code {
        0 => Ok(false),
        2 => {
            let line = err.strip_suffix('\n').unwrap_or(&err);
            prop_assert!(
                !line.contains('\n'),
                "ris-lab {:?}: more than one line: {}",
                args,
                err
            );
            prop_assert!(line.starts_with("error:"), "ris-lab {:?}: {}", args, err);
            Ok(true)
        }
        other => Err(TestCaseError::fail(format!(
            "ris-lab {args:?} exited with {other}, not 0 or 2: {err}"
        ))),
    }
}

const VIEWS: [&str; 6] = [
    "distribution",
    "figure1",
    "integrate",
    "tradeoff",
    "explainer",
    "scene",
];

/// A number as a hostile user might type it for a count: in range, at the ends, past
/// them, beyond u64, negative, not a number.
fn count_text() -> impl Strategy<Value = String> {
    prop_oneof![
        (1u64..=200).prop_map(|v| v.to_string()),
        prop::sample::select(vec![
            "0",
            "1",
            "2",
            "120",
            "121",
            "1024",
            "1025",
            "-1",
            "-0",
            "1e3",
            "1e400",
            "10^9",
            "1_000",
            "3.5",
            "nan",
            "inf",
            "",
            " ",
            "abc",
            "0x10",
            "18446744073709551615",
            "18446744073709551616",
            "99999999999999999999999",
        ])
        .prop_map(String::from),
    ]
}

/// Random flags, any combination, any values.
fn hostile_args() -> impl Strategy<Value = Vec<String>> {
    let view = prop_oneof![
        4 => prop::sample::select(VIEWS.to_vec()).prop_map(String::from),
        1 => prop::sample::select(vec!["", "Scene", "scene ", "nope", "--animate"])
            .prop_map(String::from),
    ];
    let out = prop::sample::select(vec!["x.png", "x.gif", "x.GIF", "x.jpg", "x", "x.png.gif"]);
    let opt = |s: BoxedStrategy<String>| prop::option::weighted(0.3, s);
    let count = || count_text().boxed();
    let m_list = prop::collection::vec(count_text(), 0..4).prop_map(|v| v.join(","));
    (
        (
            view,
            out,
            any::<bool>(),
            prop::option::weighted(0.3, m_list),
        ),
        (opt(count()), opt(count()), opt(count()), opt(count())),
        (opt(count()), opt(count()), opt(count())),
        (
            any::<bool>(),
            prop::option::weighted(
                0.2,
                prop::sample::select(vec!["wsum-as-weight", "count-unsupported", "nope", ""]),
            ),
            opt(
                prop::sample::select(vec!["1", "0", "-2", "601", "nan", "0.5"])
                    .prop_map(String::from)
                    .boxed(),
            ),
        ),
    )
        .prop_map(
            |(
                (view, out, animate, animate_m),
                (frames, draws, spp_per_frame, frame_delay),
                (m, n, zoom),
                (merge, merge_bug, time_budget),
            )| {
                let mut a: Vec<String> = vec!["--view".into(), view, "--out".into(), out.into()];
                let mut flag = |name: &str, value: Option<String>| {
                    if let Some(v) = value {
                        a.push(name.into());
                        a.push(v);
                    }
                };
                flag("--animate-m", animate_m);
                flag("--frames", frames);
                flag("--draws", draws);
                flag("--spp-per-frame", spp_per_frame);
                flag("--frame-delay", frame_delay);
                flag("-m", m);
                flag("-n", n);
                flag("--zoom", zoom);
                flag("--merge-bug", merge_bug.map(String::from));
                flag("--time-budget", time_budget);
                if animate {
                    a.push("--animate".into());
                }
                if merge {
                    a.push("--merge".into());
                }
                a
            },
        )
}

/// Valid values, in any combination of the flags that only some views take.
#[derive(Debug, Clone)]
struct Combination {
    view: &'static str,
    gif: bool,
    animate: bool,
    animate_m: bool,
    frames: bool,
    spp_per_frame: bool,
    merge: bool,
    merge_bug: bool,
    time_budget: bool,
}

fn combination() -> impl Strategy<Value = Combination> {
    (
        prop::sample::select(VIEWS.to_vec()),
        any::<bool>(),
        (any::<bool>(), any::<bool>(), any::<bool>(), any::<bool>()),
        (any::<bool>(), any::<bool>(), any::<bool>()),
    )
        .prop_map(
            |(
                view,
                gif,
                (animate, animate_m, frames, spp_per_frame),
                (merge, merge_bug, time_budget),
            )| {
                Combination {
                    view,
                    gif,
                    animate,
                    animate_m,
                    frames,
                    spp_per_frame,
                    merge,
                    merge_bug,
                    time_budget,
                }
            },
        )
}

impl Combination {
    /// The arguments, each value within its limits.
    fn args(&self, dir: &std::path::Path) -> Vec<String> {
        let out = dir.join(if self.gif { "c.gif" } else { "c.png" });
        let mut a: Vec<String> = ["--view", self.view, "--out"].map(String::from).to_vec();
        a.push(out.display().to_string());
        a.extend(["-m", "4", "-n", "2000", "--draws", "3"].map(String::from));
        let mut on = |given: bool, flag: &[&str]| {
            if given {
                a.extend(flag.iter().map(|s| s.to_string()));
            }
        };
        on(self.animate, &["--animate"]);
        on(self.animate_m, &["--animate-m", "1,2,4"]);
        on(self.frames, &["--frames", "5"]);
        on(self.spp_per_frame, &["--spp-per-frame", "2"]);
        on(self.merge, &["--merge"]);
        on(self.merge_bug, &["--merge-bug", "wsum-as-weight"]);
        on(self.time_budget, &["--time-budget", "1"]);
        a
    }

    /// Whether the flags fit together and with the view, by the rules `ris-lab export
    /// --help` states (written out here apart from the code that applies them).
    fn fits(&self) -> bool {
        let v = self.view;
        let animated = self.animate || self.animate_m;
        !(self.animate && self.animate_m)
            && (!self.animate_m || v == "figure1" || v == "distribution")
            && (!self.animate || v == "explainer" || v == "scene")
            && (!(self.frames || self.spp_per_frame) || (v == "scene" && self.animate))
            && (!self.merge || v == "explainer")
            && (!self.merge_bug || (v == "explainer" && self.merge))
            && !(v == "scene" && self.animate && self.time_budget)
            && self.gif == animated
    }
}

proptest! {
    #![proptest_config(cases(256))]

    /// Any flags and values: exit 0 or a one-line refusal with exit 2, in bounded time.
    #[test]
    fn hostile_export_flags_are_refused_in_one_line(args in hostile_args()) {
        let dir = common::temp_dir("export-flags");
        let mut args = args;
        // Every output name inside the case's own folder.
        if let Some(k) = args.iter().position(|a| a == "--out") {
            args[k + 1] = dir.path().join(&args[k + 1]).display().to_string();
        }
        args.insert(0, "export".into());
        args.push("--check".into());
        refused_in_one_line(&args)?;
        prop_assert!(std::fs::read_dir(dir.path()).unwrap().next().is_none(), "--check wrote a file");
    }
}

proptest! {
    #![proptest_config(cases(128))]

    /// Valid values: a combination is accepted exactly when it fits the views' rules, and
    /// refused in one line (exit 2) otherwise.
    #[test]
    fn export_flag_combinations_follow_the_views(c in combination()) {
        let dir = common::temp_dir("export-combinations");
        let mut args = vec!["export".to_string()];
        args.extend(c.args(dir.path()));
        args.push("--check".into());
        let refused = refused_in_one_line(&args)?;
        prop_assert_eq!(refused, !c.fits(), "{:?}", args);
    }
}
