//! Rendering a view to PNG without a window: the app runs in an offscreen egui harness and
//! is drawn by wgpu (on a machine without a GPU, Mesa's lavapipe or llvmpipe).

use std::path::Path;
use std::time::Duration;

use egui_kittest::Harness;
use egui_kittest::wgpu::WgpuTestRenderer;
use thiserror::Error;

use super::RisLabApp;
use super::export::encode_png;
use super::settings::Settings;
use crate::core::parallel::Control;

/// Why a headless render failed.
#[derive(Debug, Error)]
pub enum HeadlessError {
    /// No wgpu adapter at all (no GPU and no software rasteriser).
    #[error(
        "no graphics adapter found for offscreen rendering ({0}); on Debian install \
         mesa-vulkan-drivers (lavapipe) or libgl1-mesa-dri (llvmpipe)"
    )]
    NoAdapter(String),
    #[error("rendering failed: {0}")]
    Render(String),
    #[error("the rendered image is {got_w}×{got_h}, not the requested {want_w}×{want_h}")]
    Size {
        got_w: u32,
        got_h: u32,
        want_w: u32,
        want_h: u32,
    },
    /// An image larger than the GPU can render.
    #[error(
        "{side} = {value} pixels is more than this GPU's largest texture ({max} pixels); \
         ask for at most {max}"
    )]
    TooLarge {
        side: &'static str,
        value: u32,
        max: u32,
    },
    /// The output file: a path that cannot be written (a bad input).
    #[error(transparent)]
    Write(#[from] crate::core::CoreError),
    #[error("the view's job did not finish within the timeout of {0} s")]
    Timeout(f64),
    /// The control was cancelled (Ctrl+C on the command line).
    #[error("cancelled")]
    Cancelled,
    #[error("{0}")]
    Job(String),
}

/// A wgpu render state on the best available adapter (software rasterisers preferred, as
/// they are deterministic), or why there is none.
pub fn render_state() -> Result<egui_wgpu::RenderState, HeadlessError> {
    let setup = egui_kittest::wgpu::default_wgpu_setup();
    let instance = pollster::block_on(setup.new_instance());
    pollster::block_on(egui_wgpu::RenderState::create(
        &egui_wgpu::WgpuConfiguration {
            wgpu_setup: setup,
            ..Default::default()
        },
        &instance,
        None,
        egui_wgpu::RendererOptions::PREDICTABLE,
    ))
    .map_err(|e| HeadlessError::NoAdapter(e.to_string()))
}

/// A harness running the app at `width`×`height` pixels (1 pixel per point).
pub fn harness(
    settings: Settings,
    width: u32,
    height: u32,
) -> Result<Harness<'static, RisLabApp>, HeadlessError> {
    harness_on(render_state()?, settings, width, height)
}

/// The largest image side the adapter of `state` can render.
pub fn max_side(state: &egui_wgpu::RenderState) -> u32 {
    state.device.limits().max_texture_dimension_2d
}

/// [`harness`] on a render state already made (whose size limit has been checked).
fn harness_on(
    state: egui_wgpu::RenderState,
    settings: Settings,
    width: u32,
    height: u32,
) -> Result<Harness<'static, RisLabApp>, HeadlessError> {
    let renderer = WgpuTestRenderer::from_render_state(state);
    let theme = if settings.dark {
        egui::Theme::Dark
    } else {
        egui::Theme::Light
    };
    Ok(Harness::builder()
        .with_theme(theme)
        .with_size(egui::vec2(width as f32, height as f32))
        .with_pixels_per_point(1.0)
        // User text (expressions, file names) may hold any character: draw tofu, don't panic.
        .allow_missing_glyphs()
        .renderer(renderer)
        .build_eframe(move |cc| RisLabApp::with_settings(settings, &cc.egui_ctx)))
}

/// Renders `settings.view` after its job has finished and writes a PNG of exactly
/// `width`×`height` to `out` (atomically, only over a regular file); returns the file
/// written (the target of a symlink). The image size is checked against the GPU first;
/// the job (and the explainer's start draws) must finish within `timeout`. Cancelling
/// `control` stops the job and ends the export with [`HeadlessError::Cancelled`] at the
/// next step (nothing is written); a step already under way (the explainer's start draws,
/// the GPU's render) is not interrupted.
pub fn export_png(
    mut settings: Settings,
    width: u32,
    height: u32,
    timeout: Duration,
    out: &Path,
    control: &Control,
) -> Result<std::path::PathBuf, HeadlessError> {
    let cancelled = || {
        if control.is_cancelled() {
            Err(HeadlessError::Cancelled)
        } else {
            Ok(())
        }
    };
    let started = std::time::Instant::now();
    cancelled()?;
    let state = render_state()?;
    let max = max_side(&state);
    for (side, value) in [("width", width), ("height", height)] {
        if value > max {
            return Err(HeadlessError::TooLarge { side, value, max });
        }
    }
    settings.views.explainer.start_budget = Some(timeout);
    cancelled()?;
    let mut h = harness_on(state, settings, width, height)?;
    h.step();
    // Waits in slices, to look at the control in between.
    loop {
        if control.is_cancelled() {
            h.state_mut().worker_cancel();
            return Err(HeadlessError::Cancelled);
        }
        let left = timeout.saturating_sub(started.elapsed());
        h.state_mut()
            .wait_for_worker(left.min(Duration::from_millis(50)));
        if !h.state().is_busy() || left.is_zero() {
            break;
        }
    }
    cancelled()?;
    if h.state().is_busy() || started.elapsed() > timeout {
        return Err(HeadlessError::Timeout(timeout.as_secs_f64()));
    }
    if let Some(e) = h.state().shown_status().error {
        return Err(HeadlessError::Job(e));
    }
    // A few frames for plots to settle their bounds and layout.
    h.run_steps(4);
    cancelled()?;
    let image = h.render().map_err(HeadlessError::Render)?;
    cancelled()?;
    if image.width() != width || image.height() != height {
        return Err(HeadlessError::Size {
            got_w: image.width(),
            got_h: image.height(),
            want_w: width,
            want_h: height,
        });
    }
    let bytes = encode_png(&image).map_err(HeadlessError::Render)?;
    Ok(crate::core::files::write_atomic(out, &bytes)?)
}
