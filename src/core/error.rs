//! Typed errors of the numerical core.

use thiserror::Error;

use super::num::Num;
use super::text::{excerpt, shorten};
use super::unresolved::Unresolved;

/// Everything that can go wrong in the core, each with enough context to act on.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CoreError {
    /// An expression did not parse.
    #[error("cannot parse `{}`: {reason} (at position {position})", excerpt(text, *position))]
    Parse {
        text: String,
        /// Character offset (0-based) where the problem was found.
        position: usize,
        reason: String,
    },
    /// An expression evaluated to NaN or ±∞.
    #[error("{what} is {} at x = {}", Num(*value), Num(*x))]
    NonFinite { what: String, x: f64, value: f64 },
    /// A function that must be non-negative is negative.
    #[error("{what} is negative ({}) at x = {}; it must be ≥ 0 on the domain", Num(*value), Num(*x))]
    Negative { what: String, x: f64, value: f64 },
    /// A domain that is not a finite interval with a < b.
    #[error("invalid domain [{}, {}]: {reason}", Num(*a), Num(*b))]
    Domain { a: f64, b: f64, reason: String },
    /// A proposal specification that is malformed or impossible.
    #[error("invalid proposal `{}`: {reason}", shorten(spec))]
    Proposal { spec: String, reason: String },
    /// A count, size or time outside its limit (see [`crate::core::limits`]).
    #[error("{name} = {} is out of range {range}: {why}", shorten(value))]
    OutOfRange {
        name: String,
        value: String,
        range: String,
        why: String,
    },
    /// A text given for a count or a real quantity that is not one (see
    /// [`crate::core::limits::CountLimit::parse`]); `name` is the quantity.
    #[error("{message}")]
    NotANumber { name: String, message: String },
    /// A parameter that is not valid for another reason.
    #[error("invalid {name}: {reason}")]
    Parameter { name: String, reason: String },
    /// A file that cannot be read or written as asked.
    #[error("{path}: {reason}")]
    File { path: String, reason: String },
    /// A preset file or preset that is malformed or unknown.
    #[error("preset error: {0}")]
    Preset(String),
    /// A part of a result that cannot be computed; callers that can go on without it turn
    /// this into a [`crate::core::warning::Warning::Unresolved`].
    #[error("{0}")]
    Unresolved(Unresolved),
    /// A deadline passed inside an output; runs of outputs stop there with the outputs done.
    #[error("the time budget ran out")]
    Deadline,
    /// The job was cancelled before it finished.
    #[error("cancelled")]
    Cancelled,
}

impl CoreError {
    /// Shorthand for [`CoreError::Parameter`].
    pub fn parameter(name: &str, reason: impl Into<String>) -> Self {
        CoreError::Parameter {
            name: name.to_string(),
            reason: reason.into(),
        }
    }
}

/// Result alias for the core.
pub type Result<T> = std::result::Result<T, CoreError>;
