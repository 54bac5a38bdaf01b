//! Gauss–Legendre quadrature rules: fixed-order nodes and composite rules over breakpoints.

use std::num::NonZeroUsize;
use std::sync::OnceLock;

use gauss_quad::legendre::GaussLegendre;

/// Nodes and weights of the order-`n` rule on [−1, 1] (cached for the orders used here).
pub fn gauss_legendre(n: usize) -> &'static [(f64, f64)] {
    static RULES: OnceLock<Vec<Vec<(f64, f64)>>> = OnceLock::new();
    let rules = RULES.get_or_init(|| {
        (0..=16)
            .map(|k| match NonZeroUsize::new(k) {
                Some(k) => {
                    let mut v = GaussLegendre::new(k).as_node_weight_pairs().to_vec();
                    v.sort_by(|a, b| a.0.total_cmp(&b.0));
                    v
                }
                None => Vec::new(),
            })
            .collect()
    });
    &rules[n.clamp(1, 16)]
}

/// Nodes (x, weight) of a composite rule: each interval between consecutive `breakpoints`
/// is cut into panels (about `panels` in all, at least one per interval) with an
/// order-`order` rule on each.
pub fn composite(breakpoints: &[f64], panels: usize, order: usize) -> Vec<(f64, f64)> {
    let rule = gauss_legendre(order);
    let (lo, hi) = match (breakpoints.first(), breakpoints.last()) {
        (Some(l), Some(h)) if h > l => (*l, *h),
        _ => return Vec::new(),
    };
    let total = hi - lo;
    let mut out = Vec::with_capacity(panels * order + breakpoints.len() * order);
    for w in breakpoints.windows(2) {
        let (a, b) = (w[0], w[1]);
        if !(b > a) {
            continue;
        }
        let k = ((panels as f64 * (b - a) / total).ceil() as usize).max(1);
        let h = (b - a) / k as f64;
        for i in 0..k {
            let pa = a + h * i as f64;
            let pb = if i + 1 == k { b } else { pa + h };
            let (c, r) = (0.5 * (pa + pb), 0.5 * (pb - pa));
            for &(t, wt) in rule {
                out.push((c + r * t, r * wt));
            }
        }
    }
    out
}

/// ∫_a^b f by `panels` panels of an order-`order` rule.
pub fn integrate(f: impl Fn(f64) -> f64, a: f64, b: f64, panels: usize, order: usize) -> f64 {
    composite(&[a, b], panels, order)
        .into_iter()
        .map(|(x, w)| w * f(x))
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_are_exact_for_polynomials() {
        for n in 1..=16 {
            let r = gauss_legendre(n);
            assert_eq!(r.len(), n);
            let deg = 2 * n - 1;
            let s: f64 = r.iter().map(|(x, w)| w * x.powi(deg as i32 - 1)).sum();
            let exact = if (deg - 1) % 2 == 0 {
                2.0 / deg as f64
            } else {
                0.0
            };
            assert!((s - exact).abs() < 1e-13, "n={n}: {s} vs {exact}");
        }
    }

    #[test]
    fn composite_integrates() {
        let v = integrate(f64::sin, 0.0, std::f64::consts::PI, 16, 8);
        assert!((v - 2.0).abs() < 1e-14);
        let nodes = composite(&[0.0, 0.5, 2.0], 8, 4);
        let s: f64 = nodes.iter().map(|(_, w)| w).sum();
        assert!((s - 2.0).abs() < 1e-14);
    }
}
