//! Property tests (proptest) of the contract every input must meet: random expressions,
//! domains, proposals, scene files and preset files go through the parsers and a short SIR
//! run, and each either is refused with a typed error or gives a finite result (with
//! warnings where a part is missing). Nothing panics, hangs or grows without bound.
//!
//! Cases per property are set in each `proptest!` block (the totals are printed in the
//! closing note of issue 10); each run draws them from a new seed, which a failure prints
//! ([`cases`]); failures are shrunk and persisted by proptest as usual.

use proptest::prelude::*;
use ris_lab::core::density::{ExactDensity, NormalizedTarget};
use ris_lab::core::parallel::Control;
use ris_lab::core::sample::{SampleConfig, sample};
use ris_lab::core::scene::{Goal, MethodSettings, Scene, SceneMethod, render};
use ris_lab::core::sir::Method;
use ris_lab::core::{CoreError, Expr, Presets, ProblemSpec};

// ------------------------------------------------------------------ expressions

/// A random expression tree, printed two ways: as a person would write it (few
/// parentheses, our precedence) and fully parenthesised (for the independent evaluator).
#[derive(Debug, Clone)]
enum E {
    X,
    Num(f64),
    Neg(Box<E>),
    Bin(char, Box<E>, Box<E>),
    F1(&'static str, Box<E>),
    F2(&'static str, Box<E>, Box<E>),
}

const F1: &[&str] = &[
    "sin", "cos", "tan", "exp", "ln", "sqrt", "abs", "atan", "tanh", "floor", "cbrt", "log10",
];
const F2: &[&str] = &["min", "max", "atan2"];

fn expr() -> impl Strategy<Value = E> {
    let leaf = prop_oneof![
        Just(E::X),
        (0u32..20).prop_map(|k| E::Num(k as f64 * 0.25)),
        (1u32..5).prop_map(|k| E::Num(10f64.powi(k as i32))),
    ];
    leaf.prop_recursive(6, 48, 2, |inner| {
        prop_oneof![
            inner.clone().prop_map(|a| E::Neg(Box::new(a))),
            (
                prop::sample::select(vec!['+', '-', '*', '/', '^']),
                inner.clone(),
                inner.clone()
            )
                .prop_map(|(c, a, b)| E::Bin(c, Box::new(a), Box::new(b))),
            (prop::sample::select(F1), inner.clone()).prop_map(|(f, a)| E::F1(f, Box::new(a))),
            (prop::sample::select(F2), inner.clone(), inner).prop_map(|(f, a, b)| E::F2(
                f,
                Box::new(a),
                Box::new(b)
            )),
        ]
    })
}

impl E {
    /// Fully parenthesised.
    fn full(&self) -> String {
        match self {
            E::X => "(x)".into(),
            E::Num(v) => format!("({v})"),
            E::Neg(a) => format!("(-{})", a.full()),
            E::Bin(c, a, b) => format!("({}{c}{})", a.full(), b.full()),
            E::F1(f, a) => format!("{f}({})", a.full()),
            E::F2(f, a, b) => format!("{f}({},{})", a.full(), b.full()),
        }
    }

    /// Binding strength of the printed form (higher binds tighter).
    fn prec(&self) -> u8 {
        match self {
            E::Bin('+' | '-', ..) => 1,
            E::Bin('*' | '/', ..) => 2,
            E::Neg(_) => 3,
            E::Bin('^', ..) => 4,
            _ => 5,
        }
    }

    /// With parentheses only where our precedence needs them.
    fn natural(&self) -> String {
        let wrap = |e: &E, min: u8| {
            if e.prec() < min {
                format!("({})", e.natural())
            } else {
                e.natural()
            }
        };
        match self {
            E::X => "x".into(),
            E::Num(v) => format!("{v}"),
            E::Neg(a) => format!("-{}", wrap(a, 4)),
            E::Bin(c @ ('+' | '-'), a, b) => format!("{} {c} {}", wrap(a, 1), wrap(b, 2)),
            E::Bin(c @ ('*' | '/'), a, b) => format!("{}{c}{}", wrap(a, 2), wrap(b, 3)),
            E::Bin(_, a, b) => format!("{}^{}", wrap(a, 5), wrap(b, 4)),
            E::F1(f, a) => format!("{f}({})", a.natural()),
            E::F2(f, a, b) => format!("{f}({}, {})", a.natural(), b.natural()),
        }
    }
}

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

impl E {
    /// Whether evaluating the tree goes through a vector kernel rather than std: sin, cos,
    /// exp, ln, or a power (whose exponent may be non-integer).
    fn uses_kernels(&self) -> bool {
        match self {
            E::X | E::Num(_) => false,
            E::Neg(a) => a.uses_kernels(),
            E::Bin(c, a, b) => *c == '^' || a.uses_kernels() || b.uses_kernels(),
            E::F1(f, a) => matches!(*f, "sin" | "cos" | "exp" | "ln") || a.uses_kernels(),
            E::F2(_, a, b) => a.uses_kernels() || b.uses_kernels(),
        }
    }

    /// The tree's value at x, walked directly, with the kernels where ris-lab uses them
    /// and its rule for powers (a·a for 2, `powf` for other integers, the kernel else).
    fn eval(&self, x: f64) -> f64 {
        use ris_lab::core::simd::math;
        match self {
            E::X => x,
            E::Num(v) => *v,
            E::Neg(a) => -a.eval(x),
            E::Bin(c, a, b) => {
                let (a, b) = (a.eval(x), b.eval(x));
                match c {
                    '+' => a + b,
                    '-' => a - b,
                    '*' => a * b,
                    '/' => a / b,
                    _ if b == 2.0 => a * a,
                    _ if b == b.trunc() => a.powf(b),
                    _ => math::pow(a, b),
                }
            }
            E::F1(f, a) => {
                let a = a.eval(x);
                match *f {
                    "sin" => math::sin(a),
                    "cos" => math::cos(a),
                    "exp" => math::exp(a),
                    "ln" => math::ln(a),
                    "tan" => a.tan(),
                    "sqrt" => a.sqrt(),
                    "abs" => a.abs(),
                    "atan" => a.atan(),
                    "tanh" => a.tanh(),
                    "floor" => a.floor(),
                    "cbrt" => a.cbrt(),
                    "log10" => a.log10(),
                    other => unreachable!("no function {other} in F1"),
                }
            }
            E::F2(f, a, b) => {
                let (a, b) = (a.eval(x), b.eval(x));
                match *f {
                    "min" => a.min(b),
                    "max" => a.max(b),
                    _ => a.atan2(b),
                }
            }
        }
    }
}

/// `cases` random cases from this run's seed ([`seed`]): every run tries new cases, and a
/// failing test's output (which cargo test and nextest show) names the seed that
/// reproduces it. The regression file `properties.proptest-regressions` beside this file
/// keeps the cases that once failed; proptest replays them first, whatever the seed.
pub(crate) fn cases(cases: u32) -> ProptestConfig {
    let seed = seed();
    eprintln!("proptest seed {seed:#x}: rerun with RIS_LAB_PROPTEST_SEED={seed:#x}");
    ProptestConfig {
        cases,
        rng_seed: proptest::test_runner::RngSeed::Fixed(seed),
        // The file beside this one (proptest's default looks elsewhere, under
        // tests/proptest-regressions/, and would write a new file there).
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::WithSource("proptest-regressions"),
        )),
        ..ProptestConfig::default()
    }
}

