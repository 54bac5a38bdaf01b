//! The only bridge between the views and the core: jobs in, progressive results out.
//!
//! The UI submits a [`Job`] with [`Worker::submit`]; the previous job is cancelled at once
//! (its [`Control`] flag is checked before every chunk) and the new one runs on the rayon
//! pool, sending partial results as it refines. Results carry the generation of their job;
//! [`Worker::poll`] drops those of stale generations. A panic inside a job becomes an
//! error result; the worker keeps running.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender, channel};
use std::thread::JoinHandle;
use std::time::Instant;

use crate::core::density::kde::{KdeOptions, kde};
use crate::core::density::{ExactDensity, Kde, NormalizedTarget, total_variation};
use crate::core::estimators::{Estimate, Estimator, estimate, support_warnings_for};
use crate::core::parallel::Control;
use crate::core::sample::{SampleConfig, SampleResult, sample};
use crate::core::sampling::Moments;
use crate::core::scene::{SceneImage, SceneMethod};
use crate::core::tradeoff::{Tradeoff, TradeoffConfig, tradeoff};
use crate::core::warning::{Warning, or_unresolved, push_unique};
use crate::core::{CoreError, Problem};

/// Points at which exact densities and targets are tabulated for plotting.
pub const CURVE_POINTS: usize = 512;

/// A unit of work for the worker.
#[derive(Debug, Clone)]
pub enum Job {
    /// Resample N outputs at one M: histogram, exact density, target, KDE.
    Distribution {
        problem: Problem,
        config: SampleConfig,
        /// The kernel density estimate, when shown.
        kde: Option<KdeOptions>,
    },
    /// Several M side by side (the EGSR 2005 Figure 1 view).
    Figure {
        problem: Problem,
        m_values: Vec<u64>,
        /// Samples per M for the histogram and KDE curves.
        n: u64,
        seed: u64,
        bins: usize,
        kde: KdeOptions,
    },
    /// Every estimator at N = 10², 10³, … up to `n`.
    Integrate {
        problem: Problem,
        m: u64,
        n: u64,
        seed: u64,
    },
    /// The sweep over M.
    Tradeoff {
        problem: Problem,
        config: TradeoffConfig,
    },
    /// Flatland direct lighting: every method renders the receiver progressively (passes
    /// of 1, 1, 2, 4, … samples per pixel, the methods taking turns), against the exact
    /// reference.
    Scene {
        scene: Box<crate::core::scene::Scene>,
        /// The estimators, in the order of [`SceneOutput::runs`].
        methods: Vec<SceneMethod>,
        /// Candidates per sample for the resampling methods.
        m: u64,
        /// Samples per pixel of each method (equal samples; ignored with `equal_time`).
        spp: u64,
        pixels: usize,
        seed: u64,
        /// Seconds per method (equal time); `None` = equal samples (`spp`).
        equal_time: Option<f64>,
    },
}

impl Job {
    /// A short name for the status bar.
    pub fn label(&self) -> &'static str {
        match self {
            Job::Distribution { .. } => "distribution",
            Job::Figure { .. } => "figure",
            Job::Integrate { .. } => "integrate",
            Job::Tradeoff { .. } => "trade-off",
            Job::Scene { .. } => "scene",
        }
    }
}

pub use crate::core::density::Curve;

/// What a distribution job shows.
#[derive(Debug, Clone)]
pub struct DistributionOutput {
    pub sample: SampleResult,
    /// Exact finite-M density (None until computed).
    pub exact: Option<Curve>,
    /// Bin averages of the exact density, aligned with the histogram.
    pub exact_bins: Option<Vec<f64>>,
    /// g/∫g on the grid and as bin averages (None when ∫g cannot be resolved; a warning
    /// says why).
    pub target: Option<Curve>,
    pub target_bins: Option<Vec<f64>>,
    /// The proposal density on the grid.
    pub proposal: Curve,
    /// The integrand f on the grid, divided by ∫g (None when f = g): where f < g the
    /// target promises more than the integrand delivers (for a scene point: the shadows).
    pub integrand: Option<Curve>,
    pub kde: Option<Kde>,
    /// Total variation distance of the histogram and of the exact density to g/∫g.
    pub tv_histogram: Option<f64>,
    pub tv_exact: Option<f64>,
}

/// One finite M of a figure job.
#[derive(Debug, Clone)]
pub struct FigureCurve {
    pub m: u64,
    /// The exact density (None when it cannot be resolved; a warning says why).
    pub exact: Option<Curve>,
    /// Histogram density (bin centres) and KDE from `n` samples, when sampled.
    pub histogram: Option<Curve>,
    pub kde: Option<Kde>,
}

/// What a figure job shows.
#[derive(Debug, Clone)]
pub struct FigureOutput {
    pub curves: Vec<FigureCurve>,
    /// M = ∞: g/∫g (None when ∫g cannot be resolved).
    pub target: Option<Curve>,
    pub n: u64,
}

/// One estimator's estimates at growing N.
#[derive(Debug, Clone)]
pub struct Convergence {
    pub estimator: Estimator,
    pub steps: Vec<Estimate>,
}

