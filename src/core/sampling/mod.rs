//! The sampling building blocks, each in one place with its own tests (in the spirit of
//! pbrt-v4's `util/sampling.h`): discrete selection from cumulative weights, the alias table,
//! one piecewise-constant 1-D distribution, the weighted reservoir, batch selection in
//! blocks of bounded size (batch and streaming selection), the RIS estimate of an output,
//! running moments, and the random streams and seeds.
//! SIR, the estimators, the explainer and the scene are built from these.

pub mod alias;
pub mod batch;
pub mod discrete;
pub mod moments;
pub mod piecewise;
pub mod reservoir;
pub mod ris;
pub mod rng;

pub use alias::AliasTable;
pub use batch::{BLOCK, Blocks, Selection, select_batch, select_streaming};
pub use discrete::{LANES, Total, split_exponent};
pub use moments::Moments;
pub use piecewise::PiecewiseConstant1D;
pub use reservoir::Reservoir;
pub use ris::ris_estimate;
pub use rng::{ChunkRng, Uniforms, chunk_rng, derive_seed, run_seed};