/// The run's seed: `RIS_LAB_PROPTEST_SEED` (decimal or 0x-hex) when set, else drawn once
/// per process from the operating system.
fn seed() -> u64 {
    static SEED: std::sync::OnceLock<u64> = std::sync::OnceLock::new();
    *SEED.get_or_init(|| {
        let given = std::env::var("RIS_LAB_PROPTEST_SEED").ok().map(|v| {
            let v = v.trim().to_ascii_lowercase();
            match v.strip_prefix("0x") {
                Some(hex) => u64::from_str_radix(hex, 16),
                None => v.parse(),
            }
            .expect("RIS_LAB_PROPTEST_SEED is a whole number (decimal or 0x-hex)")
        });
        given.unwrap_or_else(rand::random)
    })
}

proptest! {
    #![proptest_config(cases(512))]

    /// Our parser and tape agree bit for bit, in both spellings and block by block, with
    /// exmex, an independent evaluator, on every tree that uses only std's functions; where
    /// our vector kernels are used (sin, cos, exp, ln, x^y; each within a few ulp of std,
    /// tested in `core::simd::math`), with the tree itself evaluated directly (no parser,
    /// no tape, no constant folding) by the same kernels.
    #[test]
    fn expressions_evaluate_like_an_independent_evaluator(e in expr()) {
        use exmex::prelude::*;
        let full = e.full();
        let reference = exmex::parse::<f64>(&full);
        prop_assume!(reference.is_ok());
        let reference = reference.unwrap();
        let ours = Expr::parse(&full).unwrap();
        let natural = Expr::parse(&e.natural()).unwrap();
        let xs = [-2.5, -1.0, -0.0, 0.0, 0.3, 1.0, 2.0, 7.25];
        let mut block = vec![0.0; xs.len()];
        ours.eval_block(&xs, &mut block, &mut Default::default());
        for (i, &x) in xs.iter().enumerate() {
            let want = if reference.var_names().is_empty() {
                reference.eval(&[]).unwrap()
            } else {
                reference.eval(&[x]).unwrap()
            };
            let v = ours.eval(x);
            if e.uses_kernels() {
                let want = e.eval(x);
                prop_assert!(same(v, want), "{full} at {x}: {v} vs the tree's {want}");
            } else {
                prop_assert!(same(v, want), "{full} at {x}: {v} vs {want}");
            }
            prop_assert!(same(natural.eval(x), v), "{} at {x}", e.natural());
            prop_assert!(same(block[i], v), "block {full} at {x}");
        }
    }

    /// Any text is a parsed expression or a parse error with a position inside it.
    #[test]
    fn any_text_parses_or_says_where(text in "[x0-9.e+*/^() ,a-z_-]{0,80}") {
        match Expr::parse(&text) {
            Ok(e) => {
                let _ = e.eval(0.5);
            }
            Err(CoreError::Parse { position, .. }) => {
                prop_assert!(position <= text.chars().count());
            }
            Err(other) => prop_assert!(false, "{text}: {other:?}"),
        }
    }
}

