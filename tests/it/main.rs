//! The integration tests, as one test binary (one link of the egui/wgpu stack instead of
//! one per file): each module is one former `tests/*.rs` file.
//!
//! Every test that writes files gets its own temporary directory ([`common::temp_dir`]):
//! the tests of one binary share a process id, so a directory named after it is shared.

mod common;

#[cfg(feature = "gui")]
mod cli_export_flags;
#[cfg(feature = "gui")]
mod cli_gif;
mod cli_inputs;
mod cli_integrate;
mod cli_sample;
mod cli_scene;
mod cli_signals;
mod integration_stats;
mod properties;
mod scene;
mod scene_bias;
mod scene_motion;
mod stability;
mod statistical_sir;
mod tradeoff;
#[cfg(feature = "gui")]
mod ui;
