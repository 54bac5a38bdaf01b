//! ris-lab: sampling importance resampling (SIR) and resampled importance sampling (RIS).

pub mod core;
