//! The mathematics of ris-lab: functions, proposals, resampling, densities. No GUI types.

pub mod density;
pub mod domain;
pub mod error;
pub mod estimators;
pub mod explainer;
pub mod expr;
pub mod files;
pub mod function;
pub mod lesson;
pub mod limits;
pub mod merge;
pub mod num;
pub mod parallel;
pub mod preset;
pub mod problem;
pub mod proposal;
pub mod proposal_spec;
pub mod quadrature;
pub mod sample;
pub mod sampling;
pub mod scene;
pub mod simd;
pub mod sir;
pub mod stability;
pub mod text;
pub mod tradeoff;
pub mod unresolved;
pub mod warning;

pub use domain::Domain;
pub use error::{CoreError, Result};
pub use expr::Expr;
pub use function::Func;
pub use preset::{Preset, Presets};
pub use problem::{Problem, ProblemSpec};
pub use proposal::Proposal;
pub use proposal_spec::ProposalSpec;
