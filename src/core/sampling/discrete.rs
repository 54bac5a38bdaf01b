//! Discrete selection by weight: the one selection routine of batch SIR, the scene's RIS and
//! the explainer ([`Total::of`] then [`Total::pick`]).
//!
//! The weights are summed in [`LANES`] interleaved lanes (lane l holds the weights j ≡ l
//! mod LANES, each lane summed in order), so that the sum vectorises with the same bits at
//! every vector level; a pick walks the lanes, then the weights of one lane. Candidate j is
//! chosen with probability w_j / Σw, as by one prefix-sum search.

use pulp::{Simd, WithSimd};

use super::reservoir::pow2;
use crate::core::simd;

/// Interleaved partial sums of [`Total`].
pub const LANES: usize = 8;

/// The sum of a block of weights (finite, ≥ 0) as (sum, scale), the true total being
/// sum · scale, with its lane sums (scaled alike): when the plain sum overflows, the
/// weights are summed divided by the largest one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Total {
    pub sum: f64,
    pub scale: f64,
    lanes: [f64; LANES],
}

/// The lane sums of `ws / scale` (inlined into the caller's vector level).
#[inline(always)]
fn lanes_of(ws: &[f64], scale: f64) -> [f64; LANES] {
    let mut acc = [0.0; LANES];
    let chunks = ws.chunks_exact(LANES);
    let rest = chunks.remainder();
    if scale == 1.0 {
        for c in chunks {
            for l in 0..LANES {
                acc[l] += c[l];
            }
        }
        for (l, w) in rest.iter().enumerate() {
            acc[l] += w;
        }
    } else {
        for c in chunks {
            for l in 0..LANES {
                acc[l] += c[l] / scale;
            }
        }
        for (l, w) in rest.iter().enumerate() {
            acc[l] += w / scale;
        }
    }
    acc
}

/// The lane sums of `ws / scale`, on the current vector level.
#[inline(always)]
fn lane_sums(ws: &[f64], scale: f64) -> [f64; LANES] {
    struct Lanes<'a>(&'a [f64], f64);
    impl WithSimd for Lanes<'_> {
        type Output = [f64; LANES];
        #[inline(always)]
        fn with_simd<S: Simd>(self, _: S) -> [f64; LANES] {
            lanes_of(self.0, self.1)
        }
    }
    simd::dispatch(Lanes(ws, scale))
}

/// Lane sums to a [`Total`], or None when their sum overflows (then the weights must be
/// summed scaled).
#[inline(always)]
fn unscaled(lanes: [f64; LANES]) -> Option<Total> {
    let sum = lanes.iter().fold(0.0, |a, b| a + b);
    (!sum.is_infinite()).then_some(Total {
        sum,
        scale: 1.0,
        lanes,
    })
}

impl Total {
    /// The total of `ws`.
    #[inline]
    pub fn of(ws: &[f64]) -> Total {
        if let Some(t) = unscaled(lane_sums(ws, 1.0)) {
            return t;
        }
        Total::scaled(ws)
    }

