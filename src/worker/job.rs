//! What the worker is asked to do and what it answers: jobs of any kind (each kind in a file
//! of its own) whose equality is the key the app compares (a job is submitted again only
//! when it differs), and results.

use std::any::Any;
use std::sync::Arc;

use crate::core::scene::{Scene, SceneMethod};
use crate::core::warning::Warning;
use crate::core::{CoreError, Problem};

use super::sources::{ProblemSource, Sources};
use super::{Sink, Stats};

/// One kind of job, written in its own file (`worker/NAME.rs`): the struct that implements
/// this holds the job's parameters, and `run` does the work. The worker knows no kind by
/// name: it runs whatever [`Job`] it is given.
pub trait JobKind: std::fmt::Debug + Send + 'static {
    /// A short name for the status bar and for internal errors.
    fn label(&self) -> &'static str;
    /// The candidates per output and in all of a job whose work is one run of outputs (a
    /// distribution: M and M·N), whose progress is then counted in candidates.
    fn candidates(&self) -> Option<(u64, u64)> {
        None
    }
    /// Does the work, sending (partial and final) results through `cx.sink`.
    fn run(&self, cx: &mut JobContext<'_, '_>) -> Result<(), JobError>;
}

/// What a job runs with: where its results go and what the worker keeps between jobs.
pub struct JobContext<'s, 'k> {
    pub sink: &'s Sink<'k>,
    pub sources: &'s mut Sources,
}

impl JobContext<'_, '_> {
    /// The problem `p` names, built off the UI thread (or kept from an earlier job). A
    /// receiver point's problem is sent to the app with its scene first, as soon as built.
    pub fn problem(&mut self, p: &ProblemSource) -> Result<Arc<Problem>, JobError> {
        if let ProblemSource::ScenePoint { scene, .. } = p {
            let scene = self.sources.scene(scene).map_err(JobError::Scene)?;
            self.sink
                .send(Output::Scene(scene), 0.0, false, Stats::default());
        }
        let mut fresh = false;
        let built = self
            .sources
            .problem(p, &mut fresh, self.sink.control)
            .map_err(JobError::Problem)?;
        if fresh {
            self.sink
                .send(Output::Problem(built.clone()), 0.0, false, Stats::default());
        }
        Ok(built)
    }
}

/// A job kind as the worker holds it: comparable and clonable without knowing its type.
trait AnyJob: JobKind {
    fn as_any(&self) -> &dyn Any;
    fn eq_any(&self, other: &dyn Any) -> bool;
    fn clone_box(&self) -> Box<dyn AnyJob>;
}

impl<T: JobKind + Clone + PartialEq> AnyJob for T {
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn eq_any(&self, other: &dyn Any) -> bool {
        other.downcast_ref::<T>() == Some(self)
    }
    fn clone_box(&self) -> Box<dyn AnyJob> {
        Box::new(self.clone())
    }
}

/// A unit of work for the worker: any [`JobKind`]. Equal jobs give equal results (up to
/// timing): the app submits a job only when it differs from the last one (jobs of
/// different kinds are never equal).
pub struct Job(Box<dyn AnyJob>);

impl Job {
    pub fn new(kind: impl JobKind + Clone + PartialEq) -> Job {
        Job(Box::new(kind))
    }

    /// See [`JobKind::candidates`].
    pub fn candidates(&self) -> Option<(u64, u64)> {
        self.0.candidates()
    }

    /// See [`JobKind::label`].
    pub fn label(&self) -> &'static str {
        self.0.label()
    }

    pub(super) fn run(&self, cx: &mut JobContext<'_, '_>) -> Result<(), JobError> {
        self.0.run(cx)
    }
}

impl Clone for Job {
    fn clone(&self) -> Job {
        Job(self.0.clone_box())
    }
}

impl PartialEq for Job {
    fn eq(&self, other: &Job) -> bool {
        self.0.eq_any(other.0.as_any())
    }
}

impl std::fmt::Debug for Job {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

/// Build a problem (the explainer draws on the UI thread from it); its result is the
/// problem.
#[derive(Debug, Clone, PartialEq)]
pub struct BuildProblem(pub ProblemSource);

impl JobKind for BuildProblem {
    fn label(&self) -> &'static str {
        "problem"
    }
    fn run(&self, cx: &mut JobContext<'_, '_>) -> Result<(), JobError> {
        let built = cx.problem(&self.0)?;
        cx.sink
            .send(Output::Problem(built), 1.0, true, Stats::default());
        Ok(())
    }
}

/// The payload of a result.
pub enum Output {
    /// The problem of a job, built (sent first by jobs whose problem the worker built).
    Problem(Arc<Problem>),
    /// The scene of a scene job, loaded (sent first).
    Scene(Arc<Scene>),
    /// The job failed; the error names the part that failed.
    Error(JobError),
    /// A job kind's own result (its file defines the type; the view that asked for the
    /// job takes it with [`Output::take`]).
    Of(Box<dyn Any + Send>),
}

impl Output {
    /// A job kind's own result.
    pub fn of<T: Any + Send>(result: T) -> Output {
        Output::Of(Box::new(result))
    }

    /// The result, if it is a `T`; the output as it was otherwise.
    pub fn take<T: Any>(self) -> Result<Box<T>, Output> {
        match self {
            Output::Of(any) => any.downcast::<T>().map_err(Output::Of),
            other => Err(other),
        }
    }

    /// The result, if it is a `T`.
    pub fn get<T: Any>(&self) -> Option<&T> {
        match self {
            Output::Of(any) => any.downcast_ref::<T>(),
            _ => None,
        }
    }
}

impl std::fmt::Debug for Output {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Output::Problem(p) => f.debug_tuple("Problem").field(p).finish(),
            Output::Scene(s) => f.debug_tuple("Scene").field(&s.name).finish(),
            Output::Error(e) => f.debug_tuple("Error").field(e).finish(),
            Output::Of(_) => f.write_str("Of(..)"),
        }
    }
}

/// Why a job failed: the part that failed and the core's error. A scene method that fails
/// is not a failed job while other methods render ([`SceneOutput::failed`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum JobError {
    /// The job's problem (a receiver point's) could not be built.
    #[error("{0}")]
    Problem(CoreError),
    /// The scene could not be loaded or prepared.
    #[error("{0}")]
    Scene(CoreError),
    /// The scene's exact reference could not be computed.
    #[error("the exact reference: {0}")]
    Reference(CoreError),
    /// A scene method could not render (the job's only one, or every one failed).
    #[error("{method}: {error}")]
    Method {
        method: SceneMethod,
        error: CoreError,
    },
    /// The job's settings or its own computation.
    #[error("{0}")]
    Run(#[from] CoreError),
    /// A panic inside the job (a bug); the worker goes on.
    #[error("internal error in the {job} job: {message}")]
    Panic { job: &'static str, message: String },
}

impl JobError {
    /// The core's error, if the failure was one.
    pub fn core(&self) -> Option<&CoreError> {
        match self {
            JobError::Problem(e)
            | JobError::Scene(e)
            | JobError::Reference(e)
            | JobError::Run(e) => Some(e),
            JobError::Method { error, .. } => Some(error),
            JobError::Panic { .. } => None,
        }
    }

    /// Whether the job was cancelled (not a failure: a newer job replaced it).
    pub fn is_cancelled(&self) -> bool {
        matches!(self.core(), Some(CoreError::Cancelled))
    }
}

/// A (partial or final) result.
#[derive(Debug)]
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
