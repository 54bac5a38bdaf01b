//! The trade-off job: the sweep over M with its fitted models.

use crate::core::tradeoff::{TradeoffConfig, tradeoff};
use crate::core::{CoreError, Problem};

use super::{Output, Sink, Stats};

/// Measures the sweep (one result, at the end).
pub(crate) fn run(
    problem: &Problem,
    config: &TradeoffConfig,
    sink: &Sink,
) -> Result<(), CoreError> {
    let out = tradeoff(&problem.integral_problem(), config, sink.control, |_, _| {})?;
    let warnings = out.warnings.clone();
    sink.send(
        Output::Tradeoff(Box::new(out)),
        1.0,
        true,
        Stats {
            warnings,
            ..Stats::default()
        },
    );
    Ok(())
}
