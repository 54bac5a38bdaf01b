//! The problems the benchmarks measure: EGSR 2005's Figure 1 and the user expression of
//! issue 12.

use anyhow::Result;
use ris_lab::core::{Presets, Problem, ProblemSpec};

/// The problem of the paper's Figure 1 (the built-in preset `egsr2005-fig1`).
pub(super) fn fig1() -> Result<Problem> {
    Ok(Presets::builtin()?.problem("egsr2005-fig1")?)
}

/// The user expression of the benchmark (issue 12): a uniform proposal on [−2, 2].
pub(super) const USER_TARGET: &str = "exp(-x^2)*cos(3*x)^2+0.1";

/// g = [`USER_TARGET`] with a uniform proposal on [−2, 2].
pub(super) fn user_problem() -> Result<Problem> {
    Ok(ProblemSpec {
        target: USER_TARGET.into(),
        integrand: None,
        proposal: "uniform".into(),
        domain: ["-2".into(), "2".into()],
        exact: None,
    }
    .build()?)
}
