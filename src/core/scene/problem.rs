//! The 1-D resampling problem behind one receiver point: the emitters laid end to end.
//!
//! The emitters are concatenated by arc length in file order: u ∈ [0, Σ lengths], the k-th
//! emitter covering [U_k, U_k + ℓ_k] with y(u) = a_k + (u − U_k)/ℓ_k · (b_k − a_k). On that
//! line the scene's estimators are the 1-D ones of [`crate::core::estimators`]: the target
//! is the unshadowed contribution g(u) = ρ/2 · L_e · G(x, y(u)), the integrand
//! f(u) = g(u) · V(x, y(u)), and the importance sampler (an emitter ∝ power, a uniform
//! point on it) is the piecewise-constant density L_e,k / Φ on emitter k's interval.

use std::sync::Arc;

use super::file::Scene;
use super::geometry::Point;
use super::lights::Prepared;
use super::reference::reference_at_within;
use crate::core::domain::Domain;
use crate::core::error::{CoreError, Result};
use crate::core::function::Func;
use crate::core::parallel::Control;
use crate::core::problem::Problem;
use crate::core::proposal::Proposal;

/// The lights of a scene laid end to end by arc length, in file order.
#[derive(Debug)]
struct Line {
    p: Arc<Prepared>,
    /// Arc-length offsets U_k; length emitters + 1, from 0 to the total length.
    offsets: Vec<f64>,
}

impl Line {
    fn new(p: Arc<Prepared>) -> Line {
        let mut offsets = Vec::with_capacity(p.lights.len() + 1);
        let mut at = 0.0;
        offsets.push(at);
        for l in &p.lights {
            at += l.length;
            offsets.push(at);
        }
        Line { p, offsets }
    }

    /// The light and the emitter point at arc length u.
    #[inline]
    fn at(&self, u: f64) -> (u32, Point) {
        let n = self.p.lights.len();
        let k = self
            .offsets
            .partition_point(|&o| o <= u)
            .saturating_sub(1)
            .min(n - 1);
        let len = self.offsets[k + 1] - self.offsets[k];
        let t = ((u - self.offsets[k]) / len).clamp(0.0, 1.0);
        (k as u32, self.p.lights[k].point(t))
    }

    /// g at arc length u from receiver point x.
    fn target(&self, x: Point, u: f64) -> f64 {
        let (light, y) = self.at(u);
        self.p.target(x, y, light)
    }
}

/// The 1-D resampling problem of the receiver point (x, 0): u ∈ [0, total emitter length]
/// along the emitters (concatenated by arc length, in file order), target g = the
/// unshadowed contribution ρ/2 · L_e · G, integrand f = g · V, proposal the scene's
/// importance sampler in u (piecewise constant: L_e / Φ on each emitter), and exact value
/// [`reference_at`] (which `control` can stop on a huge scene). For a valid scene and
/// x ∈ [0, 1].
pub fn receiver_problem(scene: &Scene, x: f64, control: &Control) -> Result<Problem> {
    scene.validate()?;
    if !(0.0..=1.0).contains(&x) {
        return Err(CoreError::parameter(
            "receiver point",
            format!("x = {x} is not on the receiver [0, 1]"),
        ));
    }
    let line = Arc::new(Line::new(Prepared::new(scene)?));
    let masses: Vec<f64> = scene.emitters.iter().map(|e| e.power()).collect();
    let proposal = Proposal::piecewise_constant(
        &line.offsets,
        &masses,
        format!(
            "lights by power: L_e/Φ on each of the {} emitters",
            scene.emitters.len()
        ),
    )?;
    let domain = Domain::new(0.0, line.offsets[line.offsets.len() - 1])?;
    let xp: Point = [x, 0.0];
    let target = {
        let line = line.clone();
        Func::from_fn(
            format!("g(u) = ρ/2 · L_e · G at x = {x} (unshadowed)"),
            move |u| line.target(xp, u),
        )
    };
    let integrand = Func::from_fn(
        format!("f(u) = ρ/2 · L_e · G · V at x = {x} (with visibility)"),
        move |u| {
            let g = line.target(xp, u);
            if g > 0.0 && line.p.occluders.visible(xp, line.at(u).1).0 {
                g
            } else {
                0.0
            }
        },
    );
    Ok(Problem {
        domain,
        target,
        integrand,
        // f has visibility, g not.
        integrand_is_target: false,
        proposal,
        exact: Some(reference_at_within(scene, xp, control)?),
    })
}

