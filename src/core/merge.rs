//! Merging reservoirs one step at a time: the explainer's lesson on reservoir reuse, in 1-D.
//!
//! Several inputs each draw M candidates from their own proposal p_q towards the problem's
//! target g and keep one in a reservoir; the reservoirs are then merged into one, as ReSTIR
//! merges a pixel's reservoir with its neighbours'. A candidate x of input q weighs
//! w = g(x) / (Z(x) · p_q(x)), where Z(x) = Σ M_r over the inputs r that could have drawn x
//! (p_r(x) > 0): its MIS weight is m_q(x) = M_q / Z(x), the support-aware form of the uniform
//! 1/M weights, and the weights of every input add up to 1 wherever g > 0, so the merged
//! estimate is unbiased. Input q's reservoir is a weighted reservoir over its candidates
//! (w_sum_q, its kept sample y_q and that sample's own weight w(y_q)); merging adds each
//! input's kept sample with the weight w_sum_q, keeping the newcomer with probability
//! w_sum_q / w_sum. The merged sample y was chosen among all candidates with probability
//! P(y) = w(y) / w_sum; its unbiased contribution weight is W = w(y) / (P(y) g(y)) = w_sum / g(y)
//! and the estimate of ∫f is f(y) · W.
//!
//! Two switches reproduce published bugs, both of which darken (the estimate's mean falls
//! below ∫f):
//! - [`MergeBugs::count_unsupported`] counts the confidence M of inputs that could not have
//!   produced the sample (Z = Σ M_r always; ReSTIR's neighbours whose target is 0 there —
//!   NVIDIA-RTX/RTXDI issue 42);
//! - [`MergeBugs::wsum_as_weight`] stores the input's w_sum as the kept sample's weight on
//!   merge, so P(y) = w_sum_q / w_sum is the probability of the input, not of the sample
//!   (mmp/pbrt-v4 issue 250).

use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::Problem;
use super::error::{CoreError, Result};
use super::limits;
use super::proposal::Proposal;
use super::sampling::Moments;
use super::sampling::rng::{ChunkRng, chunk_rng};

/// The published bugs the merge can reproduce.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct MergeBugs {
    /// Count the confidence of inputs that could not have produced the sample (RTXDI #42).
    pub count_unsupported: bool,
    /// Store the input's w_sum as the kept sample's weight on merge (pbrt-v4 #250).
    pub wsum_as_weight: bool,
}

/// One input's reservoir after its candidates.
#[derive(Debug, Clone, PartialEq)]
pub struct InputReservoir {
    /// What the input is (its proposal).
    pub label: String,
    /// Its confidence: the candidates it drew.
    pub m: u64,
    /// Its candidates and their weights w = g / (Z p_q).
    pub candidates: Vec<(f64, f64)>,
    pub w_sum: f64,
    /// The index of the kept candidate (None: every weight was 0).
    pub kept: Option<usize>,
    /// The MIS weight m_q(y_q) = M_q / Z(y_q) at the kept sample.
    pub mis_weight: Option<f64>,
}

impl InputReservoir {
    /// The kept sample and its own weight.
    pub fn sample(&self) -> Option<(f64, f64)> {
        self.kept.map(|k| self.candidates[k])
    }
}

/// The merged reservoir after adding input `input`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MergeStep {
    pub input: usize,
    /// The weight the input was added with (its w_sum).
    pub weight: f64,
    /// The merged w_sum after it.
    pub w_sum: f64,
    /// The probability of keeping the newcomer, weight / w_sum, and the uniform number it
    /// was compared with.
    pub p_keep: f64,
    pub u: f64,
    pub kept_new: bool,
    /// The merged reservoir's sample, the input it came from, and its stored weight.
    pub sample: Option<(f64, usize, f64)>,
}

/// One merge, every step of it, and its estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct MergeDraw {
    pub inputs: Vec<InputReservoir>,
    pub steps: Vec<MergeStep>,
    /// The merged sample, the input it came from, its stored weight.
    pub sample: Option<(f64, usize, f64)>,
    /// The merged w_sum.
    pub w_sum: f64,
    /// P(y) = stored weight / w_sum.
    pub p_selected: f64,
    /// The unbiased contribution weight W = w(y) / (P(y) g(y)) (= w_sum / g(y) without bugs).
    pub ucw: f64,
    /// f(y) · W (0 without a sample).
    pub estimate: f64,
}

/// The merge demonstration on a problem: its inputs, switches and running estimate.
#[derive(Debug, Clone)]
pub struct Merger {
    problem: Problem,
    proposals: Vec<(String, Proposal)>,
    m: u64,
    bugs: MergeBugs,
    seed: u64,
    draws: u64,
    moments: Moments,
    last: Option<MergeDraw>,
}

