//! Walker's alias table (Vose's construction): constant-time discrete sampling.

/// Walker's alias table: item i is drawn with probability weight_i / Σ weight, in O(1) with
/// one uniform number.
#[derive(Debug, Clone)]
pub struct AliasTable {
    /// (probability of keeping the slot, the slot's alias).
    slots: Vec<(f64, u32)>,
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
        AliasTable { slots }
    }

    /// The slot for the uniform number u ∈ [0, 1).
    #[inline]
    pub fn pick(&self, u: f64) -> usize {
        let n = self.slots.len();
        let v = u * n as f64;
        let i = (v as usize).min(n - 1);
        let (keep, alias) = self.slots[i];
        if v - (i as f64) < keep {
            i
        } else {
            alias as usize
        }
    }

    /// The probability of each item implied by the table.
    pub fn probabilities(&self) -> Vec<f64> {
        let n = self.slots.len() as f64;
        let mut p = vec![0.0; self.slots.len()];
        for (i, &(keep, alias)) in self.slots.iter().enumerate() {
            p[i] += keep / n;
            p[alias as usize] += (1.0 - keep) / n;
        }
        p
    }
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
}