// ------------------------------------------------------------------ problems and SIR

fn domain() -> impl Strategy<Value = [String; 2]> {
    prop_oneof![
        Just(["0".to_string(), "1".to_string()]),
        Just(["-2".to_string(), "2".to_string()]),
        Just(["0".to_string(), "pi/2".to_string()]),
        Just(["1".to_string(), "1+1e-12".to_string()]),
        Just(["0".to_string(), "1e12".to_string()]),
        Just(["1e-320".to_string(), "2e-320".to_string()]),
        Just(["3".to_string(), "1".to_string()]),
        (-5i32..5, 1u32..6).prop_map(|(a, w)| [a.to_string(), (a + w as i32).to_string()]),
    ]
}

fn proposal() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("uniform".to_string()),
        Just("linear".to_string()),
        Just("uniform:0,0.5".to_string()),
        (0u32..10, -12i32..1).prop_map(|(mu, e)| format!(
            "gauss:{},{}",
            mu as f64 / 10.0,
            10f64.powi(e)
        )),
        Just("gauss:0.5,1e-300".to_string()),
        Just("expr:exp(-1000*x)".to_string()),
        Just("expr:1+x".to_string()),
        Just("expr:x-5".to_string()),
        Just("mix:0.5*uniform,0.5*gauss:0.3,0.1".to_string()),
        Just("mix:1*gauss:0.5,1e-300,1*uniform".to_string()),
        Just("mix:0*uniform,0*linear".to_string()),
        (prop::collection::vec((0u32..4, 0u32..5), 1..20)).prop_map(|parts| {
            let comp = ["uniform", "linear", "gauss:0.5,0.01", "uniform:0,0.5"];
            let body: Vec<String> = parts
                .iter()
                .map(|(w, c)| format!("{w}*{}", comp[*c as usize % comp.len()]))
                .collect();
            format!("mix:{}", body.join(","))
        }),
        "[ -~]{0,40}".prop_map(|junk| format!("mix:{junk}")),
    ]
}

