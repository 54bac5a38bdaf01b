//! The exact outgoing radiance of the receiver, without sampling.
//!
//! In flatland the unshadowed integral has a closed form: cos θ_y dy / |x − y| is the
//! element dθ of the angle under which x sees the emitter, so ∫ cos θ_x cos θ_y / r dy over
//! a piece of emitter seen from x between the angles θ_0 and θ_1 (from the receiver normal)
//! is sin θ_1 − sin θ_0. Each occluder hides from x a single interval of each emitter's
//! parameter (the emitter points inside the occluder's shadow wedge: the cone from x over
//! the occluder, beyond its line), found exactly from three linear inequalities; the
//! visible pieces are what the union of those intervals leaves. Only occluders that meet
//! the triangle of x and the emitter can hide any of it; the occluders' tree
//! ([`Occluders::near_triangle`]) offers those (and a few more), in O(log K + k) for the k
//! it offers. The result is exact up to rounding (relative error ~1e-13), at a cost of
//! O(E · (log K + k log k)) per pixel for E emitters and K occluders, after the tree's
//! O(K log K) build once per reference.

use super::geometry::{Point, cross, sub};
use super::occluders::{Occluders, brute_force};
use rayon::prelude::*;

use super::Scene;
use crate::core::error::{CoreError, Result};
use crate::core::limits;
use crate::core::parallel::Control;

/// The exact L_o at the centre of each of `pixels` receiver pixels
/// ([`Scene::pixel_centre`]) of a valid scene, in parallel. `control` can cancel it
/// ([`CoreError::Cancelled`]) or end it by its deadline ([`CoreError::Deadline`]), soon
/// after either happens however large the scene.
pub fn reference(scene: &Scene, pixels: usize, control: &Control) -> Result<Vec<f64>> {
    scene.validate()?;
    limits::PIXELS.check(pixels as u64)?;
    check_work(scene, pixels)?;
    let occluders = Occluders::new(&scene.occluders);
    let mut out = vec![0.0; pixels];
    out.par_iter_mut().enumerate().try_for_each_init(
        || Vec::with_capacity(scene.occluders.len()),
        |blocked, (i, v)| {
            *v = radiance_at(
                scene,
                (!brute_force()).then_some(&occluders),
                Scene::pixel_centre(i, pixels),
                blocked,
                Some(control),
            )?;
            Ok(())
        },
    )?;
    Ok(out)
}

/// The exact L_o at the receiver point `x` (on the floor, facing up); meaningful for a
/// scene that passes [`Scene::validate`]. Stops like [`reference`].
pub fn reference_at_within(scene: &Scene, x: Point, control: &Control) -> Result<f64> {
    check_work(scene, 1)?;
    let occluders = Occluders::new(&scene.occluders);
    radiance_at(scene, Some(&occluders), x, &mut Vec::new(), Some(control))
}

/// The exact L_o at the receiver point `x` (on the floor, facing up); meaningful for a
/// scene that passes [`Scene::validate`].
pub fn reference_at(scene: &Scene, x: Point) -> f64 {
    let occluders = Occluders::new(&scene.occluders);
    radiance_at(scene, Some(&occluders), x, &mut Vec::new(), None).unwrap_or(f64::NAN)
}

/// Checks the work of a reference at `pixels` pixels against [`limits::REFERENCE_WORK`].
fn check_work(scene: &Scene, pixels: usize) -> Result<()> {
    limits::REFERENCE_WORK.check(
        (pixels as u64)
            .saturating_mul(scene.emitters.len() as u64)
            .saturating_mul(scene.occluders.len() as u64 + 1),
    )?;
    Ok(())
}

/// Emitter–occluder pairs between two looks at the control (about a millisecond).
const CHECK_PAIRS: usize = 1 << 18;

