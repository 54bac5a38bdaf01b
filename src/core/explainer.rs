//! One SIR draw at a time, with every number that goes into it: the candidates, their
//! weights, the selection (batch) or the reservoir's steps (streaming), and the RIS
//! estimate of that draw. For teaching: the explainer's draw k is output k of
//! [`crate::core::sample::sample`] with the same seed and method.

use super::density::Curve;
use super::density::NormalizedTarget;
use super::density::histogram::Histogram;
use super::error::{CoreError, Result};
use super::limits;
use super::parallel::sample_chunk;
use super::problem::Problem;
use super::sampling::Moments;
use super::sampling::ris_estimate;
use super::sampling::rng::{ChunkRng, chunk_rng};
use super::sir::{Method, Scratch, Sir};

/// Largest M the explainer accepts: one draw stays well under a millisecond.
pub const MAX_EXPLAINER_M: u64 = limits::EXPLAINER_M.max;

// A draw is one block of batch SIR, so that the explainer shows the core's own draw.
const _: () = assert!(MAX_EXPLAINER_M as usize <= super::sir::BLOCK);

/// Points of the p and g/∫g curves drawn behind the stems.
const CURVE_POINTS: usize = 256;

/// Gauss–Legendre panels (order 8) of the display normalisation ∫g.
const NORMALISATION_PANELS: usize = 256;

/// Running estimates kept for the convergence plot (older ones are thinned).
const HISTORY: usize = 2048;

/// One candidate X_j ~ p with its weight w_j = g(X_j)/p(X_j).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    pub x: f64,
    pub p: f64,
    pub g: f64,
    pub w: f64,
}

/// The reservoir after candidate j arrived (streaming form).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReservoirStep {
    /// Σ w over candidates 0..=j.
    pub weight_sum: f64,
    /// w_j / Σw: the probability that the newcomer replaces the current pick.
    pub replace_probability: f64,
    /// The uniform number the reservoir compared with it.
    pub u: f64,
    /// Whether candidate j became the pick.
    pub replaced: bool,
    /// Index of the pick after this step (None while every weight so far is zero).
    pub pick: Option<usize>,
}

/// Everything about one SIR draw.
#[derive(Debug, Clone, PartialEq)]
pub struct ExplainedDraw {
    /// Index of the draw (0-based): output `index` of `ris-lab sample` with the same seed.
    pub index: u64,
    pub method: Method,
    pub candidates: Vec<Candidate>,
    /// Σ w_j.
    pub weight_sum: f64,
    /// The uniform number that chose the candidate (batch form only).
    pub u: Option<f64>,
    /// The reservoir's state after each candidate (streaming form only).
    pub steps: Vec<ReservoirStep>,
    /// Index of the selected candidate; None when every weight is zero (a null sample).
    pub selected: Option<usize>,
    /// f(Y) of the selected Y (0 for a null sample).
    pub f_y: f64,
    /// The draw's RIS estimate f(Y)/g(Y) · (1/M) Σ w_j (0 for a null sample).
    pub estimate: f64,
}

impl ExplainedDraw {
    /// The selected point Y.
    pub fn y(&self) -> Option<f64> {
        self.selected.map(|k| self.candidates[k].x)
    }

    /// (1/M) Σ w_j.
    pub fn mean_weight(&self) -> f64 {
        self.weight_sum / self.candidates.len().max(1) as f64
    }

    /// w_j / Σw of every candidate (all 0 when Σw = 0).
    pub fn probabilities(&self) -> Vec<f64> {
        let s = self.weight_sum;
        self.candidates
            .iter()
            .map(|c| if s > 0.0 { c.w / s } else { 0.0 })
            .collect()
    }
}

/// The running RIS estimate after some number of draws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunningEstimate {
    pub draws: u64,
    pub mean: f64,
    /// Standard error of the mean (0 with one draw).
    pub std_error: f64,
}

