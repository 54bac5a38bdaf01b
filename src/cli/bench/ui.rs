//! `ris-lab bench --ui`: the app's memory while a 6000-character expression is typed, its
//! latency from a change of M to its first and to its converged picture, the UI thread's
//! frame time while the worker runs, and the explainer's cost on the UI thread; `--ui
//! --play`: the scene view's Play mode, frames per second.

use std::time::Instant;

use anyhow::{Result, bail};
use ris_lab::core::CoreError;
use ris_lab::core::parallel::Control;

use super::super::check_cancelled;
use super::problems::fig1;

/// The q-quantile of `v` by nearest rank (sorting `v`); NaN when `v` is empty.
fn percentile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    v[((v.len() - 1) as f64 * q).round() as usize]
}

/// One UI frame as the app runs it: layout (`ui`), AccessKit update and tessellation.
fn frame(h: &mut egui_kittest::Harness<'_, ris_lab::app::RisLabApp>) -> f64 {
    let t = Instant::now();
    h.step();
    let shapes = h.output().shapes.clone();
    let _ = h.ctx.tessellate(shapes, 1.0);
    t.elapsed().as_secs_f64()
}

/// The app at 1280×800 with the default settings: the time from a change of M to its
/// first picture (and the worker's part of it) at M = 1 … 1000, the time to a converged
/// picture ([`converged`]), the frame time while M is dragged with the worker busy, then
/// [`explainer_bench`].
pub(super) fn ui_bench() -> Result<()> {
    use ris_lab::app::AppSettings;
    use ris_lab::app::RisLabApp;
    if cfg!(debug_assertions) {
        eprintln!("warning: this is a debug build; run `cargo run --release -- bench --ui`");
    }
    let control = super::super::control();
    typing_memory(&control)?;
    let settings = AppSettings::default();
    let mut h = egui_kittest::Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .with_pixels_per_point(1.0)
        .build_eframe(move |cc| RisLabApp::with_settings(settings, &cc.egui_ctx));
    h.step();
    wait_or_cancel(&mut h, &control, std::time::Duration::from_secs(60))?;
    println!(
        "{:>6} {:>24} {:>24} {:>24}",
        "M", "first picture, median", "first picture, max", "worker's part, median"
    );
    for m in [1u64, 10, 100, 1000] {
        let (mut lat, mut worker) = (Vec::new(), Vec::new());
        for trial in 0..15u64 {
            check_cancelled(&control)?;
            // Alternate between two values so that every trial is a change.
            let want = m + (trial % 2);
            h.state_mut().settings.m = want;
            let t = Instant::now();
            h.step();
            let deadline = Instant::now() + std::time::Duration::from_secs(10);
            while h
                .state()
                .views
                .distribution
                .result
                .as_ref()
                .map(|d| d.sample.config.m)
                != Some(want)
                && Instant::now() < deadline
            {
                std::thread::sleep(std::time::Duration::from_micros(100));
                h.step();
            }
            lat.push(t.elapsed().as_secs_f64() * 1e3);
            if let Some(s) = h.state().status.first_result_seconds {
                worker.push(s * 1e3);
            }
        }
        let max = lat.iter().cloned().fold(0.0, f64::max);
        println!(
            "{m:>6} {:>21.1} ms {max:>21.1} ms {:>21.1} ms",
            percentile(&mut lat, 0.5),
            percentile(&mut worker, 0.5)
        );
    }
    converged(&mut h, &control)?;
    // Drag M from 1 to 1000 over 400 frames while the worker runs (N = 10^7).
    h.state_mut().settings.n = 10_000_000;
    let mut times = Vec::new();
    for i in 0..400u64 {
        if control.is_cancelled() {
            h.state_mut().worker_cancel();
            bail!(CoreError::Cancelled);
        }
        h.state_mut().settings.m = 1 + (i * 997) % 1000;
        times.push(frame(&mut h) * 1e3);
    }
    let busy_frames = times.len();
    let max = times.iter().cloned().fold(0.0, f64::max);
    println!(
        "frame time while dragging M (worker busy, {busy_frames} frames): median {:.2} ms, p95 {:.2} ms, max {:.2} ms (goal < 8 ms)",
        percentile(&mut times, 0.5),
        percentile(&mut times, 0.95),
        max
    );
    h.state_mut().worker_cancel();
    explainer_bench(&control)
}

