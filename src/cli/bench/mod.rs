//! `ris-lab bench`: candidates per second of SIR against a floor loop, and peak memory.

mod scene;

use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Args;
use rand::RngExt;
use ris_lab::core::density::ExactDensity;
use ris_lab::core::function::EvalScratch;
use ris_lab::core::parallel::{Control, run_chunks};
use ris_lab::core::sample::{SampleConfig, sample};
use ris_lab::core::simd::{self, Level};
use ris_lab::core::sir::BLOCK;
use ris_lab::core::sir::Method;
use ris_lab::core::{CoreError, Presets, Problem, ProblemSpec};

use super::{DEFAULT_SEED, check_cancelled, parse, with_threads};

/// Measure speed (use a release build: `cargo run --release -- bench`).
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Candidates per output.
    #[arg(short = 'm', long = "m", value_parser = parse::m, allow_negative_numbers = true,
          default_value = "32")]
    pub m: u64,
    /// Outputs per measurement.
    #[arg(short = 'n', long = "n", value_parser = parse::bench_n, allow_negative_numbers = true,
          default_value = "1000000")]
    pub n: u64,
    /// Also measure peak memory of N = 10^7, M = 1000 in a child process (takes minutes).
    #[arg(long)]
    pub memory: bool,
    /// Measure the app instead: latency from a change of M to its first picture, and the
    /// UI thread's frame time at 1280×800 while the worker runs.
    #[arg(long)]
    pub ui: bool,
    /// Measure flatland direct lighting instead: IS against RIS at M = 1, 2, …, 64 at equal
    /// time on many-lights (goal: RIS ≥ 1.5 × IS's efficiency at the best M).
    #[arg(long)]
    pub scene: bool,
    /// Measure only this vector level (baseline, avx2, avx512; default: every level this CPU
    /// has). `RIS_LAB_SIMD` sets the level of every other command.
    #[arg(long, value_name = "LEVEL", value_parser = parse_level)]
    pub simd: Option<Level>,
    /// Seconds per configuration of the scene benchmark.
    #[arg(long, value_parser = parse::seconds, allow_negative_numbers = true,
          default_value = "1", requires = "scene")]
    pub scene_seconds: f64,
}

/// Candidates per second of batch SIR on one thread at the widest level (issue 12's goal on
/// the project's machine: half a vectorised C++ loop's 2.8·10^8).
const BATCH_GOAL: f64 = 1.4e8;
/// The same for streaming SIR.
const STREAMING_GOAL: f64 = 1.0e8;
/// The same for the user expression [`USER_TARGET`].
const USER_GOAL: f64 = 5.6e7;

fn parse_level(s: &str) -> Result<Level, String> {
    Level::from_name(s).ok_or_else(|| {
        format!(
            "`{}` is not a vector level (baseline, avx2, avx512)",
            s.trim()
        )
    })
}

/// Arguments of the hidden child that measures its own peak memory.
#[derive(Debug, Args)]
pub struct MemoryChildArgs {
    #[arg(short = 'm', long = "m", value_parser = parse::m)]
    pub m: u64,
    #[arg(short = 'n', long = "n", value_parser = parse::n)]
    pub n: u64,
}

fn fig1() -> Result<Problem> {
    Ok(Presets::builtin()?.problem("egsr2005-fig1")?)
}

/// Draws M·N uniforms, maps them into the domain and evaluates g once each: the least any
/// SIR implementation must do.
fn floor(problem: &Problem, m: u64, n: u64, control: &Control) -> Result<f64> {
    let (a, w) = (problem.domain.a(), problem.domain.width());
    let g = &problem.target;
    let mut sink = 0.0;
    run_chunks(
        n,
        DEFAULT_SEED,
        control,
        &mut sink,
        |rng, _, count| {
            let mut s = 0.0;
            for _ in 0..count * m {
                s += g.eval(a + w * rng.random::<f64>());
            }
            Ok(s)
        },
        |acc, s| *acc += s,
        |_, _| {},
    )?;
    Ok(sink)
}

/// The same work a block at a time: 1024 uniforms into a buffer, mapped into the domain,
/// then g over the block ([`Func::eval_block`](ris_lab::core::Func::eval_block), on the
/// current vector level) — the least any vectorised SIR must do.
fn vector_floor(problem: &Problem, m: u64, n: u64, control: &Control) -> Result<f64> {
    let (a, w) = (problem.domain.a(), problem.domain.width());
    let g = &problem.target;
    let mut sink = 0.0;
    run_chunks(
        n,
        DEFAULT_SEED,
        control,
        &mut sink,
        |rng, _, count| {
            let mut s = 0.0;
            let mut left = count * m;
            let (mut xs, mut gs) = (vec![0.0; BLOCK], vec![0.0; BLOCK]);
            let mut scratch = EvalScratch::default();
            while left > 0 {
                let k = left.min(BLOCK as u64) as usize;
                left -= k as u64;
                for x in &mut xs[..k] {
                    *x = a + w * rng.random::<f64>();
                }
                g.eval_block(&xs[..k], &mut gs[..k], &mut scratch);
                s += gs[..k].iter().sum::<f64>();
            }
            Ok(s)
        },
        |acc, s| *acc += s,
        |_, _| {},
    )?;
    Ok(sink)
}