/// What an integrate job shows.
#[derive(Debug, Clone)]
pub struct IntegrateOutput {
    pub exact: Option<f64>,
    pub m: u64,
    pub series: Vec<Convergence>,
    pub warnings: Vec<Warning>,
}

/// One method's rendering of the receiver in a scene job, as far as it got.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneRun {
    pub method: SceneMethod,
    /// Candidates per sample (1 for IS).
    pub m: u64,
    /// Mean radiance of each pixel.
    pub radiance: Vec<f64>,
    /// Standard error of each pixel's mean (0 while spp = 1).
    pub std_error: Vec<f64>,
    /// Samples per pixel so far.
    pub spp: u64,
    /// Mean squared error of `radiance` against the reference.
    pub mse: f64,
    /// Rendering time so far (this method's passes only).
    pub seconds: f64,
    /// Shadow rays traced so far.
    pub shadow_tests: u64,
    /// 1 / (mse · seconds) (∞ when the error is 0).
    pub efficiency: f64,
    /// (seconds, mse) after each progressive pass
    pub curve: Vec<(f64, f64)>,
}

/// What a scene job shows.
#[derive(Debug, Clone)]
pub struct SceneOutput {
    pub scene: crate::core::scene::Scene,
    pub pixels: usize,
    /// The exact radiance of each pixel.
    pub reference: Vec<f64>,
    /// One per method that has rendered at least one pass, in the job's method order.
    pub runs: Vec<SceneRun>,
}

/// The payload of a result.
#[derive(Debug, Clone)]
pub enum Output {
    Distribution(Box<DistributionOutput>),
    Figure(Box<FigureOutput>),
    Integrate(Box<IntegrateOutput>),
    Tradeoff(Box<Tradeoff>),
    Scene(Box<SceneOutput>),
    /// The job failed; the message says why.
    Error(String),
}

/// A (partial or final) result.
#[derive(Debug, Clone)]
pub struct JobResult {
    pub generation: u64,
    pub output: Output,
    /// Fraction of the job done, 0…1.
    pub progress: f32,
    /// Whether this is the job's last result.
    pub done: bool,
    /// Samples (outputs) done and their rate, for the status bar.
    pub samples: u64,
    pub samples_per_second: f64,
    pub null_samples: u64,
    pub warnings: Vec<Warning>,
    /// Seconds since the job was submitted.
    pub elapsed: f64,
}

struct Envelope {
    generation: u64,
    job: Job,
    control: Arc<Control>,
    submitted: Instant,
}

/// Runs jobs off the UI thread. `notify` is called after every result is sent (the app
/// passes egui's `request_repaint`).
pub struct Worker {
    jobs: Option<Sender<Envelope>>,
    results: Receiver<JobResult>,
    generation: u64,
    current: Option<Arc<Control>>,
    busy: bool,
    thread: Option<JoinHandle<()>>,
}

impl Worker {
    /// Starts the dispatcher thread.
    pub fn new(notify: Arc<dyn Fn() + Send + Sync>) -> Worker {
        let (job_tx, job_rx) = channel::<Envelope>();
        let (res_tx, res_rx) = channel::<JobResult>();
        let thread = std::thread::Builder::new()
            .name("ris-lab worker".into())
            .spawn(move || dispatch(job_rx, res_tx, notify))
            .ok();
        Worker {
            jobs: Some(job_tx),
            results: res_rx,
            generation: 0,
            current: None,
            busy: false,
            thread,
        }
    }

    /// Cancels the running job and queues `job`; returns its generation.
    pub fn submit(&mut self, job: Job) -> u64 {
        self.cancel();
        self.generation += 1;
        let control = Arc::new(Control::new());
        self.current = Some(control.clone());
        self.busy = true;
        let env = Envelope {
            generation: self.generation,
            job,
            control,
            submitted: Instant::now(),
        };
        if let Some(tx) = &self.jobs
            && tx.send(env).is_err()
        {
            self.busy = false;
        }
        self.generation
    }

    /// Cancels the running job, if any.
    pub fn cancel(&mut self) {
        if let Some(c) = self.current.take() {
            c.cancel();
        }
        self.busy = false;
    }

    /// The generation of the last submitted job.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Whether the last submitted job is still running.
    pub fn is_busy(&self) -> bool {
        self.busy
    }

    /// Results of the current generation received since the last poll (stale ones dropped).
    pub fn poll(&mut self) -> Vec<JobResult> {
        let mut out = Vec::new();
        while let Ok(r) = self.results.try_recv() {
            if r.generation == self.generation {
                if r.done {
                    self.busy = false;
                }
                out.push(r);
            }
        }
        out
    }

