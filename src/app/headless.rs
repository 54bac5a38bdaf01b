//! Rendering a view to PNG without a window: the app runs in an offscreen egui harness and
//! is drawn by wgpu (on a machine without a GPU, Mesa's lavapipe or llvmpipe).

use std::path::Path;
use std::time::Duration;

/// PNG bytes of an RGBA image.
pub fn encode_png(image: &image::RgbaImage) -> Result<Vec<u8>, String> {
    let mut out = std::io::Cursor::new(Vec::new());
    image
        .write_to(&mut out, image::ImageFormat::Png)
        .map_err(|e| format!("PNG encoding failed: {e}"))?;
    Ok(out.into_inner())
}

use egui_kittest::Harness;
use egui_kittest::wgpu::WgpuTestRenderer;
use thiserror::Error;

use super::RisLabApp;
use super::animation::FrameWait;
pub use super::animation::{Animation, SCENE_FRAME_DELAY_MS};
use super::views::AppSettings;
use crate::core::limits;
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
    settings: AppSettings,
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
    settings: AppSettings,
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
    settings: AppSettings,
    width: u32,
    height: u32,
    timeout: Duration,
    out: &Path,
    control: &Control,
) -> Result<std::path::PathBuf, HeadlessError> {
    let started = std::time::Instant::now();
    let mut r = Recorder::new(settings, width, height, timeout, control)?;
    let image = r.frame(started)?;
    let bytes = encode_png(&image).map_err(HeadlessError::Render)?;
    Ok(crate::core::files::write_atomic(out, &bytes)?)
}

/// A GIF's size, frame delay and time allowed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gif {
    pub width: u32,
    pub height: u32,
    /// The delay between frames (ms).
    pub delay_ms: u64,
    /// How long the whole export may take.
    pub timeout: Duration,
}

/// Renders `animation` of `settings.view` (one picture per frame, each after its job has
/// finished, by the same path as [`export_png`]) and writes a GIF of `gif`'s size that loops
/// forever with its delay between frames; returns the file written. Frames are encoded as
/// they are rendered, so memory holds one frame at a time. `gif.timeout` bounds the whole
/// export.
pub fn export_gif(
    mut settings: AppSettings,
    animation: &Animation,
    gif: &Gif,
    out: &Path,
    control: &Control,
) -> Result<std::path::PathBuf, HeadlessError> {
    let started = std::time::Instant::now();
    let Gif {
        width,
        height,
        delay_ms,
        timeout,
    } = *gif;
    let frames = limits::GIF_FRAMES.check(animation.frames())? as usize;
    let delay_ms = limits::FRAME_DELAY_MS.check(delay_ms)?;
    settings.animate(animation, 0);
    let mut r = Recorder::new(settings, width, height, timeout, control)?;
    let gif_err = |e: gif::EncodingError| HeadlessError::Render(e.to_string());
    let mut bytes = Vec::new();
    {
        let (w16, h16) = (gif_side(width)?, gif_side(height)?);
        let mut enc = gif::Encoder::new(&mut bytes, w16, h16, &[]).map_err(gif_err)?;
        enc.set_repeat(gif::Repeat::Infinite).map_err(gif_err)?;
        // GIF delays are in hundredths of a second.
        let delay = u16::try_from(delay_ms.div_ceil(10)).unwrap_or(u16::MAX);
        let mut previous: Option<image::RgbaImage> = None;
        for k in 0..frames {
            let image = r.animation_frame(animation, k, started)?;
            // Only the rectangle that changed since the previous frame is stored (the rest
            // is kept), which makes a playing explainer several times smaller.
            let (x0, y0, x1, y1) = match &previous {
                None => (0, 0, width, height),
                Some(p) => changed_rect(p, &image).unwrap_or((0, 0, 1, 1)),
            };
            let mut sub = image::imageops::crop_imm(&image, x0, y0, x1 - x0, y1 - y0)
                .to_image()
                .into_raw();
            // Speed 10 of 30: NeuQuant on a tenth of the pixels, good enough for flat plots.
            let mut frame =
                gif::Frame::from_rgba_speed(gif_side(x1 - x0)?, gif_side(y1 - y0)?, &mut sub, 10);
            frame.left = gif_side(x0)?;
            frame.top = gif_side(y0)?;
            frame.delay = delay;
            frame.dispose = gif::DisposalMethod::Keep;
            enc.write_frame(&frame).map_err(gif_err)?;
            previous = Some(image);
        }
    }
    Ok(crate::core::files::write_atomic(out, &bytes)?)
}

/// A side or offset of a GIF (at most 65535; export sides are at most 4096).
fn gif_side(v: u32) -> Result<u16, HeadlessError> {
    u16::try_from(v)
        .map_err(|_| HeadlessError::Render(format!("{v} pixels is too large for a GIF")))
}

/// The smallest rectangle (x0, y0, x1, y1), ends excluded, holding every pixel in which `b`
/// differs from `a` (same size); None when they are equal.
fn changed_rect(a: &image::RgbaImage, b: &image::RgbaImage) -> Option<(u32, u32, u32, u32)> {
    let (w, h) = b.dimensions();
    if a.dimensions() != (w, h) {
        return Some((0, 0, w, h));
    }
    let row = |y: u32| {
        let n = (4 * w) as usize;
        let s = (y as usize) * n;
        (&a.as_raw()[s..s + n], &b.as_raw()[s..s + n])
    };
    let y0 = (0..h).find(|&y| row(y).0 != row(y).1)?;
    let y1 = (y0..h).rev().find(|&y| row(y).0 != row(y).1)? + 1;
    let col_differs = |x: u32| (y0..y1).any(|y| a.get_pixel(x, y) != b.get_pixel(x, y));
    let x0 = (0..w).find(|&x| col_differs(x))?;
    let x1 = (x0..w).rev().find(|&x| col_differs(x))? + 1;
    Some((x0, y0, x1, y1))
}

