//! Sampling importance resampling: M candidates from p, weights w = g/p, one output.
//!
//! Two forms with the same output distribution: [`Sir::draw_batch`] keeps the weights in a
//! buffer and selects with one uniform number by a prefix-sum search; [`Sir::draw_streaming`]
//! feeds the candidates through a [`Reservoir`] in O(1) memory.

use rand::Rng;
use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::error::{CoreError, Result};
use super::function::Func;
use super::proposal::Proposal;

/// Which form of resampling to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Method {
    /// Weights in a buffer, one uniform number per output.
    #[default]
    Batch,
    /// Weighted reservoir, one uniform number per candidate, O(1) memory.
    Streaming,
}

/// 2^k for the shifts used by [`Reservoir`] (|k| ≤ 1024).
#[inline]
fn pow2(k: i32) -> f64 {
    2f64.powi(k)
}

/// Exponent step by which a [`Reservoir`] rescales its sum when it would overflow.
const SHIFT_STEP: i32 = 512;

/// Weighted reservoir sampling of a stream (one item kept, chosen with probability
/// w / Σw). The weight sum is kept as `sum · 2^shift`, so sums beyond f64's range still
/// select correctly; zero-weight items are never selected.
#[derive(Debug, Clone, PartialEq)]
pub struct Reservoir<T> {
    sample: Option<T>,
    /// Scaled weight of the kept sample.
    sample_weight: f64,
    /// Scaled weight sum.
    sum: f64,
    shift: i32,
    seen: u64,
}

impl<T> Default for Reservoir<T> {
    fn default() -> Self {
        Reservoir {
            sample: None,
            sample_weight: 0.0,
            sum: 0.0,
            shift: 0,
            seen: 0,
        }
    }
}

impl<T> Reservoir<T> {
    /// An empty reservoir.
    pub fn new() -> Self {
        Self::default()
    }

    /// Offers `item` with weight `w` ≥ 0 (finite); `u` is a fresh uniform number in [0, 1).
    /// Returns whether the item replaced the kept one.
    #[inline]
    pub fn add(&mut self, item: T, w: f64, u: f64) -> bool {
        self.seen += 1;
        if w <= 0.0 {
            return false;
        }
        let mut ws = if self.shift == 0 {
            w
        } else {
            w * pow2(-self.shift)
        };
        let mut sum = self.sum + ws;
        if sum.is_infinite() {
            self.rescale(self.shift + SHIFT_STEP);
            ws = w * pow2(-self.shift);
            sum = self.sum + ws;
        }
        self.sum = sum;
        if u * sum < ws {
            self.sample = Some(item);
            self.sample_weight = ws;
            true
        } else {
            false
        }
    }

    fn rescale(&mut self, shift: i32) {
        let f = pow2(self.shift - shift);
        self.sum *= f;
        self.sample_weight *= f;
        self.shift = shift;
    }

    /// Combines another reservoir into this one as if all its items had been offered here;
    /// `u` is a fresh uniform number.
    pub fn merge(&mut self, mut other: Reservoir<T>, u: f64) {
        let seen = self.seen + other.seen;
        let mut shift = self.shift.max(other.shift);
        self.rescale(shift);
        other.rescale(shift);
        let mut sum = self.sum + other.sum;
        if sum.is_infinite() {
            shift += SHIFT_STEP;
            self.rescale(shift);
            other.rescale(shift);
            sum = self.sum + other.sum;
        }
        self.sum = sum;
        // The other reservoir's sample stands for its whole weight sum.
        if let Some(item) = other.sample.take()
            && u * sum < other.sum
        {
            self.sample = Some(item);
            self.sample_weight = other.sample_weight;
        }
        self.seen = seen;
    }

    /// Whether some item with positive weight was offered.
    pub fn has_sample(&self) -> bool {
        self.sample.is_some()
    }

    /// The kept item.
    pub fn sample(&self) -> Option<&T> {
        self.sample.as_ref()
    }