/// A step-through SIR sampler: draws one output at a time and keeps a running histogram
/// and a running RIS estimate of ∫f.
#[derive(Debug, Clone)]
pub struct Explainer {
    problem: Problem,
    m: u64,
    method: Method,
    seed: u64,
    rng: ChunkRng,
    draws: u64,
    nulls: u64,
    histogram: Histogram,
    estimates: Moments,
    history: Vec<RunningEstimate>,
    history_stride: u64,
    last: Option<ExplainedDraw>,
    /// Candidates of `last` shown so far (streaming step mode); = M once committed.
    revealed: usize,
    committed: bool,
    target_curve: Curve,
    proposal_curve: Curve,
    scratch: Scratch,
}

impl Explainer {
    /// An explainer with no draws yet; `bins` is the running histogram's bin count.
    pub fn new(problem: Problem, m: u64, method: Method, seed: u64, bins: usize) -> Result<Self> {
        limits::EXPLAINER_M.check(m)?;
        limits::EXPLAINER_BINS.check(bins as u64)?;
        let (a, b) = (problem.domain.a(), problem.domain.b());
        // ∫g for display only, so a coarser rule than the exact density's: the explainer is
        // built on the UI thread and must stay well under a millisecond.
        let normalized =
            NormalizedTarget::with_panels(&problem.target, problem.domain, NORMALISATION_PANELS)?;
        let xs: Vec<f64> = problem.domain.probe_grid(CURVE_POINTS).collect();
        let target_curve = Curve {
            ys: xs.iter().map(|&x| normalized.eval(x)).collect(),
            xs: xs.clone(),
        };
        let proposal_curve = Curve {
            ys: xs.iter().map(|&x| problem.proposal.pdf(x)).collect(),
            xs,
        };
        Ok(Explainer {
            histogram: Histogram::new(a, b, bins),
            problem,
            m,
            method,
            seed,
            rng: chunk_rng(seed, 0),
            draws: 0,
            nulls: 0,
            estimates: Moments::default(),
            history: Vec::new(),
            history_stride: 1,
            last: None,
            revealed: 0,
            committed: true,
            target_curve,
            proposal_curve,
            scratch: Scratch::default(),
        })
    }

    pub fn problem(&self) -> &Problem {
        &self.problem
    }

    pub fn m(&self) -> u64 {
        self.m
    }

    pub fn method(&self) -> Method {
        self.method
    }

    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Completed draws (null samples included).
    pub fn draws(&self) -> u64 {
        self.draws
    }

    /// Completed draws whose weights were all zero.
    pub fn null_draws(&self) -> u64 {
        self.nulls
    }

    /// The running histogram of the selected points.
    pub fn histogram(&self) -> &Histogram {
        &self.histogram
    }

    /// The histogram as a density (counts / (draws · bin width)).
    pub fn density(&self) -> Vec<f64> {
        self.histogram.density(self.draws.max(1))
    }

    /// The latest draw (possibly still being stepped through).
    pub fn last(&self) -> Option<&ExplainedDraw> {
        self.last.as_ref()
    }

    /// Candidates of the latest draw revealed so far.
    pub fn revealed(&self) -> usize {
        self.revealed
    }

    /// Whether the latest draw is complete and counted in the histogram.
    pub fn is_committed(&self) -> bool {
        self.committed
    }

    /// g/∫g on a grid of the domain.
    pub fn target_curve(&self) -> &Curve {
        &self.target_curve
    }

    /// The proposal density p on a grid of the domain.
    pub fn proposal_curve(&self) -> &Curve {
        &self.proposal_curve
    }

    /// The running RIS estimate of ∫f over all completed draws.
    pub fn estimate(&self) -> RunningEstimate {
        RunningEstimate {
            draws: self.estimates.count,
            mean: self.estimates.mean,
            std_error: if self.estimates.count > 1 {
                (self.estimates.variance() / self.estimates.count as f64).sqrt()
            } else {
                0.0
            },
        }
    }

