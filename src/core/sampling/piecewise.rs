//! A piecewise-constant 1-D distribution: cells with given masses, uniform within each cell,
//! sampled exactly by its inverse CDF (never inside an empty cell). Equal cells are looked up
//! in constant time, cells of any widths by bisection.

/// Masses on cells [edges[k], edges[k + 1]].
#[derive(Debug, Clone, PartialEq)]
pub struct PiecewiseConstant1D {
    /// Cell edges, increasing; cells + 1 of them.
    edges: Vec<f64>,
    /// Probability density on each cell.
    density: Vec<f64>,
    /// cdf[k] = Σ_{i<k} mass_i (unnormalised); cells + 1 of them.
    cdf: Vec<f64>,
    /// The common cell width, when all cells are equal.
    equal: Option<f64>,
}

impl PiecewiseConstant1D {
    /// The distribution giving cell k = [edges[k], edges[k+1]] the probability
    /// masses[k] / Σ masses; why not, if the edges are not finite and increasing or the
    /// masses not finite, ≥ 0 and of positive total.
    pub fn new(edges: &[f64], masses: &[f64]) -> Result<Self, String> {
        if masses.is_empty() || edges.len() != masses.len() + 1 {
            return Err(format!(
                "{} edges for {} cells (need cells + 1 edges, at least one cell)",
                edges.len(),
                masses.len()
            ));
        }
        if let Some(w) = edges
            .windows(2)
            .find(|w| !(w[1] > w[0]) || !w[0].is_finite() || !w[1].is_finite())
        {
            return Err(format!(
                "cell edges must be finite and increasing, got {} then {}",
                w[0], w[1]
            ));
        }
        Self::build(edges.to_vec(), masses, None)
    }

    /// `masses.len()` equal cells on [a, b].
    pub fn equal_cells(a: f64, b: f64, masses: &[f64]) -> Result<Self, String> {
        let n = masses.len().max(1);
        if !(b > a) || !a.is_finite() || !b.is_finite() {
            return Err(format!("need a finite interval a < b, got [{a}, {b}]"));
        }
        let cell = (b - a) / n as f64;
        let edges = (0..=n)
            .map(|k| if k == n { b } else { a + cell * k as f64 })
            .collect();
        Self::build(edges, masses, Some(cell))
    }

    fn build(edges: Vec<f64>, masses: &[f64], equal: Option<f64>) -> Result<Self, String> {
        if let Some((k, m)) = masses
            .iter()
            .enumerate()
            .find(|(_, m)| !(**m >= 0.0) || !m.is_finite())
        {
            return Err(format!(
                "cell {} has mass {m} (masses must be finite and ≥ 0)",
                k + 1
            ));
        }
        let mut cdf = Vec::with_capacity(masses.len() + 1);
        let mut acc = 0.0;
        cdf.push(0.0);
        for m in masses {
            acc += m;
            cdf.push(acc);
        }
        if !(acc > 0.0) || !acc.is_finite() {
            return Err("the masses have no positive, finite total".into());
        }
        let density = masses
            .iter()
            .zip(edges.windows(2))
            .map(|(m, w)| m / acc / (w[1] - w[0]))
            .collect();
        Ok(PiecewiseConstant1D {
            edges,
            density,
            cdf,
            equal,
        })
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.density.len()
    }

    /// The cell edges.
    pub fn edges(&self) -> &[f64] {
        &self.edges
    }

    /// Lower end.
    pub fn lo(&self) -> f64 {
        self.edges[0]
    }

    /// Upper end.
    pub fn hi(&self) -> f64 {
        self.edges[self.edges.len() - 1]
    }

    /// The cell holding x ∈ [lo, hi].
    #[inline]
    fn cell_of(&self, x: f64) -> usize {
        let last = self.density.len() - 1;
        match self.equal {
            Some(w) => (((x - self.lo()) / w) as usize).min(last),
            None => self
                .edges
                .partition_point(|&e| e <= x)
                .saturating_sub(1)
                .min(last),
        }
    }

