//! The only bridge between the views and the core: jobs in, progressive results out.
//!
//! The app submits a [`Job`] with [`Worker::submit`]; the previous job is cancelled at once
//! (its [`Control`] is checked inside chunks) and the new one runs on the rayon pool,
//! sending partial results as it refines. Results carry the generation of their job;
//! [`Worker::poll`] drops those of stale generations. A panic inside a job becomes an
//! error result; the worker keeps running. What jobs are made from — scenes, receiver
//! problems, exact references — is built here, off the UI thread, and kept for the next
//! job ([`sources`]). One file per kind of job, each a [`JobKind`] (its parameters and its
//! run) with its result type, which the view that asked takes with [`Output::take`]:
//! [`distribution`], [`figure`], [`integrate`], [`tradeoff`], [`scene`], [`play`]. The
//! worker names no kind: a new one touches its own file and this list of modules.

pub mod distribution;
pub mod figure;
pub mod integrate;
pub mod job;
pub mod play;
pub mod scene;
pub mod sources;
pub mod tradeoff;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender, channel};
use std::thread::JoinHandle;
use std::time::Instant;

use crate::core::CoreError;
use crate::core::parallel::Control;
use crate::core::warning::Warning;

pub use crate::core::density::Curve;
pub use distribution::{DistributionJob, DistributionOutput, refinement_stages};
pub use figure::{FigureCurve, FigureJob, FigureOutput};
pub use integrate::{Convergence, IntegrateJob, IntegrateOutput};
pub use job::{BuildProblem, Job, JobContext, JobError, JobKind, JobResult, Output};
pub use play::{FrameRequest, PlayClock, PlayFrame, PlayJob, PlayMethod};
pub use scene::{SceneJob, SceneOutput, SceneRun};
use sources::Sources;
pub use sources::{ProblemSource, SceneSource};
pub use tradeoff::TradeoffJob;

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

    /// The candidates the running job has drawn so far, its outputs being of `m` candidates
    /// each ([`Control::candidates`]: read live, also inside one huge output); None when no
    /// job runs.
    pub fn candidates(&self, m: u64) -> Option<u64> {
        self.current
            .as_ref()
            .filter(|_| self.busy)
            .map(|c| c.candidates(m))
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
    let mut sources = Sources::default();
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
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            env.job.run(&mut JobContext {
                sink: &sink,
                sources: &mut sources,
            })
        }));
        let failure = match outcome {
            Ok(Ok(())) => None,
            Ok(Err(e)) if e.is_cancelled() => None,
            Ok(Err(e)) => Some(e),
            Err(panic) => Some(JobError::Panic {
                job: env.job.label(),
                message: panic
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| panic.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "panic".into()),
            }),
        };
        if let Some(error) = failure {
            sink.send(Output::Error(error), 1.0, true, Stats::default());
        }
    }
}

/// What a result tells the status bar besides its output.
#[derive(Debug, Default, Clone)]
pub struct Stats {
    pub samples: u64,
    pub samples_per_second: f64,
    pub nulls: u64,
    pub warnings: Vec<Warning>,
}

/// Where a running job sends its results.
pub struct Sink<'a> {
    generation: u64,
    results: &'a Sender<JobResult>,
    notify: &'a Arc<dyn Fn() + Send + Sync>,
    pub control: &'a Control,
    submitted: Instant,
}

