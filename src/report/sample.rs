//! The writers of a sampled distribution (`ris-lab sample`, the app's Distribution view).

use std::fmt::Write as _;

use serde_json::{Value, json};

use super::cells::{cell, json_num};
use crate::core::Problem;
use crate::core::num::Num;
use crate::core::sample::SampleResult;
use crate::core::warning::{Warning, messages};

/// A sampled distribution with what it is compared against.
#[derive(Debug, Clone, Copy)]
pub struct Distribution<'a> {
    pub result: &'a SampleResult,
    /// Bin averages of the exact finite-M density (None when unresolved).
    pub exact: Option<&'a [f64]>,
    /// Bin averages of g/∫g (None when unresolved).
    pub target: Option<&'a [f64]>,
    pub warnings: &'a [Warning],
}

impl Distribution<'_> {
    /// `lo,hi,count,density,exact,target`, one row per bin.
    pub fn csv(&self) -> String {
        let h = &self.result.hist;
        let density = self.result.density();
        let mut out = String::from("lo,hi,count,density,exact,target\n");
        for (k, d) in density.iter().enumerate() {
            let _ = writeln!(
                out,
                "{},{},{},{},{},{}",
                Num(h.edge(k)),
                Num(h.edge(k + 1)),
                h.counts()[k],
                cell(Some(*d)),
                cell(self.exact.and_then(|e| e.get(k).copied())),
                cell(self.target.and_then(|t| t.get(k).copied())),
            );
        }
        out
    }

    /// The same arrays as [`Distribution::csv`] with the run's parameters, distances and
    /// warnings; `problem` and `preset` say what was sampled.
    pub fn json(&self, problem: &Problem, preset: &str) -> Value {
        let r = self.result;
        let h = &r.hist;
        let density = r.density();
        let nums = |v: &[f64]| v.iter().map(|x| json_num(Some(*x))).collect::<Vec<_>>();
        let tv = |a: Option<&[f64]>, b: Option<&[f64]>| {
            json_num(
                a.zip(b)
                    .map(|(a, b)| crate::core::density::total_variation(a, b, h.width())),
            )
        };
        json!({
            "preset": preset,
            "target_expression": problem.target.text(),
            "proposal": problem.proposal.spec(),
            "domain": [problem.domain.a(), problem.domain.b()],
            "m": r.config.m,
            "n": r.n_done,
            "seed": r.config.seed,
            "method": r.config.method.name(),
            "null_samples": r.null_samples,
            "seconds": r.seconds,
            "candidates_per_second": r.candidates() as f64 / r.seconds.max(1e-12),
            "tv_histogram_exact": tv(Some(&density), self.exact),
            "tv_exact_target": tv(self.exact, self.target),
            "lo": (0..h.bins()).map(|k| h.edge(k)).collect::<Vec<_>>(),
            "hi": (0..h.bins()).map(|k| h.edge(k + 1)).collect::<Vec<_>>(),
            "count": h.counts(),
            "density": nums(&density),
            "exact": self.exact.map(nums),
            "target": self.target.map(nums),
            "warnings": messages(self.warnings),
        })
    }
}
