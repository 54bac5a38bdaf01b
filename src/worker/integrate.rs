//! The integrate job: uniform MC, importance sampling, RIS and streaming RIS as N grows.

use std::time::Instant;

use crate::core::estimators::{Estimate, Estimator, estimate, support_warnings_for};
use crate::core::warning::{Warning, push_unique};
use crate::core::{CoreError, Problem};

use super::sources::ProblemSource;
use super::{JobContext, JobError, JobKind, Output, Sink, Stats};

/// Every estimator at N = 10², 10³, … up to `n`; its results are [`IntegrateOutput`]s.
#[derive(Debug, Clone, PartialEq)]
pub struct IntegrateJob {
    pub problem: ProblemSource,
    pub m: u64,
    pub n: u64,
    pub seed: u64,
}

impl JobKind for IntegrateJob {
    fn label(&self) -> &'static str {
        "integrate"
    }
    fn run(&self, cx: &mut JobContext<'_, '_>) -> Result<(), JobError> {
        Ok(run(
            &*cx.problem(&self.problem)?,
            self.m,
            self.n,
            self.seed,
            cx.sink,
        )?)
    }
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

/// Every estimator at N = 10², 10^2.5, 10³, … up to `n`, a picture after each N.
fn run(problem: &Problem, m: u64, n: u64, seed: u64, sink: &Sink) -> Result<(), CoreError> {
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
            Output::of(IntegrateOutput {
                exact: problem.exact,
                m,
                series: series.clone(),
                warnings: warnings.clone(),
            }),
            done_steps / total,
            done,
            Stats {
                samples,
                samples_per_second: samples as f64 / started.elapsed().as_secs_f64().max(1e-9),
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
