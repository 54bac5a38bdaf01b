//! What the worker is asked to do and what it answers: typed jobs whose equality is the
//! key the app compares (a job is submitted again only when it differs), and results.

use std::sync::Arc;

use crate::core::Problem;
use crate::core::density::kde::KdeOptions;
use crate::core::sample::SampleConfig;
use crate::core::scene::{MethodSettings, Scene, SceneMethod};
use crate::core::tradeoff::{Tradeoff, TradeoffConfig};
use crate::core::warning::Warning;

use super::distribution::DistributionOutput;
use super::figure::FigureOutput;
use super::integrate::IntegrateOutput;
use super::play::{PlayClock, PlayFrame};
use super::scene::SceneOutput;

/// Where a job's problem comes from.
#[derive(Debug, Clone)]
pub enum ProblemSource {
    /// A problem built by the caller (compared by identity: the same `Arc` is the same
    /// problem).
    Built(Arc<Problem>),
    /// The 1-D problem of receiver point `x` of a scene, built by the worker.
    ScenePoint { scene: SceneSource, x: f64 },
}

impl PartialEq for ProblemSource {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (ProblemSource::Built(a), ProblemSource::Built(b)) => Arc::ptr_eq(a, b),
            (
                ProblemSource::ScenePoint { scene: s, x },
                ProblemSource::ScenePoint { scene: t, x: y },
            ) => s == t && x == y,
            _ => false,
        }
    }
}

/// Where a job's scene comes from.
#[derive(Debug, Clone)]
pub enum SceneSource {
    /// A built-in scene's name or a scene file's path, loaded by the worker (a file is
    /// parsed again only when its content changes).
    Named(String),
    /// A scene built by the caller (compared by identity).
    Built(Arc<Scene>),
}

impl PartialEq for SceneSource {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (SceneSource::Named(a), SceneSource::Named(b)) => a == b,
            (SceneSource::Built(a), SceneSource::Built(b)) => Arc::ptr_eq(a, b),
            _ => false,
        }
    }
}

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
