//! Per-pixel estimators of the receiver's outgoing radiance: importance sampling of the
//! lights by power, and RIS towards the unshadowed contribution (batch and streaming).
//!
//! A candidate is a light drawn with probability ∝ power (alias table) and a uniform point
//! y on it: density p(y) = L_e / Φ in the length measure, Φ = Σ power. Its target is the
//! unshadowed contribution g = ρ/2 · L_e · G(x, y), so its weight w = g/p = ρ/2 · Φ · G.
//! IS returns V(y) · w; RIS draws M candidates, selects one ∝ w and returns
//! V(y) · (1/M) Σ w. A candidate with w = 0 (facing away, below the horizon) needs no shadow
//! ray, nor does a RIS sample whose candidates all have w = 0 (a null sample).
//!
//! Outputs are numbered pixel-major (output j is sample j mod spp of pixel j / spp) and run
//! in reproducible chunks ([`parallel::run_chunks`]), so an image depends only on the seed.
//! A candidate consumes two uniform numbers (light, then position on it); IS consumes one
//! more per sample, the selection number of a one-candidate batch draw, so RIS with M = 1
//! reproduces IS sample for sample.

use crate::core::sampling::Moments;
use std::fmt;
use std::str::FromStr;
use std::time::Instant;

use rand::Rng;
use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::geometry::{Occluders, Point, RECEIVER_NORMAL, geometry};
use super::{MAX_PIXELS, Scene};
use crate::core::error::{CoreError, Result};
use crate::core::parallel::{self, Control};
use crate::core::sampling::{AliasTable, Reservoir};

/// Outputs between two looks at the cancel flag inside a chunk.
const CANCEL_CHECK: u64 = 16;

/// A per-pixel estimator of L_o.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SceneMethod {
    /// Importance sampling: a light ∝ power, a uniform point on it, one shadow ray.
    Is,
    /// RIS, batch selection: M IS candidates resampled towards the unshadowed
    /// contribution, one shadow ray for the chosen one.
    Ris,
    /// RIS with a weighted reservoir (O(1) memory, one extra uniform per candidate).
    StreamingRis,
}

impl SceneMethod {
    /// Every method.
    pub const ALL: [SceneMethod; 3] =
        [SceneMethod::Is, SceneMethod::Ris, SceneMethod::StreamingRis];

    /// Short name: `is`, `ris` or `streaming-ris`.
    pub fn name(self) -> &'static str {
        match self {
            SceneMethod::Is => "is",
            SceneMethod::Ris => "ris",
            SceneMethod::StreamingRis => "streaming-ris",
        }
    }

    /// Whether the method resamples M candidates.
    pub fn resamples(self) -> bool {
        !matches!(self, SceneMethod::Is)
    }
}

impl fmt::Display for SceneMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for SceneMethod {
    type Err = CoreError;

    fn from_str(s: &str) -> Result<SceneMethod> {
        let key = s.trim().to_ascii_lowercase();
        SceneMethod::ALL
            .into_iter()
            .find(|m| m.name() == key)
            .ok_or_else(|| {
                CoreError::parameter(
                    "method",
                    format!(
                        "unknown method `{}` (known: {})",
                        s.trim(),
                        SceneMethod::ALL.map(SceneMethod::name).join(", ")
                    ),
                )
            })
    }
}

/// A rendered receiver: per-pixel estimates of L_o and what they cost.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneImage {
    /// The scene's name.
    pub scene: String,
    /// The estimator used.
    pub method: SceneMethod,
    /// Candidates per sample (1 for IS).
    pub m: u64,
    /// Samples per pixel.
    pub spp: u64,
    /// Mean radiance of each pixel.
    pub radiance: Vec<f64>,
    /// Standard error of each pixel's mean, √(variance / spp) (0 when spp = 1).
    pub std_error: Vec<f64>,
    /// Sample variance of one sample of each pixel (0 when spp = 1).
    pub variance: Vec<f64>,
    /// Shadow rays traced (one per sample whose candidate can contribute).
    pub shadow_rays: u64,
    /// Ray–occluder intersection tests done by those rays (each stops at its first hit).
    pub occluder_tests: u64,
    /// Candidates drawn.
    pub candidates: u64,
    /// Samples whose candidates all had zero unshadowed contribution.
    pub null_samples: u64,
    /// Wall-clock time of the rendering.
    pub seconds: f64,
}

