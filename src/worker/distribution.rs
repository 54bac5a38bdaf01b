//! The distribution job: SIR outputs at one M, refined in stages, beside the exact density,
//! the target and the proposal.

use std::time::Instant;

use crate::core::density::kde::{KdeOptions, kde};
use crate::core::density::{Curve, ExactDensity, Kde, NormalizedTarget, total_variation};
use crate::core::estimators::{Estimator, support_warnings_for, unsampled};
use crate::core::sample::{SampleConfig, SampleResult, sample, sample_more};
use crate::core::warning::{Warning, or_unresolved, push_unique};
use crate::core::{CoreError, Problem};

use super::sources::ProblemSource;
use super::{JobContext, JobError, JobKind, Output, Sink, Stats};

/// Resample N outputs at one M: histogram, exact density, target, KDE; its results are
/// [`DistributionOutput`]s, refining.
#[derive(Debug, Clone, PartialEq)]
pub struct DistributionJob {
    pub problem: ProblemSource,
    pub config: SampleConfig,
    /// The kernel density estimate, when shown.
    pub kde: Option<KdeOptions>,
}

impl JobKind for DistributionJob {
    fn label(&self) -> &'static str {
        "distribution"
    }
    fn candidates(&self) -> Option<(u64, u64)> {
        let m = self.config.m;
        Some((m, m.saturating_mul(self.config.n)))
    }
    fn run(&self, cx: &mut JobContext<'_, '_>) -> Result<(), JobError> {
        Ok(run(
            &*cx.problem(&self.problem)?,
            &self.config,
            self.kde,
            cx.sink,
        )?)
    }
}

/// Points at which exact densities and targets are tabulated for plotting.
pub const CURVE_POINTS: usize = 512;

/// Seconds between the pictures sent within a stage: two a frame of a 60 Hz display, so the
/// histogram grows smoothly and each frame shows what is at most half a frame old.
const PARTIAL_EVERY: f64 = 1.0 / 120.0;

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
    /// Total variation distance of the histogram and of the exact density to g/∫g (None
    /// when undefined: no non-null output yet, or ∫g unresolved).
    pub tv_histogram: Option<f64>,
    pub tv_exact: Option<f64>,
}

