//! `ris-lab scene`: flatland direct lighting by every scene method (IS, RIS, streaming RIS,
//! guided sampling, ReSTIR) against the exact reference, at equal samples or equal time;
//! sweeps over M and over the occluder count.

use std::io::Write;

use anyhow::Result;
use clap::{Args, ValueEnum};
use ris_lab::core::CoreError;
use ris_lab::core::limits;
use ris_lab::core::sampling::run_seed;
use ris_lab::core::scene::guide::DEFAULT_REBUILD;
use ris_lab::core::scene::{
    DEFAULT_CONFIDENCE_CAP, Goal, GuideSettings, MethodSettings, Mis, Reuse, Scene, SceneImage,
    SceneMethod, Scored, SweepConfig, TemporalMis, m_sweep, occluder_sweep, reference, render,
};
use ris_lab::report::{
    SceneRenders, m_sweep_json, m_sweep_table, occluder_sweep_json, occluder_sweep_table,
    sweeps_csv,
};

use super::{DEFAULT_SEED, control, parse, print_warnings, progress, with_threads};

/// Which methods to run: one of [`SceneMethod::ALL`], or all of them.
pub type SceneMethodChoice = parse::Choice<SceneMethod>;

/// A switch that can be given bare (`--temporal`), as `on` or as `off`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Switch {
    On,
    Off,
}

/// The reuse options of ReSTIR. Those not given are [`Reuse::default`]'s for a still
/// rendering and [`Reuse::moving`]'s for an animation (`--frames`).
#[derive(Debug, Args)]
pub struct ReuseArgs {
    /// ReSTIR's spatial reuse: K neighbours within RADIUS pixels, ITERATIONS times per frame
    /// (or `off`) [default: 2,8,1; off with --frames].
    #[arg(long, value_parser = parse::spatial, value_name = "K,RADIUS,ITERATIONS|off",
          allow_hyphen_values = true)]
    pub spatial: Option<parse::SpatialChoice>,
    /// ReSTIR's temporal reuse: each pixel's reservoir of the previous frame joins the next
    /// [default: off; on with --frames].
    #[arg(long, value_enum, num_args = 0..=1, default_missing_value = "on")]
    pub temporal: Option<Switch>,
    /// The previous frame's reservoir counts for at most C × M candidates [default: 20; 1 with
    /// --frames].
    #[arg(long, value_parser = parse::confidence_cap, value_name = "C",
          allow_negative_numbers = true)]
    pub confidence_cap: Option<f64>,
    /// Trace each initial sample's shadow ray before reuse (occluded samples do not spread)
    /// [default: off; on with --frames].
    #[arg(long, value_enum, num_args = 0..=1, default_missing_value = "on")]
    pub visibility_reuse: Option<Switch>,
    /// The MIS weights of temporal reuse in a moving scene: prior (the previous frame's
    /// target: unbiased), current (this frame's: biased where the lighting changed) or
    /// uniform (1/M, biased) [default: prior].
    #[arg(long, value_parser = parse::single(&TemporalMis::ALL, TemporalMis::name),
          allow_hyphen_values = true)]
    pub temporal_mis: Option<TemporalMis>,
    /// MIS weights of the combinations: uniform (1/M, biased), balance (unbiased, O(k²)) or
    /// pairwise (unbiased, O(k)) [default: pairwise].
    #[arg(long, value_parser = parse::single(&Mis::ALL, Mis::name),
          allow_hyphen_values = true)]
    pub mis: Option<Mis>,
    /// ReSTIR uses the guide (see --bins, --defensive, --rebuild): its learned proposal for
    /// the initial candidates and its visibility estimates in the resampling targets
    /// [default: off].
    #[arg(long, value_enum, num_args = 0..=1, default_missing_value = "on")]
    pub guide: Option<Switch>,
}

impl ReuseArgs {
    /// The reuse asked for, the options not given taken from `defaults`.
    pub fn reuse(&self, defaults: Reuse) -> Reuse {
        let on = |s: Option<Switch>, d: bool| s.map_or(d, |s| s == Switch::On);
        let cap = self
            .confidence_cap
            .or(defaults.temporal)
            .unwrap_or(DEFAULT_CONFIDENCE_CAP);
        Reuse {
            spatial: self.spatial.map_or(defaults.spatial, |s| s.0),
            temporal: on(self.temporal, defaults.temporal.is_some()).then_some(cap),
            temporal_mis: self.temporal_mis.unwrap_or(defaults.temporal_mis),
            visibility: on(self.visibility_reuse, defaults.visibility),
            mis: self.mis.unwrap_or(defaults.mis),
            guide: on(self.guide, defaults.guide),
        }
    }
}

