//! The scene's methods are unbiased pixel by pixel, against the exact reference — and these
//! tests would see a small bias: each states the smallest error it detects with probability
//! 0.99, computes it from the run's own variances and asserts it, and is shown to reject a
//! deliberately wrong rendering that is 1 % off.
//!
//! **Independent samples** (IS, RIS, streaming RIS): pixels are independent, so the test is
//! χ² = Σ_i z_i² over the pixels whose samples vary, z_i = (mean_i − reference_i) / se_i,
//! against the χ² law with as many degrees of freedom (n ≥ 4096 samples a pixel, so z_i is
//! normal to well within the threshold). Errors of either sign add up instead of
//! cancelling. A pixel whose samples are all equal (an umbra) must equal its reference.
//!
//! **Frames** (guided sampling, ReSTIR): spatial reuse, the guide's tiles and temporal reuse
//! correlate pixels, so each configuration is rendered R times with independent seeds and
//! the R vectors of per-pixel means over P pixels are tested with Hotelling's T², which is
//! exact for normal vectors with any covariance: (R − P) / (P (R − 1)) · T² follows
//! F(P, R − P). A run's pixel mean averages hundreds of frames, so it is close to normal.
//!
//! **Power.** "1 % off" means a rendering whose every pixel is 1 % too bright or too dark —
//! as a renderer whose contributions all carry a factor 1.01 is; each test also renders the
//! scene with its albedo × 1.01 and asserts that the statistic rejects it. The smallest
//! uniform relative bias b detected with probability 0.99 follows from the noncentrality
//! λ(b) = b² Σ_i (ref_i / se_i)² (χ²) or R b² refᵀ S⁻¹ ref (Hotelling, S the runs'
//! covariance), with the noncentral laws approximated after Patnaik (1949); each test
//! prints it and asserts the bound written in its doc comment.
//!
//! **False failures.** Every check rejects at α = 2·10⁻⁸; this file makes 18 of them, so a
//! correct implementation fails it with probability below 4·10⁻⁷ (a claimed reach has a
//! margin of 15–40 % over the measured one, and an arm twice the claim off is missed with
//! probability ~10⁻¹²). Seeds are fixed.

use statrs::distribution::{ChiSquared, ContinuousCDF, FisherSnedecor};

use ris_lab::core::parallel::Control;
use ris_lab::core::scene::{
    Goal, GuideSettings, MethodSettings, Mis, Reuse, Scene, SceneImage, SceneMethod, Spatial,
    reference, render,
};
use ris_lab::core::sir::BLOCK;

/// The rejection level of every check.
const ALPHA: f64 = 2e-8;

fn render_in(
    scene: &Scene,
    method: SceneMethod,
    settings: &MethodSettings,
    spp: u64,
    pixels: usize,
    seed: u64,
) -> SceneImage {
    let goal = Goal::Samples(spp);
    render(scene, method, settings, goal, pixels, seed, &Control::new()).unwrap()
}

/// The image of a renderer whose every contribution carries a factor 1 + `off` (as one
/// that takes the albedo 1 + `off` times too high): this image's means and standard errors
/// times 1 + `off`, sample for sample.
fn off_by(img: &SceneImage, off: f64) -> SceneImage {
    let f = 1.0 + off;
    SceneImage {
        radiance: img.radiance.iter().map(|v| v * f).collect(),
        std_error: img.std_error.iter().map(|v| v * f).collect(),
        ..img.clone()
    }
}

/// The smallest b with `power(b) ≥ 0.99`, for a power that grows with b (bisection on
/// [10⁻⁶, 10]).
fn reach(power: impl Fn(f64) -> f64) -> f64 {
    let (mut lo, mut hi) = (1e-6f64, 10.0f64);
    if power(hi) < 0.99 {
        return f64::INFINITY;
    }
    for _ in 0..100 {
        let mid = (lo * hi).sqrt();
        if power(mid) >= 0.99 {
            hi = mid
        } else {
            lo = mid
        }
    }
    hi
}

