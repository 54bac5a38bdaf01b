//! Histograms and running moments of samples.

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

/// Count, mean and sum of squared deviations, merged exactly in a fixed order (Chan et al.).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Moments {
    pub count: u64,
    pub mean: f64,
    pub m2: f64,
}

impl Moments {
    /// Adds one value (Welford).
    #[inline]
    pub fn add(&mut self, x: f64) {
        self.count += 1;
        let d = x - self.mean;
        self.mean += d / self.count as f64;
        self.m2 += d * (x - self.mean);
    }

    /// Adds another set of moments.
    pub fn merge(&mut self, o: &Moments) {
        if o.count == 0 {
            return;
        }
        if self.count == 0 {
            *self = *o;
            return;
        }
        let (na, nb) = (self.count as f64, o.count as f64);
        let n = na + nb;
        let d = o.mean - self.mean;
        // Fractions first: d · count would overflow for values near f64::MAX.
        self.mean += d * (nb / n);
        self.m2 += o.m2 + d * d * (na * (nb / n));
        self.count += o.count;
    }

    /// Sample variance (n − 1 in the denominator; 0 for fewer than two values).
    pub fn variance(&self) -> f64 {
        if self.count < 2 {
            0.0
        } else {
            (self.m2 / (self.count - 1) as f64).max(0.0)
        }
    }

    /// Sample standard deviation.
    pub fn sd(&self) -> f64 {
        self.variance().sqrt()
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

    #[test]
    fn moments_merge_like_sequential() {
        let xs: Vec<f64> = (0..100)
            .map(|i| (i as f64 * 0.37).sin() * 10.0 + 3.0)
            .collect();
        let mut all = Moments::default();
        xs.iter().for_each(|&x| all.add(x));
        let (mut a, mut b) = (Moments::default(), Moments::default());
        xs[..37].iter().for_each(|&x| a.add(x));
        xs[37..].iter().for_each(|&x| b.add(x));
        a.merge(&b);
        assert!((a.mean - all.mean).abs() < 1e-12);
        assert!((a.variance() - all.variance()).abs() < 1e-10);
    }
}
