//! ris-lab: sampling importance resampling (SIR) and resampled importance sampling (RIS).

#[cfg(feature = "gui")]
pub mod app;
pub mod core;
pub mod report;
pub mod worker;