/// One line describing [`receiver_problem`]'s axis, e.g. "many-lights, receiver x = 0.42:
/// u = arc length along the 64 emitters (g unshadowed, f with visibility)".
pub fn receiver_problem_label(scene: &Scene, x: f64) -> String {
    let n = scene.emitters.len();
    format!(
        "{}, receiver x = {x}: u = arc length along the {n} emitter{} \
         (g unshadowed, f with visibility)",
        scene.name,
        if n == 1 { "" } else { "s" }
    )
}

/// The arc length u of [`receiver_problem`] at which emitter `k` (0-based, file order)
/// starts; `k` = the number of emitters gives the total length.
pub fn emitter_offset(scene: &Scene, k: usize) -> f64 {
    scene
        .emitters
        .iter()
        .take(k)
        .map(|e| e.segment.length())
        .sum()
}

#[cfg(test)]
mod tests {
    use super::super::{Goal, reference_at, render};
    use super::*;
    use crate::core::estimators::{Estimator, estimate};
    use crate::core::quadrature::composite;

    /// ∫ h over the problem's domain, split at the emitter ends.
    fn quad(p: &Problem, panels: usize, h: impl Fn(f64) -> f64) -> f64 {
        composite(&p.proposal.breakpoints(), panels, 4)
            .into_iter()
            .map(|(u, w)| w * h(u))
            .sum()
    }

    #[test]
    fn integrals_match_the_reference() {
        for (name, x) in [
            ("penumbra", 0.3),
            ("many-lights", 0.4375),
            ("many-lights", 0.9),
        ] {
            let s = Scene::builtin(name).unwrap();
            let p = receiver_problem(&s, x, &Control::new()).unwrap();
            assert_eq!(p.domain.b(), emitter_offset(&s, s.emitters.len()));
            assert!((quad(&p, 20_000, |u| p.proposal.pdf(u)) - 1.0).abs() < 1e-12);
            // g is smooth on each emitter: ∫g is the unshadowed radiance to quadrature
            // accuracy.
            let free = reference_at(&s.without_occluders(), [x, 0.0]);
            let ig = quad(&p, 20_000, |u| p.target.eval(u));
            assert!(
                (ig - free).abs() <= 1e-9 * free,
                "{name} x={x}: ∫g {ig} vs {free}"
            );
            // f steps at shadow edges: first-order quadrature, as in the reference's test.
            let exact = p.exact.unwrap();
            assert_eq!(exact, reference_at(&s, [x, 0.0]));
            let i_f = quad(&p, 100_000, |u| p.integrand.eval(u));
            assert!(
                (i_f - exact).abs() <= 2e-3 * exact.max(1e-3),
                "{name} x={x}: ∫f {i_f} vs {exact}"
            );
            assert!(exact < free);
            // The proposal is the scene's: L_e / Φ on each emitter.
            let k = s.emitters.len() / 2;
            let mid = 0.5 * (emitter_offset(&s, k) + emitter_offset(&s, k + 1));
            let want = s.emitters[k].radiance / s.total_power();
            assert!((p.proposal.pdf(mid) - want).abs() <= 1e-12 * want);
        }
        // The Distribution view's exact finite-M density works on it.
        let s = Scene::builtin("many-lights").unwrap();
        let p = receiver_problem(&s, 0.42, &Control::new()).unwrap();
        let t = std::time::Instant::now();
        let d = crate::core::density::ExactDensity::new(&p.target, &p.proposal, 8).unwrap();
        let mass = quad(&p, 20_000, |u| d.eval(u));
        println!("exact density M = 8: mass {mass} in {:?}", t.elapsed());
        assert!((mass - d.mass()).abs() < 1e-6 && d.mass() > 0.99, "{mass}");
        assert!(
            receiver_problem(&Scene::builtin("penumbra").unwrap(), 1.5, &Control::new()).is_err()
        );
        assert!(
            receiver_problem(
                &Scene::builtin("penumbra").unwrap(),
                f64::NAN,
                &Control::new()
            )
            .is_err()
        );
        let label = receiver_problem_label(&Scene::builtin("many-lights").unwrap(), 0.42);
        assert!(
            label.starts_with("many-lights, receiver x = 0.42: u = arc length"),
            "{label}"
        );
    }