/// Resident and peak resident memory of this process in MB (Linux: /proc/self/status), or
/// None where it cannot be read.
fn memory_mb() -> Option<(f64, f64)> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let field = |name: &str| -> Option<f64> {
        let line = status.lines().find(|l| l.starts_with(name))?;
        let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
        Some(kb / 1024.0)
    };
    Some((field("VmRSS:")?, field("VmHWM:")?))
}

/// Characters of the expression [`typing_memory`] types (issue 26: 6000).
const TYPED_CHARS: usize = 6000;

/// Memory while a [`TYPED_CHARS`]-character expression is typed into the target box one
/// key a frame (the app at 1280×800, each frame laid out and tessellated): resident memory
/// before, its peak while typing (the kernel's high-water mark, reset first) and after the
/// box is cleared again — for a valid `x+x+…+x` and for 3000 nested parentheses (refused
/// at depth 64, but echoed while typed). Goal (issue 26): the peak under 300 MB.
fn typing_memory(control: &Control) -> Result<()> {
    use egui::accesskit::Role;
    use egui_kittest::kittest::Queryable;
    use ris_lab::app::AppSettings;
    use ris_lab::app::RisLabApp;
    println!("memory while typing a {TYPED_CHARS}-character expression into g (one key a frame):");
    let valid = format!("x{}", "+x".repeat((TYPED_CHARS - 1) / 2));
    let nested = format!(
        "{}{}",
        "(".repeat(TYPED_CHARS / 2),
        ")".repeat(TYPED_CHARS / 2)
    );
    for (name, text) in [("x+x+…+x", valid), ("3000 nested ( )", nested)] {
        let settings = AppSettings::default();
        let mut h = egui_kittest::Harness::builder()
            .with_size(egui::vec2(1280.0, 800.0))
            .with_pixels_per_point(1.0)
            .build_eframe(move |cc| RisLabApp::with_settings(settings, &cc.egui_ctx));
        h.step();
        wait_or_cancel(&mut h, control, std::time::Duration::from_secs(60))?;
        let label = "Target g(x) ≥ 0";
        h.get_by_role_and_label(Role::TextInput, label)
            .set_text_value_accesskit("");
        h.get_by_role_and_label(Role::TextInput, label).focus();
        frame(&mut h);
        let before = memory_mb();
        // Resets the peak (VmHWM) to the current resident size (Linux 4.0 and later).
        let _ = std::fs::write("/proc/self/clear_refs", "5");
        let t = Instant::now();
        for c in text.chars() {
            check_cancelled(control)?;
            h.event(egui::Event::Text(c.to_string()));
            frame(&mut h);
        }
        let typing = t.elapsed().as_secs_f64();
        let peak = memory_mb();
        let typed = h.state().settings.target.chars().count();
        h.get_by_role_and_label(Role::TextInput, label)
            .set_text_value_accesskit("cos(x)+sin(6*x)^4");
        for _ in 0..10 {
            frame(&mut h);
        }
        wait_or_cancel(&mut h, control, std::time::Duration::from_secs(60))?;
        let after = memory_mb();
        h.state_mut().worker_cancel();
        match (before, peak, after) {
            (Some(b), Some(p), Some(a)) => println!(
                "  {name:<16} ({typed} characters typed) resident before {:.0} MB, peak while typing {:.0} MB ({}), after clearing {:.0} MB; {:.2} ms a key",
                b.0,
                p.1,
                if p.1 < 300.0 {
                    "under 300 MB: met"
                } else {
                    "over 300 MB: not met"
                },
                a.0,
                typing / text.chars().count() as f64 * 1e3
            ),
            _ => println!("  {name:<16} memory cannot be read here (no /proc/self/status)"),
        }
    }
    Ok(())
}