/// The guide's options (guided sampling, and ReSTIR with --guide); the defaults are
/// [`GuideSettings::default`]'s.
#[derive(Debug, Args)]
pub struct GuideArgs {
    /// Bins per light of the guide's visibility cache.
    #[arg(long, value_parser = parse::guide_bins, value_name = "BINS", default_value = "32",
          allow_negative_numbers = true)]
    pub bins: u64,
    /// The share of candidates drawn from the power proposal rather than the learned one,
    /// in (0, 1] (1: the guide only weighs the targets).
    #[arg(long, value_parser = parse::defensive, value_name = "SHARE", default_value = "0.1",
          allow_negative_numbers = true)]
    pub defensive: f64,
    /// Frames between rebuilds of the learned proposal (after frames 1, 2, 4, …).
    #[arg(long, value_parser = parse::rebuild, value_name = "FRAMES",
          default_value_t = DEFAULT_REBUILD, allow_negative_numbers = true)]
    pub rebuild: u64,
}

impl GuideArgs {
    pub fn guide(&self) -> GuideSettings {
        GuideSettings {
            bins: self.bins as u32,
            defensive: self.defensive,
            rebuild: self.rebuild,
        }
    }
}

/// Output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SceneFormat {
    Table,
    Json,
    /// Per-pixel radiance of each method (sweeps: one row per measured point).
    Csv,
}

/// Render a flatland direct-lighting scene by each method and compare with the reference.
#[derive(Debug, Args)]
pub struct SceneArgs {
    /// A built-in scene (penumbra, many-lights) or the path of a scene file (TOML).
    #[arg(long, default_value = "many-lights", value_name = "NAME|PATH")]
    pub scene: String,
    /// Methods to run (guided: adaptive importance sampling from the rendering's own shadow
    /// rays; restir: reservoir reuse), or all.
    #[arg(long, value_parser = parse::one_of(&SceneMethod::ALL, SceneMethod::name, true),
          default_value = "all")]
    pub method: SceneMethodChoice,
    /// Candidates per sample (default: 8, and 1 for guided sampling).
    #[arg(short = 'm', long = "m", value_parser = parse::m, allow_negative_numbers = true)]
    pub m: Option<u64>,
    /// Samples per pixel (equal samples; ignored with --time-budget).
    #[arg(long, value_parser = parse::spp, allow_negative_numbers = true, default_value = "64")]
    pub spp: u64,
    /// Receiver pixels (default: the scene's).
    #[arg(long, value_parser = parse::pixels, allow_negative_numbers = true)]
    pub pixels: Option<u64>,
    /// Random seed (results do not depend on the thread count).
    #[arg(long, value_parser = parse::seed, allow_negative_numbers = true,
          default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// Seconds per method: render each for equal time instead of equal samples (with a
    /// sweep: seconds per configuration, default 1).
    #[arg(long, value_name = "SECONDS", value_parser = parse::seconds,
          allow_negative_numbers = true)]
    pub time_budget: Option<f64>,
    /// Sweep RIS (or streaming RIS with --method streaming-ris) over these M at equal
    /// time, against IS.
    #[arg(long, value_delimiter = ',', value_parser = parse::m_value,
          allow_negative_numbers = true, value_name = "M,M,...")]
    pub sweep_m: Option<Vec<u64>>,
    /// Repeat the sweep over M with this many occluders (evenly thinned), fit the cost
    /// model and compare its best M with the measured one.
    #[arg(long, value_delimiter = ',', value_parser = parse::occluders,
          allow_negative_numbers = true, value_name = "K,K,...")]
    pub sweep_occluders: Option<Vec<u64>>,
    /// Worker threads (default: all cores).
    #[arg(long, value_parser = parse::threads, allow_negative_numbers = true)]
    pub threads: Option<u64>,
    /// Repeat every rendering with this many independent seeds: MSE and seconds are
    /// averaged, and the bias (mean signed error against the reference) gets a standard error.
    #[arg(long, value_parser = parse::runs, allow_negative_numbers = true, default_value = "1")]
    pub runs: u64,
    /// A moving scene's still scene of frame T (the reference is that frame's) [default: 0].
    #[arg(long, value_parser = parse::at_frame, value_name = "T", allow_negative_numbers = true)]
    pub at_frame: Option<u64>,
    /// Animate: render F frames of the scene, each frame's image from that frame's samples
    /// (and, for ReSTIR, the reservoirs carried from earlier frames), each scored against its
    /// own exact reference.
    #[arg(long, value_parser = parse::frames, value_name = "F", allow_negative_numbers = true)]
    pub frames: Option<u64>,
    /// With --frames: samples per pixel and frame (for guided sampling and ReSTIR, frames of
    /// one sample) [default: 1].
    #[arg(long, value_parser = parse::spp, value_name = "K", allow_negative_numbers = true)]
    pub spp_per_frame: Option<u64>,
    /// With --frames: equal time per frame, as many samples per pixel as fit MS milliseconds
    /// (at least one).
    #[arg(long, value_parser = parse::frame_budget, value_name = "MS",
          allow_negative_numbers = true)]
    pub frame_budget: Option<f64>,
    /// With --frames: frames left out of the scores at the start [default: a quarter of them,
    /// at most 16].
    #[arg(long, value_parser = parse::warmup, value_name = "W", allow_negative_numbers = true)]
    pub warmup: Option<u64>,
    #[command(flatten)]
    pub reuse: ReuseArgs,
    #[command(flatten)]
    pub guide: GuideArgs,
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    pub format: SceneFormat,
}