fn target() -> impl Strategy<Value = String> {
    prop_oneof![
        expr().prop_map(|e| format!("abs({})", e.natural())),
        Just("x^400".to_string()),
        Just("exp(-740*x)".to_string()),
        Just("exp(-1/x)".to_string()),
        Just("exp(-(x-0.5)^2/1e-14)".to_string()),
        Just("0".to_string()),
        Just("1e300".to_string()),
        Just("max(x-0.9,0)".to_string()),
    ]
}

proptest! {
    #![proptest_config(cases(96))]

    /// A problem is refused with a typed error, or SIR runs on it: every output in the
    /// domain, the counts adding up, and the exact density either bounded and finite or
    /// unresolved (a warning, not a failure).
    #[test]
    fn random_problems_sample_or_are_refused(
        target in target(),
        domain in domain(),
        proposal in proposal(),
        m in prop::sample::select(vec![1u64, 2, 7, 1500]),
        streaming in any::<bool>(),
    ) {
        let spec = ProblemSpec { target, integrand: None, proposal, domain, exact: None };
        let problem = match spec.build() {
            Ok(p) => p,
            Err(e) => {
                prop_assert!(!e.to_string().contains('\n'));
                return Ok(());
            }
        };
        let cfg = SampleConfig {
            m,
            n: 48,
            seed: 9,
            method: if streaming { Method::Streaming } else { Method::Batch },
            bins: 16,
        };
        match sample(&problem, &cfg, &Control::new(), |_| {}) {
            Ok(r) => {
                prop_assert_eq!(r.hist.total() + r.null_samples, 48);
                prop_assert!(r.hints.iter().all(|y| problem.domain.contains(*y)));
                prop_assert!(r.density().iter().all(|d| d.is_finite()));
            }
            Err(CoreError::NonFinite { .. } | CoreError::Negative { .. }) => {}
            Err(e) => prop_assert!(false, "{spec:?}: {e}"),
        }
        match ExactDensity::new(&problem.target, &problem.proposal, m) {
            Ok(e) => {
                prop_assert!(e.nodes() < 30_000, "{} u nodes", e.nodes());
                let (a, b) = (problem.domain.a(), problem.domain.b());
                for v in e.bin_averages(a, b, 8) {
                    prop_assert!(v.is_finite() && v >= 0.0, "{spec:?}: {v}");
                }
                prop_assert!((0.0..=1.0 + 1e-9).contains(&e.mass()));
            }
            Err(CoreError::Unresolved(_) | CoreError::NonFinite { .. } | CoreError::Negative { .. }) => {}
            Err(e) => prop_assert!(false, "{spec:?}: {e}"),
        }
        match NormalizedTarget::new(&problem.target, problem.domain) {
            Ok(t) => prop_assert!(t.integral() > 0.0 && t.integral().is_finite()),
            // A target that is infinite or negative somewhere is refused as sampling
            // refuses it (abs(0.25/atan2(-x, 0.25/-x)) is inf next to 0).
            Err(
                CoreError::Unresolved(_)
                | CoreError::Parameter { .. }
                | CoreError::NonFinite { .. }
                | CoreError::Negative { .. },
            ) => {}
            Err(e) => prop_assert!(false, "{spec:?}: {e}"),
        }
    }
}

// ------------------------------------------------------------------ files

fn point() -> impl Strategy<Value = String> {
    prop_oneof![
        (-20i32..20, -5i32..20).prop_map(|(x, y)| format!(
            "[{}, {}]",
            x as f64 / 10.0,
            y as f64 / 10.0
        )),
        Just("[0.5]".to_string()),
        Just("[0.1, 0.2, 0.3]".to_string()),
        Just("[nan, 1.0]".to_string()),
        Just("[1e308, -1e308]".to_string()),
        Just("\"x\"".to_string()),
    ]
}