    /// Blocks until the current job finishes (or `timeout` passes); returns its results.
    pub fn wait(&mut self, timeout: std::time::Duration) -> Vec<JobResult> {
        let deadline = Instant::now() + timeout;
        let mut out = Vec::new();
        while self.busy {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                break;
            }
            match self
                .results
                .recv_timeout(left.min(std::time::Duration::from_millis(50)))
            {
                Ok(r) if r.generation == self.generation => {
                    if r.done {
                        self.busy = false;
                    }
                    out.push(r);
                }
                Ok(_) => {}
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {}
                Err(_) => break,
            }
        }
        out
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.cancel();
        self.jobs = None; // closes the channel: the dispatcher exits
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn dispatch(
    jobs: Receiver<Envelope>,
    results: Sender<JobResult>,
    notify: Arc<dyn Fn() + Send + Sync>,
) {
    while let Ok(mut env) = jobs.recv() {
        // Only the newest queued job matters.
        while let Ok(newer) = jobs.try_recv() {
            env = newer;
        }
        if env.control.is_cancelled() {
            continue;
        }
        let sink = Sink {
            generation: env.generation,
            results: &results,
            notify: &notify,
            control: &env.control,
            submitted: env.submitted,
        };
        let outcome = catch_unwind(AssertUnwindSafe(|| run(&env.job, &sink)));
        let message = match outcome {
            Ok(Ok(())) => None,
            Ok(Err(CoreError::Cancelled)) => None,
            Ok(Err(e)) => Some(e.to_string()),
            Err(panic) => Some(format!(
                "internal error in the {} job: {}",
                env.job.label(),
                panic
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| panic.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "panic".into())
            )),
        };
        if let Some(msg) = message {
            sink.send(Output::Error(msg), 1.0, true, Stats::default());
        }
    }
}

#[derive(Debug, Default, Clone)]
struct Stats {
    samples: u64,
    rate: f64,
    nulls: u64,
    warnings: Vec<Warning>,
}

struct Sink<'a> {
    generation: u64,
    results: &'a Sender<JobResult>,
    notify: &'a Arc<dyn Fn() + Send + Sync>,
    control: &'a Control,
    submitted: Instant,
}

impl Sink<'_> {
    fn send(&self, output: Output, progress: f32, done: bool, stats: Stats) {
        let _ = self.results.send(JobResult {
            generation: self.generation,
            output,
            progress,
            done,
            samples: stats.samples,
            samples_per_second: stats.rate,
            null_samples: stats.nulls,
            warnings: stats.warnings,
            elapsed: self.submitted.elapsed().as_secs_f64(),
        });
        (self.notify)();
    }

    fn check(&self) -> Result<(), CoreError> {
        if self.control.is_cancelled() {
            Err(CoreError::Cancelled)
        } else {
            Ok(())
        }
    }
}

fn run(job: &Job, sink: &Sink) -> Result<(), CoreError> {
    match job {
        Job::Distribution {
            problem,
            config,
            kde,
        } => run_distribution(problem, config, *kde, sink),
        Job::Figure {
            problem,
            m_values,
            n,
            seed,
            bins,
            kde,
        } => run_figure(problem, m_values, *n, *seed, *bins, kde, sink),
        Job::Integrate {
            problem,
            m,
            n,
            seed,
        } => run_integrate(problem, *m, *n, *seed, sink),
        Job::Tradeoff { problem, config } => {
            let ip = problem.integral_problem();
            let out = tradeoff(&ip, config, sink.control, |done, total| {
                let _ = (done, total);
            })?;
            let warnings = out.warnings.clone();
            sink.send(
                Output::Tradeoff(Box::new(out)),
                1.0,
                true,
                Stats {
                    warnings,
                    ..Stats::default()
                },
            );
            Ok(())
        }
        Job::Scene {
            scene,
            methods,
            m,
            spp,
            pixels,
            seed,
            equal_time,
        } => run_scene(
            scene,
            &SceneSettings {
                methods,
                m: *m,
                spp: *spp,
                pixels: *pixels,
                seed: *seed,
                equal_time: *equal_time,
            },
            sink,
        ),
    }
}

/// The parameters of a scene job.
struct SceneSettings<'a> {
    methods: &'a [SceneMethod],
    m: u64,
    spp: u64,
    pixels: usize,
    seed: u64,
    equal_time: Option<f64>,
}

/// The seed of progressive pass `k` of a scene job (pass 0 uses the seed itself).
pub fn scene_pass_seed(seed: u64, k: u64) -> u64 {
    seed ^ k.wrapping_mul(0x9E37_79B9_7F4A_7C15)
}

/// One method's progressive rendering: merged per-pixel moments and counters.
struct Progressive {
    method: SceneMethod,
    moments: Vec<Moments>,
    spp: u64,
    /// Samples per pixel of the next pass.
    next: u64,
    passes: u64,
    seconds: f64,
    rays: u64,
    nulls: u64,
    done: bool,
    run: Option<SceneRun>,
}

impl Progressive {
    fn add(&mut self, img: &SceneImage) {
        img.merge_into(&mut self.moments);
        self.spp += img.spp;
        self.passes += 1;
        self.seconds += img.seconds;
        self.rays += img.shadow_rays;
        self.nulls += img.null_samples;
    }

