//! The sampling building blocks, each in one place with its own tests (in the spirit of
//! pbrt-v4's `util/sampling.h`): discrete selection from cumulative weights, the alias table,
//! one piecewise-constant 1-D distribution, the weighted reservoir, batch selection in
//! blocks of bounded size, and running moments.
//! SIR, the estimators, the explainer and the scene are built from these.

pub mod alias;
pub mod batch;
pub mod discrete;
pub mod moments;
pub mod piecewise;
pub mod reservoir;

pub use alias::AliasTable;
pub use batch::{BLOCK, Blocks, Selection, select_batch};
pub use discrete::{LANES, Total, split_exponent};
pub use moments::Moments;
pub use piecewise::PiecewiseConstant1D;
pub use reservoir::Reservoir;
