//! `ris-lab export`: render a view of the app to PNG without a window.

use std::path::PathBuf;
use std::time::Duration;

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use ris_lab::app::headless::export_png;
use ris_lab::app::settings::{FigureEstimate, Settings, ViewKind};
use ris_lab::core::explainer::MAX_EXPLAINER_M;
use ris_lab::core::{CoreError, Presets};

use super::parse_count;
use super::sample::MethodArg;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ThemeArg {
    Light,
    Dark,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum EstimateArg {
    Exact,
    Histogram,
    Kde,
}

/// Render a view to a PNG file, headless (wgpu; Mesa's lavapipe/llvmpipe without a GPU).
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// Preset to show.
    #[arg(long, default_value = "egsr2005-fig1")]
    pub preset: String,
    /// Extra preset file to load first.
    #[arg(long, value_name = "PATH")]
    pub preset_file: Option<PathBuf>,
    /// The view to render.
    #[arg(long, value_enum, default_value = "distribution")]
    pub view: ViewKind,
    /// Output PNG file.
    #[arg(long)]
    pub out: PathBuf,
    /// Image width in pixels.
    #[arg(long, default_value_t = 1280)]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 800)]
    pub height: u32,
    /// Candidates per output (default: the preset's).
    #[arg(short = 'm', long = "m", value_parser = parse_count)]
    pub m: Option<u64>,
    /// Outputs.
    #[arg(short = 'n', long = "n", value_parser = parse_count)]
    pub n: Option<u64>,
    /// Random seed.
    #[arg(long, default_value_t = super::DEFAULT_SEED)]
    pub seed: u64,
    /// Colour theme (light suits slides and papers).
    #[arg(long, value_enum, default_value = "light")]
    pub theme: ThemeArg,
    /// Figure 1 view: how the finite-M curves are estimated.
    #[arg(long, value_enum, default_value = "exact")]
    pub estimate: EstimateArg,
    /// Figure 1 view: reflect the KDE at the domain ends.
    #[arg(long)]
    pub reflect: bool,
    /// Distribution view: overlay the kernel density estimate.
    #[arg(long)]
    pub kde: bool,
    /// Explainer view: number of draws made before the picture is taken.
    #[arg(long, value_parser = parse_count, default_value = "1")]
    pub draws: u64,
    /// Explainer view: batch or streaming resampling.
    #[arg(long, value_enum, default_value = "batch")]
    pub method: MethodArg,
    /// Scene view: a built-in scene's name or a scene file's path.
    #[arg(long, default_value = "many-lights")]
    pub scene: String,
    /// Scene view: samples per pixel of each method (equal samples, reproducible).
    #[arg(long, value_parser = parse_count, default_value = "64")]
    pub spp: u64,
    /// Scene view: render each method for this many seconds instead (equal time).
    #[arg(long, value_name = "SECONDS")]
    pub time_budget: Option<f64>,
    /// Scene view: receiver pixels.
    #[arg(long, value_parser = parse_count, default_value = "256")]
    pub pixels: u64,
    /// Give up if the view's job takes longer than this many seconds.
    #[arg(long, default_value_t = 600)]
    pub timeout: u64,
}

pub fn run(args: &ExportArgs) -> Result<()> {
    for (name, v) in [("width", args.width), ("height", args.height)] {
        if v == 0 || v > 16384 {
            bail!(CoreError::parameter(
                name,
                format!("must be 1 … 16384 pixels, got {v}")
            ));
        }
    }
    let mut presets = Presets::builtin()?;
    if let Some(p) = &args.preset_file {
        presets.extend(Presets::from_file(p)?);
    }
    let preset = presets.get(&args.preset)?;
    let mut s = Settings {
        view: args.view,
        dark: args.theme == ThemeArg::Dark,
        seed: args.seed,
        ..Settings::default()
    };
    s.apply_preset(preset);
    if let Some(m) = args.m {
        if m == 0 {
            bail!(CoreError::parameter(
                "M",
                "at least one candidate is needed (M ≥ 1)"
            ));
        }
        s.m = m;
    }
    if let Some(n) = args.n {
        if n == 0 {
            bail!(CoreError::parameter(
                "N",
                "at least one output is needed (N ≥ 1)"
            ));
        }
        s.n = n;
        s.figure.n = n;
        s.integrate.n = n;
    }
    s.figure.estimate = match args.estimate {
        EstimateArg::Exact => FigureEstimate::Exact,
        EstimateArg::Histogram => FigureEstimate::Histogram,
        EstimateArg::Kde => FigureEstimate::Kde,
    };
    s.figure.reflect = args.reflect;
    s.show_kde = args.kde;
    s.method = args.method.into();
    if s.view == ViewKind::Explainer {
        if s.m > MAX_EXPLAINER_M {
            bail!(CoreError::parameter(
                "M",
                format!(
                    "the explainer shows at most M = {MAX_EXPLAINER_M} candidates, got {}",
                    s.m
                )
            ));
        }
        if args.draws > 10_000_000 {
            bail!(CoreError::parameter(
                "draws",
                format!("at most 10⁷ draws, got {}", args.draws)
            ));
        }
        s.explainer.start_draws = args.draws;
    }
    if s.view == ViewKind::Scene {
        ris_lab::core::scene::Scene::load(&args.scene)?;
        if args.spp == 0 {
            bail!(CoreError::parameter(
                "spp",
                "at least one sample per pixel is needed"
            ));
        }
        if args.pixels == 0 || args.pixels > 4096 {
            bail!(CoreError::parameter(
                "pixels",
                format!("must be 1 … 4096, got {}", args.pixels)
            ));
        }
        s.scene.scene = args.scene.clone();
        s.scene.spp = args.spp;
        s.scene.pixels = args.pixels as usize;
        if let Some(m) = args.m {
            s.scene.m = m;
        }
        match args.time_budget {
            Some(t) if t > 0.0 && t.is_finite() && t <= 60.0 => {
                s.scene.equal_time = true;
                s.scene.seconds = t;
            }
            Some(t) => bail!(CoreError::parameter(
                "time budget",
                format!("{t} s: give 0 < seconds ≤ 60")
            )),
            None => s.scene.equal_time = false,
        }
    }
    s.spec().build()?;
    export_png(
        s,
        args.width,
        args.height,
        Duration::from_secs(args.timeout),
        &args.out,
    )
    .with_context(|| format!("exporting {}", args.out.display()))?;
    eprintln!(
        "wrote {} ({}×{})",
        args.out.display(),
        args.width,
        args.height
    );
    Ok(())
}
