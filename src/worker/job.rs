//! What the worker is asked to do and what it answers: typed jobs whose equality is the
//! key the app compares (a job is submitted again only when it differs), and results.

use std::sync::Arc;

use crate::core::density::kde::KdeOptions;
use crate::core::sample::SampleConfig;
use crate::core::scene::{MethodSettings, Scene, SceneMethod};
use crate::core::tradeoff::{Tradeoff, TradeoffConfig};
use crate::core::warning::Warning;
use crate::core::{CoreError, Problem};

use super::distribution::DistributionOutput;
use super::figure::FigureOutput;
use super::integrate::IntegrateOutput;
use super::play::{PlayClock, PlayFrame};
use super::scene::SceneOutput;
use super::sources::{ProblemSource, SceneSource};

/// A unit of work for the worker. Equal jobs give equal results (up to timing): the app
/// submits a job only when it differs from the last one.
#[derive(Debug, Clone, PartialEq)]
pub enum Job {
    /// Build a problem (the explainer draws on the UI thread from it).
    Problem(ProblemSource),
    /// Resample N outputs at one M: histogram, exact density, target, KDE.
    Distribution {
        problem: ProblemSource,
        config: SampleConfig,
        /// The kernel density estimate, when shown.
        kde: Option<KdeOptions>,
    },
    /// Several M side by side (the EGSR 2005 Figure 1 view).
    Figure {
        problem: ProblemSource,
        m_values: Vec<u64>,
        /// Samples per M for the histogram and KDE curves (0: exact curves only).
        n: u64,
        seed: u64,
        bins: usize,
        kde: KdeOptions,
    },
    /// Every estimator at N = 10², 10³, … up to `n`.
    Integrate {
        problem: ProblemSource,
        m: u64,
        n: u64,
        seed: u64,
    },
    /// The sweep over M.
    Tradeoff {
        problem: ProblemSource,
        config: TradeoffConfig,
    },
    /// Flatland direct lighting: every method renders the receiver progressively (the
    /// methods taking turns, pass by pass), against the exact reference.
    Scene {
        scene: SceneSource,
        /// The methods, in the order of [`SceneOutput::runs`].
        methods: Vec<SceneMethod>,
        /// What the methods read: M, the guide, ReSTIR's reuse.
        settings: MethodSettings,
        /// Samples per pixel of each method (equal samples; ignored with `equal_time`).
        spp: u64,
        pixels: usize,
        seed: u64,
        /// Seconds per method (equal time); `None` = equal samples (`spp`).
        equal_time: Option<f64>,
        /// Independent renderings of every method (their signed errors averaged: the bias).
        runs: u64,
    },
    /// The scene view's Play mode: every method renders the frames the view asks for through
    /// `clock`, one at a time, each against its exact reference; runs until cancelled.
    ScenePlay {
        scene: SceneSource,
        /// The methods, in the order of [`PlayFrame::methods`].
        methods: Vec<SceneMethod>,
        settings: MethodSettings,
        pixels: usize,
        seed: u64,
        /// Samples per pixel of each method and frame.
        spp_per_frame: u64,
        clock: PlayClock,
    },
}

impl Job {
    /// The candidates per output and in all of a job whose work is one run of outputs
    /// (a distribution: M and M·N), whose progress is then counted in candidates.
    pub fn candidates(&self) -> Option<(u64, u64)> {
        match self {
            Job::Distribution { config, .. } => Some((config.m, config.m.saturating_mul(config.n))),
            _ => None,
        }
    }

    /// A short name for the status bar.
    pub fn label(&self) -> &'static str {
        match self {
            Job::Problem(_) => "problem",
            Job::Distribution { .. } => "distribution",
            Job::Figure { .. } => "figure",
            Job::Integrate { .. } => "integrate",
            Job::Tradeoff { .. } => "trade-off",
            Job::Scene { .. } => "scene",
            Job::ScenePlay { .. } => "play",
        }
    }
}

/// The payload of a result.
#[derive(Debug, Clone)]
pub enum Output {
    /// The problem of a job, built (sent first by jobs whose problem the worker built).
    Problem(Arc<Problem>),
    /// The scene of a scene job, loaded (sent first).
    Scene(Arc<Scene>),
    Distribution(Box<DistributionOutput>),
    Figure(Box<FigureOutput>),
    Integrate(Box<IntegrateOutput>),
    Tradeoff(Box<Tradeoff>),
    Render(Box<SceneOutput>),
    /// A frame of the play job.
    Frame(Box<PlayFrame>),
    /// The job failed; the error names the part that failed.
    Error(JobError),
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
