//! Gauss–Legendre quadrature rules: fixed-order nodes, composite rules over breakpoints, and
//! an adaptive composite rule that refines where its integrands need it (and where a point
//! known to lie on a narrow feature says the nodes have missed it), within a fixed budget of
//! panels.

use std::cmp::Ordering;
use std::collections::BinaryHeap;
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
            // Each end computed from a (not the previous end plus h), so that the panels
            // tile [a, b] even where h is below the spacing of f64 there.
            let pa = a + h * i as f64;
            let pb = if i + 1 == k {
                b
            } else {
                a + h * (i + 1) as f64
            };
            let (c, r) = (0.5 * (pa + pb), 0.5 * (pb - pa));
            for &(t, wt) in rule {
                out.push((c + r * t, r * wt));
            }
        }
    }
    out
}

/// Order of the Gauss–Legendre rule on each half panel of [`adaptive`].
const ADAPTIVE_ORDER: usize = 8;

/// Most panels [`adaptive`] may use: 16 nodes each, so 2^18 nodes (4 MiB of nodes) at most.
pub const MAX_ADAPTIVE_PANELS: usize = 16_384;

/// An adaptive composite rule and what it found.
#[derive(Debug, Clone)]
pub struct Refined<const K: usize> {
    /// Nodes (x, weight), increasing in x.
    pub nodes: Vec<(f64, f64)>,
    /// The K integrals.
    pub totals: [f64; K],
    /// Their estimated absolute errors.
    pub errors: [f64; K],
    /// Panels used.
    pub panels: usize,
    /// Whether every integral met the tolerance within the budget.
    pub converged: bool,
}

/// One panel of [`adaptive`]: its interval, its two-half estimate and error estimate.
#[derive(Debug, Clone, Copy)]
struct Panel<const K: usize> {
    a: f64,
    b: f64,
    est: [f64; K],
    err: [f64; K],
    score: f64,
}

impl<const K: usize> PartialEq for Panel<K> {
    fn eq(&self, o: &Self) -> bool {
        self.score.total_cmp(&o.score) == Ordering::Equal
    }
}
impl<const K: usize> Eq for Panel<K> {}
impl<const K: usize> PartialOrd for Panel<K> {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl<const K: usize> Ord for Panel<K> {
    fn cmp(&self, o: &Self) -> Ordering {
        self.score.total_cmp(&o.score)
    }
}

/// A panel's priority: its largest error relative to the scale of each integral.
fn score<const K: usize>(err: &[f64; K], scale: &[f64; K]) -> f64 {
    err.iter()
        .zip(scale)
        .map(|(e, s)| e / if *s > 0.0 { *s } else { 1.0 })
        .fold(0.0, f64::max)
}

/// The order-8 rule on [a, b] applied to the K integrands.
fn gl<const K: usize>(f: &dyn Fn(f64) -> [f64; K], a: f64, b: f64) -> [f64; K] {
    let (c, r) = (0.5 * (a + b), 0.5 * (b - a));
    let mut s = [0.0; K];
    for &(t, w) in gauss_legendre(ADAPTIVE_ORDER) {
        let v = f(c + r * t);
        for k in 0..K {
            s[k] += r * w * v[k];
        }
    }
    s
}

/// ∫ over [a, b] of K integrands at once by a composite Gauss–Legendre rule, refined by
/// bisecting the panel with the largest error (the difference between the rule on the panel
/// and on its halves) until every integral's error is below `rel_tol` of its value or
/// `max_panels` are used. The rule starts from about `initial` panels, each interval between
/// consecutive `seeds` (sorted; the first and last are the ends) getting at least one.
///
/// `hints` are points (sorted) with the integrands' values there: a panel whose nodes make
/// an integral much smaller than a hint inside it says (value × width) is treated as having
/// that error, so a spike narrower than the panels is found by bisecting towards the hint
/// instead of being missed.
pub fn adaptive<const K: usize>(
    f: &dyn Fn(f64) -> [f64; K],
    seeds: &[f64],
    initial: usize,
    max_panels: usize,
    rel_tol: f64,
    hints: &[(f64, [f64; K])],
) -> Refined<K> {
    let (lo, hi) = match (seeds.first(), seeds.last()) {
        (Some(l), Some(h)) if h > l => (*l, *h),
        _ => {
            return Refined {
                nodes: Vec::new(),
                totals: [0.0; K],
                errors: [0.0; K],
                panels: 0,
                converged: true,
            };
        }
    };
    let max_panels = max_panels.max(seeds.len()).max(1);
    let integrands = Integrands { f, hints };
    let first = initial_panels(seeds, initial, max_panels, hi - lo);
    // Scored once the scales are known, which come from these panels' estimates.
    let zero = [0.0; K];
    let mut heap: BinaryHeap<Panel<K>> = first
        .iter()
        .map(|&(a, b)| integrands.panel(a, b, &zero))
        .collect();
    let scale = integrands.scales(&heap, hi - lo);
    heap = heap
        .into_iter()
        .map(|p| Panel {
            score: score(&p.err, &scale),
            ..p
        })
        .collect();
    // Convergence is checked every so often: summing the whole heap at each split would
    // make the refinement quadratic in the number of panels.
    let mut until_check = 0usize;
    while heap.len() < max_panels {
        if until_check == 0 {
            if within_tolerance(&heap, rel_tol) {
                break;
            }
            until_check = heap.len() / 8 + 1;
        }
        until_check -= 1;
        let Some(worst) = heap.pop() else { break };
        if !(worst.score > 0.0) {
            heap.push(worst);
            break;
        }
        let m = 0.5 * (worst.a + worst.b);
        if m > worst.a && m < worst.b {
            heap.push(integrands.panel(worst.a, m, &scale));
            heap.push(integrands.panel(m, worst.b, &scale));
        } else {
            // Too narrow to split in f64: it stays as it is.
            heap.push(Panel {
                score: 0.0,
                ..worst
            });
        }
    }
    let converged = within_tolerance(&heap, rel_tol);
    refined(heap, converged)
}

/// What [`adaptive`] integrates: the K integrands, and the hints (sorted points with the
/// integrands' values there) that it refines towards.
struct Integrands<'a, const K: usize> {
    f: &'a dyn Fn(f64) -> [f64; K],
    hints: &'a [(f64, [f64; K])],
}