    /// The totals of `ws`'s consecutive segments of `m` weights (the last one may be
    /// shorter) into `out`, in one pass on the current vector level: each is
    /// [`Total::of`] its segment, bit for bit — the group of outputs of batch SIR pays one
    /// dispatch, not one per output.
    pub fn of_each(ws: &[f64], m: usize, out: &mut Vec<Total>) {
        struct Each<'a>(&'a [f64], usize, &'a mut Vec<Total>);
        impl WithSimd for Each<'_> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: Simd>(self, _: S) {
                for seg in self.0.chunks(self.1.max(1)) {
                    self.2
                        .push(unscaled(lanes_of(seg, 1.0)).unwrap_or_else(|| Total::scaled(seg)));
                }
            }
        }
        out.clear();
        simd::dispatch(Each(ws, m, out))
    }

    /// The total of weights whose plain sum overflows: summed divided by the largest.
    #[cold]
    fn scaled(ws: &[f64]) -> Total {
        let wmax = ws.iter().cloned().fold(0.0f64, f64::max);
        let lanes = lane_sums(ws, wmax);
        Total {
            sum: lanes.iter().fold(0.0, |a, b| a + b),
            scale: wmax,
            lanes,
        }
    }

    /// The true total sum · scale (∞ when it exceeds f64).
    pub fn value(&self) -> f64 {
        self.sum * self.scale
    }

    /// The weight chosen by `u` ∈ [0, 1): index j with probability w_j / Σw (None when every
    /// weight is 0; a zero weight is never chosen). `ws` are the weights summed.
    #[inline]
    pub fn pick(&self, ws: &[f64], u: f64) -> Option<usize> {
        if !(self.sum > 0.0) {
            return None;
        }
        let target = u * self.sum;
        let mut acc = 0.0;
        let mut lane = LANES;
        let mut caught = false;
        for (l, s) in self.lanes.iter().enumerate() {
            if *s > 0.0 {
                lane = l;
                if target < acc + s {
                    caught = true;
                    break;
                }
                acc += s;
            }
        }
        let w = |j: usize| {
            if self.scale == 1.0 {
                ws[j]
            } else {
                ws[j] / self.scale
            }
        };
        let mut last = None;
        for j in (lane..ws.len()).step_by(LANES) {
            if w(j) > 0.0 {
                acc += w(j);
                last = Some(j);
                if caught && target < acc {
                    return last;
                }
            }
        }
        // Rounding carried the target to the total (or to the end of the lane): the last
        // positive weight of the lane.
        last
    }
}

/// (m, e) with v = m · 2^e and m ∈ [1, 2), for a positive normal v.
pub fn split_exponent(v: f64) -> (f64, i32) {
    let e = ((v.to_bits() >> 52) & 0x7ff) as i32 - 1023;
    (v * pow2(-e), e)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each weight is chosen exactly over its share of [0, 1): sweeping u finely, the
    /// counts are the weights (up to the sweep's resolution), zeros are never chosen.
    /// The totals of a group's segments are each segment's own total, bit for bit, also for
    /// a short last segment and a segment whose plain sum overflows.
    #[test]
    fn totals_of_segments_are_the_segments_totals() {
        let mut ws: Vec<f64> = (0..203).map(|i| ((i * 37) % 11) as f64 * 0.3).collect();
        ws[40..45].copy_from_slice(&[f64::MAX; 5]);
        for m in [1usize, 3, 8, 32, 50, 203, 500] {
            let mut got = Vec::new();
            Total::of_each(&ws, m, &mut got);
            let want: Vec<Total> = ws.chunks(m).map(Total::of).collect();
            assert_eq!(got, want, "m = {m}");
            assert!(got.iter().any(|t| t.scale != 1.0) || m < 2, "m = {m}");
        }
    }

    #[test]
    fn picks_in_proportion_across_lanes() {
        let ws: Vec<f64> = (0..37)
            .map(|j| if j % 5 == 3 { 0.0 } else { (j % 7 + 1) as f64 })
            .collect();
        let t = Total::of(&ws);
        let total: f64 = ws.iter().sum();
        assert_eq!(t.value(), total);
        let steps = 1_000_000;
        let mut counts = vec![0u32; ws.len()];
        for i in 0..steps {
            let u = (i as f64 + 0.5) / steps as f64;
            counts[t.pick(&ws, u).unwrap()] += 1;
        }
        for (j, (c, w)) in counts.iter().zip(&ws).enumerate() {
            let want = w / total * steps as f64;
            assert!((*c as f64 - want).abs() <= 1.0, "{j}: {c} vs {want}");
        }
        assert_eq!(Total::of(&[0.0; 9]).pick(&[0.0; 9], 0.3), None);
        // The top of the range picks the last positive weight, never a zero after it.
        let ws = [1.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(Total::of(&ws).pick(&ws, 1.0), Some(1));
        // Beyond f64's range the sums are scaled by the largest weight.
        let ws = [f64::MAX, 0.0, f64::MAX / 2.0];
        let t = Total::of(&ws);
        assert_eq!((t.sum, t.scale), (1.5, f64::MAX));
        assert_eq!(t.pick(&ws, 0.6), Some(0));
        assert_eq!(t.pick(&ws, 0.7), Some(2));
    }

    #[test]
    fn exponents_split() {
        assert_eq!(split_exponent(12.0), (1.5, 3));
        assert_eq!(split_exponent(f64::MAX).1, 1023);
    }
}