/// The sweeps' M values when only --sweep-occluders is given.
const DEFAULT_SWEEP_M: [u64; 7] = [1, 2, 4, 8, 16, 32, 64];

pub fn run(args: &SceneArgs) -> Result<()> {
    let loaded = Scene::load(&args.scene)?;
    let pixels = match args.pixels {
        Some(p) => p as usize,
        None => loaded.pixels,
    };
    refuse_mixed_modes(args)?;
    if args.frames.is_some() {
        return animation(args, &loaded, pixels);
    }
    // A still rendering of a moving scene renders one of its frames.
    let scene = loaded.at_frame(args.at_frame.unwrap_or(0));
    if args.sweep_m.is_some() || args.sweep_occluders.is_some() {
        return sweeps(args, &scene, pixels);
    }
    limits::SCENE_SAMPLES.check((pixels as u64).saturating_mul(args.spp))?;
    let methods = args.method.values(&SceneMethod::ALL);
    let control = super::control();
    let goal = match args.time_budget {
        Some(t) => Goal::Seconds(t),
        None => Goal::Samples(args.spp),
    };
    let settings = MethodSettings {
        m: args.m,
        guide: args.guide.guide(),
        reuse: args.reuse.reuse(Reuse::default()),
    };
    for &method in &methods {
        settings.check(method)?;
    }
    let runs = args.runs;
    let (reference, images) = with_threads(args.threads, || {
        let reference = reference(&scene, pixels, &control)?;
        let images = methods
            .iter()
            .map(|&method| {
                let _bar = match goal {
                    Goal::Samples(spp) => Some(progress::watch(
                        &control,
                        pixels as u64 * spp * runs,
                        "samples",
                        method.to_string(),
                    )),
                    Goal::Seconds(_) => None,
                };
                (0..runs)
                    .map(|r| {
                        let seed = run_seed(args.seed, r);
                        render(&scene, method, &settings, goal, pixels, seed, &control)
                    })
                    .collect::<ris_lab::core::Result<Vec<SceneImage>>>()
            })
            .collect::<ris_lab::core::Result<Vec<Vec<SceneImage>>>>()?;
        Ok::<_, CoreError>((reference, images))
    })??;
    let scored = images
        .into_iter()
        .map(|imgs| Scored::of_runs(imgs, &reference))
        .collect::<ris_lab::core::Result<Vec<_>>>()?;
    let warnings = Scored::warnings(&reference, &scored);
    let runs: Vec<&Scored> = scored.iter().collect();
    let report = SceneRenders {
        settings,
        scene: &scene,
        reference: &reference,
        runs: &runs,
        seed: args.seed,
        goal,
        warnings: &warnings,
    };
    print_warnings(&warnings);
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    match args.format {
        SceneFormat::Json => {
            serde_json::to_writer_pretty(&mut out, &report.json())?;
            writeln!(out)?;
        }
        SceneFormat::Csv => write!(out, "{}", report.csv())?,
        SceneFormat::Table => write!(out, "{}", report.table())?,
    }
    out.flush()?;
    Ok(())
}

/// Options that belong to different modes (a still rendering, an animation, sweeps) given
/// together: one line saying which.
fn refuse_mixed_modes(a: &SceneArgs) -> Result<()> {
    let animated = a.frames.is_some();
    let given = |flag: &'static str, yes: bool| yes.then_some(flag);
    let animation_only = [
        given("--spp-per-frame", a.spp_per_frame.is_some()),
        given("--frame-budget", a.frame_budget.is_some()),
        given("--warmup", a.warmup.is_some()),
    ];
    let still_only = [
        given("--at-frame", a.at_frame.is_some()),
        given("--time-budget", a.time_budget.is_some()),
        given("--sweep-m", a.sweep_m.is_some()),
        given("--sweep-occluders", a.sweep_occluders.is_some()),
    ];
    let clash = |why: String| Err(CoreError::parameter("scene options", why).into());
    if animated {
        if let Some(flag) = still_only.into_iter().flatten().next() {
            return clash(format!(
                "{flag} renders a still frame; it does not go with --frames"
            ));
        }
        if a.spp_per_frame.is_some() && a.frame_budget.is_some() {
            return clash("give --spp-per-frame or --frame-budget, not both".into());
        }
    } else if let Some(flag) = animation_only.into_iter().flatten().next() {
        return clash(format!("{flag} needs --frames (an animation)"));
    }
    Ok(())
}