impl SceneImage {
    /// Number of pixels.
    /// Adds this image's per-pixel samples to `moments` (one per pixel).
    pub fn merge_into(&self, moments: &mut [Moments]) {
        for (mo, (&mean, &var)) in moments
            .iter_mut()
            .zip(self.radiance.iter().zip(&self.variance))
        {
            mo.merge(&Moments {
                count: self.spp,
                mean,
                m2: var * self.spp.saturating_sub(1) as f64,
            });
        }
    }

    pub fn pixels(&self) -> usize {
        self.radiance.len()
    }

    /// Per-sample variance averaged over the pixels.
    pub fn mean_variance(&self) -> f64 {
        if self.variance.is_empty() {
            0.0
        } else {
            self.variance.iter().sum::<f64>() / self.variance.len() as f64
        }
    }
}

/// Mean squared error over the pixels of `image` against `reference` (same pixel count).
pub fn mse(image: &SceneImage, reference: &[f64]) -> Result<f64> {
    if image.radiance.len() != reference.len() || reference.is_empty() {
        return Err(CoreError::parameter(
            "reference",
            format!(
                "the image has {} pixels but the reference {}",
                image.radiance.len(),
                reference.len()
            ),
        ));
    }
    let s: f64 = image
        .radiance
        .iter()
        .zip(reference)
        .map(|(a, b)| (a - b) * (a - b))
        .sum();
    Ok(s / reference.len() as f64)
}

/// Efficiency 1 / (MSE · seconds) of `image` against `reference`.
pub fn efficiency(image: &SceneImage, reference: &[f64]) -> Result<f64> {
    Ok(1.0 / (mse(image, reference)? * image.seconds))
}

/// An emitter laid out for sampling.
#[derive(Debug, Clone, Copy)]
struct Light {
    a: Point,
    d: Point,
    normal: Point,
}

/// One candidate: an emitter point, w = g/p (g the unshadowed contribution).
#[derive(Debug, Clone, Copy)]
struct Candidate {
    y: Point,
    w: f64,
}

/// Counters and per-pixel moments of a run.
#[derive(Debug, Clone, Default)]
struct Tally {
    rays: u64,
    tests: u64,
    candidates: u64,
    nulls: u64,
}

impl Tally {
    fn add(&mut self, o: &Tally) {
        self.rays += o.rays;
        self.tests += o.tests;
        self.candidates += o.candidates;
        self.nulls += o.nulls;
    }
}

/// What one chunk yields: moments of the pixels it touched, in order, and its counters.
#[derive(Debug, Default)]
struct ChunkOut {
    pixels: Vec<(usize, Moments)>,
    tally: Tally,
}

/// A scene prepared for sampling.
struct Prepared<'a> {
    scene: &'a Scene,
    /// The emitters of positive power.
    lights: Vec<Light>,
    table: AliasTable,
    /// ρ/2 · Σ power: a candidate's weight is w = g/p = (ρ/2 L_e G)/(L_e / Σ power) =
    /// this × G.
    weight_scale: f64,
    occluders: Occluders,
}

