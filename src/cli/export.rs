//! `ris-lab export`: render a view of the app to PNG without a window.

use std::path::PathBuf;
use std::time::Duration;

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use ris_lab::app::animation::Animation;
use ris_lab::app::export_flags::{ExportFlags, FigureEstimate};
use ris_lab::app::headless::{Gif, HeadlessError, export_gif, export_png};
use ris_lab::app::views::{AppSettings, ViewKind};
use ris_lab::core::merge::MergeBugs;
use ris_lab::core::{CoreError, Presets};

use super::parse;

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

/// A published bug the explainer's merge step can reproduce.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MergeBugArg {
    /// Count the confidence M of inputs whose target is 0 at the sample (RTXDI issue 42).
    CountUnsupported,
    /// Store the input's w_sum as the kept sample's weight (pbrt-v4 issue 250).
    WsumAsWeight,
}

/// Render a view to a PNG file, or an animation of it to a GIF file, headless (wgpu; Mesa's
/// lavapipe/llvmpipe without a GPU).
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
    /// Output file: a PNG, or a GIF with --animate-m or --animate.
    #[arg(long)]
    pub out: PathBuf,
    /// Figure 1 or Distribution view: write a GIF with one frame per M (Figure 1 draws that
    /// M against M = ∞; Distribution sets the side panel's M).
    #[arg(long, value_delimiter = ',', value_parser = parse::m_value,
          allow_negative_numbers = true, value_name = "M,M,...")]
    pub animate_m: Option<Vec<u64>>,
    /// Explainer view: write a GIF of the explainer playing its --draws draws (with --merge,
    /// merges), one frame per draw or per few draws: at most 120 frames. Scene view: a GIF
    /// of its Play mode, frames 0 … F − 1 (--frames) of the scene, every method side by side
    /// with the frame's exact reference and signed errors.
    #[arg(long)]
    pub animate: bool,
    /// Scene view with --animate: the frames (1 … 120) [default: 120].
    #[arg(long, value_name = "F", value_parser = parse::gif_frames,
          allow_negative_numbers = true)]
    pub frames: Option<u64>,
    /// Scene view with --animate: samples per pixel of each method and frame.
    #[arg(long, value_name = "K", value_parser = parse::spp, allow_negative_numbers = true)]
    pub spp_per_frame: Option<u64>,
    /// Delay between the frames of a GIF, in milliseconds (20 … 60000) [default: 500; 40 for
    /// the scene's --animate].
    #[arg(long, value_name = "MS", value_parser = parse::frame_delay,
          allow_negative_numbers = true)]
    pub frame_delay: Option<u64>,
    /// Render in presentation mode (larger text, parameter panel hidden).
    #[arg(long)]
    pub presentation: bool,
    /// Presentation mode's zoom (0.5 … 4).
    #[arg(long, value_parser = parse::zoom, allow_negative_numbers = true,
          default_value = "1.5")]
    pub zoom: f64,
    /// Image width in pixels (256 … 4096, and at most the GPU's largest texture).
    #[arg(long, value_parser = parse::image_side, allow_negative_numbers = true,
          default_value = "1280")]
    pub width: u64,
    /// Image height in pixels (256 … 4096, and at most the GPU's largest texture).
    #[arg(long, value_parser = parse::image_side, allow_negative_numbers = true,
          default_value = "800")]
    pub height: u64,
    /// Candidates per output (default: the preset's).
    #[arg(short = 'm', long = "m", value_parser = parse::m, allow_negative_numbers = true)]
    pub m: Option<u64>,
    /// Outputs.
    #[arg(short = 'n', long = "n", value_parser = parse::n, allow_negative_numbers = true)]
    pub n: Option<u64>,
    /// Random seed.
    #[arg(long, value_parser = parse::seed, allow_negative_numbers = true,
          default_value_t = super::DEFAULT_SEED)]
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
    /// Explainer view: number of draws (with --merge: merges) made before the picture is
    /// taken.
    #[arg(long, value_parser = parse::draws, allow_negative_numbers = true, default_value = "1")]
    pub draws: u64,
    /// Explainer view: show the merge step of reservoir reuse (three reservoirs from
    /// different proposals merged) instead of one draw; with --animate, one frame per merge.
    #[arg(long)]
    pub merge: bool,
    /// With --merge: reproduce a published bug (repeat for both).
    #[arg(long, value_enum, value_name = "BUG")]
    pub merge_bug: Vec<MergeBugArg>,
    /// Explainer view: batch or streaming resampling.
    #[arg(long, value_parser = parse::method(), default_value = "batch")]
    pub method: ris_lab::core::sir::Method,
    /// Scene view: a built-in scene's name or a scene file's path.
    #[arg(long, default_value = "many-lights")]
    pub scene: String,
    /// Scene view: samples per pixel of each method (equal samples, reproducible).
    #[arg(long, value_parser = parse::spp, allow_negative_numbers = true, default_value = "64")]
    pub spp: u64,
    /// Scene view: render each method for this many seconds instead (equal time).
    #[arg(long, value_name = "SECONDS", value_parser = parse::seconds,
          allow_negative_numbers = true)]
    pub time_budget: Option<f64>,
    /// Scene view: receiver pixels.
    #[arg(long, value_parser = parse::pixels, allow_negative_numbers = true,
          default_value = "256")]
    pub pixels: u64,
    /// Give up if the view's job (or the explainer's draws) takes longer than this many
    /// seconds.
    #[arg(long, value_parser = parse::timeout, allow_negative_numbers = true,
          default_value = "600")]
    pub timeout: f64,
    /// Check the flags, the preset, the problem and the scene as the export would, then stop
    /// without rendering (exit 0: the export would start).
    #[arg(long)]
    pub check: bool,
}

