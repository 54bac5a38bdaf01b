//! One writer per result type, for the command line and the app alike: CSV and JSON of
//! sampled distributions, estimates, trade-off sweeps, scene renderings and animations, and the tables the command line
//! prints, one file per result type. Numbers are written by
//! [`Num`](crate::core::num::Num) (shortest exact text, exponent form for very small or
//! large values); a number that is absent or not finite is an empty CSV cell, a JSON `null`
//! or a `-` in a table (cells.rs), and the result's warnings say why.

mod animation;
mod cells;
mod estimates;
mod explainer;
mod figure;
mod sample;
mod scene;
mod sweep;
mod tradeoff;

pub use animation::Animation;
pub use cells::{cell, fixed, json_num, or_dash};
pub use estimates::{ESTIMATES_HEADER, estimate_json, estimates_csv, estimates_table};
pub use explainer::explainer_csv;
pub use figure::figure_csv;
pub use sample::Distribution;
pub use scene::SceneRenders;
pub use sweep::{
    SWEEP_HEADER, m_sweep_json, m_sweep_table, occluder_sweep_json, occluder_sweep_table,
    sweeps_csv,
};
pub use tradeoff::{TRADEOFF_HEADER, tradeoff_csv, tradeoff_json, tradeoff_table};
