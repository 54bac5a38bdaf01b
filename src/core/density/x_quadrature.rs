//! The x quadrature the exact densities share (the finite-M density of [`super::exact`] and
//! the normalised target of [`super::target`]): its starting panels and tolerance, g
//! checked wherever it is evaluated, the points where g is known to matter (an even probe
//! grid and the caller's points), and bin averages refined towards them.

use rayon::prelude::*;

use crate::core::error::{CoreError, Result};
use crate::core::function::Func;
use crate::core::quadrature::adaptive;

/// Panels the x quadrature starts from (16 nodes each).
pub(super) const X_PANELS: usize = 1024;
/// Relative tolerance of the x quadrature's integrals ∫p and ∫g.
pub(super) const X_TOL: f64 = 1e-12;

/// `v` = g(x) as the densities need it: finite and ≥ 0, else the error that names g and x.
pub(super) fn check_value(g: &Func, x: f64, v: f64) -> Result<()> {
    if !v.is_finite() {
        return Err(CoreError::NonFinite {
            what: format!("the target g = {}", g.text()),
            x,
            value: v,
        });
    }
    if v < 0.0 {
        return Err(CoreError::Negative {
            what: format!("the target g = {}", g.text()),
            x,
            value: v,
        });
    }
    Ok(())
}

/// Panels one bin may be refined into when its average is taken.
pub(super) const BIN_PANELS: usize = 128;
/// Relative tolerance of one bin's integral.
pub(super) const BIN_TOL: f64 = 1e-9;

/// Averages of `f` over `bins` equal bins of [lo, hi]: each bin (split at `breaks` inside it,
/// when there are few) integrated by the adaptive rule, which refines towards the `hints`
/// inside it (sorted points where f may be large), so that a spike narrower than a bin still
/// has its mass in the bins.
pub(super) fn bin_averages(
    f: &(dyn Fn(f64) -> f64 + Sync),
    lo: f64,
    hi: f64,
    bins: usize,
    breaks: &[f64],
    hints: &[f64],
) -> Vec<f64> {
    let bins = bins.max(1);
    let width = (hi - lo) / bins as f64;
    (0..bins)
        .into_par_iter()
        .map(|k| {
            let a = lo + width * k as f64;
            let b = if k + 1 == bins {
                hi
            } else {
                lo + width * (k + 1) as f64
            };
            if !(b > a) {
                return f(a);
            }
            let start = breaks.partition_point(|&x| x <= a);
            let end = breaks.partition_point(|&x| x < b);
            let mut seeds = vec![a];
            if end - start <= 8 {
                seeds.extend_from_slice(&breaks[start..end]);
            }
            seeds.push(b);
            let inside =
                &hints[hints.partition_point(|&x| x < a)..hints.partition_point(|&x| x <= b)];
            let hinted: Vec<(f64, [f64; 1])> = inside.iter().map(|&x| (x, [f(x)])).collect();
            let panels = if end - start <= 8 {
                seeds.len() - 1
            } else {
                16
            };
            let r = adaptive(&|x| [f(x)], &seeds, panels, BIN_PANELS, BIN_TOL, &hinted);
            r.totals[0] / (b - a)
        })
        .collect()
}

/// The points of `hinted` where the value `v` says g > 0, sorted (for bin averages).
pub(super) fn positive_at<const K: usize>(hinted: &[(f64, [f64; K])], g: usize) -> Vec<f64> {
    hinted
        .iter()
        .filter(|(_, v)| v[g] > 0.0)
        .map(|(x, _)| *x)
        .collect()
}

/// Points of [lo, hi] where g is known to matter: `probes` points of an even grid and the
/// caller's `extra` points inside, sorted, each with g there (or the first bad value).
pub(super) fn hints(
    g: &Func,
    lo: f64,
    hi: f64,
    probes: usize,
    extra: &[f64],
) -> Result<Vec<(f64, f64)>> {
    let n = probes.max(2);
    let step = (hi - lo) / (n - 1) as f64;
    let mut xs: Vec<f64> = (0..n)
        .map(|i| if i + 1 == n { hi } else { lo + step * i as f64 })
        .collect();
    xs.extend(extra.iter().copied().filter(|x| (lo..=hi).contains(x)));
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    xs.into_iter()
        .map(|x| {
            let v = g.eval(x);
            check_value(g, x, v)?;
            Ok((x, v))
        })
        .collect()
}