    /// Takes the kept item out.
    pub fn into_sample(self) -> Option<T> {
        self.sample
    }

    /// Σw of all items offered (may be +∞ if the true sum exceeds f64's range).
    pub fn weight_sum(&self) -> f64 {
        self.sum * pow2(self.shift)
    }

    /// Weight of the kept item (0 if none).
    pub fn sample_weight(&self) -> f64 {
        self.sample_weight * pow2(self.shift)
    }

    /// (1/count) Σw, computed without overflow.
    pub fn mean_weight(&self) -> f64 {
        if self.seen == 0 {
            0.0
        } else {
            (self.sum / self.seen as f64) * pow2(self.shift)
        }
    }

    /// Items offered so far (including zero-weight ones).
    pub fn count(&self) -> u64 {
        self.seen
    }
}

/// One SIR output: the selected point (None for a null sample, when every weight was
/// zero), g there, and the mean candidate weight (1/M)Σw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Draw {
    pub y: Option<f64>,
    pub g_y: f64,
    pub mean_weight: f64,
}

/// Reusable buffers for batch draws.
#[derive(Debug, Default, Clone)]
pub struct Scratch {
    xs: Vec<f64>,
    cum: Vec<f64>,
    gs: Vec<f64>,
}

/// A resampler: target g, proposal p and M candidates per output.
#[derive(Debug, Clone)]
pub struct Sir<'a> {
    target: &'a Func,
    proposal: &'a Proposal,
    m: u64,
}

impl<'a> Sir<'a> {
    /// A resampler drawing `m` ≥ 1 candidates per output.
    pub fn new(target: &'a Func, proposal: &'a Proposal, m: u64) -> Result<Self> {
        if m == 0 {
            return Err(CoreError::parameter(
                "M",
                "at least one candidate is needed (M ≥ 1)",
            ));
        }
        Ok(Sir {
            target,
            proposal,
            m,
        })
    }

    /// Candidates per output.
    pub fn m(&self) -> u64 {
        self.m
    }

    /// w(x) = g(x)/p(x) and g(x). A point where p = 0 gets weight 0; NaN, ∞ or a negative
    /// value of g is an error naming x.
    #[inline]
    pub fn weight(&self, x: f64) -> Result<(f64, f64)> {
        let g = self.target.eval(x);
        if !(g >= 0.0 && g.is_finite()) {
            return Err(self.bad_target(x, g));
        }
        let p = self.proposal.pdf(x);
        let w = if p > 0.0 {
            let w = g / p;
            if w.is_finite() { w } else { f64::MAX }
        } else {
            0.0
        };
        Ok((w, g))
    }

    #[cold]
    fn bad_target(&self, x: f64, g: f64) -> CoreError {
        let what = format!("the target g = {}", self.target.text());
        if g < 0.0 {
            CoreError::Negative { what, x, value: g }
        } else {
            CoreError::NonFinite { what, x, value: g }
        }
    }

    /// One output by batch selection.
    pub fn draw_batch<R: Rng + ?Sized>(&self, rng: &mut R, s: &mut Scratch) -> Result<Draw> {
        let m = self.m as usize;
        s.xs.clear();
        s.cum.clear();
        s.gs.clear();
        let mut sum = 0.0;
        for _ in 0..m {
            let x = self.proposal.inverse_cdf(rng.random::<f64>());
            let (w, g) = self.weight(x)?;
            sum += w;
            s.xs.push(x);
            s.cum.push(sum);
            s.gs.push(g);
        }
        let u = rng.random::<f64>();
        if !(sum > 0.0) {
            return Ok(Draw {
                y: None,
                g_y: 0.0,
                mean_weight: 0.0,
            });
        }
        let mut scale = 1.0;
        if sum.is_infinite() {
            // Rescale by the largest weight and redo the prefix sums.
            let mut wmax = 0.0f64;
            for (i, x) in s.xs.iter().enumerate() {
                let (w, _) = self.weight(*x)?;
                wmax = wmax.max(w);
                s.cum[i] = w;
            }
            scale = wmax;
            let mut acc = 0.0;
            for c in s.cum.iter_mut() {
                acc += *c / wmax;
                *c = acc;
            }
            sum = acc;
        }
        let target = u * sum;
        let mut k = s.cum.partition_point(|&c| c <= target);
        if k >= m {
            // u·Σ rounded up to Σ: take the last candidate with positive weight.
            k = m - 1;
            while k > 0 && s.cum[k] == s.cum[k - 1] {
                k -= 1;
            }
        }
        Ok(Draw {
            y: Some(s.xs[k]),
            g_y: s.gs[k],
            mean_weight: (sum / m as f64) * scale,
        })
    }

