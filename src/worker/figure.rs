//! The Figure 1 job: the exact SIR output density at several M (EGSR 2005, Figure 1), and
//! histograms and kernel density estimates of samples at each.

use crate::core::density::kde::{KdeOptions, kde};
use crate::core::density::{Curve, ExactDensity, Kde};
use crate::core::estimators::{Estimator, support_warnings_for};
use crate::core::sample::{SampleConfig, sample};
use crate::core::warning::{or_unresolved, push_unique};
use crate::core::{CoreError, Problem};

use super::distribution::target_curve;
use super::sources::ProblemSource;
use super::{JobContext, JobError, JobKind, Output, Sink, Stats};

/// Several M side by side (the EGSR 2005 Figure 1 view); its results are
/// [`FigureOutput`]s.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureJob {
    pub problem: ProblemSource,
    pub m_values: Vec<u64>,
    /// Samples per M for the histogram and KDE curves (0: exact curves only).
    pub n: u64,
    pub seed: u64,
    pub bins: usize,
    pub kde: KdeOptions,
}

impl JobKind for FigureJob {
    fn label(&self) -> &'static str {
        "figure"
    }
    fn run(&self, cx: &mut JobContext<'_, '_>) -> Result<(), JobError> {
        Ok(run(&*cx.problem(&self.problem)?, self, cx.sink)?)
    }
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

/// The exact curves of every M first, then a histogram and KDE of samples for each.
fn run(problem: &Problem, job: &FigureJob, sink: &Sink) -> Result<(), CoreError> {
    let FigureJob {
        m_values,
        n,
        seed,
        bins,
        kde: kde_opts,
        ..
    } = job;
    let (n, seed, bins) = (*n, *seed, *bins);
    let mut warnings = Vec::new();
    let (xs, target) = target_curve(problem, &mut warnings)?;
    let target = target.map(|(_, c)| c);
    // Where p = 0 but g > 0 the curves are 0 too, and a spike of p narrower than the
    // curves' grid is not drawn at all: said as the Distribution view says it.
    for w in support_warnings_for(&problem.integral_problem(), Estimator::Ris) {
        push_unique(&mut warnings, w);
    }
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
            Output::of(FigureOutput {
                curves: curves.clone(),
                target: target.clone(),
                n,
            }),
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
