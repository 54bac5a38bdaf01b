//! The command line: shared arguments, number parsing and error reporting.

pub mod bench;
#[cfg(feature = "gui")]
pub mod export;
#[cfg(feature = "gui")]
pub mod gui;
pub mod integrate;
pub mod presets;
pub mod sample;
pub mod scene;
pub mod stability;
pub mod tradeoff;

pub mod progress;

use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

use anyhow::{Context, Result, bail};
use clap::Args;
use ris_lab::core::domain::split_pair;
use ris_lab::core::limits::{self, CountLimit, RealLimit};
use ris_lab::core::parallel::Control;
use ris_lab::core::text::shorten;
use ris_lab::core::warning::Warning;
use ris_lab::core::{CoreError, Preset, Presets, Problem};

/// Default seed: runs are reproducible unless a seed is given.
pub const DEFAULT_SEED: u64 = 2005;

/// Where the problem comes from and what overrides it.
#[derive(Debug, Clone, Args)]
pub struct ProblemArgs {
    /// Preset to start from (`ris-lab presets` lists them).
    #[arg(long)]
    pub preset: Option<String>,
    /// Extra preset file (TOML with [[preset]] tables) to load before choosing the preset.
    #[arg(long, value_name = "PATH")]
    pub preset_file: Option<PathBuf>,
    /// Target g ≥ 0 as an expression in x, e.g. "cos(x)+sin(6*x)^4".
    #[arg(
        long,
        visible_alias = "g",
        value_name = "EXPR",
        allow_hyphen_values = true
    )]
    pub target: Option<String>,
    /// Proposal: uniform | uniform:LO,HI | linear | gauss:MU,SIGMA | expr:EXPR, or a
    /// mixture mix:W1*P1,W2*P2,… (e.g. mix:0.5*uniform,0.5*gauss:0.3,0.1).
    #[arg(long, value_name = "SPEC", allow_hyphen_values = true)]
    pub proposal: Option<String>,
    /// Domain A,B (expressions allowed: 0,pi/2).
    #[arg(long, value_name = "A,B", allow_hyphen_values = true)]
    pub domain: Option<String>,
}

impl ProblemArgs {
    /// The chosen preset (after loading `--preset-file`) and the problem with overrides
    /// applied; `default` names the preset used when none is given. With `integrand`,
    /// f is replaced too.
    pub fn resolve(&self, default: &str, integrand: Option<&str>) -> Result<(Preset, Problem)> {
        let mut presets = Presets::builtin().context("loading the shipped presets")?;
        let mut first_of_file = None;
        if let Some(path) = &self.preset_file {
            let file = Presets::from_file(path)?;
            first_of_file = match file.all().first() {
                Some(p) => Some(p.name.clone()),
                None => bail!(CoreError::Preset(format!(
                    "{} holds no preset",
                    path.display()
                ))),
            };
            presets.extend(file);
        }
        // A preset file given alone: its first preset.
        let name = self
            .preset
            .clone()
            .or(first_of_file)
            .unwrap_or_else(|| default.to_string());
        let preset = presets.get(&name)?.clone();
        self.finish(preset, integrand)
    }

    fn finish(&self, mut preset: Preset, integrand: Option<&str>) -> Result<(Preset, Problem)> {
        let spec = &mut preset.spec;
        if let Some(t) = &self.target {
            spec.target = t.clone();
            if integrand.is_none() && self.target.is_some() {
                // A new target invalidates the preset's exact value unless f is kept.
                if spec.integrand.is_none() {
                    spec.exact = None;
                }
            }
        }
        if let Some(f) = integrand {
            spec.integrand = Some(f.to_string());
            spec.exact = None;
        }
        if let Some(p) = &self.proposal {
            spec.proposal = p.clone();
        }
        if let Some(d) = &self.domain {
            let (a, b) = split_pair(d).ok_or_else(|| {
                CoreError::parameter("domain", format!("`{}` is not of the form A,B", shorten(d)))
            })?;
            spec.domain = [a.to_string(), b.to_string()];
            spec.exact = None;
        }
        let problem = spec.build()?;
        Ok((preset, problem))
    }
}

use ris_lab::core::limits::parse_count;

/// Parses `s` as a count within `limit` ([`CountLimit::parse`], as the app does); the
/// error names the value, the range and why.
pub fn count_in(limit: &CountLimit, s: &str) -> std::result::Result<u64, String> {
    limit.parse(s).map_err(|e| e.to_string())
}

/// Parses `s` as a number within `limit` ([`RealLimit::parse`]).
pub fn real_in(limit: &RealLimit, s: &str) -> std::result::Result<f64, String> {
    limit.parse(s).map_err(|e| e.to_string())
}

/// Value parsers for clap, one per limit of [`limits`] that a flag takes (the export's are
/// unused in a build without the app).
#[cfg_attr(not(feature = "gui"), allow(dead_code))]
pub mod parse {
    use super::{count_in, real_in};
    use ris_lab::core::limits;