    /// The probability density at x (0 outside [lo, hi]).
    #[inline]
    pub fn pdf(&self, x: f64) -> f64 {
        if x >= self.lo() && x <= self.hi() {
            self.density[self.cell_of(x)]
        } else {
            0.0
        }
    }

    /// The point with CDF value u ∈ [0, 1): an exact sample when u is uniform. It never lies
    /// inside a cell of zero mass.
    #[inline]
    pub fn inverse_cdf(&self, u: f64) -> f64 {
        let cells = self.density.len();
        let target = u * self.cdf[cells];
        // The cell with cdf[k] ≤ target < cdf[k + 1] (never an empty one).
        let mut k = self
            .cdf
            .partition_point(|&c| c <= target)
            .saturating_sub(1)
            .min(cells - 1);
        while k > 0 && self.cdf[k + 1] == self.cdf[k] {
            k -= 1;
        }
        let mass = self.cdf[k + 1] - self.cdf[k];
        let frac = if mass > 0.0 {
            (target - self.cdf[k]) / mass
        } else {
            0.5
        };
        let (lo, hi) = (self.edges[k], self.edges[k + 1]);
        (lo + (hi - lo) * frac.clamp(0.0, 1.0)).min(hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_on_cells_of_any_width() {
        let edges = [0.0, 0.5, 0.75, 2.0, 2.25];
        let masses = [1.0, 0.0, 3.0, 0.5];
        let p = PiecewiseConstant1D::new(&edges, &masses).unwrap();
        assert!((p.pdf(0.25) - 1.0 / 4.5 / 0.5).abs() < 1e-15);
        assert_eq!(p.pdf(0.6), 0.0);
        assert_eq!(p.pdf(2.3), 0.0);
        let cdf = |x: f64| {
            let mut c = 0.0;
            for (k, w) in edges.windows(2).enumerate() {
                c += masses[k] / 4.5 * ((x.min(w[1]) - w[0]) / (w[1] - w[0])).clamp(0.0, 1.0);
            }
            c
        };
        for i in 0..1000 {
            let u = i as f64 / 1000.0;
            let x = p.inverse_cdf(u);
            assert!((cdf(x) - u).abs() < 1e-14, "u = {u}: x = {x}");
            assert!(!(x > 0.5 && x < 0.75), "{x} is in the empty cell");
        }
    }

    #[test]
    fn equal_cells_look_up_in_constant_time_with_the_same_answers_off_the_edges() {
        let masses: Vec<f64> = (0..64).map(|k| ((k * 7) % 5) as f64).collect();
        let eq = PiecewiseConstant1D::equal_cells(-1.0, 3.0, &masses).unwrap();
        let edges: Vec<f64> = eq.edges().to_vec();
        let any = PiecewiseConstant1D::new(&edges, &masses).unwrap();
        for i in 0..=4000 {
            let x = -1.0 + 4.0 * i as f64 / 4000.0;
            assert_eq!(eq.pdf(x), any.pdf(x), "x = {x}");
            let u = i as f64 / 4001.0;
            assert_eq!(eq.inverse_cdf(u), any.inverse_cdf(u));
        }
    }

    #[test]
    fn bad_cells_are_refused() {
        for (e, m) in [
            (&[0.0, 1.0][..], &[0.0][..]),
            (&[0.0, 1.0, 1.0], &[1.0, 1.0]),
            (&[0.0, 1.0], &[-1.0]),
            (&[0.0, 1.0], &[f64::NAN]),
            (&[0.0, 1.0, 2.0], &[1.0]),
            (&[0.0, f64::INFINITY], &[1.0]),
        ] {
            assert!(PiecewiseConstant1D::new(e, m).is_err(), "{e:?} {m:?}");
        }
        assert!(PiecewiseConstant1D::equal_cells(1.0, 1.0, &[1.0]).is_err());
    }
}