impl<'a> Prepared<'a> {
    fn new(scene: &'a Scene) -> Result<Prepared<'a>> {
        scene.validate()?;
        let lit: Vec<_> = scene.emitters.iter().filter(|e| e.power() > 0.0).collect();
        let powers: Vec<f64> = lit.iter().map(|e| e.power()).collect();
        let lights = lit
            .iter()
            .map(|e| Light {
                a: e.segment.a,
                d: e.segment.direction(),
                normal: e.segment.normal(),
            })
            .collect();
        Ok(Prepared {
            scene,
            lights,
            table: AliasTable::new(&powers),
            weight_scale: 0.5 * scene.albedo * powers.iter().sum::<f64>(),
            occluders: Occluders::new(&scene.occluders),
        })
    }

    /// One IS candidate for receiver point x (two uniform numbers: the light, the point on
    /// it). Its density in the length measure is p = L_e / Σ power.
    #[inline]
    fn candidate<R: Rng + ?Sized>(&self, x: Point, rng: &mut R) -> Candidate {
        let light = &self.lights[self.table.pick(rng.random::<f64>())];
        let t = rng.random::<f64>();
        let y = [light.a[0] + t * light.d[0], light.a[1] + t * light.d[1]];
        let w = self.weight_scale * geometry(x, RECEIVER_NORMAL, y, light.normal);
        Candidate { y, w }
    }

    #[inline]
    fn shadow(&self, x: Point, y: Point, tally: &mut Tally) -> bool {
        let (visible, tests) = self.occluders.visible(x, y);
        tally.rays += 1;
        tally.tests += tests;
        visible
    }

    #[cold]
    fn overflow(&self, pixel: usize, x: Point, value: f64) -> CoreError {
        CoreError::NonFinite {
            what: format!(
                "the contribution to pixel {pixel} of scene `{}`",
                self.scene.name
            ),
            x: x[0],
            value,
        }
    }

    /// One sample of L_o(x).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn sample<R: Rng + ?Sized>(
        &self,
        method: SceneMethod,
        m: u64,
        x: Point,
        rng: &mut R,
        scratch: &mut (Vec<Point>, Vec<f64>),
        tally: &mut Tally,
    ) -> f64 {
        match method {
            SceneMethod::Is => {
                let c = self.candidate(x, rng);
                // The selection number of a one-candidate batch draw (stream alignment).
                let _ = rng.random::<f64>();
                tally.candidates += 1;
                if c.w > 0.0 && self.shadow(x, c.y, tally) {
                    c.w
                } else {
                    0.0
                }
            }
            SceneMethod::Ris => {
                let (ys, cum) = scratch;
                ys.clear();
                cum.clear();
                let mut sum = 0.0;
                for _ in 0..m {
                    let c = self.candidate(x, rng);
                    sum += c.w;
                    ys.push(c.y);
                    cum.push(sum);
                }
                tally.candidates += m;
                let u = rng.random::<f64>();
                if !(sum > 0.0) {
                    tally.nulls += 1;
                    return 0.0;
                }
                let target = u * sum;
                let n = cum.len();
                let mut k = cum.partition_point(|&c| c <= target);
                if k >= n {
                    k = n - 1;
                    while k > 0 && cum[k] == cum[k - 1] {
                        k -= 1;
                    }
                }
                if self.shadow(x, ys[k], tally) {
                    sum / m as f64
                } else {
                    0.0
                }
            }
            SceneMethod::StreamingRis => {
                let mut r = Reservoir::<Point>::new();
                for _ in 0..m {
                    let c = self.candidate(x, rng);
                    r.add(c.y, c.w, rng.random::<f64>());
                }
                tally.candidates += m;
                match r.sample() {
                    Some(&y) => {
                        if self.shadow(x, y, tally) {
                            r.mean_weight()
                        } else {
                            0.0
                        }
                    }
                    None => {
                        tally.nulls += 1;
                        0.0
                    }
                }
            }
        }
    }

    /// Outputs [first, first + count) of a pass with `spp` samples per pixel.
    #[allow(clippy::too_many_arguments)]
    fn chunk<R: Rng + ?Sized>(
        &self,
        method: SceneMethod,
        m: u64,
        spp: u64,
        pixels: usize,
        first: u64,
        count: u64,
        rng: &mut R,
        control: &Control,
    ) -> Result<ChunkOut> {
        let mut out = ChunkOut::default();
        let mut scratch = (Vec::new(), Vec::new());
        let mut current: Option<(usize, Moments)> = None;
        for j in first..first + count {
            if (j - first).is_multiple_of(CANCEL_CHECK) && control.is_cancelled() {
                return Err(CoreError::Cancelled);
            }
            let pixel = (j / spp) as usize;
            let x = Scene::pixel_centre(pixel, pixels);
            let c = self.sample(method, m, x, rng, &mut scratch, &mut out.tally);
            if !c.is_finite() {
                return Err(self.overflow(pixel, x, c));
            }
            match &mut current {
                Some((p, mo)) if *p == pixel => mo.add(c),
                _ => {
                    if let Some(done) = current.take() {
                        out.pixels.push(done);
                    }
                    let mut mo = Moments::default();
                    mo.add(c);
                    current = Some((pixel, mo));
                }
            }
        }
        out.pixels.extend(current);
        control.add_done(count);
        Ok(out)
    }

