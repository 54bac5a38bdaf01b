//! Histograms of samples.

use serde::{Deserialize, Serialize};

/// Counts of samples in equal bins of [lo, hi] (a sample at hi goes to the last bin).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Histogram {
    lo: f64,
    hi: f64,
    counts: Vec<u64>,
}

impl Histogram {
    /// An empty histogram with `bins` ≥ 1 bins on [lo, hi].
    pub fn new(lo: f64, hi: f64, bins: usize) -> Histogram {
        Histogram {
            lo,
            hi,
            counts: vec![0; bins.max(1)],
        }
    }

    /// Counts one sample; samples outside [lo, hi] are ignored.
    #[inline]
    pub fn add(&mut self, x: f64) {
        if let Some(k) = self.bin_of(x) {
            self.counts[k] += 1;
        }
    }

    /// The bin holding `x`, if inside.
    #[inline]
    pub fn bin_of(&self, x: f64) -> Option<usize> {
        if !(x >= self.lo && x <= self.hi) {
            return None;
        }
        let n = self.counts.len();
        let k = ((x - self.lo) / (self.hi - self.lo) * n as f64) as usize;
        Some(k.min(n - 1))
    }

    /// Adds another histogram with the same bins.
    pub fn merge(&mut self, other: &Histogram) {
        for (a, b) in self.counts.iter_mut().zip(&other.counts) {
            *a += b;
        }
    }

    /// Number of bins.
    pub fn bins(&self) -> usize {
        self.counts.len()
    }

    /// Lower end.
    pub fn lo(&self) -> f64 {
        self.lo
    }

    /// Upper end.
    pub fn hi(&self) -> f64 {
        self.hi
    }

    /// Width of one bin.
    pub fn width(&self) -> f64 {
        (self.hi - self.lo) / self.counts.len() as f64
    }

    /// Lower edge of bin `k` (k = bins gives hi).
    pub fn edge(&self, k: usize) -> f64 {
        if k >= self.counts.len() {
            self.hi
        } else {
            self.lo + self.width() * k as f64
        }
    }

    /// Centre of bin `k`.
    pub fn center(&self, k: usize) -> f64 {
        self.lo + self.width() * (k as f64 + 0.5)
    }

    /// The counts.
    pub fn counts(&self) -> &[u64] {
        &self.counts
    }

    /// Sum of counts.
    pub fn total(&self) -> u64 {
        self.counts.iter().sum()
    }

    /// Density per bin: count / (n · width), with `n` all draws including null samples.
    pub fn density(&self, n: u64) -> Vec<f64> {
        let s = 1.0 / (n.max(1) as f64 * self.width());
        self.counts.iter().map(|&c| c as f64 * s).collect()
    }

    /// The `q`-quantile (0 ≤ q ≤ 1) of the binned samples, linear within a bin.
    pub fn quantile(&self, q: f64) -> f64 {
        let total = self.total();
        if total == 0 {
            return 0.5 * (self.lo + self.hi);
        }
        let target = q.clamp(0.0, 1.0) * total as f64;
        let mut acc = 0.0;
        for (k, &c) in self.counts.iter().enumerate() {
            let next = acc + c as f64;
            if next >= target && c > 0 {
                let frac = (target - acc) / c as f64;
                return self.edge(k) + frac * self.width();
            }
            acc = next;
        }
        self.hi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_and_density() {
        let mut h = Histogram::new(0.0, 1.0, 4);
        for x in [0.0, 0.1, 0.3, 0.99, 1.0, 1.5, -0.1] {
            h.add(x);
        }
        assert_eq!(h.counts(), &[2, 1, 0, 2]);
        let d = h.density(10);
        assert_eq!(d[0], 2.0 / (10.0 * 0.25));
        assert!((h.quantile(0.5) - h.edge(1) - 0.125).abs() < 1e-12);
    }
}
