//! The trade-off job: the sweep over M with its fitted models.

use crate::core::tradeoff::{TradeoffConfig, tradeoff};
use crate::core::{CoreError, Problem};

use super::sources::ProblemSource;
use super::{JobContext, JobError, JobKind, Output, Sink, Stats};

/// The sweep over M; its result is the [`crate::core::tradeoff::Tradeoff`].
#[derive(Debug, Clone, PartialEq)]
pub struct TradeoffJob {
    pub problem: ProblemSource,
    pub config: TradeoffConfig,
}

impl JobKind for TradeoffJob {
    fn label(&self) -> &'static str {
        "trade-off"
    }
    fn run(&self, cx: &mut JobContext<'_, '_>) -> Result<(), JobError> {
        Ok(run(&*cx.problem(&self.problem)?, &self.config, cx.sink)?)
    }
}

/// Measures the sweep (one result, at the end).
fn run(problem: &Problem, config: &TradeoffConfig, sink: &Sink) -> Result<(), CoreError> {
    let out = tradeoff(&problem.integral_problem(), config, sink.control, |_, _| {})?;
    let warnings = out.warnings.clone();
    sink.send(
        Output::of(out),
        1.0,
        true,
        Stats {
            warnings,
            ..Stats::default()
        },
    );
    Ok(())
}