impl<const K: usize> Integrands<'_, K> {
    /// The largest hint value of each integrand inside [a, b] (times the width).
    fn hint_mass(&self, a: f64, b: f64) -> [f64; K] {
        let start = self.hints.partition_point(|h| h.0 < a);
        let mut m = [0.0f64; K];
        for (x, v) in &self.hints[start..] {
            if *x > b {
                break;
            }
            for k in 0..K {
                m[k] = m[k].max(v[k].abs());
            }
        }
        m.map(|v| (v * (b - a)).min(f64::MAX))
    }

    /// The panel [a, b]: the rule on its two halves as its estimate, the difference from the
    /// rule on the whole as its error (f64::MAX where that is not finite, at least the hint
    /// mass inside where the estimate is far below it), scored against `scale`.
    fn panel(&self, a: f64, b: f64, scale: &[f64; K]) -> Panel<K> {
        let whole = gl(self.f, a, b);
        let m = 0.5 * (a + b);
        let (l, r) = (gl(self.f, a, m), gl(self.f, m, b));
        let mut est = [0.0; K];
        let mut err = [0.0; K];
        let hint = self.hint_mass(a, b);
        for k in 0..K {
            est[k] = l[k] + r[k];
            err[k] = (whole[k] - est[k]).abs();
            if !err[k].is_finite() {
                err[k] = f64::MAX;
            }
            if hint[k] > 10.0 * (est[k].abs() + err[k]) {
                err[k] = err[k].max(hint[k]);
            }
        }
        Panel {
            a,
            b,
            est,
            err,
            score: score(&err, scale),
        }
    }

    /// Scales of the panels' scores: the first estimate of each integral over the initial
    /// panels, or where it is 0 the largest hint times `width` (the interval's) over
    /// [`MAX_ADAPTIVE_PANELS`].
    fn scales(&self, heap: &BinaryHeap<Panel<K>>, width: f64) -> [f64; K] {
        let mut totals = [0.0f64; K];
        for p in heap.iter() {
            for (t, e) in totals.iter_mut().zip(&p.est) {
                *t += e;
            }
        }
        let mut scale = [0.0f64; K];
        for (k, (s, t)) in scale.iter_mut().zip(&totals).enumerate() {
            *s = t.abs();
            if !(*s > 0.0) {
                *s = self.hints.iter().map(|h| h.1[k].abs()).fold(0.0, f64::max) * width
                    / (MAX_ADAPTIVE_PANELS as f64);
            }
        }
        scale
    }
}

/// The initial panels of [`adaptive`], as [`composite`] lays them out: each interval between
/// consecutive `seeds` cut into panels (about `initial` over the `width` of the whole, at
/// least one and at most `max_panels` per interval).
fn initial_panels(seeds: &[f64], initial: usize, max_panels: usize, width: f64) -> Vec<(f64, f64)> {
    let mut first: Vec<(f64, f64)> = Vec::new();
    for w in seeds.windows(2) {
        let (a, b) = (w[0], w[1]);
        if !(b > a) {
            continue;
        }
        let k = ((initial as f64 * (b - a) / width).ceil() as usize).clamp(1, max_panels);
        let h = (b - a) / k as f64;
        for i in 0..k {
            let pa = a + h * i as f64;
            let pb = if i + 1 == k {
                b
            } else {
                a + h * (i + 1) as f64
            };
            first.push((pa, pb));
        }
    }
    first
}