/// Waits for the app's worker for up to `timeout`, in slices, stopping it on Ctrl+C.
fn wait_or_cancel(
    h: &mut egui_kittest::Harness<'_, ris_lab::app::RisLabApp>,
    control: &Control,
    timeout: std::time::Duration,
) -> Result<()> {
    let start = Instant::now();
    loop {
        if control.is_cancelled() {
            h.state_mut().worker_cancel();
            bail!(CoreError::Cancelled);
        }
        let left = timeout.saturating_sub(start.elapsed());
        h.state_mut()
            .wait_for_worker(left.min(std::time::Duration::from_millis(50)));
        if !h.state().is_busy() || left.is_zero() {
            return Ok(());
        }
    }
}

/// Time from a change of M to a converged picture: the progressive 64-bin histogram within
/// total variation [`CONVERGED_TV`] of the exact density's bin averages (issue 12's goals:
/// 0.1 s at M = 10³, 1 s at M = 10⁴), as a user sees it: the UI is painted
/// [`DISPLAY_HZ`] times a second, as eframe paints on such a display (a UI polled in a
/// busy loop would take a core from the worker that no real window takes), and the time
/// is that of the first frame that shows the converged picture.
fn converged(
    h: &mut egui_kittest::Harness<'_, ris_lab::app::RisLabApp>,
    control: &Control,
) -> Result<()> {
    use ris_lab::core::density::total_variation;
    h.state_mut().settings.n = 1_000_000;
    h.state_mut().settings.bins = 64;
    let seed0 = h.state().settings.seed;
    /// Trials (seeds) per M.
    const TRIALS: u64 = 7;
    println!(
        "\n{:>6} {:>30} {:>12}   (UI painted at {DISPLAY_HZ} frames/s; median of {TRIALS} seeds)",
        "M", "to TV(histogram, exact) ≤ 0.02", "goal"
    );
    for (m, goal) in [
        (10u64, None),
        (100, None),
        (1000, Some(0.1)),
        (10_000, Some(1.0)),
    ] {
        let (mut times, mut frame_counts) = (Vec::new(), Vec::new());
        for trial in 0..TRIALS {
            check_cancelled(control)?;
            // A seed of its own for every trial: when the picture converges depends on the
            // outputs drawn, so the median is over realisations, not over one run repeated.
            let want = m;
            h.state_mut().settings.m = want;
            let seed = seed0.wrapping_add(trial + 1);
            h.state_mut().settings.seed = seed;
            let t = Instant::now();
            let deadline = t + std::time::Duration::from_secs(30);
            let mut done = None;
            let mut frames = 0u32;
            while Instant::now() < deadline {
                h.step();
                frames += 1;
                let tv = h.state().views.distribution.result.as_ref().and_then(|d| {
                    let exact = d.exact_bins.as_ref()?;
                    (d.sample.config.m == want && d.sample.config.seed == seed)
                        .then(|| total_variation(&d.sample.density(), exact, d.sample.hist.width()))
                });
                if tv.is_some_and(|tv| tv <= CONVERGED_TV) {
                    done = Some((t.elapsed().as_secs_f64(), frames - 1));
                    break;
                }
                let next = t + std::time::Duration::from_secs_f64(frames as f64 / DISPLAY_HZ);
                std::thread::sleep(next.saturating_duration_since(Instant::now()));
            }
            times.push(done.map_or(f64::INFINITY, |d| d.0));
            frame_counts.push(done.map_or(f64::INFINITY, |d| d.1 as f64));
        }
        let median = percentile(&mut times, 0.5);
        println!(
            "{m:>6} {:>19.3} s (frame {:>2}) {:>12}",
            median,
            percentile(&mut frame_counts, 0.5),
            match goal {
                Some(g) => format!("≤ {g} s: {}", if median <= g { "met" } else { "not met" }),
                None => "-".into(),
            }
        );
    }
    h.state_mut().settings.seed = seed0;
    Ok(())
}