    /// The exact per-sample variance of IS on a problem, E[(f/p − I)²], and the kurtosis
    /// E[(f/p − I)⁴] / variance².
    fn is_moments(p: &Problem, panels: usize) -> (f64, f64) {
        let i = p.exact.unwrap();
        let central = |k: i32| {
            quad(p, panels, |u| {
                let (f, q) = (p.integrand.eval(u), p.proposal.pdf(u));
                if q > 0.0 {
                    (f / q - i).powi(k) * q
                } else {
                    0.0
                }
            })
        };
        let v = central(2);
        (v, central(4) / (v * v))
    }

    /// IS on the 1-D problem is the scene's IS at that pixel: same mean, same variance.
    ///
    /// Thresholds: means within 5.5 standard errors (false failure < 1e-6 with the
    /// skewness measured in tests/scene.rs). The sample variance of n = 2^19 samples has
    /// a relative standard deviation σ_v = √((κ − 1)/n) for the kurtosis κ, computed here
    /// by quadrature (≈ 160 at x = 1/2); a relative difference up to 7 σ_v (±0.12) is
    /// accepted: a false failure has probability 3e-12 under the normal approximation of
    /// the sample variance, which the skewed squares make optimistic, hence 7 σ_v rather
    /// than 5. The seeds are fixed. A uniform proposal in u (ignoring the lights'
    /// radiances: 1.9 × the variance) falls far outside the band.
    #[test]
    fn importance_sampling_agrees_with_the_scene() {
        let s = Scene::builtin("many-lights").unwrap();
        let (pixels, i) = (1, 0);
        let x = Scene::pixel_centre(i, pixels)[0];
        let p = receiver_problem(&s, x, &Control::new()).unwrap();
        let exact = p.exact.unwrap();
        let (exact_var, kurtosis) = is_moments(&p, 100_000);
        let n = 1u64 << 19;
        let band = 7.0 * ((kurtosis - 1.0) / n as f64).sqrt();
        println!("kurtosis {kurtosis:.1}: variance band ±{band:.3}");
        assert!(band < 0.2, "{band}");
        let est = estimate(
            &p.integral_problem(),
            Estimator::Is,
            1,
            n,
            7,
            &Control::new(),
        )
        .unwrap();
        let settings = crate::core::scene::MethodSettings::default();
        let img = render(
            &s,
            crate::core::scene::SceneMethod::Is,
            &settings,
            Goal::Samples(n),
            pixels,
            8,
            &Control::new(),
        )
        .unwrap();
        let (scene_mean, scene_var, scene_se) =
            (img.radiance[i], img.variance[i], img.std_error[i]);
        println!(
            "x = {x}: exact {exact:.6e}, var {exact_var:.4e}; 1-D IS {:.6e} var {:.4e}; \
             scene IS {scene_mean:.6e} var {scene_var:.4e}",
            est.estimate, est.variance
        );
        assert!(
            (est.estimate - exact).abs() <= 5.5 * est.std_error,
            "{est:?}"
        );
        assert!((scene_mean - exact).abs() <= 5.5 * scene_se);
        for v in [est.variance, scene_var] {
            assert!((v / exact_var - 1.0).abs() < band, "{v} vs {exact_var}");
        }
        // A deliberately wrong sampler: uniform in u.
        let mut wrong = p.clone();
        wrong.proposal = Proposal::parse("uniform", p.domain).unwrap();
        let wrong_var = is_moments(&wrong, 100_000).0;
        println!(
            "uniform in u: var {wrong_var:.4e} ({:.2} × exact)",
            wrong_var / exact_var
        );
        assert!((wrong_var / exact_var - 1.0).abs() > 4.0 * band);
        // RIS on the 1-D problem is unbiased too.
        let ris = estimate(
            &p.integral_problem(),
            Estimator::Ris,
            8,
            n / 4,
            9,
            &Control::new(),
        )
        .unwrap();
        assert!(
            (ris.estimate - exact).abs() <= 5.5 * ris.std_error,
            "{ris:?}"
        );
    }
}