    fn to_run(&self, m: u64, reference: &[f64]) -> SceneRun {
        let radiance: Vec<f64> = self.moments.iter().map(|mo| mo.mean).collect();
        let std_error = self
            .moments
            .iter()
            .map(|mo| (mo.variance() / mo.count.max(1) as f64).sqrt())
            .collect();
        let mse = radiance
            .iter()
            .zip(reference)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            / reference.len().max(1) as f64;
        let mut curve = self
            .run
            .as_ref()
            .map(|r| r.curve.clone())
            .unwrap_or_default();
        curve.push((self.seconds, mse));
        SceneRun {
            method: self.method,
            m: if self.method.resamples() { m } else { 1 },
            radiance,
            std_error,
            spp: self.spp,
            mse,
            seconds: self.seconds,
            shadow_tests: self.rays,
            efficiency: 1.0 / (mse * self.seconds),
            curve,
        }
    }
}

/// Exact references of the last few (scene, pixels) pairs: a change of M, method or budget
/// reuses the reference, so the first pass shows at once (computing one takes tens of
/// milliseconds for 256 pixels of many-lights).
static REFERENCES: std::sync::Mutex<Vec<CachedReference>> = std::sync::Mutex::new(Vec::new());

/// A scene, a pixel count and the exact reference of that receiver.
type CachedReference = (crate::core::scene::Scene, usize, Arc<Vec<f64>>);

/// Most (scene, pixels) references kept.
const CACHED_REFERENCES: usize = 4;

/// The reference of `scene` at `pixels` pixels, from the cache or from `compute`.
fn cached_reference(
    scene: &crate::core::scene::Scene,
    pixels: usize,
    compute: impl FnOnce(&crate::core::scene::Scene, usize) -> Vec<f64>,
) -> Arc<Vec<f64>> {
    let lock = || REFERENCES.lock().unwrap_or_else(|p| p.into_inner());
    if let Some((_, _, r)) = lock().iter().find(|(s, p, _)| *p == pixels && s == scene) {
        return r.clone();
    }
    let r = Arc::new(compute(scene, pixels));
    let mut cache = lock();
    cache.retain(|(s, p, _)| !(*p == pixels && s == scene));
    cache.insert(0, (scene.clone(), pixels, r.clone()));
    cache.truncate(CACHED_REFERENCES);
    r
}

fn run_scene(
    scene: &crate::core::scene::Scene,
    s: &SceneSettings,
    sink: &Sink,
) -> Result<(), CoreError> {
    use crate::core::scene::{MAX_PIXELS, Scene, reference_at, render};
    use rayon::prelude::*;
    if s.methods.is_empty() {
        return Err(CoreError::parameter(
            "methods",
            "choose at least one method",
        ));
    }
    if s.m == 0 {
        return Err(CoreError::parameter(
            "M",
            "at least one candidate is needed (M ≥ 1)",
        ));
    }
    match s.equal_time {
        Some(t) if !(t > 0.0 && t.is_finite()) => {
            return Err(CoreError::parameter(
                "time budget",
                format!("{t} s: it must be a positive number of seconds"),
            ));
        }
        None if s.spp == 0 => {
            return Err(CoreError::parameter(
                "spp",
                "at least one sample per pixel is needed",
            ));
        }
        _ => {}
    }
    scene.validate()?;
    if s.pixels == 0 || s.pixels > MAX_PIXELS {
        return Err(CoreError::parameter(
            "pixels",
            format!(
                "{}: between 1 and {MAX_PIXELS} receiver pixels are needed",
                s.pixels
            ),
        ));
    }
    let reference = cached_reference(scene, s.pixels, |scene, pixels| {
        (0..pixels)
            .into_par_iter()
            .map(|i| reference_at(scene, Scene::pixel_centre(i, pixels)))
            .collect()
    });
    let mut runs: Vec<Progressive> = s
        .methods
        .iter()
        .map(|&method| Progressive {
            method,
            moments: vec![Moments::default(); s.pixels],
            spp: 0,
            next: 1,
            passes: 0,
            seconds: 0.0,
            rays: 0,
            nulls: 0,
            done: false,
            run: None,
        })
        .collect();
    let started = Instant::now();
    let total_spp = s.spp.max(1) as f64 * runs.len() as f64;
    while runs.iter().any(|r| !r.done) {
        for i in 0..runs.len() {
            if runs[i].done {
                continue;
            }
            sink.check()?;
            let r = &mut runs[i];
            let img = render(
                scene,
                r.method,
                s.m,
                r.next,
                s.pixels,
                scene_pass_seed(s.seed, r.passes),
                sink.control,
            )?;
            r.add(&img);
            r.run = Some(r.to_run(s.m, &reference));
            // The next pass doubles the samples so far, within the spp or the time left.
            let want = r.spp;
            match s.equal_time {
                None => {
                    r.next = want.min(s.spp.saturating_sub(r.spp));
                }
                Some(budget) => {
                    let per_spp = img.seconds / img.spp as f64;
                    let left = budget - r.seconds;
                    let fits = if per_spp > 0.0 {
                        (left / per_spp).floor()
                    } else {
                        f64::MAX
                    };
                    let next = (want as f64).min(fits).min(u32::MAX as f64);
                    r.next = if left > 0.0 && next >= 1.0 {
                        next as u64
                    } else {
                        0
                    };
                }
            }
            r.done = r.next == 0;
            let all_done = runs.iter().all(|r| r.done);
            let progress = match s.equal_time {
                None => runs.iter().map(|r| r.spp as f64).sum::<f64>() / total_spp,
                Some(budget) => {
                    runs.iter()
                        .map(|r| {
                            if r.done {
                                budget
                            } else {
                                r.seconds.min(budget)
                            }
                        })
                        .sum::<f64>()
                        / (budget * runs.len() as f64)
                }
            };
            let samples: u64 = runs.iter().map(|r| r.spp * s.pixels as u64).sum();
            sink.send(
                Output::Scene(Box::new(SceneOutput {
                    scene: scene.clone(),
                    pixels: s.pixels,
                    reference: reference.to_vec(),
                    runs: runs.iter().filter_map(|r| r.run.clone()).collect(),
                })),
                (progress as f32).clamp(0.0, 1.0),
                all_done,
                Stats {
                    samples,
                    rate: samples as f64 / started.elapsed().as_secs_f64().max(1e-9),
                    nulls: runs.iter().map(|r| r.nulls).sum(),
                    warnings: Vec::new(),
                },
            );
        }
    }
    Ok(())
}

