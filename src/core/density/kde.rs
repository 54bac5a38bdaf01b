//! Binned Gaussian kernel density estimates.

use serde::{Deserialize, Serialize};

use super::histogram::Histogram;
use crate::core::limits;
use crate::core::sampling::Moments;
use crate::core::warning::Warning;

/// How a kernel density estimate is formed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KdeOptions {
    /// Kernel standard deviation; `None` for Silverman's rule of thumb.
    pub bandwidth: Option<f64>,
    /// Reflect the samples at both ends of the domain (removes the boundary roll-off).
    pub reflect: bool,
    /// Points of the evaluation grid.
    pub points: usize,
}

impl Default for KdeOptions {
    fn default() -> Self {
        KdeOptions {
            bandwidth: None,
            reflect: false,
            points: 512,
        }
    }
}

/// A kernel density estimate tabulated on a grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Kde {
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    pub bandwidth: f64,
    /// Why the estimate may mislead: a rule-of-thumb bandwidth moved into
    /// [`limits::bandwidth`], a kernel narrower than the grid.
    #[serde(skip)]
    pub warnings: Vec<Warning>,
}

/// Silverman's rule of thumb 0.9 · min(sd, IQR/1.34) · n^(−1/5) (the IQR from `fine`).
pub fn silverman(fine: &Histogram, moments: &Moments) -> f64 {
    let n = moments.count.max(1) as f64;
    let sd = moments.sd();
    let iqr = fine.quantile(0.75) - fine.quantile(0.25);
    let spread = if iqr > 0.0 { sd.min(iqr / 1.34) } else { sd };
    let h = 0.9 * spread * n.powf(-0.2);
    if h > 0.0 {
        h
    } else {
        // All samples (nearly) equal: a kernel a few fine bins wide.
        2.0 * fine.width()
    }
}

/// The estimate from samples binned in `fine` (bins much narrower than the bandwidth),
/// normalised by `n` draws (null samples included, so the estimate's mass matches the
/// histogram's). Without reflection the grid extends 3 bandwidths past the domain. Silverman's
/// bandwidth (without `opts.bandwidth`) is moved into [`limits::bandwidth`], with a warning.
pub fn kde(fine: &Histogram, moments: &Moments, n: u64, opts: &KdeOptions) -> Kde {
    let (a, b) = (fine.lo(), fine.hi());
    let mut warnings = Vec::new();
    let h = match opts.bandwidth.filter(|h| *h > 0.0) {
        Some(h) => h,
        None => {
            let rule = silverman(fine, moments);
            let limit = limits::bandwidth(b - a, fine.bins());
            let h = limit.clamp(rule);
            if h != rule {
                warnings.push(Warning::BandwidthClamped {
                    rule,
                    used: h,
                    min: limit.min,
                    max: limit.max,
                });
            }
            h
        }
    };
    let (lo, hi) = if opts.reflect {
        (a, b)
    } else {
        (a - 3.0 * h, b + 3.0 * h)
    };
    let points = opts.points.max(2);
    let spacing = (hi - lo) / (points - 1) as f64;
    if h < 0.5 * spacing {
        warnings.push(Warning::KernelNarrowerThanGrid {
            bandwidth: h,
            spacing,
        });
    }
    let xs: Vec<f64> = (0..points)
        .map(|i| lo + (hi - lo) * i as f64 / (points - 1) as f64)
        .collect();
    let norm = 1.0 / (n.max(1) as f64 * h * (2.0 * std::f64::consts::PI).sqrt());
    let counts = fine.counts();
    let bw = fine.width();
    let reach = 8.0 * h;
    let kernel_sum = |x: f64| -> f64 {
        // Bins whose centres lie within `reach` of x.
        let first = (((x - reach - a) / bw).floor().max(0.0)) as usize;
        let last = ((((x + reach - a) / bw).ceil()).max(0.0) as usize).min(counts.len());
        let mut s = 0.0;
        for (k, &c) in counts.iter().enumerate().take(last).skip(first) {
            if c > 0 {
                let z = (x - fine.center(k)) / h;
                s += c as f64 * (-0.5 * z * z).exp();
            }
        }
        s
    };
    let ys = xs
        .iter()
        .map(|&x| {
            let mut s = kernel_sum(x);
            if opts.reflect {
                // Mirror images 2a − z and 2b − z contribute K(x − 2a + z) = K((2a − x) − z).
                s += kernel_sum(2.0 * a - x) + kernel_sum(2.0 * b - x);
            }
            s * norm
        })
        .collect();
    Kde {
        xs,
        ys,
        bandwidth: h,
        warnings,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uniform_samples(n: usize) -> (Histogram, Moments) {
        let mut fine = Histogram::new(0.0, 1.0, 4096);
        let mut m = Moments::default();
        for i in 0..n {
            let x = (i as f64 + 0.5) / n as f64;
            fine.add(x);
            m.add(x);
        }
        (fine, m)
    }

    #[test]
    fn silverman_for_uniform() {
        let (fine, m) = uniform_samples(100_000);
        let h = silverman(&fine, &m);
        // sd = 0.2887, IQR/1.34 = 0.373 → 0.9 · 0.2887 · 1e5^(−0.2) = 0.0260.
        assert!((h - 0.9 * (1.0f64 / 12.0).sqrt() * 1e5f64.powf(-0.2)).abs() < 1e-4);
    }

    #[test]
    fn boundary_rolloff_and_reflection() {
        let (fine, m) = uniform_samples(100_000);
        let plain = kde(&fine, &m, 100_000, &KdeOptions::default());
        let at = |k: &Kde, x: f64| {
            let i = k.xs.iter().position(|&v| v >= x).unwrap();
            k.ys[i]
        };
        // Half the mass at an edge, none far outside, ≈ 1 inside.
        assert!((at(&plain, 0.0) - 0.5).abs() < 0.03);
        assert!(at(&plain, -2.5 * plain.bandwidth) < 0.02);
        assert!((at(&plain, 0.5) - 1.0).abs() < 0.01);
        let mass: f64 = plain.ys.iter().sum::<f64>() * (plain.xs[1] - plain.xs[0]);
        assert!((mass - 1.0).abs() < 0.01, "{mass}");
        let refl = kde(
            &fine,
            &m,
            100_000,
            &KdeOptions {
                reflect: true,
                ..Default::default()
            },
        );
        assert!((at(&refl, 0.0) - 1.0).abs() < 0.02);
        assert!(refl.xs[0] == 0.0 && *refl.xs.last().unwrap() == 1.0);
    }
}
