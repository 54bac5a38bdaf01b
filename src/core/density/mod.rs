//! The curves a user compares: histogram of samples, kernel density estimate, and the exact
//! density of SIR output for finite M (and the normalised target, its M → ∞ limit).

pub mod exact;
pub mod histogram;
pub mod kde;
pub mod target;
mod x_quadrature;

pub use exact::ExactDensity;
pub use histogram::Histogram;
pub use kde::{Kde, KdeOptions};
pub use target::NormalizedTarget;

/// A curve tabulated on a grid.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Curve {
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
}

/// Total-variation distance ½∫|p − q| between two densities tabulated as bin averages
/// over bins of equal `width`.
pub fn total_variation(p: &[f64], q: &[f64], width: f64) -> f64 {
    0.5 * p.iter().zip(q).map(|(a, b)| (a - b).abs()).sum::<f64>() * width
}

/// Kullback–Leibler divergence KL(p ‖ q) = ∫ p ln(p/q) from bin averages over bins of equal
/// `width`; +∞ where p > 0 and q = 0.
pub fn kl_divergence(p: &[f64], q: &[f64], width: f64) -> f64 {
    p.iter()
        .zip(q)
        .map(|(&a, &b)| {
            if a <= 0.0 {
                0.0
            } else if b <= 0.0 {
                f64::INFINITY
            } else {
                a * (a / b).ln()
            }
        })
        .sum::<f64>()
        * width
}