impl Merger {
    /// Three inputs of `m` candidates each on `problem`: its own proposal (the canonical
    /// input, which covers g), and uniform proposals on the left and the right three fifths
    /// of the domain (inputs that see only part of it, like neighbours half in shadow).
    pub fn new(problem: Problem, m: u64, bugs: MergeBugs, seed: u64) -> Result<Merger> {
        limits::EXPLAINER_M.check(m)?;
        let (a, b) = (problem.domain.a(), problem.domain.b());
        let d = problem.domain;
        let left = a + 0.6 * (b - a);
        let right = a + 0.4 * (b - a);
        let uniform = |lo: f64, hi: f64| Proposal::parse(&format!("uniform:{lo:e},{hi:e}"), d);
        let proposals = vec![
            (
                format!("p = {}", problem.proposal.spec()),
                problem.proposal.clone(),
            ),
            ("uniform on the left 3/5".to_string(), uniform(a, left)?),
            ("uniform on the right 3/5".to_string(), uniform(right, b)?),
        ];
        Ok(Merger {
            problem,
            proposals,
            m,
            bugs,
            seed,
            draws: 0,
            moments: Moments::default(),
            last: None,
        })
    }

    pub fn m(&self) -> u64 {
        self.m
    }

    pub fn bugs(&self) -> MergeBugs {
        self.bugs
    }

    pub fn seed(&self) -> u64 {
        self.seed
    }

    pub fn problem(&self) -> &Problem {
        &self.problem
    }

    /// Merges made so far.
    pub fn draws(&self) -> u64 {
        self.draws
    }

    /// The last merge.
    pub fn last(&self) -> Option<&MergeDraw> {
        self.last.as_ref()
    }

    /// Mean of the estimates so far and its standard error.
    pub fn estimate(&self) -> (f64, f64) {
        let se = if self.moments.count > 1 {
            (self.moments.variance() / self.moments.count as f64).sqrt()
        } else {
            f64::NAN
        };
        (self.moments.mean, se)
    }

    /// Z(x): the confidence of the inputs that could have drawn x (all of them with the
    /// RTXDI bug).
    fn z(&self, x: f64) -> f64 {
        self.proposals
            .iter()
            .filter(|(_, p)| self.bugs.count_unsupported || p.pdf(x) > 0.0)
            .count() as f64
            * self.m as f64
    }

    fn g(&self, x: f64) -> Result<f64> {
        let v = self.problem.target.eval(x);
        if !v.is_finite() || v < 0.0 {
            return Err(CoreError::NonFinite {
                what: "the target g".into(),
                x,
                value: v,
            });
        }
        Ok(v)
    }

    /// The next merge: every input's candidates and reservoir, then the merge step by step.
    pub fn next_merge(&mut self) -> Result<&MergeDraw> {
        let mut rng: ChunkRng = chunk_rng(self.seed, self.draws);
        let mut inputs = Vec::with_capacity(self.proposals.len());
        for q in 0..self.proposals.len() {
            let (label, proposal) = self.proposals[q].clone();
            let mut candidates = Vec::with_capacity(self.m as usize);
            let (mut w_sum, mut kept) = (0.0, None);
            for j in 0..self.m as usize {
                let x = proposal.inverse_cdf(rng.random::<f64>());
                let p = proposal.pdf(x);
                let w = if p > 0.0 {
                    self.g(x)? / (self.z(x) * p)
                } else {
                    0.0
                };
                candidates.push((x, w));
                w_sum += w;
                // The reservoir's number is drawn for every candidate (a fixed stream).
                let u = rng.random::<f64>();
                if w > 0.0 && u * w_sum < w {
                    kept = Some(j);
                }
            }
            let mis_weight = kept.map(|k| self.m as f64 / self.z(candidates[k].0));
            inputs.push(InputReservoir {
                label,
                m: self.m,
                candidates,
                w_sum,
                kept,
                mis_weight,
            });
        }
        let mut steps = Vec::with_capacity(inputs.len());
        let (mut w_sum, mut sample): (f64, Option<(f64, usize, f64)>) = (0.0, None);
        for (q, input) in inputs.iter().enumerate() {
            let u = rng.random::<f64>();
            let weight = input.w_sum;
            let mut kept_new = false;
            let mut p_keep = 0.0;
            if let Some((y, w_y)) = input.sample() {
                w_sum += weight;
                p_keep = weight / w_sum;
                if u < p_keep {
                    kept_new = true;
                    let stored = if self.bugs.wsum_as_weight {
                        weight
                    } else {
                        w_y
                    };
                    sample = Some((y, q, stored));
                }
            }
            steps.push(MergeStep {
                input: q,
                weight,
                w_sum,
                p_keep,
                u,
                kept_new,
                sample,
            });
        }
        let (mut p_selected, mut ucw, mut estimate) = (0.0, 0.0, 0.0);
        if let Some((y, q, stored)) = sample {
            let own = inputs[q].sample().map_or(0.0, |(_, w)| w);
            let g = self.g(y)?;
            p_selected = stored / w_sum;
            if g > 0.0 && p_selected > 0.0 {
                ucw = own / (p_selected * g);
                let f = self.problem.integrand.eval(y);
                estimate = f * ucw;
                if !estimate.is_finite() {
                    return Err(CoreError::NonFinite {
                        what: "the merged estimate f(y)·W".into(),
                        x: y,
                        value: estimate,
                    });
                }
            }
        }
        self.draws += 1;
        self.moments.add(estimate);
        self.last = Some(MergeDraw {
            inputs,
            steps,
            sample,
            w_sum,
            p_selected,
            ucw,
            estimate,
        });
        self.last
            .as_ref()
            .ok_or_else(|| CoreError::parameter("merge", "no merge"))
    }