/// L_o at `x` (`occluders`: the tree of the scene's, None: every occluder tested for every
/// emitter), with `blocked` as the buffer of shadow intervals; looks at `control` before
/// the first emitter and then every [`CHECK_PAIRS`] emitter–occluder pairs.
fn radiance_at(
    scene: &Scene,
    occluders: Option<&Occluders>,
    x: Point,
    blocked: &mut Vec<(f64, f64)>,
    control: Option<&Control>,
) -> Result<f64> {
    let mut total = 0.0;
    // Looks at the control first, then every CHECK_PAIRS pairs.
    let mut pairs = CHECK_PAIRS;
    for e in &scene.emitters {
        if pairs >= CHECK_PAIRS {
            pairs = 0;
            if let Some(c) = control
                && c.stop()?
            {
                return Err(CoreError::Deadline);
            }
        }
        pairs += scene.occluders.len() + 1;
        if !(e.radiance > 0.0) || !e.faces(x) {
            continue;
        }
        let (a, d) = (e.segment.a, e.segment.direction());
        // The part of the emitter above x's horizon.
        let (ha, hb) = (a[1] - x[1], a[1] + d[1] - x[1]);
        let (lo, hi) = if ha > 0.0 && hb > 0.0 {
            (0.0, 1.0)
        } else if ha <= 0.0 && hb <= 0.0 {
            continue;
        } else {
            let th = ha / (ha - hb);
            if ha > 0.0 { (0.0, th) } else { (th, 1.0) }
        };
        blocked.clear();
        // The order of the intervals does not matter: they are sorted by their starts, and
        // intervals of equal start give the same union in any order.
        match occluders {
            Some(tree) => tree.near_triangle(x, a, e.segment.b, |o| {
                blocked.extend(shadow_interval(x, o.a, o.b, a, d, lo, hi));
            }),
            None => blocked.extend(
                scene
                    .occluders
                    .iter()
                    .filter_map(|o| shadow_interval(x, o.a, o.b, a, d, lo, hi)),
            ),
        }
        blocked.sort_unstable_by(|p, q| p.0.total_cmp(&q.0));
        let sin = |t: f64| {
            let v = [a[0] + t * d[0] - x[0], a[1] + t * d[1] - x[1]];
            v[0] / v[0].hypot(v[1])
        };
        let mut seen = 0.0;
        let mut from = lo;
        for &(b0, b1) in blocked.iter() {
            if b0 > from {
                seen += (sin(b0) - sin(from)).abs();
            }
            from = from.max(b1);
        }
        if hi > from {
            seen += (sin(hi) - sin(from)).abs();
        }
        total += e.radiance * seen;
    }
    Ok(0.5 * scene.albedo * total)
}

/// The parameters t ∈ [lo, hi] of the emitter points a + t d that the occluder p–q hides
/// from x, as one interval (None if empty).
fn shadow_interval(
    x: Point,
    p: Point,
    q: Point,
    a: Point,
    d: Point,
    lo: f64,
    hi: f64,
) -> Option<(f64, f64)> {
    let (px, qx, ax) = (sub(p, x), sub(q, x), sub(a, x));
    let spread = cross(px, qx);
    if spread == 0.0 {
        // Seen edge-on: hides nothing of positive length.
        return None;
    }
    let sigma = spread.signum();
    let e = sub(q, p);
    // The far side of the occluder's line from x.
    let tau = -cross(e, sub(x, p)).signum();
    let ap = sub(a, p);
    let (mut lo, mut hi) = (lo, hi);
    // Each constraint α + β t ≥ 0.
    for (alpha, beta) in [
        // In the cone: on q's side of the ray x → p …
        (sigma * cross(px, ax), sigma * cross(px, d)),
        // … and on p's side of the ray x → q.
        (sigma * cross(ax, qx), sigma * cross(d, qx)),
        // Beyond the occluder's line.
        (tau * cross(e, ap), tau * cross(e, d)),
    ] {
        if beta > 0.0 {
            lo = lo.max(-alpha / beta);
        } else if beta < 0.0 {
            hi = hi.min(-alpha / beta);
        } else if alpha < 0.0 {
            return None;
        }
    }
    (lo < hi).then_some((lo, hi))
}

#[cfg(test)]
mod tests {
    use super::super::{Emitter, Segment, geometry};
    use super::*;
    use crate::core::quadrature::composite;

    /// ρ/2 Σ ∫ L_e G V by composite Gauss–Legendre with brute-force visibility per node.
    fn dense(scene: &Scene, x: Point, panels: usize) -> f64 {
        let nodes = composite(&[0.0, 1.0], panels, 4);
        let mut total = 0.0;
        for e in &scene.emitters {
            let s = e.segment;
            let n = s.normal();
            let len = s.length();
            for &(t, w) in &nodes {
                let y = s.point(t);
                if scene.visible(x, y) {
                    total += w * len * e.radiance * geometry::geometry(x, [0.0, 1.0], y, n);
                }
            }
        }
        0.5 * scene.albedo * total
    }