/// How long a cancelled export may take to stop before the command ends anyway.
const EXIT_GRACE: Duration = Duration::from_secs(2);

/// The flags a view reads, typed for the views ([`View::export`] takes them).
///
/// [`View::export`]: ris_lab::app::view::View::export
fn view_flags(args: &ExportArgs) -> ExportFlags {
    ExportFlags {
        m: args.m,
        n: args.n,
        animate_m: args.animate_m.clone(),
        animate: args.animate,
        frames: args.frames,
        spp_per_frame: args.spp_per_frame,
        draws: args.draws,
        merge: args.merge,
        merge_bugs: MergeBugs {
            count_unsupported: args.merge_bug.contains(&MergeBugArg::CountUnsupported),
            wsum_as_weight: args.merge_bug.contains(&MergeBugArg::WsumAsWeight),
        },
        estimate: match args.estimate {
            EstimateArg::Exact => FigureEstimate::Exact,
            EstimateArg::Histogram => FigureEstimate::Histogram,
            EstimateArg::Kde => FigureEstimate::Kde,
        },
        reflect: args.reflect,
        kde: args.kde,
        scene: args.scene.clone(),
        spp: args.spp,
        pixels: args.pixels,
        time_budget: args.time_budget,
    }
}

/// The settings to render and the animation asked for, or why the flags do not fit
/// together or with the view (a bad input, exit 2), all checked before any work.
fn plan(args: &ExportArgs) -> Result<(AppSettings, Option<Animation>)> {
    let ext = args.out.extension().and_then(|e| e.to_str()).unwrap_or("");
    let gif_out = ext.eq_ignore_ascii_case("gif");
    if !gif_out && !ext.eq_ignore_ascii_case("png") {
        return Err(CoreError::parameter(
            "--out",
            format!(
                "{} would hold PNG data under another name: name a .png (a picture) or a \
                 .gif (an animation)",
                args.out.display()
            ),
        )
        .into());
    }
    let flags = view_flags(args);
    flags.check_view(args.view.cli_name(), ViewKind::EXPORT_FLAGS)?;
    flags.check_out(
        gif_out,
        &args.out.display().to_string(),
        ViewKind::EXPORT_FLAGS,
    )?;
    let mut presets = Presets::builtin()?;
    if let Some(p) = &args.preset_file {
        presets.extend(Presets::from_file(p)?);
    }
    let preset = presets.get(&args.preset)?;
    let mut s = AppSettings {
        view: args.view,
        ..AppSettings::default()
    };
    s.dark = args.theme == ThemeArg::Dark;
    s.seed = args.seed;
    s.apply_preset(preset);
    s.presentation.on = args.presentation;
    s.presentation.zoom = args.zoom as f32;
    if let Some(m) = args.m {
        s.m = m;
    }
    if let Some(n) = args.n {
        s.n = n;
    }
    s.method = args.method;
    let animation = s.export(&flags)?;
    s.spec().build()?;
    Ok((s, animation))
}

pub fn run(args: &ExportArgs) -> Result<()> {
    // The output path and the flags are checked before any work.
    ris_lab::core::files::output_target(&args.out)?;
    let (s, animation) = plan(args)?;
    if args.check {
        eprintln!("the export would render {}", args.out.display());
        return Ok(());
    }
    // The export runs on its own thread so that Ctrl+C ends the command within
    // [`EXIT_GRACE`], even in a step that does not look at the control (the GPU's render):
    // the export sees the control cancelled and stops its job; this thread returns the
    // cancellation (exit 130).
    let control = super::control();
    let (width, height) = (args.width as u32, args.height as u32);
    let timeout = Duration::from_secs_f64(args.timeout);
    let job = {
        let control = control.clone();
        let out = args.out.clone();
        let gif = animation.as_ref().map(|a| Gif {
            width,
            height,
            delay_ms: args.frame_delay.unwrap_or(a.default_delay_ms()),
            timeout,
        });
        std::thread::Builder::new()
            .name("export".into())
            .spawn(move || match (&animation, &gif) {
                (Some(a), Some(gif)) => export_gif(s, a, gif, &out, &control),
                _ => export_png(s, width, height, timeout, &out, &control),
            })
            .context("starting the export")?
    };
    let written = wait(job, &control, &args.out)?;
    eprintln!(
        "wrote {} ({}×{})",
        written.display(),
        args.width,
        args.height
    );
    Ok(())
}

/// Waits for the export `job`, looking at `control` (Ctrl+C) in between.
fn wait(
    job: std::thread::JoinHandle<Result<PathBuf, HeadlessError>>,
    control: &ris_lab::core::parallel::Control,
    out: &std::path::Path,
) -> Result<PathBuf> {
    while !job.is_finished() {
        if let Err(e) = super::check_cancelled(control) {
            // The export stops at its next look at the control. Wait for that a little:
            // leaving while it is inside the GPU driver's start-up tears the driver down
            // under it (wgpu's EGL start panicked with BadDisplay and the heap was
            // corrupted, once in three CI runs).
            let until = std::time::Instant::now() + EXIT_GRACE;
            while !job.is_finished() && std::time::Instant::now() < until {
                std::thread::sleep(Duration::from_millis(20));
            }
            return Err(e);
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    match job.join() {
        Ok(Err(HeadlessError::Cancelled)) => bail!(CoreError::Cancelled),
        Ok(r) => r.with_context(|| format!("exporting {}", out.display())),
        Err(_) => bail!(
            "exporting {}: the renderer stopped unexpectedly",
            out.display()
        ),
    }
}