/// The plotting grid, and g/∫g with its curve on the grid (None, with a warning, when ∫g
/// cannot be resolved).
#[allow(clippy::type_complexity)]
pub(crate) fn target_curve(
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
/// within about ten milliseconds (about 4·10⁵ candidates), then ×8 up to `n` (each stage
/// continues the one before).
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

/// Samples in refining stages, sending a picture after each (and as chunks complete in the
/// last), with the exact density once the first stage shows where g > 0.
fn run(
    problem: &Problem,
    config: &SampleConfig,
    kde_opts: Option<KdeOptions>,
    sink: &Sink,
) -> Result<(), CoreError> {
    let mut warnings: Vec<Warning> = Vec::new();
    let Curves {
        xs,
        target,
        target_bins,
        proposal,
        integrand,
    } = Curves::of(problem, config.bins, &mut warnings)?;
    let mut exact: Option<(Curve, Vec<f64>)> = None;
    let mut exact_tried = false;
    let stages = refinement_stages(config.m, config.n);
    let last = stages.len() - 1;
    let started = Instant::now();
    // Each stage continues the last one (the result is the run of N made at once).
    let mut acc: Option<SampleResult> = None;
    for (i, &n) in stages.iter().enumerate() {
        sink.check()?;
        let is_last = i == last;
        // Within a stage, send partial results as chunks complete.
        let mut last_sent = Instant::now();
        let send = |r: &SampleResult,
                    exact: &Option<(Curve, Vec<f64>)>,
                    done: bool,
                    warnings: &Vec<Warning>| {
            let k = kde_opts.map(|o| kde(&r.fine, &r.moments, r.n_done, &o));
            let density = r.density();
            // With every output a null sample there is no histogram to compare: undefined.
            let tv_histogram = target_bins
                .as_ref()
                .filter(|_| r.n_done > r.null_samples)
                .map(|tb| total_variation(&density, tb, r.hist.width()));
            let mut all = warnings.clone();
            for w in r.warnings() {
                push_unique(&mut all, w);
            }
            for w in k.iter().flat_map(|k| &k.warnings) {
                push_unique(&mut all, w.clone());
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
                Output::of(out),
                progress.min(1.0),
                done,
                Stats {
                    samples: r.n_done,
                    samples_per_second: r.n_done as f64 / elapsed,
                    nulls: r.null_samples,
                    warnings: all,
                },
            );
        };
        let mut partial_send = |partial: &SampleResult| {
            if partial.n_done < n && last_sent.elapsed().as_secs_f64() > PARTIAL_EVERY {
                send(partial, &exact, false, &warnings);
                last_sent = Instant::now();
            }
        };
        let r = match acc.take() {
            None => sample(
                problem,
                &SampleConfig { n, ..*config },
                sink.control,
                &mut partial_send,
            )?,
            Some(mut r) => {
                sample_more(problem, &mut r, n, sink.control, &mut partial_send)?;
                r
            }
        };
        if !exact_tried {
            // The first picture goes out before the exact density (up to tens of ms) and
            // the support's probes (a few milliseconds).
            send(&r, &exact, false, &warnings);
            sink.check()?;
            exact_tried = true;
            exact = exact_density(problem, config, &r, &xs, &mut warnings, sink)?;
        }
        send(&r, &exact, is_last, &warnings);
        acc = Some(r);
    }
    Ok(())
}

/// What every picture of a distribution job shows beside the samples: the plotting grid,
/// g/∫g (None when ∫g cannot be resolved), the proposal density and f/∫g (None when f = g).
struct Curves {
    xs: Vec<f64>,
    target: Option<Curve>,
    target_bins: Option<Vec<f64>>,
    proposal: Curve,
    integrand: Option<Curve>,
}

impl Curves {
    /// The curves of `problem`, and their bin averages over `bins` bins.
    fn of(
        problem: &Problem,
        bins: usize,
        warnings: &mut Vec<Warning>,
    ) -> Result<Curves, CoreError> {
        let (a, b) = (problem.domain.a(), problem.domain.b());
        let (xs, target_fn) = target_curve(problem, warnings)?;
        let proposal = Curve {
            ys: xs.iter().map(|&x| problem.proposal.pdf(x)).collect(),
            xs: xs.clone(),
        };
        let integrand = match &target_fn {
            Some((t, _)) if !problem.integrand_is_target => {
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
        Ok(Curves {
            target_bins: target_fn.as_ref().map(|(t, _)| t.bin_averages(a, b, bins)),
            target: target_fn.map(|(_, c)| c),
            xs,
            proposal,
            integrand,
        })
    }
}

/// After the first stage: the support's warnings, and the exact density on the grid `xs`
/// and as bin averages (None, with a warning, when it cannot be resolved), its quadrature
/// refined towards where the outputs `r` drawn so far show g > 0.
fn exact_density(
    problem: &Problem,
    config: &SampleConfig,
    r: &SampleResult,
    xs: &[f64],
    warnings: &mut Vec<Warning>,
    sink: &Sink,
) -> Result<Option<(Curve, Vec<f64>)>, CoreError> {
    for w in support_warnings_for(&problem.integral_problem(), Estimator::Ris) {
        push_unique(warnings, w);
    }
    // Judged for the whole run the job is making (N outputs of M candidates).
    let planned = config.n.saturating_mul(config.m);
    if let Some(w) = unsampled(&problem.target, &problem.proposal, problem.domain, planned) {
        push_unique(warnings, w);
    }
    let e = or_unresolved(
        ExactDensity::with_hints(
            &problem.target,
            &problem.proposal,
            config.m,
            sink.control,
            &r.hints,
        ),
        warnings,
    )?;
    let (a, b) = (problem.domain.a(), problem.domain.b());
    Ok(e.map(|e| {
        let curve = Curve {
            ys: e.eval_many(xs),
            xs: xs.to_vec(),
        };
        (curve, e.bin_averages(a, b, config.bins))
    }))
}
