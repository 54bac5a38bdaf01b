//! Warnings: typed values that travel with a result and say what makes it unreliable or
//! incomplete. They are rendered to text only at the edges (the command line's stderr and
//! JSON, the app's status bar and plots); code that judges a result (the stability battery,
//! the tests) matches on the values.

use std::fmt;

use serde::Serialize;

use super::error::CoreError;
use super::num::{Count, Num};
pub use super::unresolved::{Part, Reason, Unresolved};

/// What a warning is about.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Warning {
    /// The integrand f ≠ 0 where the proposal (or the target) is 0: those ranges are never
    /// sampled, so the estimate is biased.
    SupportGap {
        /// Which density is zero there.
        zero: Zero,
        /// The ranges (each contains the true gap).
        ranges: Vec<(f64, f64)>,
        /// Decimal places that resolve the probe grid, for display.
        decimals: usize,
    },
    /// p > 0 where f has a share of its integral, but so little of p's mass lies there that
    /// the run's candidates almost surely never land there (fewer than 0.01 expected): the
    /// estimate misses that share, and its standard error cannot tell (the textbook failure
    /// of a narrow proposal).
    Unsampled {
        /// The ranges (probe-grid cells, merged).
        ranges: Vec<(f64, f64)>,
        /// Their share of ∫|f| (by the probe grid's midpoint rule).
        share: f64,
        /// The proposal's probability of them.
        mass: f64,
        /// Candidates the run drew from the proposal.
        candidates: u64,
        decimals: usize,
    },
    /// N = 1: no variance, hence no standard error.
    NoStandardError,
    /// Every output was a null sample (all candidate weights were 0).
    AllNull { outputs: u64 },
    /// A part of the result could not be computed.
    Unresolved(Unresolved),
    /// A number that has no meaning here is left out.
    Absent {
        /// The number, as the output names it.
        quantity: String,
        reason: AbsentReason,
    },
    /// The trade-off's timings did not separate T_x from T_y.
    NoisyTiming,
    /// The per-output cost T_y fitted as 0: kept as 0, or replaced by `floor` seconds.
    ZeroOutputCost { floor: Option<f64> },
    /// A budget or accuracy question whose answer needs more outputs than one run may have
    /// ([`crate::core::limits::N`]): not answered.
    TooManyOutputs {
        /// The method and the question, e.g. `is to a standard error of 1e-300`.
        question: String,
        /// log10 of the outputs the answer would need (which may be beyond f64, e.g.
        /// 10^600 for a standard error of 1e-300).
        outputs_log10: f64,
        max: u64,
    },
    /// A time budget allowed fewer outputs than a reliable estimate wants.
    FewOutputs {
        /// What was measured (e.g. `ris at M = 64`).
        what: String,
        outputs: u64,
        wanted: u64,
    },
    /// A scene's exact reference is 0 at every pixel: no light reaches the receiver, so
    /// every error is 0 and the comparison says nothing.
    DarkReceiver,
    /// Silverman's bandwidth fell outside the allowed range: the KDE uses `used`.
    BandwidthClamped {
        rule: f64,
        used: f64,
        min: f64,
        max: f64,
    },
    /// The KDE's kernel is narrower than half its grid's spacing: its peaks fall between
    /// the points where it is tabulated.
    KernelNarrowerThanGrid { bandwidth: f64, spacing: f64 },
    /// A value that is NaN or ±∞ reached an output.
    NonFinite {
        quantity: String,
        value: f64,
        /// Where, when it belongs to a point.
        x: Option<f64>,
    },
}

/// The density that is zero in a [`Warning::SupportGap`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Zero {
    /// p = 0: importance sampling and RIS are biased.
    Proposal,
    /// g = 0: RIS is biased.
    Target,
}

/// Why a number is left out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum AbsentReason {
    /// 1/(MSE · seconds) with an MSE of exactly 0.
    ZeroError,
    /// A ratio whose denominator is 0 or itself absent.
    ZeroDenominator,
    /// 1/(variance · seconds) with a variance of exactly 0.
    ZeroVariance,
    /// The number exceeds the largest f64 (about 1.8e308), e.g. the variance of
    /// contributions near 1e200, whose squares overflow.
    Overflow,
    /// A model fitted to a sweep over M needs points at `needed` M values; `measured` had
    /// any (or, for the measured optimum, any point at all).
    TooFewPoints { measured: usize, needed: usize },
    /// The predicted optimum needs both the cost and the variance model.
    NoModel,
    /// Not one output fits in the time given.
    NoOutput,
}

