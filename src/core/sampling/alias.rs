//! Walker's alias table (Vose's construction): constant-time discrete sampling.

/// Walker's alias table: item i is drawn with probability weight_i / Σ weight, in O(1) with
/// one uniform number.
#[derive(Debug, Clone)]
pub struct AliasTable {
    slots: Vec<Slot>,
}

/// One slot of an alias table, with the probabilities of both its items, so that a draw
/// learns its item's probability from the one slot it reads (as pbrt-v4's `AliasTable`
/// returns the pmf with the sample).
#[derive(Debug, Clone, Copy)]
struct Slot {
    /// The probability of keeping the slot's own item.
    keep: f64,
    alias: u32,
    /// The probability of drawing the slot's own item, and the alias's, from the table.
    p: f64,
    p_alias: f64,
}

impl AliasTable {
    /// Vose's construction; `weights` are positive and finite.
    pub fn new(weights: &[f64]) -> AliasTable {
        let n = weights.len();
        let total: f64 = weights.iter().sum();
        let mut scaled: Vec<f64> = weights.iter().map(|w| w * n as f64 / total).collect();
        let mut slots: Vec<(f64, u32)> = (0..n).map(|i| (1.0, i as u32)).collect();
        let (mut small, mut large): (Vec<usize>, Vec<usize>) =
            (0..n).partition(|&i| scaled[i] < 1.0);
        while let (Some(&s), Some(&l)) = (small.last(), large.last()) {
            small.pop();
            slots[s] = (scaled[s], l as u32);
            scaled[l] = (scaled[l] + scaled[s]) - 1.0;
            if scaled[l] < 1.0 {
                large.pop();
                small.push(l);
            }
        }
        // Whatever is left is 1 up to rounding and keeps its slot (probability 1).
        let p = implied(&slots);
        AliasTable {
            slots: slots
                .iter()
                .enumerate()
                .map(|(i, &(keep, alias))| Slot {
                    keep,
                    alias,
                    p: p[i],
                    p_alias: p[alias as usize],
                })
                .collect(),
        }
    }

    /// The slot for the uniform number u ∈ [0, 1).
    #[inline]
    pub fn pick(&self, u: f64) -> usize {
        self.pick_with_probability(u).0
    }

    /// The slot for the uniform number u ∈ [0, 1) and the probability of drawing it (the
    /// table's own, from the one slot read).
    #[inline]
    pub fn pick_with_probability(&self, u: f64) -> (usize, f64) {
        let n = self.slots.len();
        let v = u * n as f64;
        let i = (v as usize).min(n - 1);
        let s = &self.slots[i];
        if v - (i as f64) < s.keep {
            (i, s.p)
        } else {
            (s.alias as usize, s.p_alias)
        }
    }

    /// The probability of drawing item i.
    #[inline]
    pub fn probability(&self, i: usize) -> f64 {
        self.slots[i].p
    }

    /// The probability of each item implied by the table.
    pub fn probabilities(&self) -> Vec<f64> {
        self.slots.iter().map(|s| s.p).collect()
    }
}

/// The probability of each item implied by slots of (probability of keeping, alias).
fn implied(slots: &[(f64, u32)]) -> Vec<f64> {
    let n = slots.len() as f64;
    let mut p = vec![0.0; slots.len()];
    for (i, &(keep, alias)) in slots.iter().enumerate() {
        p[i] += keep / n;
        p[alias as usize] += (1.0 - keep) / n;
    }
    p
}

impl AliasTable {
    /// Number of items.
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// Whether the table has no items.
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alias_table_is_exact() {
        let w = [1.0, 1e-3, 5.0, 0.25, 3.0, 1e3, 2.0];
        let t = AliasTable::new(&w);
        let total: f64 = w.iter().sum();
        for (p, wi) in t.probabilities().iter().zip(w) {
            assert!((p - wi / total).abs() < 1e-14, "{p} vs {}", wi / total);
        }
        assert_eq!(t.pick(0.0), 0);
        assert!(t.pick(1.0 - f64::EPSILON) < w.len());
        let one = AliasTable::new(&[2.0]);
        assert_eq!((one.pick(0.0), one.pick(0.999)), (0, 0));
    }

    /// A draw's probability is the drawn item's: over a fine grid of u, each item is drawn
    /// with the frequency its probability says, and every draw reports that probability.
    #[test]
    fn draws_report_their_items_probability() {
        let w = [1.0, 1e-3, 5.0, 0.25, 3.0, 1e3, 2.0];
        let t = AliasTable::new(&w);
        let n = 1 << 20;
        let mut count = [0usize; 7];
        for k in 0..n {
            let (i, p) = t.pick_with_probability((k as f64 + 0.5) / n as f64);
            assert_eq!(p, t.probability(i));
            count[i] += 1;
        }
        for (i, c) in count.iter().enumerate() {
            let f = *c as f64 / n as f64;
            assert!(
                (f - t.probability(i)).abs() < 2.0 / n as f64 * w.len() as f64,
                "{i}: {f}"
            );
        }
    }
}