/// The plotting grid, and g/∫g with its curve on the grid (None, with a warning, when ∫g
/// cannot be resolved).
#[allow(clippy::type_complexity)]
fn target_curve(
    problem: &Problem,
    warnings: &mut Vec<Warning>,
) -> Result<(Vec<f64>, Option<(NormalizedTarget, Curve)>), CoreError> {
    let xs: Vec<f64> = problem.domain.probe_grid(CURVE_POINTS).collect();
    let target = or_unresolved(
        NormalizedTarget::with_hints(
            &problem.target,
            problem.domain,
            &problem.proposal.breakpoints(),
        ),
        warnings,
    )?
    .map(|t| {
        let curve = Curve {
            ys: xs.iter().map(|&x| t.eval(x)).collect(),
            xs: xs.clone(),
        };
        (t, curve)
    });
    Ok((xs, target))
}

/// N for the successive refinements of a sampling job: the first small enough to show
/// within about ten milliseconds (about 4·10⁵ candidates), then ×8 up to `n`.
pub fn refinement_stages(m: u64, n: u64) -> Vec<u64> {
    let first = (400_000 / m.max(1)).max(256).min(n.max(1));
    let mut stages = vec![first];
    let mut s = first;
    while s < n {
        s = (s.saturating_mul(8)).min(n);
        stages.push(s);
    }
    stages
}

fn run_distribution(
    problem: &Problem,
    config: &SampleConfig,
    kde_opts: Option<KdeOptions>,
    sink: &Sink,
) -> Result<(), CoreError> {
    let (a, b) = (problem.domain.a(), problem.domain.b());
    let mut base_warnings = Vec::new();
    let (xs, target_fn) = target_curve(problem, &mut base_warnings)?;
    let target_bins = target_fn
        .as_ref()
        .map(|(t, _)| t.bin_averages(a, b, config.bins));
    let target = target_fn.as_ref().map(|(_, c)| c.clone());
    let proposal = Curve {
        ys: xs.iter().map(|&x| problem.proposal.pdf(x)).collect(),
        xs: xs.clone(),
    };
    let integrand = match &target_fn {
        Some((t, _)) if problem.integrand.text() != problem.target.text() => {
            let z = t.integral();
            Some(Curve {
                ys: xs
                    .iter()
                    .map(|&x| {
                        let v = problem.integrand.eval(x) / z;
                        if v.is_finite() { v } else { 0.0 }
                    })
                    .collect(),
                xs: xs.clone(),
            })
        }
        _ => None,
    };
    // Probing the support costs a few milliseconds: done after the first picture.
    let mut warnings: Vec<Warning> = base_warnings.clone();
    let mut exact: Option<(Curve, Vec<f64>)> = None;
    let mut exact_tried = false;
    let stages = refinement_stages(config.m, config.n);
    let last = stages.len() - 1;
    let started = Instant::now();
    for (i, &n) in stages.iter().enumerate() {
        sink.check()?;
        let cfg = SampleConfig { n, ..*config };
        let is_last = i == last;
        // Within the last (long) stage, send partial results as chunks complete.
        let mut last_sent = Instant::now();
        let send = |r: &SampleResult,
                    exact: &Option<(Curve, Vec<f64>)>,
                    done: bool,
                    warnings: &Vec<Warning>| {
            let k = kde_opts.map(|o| kde(&r.fine, &r.moments, r.n_done, &o));
            let density = r.density();
            let tv_histogram = target_bins
                .as_ref()
                .map(|tb| total_variation(&density, tb, r.hist.width()));
            let mut all = warnings.clone();
            for w in r.warnings() {
                push_unique(&mut all, w);
            }
            let out = DistributionOutput {
                sample: r.clone(),
                exact: exact.as_ref().map(|e| e.0.clone()),
                exact_bins: exact.as_ref().map(|e| e.1.clone()),
                tv_exact: exact
                    .as_ref()
                    .zip(target_bins.as_ref())
                    .map(|(e, tb)| total_variation(&e.1, tb, r.hist.width())),
                target: target.clone(),
                target_bins: target_bins.clone(),
                proposal: proposal.clone(),
                integrand: integrand.clone(),
                kde: k,
                tv_histogram,
            };
            let progress = if is_last {
                0.2 + 0.8 * r.n_done as f32 / config.n as f32
            } else {
                0.2 * (i + 1) as f32 / stages.len() as f32
            };
            let elapsed = started.elapsed().as_secs_f64().max(1e-9);
            sink.send(
                Output::Distribution(Box::new(out)),
                progress.min(1.0),
                done,
                Stats {
                    samples: r.n_done,
                    rate: r.n_done as f64 / elapsed,
                    nulls: r.null_samples,
                    warnings: all,
                },
            );
        };
        let r = sample(problem, &cfg, sink.control, |partial| {
            if is_last && partial.n_done < n && last_sent.elapsed().as_secs_f64() > 0.05 {
                send(partial, &exact, false, &warnings);
                last_sent = Instant::now();
            }
        })?;
        if !exact_tried {
            // The first picture goes out before the exact density (up to tens of ms).
            send(&r, &exact, false, &warnings);
            sink.check()?;
            for w in support_warnings_for(&problem.integral_problem(), Estimator::Ris) {
                push_unique(&mut warnings, w);
            }
            exact_tried = true;
            // The outputs drawn so far show where g > 0: the quadrature refines towards them.
            let e = or_unresolved(
                ExactDensity::with_hints(
                    &problem.target,
                    &problem.proposal,
                    config.m,
                    sink.control,
                    &r.hints,
                ),
                &mut warnings,
            )?;
            exact = e.map(|e| {
                let curve = Curve {
                    ys: e.eval_many(&xs),
                    xs: xs.clone(),
                };
                (curve, e.bin_averages(a, b, config.bins))
            });
        }
        send(&r, &exact, is_last, &warnings);
    }
    Ok(())
}