    macro_rules! counts {
        ($($name:ident => $limit:expr),* $(,)?) => {$(
            #[doc = concat!("A count within `", stringify!($limit), "`.")]
            pub fn $name(s: &str) -> Result<u64, String> {
                count_in(&$limit, s)
            }
        )*};
    }
    counts! {
        m => limits::M,
        n => limits::N,
        bins => limits::BINS,
        threads => limits::THREADS,
        pixels => limits::PIXELS,
        spp => limits::SPP,
        draws => limits::DRAWS,
        bench_n => limits::BENCH_N,
        image_side => limits::IMAGE_SIDE,
        occluders => limits::OCCLUDERS,
        runs => limits::RUNS,
        guide_bins => limits::GUIDE_BINS,
        frames => limits::FRAMES,
        at_frame => limits::AT_FRAME,
        warmup => limits::WARMUP,
        rebuild => limits::GUIDE_REBUILD,
        frame_delay => limits::FRAME_DELAY_MS,
        gif_frames => limits::GIF_FRAMES,
    }

    /// The spatial reuse of ReSTIR: `K,RADIUS,ITERATIONS` or `off`.
    pub fn spatial(s: &str) -> Result<SpatialChoice, String> {
        ris_lab::core::scene::Spatial::parse(s)
            .map(SpatialChoice)
            .map_err(|e| e.to_string())
    }

    /// Spatial reuse as parsed: None is `off`.
    #[derive(Debug, Clone, Copy)]
    pub struct SpatialChoice(pub Option<ris_lab::core::scene::Spatial>);

    /// A parser for one of `all` by its `name`, or (with `all_too`) `all` of them: clap
    /// lists the names in the help and in a refusal, from the core's one list.
    pub fn one_of<T: Copy + Send + Sync + 'static>(
        all: &'static [T],
        name: fn(T) -> &'static str,
        all_too: bool,
    ) -> impl clap::builder::TypedValueParser<Value = Choice<T>> {
        use clap::builder::TypedValueParser;
        let mut names: Vec<&'static str> = all.iter().map(|&v| name(v)).collect();
        if all_too {
            names.push("all");
        }
        clap::builder::PossibleValuesParser::new(names).try_map(move |s: String| {
            if s == "all" {
                return Ok(Choice::All);
            }
            all.iter()
                .copied()
                .find(|&v| name(v) == s)
                .map(Choice::One)
                .ok_or_else(|| format!("unknown value `{s}`"))
        })
    }

    /// A parser for one of `all` by its `name` ([`one_of`] without `all`).
    pub fn single<T: Copy + Send + Sync + 'static>(
        all: &'static [T],
        name: fn(T) -> &'static str,
    ) -> impl clap::builder::TypedValueParser<Value = T> {
        use clap::builder::TypedValueParser;
        one_of(all, name, false).try_map(|c: Choice<T>| c.one().ok_or("one value, not all"))
    }

    /// A resampling form of [`Method::ALL`](ris_lab::core::sir::Method::ALL).
    pub fn method() -> impl clap::builder::TypedValueParser<Value = ris_lab::core::sir::Method> {
        use ris_lab::core::sir::Method;
        single(&Method::ALL, Method::name)
    }

    /// One value of a list, or all of them.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum Choice<T> {
        One(T),
        All,
    }

    impl<T: Copy> Choice<T> {
        /// The chosen values, in the list's order.
        pub fn values(self, all: &[T]) -> Vec<T> {
            match self {
                Choice::One(v) => vec![v],
                Choice::All => all.to_vec(),
            }
        }

        /// The one value (None for `all`).
        pub fn one(self) -> Option<T> {
            match self {
                Choice::One(v) => Some(v),
                Choice::All => None,
            }
        }
    }

    /// A frame budget in milliseconds within [`limits::FRAME_BUDGET_MS`].
    pub fn frame_budget(s: &str) -> Result<f64, String> {
        real_in(&limits::FRAME_BUDGET_MS, s)
    }

    /// A defensive share within [`limits::GUIDE_DEFENSIVE`].
    pub fn defensive(s: &str) -> Result<f64, String> {
        real_in(&limits::GUIDE_DEFENSIVE, s)
    }

    /// A confidence cap within [`limits::CONFIDENCE_CAP`].
    pub fn confidence_cap(s: &str) -> Result<f64, String> {
        real_in(&limits::CONFIDENCE_CAP, s)
    }

    /// A random seed: a whole number within [`limits::SEED`] (0 … 2^64 − 1), written as
    /// counts are (2005, 1e6, 10^6, 1_000); the refusal is one line naming the range.
    pub fn seed(s: &str) -> Result<u64, String> {
        let limit = &limits::SEED;
        let shown = super::shorten(s.trim());
        match super::parse_count(s) {
            Ok(v) => Ok(v),
            Err(_) => Err(format!(
                "seed = {shown} is refused: {} = {}",
                limit.why, limit.max
            )),
        }
    }

    /// One M of a list of M values (the refusal says which list).
    pub fn m_value(s: &str) -> Result<u64, String> {
        count_in(&limits::M, s).map_err(|e| format!("M values: {e}"))
    }

    /// Seconds of a time budget within [`limits::SECONDS`].
    pub fn seconds(s: &str) -> Result<f64, String> {
        real_in(&limits::SECONDS, s)
    }

    /// A presentation zoom within [`limits::ZOOM`].
    pub fn zoom(s: &str) -> Result<f64, String> {
        real_in(&limits::ZOOM, s)
    }

    /// A timeout within [`limits::TIMEOUT`].
    pub fn timeout(s: &str) -> Result<f64, String> {
        real_in(&limits::TIMEOUT, s)
    }

    /// A time budget of the trade-off's questions within [`limits::BUDGET`].
    pub fn budget(s: &str) -> Result<f64, String> {
        real_in(&limits::BUDGET, s)
    }

    /// A kernel bandwidth, read as a number: its range ([`limits::bandwidth`]) depends on
    /// the problem's domain and is checked once the problem is built.
    pub fn bandwidth(s: &str) -> Result<f64, String> {
        limits::parse_real("bandwidth", s).map_err(|e| e.to_string())
    }

    /// A standard error within [`limits::TARGET_ERROR`].
    pub fn target_error(s: &str) -> Result<f64, String> {
        real_in(&limits::TARGET_ERROR, s)
    }
}