/// Whether every integral's error, summed over the panels, is within `rel_tol` of its
/// summed estimate.
fn within_tolerance<const K: usize>(heap: &BinaryHeap<Panel<K>>, rel_tol: f64) -> bool {
    let mut errs = [0.0f64; K];
    let mut tots = [0.0f64; K];
    for p in heap.iter() {
        for k in 0..K {
            errs[k] += p.err[k];
            tots[k] += p.est[k];
        }
    }
    (0..K).all(|k| errs[k] <= rel_tol * tots[k].abs())
}

/// The rule the panels make: totals and errors summed in order of x, and the nodes of the
/// order-8 rule on each panel's two halves, increasing in x.
fn refined<const K: usize>(heap: BinaryHeap<Panel<K>>, converged: bool) -> Refined<K> {
    let mut panels: Vec<Panel<K>> = heap.into_vec();
    panels.sort_by(|p, q| p.a.total_cmp(&q.a));
    let mut errors = [0.0f64; K];
    let mut totals = [0.0f64; K];
    let rule = gauss_legendre(ADAPTIVE_ORDER);
    let mut nodes = Vec::with_capacity(panels.len() * 2 * ADAPTIVE_ORDER);
    for p in &panels {
        for k in 0..K {
            errors[k] += p.err[k];
            totals[k] += p.est[k];
        }
        let m = 0.5 * (p.a + p.b);
        for (a, b) in [(p.a, m), (m, p.b)] {
            let (c, r) = (0.5 * (a + b), 0.5 * (b - a));
            for &(t, w) in rule {
                nodes.push((c + r * t, r * w));
            }
        }
    }
    Refined {
        nodes,
        totals,
        errors,
        panels: panels.len(),
        converged,
    }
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
    fn panels_tile_an_interval_narrower_than_their_count_of_f64_steps() {
        // [1e300, 1e300 + 1e287] holds about 650 f64 values: 2048 panels of h = 1e287/2048
        // each round to 0 width if each end is the previous end plus h.
        let (a, b) = (1e300, 1.0000000000001e300);
        let w: f64 = composite(&[a, b], 2048, 6).iter().map(|n| n.1).sum();
        assert!((w / (b - a) - 1.0).abs() < 1e-12, "{w} vs {}", b - a);
        let r = adaptive(&|_| [1.0], &[a, b], 2048, MAX_ADAPTIVE_PANELS, 1e-12, &[]);
        assert!(
            (r.totals[0] / (b - a) - 1.0).abs() < 1e-12,
            "{:?}",
            r.totals
        );
    }

    #[test]
    fn adaptive_finds_a_spike_from_a_hint() {
        // A spike of width 1e-7 at 0.3: no node of 1024 panels sees it.
        let sigma = 1e-7;
        let f = |x: f64| [(-0.5 * ((x - 0.3) / sigma).powi(2)).exp()];
        let exact = sigma * (2.0 * std::f64::consts::PI).sqrt();
        let blind = adaptive(&f, &[0.0, 1.0], 1024, MAX_ADAPTIVE_PANELS, 1e-10, &[]);
        assert_eq!(blind.totals[0], 0.0);
        let hinted = adaptive(
            &f,
            &[0.0, 1.0],
            1024,
            MAX_ADAPTIVE_PANELS,
            1e-10,
            &[(0.3, f(0.3))],
        );
        assert!(
            ((hinted.totals[0] - exact) / exact).abs() < 1e-8,
            "{} vs {exact}",
            hinted.totals[0]
        );
        assert!(hinted.converged && hinted.panels < 2048);
        let w: f64 = hinted.nodes.iter().map(|n| n.1).sum();
        assert!((w - 1.0).abs() < 1e-12);
    }

    #[test]
    fn adaptive_keeps_its_budget() {
        // A kink everywhere (|sin(1000x)|) cannot reach 1e-15 in 64 panels: it stops there.
        let f = |x: f64| [(1000.0 * x).sin().abs()];
        let r = adaptive(&f, &[0.0, 1.0], 16, 64, 1e-15, &[]);
        assert_eq!(r.panels, 64);
        assert!(!r.converged);
        assert_eq!(r.nodes.len(), 64 * 16);
        // A smooth integrand converges at once.
        let r = adaptive(&|x: f64| [x.exp()], &[0.0, 1.0], 8, 1024, 1e-12, &[]);
        assert!(r.converged && r.panels == 8);
        assert!((r.totals[0] - (1f64.exp() - 1.0)).abs() < 1e-13);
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