fn run_figure(
    problem: &Problem,
    m_values: &[u64],
    n: u64,
    seed: u64,
    bins: usize,
    kde_opts: &KdeOptions,
    sink: &Sink,
) -> Result<(), CoreError> {
    let mut warnings = Vec::new();
    let (xs, target) = target_curve(problem, &mut warnings)?;
    let target = target.map(|(_, c)| c);
    let mut curves: Vec<FigureCurve> = Vec::new();
    for &m in m_values {
        sink.check()?;
        let e = or_unresolved(
            ExactDensity::new_cancellable(&problem.target, &problem.proposal, m, sink.control),
            &mut warnings,
        )?;
        curves.push(FigureCurve {
            m,
            exact: e.map(|e| Curve {
                ys: e.eval_many(&xs),
                xs: xs.clone(),
            }),
            histogram: None,
            kde: None,
        });
    }
    let send = |curves: &Vec<FigureCurve>, progress: f32, done: bool, samples: u64| {
        sink.send(
            Output::Figure(Box::new(FigureOutput {
                curves: curves.clone(),
                target: target.clone(),
                n,
            })),
            progress,
            done,
            Stats {
                samples,
                warnings: warnings.clone(),
                ..Stats::default()
            },
        );
    };
    if n == 0 {
        // Exact curves only: nothing to sample.
        send(&curves, 1.0, true, 0);
        return Ok(());
    }
    send(&curves, 0.1, false, 0);
    let mut samples = 0;
    let total = curves.len().max(1);
    for i in 0..curves.len() {
        let cfg = SampleConfig {
            m: curves[i].m,
            n,
            seed,
            method: crate::core::sir::Method::Batch,
            bins,
        };
        let r = sample(problem, &cfg, sink.control, |_| {})?;
        samples += r.n_done;
        let dens = r.density();
        curves[i].histogram = Some(Curve {
            xs: (0..r.hist.bins()).map(|k| r.hist.center(k)).collect(),
            ys: dens,
        });
        curves[i].kde = Some(kde(&r.fine, &r.moments, r.n_done, kde_opts));
        let done = i + 1 == curves.len();
        send(
            &curves,
            0.1 + 0.9 * (i + 1) as f32 / total as f32,
            done,
            samples,
        );
    }
    if curves.is_empty() {
        send(&curves, 1.0, true, 0);
    }
    Ok(())
}

