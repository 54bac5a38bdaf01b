//! `ris-lab bench`: candidates per second of SIR against a floor loop, and peak memory;
//! `--scene` and `--ui` measure the scene (scene.rs) and the app (ui.rs) instead.

mod moving;
mod problems;
mod scene;
#[cfg(feature = "gui")]
mod ui;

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
use ris_lab::core::{CoreError, Problem};

use super::{DEFAULT_SEED, check_cancelled, parse, with_threads};
use problems::{USER_TARGET, fig1, user_problem};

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
    /// With --ui: only the scene view's Play mode, frames per second on moving-blinds at 256
    /// pixels (goal: 30).
    #[arg(long, requires = "ui")]
    pub play: bool,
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
    /// With --scene: the moving scenes' benchmark instead, F frames of moving-blinds per
    /// frame at equal time per frame (goal: the best unbiased ReSTIR ≥ 20× IS and ≥ 4× RIS at
    /// its best M).
    #[arg(long, value_parser = parse::frames, value_name = "F", allow_negative_numbers = true,
          requires = "scene")]
    pub frames: Option<u64>,
    /// Measure the exact reference instead: moving-blinds at frame 30 and 256 pixels (the
    /// Play mode's truth of each frame), milliseconds per reference.
    #[arg(long)]
    pub reference: bool,
    /// Measure as before the occluders' tree: every shadow ray tests every occluder and the
    /// exact reference every occluder for every emitter (the same answers, at the old cost).
    #[arg(long)]
    pub no_tree: bool,
    /// With --frames: the time of a frame, in milliseconds.
    #[arg(long, value_parser = parse::frame_budget, value_name = "MS",
          allow_negative_numbers = true, default_value = "8", requires = "frames")]
    pub frame_budget: f64,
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

/// `ris-lab bench`: the app (`--ui`), the scene (`--scene`), or else candidates per second
/// of the floors and of SIR at each vector level, the goals, the exact density's cost at
/// M = 10^6 and (with `--memory`) peak memory.
pub fn run(args: &BenchArgs) -> Result<()> {
    if cfg!(debug_assertions) {
        eprintln!(
            "warning: this is a debug build; run `cargo run --release -- bench` for real numbers"
        );
    }
    ris_lab::core::scene::occluders::set_brute_force(args.no_tree);
    if args.reference {
        return reference_bench();
    }
    if args.ui {
        #[cfg(feature = "gui")]
        return if args.play {
            ui::play_bench()
        } else {
            ui::ui_bench()
        };
        #[cfg(not(feature = "gui"))]
        bail!("this build has no app (build with the `gui` feature)");
    }
    if let Some(frames) = args.frames {
        return moving::moving_bench(frames, args.frame_budget);
    }
    if args.scene {
        return scene::scene_bench(args.scene_seconds);
    }
    let control = super::control();
    let problem = fig1()?;
    let t = throughput(args, &problem, &control)?;
    print_goals(&t);
    exact_density_bench(&problem, &control)?;
    if args.memory {
        memory_bench(&control)?;
    }
    Ok(())
}

/// Candidates per second of one loop: on one thread, and on every core.
type Rates = [f64; 2];

/// What [`throughput`] measured.
struct Throughput {
    cores: usize,
    /// The widest vector level measured.
    widest: Level,
    /// The scalar floor (no vector level).
    scalar: Rates,
    /// Each loop at the widest level, indexed as in [`throughput`]: 1 the vector floor, 2
    /// batch SIR, 3 streaming SIR, 4 the user expression with batch SIR (0 unused).
    best: [Rates; 5],
}

/// Prints the table of candidates per second at `args`' M and N: the scalar floor, then the
/// vector floor, batch SIR, streaming SIR and the user expression at each vector level
/// (`--simd`'s alone, else every level this CPU has), on one thread and on all cores. The
/// widest level is left set.
fn throughput(args: &BenchArgs, problem: &Problem, control: &Control) -> Result<Throughput> {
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
        sample(problem, &cfg, control, |_| {})?;
        Ok(())
    };
    let measure = |which: usize| -> Result<Rates> {
        check_cancelled(control)?;
        let mut r = [0.0; 2];
        for (i, threads) in [Some(1), None].into_iter().enumerate() {
            r[i] = with_threads(threads, || match which {
                0 => rate(m, n, || floor(problem, m, n, control).map(|_| ())),
                1 => rate(m, n, || vector_floor(problem, m, n, control).map(|_| ())),
                2 => rate(m, n, || sir(problem, Method::Batch)),
                3 => rate(m, n, || sir(problem, Method::Streaming)),
                _ => rate(m, n, || sir(&user, Method::Batch)),
            })??;
        }
        Ok(r)
    };
    let row = |name: &str, level: &str, r: Rates| {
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
    Ok(Throughput {
        cores,
        widest,
        scalar,
        best,
    })
}

/// Prints the single-thread goals at the widest level and batch SIR's ratios to all cores,
/// to the vector floor and to the scalar floor.
fn print_goals(t: &Throughput) {
    let Throughput {
        cores,
        widest,
        scalar,
        best,
    } = t;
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
}

/// Prints the time to prepare the exact density of `problem` at M = 10^6 and evaluate it at
/// 512 points, and whether every value is finite.
fn exact_density_bench(problem: &Problem, control: &Control) -> Result<()> {
    let t = Instant::now();
    let e = ExactDensity::new_cancellable(&problem.target, &problem.proposal, 1_000_000, control)?;
    let ys: Vec<f64> = (0..512)
        .map(|i| problem.domain.width() * i as f64 / 511.0)
        .collect();
    let v = e.eval_many(&ys);
    println!(
        "exact density, M = 10^6, 512 points: {:.1} ms (all finite: {})",
        t.elapsed().as_secs_f64() * 1e3,
        v.iter().all(|x| x.is_finite())
    );
    Ok(())
}

/// Prints the peak memory of N = 10^7, M = 1000, measured by a child process
/// ([`memory_child`]) so that nothing before it counts.
fn memory_bench(control: &Control) -> Result<()> {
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
    Ok(())
}

/// The hidden child of `bench --memory`: samples N outputs of M candidates each (batch SIR,
/// all cores) and prints its own peak memory (VmHWM) and time.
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

/// References of each measurement of [`reference_bench`].
const REFERENCE_REPEATS: usize = 15;

/// Milliseconds per exact reference of moving-blinds at frame 30 at 256 pixels (64 emitters,
/// 800 slats), the median and the least of [`REFERENCE_REPEATS`], three times.
fn reference_bench() -> Result<()> {
    use ris_lab::core::scene::{Scene, reference};
    let control = super::control();
    let scene = Scene::builtin("moving-blinds")?.at_frame(30);
    println!(
        "exact reference, moving-blinds at frame 30, 256 pixels ({} emitters, {} occluders), ms:",
        scene.emitters.len(),
        scene.occluders.len()
    );
    for _ in 0..3 {
        let mut ms = Vec::with_capacity(REFERENCE_REPEATS);
        for _ in 0..REFERENCE_REPEATS {
            check_cancelled(&control)?;
            let t = Instant::now();
            std::hint::black_box(reference(&scene, 256, &control)?);
            ms.push(t.elapsed().as_secs_f64() * 1e3);
        }
        ms.sort_by(f64::total_cmp);
        println!(
            "  median {:.2}, least {:.2}",
            ms[REFERENCE_REPEATS / 2],
            ms[0]
        );
    }
    Ok(())
}
