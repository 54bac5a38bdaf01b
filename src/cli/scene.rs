//! `ris-lab scene`: flatland direct lighting by IS, RIS and streaming RIS against the exact
//! reference, at equal samples or equal time; sweeps over M and over the occluder count.

use std::io::Write;

use anyhow::Result;
use clap::{Args, ValueEnum};
use ris_lab::core::CoreError;
use ris_lab::core::estimators::Estimator;
use ris_lab::core::limits;
use ris_lab::core::scene::{
    DEFAULT_CONFIDENCE_CAP, Goal, Mis, Reuse, Scene, SceneImage, Scored, SweepConfig, m_sweep,
    occluder_sweep, reference, render_with, run_seed,
};
use ris_lab::report::{
    SceneRenders, m_sweep_json, m_sweep_table, occluder_sweep_json, occluder_sweep_table,
    sweeps_csv,
};

use super::{DEFAULT_SEED, control, parse, print_warnings, progress, with_threads};

/// Which estimators to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SceneMethodChoice {
    Is,
    Ris,
    StreamingRis,
    /// RIS with reservoir reuse across pixels and passes (see --spatial, --temporal, --mis).
    Restir,
    All,
}

impl SceneMethodChoice {
    fn methods(self) -> Vec<Estimator> {
        match self {
            SceneMethodChoice::Is => vec![Estimator::Is],
            SceneMethodChoice::Ris => vec![Estimator::Ris],
            SceneMethodChoice::StreamingRis => vec![Estimator::StreamingRis],
            SceneMethodChoice::Restir => vec![Estimator::Restir],
            SceneMethodChoice::All => vec![
                Estimator::Is,
                Estimator::Ris,
                Estimator::StreamingRis,
                Estimator::Restir,
            ],
        }
    }
}

/// A switch that can be given bare (`--temporal`), as `on` or as `off`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Switch {
    On,
    Off,
}

/// The reuse options of ReSTIR; the defaults are [`Reuse::default`]'s.
#[derive(Debug, Args)]
pub struct ReuseArgs {
    /// ReSTIR's spatial reuse: K neighbours within RADIUS pixels, ITERATIONS times per pass
    /// (or `off`).
    #[arg(long, value_parser = parse::spatial, value_name = "K,RADIUS,ITERATIONS|off",
          default_value = "2,8,1", allow_hyphen_values = true)]
    pub spatial: parse::SpatialChoice,
    /// ReSTIR's temporal reuse: each pixel's reservoir of the previous pass joins the next.
    #[arg(long, value_enum, num_args = 0..=1, default_value = "off", default_missing_value = "on")]
    pub temporal: Switch,
    /// The previous pass's reservoir counts for at most C × M candidates.
    #[arg(long, value_parser = parse::confidence_cap, value_name = "C",
          default_value_t = DEFAULT_CONFIDENCE_CAP, allow_negative_numbers = true)]
    pub confidence_cap: f64,
    /// Trace each initial sample's shadow ray before reuse (occluded samples do not spread).
    #[arg(long, value_enum, num_args = 0..=1, default_value = "off", default_missing_value = "on")]
    pub visibility_reuse: Switch,
    /// MIS weights of the combinations: uniform (1/M, biased), balance (unbiased, O(k²)) or
    /// pairwise (unbiased, O(k)).
    #[arg(long, value_parser = |s: &str| s.parse::<Mis>().map_err(|e| e.to_string()),
          default_value = "pairwise", allow_hyphen_values = true)]
    pub mis: Mis,
    /// ReSTIR's visibility cache: each pixel learns, from its own shadow rays, how visible
    /// each of BINS pieces of every light is, and its resampling targets weigh candidates by
    /// that (0: off). Unbiased with any settings.
    #[arg(long, value_parser = parse::visibility_cache, value_name = "BINS", default_value = "0",
          allow_negative_numbers = true)]
    pub visibility_cache: u64,
    /// Draw ReSTIR's initial candidates from a proposal the visibility cache learns: each
    /// pixel's cells weighted by their estimated shadowed contribution, mixed with the power
    /// proposal. Needs --visibility-cache; unbiased.
    #[arg(long, value_enum, num_args = 0..=1, default_value = "off", default_missing_value = "on")]
    pub cache_proposal: Switch,
}

impl ReuseArgs {
    pub fn reuse(&self) -> Reuse {
        Reuse {
            spatial: self.spatial.0,
            temporal: (self.temporal == Switch::On).then_some(self.confidence_cap),
            visibility: self.visibility_reuse == Switch::On,
            mis: self.mis,
            visibility_cache: self.visibility_cache as u32,
            cache_proposal: self.cache_proposal == Switch::On,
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

/// Render a flatland direct-lighting scene with IS and RIS and compare with the reference.
#[derive(Debug, Args)]
pub struct SceneArgs {
    /// A built-in scene (penumbra, many-lights) or the path of a scene file (TOML).
    #[arg(long, default_value = "many-lights", value_name = "NAME|PATH")]
    pub scene: String,
    /// Estimators to run.
    #[arg(long, value_enum, default_value = "all")]
    pub method: SceneMethodChoice,
    /// Candidates per sample for RIS.
    #[arg(short = 'm', long = "m", value_parser = parse::m, allow_negative_numbers = true,
          default_value = "8")]
    pub m: u64,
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
    #[command(flatten)]
    pub reuse: ReuseArgs,
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    pub format: SceneFormat,
}

/// The sweeps' M values when only --sweep-occluders is given.
const DEFAULT_SWEEP_M: [u64; 7] = [1, 2, 4, 8, 16, 32, 64];

pub fn run(args: &SceneArgs) -> Result<()> {
    let scene = Scene::load(&args.scene)?;
    let pixels = match args.pixels {
        Some(p) => p as usize,
        None => scene.pixels,
    };
    if args.sweep_m.is_some() || args.sweep_occluders.is_some() {
        return sweeps(args, &scene, pixels);
    }
    limits::SCENE_SAMPLES.check((pixels as u64).saturating_mul(args.spp))?;
    let methods = args.method.methods();
    let control = super::control();
    let goal = match args.time_budget {
        Some(t) => Goal::Seconds(t),
        None => Goal::Samples(args.spp),
    };
    let reuse = args.reuse.reuse();
    reuse.check()?;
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
                        render_with(&scene, method, args.m, reuse, goal, pixels, seed, &control)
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
        reuse: methods.contains(&Estimator::Restir).then_some(reuse),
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

fn sweep_config(args: &SceneArgs, pixels: usize, m_values: Vec<u64>) -> Result<SweepConfig> {
    limits::M_VALUES.check(m_values.len() as u64)?;
    Ok(SweepConfig {
        method: match args.method {
            SceneMethodChoice::StreamingRis => Estimator::StreamingRis,
            _ => Estimator::Ris,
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