/// `[lo, hi] and [lo, hi] and 3 more ranges`.
fn describe_ranges(ranges: &[(f64, f64)], decimals: usize) -> String {
    const SHOWN: usize = 4;
    let d = decimals;
    let mut s = ranges
        .iter()
        .take(SHOWN)
        .map(|(lo, hi)| format!("[{lo:.d$}, {hi:.d$}]"))
        .collect::<Vec<_>>()
        .join(" and ");
    if ranges.len() > SHOWN {
        s.push_str(&format!(" and {} more ranges", ranges.len() - SHOWN));
    }
    s
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Warning::SupportGap {
                zero,
                ranges,
                decimals,
            } => match zero {
                Zero::Proposal => write!(
                    f,
                    "p = 0 where f ≠ 0 on {}: the estimate is biased",
                    describe_ranges(ranges, *decimals)
                ),
                Zero::Target => write!(
                    f,
                    "g = 0 where f ≠ 0 on {}: the RIS estimate is biased",
                    describe_ranges(ranges, *decimals)
                ),
            },
            Warning::Unsampled {
                ranges,
                share,
                mass,
                candidates,
                decimals,
            } => write!(
                f,
                "p puts {:.2e} of its mass on {}, where f has {:.1} % of its integral: {} \
                 candidates almost surely never land there, so the estimate misses that part \
                 (and its standard error cannot show it)",
                mass,
                describe_ranges(ranges, *decimals),
                100.0 * share,
                Count(*candidates)
            ),
            Warning::NoStandardError => {
                f.write_str("N = 1: the variance and standard error cannot be estimated")
            }
            Warning::AllNull { outputs } => write!(
                f,
                "every output was a null sample (all candidate weights g/p were 0 in all {} \
                 draws): the estimate is 0 and the histogram empty",
                Count(*outputs)
            ),
            Warning::Unresolved(u) => write!(f, "{u}"),
            Warning::Absent { quantity, reason } => absent(f, quantity, reason),
            Warning::NoisyTiming => f.write_str(
                "timings too noisy to separate T_x from T_y (no growth with M measured); T_x \
                 taken from the largest M: use more seconds per point",
            ),
            Warning::ZeroOutputCost { floor: None } => f.write_str(
                "the per-output cost T_y fitted as 0: by the cost model an output costs only \
                 its candidates, so the predicted M* is 1",
            ),
            Warning::ZeroOutputCost { floor: Some(t) } => write!(
                f,
                "the per-output cost T_y fitted as 0; a floor of {} s (a thousandth of the \
                 cheapest point's time per sample) is used instead, and M* rests on it",
                Num(*t)
            ),
            Warning::TooManyOutputs {
                question,
                outputs_log10,
                max,
            } => too_many_outputs(f, question, *outputs_log10, *max),
            Warning::FewOutputs {
                what,
                outputs,
                wanted,
            } => match outputs {
                0 => write!(
                    f,
                    "{what}: not one output fits in the time per point; the point is left out"
                ),
                _ => write!(
                    f,
                    "{what}: only {} outputs fit in the time per point (a reliable variance \
                     wants {}); the point is noisy",
                    Count(*outputs),
                    Count(*wanted)
                ),
            },
            Warning::DarkReceiver => f.write_str(
                "no light reaches the receiver (the exact reference is 0 at every pixel): every \
                 method is exact and their efficiencies are not comparable",
            ),
            Warning::BandwidthClamped {
                rule,
                used,
                min,
                max,
            } => write!(
                f,
                "the rule-of-thumb KDE bandwidth {} is outside the allowed range [{}, {}] (a \
                 quarter of a fine bin to 100 domain widths): the KDE uses {}",
                Num(*rule),
                Num(*min),
                Num(*max),
                Num(*used)
            ),
            Warning::KernelNarrowerThanGrid { bandwidth, spacing } => write!(
                f,
                "the KDE's bandwidth {} is narrower than half the spacing {} of the points it is \
                 tabulated at: its peaks fall between them (the values shown miss them)",
                Num(*bandwidth),
                Num(*spacing)
            ),
            Warning::NonFinite { quantity, value, x } => match x {
                Some(x) => write!(f, "{quantity} is {} at x = {}", Num(*value), Num(*x)),
                None => write!(f, "{quantity} is {}", Num(*value)),
            },
        }
    }
}