/// A TOML number of a motion's or flicker's field: ordinary, edge, hostile.
fn motion_number() -> impl Strategy<Value = String> {
    prop_oneof![
        (-3.0f64..3.0).prop_map(|v| format!("{v:e}")),
        Just("0".to_string()),
        Just("1e6".to_string()),
        Just("1e7".to_string()),
        Just("-1".to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("1e-300".to_string()),
    ]
}

/// An optional `motion = {...}` line (sometimes missing its period, sometimes with an unknown
/// key) and an optional `flicker = {...}` line.
fn motion_lines() -> impl Strategy<Value = String> {
    let motion = prop_oneof![
        Just(String::new()),
        (
            motion_number(),
            motion_number(),
            motion_number(),
            motion_number()
        )
            .prop_map(|(dx, dy, r, p)| format!(
                "motion = {{ offset = [{dx}, {dy}], rotate = {r}, period = {p} }}\n"
            )),
        motion_number().prop_map(|dx| format!("motion = {{ offset = [{dx}, 0.0] }}\n")),
        Just("motion = { period = 10, spin = 1 }\n".to_string()),
    ];
    let flicker = prop_oneof![
        Just(String::new()),
        (motion_number(), motion_number())
            .prop_map(|(low, p)| format!("flicker = {{ low = {low}, period = {p} }}\n")),
    ];
    (motion, flicker).prop_map(|(m, f)| m + &f)
}

fn scene_text() -> impl Strategy<Value = String> {
    let emitter = (
        point(),
        point(),
        prop_oneof![Just(1.0), Just(0.0), Just(-1.0), Just(1e-320), Just(1e308)],
        motion_lines(),
    )
        .prop_map(|(a, b, r, m)| format!("[[emitter]]\na = {a}\nb = {b}\nradiance = {r:e}\n{m}"));
    let occluder = (point(), point(), motion_lines()).prop_map(|(a, b, m)| {
        // Occluders take no flicker: a file that gives one is refused.
        format!("[[occluder]]\na = {a}\nb = {b}\n{m}")
    });
    let row = (
        point(),
        point(),
        point(),
        prop_oneof![Just(0u64), Just(3), Just(10_000_000_000)],
    )
        .prop_map(|(a, b, s, c)| {
            format!("[[occluder_row]]\na = {a}\nb = {b}\nstep = {s}\ncount = {c}\n")
        });
    let extra = prop_oneof![
        Just(String::new()),
        Just("colour = 1\n".to_string()),
        Just(format!("x = {}1{}\n", "[".repeat(64), "]".repeat(64))),
        Just("pixels = 0\n".to_string()),
        Just("pixels = 100000000\n".to_string()),
    ];
    (
        prop_oneof![Just(0.5), Just(1.5), Just(-0.1)],
        prop::collection::vec(emitter, 0..4),
        prop::collection::vec(occluder, 0..4),
        prop::collection::vec(row, 0..2),
        extra,
    )
        .prop_map(|(albedo, es, os, rows, extra)| {
            format!(
                "name = \"p\"\nalbedo = {albedo}\n{extra}{}{}{}",
                es.concat(),
                os.concat(),
                rows.concat()
            )
        })
}

proptest! {
    #![proptest_config(cases(256))]

    /// A scene file loads into a valid scene that renders finite radiance (at frame 0 and at
    /// a later frame of its motion), or is refused with one line naming the file.
    #[test]
    fn random_scene_files_load_or_are_refused(text in scene_text(), frame in 0u64..1000) {
        match Scene::from_toml(&text, "p.toml") {
            Ok(s) => {
                s.validate().unwrap();
                let later = s.at_frame(frame);
                prop_assert!(later.validate().is_ok(), "frame {frame} of a valid scene: {:?}", later.validate());
                let settings = MethodSettings::with_m(3);
                let s = if frame % 2 == 0 { s } else { later };
                let img = render(&s, SceneMethod::Ris, &settings, Goal::Samples(2), 4, 1, &Control::new());
                match img {
                    Ok(img) => prop_assert!(img.radiance.iter().all(|r| r.is_finite())),
                    Err(e) => prop_assert!(matches!(e, CoreError::NonFinite { .. }), "{e}"),
                }
            }
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(!msg.contains('\n') && msg.contains("p.toml"), "{msg}");
            }
        }
    }

    /// A preset file parses into presets that all build, or is refused with one line.
    #[test]
    fn random_preset_files_parse_or_are_refused(
        target in target(),
        proposal in proposal(),
        domain in domain(),
        m in prop_oneof![Just("8"), Just("0"), Just("99999999999999"), Just("\"x\"")],
        extra in prop_oneof![
            Just(""),
            Just("colour = 1\n"),
            Just("figure_m = [1, 0]\n"),
            Just("exact = \"1e308*10\"\n"),
            Just("exact = \"0/0\"\n"),
            Just("exact = \"2\"\n"),
        ],
    ) {
        let text = format!(
            "[[preset]]\nname = \"p\"\ntitle = \"t\"\ndescription = \"d\"\ntarget = {target:?}\n\
             proposal = {proposal:?}\ndomain = [{:?}, {:?}]\nm = {m}\n{extra}",
            domain[0], domain[1]
        );
        match Presets::parse(&text, "p.toml") {
            Ok(p) => {
                for preset in p.all() {
                    let built = preset.spec.build().unwrap();
                    // An exact value is a finite number, or the file was refused.
                    prop_assert!(built.exact.is_none_or(f64::is_finite), "{:?}", built.exact);
                }
            }
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(!msg.contains('\n') && msg.contains("p.toml"), "{msg}");
            }
        }
    }
}