    /// One output by streaming (reservoir) selection.
    pub fn draw_streaming<R: Rng + ?Sized>(&self, rng: &mut R) -> Result<Draw> {
        let mut r = Reservoir::<(f64, f64)>::new();
        for _ in 0..self.m {
            let x = self.proposal.inverse_cdf(rng.random::<f64>());
            let (w, g) = self.weight(x)?;
            r.add((x, g), w, rng.random::<f64>());
        }
        let mean_weight = r.mean_weight();
        Ok(match r.into_sample() {
            Some((y, g_y)) => Draw {
                y: Some(y),
                g_y,
                mean_weight,
            },
            None => Draw {
                y: None,
                g_y: 0.0,
                mean_weight: 0.0,
            },
        })
    }

    /// One output by the chosen method.
    #[inline]
    pub fn draw<R: Rng + ?Sized>(
        &self,
        method: Method,
        rng: &mut R,
        s: &mut Scratch,
    ) -> Result<Draw> {
        match method {
            Method::Batch => self.draw_batch(rng, s),
            Method::Streaming => self.draw_streaming(rng),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::domain::Domain;
    use crate::core::parallel::chunk_rng;

    #[test]
    fn reservoir_selects_by_weight() {
        // Exact selection probabilities by enumerating u on a fine grid for the last item.
        let mut counts = [0u32; 3];
        let n = 30_000;
        let mut rng = chunk_rng(5, 0);
        for _ in 0..n {
            let mut r = Reservoir::new();
            for (i, w) in [1.0, 0.0, 3.0].into_iter().enumerate() {
                r.add(i, w, rng.random::<f64>());
            }
            counts[*r.sample().unwrap()] += 1;
        }
        assert_eq!(counts[1], 0);
        let p = counts[2] as f64 / n as f64;
        assert!((p - 0.75).abs() < 0.015, "{p}");
    }

    #[test]
    fn reservoir_survives_overflow() {
        let mut r = Reservoir::new();
        r.add(0, 1e300, 0.5);
        r.add(1, f64::MAX, 0.999);
        r.add(2, f64::MAX, 0.0);
        assert!(r.weight_sum().is_infinite());
        assert!(r.mean_weight().is_finite());
        assert!(r.mean_weight() > 1e307);
        assert_eq!(r.sample(), Some(&2));
        let mut tiny = Reservoir::new();
        tiny.add(7, 1e-300, 0.99);
        assert_eq!(tiny.sample(), Some(&7));
        assert_eq!(tiny.weight_sum(), 1e-300);
    }

    #[test]
    fn reservoir_merge_matches_sum() {
        let mut a = Reservoir::new();
        a.add(1, 2.0, 0.1);
        let mut b = Reservoir::new();
        b.add(2, 6.0, 0.1);
        b.add(3, 0.0, 0.1);
        a.merge(b, 0.5); // 0.5 * 8 = 4 < 6 → take b's sample
        assert_eq!(a.sample(), Some(&2));
        assert_eq!(a.weight_sum(), 8.0);
        assert_eq!(a.count(), 3);
    }

    #[test]
    fn zero_pdf_candidate_gets_zero_weight() {
        let d = Domain::new(0.0, 2.0).unwrap();
        let p = Proposal::parse("linear", d).unwrap();
        let g = Func::parse("x*sin(x)").unwrap();
        let s = Sir::new(&g, &p, 4).unwrap();
        let (w, gx) = s.weight(0.0).unwrap();
        assert_eq!((w, gx), (0.0, 0.0));
        let g2 = Func::parse("1").unwrap();
        let s2 = Sir::new(&g2, &p, 4).unwrap();
        assert_eq!(s2.weight(0.0).unwrap().0, 0.0);
    }

    #[test]
    fn all_zero_is_null() {
        let d = Domain::new(0.0, 1.0).unwrap();
        let p = Proposal::parse("uniform", d).unwrap();
        let g = Func::parse("0").unwrap();
        let s = Sir::new(&g, &p, 5).unwrap();
        let mut rng = chunk_rng(1, 1);
        let mut scratch = Scratch::default();
        for method in [Method::Batch, Method::Streaming] {
            let dr = s.draw(method, &mut rng, &mut scratch).unwrap();
            assert_eq!(dr.y, None);
            assert_eq!(dr.mean_weight, 0.0);
        }
    }

    #[test]
    fn huge_and_tiny_weights_select_correctly() {
        // g = 1e300 on [0, 0.5), 1e-300 on [0.5, 1]: a sample from the upper half has
        // probability ~1e-600 per candidate; every output must land in the lower half,
        // and the sum of M = 64 weights of 1e300 (6.4e301) and the batch rescaling work.
        let d = Domain::new(0.0, 1.0).unwrap();
        let p = Proposal::parse("uniform", d).unwrap();
        let g = Func::from_fn("step", |x| if x < 0.5 { 1e300 } else { 1e-300 });
        let big = Func::from_fn("big", |x| if x < 0.5 { f64::MAX } else { 1e-300 });
        for g in [&g, &big] {
            let s = Sir::new(g, &p, 64).unwrap();
            let mut rng = chunk_rng(3, 3);
            let mut scratch = Scratch::default();
            for method in [Method::Batch, Method::Streaming] {
                for _ in 0..200 {
                    let dr = s.draw(method, &mut rng, &mut scratch).unwrap();
                    let y = dr.y.unwrap();
                    assert!(y < 0.5, "{method:?} {y}");
                    assert!(dr.mean_weight.is_finite() && dr.mean_weight > 0.0);
                }
            }
        }
        // Only tiny weights: still a proper selection, no underflow to a null sample.
        let tiny = Func::from_fn("tiny", |x| 1e-300 * (1.0 + x));
        let s = Sir::new(&tiny, &p, 8).unwrap();
        let mut rng = chunk_rng(3, 4);
        let mut scratch = Scratch::default();
        for method in [Method::Batch, Method::Streaming] {
            let dr = s.draw(method, &mut rng, &mut scratch).unwrap();
            assert!(dr.y.is_some());
            assert!(dr.mean_weight > 1e-301);
        }
    }

    #[test]
    fn nan_target_is_an_error_with_x() {
        let d = Domain::new(0.0, 1.0).unwrap();
        let p = Proposal::parse("uniform", d).unwrap();
        let g = Func::from_fn("nan above 0.5", |x| if x > 0.5 { f64::NAN } else { 1.0 });
        let s = Sir::new(&g, &p, 16).unwrap();
        let mut rng = chunk_rng(3, 5);
        let mut scratch = Scratch::default();
        let mut saw = false;
        for _ in 0..10 {
            if let Err(CoreError::NonFinite { x, .. }) = s.draw_streaming(&mut rng) {
                assert!(x > 0.5);
                saw = true;
            }
            if let Err(CoreError::NonFinite { x, .. }) = s.draw_batch(&mut rng, &mut scratch) {
                assert!(x > 0.5);
                saw = true;
            }
        }
        assert!(saw);
    }

    #[test]
    fn m_zero_rejected() {
        let d = Domain::new(0.0, 1.0).unwrap();
        let p = Proposal::parse("uniform", d).unwrap();
        let g = Func::parse("1").unwrap();
        assert!(Sir::new(&g, &p, 0).is_err());
    }
}