/// The user expression of the benchmark (issue 12): a uniform proposal on [−2, 2].
const USER_TARGET: &str = "exp(-x^2)*cos(3*x)^2+0.1";

fn user_problem() -> Result<Problem> {
    Ok(ProblemSpec {
        target: USER_TARGET.into(),
        integrand: None,
        proposal: "uniform".into(),
        domain: ["-2".into(), "2".into()],
        exact: None,
    }
    .build()?)
}

fn rate(m: u64, n: u64, f: impl FnOnce() -> Result<()>) -> Result<f64> {
    let t = Instant::now();
    f()?;
    Ok(m as f64 * n as f64 / t.elapsed().as_secs_f64())
}

/// Peak resident memory of this process (VmHWM), in MiB.
fn peak_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

pub fn run(args: &BenchArgs) -> Result<()> {
    if cfg!(debug_assertions) {
        eprintln!(
            "warning: this is a debug build; run `cargo run --release -- bench` for real numbers"
        );
    }
    if args.ui {
        #[cfg(feature = "gui")]
        return ui_bench();
        #[cfg(not(feature = "gui"))]
        bail!("this build has no app (build with the `gui` feature)");
    }
    if args.scene {
        return scene::scene_bench(args.scene_seconds);
    }
    let control = super::control();
    let problem = fig1()?;
    let user = user_problem()?;
    let (m, n) = (args.m, args.n);
    let cores = std::thread::available_parallelism()
        .map(|c| c.get())
        .unwrap_or(1);
    let levels = match &args.simd {
        Some(l) => vec![simd::set_level(*l)],
        None => Level::available_levels(),
    };
    let widest = *levels.last().unwrap_or(&Level::Baseline);
    println!(
        "ris-lab bench: egsr2005-fig1 (g = cos θ + sin⁴ 6θ on [0, π/2], uniform proposal), \
         M = {m}, N = {n}, {cores} cores; vector levels {}",
        levels
            .iter()
            .map(|l| l.name())
            .collect::<Vec<_>>()
            .join(", ")
    );
    println!(
        "{:<34} {:<9} {:>12} {:>12} {:>8}",
        "candidates per second",
        "level",
        "1 thread",
        format!("{cores} threads"),
        "ratio"
    );
    let sir = |problem: &Problem, method: Method| -> Result<()> {
        let cfg = SampleConfig {
            m,
            n,
            seed: DEFAULT_SEED,
            method,
            bins: 64,
        };
        sample(problem, &cfg, &control, |_| {})?;
        Ok(())
    };
    let measure = |which: usize| -> Result<[f64; 2]> {
        check_cancelled(&control)?;
        let mut r = [0.0; 2];
        for (i, threads) in [Some(1), None].into_iter().enumerate() {
            r[i] = with_threads(threads, || match which {
                0 => rate(m, n, || floor(&problem, m, n, &control).map(|_| ())),
                1 => rate(m, n, || vector_floor(&problem, m, n, &control).map(|_| ())),
                2 => rate(m, n, || sir(&problem, Method::Batch)),
                3 => rate(m, n, || sir(&problem, Method::Streaming)),
                _ => rate(m, n, || sir(&user, Method::Batch)),
            })??;
        }
        Ok(r)
    };
    let row = |name: &str, level: &str, r: [f64; 2]| {
        println!(
            "{name:<34} {level:<9} {:>12.3e} {:>12.3e} {:>7.2}×",
            r[0],
            r[1],
            r[1] / r[0]
        );
    };
    let scalar = measure(0)?;
    row("scalar floor (uniforms + g)", "-", scalar);
    let mut best = [[0.0; 2]; 5];
    for (which, name) in [
        (1, "vector floor (uniform block + g)"),
        (2, "batch SIR"),
        (3, "streaming SIR"),
        (4, "user expression, batch SIR"),
    ] {
        for &level in &levels {
            simd::set_level(level);
            let r = measure(which)?;
            row(name, level.name(), r);
            if level == widest {
                best[which] = r;
            }
        }
    }
    simd::set_level(widest);
    println!("(user expression: g = {USER_TARGET} on [−2, 2], uniform proposal)");
    println!();
    let goal = |what: &str, got: f64, want: f64| {
        println!(
            "{what:<52} {got:>10.3e}   (goal ≥ {want:.1e}: {})",
            if got >= want { "met" } else { "not met" }
        );
    };
    goal(
        &format!("batch SIR, 1 thread, {widest}"),
        best[2][0],
        BATCH_GOAL,
    );
    goal(
        &format!("streaming SIR, 1 thread, {widest}"),
        best[3][0],
        STREAMING_GOAL,
    );
    goal(
        &format!("user expression, batch SIR, 1 thread, {widest}"),
        best[4][0],
        USER_GOAL,
    );
    println!(
        "batch SIR, {cores} threads / 1 thread: {:.2}   (goal ≥ 1.8); / vector floor, 1 \
         thread: {:.2}; / scalar floor: {:.2}",
        best[2][1] / best[2][0],
        best[2][0] / best[1][0],
        best[2][0] / scalar[0]
    );
    let t = Instant::now();
    let e = ExactDensity::new_cancellable(&problem.target, &problem.proposal, 1_000_000, &control)?;
    let ys: Vec<f64> = (0..512)
        .map(|i| problem.domain.width() * i as f64 / 511.0)
        .collect();
    let v = e.eval_many(&ys);
    println!(
        "exact density, M = 10^6, 512 points: {:.1} ms (all finite: {})",
        t.elapsed().as_secs_f64() * 1e3,
        v.iter().all(|x| x.is_finite())
    );
    if args.memory {
        let exe = std::env::current_exe().context("locating the ris-lab executable")?;
        let out = std::process::Command::new(exe)
            .args(["bench-memory-child", "-m", "1000", "-n", "10000000"])
            .output()
            .context("running the memory measurement")?;
        // Ctrl+C reaches the child too (same process group): the run is cancelled.
        if control.is_cancelled() {
            bail!(CoreError::Cancelled);
        }
        if !out.status.success() {
            bail!(
                "memory measurement failed: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        print!("{}", String::from_utf8_lossy(&out.stdout));
    }
    Ok(())
}

pub fn memory_child(args: &MemoryChildArgs) -> Result<()> {
    let problem = fig1()?;
    let cfg = SampleConfig {
        m: args.m,
        n: args.n,
        seed: DEFAULT_SEED,
        method: Method::Batch,
        bins: 64,
    };
    let t = Instant::now();
    let r = sample(&problem, &cfg, &super::control(), |_| {})?;
    println!(
        "peak memory, N = {}, M = {} (batch, all cores): {:.1} MiB in {:.1} s ({} outputs)",
        args.n,
        args.m,
        peak_mib().unwrap_or(f64::NAN),
        t.elapsed().as_secs_f64(),
        r.n_done
    );
    Ok(())
}

#[cfg(feature = "gui")]
fn percentile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    v[((v.len() - 1) as f64 * q).round() as usize]
}

#[cfg(feature = "gui")]
/// One UI frame as the app runs it: layout (`ui`), AccessKit update and tessellation.
fn frame(h: &mut egui_kittest::Harness<'_, ris_lab::app::RisLabApp>) -> f64 {
    let t = Instant::now();
    h.step();
    let shapes = h.output().shapes.clone();
    let _ = h.ctx.tessellate(shapes, 1.0);
    t.elapsed().as_secs_f64()
}

#[cfg(feature = "gui")]
fn ui_bench() -> Result<()> {
    use ris_lab::app::RisLabApp;
    use ris_lab::app::settings::Settings;
    if cfg!(debug_assertions) {
        eprintln!("warning: this is a debug build; run `cargo run --release -- bench --ui`");
    }
    let control = super::control();
    let settings = Settings::default();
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

/// Waits for the app's worker for up to `timeout`, in slices, stopping it on Ctrl+C.
#[cfg(feature = "gui")]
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
#[cfg(feature = "gui")]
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
#[cfg(feature = "gui")]
const CONVERGED_TV: f64 = 0.02;

/// Frames per second of the display [`converged`] paints on.
#[cfg(feature = "gui")]
const DISPLAY_HZ: f64 = 60.0;

/// The explainer draws on the UI thread: what building it and one draw cost, and the frame
/// time while it plays at full speed.
#[cfg(feature = "gui")]
fn explainer_bench(control: &Control) -> Result<()> {
    use ris_lab::app::RisLabApp;
    use ris_lab::app::settings::{Settings, ViewKind};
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
    let mut settings = Settings {
        view: ViewKind::Explainer,
        m: 64,
        ..Settings::default()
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