    /// One pass of `spp` samples per pixel, folded into `moments` and `tally`.
    #[allow(clippy::too_many_arguments)]
    fn pass(
        &self,
        method: SceneMethod,
        m: u64,
        spp: u64,
        seed: u64,
        control: &Control,
        moments: &mut [Moments],
        tally: &mut Tally,
    ) -> Result<()> {
        let pixels = moments.len();
        let n = (pixels as u64).checked_mul(spp).ok_or_else(|| {
            CoreError::parameter("spp", format!("{pixels} pixels × {spp} samples overflows"))
        })?;
        let mut acc = (moments, tally);
        parallel::run_chunks(
            n,
            seed,
            control,
            &mut acc,
            |rng, k, count| {
                self.chunk(
                    method,
                    m,
                    spp,
                    pixels,
                    k * parallel::CHUNK,
                    count,
                    rng,
                    control,
                )
            },
            |(moments, tally), r: ChunkOut| {
                for (p, mo) in &r.pixels {
                    moments[*p].merge(mo);
                }
                tally.add(&r.tally);
            },
            |_, _| {},
        )
    }
}

fn check_parameters(m: u64, pixels: usize) -> Result<()> {
    if m == 0 {
        return Err(CoreError::parameter(
            "M",
            "at least one candidate is needed (M ≥ 1)",
        ));
    }
    if pixels == 0 || pixels > MAX_PIXELS {
        return Err(CoreError::parameter(
            "pixels",
            format!("{pixels}: between 1 and {MAX_PIXELS} receiver pixels are needed"),
        ));
    }
    Ok(())
}

fn image(
    scene: &Scene,
    method: SceneMethod,
    m: u64,
    spp: u64,
    moments: &[Moments],
    tally: Tally,
    seconds: f64,
) -> SceneImage {
    let variance: Vec<f64> = moments.iter().map(Moments::variance).collect();
    SceneImage {
        scene: scene.name.clone(),
        method,
        m: if method.resamples() { m } else { 1 },
        spp,
        radiance: moments.iter().map(|mo| mo.mean).collect(),
        std_error: variance.iter().map(|v| (v / spp as f64).sqrt()).collect(),
        variance,
        shadow_rays: tally.rays,
        occluder_tests: tally.tests,
        candidates: tally.candidates,
        null_samples: tally.nulls,
        seconds,
    }
}

/// Renders `pixels` receiver pixels with `spp` samples each (`m` candidates per sample for
/// RIS; ignored by IS) on the current rayon pool. The image depends only on the seed, not
/// on the thread count; `control` can cancel the run and reports progress in samples.
pub fn render(
    scene: &Scene,
    method: SceneMethod,
    m: u64,
    spp: u64,
    pixels: usize,
    seed: u64,
    control: &Control,
) -> Result<SceneImage> {
    check_parameters(m, pixels)?;
    if spp == 0 {
        return Err(CoreError::parameter(
            "spp",
            "at least one sample per pixel is needed",
        ));
    }
    let start = Instant::now();
    let prepared = Prepared::new(scene)?;
    let mut moments = vec![Moments::default(); pixels];
    let mut tally = Tally::default();
    prepared.pass(method, m, spp, seed, control, &mut moments, &mut tally)?;
    Ok(image(
        scene,
        method,
        m,
        spp,
        &moments,
        tally,
        start.elapsed().as_secs_f64(),
    ))
}

/// The seed of pass `k` of [`render_for`] (pass 0 uses the seed itself).
fn pass_seed(seed: u64, k: u64) -> u64 {
    seed ^ k.wrapping_mul(0x9E37_79B9_7F4A_7C15)
}