/// The harness of an export and what bounds it.
struct Recorder<'c> {
    h: Harness<'static, RisLabApp>,
    width: u32,
    height: u32,
    timeout: Duration,
    control: &'c Control,
}

impl<'c> Recorder<'c> {
    /// Checks the size against the GPU and starts the app (presentation mode and its zoom
    /// as `settings` say: the window is `width`×`height` pixels at any zoom).
    fn new(
        mut settings: AppSettings,
        width: u32,
        height: u32,
        timeout: Duration,
        control: &'c Control,
    ) -> Result<Recorder<'c>, HeadlessError> {
        let cancelled = || {
            if control.is_cancelled() {
                Err(HeadlessError::Cancelled)
            } else {
                Ok(())
            }
        };
        cancelled()?;
        let state = render_state()?;
        let max = max_side(&state);
        for (side, value) in [("width", width), ("height", height)] {
            if value > max {
                return Err(HeadlessError::TooLarge { side, value, max });
            }
        }
        settings.views.bound_export(timeout);
        cancelled()?;
        let zoom = if settings.presentation.on {
            settings.presentation.zoom.clamp(
                *super::settings::ZOOM_RANGE.start(),
                *super::settings::ZOOM_RANGE.end(),
            )
        } else {
            1.0
        };
        settings.presentation.zoom = zoom;
        let mut h = harness_on(state, settings, width, height)?;
        if zoom != 1.0 {
            // The harness's size is in points: at zoom z the window holds 1/z as many.
            h.set_size(egui::vec2(width as f32 / zoom, height as f32 / zoom));
        }
        Ok(Recorder {
            h,
            width,
            height,
            timeout,
            control,
        })
    }

    /// Frame `k` of `animation` (the first as the settings give it): advances the view from
    /// frame k − 1 and renders the picture.
    fn animation_frame(
        &mut self,
        animation: &Animation,
        k: usize,
        started: std::time::Instant,
    ) -> Result<image::RgbaImage, HeadlessError> {
        if k > 0 {
            let mut s = self.h.state().settings.clone();
            s.animate(animation, k);
            if s != self.h.state().settings {
                self.h.state_mut().settings = s;
            }
        }
        let app = self.h.state_mut();
        match app
            .views
            .advance(&app.settings, animation, k)
            .map_err(HeadlessError::Job)?
        {
            FrameWait::Job => self.frame(started),
            FrameWait::Shown(t) => self.shown_frame(t, started),
        }
    }

    /// Waits for the current job, lets the plots settle and renders one picture.
    fn frame(&mut self, started: std::time::Instant) -> Result<image::RgbaImage, HeadlessError> {
        let control = self.control;
        let cancelled = || not_cancelled(control);
        let h = &mut self.h;
        h.step();
        // Waits in slices, to look at the control in between.
        loop {
            if control.is_cancelled() {
                h.state_mut().worker_cancel();
                return Err(HeadlessError::Cancelled);
            }
            let left = self.timeout.saturating_sub(started.elapsed());
            h.state_mut()
                .wait_for_worker(left.min(Duration::from_millis(50)));
            if !h.state().is_busy() || left.is_zero() {
                break;
            }
        }
        cancelled()?;
        if h.state().is_busy() || started.elapsed() > self.timeout {
            return Err(HeadlessError::Timeout(self.timeout.as_secs_f64()));
        }
        if let Some(e) = h.state().shown_status().error {
            return Err(HeadlessError::Job(e));
        }
        self.picture()
    }

    /// Waits until the view shows frame `t` of its playing (asked for by the caller), then
    /// renders one picture.
    fn shown_frame(
        &mut self,
        t: u64,
        started: std::time::Instant,
    ) -> Result<image::RgbaImage, HeadlessError> {
        loop {
            if self.control.is_cancelled() {
                self.h.state_mut().worker_cancel();
                return Err(HeadlessError::Cancelled);
            }
            if started.elapsed() > self.timeout {
                return Err(HeadlessError::Timeout(self.timeout.as_secs_f64()));
            }
            // Each step takes what the play job sent.
            self.h.step();
            if let Some(e) = self.h.state().shown_status().error {
                return Err(HeadlessError::Job(e));
            }
            let app = self.h.state();
            if app.views.shows_frame(app.settings.view, t) {
                break;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        self.picture()
    }

    /// Lets the plots settle and renders one picture of the size asked for.
    fn picture(&mut self) -> Result<image::RgbaImage, HeadlessError> {
        let control = self.control;
        let cancelled = || not_cancelled(control);
        let h = &mut self.h;
        // A few frames for plots to settle their bounds and layout.
        h.run_steps(4);
        cancelled()?;
        let image = h.render().map_err(HeadlessError::Render)?;
        cancelled()?;
        if image.width() != self.width || image.height() != self.height {
            return Err(HeadlessError::Size {
                got_w: image.width(),
                got_h: image.height(),
                want_w: self.width,
                want_h: self.height,
            });
        }
        Ok(image)
    }
}

/// Ok while `control` is not cancelled.
fn not_cancelled(control: &Control) -> Result<(), HeadlessError> {
    if control.is_cancelled() {
        Err(HeadlessError::Cancelled)
    } else {
        Ok(())
    }
}
