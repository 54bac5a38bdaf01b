//! Weighted reservoir sampling: one item of a stream kept with probability w / Σw, with
//! weight sums beyond f64's range, and merging of reservoirs built on the same arithmetic.

/// 2^k for the shifts used by [`Reservoir`] (0 below 2^-1074, ∞ above 2^1023).
#[inline]
pub(crate) fn pow2(k: i32) -> f64 {
    if k < -1074 { 0.0 } else { 2f64.powi(k) }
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
        self.offer(item, w, 0, w, 1, u)
    }

    /// Offers `item` standing for `count` items of total weight `w · 2^shift` (w ≥ 0 and
    /// finite, so totals beyond f64's range can be offered); `own` is the weight of `item`
    /// itself, kept as [`Reservoir::sample_weight`] if it is chosen. The choice is made with
    /// probability (offered weight) / (weight sum), as if the `count` items had been offered
    /// one by one and `item` were the one their own reservoir kept.
    #[inline]
    pub fn offer(&mut self, item: T, w: f64, shift: i32, own: f64, count: u64, u: f64) -> bool {
        let taken = self.offer_weights(w, shift, own, count, u);
        if taken {
            self.sample = Some(item);
        }
        taken
    }

    /// [`Reservoir::offer`]'s arithmetic without the item: whether the item would be taken
    /// (its weight is then kept as the sample's).
    #[inline]
    fn offer_weights(&mut self, w: f64, shift: i32, own: f64, count: u64, u: f64) -> bool {
        self.seen += count;
        if !(w > 0.0) {
            return false;
        }
        if shift > self.shift {
            self.rescale(shift);
        }
        let at = |me: &Self| {
            if shift == me.shift {
                w
            } else {
                w * pow2(shift - me.shift)
            }
        };
        let mut ws = at(self);
        let mut sum = self.sum + ws;
        if sum.is_infinite() {
            self.rescale(self.shift + SHIFT_STEP);
            ws = at(self);
            sum = self.sum + ws;
        }
        self.sum = sum;
        if u * sum < ws {
            self.sample_weight = if self.shift == 0 {
                own
            } else {
                own * pow2(-self.shift)
            };
            true
        } else {
            false
        }
    }

    /// Offers items `0..ws.len()` with weights `ws` (finite, ≥ 0) and fresh uniform
    /// numbers `us`, in order, exactly as [`Reservoir::add`] one after another would (the same
    /// choices, the same sums); `item(j)` makes the item j if it is kept. While the sum needs
    /// no rescaling this is one tight loop without calls. Returns the last item of the block
    /// that was kept, if one was.
    #[inline]
    pub fn add_block(
        &mut self,
        ws: &[f64],
        us: &[f64],
        item: impl Fn(usize) -> T,
    ) -> Option<usize> {
        let n = ws.len().min(us.len());
        if self.shift == 0 {
            let (mut sum, mut pick, mut own) = (self.sum, usize::MAX, 0.0);
            for j in 0..n {
                let w = ws[j];
                let s = sum + w;
                // As in `offer`: a zero weight leaves the sum and is never taken.
                if us[j] * s < w {
                    pick = j;
                    own = w;
                }
                sum = s;
            }
            if sum.is_finite() {
                self.sum = sum;
                self.seen += n as u64;
                if pick != usize::MAX {
                    self.sample = Some(item(pick));
                    self.sample_weight = own;
                    return Some(pick);
                }
                return None;
            }
        }
        let mut picked = None;
        for j in 0..n {
            if self.offer_weights(ws[j], 0, ws[j], 1, us[j]) {
                self.sample = Some(item(j));
                picked = Some(j);
            }
        }
        picked
    }

    /// Counts `count` items of weight 0 (never selected).
    #[inline]
    pub fn offer_none(&mut self, count: u64) {
        self.seen += count;
    }

    fn rescale(&mut self, shift: i32) {
        let f = pow2(self.shift - shift);
        self.sum *= f;
        self.sample_weight *= f;
        self.shift = shift;
    }

    /// Combines another reservoir into this one as if all its items had been offered here;
    /// `u` is a fresh uniform number. Its kept sample is offered with its whole weight sum
    /// and keeps its own weight.
    pub fn merge(&mut self, other: Reservoir<T>, u: f64) {
        let own = other.sample_weight();
        match other.sample {
            Some(item) => {
                self.offer(item, other.sum, other.shift, own, other.seen, u);
            }
            None => self.seen += other.seen,
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A block is offered exactly as its items one by one: the same choices and sums, also
    /// with zero weights and with sums that need rescaling beyond f64's range.
    #[test]
    fn blocks_are_offered_like_single_items() {
        let mut u = 0.137f64;
        let mut next = || {
            u = (u * 997.0 + 0.31).fract();
            u
        };
        for ws in [
            vec![0.5, 0.0, 2.0, 1.0, 0.0, 3.0, 0.25, 7.0],
            vec![f64::MAX, 1.0, f64::MAX, 0.0, f64::MAX / 3.0, 5.0],
            vec![0.0; 5],
        ] {
            let us: Vec<f64> = ws.iter().map(|_| next()).collect();
            let (mut a, mut b) = (Reservoir::<usize>::new(), Reservoir::<usize>::new());
            // A first block, then the same block again (the second starts from a sum).
            for _ in 0..2 {
                for (j, (w, u)) in ws.iter().zip(&us).enumerate() {
                    a.add(j, *w, *u);
                }
                b.add_block(&ws, &us, |j| j);
                assert_eq!(a, b, "{ws:?}");
            }
        }
    }
    use crate::core::sampling::chunk_rng;
    use rand::RngExt;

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
}