/// Renders for about `seconds_budget` seconds: passes that double the samples per pixel
/// (1, 1, 2, 4, … more) while the next one is predicted to fit, then one last pass sized to
/// the time left. The image's `spp` is the total reached and `seconds` the time used; the
/// image is reproducible for a seed given the same sequence of passes (which depends on
/// timing). At least one sample per pixel is always taken.
pub fn render_for(
    scene: &Scene,
    method: SceneMethod,
    m: u64,
    pixels: usize,
    seed: u64,
    seconds_budget: f64,
    control: &Control,
) -> Result<SceneImage> {
    check_parameters(m, pixels)?;
    if !(seconds_budget > 0.0 && seconds_budget.is_finite()) {
        return Err(CoreError::parameter(
            "time budget",
            format!("{seconds_budget} s: it must be a positive number of seconds"),
        ));
    }
    let start = Instant::now();
    let prepared = Prepared::new(scene)?;
    let mut moments = vec![Moments::default(); pixels];
    let mut tally = Tally::default();
    let mut total_spp = 0u64;
    let mut next = 1u64;
    let mut k = 0u64;
    loop {
        let t0 = Instant::now();
        prepared.pass(
            method,
            m,
            next,
            pass_seed(seed, k),
            control,
            &mut moments,
            &mut tally,
        )?;
        let pass_seconds = t0.elapsed().as_secs_f64();
        total_spp += next;
        k += 1;
        let per_spp = pass_seconds / next as f64;
        let left = seconds_budget - start.elapsed().as_secs_f64();
        if !(left > 0.0) {
            break;
        }
        let fits = if per_spp > 0.0 {
            (left / per_spp).floor()
        } else {
            f64::MAX
        };
        // Double the total if it fits, else fill the time left.
        let want = total_spp as f64;
        let spp = want.min(fits).min(u32::MAX as f64);
        if !(spp >= 1.0) {
            break;
        }
        next = spp as u64;
    }
    Ok(image(
        scene,
        method,
        m,
        total_spp,
        &moments,
        tally,
        start.elapsed().as_secs_f64(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene() -> Scene {
        Scene::builtin("penumbra").unwrap()
    }

    #[test]
    fn names_round_trip() {
        for m in SceneMethod::ALL {
            assert_eq!(m.name().parse::<SceneMethod>().unwrap(), m);
            assert_eq!(
                serde_json::to_string(&m).unwrap(),
                format!("\"{}\"", m.name())
            );
        }
        assert!("nope".parse::<SceneMethod>().is_err());
    }

    #[test]
    fn counts_add_up() {
        let s = scene();
        let c = Control::new();
        let is = render(&s, SceneMethod::Is, 1, 10, 8, 1, &c).unwrap();
        assert_eq!(is.candidates, 80);
        assert!(is.shadow_rays <= 80);
        assert!(is.occluder_tests <= is.shadow_rays);
        for method in [SceneMethod::Ris, SceneMethod::StreamingRis] {
            let r = render(&s, method, 4, 10, 8, 1, &c).unwrap();
            assert_eq!(r.candidates, 320);
            assert_eq!(r.shadow_rays + r.null_samples, 80);
            assert_eq!(r.m, 4);
        }
        assert_eq!(c.done(), 240);
    }

    #[test]
    fn pixels_span_chunks() {
        // 3 pixels × 5000 samples cross chunk boundaries inside pixels.
        let s = scene();
        let img = render(&s, SceneMethod::Is, 1, 5000, 3, 2, &Control::new()).unwrap();
        assert_eq!(img.candidates, 15_000);
        // Pixel 1 (x = 1/2) is in the umbra.
        assert_eq!((img.radiance[1], img.std_error[1]), (0.0, 0.0));
        assert!(img.radiance[0] > 0.0 && img.std_error[0] > 0.0);
    }

    #[test]
    fn bad_parameters_rejected() {
        let s = scene();
        let c = Control::new();
        assert!(render(&s, SceneMethod::Ris, 0, 1, 4, 1, &c).is_err());
        assert!(render(&s, SceneMethod::Ris, 1, 0, 4, 1, &c).is_err());
        assert!(render(&s, SceneMethod::Ris, 1, 1, 0, 1, &c).is_err());
        assert!(render_for(&s, SceneMethod::Is, 1, 4, 1, f64::NAN, &c).is_err());
        assert!(render_for(&s, SceneMethod::Is, 1, 4, 1, 0.0, &c).is_err());
        let img = render(&s, SceneMethod::Is, 1, 1, 4, 1, &c).unwrap();
        assert!(mse(&img, &[0.0; 3]).is_err());
        let mut bad = s.clone();
        bad.emitters[0].radiance = f64::NAN;
        assert!(render(&bad, SceneMethod::Is, 1, 1, 4, 1, &c).is_err());
    }

    #[test]
    fn cancelled_render_stops() {
        let c = Control::new();
        c.cancel();
        assert_eq!(
            render(&scene(), SceneMethod::Ris, 4, 10, 8, 1, &c),
            Err(CoreError::Cancelled)
        );
    }

    #[test]
    fn render_for_reaches_some_samples() {
        let img = render_for(&scene(), SceneMethod::Ris, 4, 16, 3, 0.05, &Control::new()).unwrap();
        assert!(img.spp >= 1);
        assert_eq!(img.candidates, 4 * 16 * img.spp);
        assert!(img.seconds > 0.0);
    }
}