impl Sink<'_> {
    /// Sends a (partial or final) result.
    pub fn send(&self, output: Output, progress: f32, done: bool, stats: Stats) {
        let _ = self.results.send(JobResult {
            generation: self.generation,
            output,
            progress,
            done,
            samples: stats.samples,
            samples_per_second: stats.samples_per_second,
            null_samples: stats.nulls,
            warnings: stats.warnings,
            elapsed: self.submitted.elapsed().as_secs_f64(),
        });
        (self.notify)();
    }

    /// `Err(Cancelled)` once the job is cancelled.
    pub fn check(&self) -> Result<(), CoreError> {
        if self.control.is_cancelled() {
            Err(CoreError::Cancelled)
        } else {
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::density::kde::KdeOptions;
    use crate::core::sample::SampleConfig;
    use crate::core::scene::SceneMethod;
    use crate::core::sir::Method;
    use crate::core::{Presets, Problem};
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

    fn built(p: Problem) -> ProblemSource {
        ProblemSource::Built(Arc::new(p))
    }

    fn dist_job(m: u64, n: u64) -> Job {
        Job::new(DistributionJob {
            problem: built(problem()),
            config: SampleConfig {
                m,
                n,
                seed: 1,
                method: Method::Batch,
                bins: 32,
            },
            kde: Some(KdeOptions::default()),
        })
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
        let d = (last.output.get::<DistributionOutput>())
            .unwrap_or_else(|| panic!("{:?}", last.output));
        assert_eq!(d.sample.config.m, 50);
        assert_eq!(d.sample.n_done, 200_000);
        assert!(d.exact.is_some());
        assert!(results.iter().all(|r| r.generation == w.generation()));
    }

    /// A job on `target` that the worker must turn into an error result, and then go on.
    fn fails_then_recovers(target: crate::core::Func, expect: &str) {
        let mut w = Worker::new(Arc::new(|| {}));
        let mut p = problem();
        p.target = target;
        w.submit(Job::new(DistributionJob {
            problem: built(p),
            config: SampleConfig {
                m: 4,
                n: 10_000,
                seed: 1,
                method: Method::Batch,
                bins: 8,
            },
            kde: None,
        }));
        match w.wait(Duration::from_secs(30)).last().map(|r| &r.output) {
            Some(Output::Error(e)) => assert!(e.to_string().contains(expect), "{e}"),
            other => panic!("{other:?}"),
        }
        w.submit(dist_job(2, 1000));
        let r = w.wait(Duration::from_secs(30));
        assert!(
            r.last()
                .is_some_and(|r| r.output.get::<DistributionOutput>().is_some())
        );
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

    /// A proposal that is a spike far narrower than Figure 1's grid: its exact curves are
    /// flat zero on the grid, and the figure says why (p = 0 where g > 0), as the
    /// Distribution view does. Without the support check the warnings are empty.
    #[test]
    fn figure_jobs_warn_of_support_gaps() {
        let mut p = problem();
        p.proposal = crate::core::Proposal::parse("gauss:0.5,1e-8", p.domain).unwrap();
        let mut w = Worker::new(Arc::new(|| {}));
        w.submit(Job::new(FigureJob {
            problem: built(p),
            m_values: vec![1, 2],
            n: 0,
            seed: 1,
            bins: 32,
            kde: KdeOptions::default(),
        }));
        let results = w.wait(Duration::from_secs(60));
        let last = results.last().expect("a result");
        assert!(last.done, "{:?}", last.output);
        assert!(
            last.warnings
                .iter()
                .any(|w| matches!(w, crate::core::warning::Warning::SupportGap { .. })),
            "{:?}",
            last.warnings
        );
    }

    fn scene_job(methods: Vec<SceneMethod>, m: u64, spp: u64, equal_time: Option<f64>) -> SceneJob {
        SceneJob {
            scene: SceneSource::Named("many-lights".into()),
            methods,
            settings: crate::core::scene::MethodSettings::with_m(m),
            spp,
            pixels: if equal_time.is_some() { 256 } else { 64 },
            seed: 3,
            equal_time,
            runs: 1,
        }
    }

    /// The renderings among `results` (the loaded scene comes first).
    fn scene_outputs(results: &[JobResult]) -> Vec<&SceneOutput> {
        assert!(matches!(results[0].output, Output::Scene(_)));
        results[1..]
            .iter()
            .map(|r| (r.output.get::<SceneOutput>()).unwrap_or_else(|| panic!("{:?}", r.output)))
            .collect()
    }

    #[test]
    fn scene_job_finishes_in_method_order() {
        use crate::core::scene::mse;
        let mut w = Worker::new(Arc::new(|| {}));
        let methods = vec![SceneMethod::Ris, SceneMethod::Is, SceneMethod::StreamingRis];
        w.submit(Job::new(scene_job(methods.clone(), 4, 16, None)));
        let results = w.wait(Duration::from_secs(60));
        assert!(results.last().is_some_and(|r| r.done));
        assert!(results.iter().filter(|r| r.done).count() == 1);
        let outs = scene_outputs(&results);
        // Passes of 1, 1, 2, 4, 8 spp for each of 3 methods.
        assert_eq!(outs.len(), 15);
        assert_eq!(outs[0].runs.len(), 1);
        let last = outs[outs.len() - 1];
        assert_eq!(last.reference.len(), 64);
        let got: Vec<SceneMethod> = last.runs.iter().map(|r| r.scored.image.method).collect();
        assert_eq!(got, methods);
        for run in &last.runs {
            assert_eq!(run.scored.image.spp, 16);
            assert_eq!(
                run.scored.image.m,
                if run.scored.image.method == SceneMethod::Is {
                    1
                } else {
                    4
                }
            );
            assert_eq!(run.curve.len(), 5);
            assert_eq!(run.curve.last().map(|c| c.1), Some(run.scored.mse));
            assert!(run.curve.windows(2).all(|c| c[0].0 <= c[1].0));
            assert!(run.scored.image.shadow_tests > 0 && run.scored.image.shadow_tests <= 16 * 64);
            let want = mse(&run.scored.image.radiance, &last.reference).unwrap();
            assert!(
                (run.scored.mse - want).abs() <= 1e-12 * want,
                "{} vs {want}",
                run.scored.mse
            );
            let eff = run.scored.efficiency.unwrap();
            assert!((eff - 1.0 / (want * run.scored.image.seconds)).abs() <= 1e-9 * eff);
            assert!(
                run.scored
                    .image
                    .std_error
                    .iter()
                    .all(|s| s.is_finite() && *s >= 0.0)
            );
        }
        // Progress grows to 1.
        assert!(results.windows(2).all(|r| r[0].progress <= r[1].progress));
        assert_eq!(results.last().map(|r| r.progress), Some(1.0));
    }

    /// ReSTIR among the methods, three runs each: every method's score is over three
    /// images, run 0 is the job's seed (the same image as a one-run job), and the signed
    /// error strip is the runs' mean error.
    #[test]
    fn scene_job_with_restir_and_runs() {
        let mut w = Worker::new(Arc::new(|| {}));
        let methods = vec![SceneMethod::Is, SceneMethod::Restir];
        let mut job = scene_job(methods.clone(), 4, 8, None);
        job.runs = 3;
        w.submit(Job::new(job));
        let results = w.wait(Duration::from_secs(60));
        let last = *scene_outputs(&results).last().unwrap();
        assert_eq!(last.settings.reuse, crate::core::scene::Reuse::default());
        w.submit(Job::new(scene_job(methods, 4, 8, None)));
        let one = w.wait(Duration::from_secs(60));
        let one = *scene_outputs(&one).last().unwrap();
        for (run, single) in last.runs.iter().zip(&one.runs) {
            assert_eq!(run.scored.runs, 3);
            assert!(run.scored.bias_se.is_some());
            assert_eq!(run.scored.image.radiance, single.scored.image.radiance);
            let mean: f64 = run.signed_error.iter().sum::<f64>() / run.signed_error.len() as f64;
            assert!((mean - run.scored.bias).abs() <= 1e-9 * (1.0 + run.scored.bias.abs()));
        }
        assert_eq!(last.runs[1].scored.image.method, SceneMethod::Restir);
    }

    #[test]
    fn scene_job_ris_with_one_candidate_is_is() {
        let mut w = Worker::new(Arc::new(|| {}));
        w.submit(Job::new(scene_job(
            vec![SceneMethod::Is, SceneMethod::Ris],
            1,
            8,
            None,
        )));
        let results = w.wait(Duration::from_secs(60));
        let outs = scene_outputs(&results);
        let last = outs[outs.len() - 1];
        assert_eq!(
            last.runs[0].scored.image.radiance,
            last.runs[1].scored.image.radiance
        );
        assert_eq!(
            last.runs[0].scored.image.std_error,
            last.runs[1].scored.image.std_error
        );
        assert_eq!(
            last.runs[0].scored.image.shadow_tests,
            last.runs[1].scored.image.shadow_tests
        );
    }

    /// Equal time, and the first rendering early: what is asserted is the work done before
    /// each result (counts), never how many seconds it took (that is `ris-lab bench`'s).
    #[test]
    fn scene_job_equal_time_and_first_result_soon() {
        let mut w = Worker::new(Arc::new(|| {}));
        w.submit(Job::new(scene_job(
            vec![SceneMethod::Is, SceneMethod::Ris],
            8,
            1,
            Some(0.15),
        )));
        let results = w.wait(Duration::from_secs(60));
        assert!(results.last().is_some_and(|r| r.done));
        println!("first scene result after {:.4} s", results[0].elapsed);
        let outs = scene_outputs(&results);
        // The first rendering is sent after one pass of one sample per pixel of the first
        // method, before any other method has run: the earliest result there can be.
        assert_eq!(
            outs[0].runs.len(),
            1,
            "first rendering: {} runs",
            outs[0].runs.len()
        );
        assert_eq!(outs[0].runs[0].scored.image.method, SceneMethod::Is);
        assert_eq!(outs[0].runs[0].scored.image.spp, 1);
        assert!(!results[1].done);
        let last = outs[outs.len() - 1];
        assert_eq!(last.runs.len(), 2);
        for run in &last.runs {
            assert!(
                run.scored.image.spp > 1,
                "{}: {}",
                run.scored.image.method,
                run.scored.image.spp
            );
            assert!(run.curve.len() >= 2);
            assert!(
                run.curve
                    .iter()
                    .all(|c| c.0 <= run.scored.image.seconds && c.1 > 0.0)
            );
        }
        // A change of M reuses the cached reference (the same allocation, not a recomputed
        // copy), so the next job's first rendering needs only its own first pass.
        w.submit(Job::new(scene_job(
            vec![SceneMethod::Ris],
            16,
            1,
            Some(0.05),
        )));
        let again = w.wait(Duration::from_secs(60));
        println!(
            "first result of the next job after {:.4} s",
            again[0].elapsed
        );
        let next = scene_outputs(&again);
        assert!(
            Arc::ptr_eq(&next[0].reference, &last.reference),
            "the reference was computed again"
        );
        assert_eq!(next[0].runs[0].scored.image.spp, 1);
    }

    /// A method whose settings are refused fails alone, named with the core's error; the
    /// others render to the end. With no method left the job fails, naming the method.
    #[test]
    fn a_failed_scene_method_leaves_the_others() {
        let mut w = Worker::new(Arc::new(|| {}));
        // M = 0: refused for RIS, while IS draws one candidate whatever M says.
        w.submit(Job::new(scene_job(
            vec![SceneMethod::Is, SceneMethod::Ris],
            0,
            4,
            None,
        )));
        let results = w.wait(Duration::from_secs(60));
        assert!(results.last().is_some_and(|r| r.done));
        let last = *scene_outputs(&results).last().unwrap();
        assert_eq!(last.runs.len(), 1);
        assert_eq!(last.runs[0].scored.image.method, SceneMethod::Is);
        assert_eq!(last.runs[0].scored.image.spp, 4);
        assert!(
            matches!(
                &last.failed[..],
                [(SceneMethod::Ris, CoreError::OutOfRange { name, .. })] if name == "M"
            ),
            "{:?}",
            last.failed
        );
        w.submit(Job::new(scene_job(vec![SceneMethod::Ris], 0, 4, None)));
        match w.wait(Duration::from_secs(60)).last().map(|r| &r.output) {
            Some(Output::Error(JobError::Method {
                method: SceneMethod::Ris,
                error: CoreError::OutOfRange { .. },
            })) => {}
            other => panic!("{other:?}"),
        }
        // A scene that does not load is the scene's failure.
        let mut job = scene_job(vec![SceneMethod::Is], 1, 4, None);
        job.scene = SceneSource::Named("no-such-scene".into());
        w.submit(Job::new(job));
        match w.wait(Duration::from_secs(20)).last().map(|r| &r.output) {
            Some(Output::Error(JobError::Scene(_))) => {}
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn scene_job_is_cancelled_and_bad_input_is_an_error() {
        let mut w = Worker::new(Arc::new(|| {}));
        w.submit(Job::new(scene_job(
            vec![SceneMethod::Ris],
            64,
            1 << 20,
            None,
        )));
        std::thread::sleep(Duration::from_millis(50));
        w.cancel();
        // The next job runs only once the long one (M = 64 at 2²⁰ spp: hours) has stopped,
        // so its answer arriving at all shows the cancellation (the wait is a hang guard).
        w.submit(Job::new(scene_job(vec![SceneMethod::Ris], 0, 4, None)));
        let r = w.wait(Duration::from_secs(60));
        match r.last().map(|r| &r.output) {
            Some(Output::Error(e @ JobError::Method { .. })) => {
                assert!(e.to_string().contains("M"), "{e}")
            }
            other => panic!("{other:?}"),
        }
        assert!(!w.is_busy());
        w.submit(Job::new(scene_job(vec![SceneMethod::Is], 1, 4, Some(-1.0))));
        match w.wait(Duration::from_secs(20)).last().map(|r| &r.output) {
            Some(Output::Error(e @ JobError::Run(_))) => {
                assert!(e.to_string().contains("time budget"), "{e}")
            }
            other => panic!("{other:?}"),
        }
    }
}