    /// Running estimates after successive draws (thinned to at most a few thousand).
    pub fn history(&self) -> &[RunningEstimate] {
        &self.history
    }

    /// The exact ∫f, when known.
    pub fn exact(&self) -> Option<f64> {
        self.problem.exact
    }

    /// Completes the current draw, or makes and completes a new one.
    pub fn next_draw(&mut self) -> Result<&ExplainedDraw> {
        if self.committed {
            self.generate()?;
        }
        self.revealed = self.m as usize;
        self.commit();
        self.last.as_ref().ok_or(CoreError::Cancelled)
    }

    /// Reveals one more candidate of the current draw (the reservoir's next step), starting
    /// a new draw when the last one is complete; the draw is counted once all M are in.
    pub fn next_candidate(&mut self) -> Result<&ExplainedDraw> {
        if self.committed {
            self.generate()?;
            self.revealed = 1;
        } else {
            self.revealed += 1;
        }
        if self.revealed >= self.m as usize {
            self.revealed = self.m as usize;
            self.commit();
        }
        self.last.as_ref().ok_or(CoreError::Cancelled)
    }

    /// Completes up to `k` draws; stops early after `budget` when given.
    pub fn run(&mut self, k: u64, budget: Option<std::time::Duration>) -> Result<u64> {
        let start = std::time::Instant::now();
        let mut done = 0;
        while done < k {
            self.next_draw()?;
            done += 1;
            if budget.is_some_and(|b| start.elapsed() >= b) {
                break;
            }
        }
        Ok(done)
    }

    /// Draws the next output with the same random numbers as `sample` would.
    fn generate(&mut self) -> Result<()> {
        let index = self.draws;
        let chunk = sample_chunk(self.m);
        if index > 0 && index.is_multiple_of(chunk) {
            self.rng = chunk_rng(self.seed, index / chunk);
        }
        let sir = Sir::new(&self.problem.target, &self.problem.proposal, self.m)?;
        let m = self.m as usize;
        let mut candidates = Vec::with_capacity(m);
        let mut steps = Vec::new();
        let (selected, u, weight_sum) = match self.method {
            Method::Batch => {
                // The core's own one-block draw: the candidates it weighed, and its choice.
                let d = sir.draw_one_block(&mut self.rng, &mut self.scratch)?;
                let sc = &self.scratch;
                for j in 0..m {
                    candidates.push(Candidate {
                        x: sc.xs()[j],
                        p: sc.ps()[j],
                        g: sc.gs()[j],
                        w: sc.ws()[j],
                    });
                }
                let sum: f64 = candidates.iter().map(|c| c.w).sum();
                (d.selected, Some(d.u), sum)
            }
            Method::Streaming => {
                // The core's own streamed draw, one candidate a block, watched step by step.
                let mut pick = None;
                let draw = sir.stream(
                    &mut self.rng,
                    &mut self.scratch,
                    1,
                    |sc, r, picked, keep| {
                        let j = candidates.len();
                        let w = sc.ws()[0];
                        candidates.push(Candidate {
                            x: sc.xs()[0],
                            p: sc.ps()[0],
                            g: sc.gs()[0],
                            w,
                        });
                        if picked.is_some() {
                            pick = Some(j);
                        }
                        let weight_sum = r.weight_sum();
                        steps.push(ReservoirStep {
                            weight_sum,
                            replace_probability: if weight_sum > 0.0 {
                                w / weight_sum
                            } else {
                                0.0
                            },
                            u: keep[0],
                            replaced: picked.is_some(),
                            pick,
                        });
                    },
                )?;
                let weight_sum = steps.last().map_or(0.0, |s| s.weight_sum);
                debug_assert_eq!(draw.y.is_some(), pick.is_some());
                (pick, None, weight_sum)
            }
        };
        let (f_y, estimate) = match selected {
            Some(k) => {
                let c = candidates[k];
                let f = self.problem.integrand.eval(c.x);
                let e = ris_estimate(f, c.g, c.p, c.w, weight_sum / m as f64);
                if !e.is_finite() {
                    return Err(CoreError::NonFinite {
                        what: format!(
                            "the RIS estimate f/g · mean w at f = {}",
                            self.problem.integrand.text()
                        ),
                        x: c.x,
                        value: e,
                    });
                }
                (f, e)
            }
            None => (0.0, 0.0),
        };
        self.last = Some(ExplainedDraw {
            index,
            method: self.method,
            candidates,
            weight_sum,
            u,
            steps,
            selected,
            f_y,
            estimate,
        });
        self.committed = false;
        Ok(())
    }