    #[test]
    fn matches_dense_quadrature() {
        let mut worst = 0.0f64;
        // (scene, pixels of a 16-pixel receiver, Gauss–Legendre panels per emitter)
        for (name, pixels, panels) in [
            ("penumbra", &[0usize, 3, 7, 12, 15][..], 4096),
            ("many-lights", &[3, 12][..], 512),
        ] {
            let s = Scene::builtin(name).unwrap();
            for &i in pixels {
                let x = Scene::pixel_centre(i, 16);
                let exact = reference_at(&s, x);
                let q = dense(&s, x, panels);
                // Visibility steps make the quadrature only first-order accurate.
                let rel = (exact - q).abs() / exact.abs().max(1e-3);
                assert!(rel <= 2e-3, "{name} x = {x:?}: {exact} vs {q}");
                worst = worst.max(rel);
                let free = reference_at(&s.without_occluders(), x);
                let qf = dense(&s.without_occluders(), x, 64);
                assert!((free - qf).abs() <= 1e-9 * free, "{name}: {free} vs {qf}");
                assert!(exact <= free);
            }
        }
        println!("largest relative difference from the quadrature: {worst:.2e}");
    }

    /// The tree offers every occluder that hides anything: the reference is the one that
    /// tests every occluder for every emitter (to rounding; it is the same sum), on every
    /// shipped scene at still and moving frames.
    #[test]
    fn the_tree_changes_no_reference() {
        let mut worst = 0.0f64;
        for name in Scene::builtin_names() {
            let scene = Scene::builtin(name).unwrap();
            for t in [0, 17, 30, 61] {
                let at = scene.at_frame(t);
                let tree = Occluders::new(&at.occluders);
                for i in 0..256 {
                    let x = Scene::pixel_centre(i, 256);
                    let fast = radiance_at(&at, Some(&tree), x, &mut Vec::new(), None).unwrap();
                    let all = radiance_at(&at, None, x, &mut Vec::new(), None).unwrap();
                    let rel = (fast - all).abs() / all.abs().max(f64::MIN_POSITIVE);
                    assert!(rel <= 1e-12, "{name} frame {t} pixel {i}: {fast} vs {all}");
                    worst = worst.max(rel);
                }
            }
        }
        println!("largest relative change: {worst:.2e}");
    }

    #[test]
    fn white_furnace_and_umbra() {
        // A huge emitter fills the upper half-plane: L_o = ρ L_e.
        let mut s = Scene {
            name: "furnace".into(),
            description: String::new(),
            albedo: 0.6,
            emitters: vec![Emitter {
                segment: Segment::new([-1e7, 1.0], [1e7, 1.0]),
                radiance: 2.0,
            }],
            occluders: Vec::new(),
            pixels: 4,
            animation: Default::default(),
            frame: None,
        };
        let l = reference_at(&s, [0.5, 0.0]);
        assert!((l - 1.2).abs() < 1e-12, "{l}");
        // An occluder covering every direction from x makes an umbra.
        s.occluders.push(Segment::new([-1e8, 0.5], [1e8, 0.5]));
        assert_eq!(reference_at(&s, [0.5, 0.0]), 0.0);
        // A facing-away emitter contributes nothing.
        s.occluders.clear();
        s.emitters[0].segment = Segment::new([1e7, 1.0], [-1e7, 1.0]);
        assert_eq!(reference_at(&s, [0.5, 0.0]), 0.0);
    }

    #[test]
    fn half_hidden_emitter() {
        // The occluder's right end sits on the ray from x to the emitter's midpoint.
        let s = Scene {
            name: "half".into(),
            description: String::new(),
            albedo: 1.0,
            emitters: vec![Emitter {
                segment: Segment::new([0.0, 1.0], [1.0, 1.0]),
                radiance: 1.0,
            }],
            occluders: vec![Segment::new([-5.0, 0.5], [0.5, 0.5])],
            pixels: 4,
            animation: Default::default(),
            frame: None,
        };
        let x = [0.5, 0.0];
        let l = reference_at(&s, x);
        // Visible: emitter x ∈ [0.5, 1], sin θ from 0 to 0.5/√1.25.
        let want = 0.5 * (0.5 / 1.25f64.sqrt());
        assert!((l - want).abs() < 1e-15, "{l} vs {want}");
    }
}