/// `ris-lab scene --frames F`: every method frame by frame, scored per frame.
fn animation(args: &SceneArgs, scene: &Scene, pixels: usize) -> Result<()> {
    use ris_lab::core::scene::PerFrame;
    use ris_lab::core::scene::animate::{AnimationConfig, animate, default_warmup};
    let frames = args.frames.unwrap_or(1);
    let cfg = AnimationConfig {
        frames,
        per: match args.frame_budget {
            Some(ms) => PerFrame::Seconds(ms / 1e3),
            None => PerFrame::Samples(args.spp_per_frame.unwrap_or(1)),
        },
        warmup: args.warmup.unwrap_or_else(|| default_warmup(frames)),
        pixels,
        seed: args.seed,
        runs: args.runs,
    };
    let methods = args.method.values(&SceneMethod::ALL);
    let settings = MethodSettings {
        m: args.m,
        guide: args.guide.guide(),
        reuse: args.reuse.reuse(Reuse::moving()),
    };
    for &method in &methods {
        settings.check(method)?;
    }
    cfg.check()?;
    let control = super::control();
    let rows: Vec<_> = methods.iter().map(|&m| (m, settings)).collect();
    let animated = with_threads(args.threads, || {
        let bar = progress::Bar::new(frames, "frames", "animation".into());
        animate(scene, &rows, &cfg, &control, |f| bar.set(f + 1))
    })??;
    let report = ris_lab::report::Animation {
        animated: &animated,
    };
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    match args.format {
        SceneFormat::Json => {
            serde_json::to_writer_pretty(&mut out, &report.json())?;
            writeln!(out)?;
        }
        SceneFormat::Csv => write!(out, "{}", report.csv())?,
        SceneFormat::Table => write!(out, "{}", report.table())?,
    }
    out.flush()?;
    Ok(())
}

fn sweep_config(args: &SceneArgs, pixels: usize, m_values: Vec<u64>) -> Result<SweepConfig> {
    limits::M_VALUES.check(m_values.len() as u64)?;
    Ok(SweepConfig {
        method: match args.method {
            parse::Choice::One(SceneMethod::StreamingRis) => SceneMethod::StreamingRis,
            parse::Choice::One(SceneMethod::Ris) | parse::Choice::All => SceneMethod::Ris,
            parse::Choice::One(
                m @ (SceneMethod::Is | SceneMethod::Guided | SceneMethod::Restir),
            ) => {
                return Err(CoreError::parameter(
                    "method",
                    format!("the sweeps over M run ris or streaming-ris against is, not {m}"),
                )
                .into());
            }
        },
        m_values,
        seconds_per_point: args.time_budget.unwrap_or(1.0),
        rounds: 4,
        pixels,
        seed: args.seed,
    })
}

fn sweeps(args: &SceneArgs, scene: &Scene, pixels: usize) -> Result<()> {
    let m_values = args
        .sweep_m
        .clone()
        .unwrap_or_else(|| DEFAULT_SWEEP_M.to_vec());
    let cfg = sweep_config(args, pixels, m_values)?;
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    if let Some(counts) = &args.sweep_occluders {
        limits::OCCLUDER_COUNTS.check(counts.len() as u64)?;
        let counts: Vec<usize> = counts.iter().map(|&c| c as usize).collect();
        let rows = with_threads(args.threads, || {
            let bar = progress::Bar::new(counts.len() as u64, "counts", "occluder sweep".into());
            occluder_sweep(scene, &counts, &cfg, &control(), |done, _| {
                bar.set(done as u64)
            })
        })??;
        match args.format {
            SceneFormat::Json => {
                serde_json::to_writer_pretty(&mut out, &occluder_sweep_json(scene, &cfg, &rows))?;
                writeln!(out)?;
            }
            SceneFormat::Csv => write!(out, "{}", sweeps_csv(&rows))?,
            SceneFormat::Table => write!(out, "{}", occluder_sweep_table(scene, &cfg, &rows))?,
        }
        out.flush()?;
        return Ok(());
    }
    let s = with_threads(args.threads, || m_sweep(scene, &cfg, &control()))??;
    match args.format {
        SceneFormat::Json => {
            serde_json::to_writer_pretty(&mut out, &m_sweep_json(&s))?;
            writeln!(out)?;
        }
        SceneFormat::Csv => write!(out, "{}", sweeps_csv(std::slice::from_ref(&s)))?,
        SceneFormat::Table => write!(out, "{}", m_sweep_table(&s, cfg.seconds_per_point, pixels))?,
    }
    out.flush()?;
    Ok(())
}
