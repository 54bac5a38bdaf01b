//! Saving what the app shows: PNG screenshots of the window or of a plot, and CSV data,
//! written atomically ([`crate::core::files::write_atomic`]).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender, channel};

use super::Results;
use super::settings::{Settings, ViewKind};
use crate::core::explainer::Explainer;

pub use crate::core::files::write_atomic;

/// PNG bytes of an RGBA image.
pub fn encode_png(image: &image::RgbaImage) -> Result<Vec<u8>, String> {
    let mut out = std::io::Cursor::new(Vec::new());
    image
        .write_to(&mut out, image::ImageFormat::Png)
        .map_err(|e| format!("PNG encoding failed: {e}"))?;
    Ok(out.into_inner())
}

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

/// Collects screenshots from egui and saves them off the UI thread.
pub struct Exporter {
    tx: Sender<Event>,
    rx: Receiver<Event>,
    ctx: egui::Context,
}

/// A file name in the export folder: ris-lab-VIEW-WHAT-UNIXSECONDS.EXT.
pub fn export_path(s: &Settings, what: &str, ext: &str) -> PathBuf {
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
    pub fn request_screenshot(&self, ctx: &egui::Context, rect: Option<egui::Rect>, s: &Settings) {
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
                        let msg = match encode_png(&rgba)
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

    /// Saves the current view's data as CSV; returns the message for the status bar.
    pub fn save_csv(&self, s: &Settings, r: &Results) -> String {
        let path = export_path(s, "data", "csv");
        match csv_for(s.view, r) {
            None => "nothing to save yet".into(),
            Some(text) => match write_atomic(&path, text.as_bytes()) {
                Ok(p) => format!("saved {}", p.display()),
                Err(e) => format!("could not save: {e}"),
            },
        }
    }
}

impl Exporter {
    /// Saves the explainer's last draw and running histogram as CSV.
    pub fn save_explainer_csv(&self, s: &Settings, e: Option<&Explainer>) -> String {
        let path = export_path(s, "explainer", "csv");
        match e.and_then(explainer_csv) {
            None => "nothing to save yet: make a draw first".into(),
            Some(text) => match write_atomic(&path, text.as_bytes()) {
                Ok(p) => format!("saved {}", p.display()),
                Err(e) => format!("could not save: {e}"),
            },
        }
    }
}

/// The explainer's last draw (one row per candidate) and running histogram as CSV text
/// (None before the first draw).
pub fn explainer_csv(e: &Explainer) -> Option<String> {
    let d = e.last()?;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# draw {}, M = {}, seed {}, sum of weights {}, estimate {}",
        d.index + 1,
        e.m(),
        e.seed(),
        d.weight_sum,
        d.estimate
    );
    let _ = writeln!(out, "candidate,x,p,g,w,probability,selected");
    for (j, (c, prob)) in d.candidates.iter().zip(d.probabilities()).enumerate() {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{}",
            j + 1,
            c.x,
            c.p,
            c.g,
            c.w,
            prob,
            u8::from(d.selected == Some(j))
        );
    }
    let h = e.histogram();
    let _ = writeln!(out, "\nlo,hi,count,density");
    for (k, dens) in e.density().iter().enumerate() {
        let _ = writeln!(
            out,
            "{},{},{},{}",
            h.edge(k),
            h.edge(k + 1),
            h.counts()[k],
            dens
        );
    }
    Some(out)
}

/// A CSV cell: the number, or empty when there is none.
fn cell(v: Option<&f64>) -> String {
    v.map(|v| v.to_string()).unwrap_or_default()
}