/// P(χ'²(k, λ) > c) after Patnaik: χ'² ≈ h · χ²(ν), h = (k + 2λ)/(k + λ),
/// ν = (k + λ)² / (k + 2λ).
fn noncentral_chi2_sf(c: f64, k: f64, lambda: f64) -> f64 {
    let h = (k + 2.0 * lambda) / (k + lambda);
    let nu = (k + lambda).powi(2) / (k + 2.0 * lambda);
    1.0 - ChiSquared::new(nu).unwrap().cdf(c / h)
}

/// The χ² test of an image's pixels against the reference.
#[derive(Debug)]
struct PixelChi2 {
    chi2: f64,
    dof: usize,
    critical: f64,
    /// The smallest uniform relative bias detected with probability 0.99.
    reach: f64,
}

fn pixel_chi2(img: &SceneImage, reference: &[f64]) -> PixelChi2 {
    let scale = reference.iter().fold(0.0f64, |a, &b| a.max(b));
    let (mut chi2, mut dof, mut per_b2) = (0.0, 0usize, 0.0);
    for (i, (&r, (&m, &se))) in reference
        .iter()
        .zip(img.radiance.iter().zip(&img.std_error))
        .enumerate()
    {
        if se > 0.0 {
            chi2 += ((m - r) / se).powi(2);
            per_b2 += (r / se).powi(2);
            dof += 1;
        } else {
            assert!(
                (m - r).abs() <= 1e-12 * scale,
                "pixel {i}: {m} (no spread) vs {r}"
            );
        }
    }
    let k = dof as f64;
    let critical = ChiSquared::new(k).unwrap().inverse_cdf(1.0 - ALPHA);
    let reach = reach(|b| noncentral_chi2_sf(critical, k, b * b * per_b2));
    PixelChi2 {
        chi2,
        dof,
        critical,
        reach,
    }
}

/// Renders `method` on `scene` against its reference: it must pass, the measured reach must
/// be at most the claimed `reach_at_most`, and the same rendering off by 1 % or by twice the
/// claim, whichever is more ([`off_by`]; at twice the reach the noncentrality is four times
/// what 0.99 power needs, so the arm is rejected but with probability ~10⁻¹²), must fail.
fn check_independent(
    scene: &Scene,
    method: SceneMethod,
    m: u64,
    spp: u64,
    pixels: usize,
    reach_at_most: f64,
    seed: u64,
) {
    let settings = MethodSettings::with_m(m);
    let reference = reference(scene, pixels, &Control::new()).unwrap();
    let img = render_in(scene, method, &settings, spp, pixels, seed);
    let t = pixel_chi2(&img, &reference);
    let arm = (2.0 * reach_at_most).max(0.01);
    let w = pixel_chi2(&off_by(&img, arm), &reference);
    eprintln!(
        "{} {method} M={m}: χ² = {:.1} on {} (critical {:.1}), {} % off: {:.1}; reach {:.2} %",
        scene.name,
        t.chi2,
        t.dof,
        t.critical,
        100.0 * arm,
        w.chi2,
        100.0 * t.reach
    );
    assert!(t.chi2 < t.critical, "{} {method}: {t:?}", scene.name);
    assert!(
        w.chi2 > w.critical,
        "{} {method} 1 % off passes: {w:?}",
        scene.name
    );
    assert!(t.reach <= reach_at_most, "{} {method}: {t:?}", scene.name);
}

/// IS, RIS and streaming RIS on penumbra, 32 pixels × 8192 samples: each detects a bias of
/// 0.58 % (IS), 0.23 % (RIS) with probability 0.99 (claimed ≤ 0.8 % and 0.5 %). Measured:
/// χ² = 29–53 on 29 degrees of freedom (critical 91.7); off by 1–1.6 %: χ² = 805 … 1989.
#[test]
fn independent_samples_are_unbiased_per_pixel_on_penumbra() {
    let s = Scene::builtin("penumbra").unwrap();
    check_independent(&s, SceneMethod::Is, 1, 8192, 32, 0.008, 11);
    check_independent(&s, SceneMethod::Ris, 8, 8192, 32, 0.005, 13);
    check_independent(&s, SceneMethod::StreamingRis, 8, 8192, 32, 0.005, 15);
}