/// Runs `f` on a rayon pool of `threads` threads (all cores when `None`); the count was
/// checked against [`limits::THREADS`] when parsed.
pub fn with_threads<T: Send>(threads: Option<u64>, f: impl FnOnce() -> T + Send) -> Result<T> {
    match threads {
        None => Ok(f()),
        Some(t) => {
            let t = limits::THREADS.check(t)?;
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(t as usize)
                .build()
                .context("starting the thread pool")?;
            Ok(pool.install(f))
        }
    }
}

/// The control every command's work runs under: Ctrl+C cancels it (a second Ctrl+C ends
/// the process at once).
pub fn control() -> Arc<Control> {
    static CONTROL: OnceLock<Arc<Control>> = OnceLock::new();
    CONTROL
        .get_or_init(|| {
            let c = Arc::new(Control::new());
            let handler = c.clone();
            // Without a handler (another one is installed), Ctrl+C ends the process as usual.
            let _ = ctrlc::set_handler(move || {
                if handler.is_cancelled() {
                    std::process::exit(130);
                }
                handler.cancel();
            });
            c
        })
        .clone()
}

/// `Err(Cancelled)` once `control` has been cancelled (Ctrl+C): for loops of a command that
/// do not look at the control themselves.
pub fn check_cancelled(control: &Control) -> Result<()> {
    if control.is_cancelled() {
        bail!(CoreError::Cancelled);
    }
    Ok(())
}

/// Exit code for an error: 130 when interrupted (Ctrl+C), 2 for bad input (anything the core
/// rejected, a path that cannot be written, an image the GPU cannot render, no display for
/// the app), 1 otherwise.
pub fn exit_code(e: &anyhow::Error) -> u8 {
    if e.chain()
        .any(|c| matches!(c.downcast_ref::<CoreError>(), Some(CoreError::Cancelled)))
    {
        return 130;
    }
    let bad_input = |c: &(dyn std::error::Error + 'static)| {
        #[cfg(feature = "gui")]
        if matches!(
            c.downcast_ref::<ris_lab::app::headless::HeadlessError>(),
            Some(
                ris_lab::app::headless::HeadlessError::NoAdapter(_)
                    | ris_lab::app::headless::HeadlessError::TooLarge { .. }
                    | ris_lab::app::headless::HeadlessError::Write(_)
            )
        ) || c.downcast_ref::<ris_lab::app::NoDisplay>().is_some()
        {
            return true;
        }
        c.downcast_ref::<CoreError>().is_some()
    };
    if e.chain().any(bad_input) { 2 } else { 1 }
}

/// Prints each warning on stderr as one `warning:` line.
pub fn print_warnings(warnings: &[Warning]) {
    for w in warnings {
        eprintln!("warning: {w}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts() {
        // The count syntax itself is tested with its parser (core::limits).
        let e = count_in(&limits::N, "-3").unwrap_err();
        assert!(e.contains("N = -3") && e.contains("out of range"), "{e}");
        let e = count_in(&limits::N, "18446744073709551616").unwrap_err();
        assert!(e.contains("out of range"), "{e}");
        assert!(
            count_in(&limits::THREADS, "100000")
                .unwrap_err()
                .contains("256")
        );
        assert!(
            real_in(&limits::SECONDS, "1e9")
                .unwrap_err()
                .contains("600")
        );
        assert!(real_in(&limits::SECONDS, "nan").is_err());
    }
}
