//! Saving what the app shows: PNG screenshots of the window or of a plot, and CSV data,
//! written atomically ([`crate::core::files::write_atomic`]).

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender, channel};

use super::views::AppSettings;

pub use crate::core::files::write_atomic;

/// Crops an egui screenshot to `rect` (in points; None keeps all) as an RGBA image.
pub fn to_rgba(
    shot: &egui::ColorImage,
    rect: Option<egui::Rect>,
    pixels_per_point: f32,
) -> image::RgbaImage {
    let [w, h] = shot.size;
    let (x0, y0, x1, y1) = match rect {
        Some(r) => {
            let s = pixels_per_point;
            let c = |v: f32, max: usize| ((v * s).round().max(0.0) as usize).min(max);
            (c(r.min.x, w), c(r.min.y, h), c(r.max.x, w), c(r.max.y, h))
        }
        None => (0, 0, w, h),
    };
    let (cw, ch) = (x1.saturating_sub(x0).max(1), y1.saturating_sub(y0).max(1));
    image::RgbaImage::from_fn(cw as u32, ch as u32, |x, y| {
        let (sx, sy) = ((x0 + x as usize).min(w - 1), (y0 + y as usize).min(h - 1));
        let p = shot.pixels[sy * w + sx];
        image::Rgba(p.to_srgba_unmultiplied())
    })
}

enum Event {
    Shot {
        image: Arc<egui::ColorImage>,
        rect: Option<egui::Rect>,
        pixels_per_point: f32,
        path: PathBuf,
    },
    Done(String),
}

/// Size (pixels) of the GIFs the app records.
const GIF_SIZE: (u32, u32) = (960, 600);

/// Collects screenshots from egui and saves them off the UI thread.
pub struct Exporter {
    tx: Sender<Event>,
    rx: Receiver<Event>,
    ctx: egui::Context,
}

/// A file name in the export folder: ris-lab-VIEW-WHAT-UNIXSECONDS.EXT.
pub fn export_path(s: &AppSettings, what: &str, ext: &str) -> PathBuf {
    let t = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_millis())
        .unwrap_or(0);
    Path::new(&s.export_dir).join(format!("ris-lab-{}-{what}-{t}.{ext}", s.view.cli_name()))
}

impl Exporter {
    pub fn new(ctx: &egui::Context) -> Exporter {
        let (tx, rx) = channel();
        Exporter {
            tx,
            rx,
            ctx: ctx.clone(),
        }
    }

    /// Asks egui for a screenshot of the next frame, to be cropped to `rect` (the plot) or
    /// kept whole, and saved in the export folder.
    pub fn request_screenshot(
        &self,
        ctx: &egui::Context,
        rect: Option<egui::Rect>,
        s: &AppSettings,
    ) {
        let path = export_path(s, if rect.is_some() { "plot" } else { "window" }, "png");
        let tx = self.tx.clone();
        let repaint = ctx.clone();
        let pixels_per_point = ctx.pixels_per_point();
        ctx.request_screenshot(move |image| {
            let _ = tx.send(Event::Shot {
                image,
                rect,
                pixels_per_point,
                path,
            });
            repaint.request_repaint();
        });
    }

    /// Handles arrived screenshots (saving them on a thread) and returns the outcome of a
    /// finished save, for the status bar.
    pub fn poll(&self) -> Option<String> {
        let mut last = None;
        while let Ok(ev) = self.rx.try_recv() {
            match ev {
                Event::Shot {
                    image,
                    rect,
                    pixels_per_point,
                    path,
                } => {
                    let tx = self.tx.clone();
                    let ctx = self.ctx.clone();
                    std::thread::spawn(move || {
                        let rgba = to_rgba(&image, rect, pixels_per_point);
                        let msg = match super::headless::encode_png(&rgba)
                            .and_then(|b| write_atomic(&path, &b).map_err(|e| e.to_string()))
                        {
                            Ok(p) => format!("saved {}", p.display()),
                            Err(e) => format!("could not save: {e}"),
                        };
                        let _ = tx.send(Event::Done(msg));
                        ctx.request_repaint();
                    });
                }
                Event::Done(msg) => last = Some(msg),
            }
        }
        last
    }

    /// Records an animated GIF of the current view (the one it makes,
    /// [`AppSettings::gif`]: Figure 1 and Distribution M = 1, 2, 4, … 256, the Explainer 100
    /// draws from its seed, the scene in Play mode its frames 0 … 119) in the export folder,
    /// on a thread, by the same headless path as `ris-lab export --animate-m` / `--animate`;
    /// the outcome arrives through [`Exporter::poll`]. Returns the message for the status bar
    /// now.
    pub fn record_gif(&self, s: &AppSettings) -> String {
        let Some(animation) = s.gif() else {
            return format!("Record GIF records {}", super::toolbar::gif_hints());
        };
        let path = export_path(s, "animation", "gif");
        let shown = path.display().to_string();
        let (settings, tx, ctx) = (s.clone(), self.tx.clone(), self.ctx.clone());
        std::thread::spawn(move || {
            let control = crate::core::parallel::Control::new();
            let gif = super::headless::Gif {
                width: GIF_SIZE.0,
                height: GIF_SIZE.1,
                delay_ms: animation.default_delay_ms(),
                timeout: std::time::Duration::from_secs(600),
            };
            let msg = match super::headless::export_gif(settings, &animation, &gif, &path, &control)
            {
                Ok(p) => format!("saved {}", p.display()),
                Err(e) => format!("could not record the GIF: {e}"),
            };
            let _ = tx.send(Event::Done(msg));
            ctx.request_repaint();
        });
        format!("recording {shown} (in the background)…")
    }

    /// Saves the current view's data (`csv`, None before a result) as CSV; returns the
    /// message for the status bar.
    pub fn save_csv(&self, s: &AppSettings, csv: Option<String>) -> String {
        let path = export_path(s, "data", "csv");
        match csv {
            None => "nothing to save yet".into(),
            Some(text) => match write_atomic(&path, text.as_bytes()) {
                Ok(p) => format!("saved {}", p.display()),
                Err(e) => format!("could not save: {e}"),
            },
        }
    }
}