// ------------------------------------------------------------------ echoes of user text

proptest! {
    #![proptest_config(cases(64))]

    /// A refused problem's message stays short whatever the length of the text it echoes
    /// (up to ten times the expression limit, spaces included).
    #[test]
    fn refusals_of_long_texts_stay_short(
        piece in "[-x+*/( )e9a]{1,12}",
        reps in 1usize..10_000,
        field in 0usize..3,
    ) {
        let text = piece.repeat(reps);
        let mut spec = ProblemSpec {
            target: "x".into(),
            integrand: None,
            proposal: "uniform".into(),
            domain: ["0".into(), "1".into()],
            exact: None,
        };
        match field {
            0 => spec.target = text,
            1 => spec.proposal = format!("expr:{text}"),
            _ => spec.domain[1] = text,
        }
        if let Err(e) = spec.build() {
            let msg = e.to_string();
            // A fixed text (the list of functions) and at most three shortened echoes.
            prop_assert!(msg.chars().count() < 800, "{} characters: {msg:.300}", msg.chars().count());
        }
    }
}

// ------------------------------------------------------------------ ReSTIR's options

proptest! {
    #![proptest_config(cases(512))]

    /// `--spatial` and `--mis` texts parse into settings within the limits, or are refused
    /// with a message; parsed settings pass the reuse check.
    #[test]
    fn reuse_options_parse_within_limits_or_are_refused(
        text in prop_oneof![
            "[0-9]{1,6},[0-9]{1,6},[0-9]{1,3}",
            "[-0-9, .e]{0,16}",
            "(off|OFF|none| off )",
        ],
        mis in "[a-zA-Z ]{0,10}",
    ) {
        use ris_lab::core::limits;
        use ris_lab::core::scene::{Mis, Reuse, Spatial};
        match Spatial::parse(&text) {
            Ok(Some(s)) => {
                prop_assert!(s.k >= 1 && s.k as u64 <= limits::REUSE_NEIGHBOURS.max);
                prop_assert!(limits::REUSE_RADIUS.contains(s.radius as u64));
                prop_assert!(s.iterations >= 1 && s.iterations as u64 <= limits::REUSE_ITERATIONS.max);
                let r = Reuse { spatial: Some(s), ..Reuse::default() };
                prop_assert!(r.check().is_ok());
            }
            Ok(None) => {}
            Err(e) => prop_assert!(!e.to_string().is_empty() && e.to_string().len() < 400),
        }
        if let Err(e) = mis.parse::<Mis>() {
            prop_assert!(e.to_string().contains("pairwise"));
        }
    }
}