    fn commit(&mut self) {
        if self.committed {
            return;
        }
        let Some(d) = &self.last else { return };
        match d.y() {
            Some(y) => self.histogram.add(y),
            None => self.nulls += 1,
        }
        self.estimates.add(d.estimate);
        self.draws += 1;
        self.committed = true;
        if self.draws.is_multiple_of(self.history_stride) {
            self.history.push(self.estimate());
            if self.history.len() >= HISTORY {
                // Keep every other point and halve the sampling rate.
                let kept: Vec<RunningEstimate> =
                    self.history.iter().skip(1).step_by(2).copied().collect();
                self.history = kept;
                self.history_stride *= 2;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::parallel::Control;
    use crate::core::preset::Presets;
    use crate::core::sample::{SampleConfig, sample};

    fn problem(name: &str) -> Problem {
        Presets::builtin().unwrap().problem(name).unwrap()
    }

    #[test]
    fn draws_are_the_outputs_of_sample() {
        // The draws cross chunk boundaries, where the stream changes: at 4096 for M = 8, every
        // 436 outputs for M = 300 (chunks hold fewer outputs beyond M = 32).
        for (m, n) in [(8, 5000), (300, 1000)] {
            for method in [Method::Batch, Method::Streaming] {
                let p = problem("egsr2005-fig1");
                let mut e = Explainer::new(p.clone(), m, method, 77, 64).unwrap();
                e.run(n, None).unwrap();
                let config = SampleConfig {
                    m,
                    n,
                    seed: 77,
                    method,
                    bins: 64,
                };
                let r = sample(&p, &config, &Control::new(), |_| {}).unwrap();
                assert_eq!(
                    e.histogram().counts(),
                    r.hist.counts(),
                    "{method:?} M = {m}"
                );
                assert_eq!(e.draws(), n);
            }
        }
    }

    #[test]
    fn streaming_steps_reveal_one_candidate_at_a_time() {
        let mut e = Explainer::new(problem("egsr2005-fig1"), 4, Method::Streaming, 1, 16).unwrap();
        for j in 1..=4 {
            let d = e.next_candidate().unwrap().clone();
            assert_eq!(e.revealed(), j);
            assert_eq!(e.draws(), if j == 4 { 1 } else { 0 });
            assert_eq!(d.steps.len(), 4);
            let s = d.steps[j - 1];
            let sum: f64 = d.candidates[..j].iter().map(|c| c.w).sum();
            assert!((s.weight_sum - sum).abs() <= 1e-12 * sum);
            assert!((s.replace_probability - d.candidates[j - 1].w / sum).abs() < 1e-12);
            assert_eq!(s.replaced, s.u * s.weight_sum < d.candidates[j - 1].w);
        }
        let d = e.last().unwrap();
        assert_eq!(d.selected, d.steps[3].pick);
        assert_eq!(e.histogram().total(), 1);
        // The next step starts a new draw.
        e.next_candidate().unwrap();
        assert_eq!(e.revealed(), 1);
        assert_eq!(e.last().unwrap().index, 1);
    }

    #[test]
    fn estimate_of_a_draw_is_written_out() {
        let p = problem("x2sinx");
        let mut e = Explainer::new(p.clone(), 8, Method::Batch, 3, 16).unwrap();
        let d = e.next_draw().unwrap().clone();
        let k = d.selected.unwrap();
        let y = d.candidates[k].x;
        let expected = p.integrand.eval(y) / p.target.eval(y) * d.mean_weight();
        assert!((d.estimate - expected).abs() <= 1e-12 * expected.abs());
        let probs: f64 = d.probabilities().iter().sum();
        assert!((probs - 1.0).abs() < 1e-12);
    }

    #[test]
    fn running_estimate_converges_to_the_exact_value() {
        // RIS is unbiased: |mean − exact| < 5.33 standard errors (two-sided p < 1e-7).
        let p = problem("x2sinx");
        let exact = p.exact.unwrap();
        let mut e = Explainer::new(p, 8, Method::Streaming, 11, 16).unwrap();
        e.run(20_000, None).unwrap();
        let r = e.estimate();
        assert_eq!(r.draws, 20_000);
        assert!(
            ((r.mean - exact) / r.std_error).abs() < 5.33,
            "{r:?} vs {exact}"
        );
        assert!(e.history().len() < HISTORY);
        assert_eq!(e.history().last().map(|h| h.draws), Some(20_000));
    }

    #[test]
    fn the_convergence_check_rejects_a_wrong_estimate() {
        // The same draws, estimated with an off-by-one mean weight Σw/(M+1): the z-test of
        // `running_estimate_converges_to_the_exact_value` must reject it.
        let p = problem("x2sinx");
        let exact = p.exact.unwrap();
        let mut e = Explainer::new(p, 8, Method::Streaming, 11, 16).unwrap();
        let mut wrong = Moments::default();
        for _ in 0..20_000 {
            let d = e.next_draw().unwrap();
            let k = d.selected.unwrap();
            wrong.add(d.f_y / d.candidates[k].g * d.weight_sum / 9.0);
        }
        let se = (wrong.variance() / wrong.count as f64).sqrt();
        let z = (wrong.mean - exact) / se;
        assert!(z.abs() > 5.33, "z = {z}");
    }

    #[test]
    fn the_displayed_target_is_normalised() {
        for name in ["egsr2005-fig1", "too-few-candidates", "x2sinx"] {
            let e = Explainer::new(problem(name), 4, Method::Batch, 1, 16).unwrap();
            let c = e.target_curve();
            let h = c.xs[1] - c.xs[0];
            let mass: f64 = c.ys.windows(2).map(|w| 0.5 * (w[0] + w[1]) * h).sum();
            assert!((mass - 1.0).abs() < 2e-3, "{name}: {mass}");
        }
    }

    #[test]
    fn bad_parameters_are_errors() {
        let p = problem("egsr2005-fig1");
        assert!(Explainer::new(p.clone(), 0, Method::Batch, 1, 16).is_err());
        assert!(Explainer::new(p.clone(), MAX_EXPLAINER_M + 1, Method::Batch, 1, 16).is_err());
        assert!(Explainer::new(p, 4, Method::Batch, 1, 0).is_err());
    }

    #[test]
    fn all_zero_weights_give_null_draws() {
        let mut p = problem("missing-support");
        p.target = crate::core::Func::parse("0*x").unwrap();
        // A target that is zero everywhere has no normalisation: rejected up front.
        assert!(Explainer::new(p, 4, Method::Batch, 1, 16).is_err());
        let p = crate::core::ProblemSpec {
            target: "max(0, x-0.5)".into(),
            integrand: None,
            proposal: "uniform".into(),
            domain: ["0".into(), "1".into()],
            exact: None,
        }
        .build()
        .unwrap();
        let mut e = Explainer::new(p, 1, Method::Batch, 5, 16).unwrap();
        e.run(2000, None).unwrap();
        assert!(e.null_draws() > 0);
        assert!(e.estimate().mean.is_finite());
    }
}