/// The data behind a view as CSV text (None before its first result).
pub fn csv_for(view: ViewKind, r: &Results) -> Option<String> {
    let mut out = String::new();
    match view {
        ViewKind::Distribution => {
            let d = r.distribution.as_ref()?;
            let h = &d.sample.hist;
            let density = d.sample.density();
            let _ = writeln!(out, "lo,hi,count,density,exact,target");
            for (k, dens) in density.iter().enumerate() {
                let exact = d
                    .exact_bins
                    .as_ref()
                    .and_then(|e| e.get(k))
                    .map(|v| v.to_string())
                    .unwrap_or_default();
                let _ = writeln!(
                    out,
                    "{},{},{},{},{},{}",
                    h.edge(k),
                    h.edge(k + 1),
                    h.counts()[k],
                    dens,
                    exact,
                    cell(d.target_bins.as_ref().and_then(|t| t.get(k)))
                );
            }
        }
        ViewKind::Figure1 => {
            let f = r.figure.as_ref()?;
            let mut header = vec!["theta".to_string()];
            for c in &f.curves {
                header.push(format!("exact_m{}", c.m));
                if c.kde.is_some() {
                    header.push(format!("kde_x_m{}", c.m));
                    header.push(format!("kde_m{}", c.m));
                }
            }
            header.push("m_infinity".into());
            let _ = writeln!(out, "{}", header.join(","));
            let grid = f
                .target
                .as_ref()
                .or_else(|| f.curves.iter().find_map(|c| c.exact.as_ref()))?;
            for (i, x) in grid.xs.iter().enumerate() {
                let mut row = vec![x.to_string()];
                for c in &f.curves {
                    row.push(cell(c.exact.as_ref().and_then(|e| e.ys.get(i))));
                    if let Some(k) = &c.kde {
                        row.push(cell(k.xs.get(i)));
                        row.push(cell(k.ys.get(i)));
                    }
                }
                row.push(cell(f.target.as_ref().and_then(|t| t.ys.get(i))));
                let _ = writeln!(out, "{}", row.join(","));
            }
        }
        ViewKind::Integrate => {
            let i = r.integrate.as_ref()?;
            let _ = writeln!(
                out,
                "method,n,m,estimate,std_error,exact,seconds,null_samples"
            );
            for s in &i.series {
                for e in &s.steps {
                    let _ = writeln!(
                        out,
                        "{},{},{},{},{},{},{},{}",
                        e.estimator.name(),
                        e.n,
                        e.m,
                        e.estimate,
                        e.std_error,
                        i.exact.map(|x| x.to_string()).unwrap_or_default(),
                        e.seconds,
                        e.null_samples
                    );
                }
            }
        }
        ViewKind::Explainer => return None,
        ViewKind::Scene => {
            let o = r.scene.as_ref()?;
            let mut header = vec!["x".to_string(), "reference".to_string()];
            for run in &o.runs {
                header.push(format!("{}_m{}", run.method.name(), run.m));
                header.push(format!("{}_m{}_std_error", run.method.name(), run.m));
            }
            let _ = writeln!(out, "{}", header.join(","));
            for i in 0..o.pixels {
                let x = crate::core::scene::Scene::pixel_centre(i, o.pixels)[0];
                let mut row = vec![x.to_string(), cell(o.reference.get(i))];
                for run in &o.runs {
                    row.push(cell(run.radiance.get(i)));
                    row.push(cell(run.std_error.get(i)));
                }
                let _ = writeln!(out, "{}", row.join(","));
            }
            for run in &o.runs {
                let _ = writeln!(
                    out,
                    "# {},m={},spp={},mse={},seconds={},shadow_tests={},efficiency={}",
                    run.method.name(),
                    run.m,
                    run.spp,
                    run.mse,
                    run.seconds,
                    run.shadow_tests,
                    run.efficiency
                );
            }
        }
        ViewKind::Tradeoff => {
            let t = r.tradeoff.as_ref()?;
            let _ = writeln!(
                out,
                "method,m,n,variance_per_sample,seconds_per_sample,efficiency,tv_to_target"
            );
            for p in t.baselines.iter().chain(&t.sweep) {
                let _ = writeln!(
                    out,
                    "{},{},{},{},{},{},{}",
                    p.estimator.name(),
                    p.m,
                    p.n,
                    p.variance_per_sample,
                    p.seconds_per_sample,
                    cell(p.efficiency.as_ref()),
                    p.tv_to_target.map(|v| v.to_string()).unwrap_or_default()
                );
            }
            let _ = writeln!(
                out,
                "# t_x,{}\n# t_y,{}\n# predicted_optimal_m,{}\n# measured_optimal_m,{}",
                t.t_x,
                t.t_y,
                t.predicted_optimal_m
                    .map(|v| v.to_string())
                    .unwrap_or_else(|| "inf".into()),
                t.measured_optimal_m
            );
        }
    }
    Some(out)
}