/// The same on many-lights, 16 pixels, 2^17 samples per pixel for RIS and 2^18 for IS:
/// reach 0.98 % (RIS) and 1.21 % (IS; claimed ≤ 1.5 %: 1 % would take 1.5 times the
/// samples). Off by 2.4–3 %: χ² = 528–578 (critical 68.3).
#[test]
fn independent_samples_are_unbiased_per_pixel_on_many_lights() {
    let s = Scene::builtin("many-lights").unwrap();
    check_independent(&s, SceneMethod::Ris, 8, 1 << 17, 16, 0.012, 23);
    check_independent(&s, SceneMethod::StreamingRis, 8, 1 << 17, 16, 0.012, 25);
    check_independent(&s, SceneMethod::Is, 1, 1 << 18, 16, 0.015, 21);
}

/// Batch RIS with more candidates than a block selects within blocks and then among them (a
/// reservoir over the blocks' sums): unbiased, reach 0.03 %.
#[test]
fn ris_is_unbiased_per_pixel_with_more_candidates_than_a_block() {
    let s = Scene::builtin("penumbra").unwrap();
    check_independent(
        &s,
        SceneMethod::Ris,
        2 * BLOCK as u64 + 1,
        2048,
        16,
        0.01,
        77,
    );
}

// ------------------------------------------------------------------ frames

/// A method rendering in frames and what it reads.
#[derive(Debug, Clone, Copy)]
struct Config {
    method: SceneMethod,
    settings: MethodSettings,
}

impl Config {
    fn label(&self) -> String {
        format!("{} {}", self.method, self.settings.label(self.method))
    }
}

/// ReSTIR at M = `m` with these reuse settings (a confidence cap of 20 with temporal reuse).
fn restir(
    m: u64,
    spatial: Option<(u32, u32, u32)>,
    temporal: bool,
    visibility: bool,
    mis: Mis,
) -> Config {
    let reuse = Reuse {
        spatial: spatial.map(|(k, radius, iterations)| Spatial {
            k,
            radius,
            iterations,
        }),
        temporal: temporal.then_some(20.0),
        visibility,
        mis,
        ..Reuse::default()
    };
    Config {
        method: SceneMethod::Restir,
        settings: MethodSettings {
            m: Some(m),
            reuse,
            ..MethodSettings::default()
        },
    }
}

/// `c` with a guide of `bins` bins per light and defensive share `defensive` (1: it only
/// weighs the targets): ReSTIR with `--guide`, or guided sampling when `c` reuses nothing.
fn guided(c: Config, bins: u32, defensive: f64) -> Config {
    let mut settings = c.settings;
    settings.guide = GuideSettings {
        bins,
        defensive,
        ..GuideSettings::default()
    };
    settings.reuse.guide = true;
    let method = if settings.reuse.reuses() {
        SceneMethod::Restir
    } else {
        SceneMethod::Guided
    };
    Config { method, settings }
}