proptest! {
    #![proptest_config(cases(64))]

    /// A visibility cache of any size a user can ask for, with or without its learned
    /// proposal (which needs the cache), is either within its limits, and a few frames
    /// render to finite values, or refused before any work with an error naming the cache.
    /// Its memory (pixels × lights × bins cells) is bounded by the one table.
    #[test]
    fn guides_are_bounded_or_refused(
        pixels in prop_oneof![1usize..=64, 1usize..=65_536],
        bins in prop_oneof![0u32..=32, 0u32..=5_000],
        many in any::<bool>(),
        defensive in prop_oneof![Just(0.1), Just(1.0), -1.0f64..=2.0],
        rebuild in prop_oneof![Just(128u64), 0u64..=4, any::<u64>()],
        restir in any::<bool>(),
    ) {
        use ris_lab::core::limits;
        use ris_lab::core::scene::{GuideSettings, Prepared, Renderer, Reuse};
        let scene = Scene::builtin(if many { "many-lights" } else { "penumbra" }).unwrap();
        let lights = scene.emitters.len() as u64;
        let settings = MethodSettings {
            m: Some(2),
            guide: GuideSettings { bins, defensive, rebuild },
            reuse: Reuse { spatial: None, guide: true, ..Reuse::default() },
        };
        let method = if restir { SceneMethod::Restir } else { SceneMethod::Guided };
        let renderer = Renderer::new(Prepared::new(&scene).unwrap(), method, &settings, pixels, 1);
        let cells = pixels as u64 * lights * bins as u64;
        let fits = limits::GUIDE_BINS.contains(bins as u64)
            && limits::GUIDE_CELLS.contains(cells)
            && limits::GUIDE_DEFENSIVE.check(defensive).is_ok()
            && limits::GUIDE_REBUILD.contains(rebuild);
        match renderer {
            Ok(mut r) => {
                prop_assert!(fits, "{pixels} pixels × {lights} lights × {bins} bins accepted");
                if pixels <= 64 {
                    r.pass(3, &Control::new()).unwrap();
                    prop_assert!(r.image().radiance.iter().all(|v| v.is_finite() && *v >= 0.0));
                }
            }
            Err(e) => {
                prop_assert!(!fits);
                let msg = e.to_string();
                prop_assert!(
                    msg.contains("guide") || msg.contains("defensive") || msg.contains("rebuild"),
                    "{msg}"
                );
            }
        }
    }
}

proptest! {
    #![proptest_config(cases(256))]

    /// An exported merge step's work, 3 × M × merges candidates, is accepted exactly when it
    /// is within its limit (products beyond u64 included), and refused with the limit's name
    /// (0 merges too, though `--draws` already refuses 0).
    #[test]
    fn merge_exports_are_bounded_or_refused(
        m in prop_oneof![1u64..=64, 1u64..=10_000_000, Just(u64::MAX)],
        merges in prop_oneof![0u64..=1000, 0u64..=1_000_000_000_000, Just(u64::MAX)],
    ) {
        use ris_lab::core::limits;
        // Exact in u128 unless both are near u64::MAX (None: far beyond any limit).
        let want = (m as u128).checked_mul(merges as u128).and_then(|p| p.checked_mul(3));
        let fits = want.is_some_and(|w| (1..=limits::MERGE_CANDIDATES.max as u128).contains(&w));
        match limits::merge_candidates(m, merges) {
            Ok(c) => {
                prop_assert!(fits);
                prop_assert_eq!(Some(c as u128), want);
            }
            Err(e) => {
                prop_assert!(!fits, "{e}");
                prop_assert!(e.to_string().contains("merge candidates"), "{e}");
            }
        }
    }
}

// ------------------------------------------------------------------ proposal specs

/// A number as a person might write it: any finite f64 in plain, exponent or debug form,
/// or a short constant expression.
fn number_text() -> impl Strategy<Value = String> {
    prop_oneof![
        (0u32..40).prop_map(|k| format!("{}", k as f64 * 0.05)),
        any::<f64>()
            .prop_filter("finite", |v| v.is_finite())
            .prop_map(|v| format!("{v:e}")),
        (-1e6..1e6f64).prop_map(|v| format!("{v}")),
        (1e-320..1e-300f64).prop_map(|v| format!("{v:?}")),
        Just("pi/4".to_string()),
        Just("-0".to_string()),
        Just("1/3".to_string()),
    ]
}