    /// Up to `k` more merges, stopping after `budget` when given (as [`Explainer::run`]
    /// does); returns how many were made.
    ///
    /// [`Explainer::run`]: crate::core::explainer::Explainer::run
    pub fn run(&mut self, k: u64, budget: Option<std::time::Duration>) -> Result<u64> {
        let start = std::time::Instant::now();
        let mut done = 0;
        while done < k {
            self.next_merge()?;
            done += 1;
            if budget.is_some_and(|b| start.elapsed() >= b) {
                break;
            }
        }
        Ok(done)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::problem::ProblemSpec;

    fn problem() -> Problem {
        ProblemSpec {
            target: "cos(x)+sin(6*x)^4".into(),
            integrand: None,
            proposal: "uniform".into(),
            domain: ["0".into(), "pi/2".into()],
            exact: None,
        }
        .build()
        .unwrap()
    }

    /// ∫ (cos x + sin⁴ 6x) dx over [0, π/2] = 1 + 3π/16.
    const EXACT: f64 = 1.0 + 3.0 * std::f64::consts::PI / 16.0;

    fn z_score(bugs: MergeBugs) -> f64 {
        let mut m = Merger::new(problem(), 4, bugs, 11).unwrap();
        m.run(100_000, None).unwrap();
        let (mean, se) = m.estimate();
        (mean - EXACT) / se
    }

    /// Without bugs the merge is unbiased: |z| < 5.5 over 10⁵ merges (a normal mean fails
    /// with probability 4e-8; the estimates are bounded, so the normal tail holds). Each
    /// bug darkens, and the same test sees it: z < −5.5 (measured with M = 4: z ≈ −790 and −2300, the
    /// mean falling to 75 % and 29 % of ∫f).
    #[test]
    fn merging_is_unbiased_and_each_bug_darkens() {
        let z = z_score(MergeBugs::default());
        assert!(z.abs() < 5.5, "no bug: z = {z}");
        for bugs in [
            MergeBugs {
                count_unsupported: true,
                wsum_as_weight: false,
            },
            MergeBugs {
                count_unsupported: false,
                wsum_as_weight: true,
            },
        ] {
            let z = z_score(bugs);
            assert!(z < -5.5, "{bugs:?}: z = {z}");
        }
    }

    #[test]
    fn steps_add_up() {
        let mut m = Merger::new(problem(), 8, MergeBugs::default(), 3).unwrap();
        let d = m.next_merge().unwrap().clone();
        assert_eq!(d.inputs.len(), 3);
        assert_eq!(d.steps.len(), 3);
        let total: f64 = d.inputs.iter().map(|i| i.w_sum).sum();
        assert!((d.w_sum - total).abs() <= 1e-12 * total);
        // W = w_sum / g(y) without bugs.
        let (y, _, _) = d.sample.unwrap();
        let g = y.cos() + (6.0 * y).sin().powi(4);
        assert!((d.ucw - d.w_sum / g).abs() <= 1e-9 * d.ucw);
        // Draws are reproducible for a seed.
        let mut again = Merger::new(problem(), 8, MergeBugs::default(), 3).unwrap();
        assert_eq!(again.next_merge().unwrap(), &d);
        assert!(Merger::new(problem(), 0, MergeBugs::default(), 3).is_err());
    }
}