/// Solves L Lᵀ = `a` (n × n, row-major, symmetric positive definite) in place: the lower
/// triangle holds L. (n ≤ 64: not worth a linear-algebra crate in a test.)
fn cholesky(a: &mut [f64], n: usize) -> Option<()> {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if !(d > 0.0) {
            return None;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    Some(())
}

/// vᵀ (L Lᵀ)⁻¹ v = |L⁻¹ v|², L from [`cholesky`].
fn inverse_quadratic_form(l: &[f64], n: usize, v: &[f64]) -> f64 {
    let mut y = vec![0.0; n];
    for i in 0..n {
        let mut s = v[i];
        for k in 0..i {
            s -= l[i * n + k] * y[k];
        }
        y[i] = s / l[i * n + i];
    }
    y.iter().map(|y| y * y).sum()
}

/// Hotelling's test of R runs' per-pixel means against the reference.
#[derive(Debug)]
struct Hotelling {
    /// (R − P) / (P (R − 1)) · T², F(P, R − P)-distributed for an unbiased method.
    f: f64,
    critical: f64,
    pixels: usize,
    runs: usize,
    /// The smallest uniform relative bias detected with probability 0.99.
    reach: f64,
    /// The per-frame coefficient of variation of a run's pixel means, averaged over the
    /// pixels: √frames · sd(run mean) / reference.
    frame_cv: f64,
    /// Pixels whose runs all gave the same value, other than the reference (a certain bias).
    constant_and_wrong: Vec<usize>,
}

impl Hotelling {
    fn rejects(&self) -> bool {
        self.f > self.critical || !self.constant_and_wrong.is_empty()
    }
}

fn hotelling(runs: &[SceneImage], reference: &[f64]) -> Hotelling {
    let scale = reference.iter().fold(0.0f64, |a, &b| a.max(b));
    let r = runs.len();
    // The pixels whose run means vary; the others (umbrae) must be exactly the reference.
    let (mut used, mut constant_and_wrong) = (Vec::new(), Vec::new());
    for (i, &refi) in reference.iter().enumerate() {
        let first = runs[0].radiance[i];
        if runs.iter().all(|img| img.radiance[i] == first) {
            if (first - refi).abs() > 1e-12 * scale {
                constant_and_wrong.push(i);
            }
        } else {
            used.push(i);
        }
    }
    let p = used.len();
    assert!(r > p + 8, "{r} runs for {p} pixels");
    let d: Vec<Vec<f64>> = runs
        .iter()
        .map(|img| {
            used.iter()
                .map(|&i| img.radiance[i] - reference[i])
                .collect()
        })
        .collect();
    let mean: Vec<f64> = (0..p)
        .map(|j| d.iter().map(|row| row[j]).sum::<f64>() / r as f64)
        .collect();
    let mut cov = vec![0.0; p * p];
    for row in &d {
        for a in 0..p {
            for b in 0..=a {
                cov[a * p + b] += (row[a] - mean[a]) * (row[b] - mean[b]) / (r - 1) as f64;
            }
        }
    }
    for a in 0..p {
        for b in 0..a {
            cov[b * p + a] = cov[a * p + b];
        }
    }
    let frames = runs[0].spp as f64;
    let frame_cv = used
        .iter()
        .enumerate()
        .map(|(j, &i)| (cov[j * p + j] * frames).sqrt() / reference[i])
        .sum::<f64>()
        / p as f64;
    cholesky(&mut cov, p).expect("the runs' covariance is positive definite");
    let t2 = r as f64 * inverse_quadratic_form(&cov, p, &mean);
    let (d1, d2) = (p as f64, (r - p) as f64);
    let f = (r - p) as f64 / (p as f64 * (r - 1) as f64) * t2;
    let fisher = |a: f64, b: f64| FisherSnedecor::new(a, b).unwrap();
    let critical = fisher(d1, d2).inverse_cdf(1.0 - ALPHA);
    let refs: Vec<f64> = used.iter().map(|&i| reference[i]).collect();
    let per_b2 = r as f64 * inverse_quadratic_form(&cov, p, &refs);
    // Noncentral F after Patnaik: χ'²(P, λ)/P ≈ h χ²(ν)/P, so F' ≈ (h ν / P) F(ν, R − P).
    let power = |b: f64| {
        let lambda = b * b * per_b2;
        let h = (d1 + 2.0 * lambda) / (d1 + lambda);
        let nu = (d1 + lambda).powi(2) / (d1 + 2.0 * lambda);
        1.0 - fisher(nu, d2).cdf(critical * d1 / (h * nu))
    };
    Hotelling {
        f,
        critical,
        pixels: p,
        runs: r,
        reach: reach(power),
        frame_cv,
        constant_and_wrong,
    }
}

/// `runs` renderings of `c` on `scene`, `frames` frames of `pixels` pixels each, seeds from
/// `seed`: Hotelling's test must pass, the measured reach must be at most the claimed
/// `reach_at_most`, and the same runs off by twice that ([`off_by`]; four times the
/// noncentrality that 0.99 power needs, so it is rejected but with probability ~10⁻¹²) must
/// fail. Returns the test.
fn check_frames(
    scene: &Scene,
    c: Config,
    (runs, frames, pixels): (u64, u64, usize),
    reach_at_most: f64,
    seed: u64,
) -> Hotelling {
    let reference = reference(scene, pixels, &Control::new()).unwrap();
    let images: Vec<SceneImage> = (0..runs)
        .map(|r| {
            render_in(
                scene,
                c.method,
                &c.settings,
                frames,
                pixels,
                seed + 1000 * r,
            )
        })
        .collect();
    let t = hotelling(&images, &reference);
    let off: Vec<SceneImage> = images
        .iter()
        .map(|i| off_by(i, 2.0 * reach_at_most))
        .collect();
    let w = hotelling(&off, &reference);
    eprintln!(
        "{} {}: F = {:.2} on ({}, {}) (critical {:.2}), {} % off: {:.1}; reach {:.2} %, \
         frame cv {:.2}",
        scene.name,
        c.label(),
        t.f,
        t.pixels,
        t.runs - t.pixels,
        t.critical,
        200.0 * reach_at_most,
        w.f,
        100.0 * t.reach,
        t.frame_cv
    );
    assert!(!t.rejects(), "{} {}: {t:?}", scene.name, c.label());
    let (name, label) = (&scene.name, c.label());
    assert!(w.rejects(), "{name} {label}: off by twice the reach passes");
    assert!(
        t.reach <= reach_at_most,
        "{} {}: {t:?}",
        scene.name,
        c.label()
    );
    t
}

/// ReSTIR with temporal reuse whose confidence cap is `cap` × M.
fn with_cap(mut c: Config, cap: f64) -> Config {
    c.settings.reuse.temporal = Some(cap);
    c
}

/// Penumbra's ReSTIR settings without and with temporal reuse, and guided sampling, each
/// detecting a bias of at most the claimed reach (measured: 0.87 %, 0.75 %, 0.28 %, 0.34 %).
/// Mutations: the contribution weight W = (1/M) Σw / g without Ṽ in its target (frames.rs,
/// `Frame::initial`) gives F = 350 for guided sampling; the learned proposal's density
/// without the defensive share (guide/proposal.rs, `learned`) gives F = 15.8 (critical
/// 5.09).
#[test]
fn frames_are_unbiased_per_pixel_on_penumbra() {
    let s = Scene::builtin("penumbra").unwrap();
    let spatial = restir(8, Some((4, 16, 1)), false, true, Mis::Pairwise);
    check_frames(&s, spatial, (128, 128, 32), 0.01, 101);
    let temporal = with_cap(restir(8, Some((3, 8, 2)), true, true, Mis::Balance), 1.0);
    check_frames(&s, temporal, (128, 640, 32), 0.012, 102);
    let without_visibility = with_cap(restir(8, Some((4, 8, 2)), true, false, Mis::Pairwise), 4.0);
    check_frames(&s, without_visibility, (96, 64, 32), 0.01, 103);
    let guided_sampling = guided(restir(1, None, false, false, Mis::Pairwise), 8, 0.1);
    check_frames(&s, guided_sampling, (96, 64, 32), 0.01, 104);
}

/// ReSTIR with the guide on penumbra, its targets only and with its learned proposal: reach
/// 1.3 % and 1.1 % (claimed ≤ 2 %). Mutation: W without Ṽ gives F = 71.8 (critical 4.37).
#[test]
fn restir_with_the_guide_is_unbiased_per_pixel_on_penumbra() {
    let s = Scene::builtin("penumbra").unwrap();
    let reuse = with_cap(restir(8, Some((3, 8, 2)), true, true, Mis::Balance), 1.0);
    check_frames(&s, guided(reuse, 8, 1.0), (128, 256, 32), 0.02, 111);
    check_frames(&s, guided(reuse, 8, 0.1), (128, 256, 32), 0.02, 112);
}

/// many-lights with 200 of its 800 slats (shadow rays four times cheaper, the same kind of
/// louvre shadows), for ReSTIR's settings.
fn many_lights_200() -> Scene {
    ris_lab::core::scene::with_occluders(&Scene::builtin("many-lights").unwrap(), 200).unwrap()
}

/// ReSTIR's spatial, temporal and combined reuse with visibility on many-lights (200
/// slats): reach 1.4–2.0 % (claimed ≤ 2.5 %); 1 % would take four times the frames (about
/// 30 s more on this machine).
#[test]
fn restir_is_unbiased_per_pixel_on_many_lights() {
    let s = many_lights_200();
    let both = with_cap(restir(8, Some((3, 8, 2)), true, true, Mis::Pairwise), 1.0);
    check_frames(&s, both, (96, 128, 32), 0.025, 121);
    let spatial = restir(8, Some((4, 16, 1)), false, true, Mis::Balance);
    check_frames(&s, spatial, (96, 128, 32), 0.02, 122);
    let temporal = with_cap(restir(8, None, true, true, Mis::Pairwise), 1.0);
    check_frames(&s, temporal, (96, 128, 32), 0.02, 123);
}

/// Guided sampling at its best setting (M = 1, 32 bins) on the whole many-lights scene:
/// reach 1.3 % (claimed ≤ 2 %; 1 % would take 1.8 times the frames). Mutations: W without
/// Ṽ gives F = 3282, the density without the defensive share F = 36.4 (critical 4.26).
#[test]
fn guided_sampling_is_unbiased_per_pixel_on_many_lights() {
    let s = Scene::builtin("many-lights").unwrap();
    let best = guided(restir(1, None, false, false, Mis::Pairwise), 32, 0.1);
    check_frames(&s, best, (128, 256, 32), 0.02, 131);
}

/// ReSTIR with the guide's targets under temporal reuse, where the MIS weights must not read
/// the guide (`Combiner::guide_in_mis`): its samples' own shadow rays taught it. Mutation:
/// `guide_in_mis` returning `self.guide.is_some()` (dropping the temporal condition) gave
/// F = 7.61 on (32, 96), critical 4.26 — rejected; unmutated F ≈ 1. Reach 1.3 % (claimed ≤
/// 2 %).
#[test]
fn restir_keeps_the_guide_out_of_temporal_mis_weights() {
    let s = many_lights_200();
    let reuse = with_cap(restir(8, Some((2, 8, 1)), true, true, Mis::Pairwise), 2.0);
    check_frames(&s, guided(reuse, 16, 1.0), (128, 256, 32), 0.02, 141);
}

/// The biased mode is seen: uniform (1/M) weights with visibility reuse count the
/// confidence of occluded neighbours, and the image darkens near shadow edges.
#[test]
fn uniform_weights_with_visibility_reuse_are_biased() {
    for s in [Scene::builtin("penumbra").unwrap(), many_lights_200()] {
        let c = restir(8, Some((4, 16, 1)), false, true, Mis::Uniform);
        let reference = reference(&s, 32, &Control::new()).unwrap();
        let images: Vec<SceneImage> = (0..64)
            .map(|r| render_in(&s, c.method, &c.settings, 16, 32, 151 + 1000 * r))
            .collect();
        let t = hotelling(&images, &reference);
        eprintln!(
            "{} {}: F = {:.1} (critical {:.2}), pixels always wrong: {:?}",
            s.name,
            c.label(),
            t.f,
            t.critical,
            t.constant_and_wrong
        );
        assert!(t.rejects(), "{} {}: {t:?}", s.name, c.label());
    }
}