/// The total variation at which [`converged`] calls a picture converged.
const CONVERGED_TV: f64 = 0.02;

/// Frames per second of the display [`converged`] paints on.
const DISPLAY_HZ: f64 = 60.0;

/// The explainer draws on the UI thread: what building it and one draw cost, and the frame
/// time while it plays at full speed.
fn explainer_bench(control: &Control) -> Result<()> {
    use ris_lab::app::RisLabApp;
    use ris_lab::app::{AppSettings, ViewKind};
    use ris_lab::core::ProblemSpec;
    use ris_lab::core::explainer::Explainer;
    use ris_lab::core::sir::Method;
    let own = ProblemSpec {
        target: "exp(-x^2)*cos(3*x)^2+0.1".into(),
        integrand: None,
        proposal: "expr:1+x".into(),
        domain: ["0".into(), "2".into()],
        exact: None,
    }
    .build()?;
    println!("\nexplainer (on the UI thread):");
    for (name, problem) in [("egsr2005-fig1", fig1()?), ("own expressions", own)] {
        let t = Instant::now();
        let reps = 20;
        for _ in 0..reps {
            std::hint::black_box(Explainer::new(problem.clone(), 8, Method::Batch, 1, 32)?);
        }
        let build = t.elapsed().as_secs_f64() / reps as f64 * 1e3;
        let mut per_draw = Vec::new();
        for m in [8u64, 64, 1024] {
            check_cancelled(control)?;
            let mut e = Explainer::new(problem.clone(), m, Method::Streaming, 1, 32)?;
            let draws = (200_000 / m).max(50);
            let t = Instant::now();
            e.run(draws, None)?;
            per_draw.push(format!(
                "M = {m}: {:.1} µs",
                t.elapsed().as_secs_f64() / draws as f64 * 1e6
            ));
        }
        println!(
            "  {name:<16} new {build:.2} ms; one draw {}",
            per_draw.join(", ")
        );
    }
    let mut settings = AppSettings {
        view: ViewKind::Explainer,
        shared: ris_lab::app::settings::Settings {
            m: 64,
            ..Default::default()
        },
        ..AppSettings::default()
    };
    settings.views.explainer.speed = 1000.0;
    let mut h = egui_kittest::Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .with_pixels_per_point(1.0)
        .build_eframe(move |cc| RisLabApp::with_settings(settings, &cc.egui_ctx));
    h.step();
    let ctx = h.ctx.clone();
    h.state_mut()
        .run(ris_lab::app::shortcuts::Command::PlayPause, &ctx);
    let mut times = Vec::new();
    for _ in 0..300 {
        check_cancelled(control)?;
        times.push(frame(&mut h) * 1e3);
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let draws = h
        .state()
        .views
        .explainer
        .state
        .explainer()
        .map(|e| e.draws())
        .unwrap_or(0);
    let max = times.iter().cloned().fold(0.0, f64::max);
    println!(
        "  playing at 1000 draws/s, M = 64 (300 frames, {draws} draws): frame median {:.2} ms, p95 {:.2} ms, max {:.2} ms",
        percentile(&mut times, 0.5),
        percentile(&mut times, 0.95),
        max
    );
    Ok(())
}

/// Frames of each pass of [`play_bench`]: one period of moving-blinds.
const PLAY_FRAMES: u64 = 120;

/// The median of `v` (NaN when empty).
fn median(v: &mut [f64]) -> f64 {
    percentile(v, 0.5)
}

/// The scene view's Play mode at 1280×800 on moving-blinds at 256 pixels, IS, RIS, streaming
/// RIS and ReSTIR with the animation defaults at one sample per pixel and frame, the UI painted
/// at most [`DISPLAY_HZ`] times a second (layout and tessellation; the GPU's painting is not
/// counted): frames shown per second over a first period of [`PLAY_FRAMES`] frames (every
/// frame's exact reference computed) and a second (the references kept from the first), and
/// where the time goes.
pub(super) fn play_bench() -> Result<()> {
    use ris_lab::app::RisLabApp;
    use ris_lab::app::{AppSettings, ViewKind};
    if cfg!(debug_assertions) {
        eprintln!("warning: this is a debug build; run `cargo run --release -- bench --ui --play`");
    }
    let control = super::super::control();
    let mut settings = AppSettings {
        view: ViewKind::Scene,
        ..AppSettings::default()
    };
    let sc = &mut settings.views.scene;
    sc.scene = "moving-blinds".into();
    sc.pixels = 256;
    sc.play.on = true;
    let mut h = egui_kittest::Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .with_pixels_per_point(1.0)
        .build_eframe(move |cc| RisLabApp::with_settings(settings, &cc.egui_ctx));
    let deadline = Instant::now() + std::time::Duration::from_secs(60);
    while h.state().views.scene.player.shown().is_none() {
        check_cancelled(&control)?;
        if let Some(e) = h.state().shown_status().error {
            bail!(e);
        }
        if Instant::now() > deadline {
            bail!("the first frame did not arrive within a minute");
        }
        h.step();
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    println!(
        "scene Play mode, moving-blinds, 256 pixels, 1 spp per frame, UI painted at most {DISPLAY_HZ} times a second:"
    );
    h.state_mut().views.scene.player.play();
    for pass in ["references computed", "references kept"] {
        let first = h.state().views.scene.player.shown().unwrap_or(0);
        let (mut ui_ms, mut worker_ms, mut reference_ms) = (Vec::new(), Vec::new(), Vec::new());
        let mut methods: Vec<(String, Vec<f64>)> = Vec::new();
        let mut last = first;
        let t = Instant::now();
        let mut painted = 0u64;
        while last < first + PLAY_FRAMES {
            if control.is_cancelled() {
                h.state_mut().worker_cancel();
                bail!(CoreError::Cancelled);
            }
            ui_ms.push(frame(&mut h) * 1e3);
            painted += 1;
            if let Some(f) = &h.state().views.scene.player.frame
                && f.frame() != last
            {
                last = f.frame();
                worker_ms.push(f.seconds * 1e3);
                reference_ms.push(f.reference_seconds * 1e3);
                methods.resize(f.methods.len(), Default::default());
                for (slot, m) in methods.iter_mut().zip(&f.methods) {
                    slot.0 = m.method.name().to_string();
                    slot.1.push(m.image.seconds * 1e3);
                }
            }
            let next = t + std::time::Duration::from_secs_f64(painted as f64 / DISPLAY_HZ);
            std::thread::sleep(next.saturating_duration_since(Instant::now()));
        }
        let fps = (last - first) as f64 / t.elapsed().as_secs_f64();
        let per_method: Vec<String> = methods
            .iter_mut()
            .map(|(name, v)| format!("{name} {:.2}", median(v)))
            .collect();
        println!(
            "  {pass}: {fps:.1} frames/s (goal ≥ 30: {}); per frame (median, ms): worker {:.2}, of \
             which reference {:.2} and {}; UI frame {:.2} (p95 {:.2})",
            if fps >= 30.0 { "met" } else { "not met" },
            median(&mut worker_ms),
            median(&mut reference_ms),
            per_method.join(", "),
            median(&mut ui_ms),
            percentile(&mut ui_ms, 0.95),
        );
    }
    h.state_mut().worker_cancel();
    Ok(())
}