/// The text of [`Warning::Absent`].
fn absent(f: &mut fmt::Formatter<'_>, quantity: &str, reason: &AbsentReason) -> fmt::Result {
    let why = match reason {
        AbsentReason::ZeroError => "the error is exactly 0",
        AbsentReason::ZeroDenominator => "its denominator is 0 or not shown",
        AbsentReason::ZeroVariance => "the variance is exactly 0",
        AbsentReason::Overflow => "it exceeds the largest number f64 holds (about 1.8e308)",
        AbsentReason::TooFewPoints { measured: 0, .. } => {
            "the sweep has no measured point (give more seconds per point or \
                 smaller M values)"
        }
        AbsentReason::TooFewPoints { measured, needed } => {
            return write!(
                f,
                "{quantity} is not shown: the sweep has points at {measured} M \
                     value{} and this needs {needed} (give more M values or more \
                     seconds per point)",
                if *measured == 1 { "" } else { "s" }
            );
        }
        AbsentReason::NoModel => "the cost or the variance model is missing",
        AbsentReason::NoOutput => "not one output fits in that time",
    };
    write!(f, "{quantity} is not shown: {why}")
}

/// The text of [`Warning::TooManyOutputs`].
fn too_many_outputs(
    f: &mut fmt::Formatter<'_>,
    question: &str,
    outputs_log10: f64,
    max: u64,
) -> fmt::Result {
    let n = 10f64.powf(outputs_log10);
    let about = if n.is_finite() {
        format!("{n:.2e}")
    } else {
        format!("10^{outputs_log10:.0}")
    };
    write!(
        f,
        "{question}: not answered, it needs about N = {about} outputs, beyond the \
         {} one run may have",
        Count(max)
    )
}

impl Warning {
    /// The message, for JSON and the status bar.
    pub fn message(&self) -> String {
        self.to_string()
    }
}

/// The value of `r`, or None with a [`Warning::Unresolved`] added to `warnings` when `r` is a
/// [`CoreError::Unresolved`]: how a job goes on without a part it cannot compute. Other
/// errors pass through.
pub fn or_unresolved<T>(
    r: Result<T, CoreError>,
    warnings: &mut Vec<Warning>,
) -> Result<Option<T>, CoreError> {
    match r {
        Ok(v) => Ok(Some(v)),
        Err(CoreError::Unresolved(u)) => {
            push_unique(warnings, Warning::Unresolved(u));
            Ok(None)
        }
        Err(e) => Err(e),
    }
}

/// Adds `w` to `list` unless an equal warning is already there.
pub fn push_unique(list: &mut Vec<Warning>, w: Warning) {
    if !list.contains(&w) {
        list.push(w);
    }
}

/// The messages of `list`.
pub fn messages(list: &[Warning]) -> Vec<String> {
    list.iter().map(Warning::message).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_read_well() {
        let w = Warning::SupportGap {
            zero: Zero::Proposal,
            ranges: vec![(0.6, 1.0)],
            decimals: 4,
        };
        assert_eq!(
            w.to_string(),
            "p = 0 where f ≠ 0 on [0.6000, 1.0000]: the estimate is biased"
        );
        let u = Warning::Unresolved(Unresolved {
            part: Part::ExactDensity,
            reason: Reason::ProposalTooNarrow {
                sigma: 1e-300,
                spacing: 1.1e-16,
                at: 0.5,
            },
        });
        let s = u.to_string();
        assert!(s.contains("1e-300") && s.contains("exact density"), "{s}");
        let j = serde_json::to_value(&u).unwrap();
        assert_eq!(j["kind"], "unresolved");
        let mut list = vec![Warning::NoStandardError];
        push_unique(&mut list, Warning::NoStandardError);
        assert_eq!(list.len(), 1);
    }
}