/// One proposal (not a mixture), with random spaces around its parts.
fn simple_proposal_text() -> impl Strategy<Value = String> {
    let sp = || prop::sample::select(vec!["", " ", "  "]);
    prop_oneof![
        Just("uniform".to_string()),
        Just("linear".to_string()),
        (number_text(), number_text(), sp(), sp())
            .prop_map(|(a, b, s, t)| format!("uniform:{s}{a}{t},{s}{b}")),
        (number_text(), number_text(), sp(), sp())
            .prop_map(|(a, b, s, t)| format!("gauss:{s}{a},{t}{b}{s}")),
        prop::sample::select(vec!["1+x", "x^2 + 0.1", "max(x, 0.5)", "exp(-3*x)", "sin("])
            .prop_map(|e| format!("expr:{e}")),
    ]
}

/// A proposal text: one of the above, a mixture of them, or one of the problems' proposals
/// (junk included).
fn proposal_text() -> impl Strategy<Value = String> {
    prop_oneof![
        simple_proposal_text(),
        prop::collection::vec((number_text(), simple_proposal_text()), 1..6).prop_map(|parts| {
            let body: Vec<String> = parts.iter().map(|(w, p)| format!("{w}*{p}")).collect();
            format!("mix:{}", body.join(", "))
        }),
        proposal(),
    ]
}

proptest! {
    #![proptest_config(cases(512))]

    /// Text → spec → text → spec gives the same spec, and the printed text is a fixed
    /// point; the proposal built from the spec has the density of the one built from the
    /// original text (or both are refused), bit for bit at points across the domain.
    #[test]
    fn proposal_specs_round_trip_through_their_text(text in proposal_text()) {
        use ris_lab::core::{Domain, Proposal, ProposalSpec};
        let Ok(spec) = text.parse::<ProposalSpec>() else {
            return Ok(());
        };
        let printed = spec.to_string();
        let again: ProposalSpec = printed.parse().map_err(|e| {
            TestCaseError::fail(format!("`{text}` printed as `{printed}`: {e}"))
        })?;
        prop_assert_eq!(&again, &spec, "`{}` printed as `{}`", text, printed);
        prop_assert_eq!(again.to_string(), printed.clone());
        let d = Domain::new(-1.0, 2.0).unwrap();
        match (Proposal::parse(&text, d), Proposal::new(&again, d)) {
            (Ok(p), Ok(q)) => {
                for i in 0..=30 {
                    let x = -1.0 + 0.1 * i as f64;
                    prop_assert_eq!(p.pdf(x).to_bits(), q.pdf(x).to_bits(), "`{}` at {}", text, x);
                }
            }
            (Err(_), Err(_)) => {}
            (p, q) => prop_assert!(false, "`{text}`: {:?} vs {:?}", p.err(), q.err()),
        }
    }
}

proptest! {
    #![proptest_config(cases(256))]

    /// The explainer takes any M and bins within their limits and refuses the rest by
    /// name; taken, its running histogram has the bins asked for and counts each draw once.
    #[test]
    fn explainers_are_bounded_or_refused(
        m in prop_oneof![1u64..=1024, 0u64..=1_000_000, Just(u64::MAX)],
        bins in prop_oneof![1usize..=1000, 0usize..=100_000, Just(usize::MAX)],
        draws in 0u64..=8,
    ) {
        use ris_lab::core::explainer::Explainer;
        use ris_lab::core::limits;
        let preset = Presets::builtin().unwrap();
        let problem = preset.get("egsr2005-fig1").unwrap().spec.build().unwrap();
        let fits_m = limits::EXPLAINER_M.contains(m);
        let fits_bins = limits::EXPLAINER_BINS.contains(bins as u64);
        match Explainer::new(problem, m, Method::Batch, 7, bins) {
            Ok(mut ex) => {
                prop_assert!(fits_m && fits_bins, "M = {m}, bins = {bins} taken");
                prop_assert_eq!(ex.run(draws, None).unwrap(), draws);
                prop_assert_eq!(ex.histogram().bins(), bins);
                prop_assert_eq!(ex.histogram().total(), draws);
            }
            Err(e) => {
                prop_assert!(!(fits_m && fits_bins), "{e}");
                let msg = e.to_string();
                prop_assert!(msg.contains("M =") || msg.contains("explainer bins"), "{msg}");
            }
        }
    }
}