fn run_integrate(
    problem: &Problem,
    m: u64,
    n: u64,
    seed: u64,
    sink: &Sink,
) -> Result<(), CoreError> {
    let ip = problem.integral_problem();
    // N = 100, 316, 1000, 3162, … (half decades) up to n.
    let mut ns = Vec::new();
    let mut e = 2.0f64;
    while 10f64.powf(e) < n as f64 {
        ns.push(10f64.powf(e).round() as u64);
        e += 0.5;
    }
    ns.push(n.max(1));
    let mut series: Vec<Convergence> = Estimator::ALL
        .iter()
        .map(|&e| Convergence {
            estimator: e,
            steps: Vec::new(),
        })
        .collect();
    let mut warnings = Vec::new();
    for e in Estimator::ALL {
        for w in support_warnings_for(&ip, e) {
            push_unique(&mut warnings, w);
        }
    }
    let started = Instant::now();
    let mut samples = 0u64;
    let total = (ns.len() * series.len()) as f32;
    let mut done_steps = 0.0;
    for (si, &nn) in ns.iter().enumerate() {
        for s in series.iter_mut() {
            sink.check()?;
            let r = estimate(&ip, s.estimator, m, nn, seed, sink.control)?;
            samples += nn;
            s.steps.push(r);
            done_steps += 1.0;
        }
        let done = si + 1 == ns.len();
        sink.send(
            Output::Integrate(Box::new(IntegrateOutput {
                exact: problem.exact,
                m,
                series: series.clone(),
                warnings: warnings.clone(),
            })),
            done_steps / total,
            done,
            Stats {
                samples,
                rate: samples as f64 / started.elapsed().as_secs_f64().max(1e-9),
                nulls: series
                    .iter()
                    .filter_map(|s| s.steps.last())
                    .map(|e| e.null_samples)
                    .sum(),
                warnings: warnings.clone(),
            },
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::Presets;
    use crate::core::sir::Method;
    use std::time::Duration;

    fn problem() -> Problem {
        Presets::builtin()
            .unwrap()
            .get("egsr2005-fig1")
            .unwrap()
            .spec
            .build()
            .unwrap()
    }

    fn dist_job(m: u64, n: u64) -> Job {
        Job::Distribution {
            problem: problem(),
            config: SampleConfig {
                m,
                n,
                seed: 1,
                method: Method::Batch,
                bins: 32,
            },
            kde: Some(KdeOptions::default()),
        }
    }

    #[test]
    fn stages_grow_to_n() {
        assert_eq!(
            refinement_stages(1000, 1_000_000),
            vec![400, 3200, 25600, 204800, 1000000]
        );
        assert_eq!(refinement_stages(1, 100), vec![100]);
    }

    #[test]
    fn last_of_many_jobs_wins() {
        let mut w = Worker::new(Arc::new(|| {}));
        for i in 0..50 {
            w.submit(dist_job(1 + i, 200_000));
        }
        let results = w.wait(Duration::from_secs(60));
        let last = results.last().expect("a result");
        assert!(last.done);
        match &last.output {
            Output::Distribution(d) => {
                assert_eq!(d.sample.config.m, 50);
                assert_eq!(d.sample.n_done, 200_000);
                assert!(d.exact.is_some());
            }
            other => panic!("{other:?}"),
        }
        assert!(results.iter().all(|r| r.generation == w.generation()));
    }

    /// A job on `target` that the worker must turn into an error result, and then go on.
    fn fails_then_recovers(target: crate::core::Func, expect: &str) {
        let mut w = Worker::new(Arc::new(|| {}));
        let mut p = problem();
        p.target = target;
        w.submit(Job::Distribution {
            problem: p,
            config: SampleConfig {
                m: 4,
                n: 10_000,
                seed: 1,
                method: Method::Batch,
                bins: 8,
            },
            kde: None,
        });
        match w.wait(Duration::from_secs(30)).last().map(|r| &r.output) {
            Some(Output::Error(msg)) => assert!(msg.contains(expect), "{msg}"),
            other => panic!("{other:?}"),
        }
        w.submit(dist_job(2, 1000));
        let r = w.wait(Duration::from_secs(30));
        assert!(matches!(
            r.last().map(|r| &r.output),
            Some(Output::Distribution(_))
        ));
    }

    #[test]
    fn errors_are_results() {
        fails_then_recovers(
            crate::core::Func::from_fn("nan", |x| if x > 1.0 { f64::NAN } else { 1.0 }),
            "NaN",
        );
    }

    #[test]
    fn panics_become_errors() {
        fails_then_recovers(
            crate::core::Func::from_fn("boom", |_| panic!("boom")),
            "internal error",
        );
    }

    fn scene_job(methods: Vec<SceneMethod>, m: u64, spp: u64, equal_time: Option<f64>) -> Job {
        Job::Scene {
            scene: Box::new(crate::core::scene::Scene::builtin("many-lights").unwrap()),
            methods,
            m,
            spp,
            pixels: if equal_time.is_some() { 256 } else { 64 },
            seed: 3,
            equal_time,
        }
    }

    fn scene_outputs(results: &[JobResult]) -> Vec<&SceneOutput> {
        results
            .iter()
            .map(|r| match &r.output {
                Output::Scene(s) => s.as_ref(),
                other => panic!("{other:?}"),
            })
            .collect()
    }

    #[test]
    fn scene_job_finishes_in_method_order() {
        use crate::core::scene::{SceneImage, mse};
        let mut w = Worker::new(Arc::new(|| {}));
        let methods = vec![SceneMethod::Ris, SceneMethod::Is, SceneMethod::StreamingRis];
        w.submit(scene_job(methods.clone(), 4, 16, None));
        let results = w.wait(Duration::from_secs(60));
        assert!(results.last().is_some_and(|r| r.done));
        assert!(results.iter().filter(|r| r.done).count() == 1);
        let outs = scene_outputs(&results);
        // Passes of 1, 1, 2, 4, 8 spp for each of 3 methods.
        assert_eq!(outs.len(), 15);
        assert_eq!(outs[0].runs.len(), 1);
        let last = outs[outs.len() - 1];
        assert_eq!(last.reference.len(), 64);
        let got: Vec<SceneMethod> = last.runs.iter().map(|r| r.method).collect();
        assert_eq!(got, methods);
        for run in &last.runs {
            assert_eq!(run.spp, 16);
            assert_eq!(run.m, if run.method == SceneMethod::Is { 1 } else { 4 });
            assert_eq!(run.curve.len(), 5);
            assert_eq!(run.curve.last().map(|c| c.1), Some(run.mse));
            assert!(run.curve.windows(2).all(|c| c[0].0 <= c[1].0));
            assert!(run.shadow_tests > 0 && run.shadow_tests <= 16 * 64);
            let img = SceneImage {
                scene: last.scene.name.clone(),
                method: run.method,
                m: run.m,
                spp: run.spp,
                radiance: run.radiance.clone(),
                std_error: run.std_error.clone(),
                variance: Vec::new(),
                shadow_rays: run.shadow_tests,
                occluder_tests: 0,
                candidates: 0,
                null_samples: 0,
                seconds: run.seconds,
            };
            let want = mse(&img, &last.reference).unwrap();
            assert!(
                (run.mse - want).abs() <= 1e-12 * want,
                "{} vs {want}",
                run.mse
            );
            assert!((run.efficiency - 1.0 / (want * run.seconds)).abs() <= 1e-9 * run.efficiency);
            assert!(run.std_error.iter().all(|s| s.is_finite() && *s >= 0.0));
        }
        // Progress grows to 1.
        assert!(results.windows(2).all(|r| r[0].progress <= r[1].progress));
        assert_eq!(results.last().map(|r| r.progress), Some(1.0));
    }

    #[test]
    fn scene_job_ris_with_one_candidate_is_is() {
        let mut w = Worker::new(Arc::new(|| {}));
        w.submit(scene_job(
            vec![SceneMethod::Is, SceneMethod::Ris],
            1,
            8,
            None,
        ));
        let results = w.wait(Duration::from_secs(60));
        let outs = scene_outputs(&results);
        let last = outs[outs.len() - 1];
        assert_eq!(last.runs[0].radiance, last.runs[1].radiance);
        assert_eq!(last.runs[0].std_error, last.runs[1].std_error);
        assert_eq!(last.runs[0].shadow_tests, last.runs[1].shadow_tests);
    }

    #[test]
    fn scene_job_equal_time_and_first_result_soon() {
        let mut w = Worker::new(Arc::new(|| {}));
        w.submit(scene_job(
            vec![SceneMethod::Is, SceneMethod::Ris],
            8,
            1,
            Some(0.15),
        ));
        let results = w.wait(Duration::from_secs(60));
        assert!(results.last().is_some_and(|r| r.done));
        // 256 pixels: the first pass (1 spp of IS) and the reference take milliseconds.
        println!("first scene result after {:.4} s", results[0].elapsed);
        assert!(results[0].elapsed < 1.0, "{}", results[0].elapsed);
        let outs = scene_outputs(&results);
        let last = outs[outs.len() - 1];
        assert_eq!(last.runs.len(), 2);
        for run in &last.runs {
            assert!(run.spp > 1, "{}: {}", run.method, run.spp);
            assert!(run.seconds < 0.5, "{}: {}", run.method, run.seconds);
            assert!(run.curve.len() >= 2);
            assert!(run.curve.iter().all(|c| c.0 <= run.seconds && c.1 > 0.0));
        }
        // A change of M reuses the cached reference: the first pass shows at once.
        w.submit(scene_job(vec![SceneMethod::Ris], 16, 1, Some(0.05)));
        let again = w.wait(Duration::from_secs(60));
        println!(
            "first result of the next job after {:.4} s",
            again[0].elapsed
        );
        assert!(again[0].elapsed < 0.5, "{}", again[0].elapsed);
    }

    #[test]
    fn scene_job_is_cancelled_and_bad_input_is_an_error() {
        let mut w = Worker::new(Arc::new(|| {}));
        w.submit(scene_job(vec![SceneMethod::Ris], 64, 1 << 20, None));
        std::thread::sleep(Duration::from_millis(50));
        w.cancel();
        // The next job runs only once the long one (minutes) has stopped.
        let t = Instant::now();
        w.submit(scene_job(vec![SceneMethod::Ris], 0, 4, None));
        let r = w.wait(Duration::from_secs(20));
        assert!(t.elapsed() < Duration::from_secs(5), "{:?}", t.elapsed());
        match r.last().map(|r| &r.output) {
            Some(Output::Error(msg)) => assert!(msg.contains("M"), "{msg}"),
            other => panic!("{other:?}"),
        }
        assert!(!w.is_busy());
        w.submit(scene_job(vec![SceneMethod::Is], 1, 4, Some(-1.0)));
        match w.wait(Duration::from_secs(20)).last().map(|r| &r.output) {
            Some(Output::Error(msg)) => assert!(msg.contains("time budget"), "{msg}"),
            other => panic!("{other:?}"),
        }
    }
}
