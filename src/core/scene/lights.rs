//! The scene prepared for sampling: its lights (the one model of an emitter that the
//! samplers, the guide and the receiver-point problem share), the power proposal over them
//! and the occluders, built once per scene in O(E) for E emitters.
//!
//! The power proposal draws a light with probability ∝ power (alias table) and a uniform
//! place t ∈ [0, 1) along it: density p(y) = L_e / Φ in the length measure. Its candidates'
//! weights for the target g = ρ/2 · L_e · G are w = g/p = ρ/2 · Φ · G.

use std::sync::Arc;

use pulp::{Simd, WithSimd};

use super::Scene;
use super::geometry::{Point, RECEIVER_NORMAL, geometry};
use super::occluders::Occluders;
use crate::core::error::{CoreError, Result};
use crate::core::sampling::AliasTable;
use crate::core::simd;

/// An emitter laid out for sampling. Lights are numbered as the scene's emitters are, also
/// those of power 0 (which the power proposal never draws), so that a light keeps its
/// number from frame to frame of a moving scene.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Light {
    pub(crate) a: Point,
    pub(crate) d: Point,
    pub(crate) normal: Point,
    /// ρ/2 · L_e: the unshadowed contribution of a point y on it is this × G(x, y).
    pub(crate) scale: f64,
    /// The length of the emitter.
    pub(crate) length: f64,
    /// The power proposal's density on it, L_e / Φ (0 for a light of power 0).
    pub(crate) density: f64,
}

impl Light {
    /// The point at place t ∈ [0, 1] along the emitter.
    #[inline(always)]
    pub(crate) fn point(&self, t: f64) -> Point {
        [self.a[0] + t * self.d[0], self.a[1] + t * self.d[1]]
    }

    /// g: the unshadowed contribution ρ/2 · L_e · G(x, y) of its point y to receiver point x.
    #[inline(always)]
    pub(crate) fn target(&self, x: Point, y: Point) -> f64 {
        self.scale * geometry(x, RECEIVER_NORMAL, y, self.normal)
    }
}

/// Counters of rendering work.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Tally {
    pub(crate) shadow_tests: u64,
    pub(crate) occluder_tests: u64,
    pub(crate) candidates: u64,
    pub(crate) nulls: u64,
}

impl Tally {
    pub(crate) fn add(&mut self, o: &Tally) {
        self.shadow_tests += o.shadow_tests;
        self.occluder_tests += o.occluder_tests;
        self.candidates += o.candidates;
        self.nulls += o.nulls;
    }
}

/// Buffers of one block of candidates of one receiver point.
#[derive(Debug, Default)]
pub(crate) struct Candidates {
    /// Two uniform numbers per candidate (light, place along it), in order; a guided draw
    /// writes each candidate's place t back into the second.
    pub(crate) pairs: Vec<f64>,
    /// The light of each candidate.
    pub(crate) lights: Vec<u32>,
    pub(crate) ys: Vec<Point>,
    /// The resampling weight of each candidate.
    pub(crate) ws: Vec<f64>,
    /// A streaming draw's reservoir numbers.
    pub(crate) keep: Vec<f64>,
}

impl Candidates {
    /// Candidate `k`: its point, light and place along the light.
    #[inline]
    pub(crate) fn item(&self, k: usize) -> (Point, u32, f64) {
        (self.ys[k], self.lights[k], self.pairs[2 * k + 1])
    }
}

/// A scene prepared for sampling: the lights, the power proposal's alias table over those of
/// positive power and the occluders, built once and shared by every pass.
#[derive(Debug)]
pub struct Prepared {
    scene: Scene,
    pub(crate) lights: Vec<Light>,
    /// The power proposal over the lights of positive power, and the light of each entry.
    table: AliasTable,
    lit: Vec<u32>,
    /// ρ/2 · Φ: a candidate of the power proposal has w = g/p = (ρ/2 L_e G)/(L_e/Φ) = this × G.
    weight_scale: f64,
    pub(crate) occluders: Occluders,
}

impl Prepared {
    /// Validates and prepares `scene`.
    pub fn new(scene: &Scene) -> Result<Arc<Prepared>> {
        scene.validate()?;
        let lit: Vec<u32> = (0..scene.emitters.len() as u32)
            .filter(|&i| scene.emitters[i as usize].power() > 0.0)
            .collect();
        let powers: Vec<f64> = lit
            .iter()
            .map(|&i| scene.emitters[i as usize].power())
            .collect();
        let total: f64 = powers.iter().sum();
        let lights = scene
            .emitters
            .iter()
            .map(|e| Light {
                a: e.segment.a,
                d: e.segment.direction(),
                normal: e.segment.normal(),
                scale: 0.5 * scene.albedo * e.radiance,
                length: e.segment.length(),
                density: if e.power() > 0.0 {
                    e.radiance / total
                } else {
                    0.0
                },
            })
            .collect();
        Ok(Arc::new(Prepared {
            scene: scene.clone(),
            lights,
            table: AliasTable::new(&powers),
            lit,
            weight_scale: 0.5 * scene.albedo * total,
            occluders: Occluders::new(&scene.occluders),
        }))
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The number of lights (the scene's emitters).
    pub fn light_count(&self) -> usize {
        self.lights.len()
    }

    /// The light the power proposal picks with the uniform number `u`.
    #[inline]
    pub(crate) fn pick_light(&self, u: f64) -> u32 {
        self.lit[self.table.pick(u)]
    }

    /// The power proposal's candidate of receiver point x at light `light`, place t: its
    /// point and its weight w = ρ/2 · Φ · G.
    #[inline(always)]
    pub(crate) fn power_candidate(&self, x: Point, light: u32, t: f64) -> (Point, f64) {
        let l = &self.lights[light as usize];
        let y = l.point(t);
        (
            y,
            self.weight_scale * geometry(x, RECEIVER_NORMAL, y, l.normal),
        )
    }

    /// The power proposal's candidates at the uniform pairs `c.pairs` into `c.lights`,
    /// `c.ys` and `c.ws`: the lights picked, then points and weights w = ρ/2 · Φ · G in one
    /// loop on the widest vector units (each as [`Prepared::power_candidate`] makes it).
    pub(crate) fn power_candidates(&self, x: Point, c: &mut Candidates) {
        let n = c.pairs.len() / 2;
        c.lights.clear();
        c.lights
            .extend(c.pairs.chunks_exact(2).map(|p| self.pick_light(p[0])));
        c.ys.resize(n, [0.0; 2]);
        c.ws.resize(n, 0.0);
        struct Make<'a> {
            p: &'a Prepared,
            x: Point,
            pairs: &'a [f64],
            lights: &'a [u32],
            ys: &'a mut [Point],
            ws: &'a mut [f64],
        }
        impl WithSimd for Make<'_> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: Simd>(self, _: S) {
                let n = self.ws.len();
                let (lights, ys, ws) = (&self.lights[..n], &mut self.ys[..n], &mut self.ws[..n]);
                let pairs = &self.pairs[..2 * n];
                for j in 0..n {
                    (ys[j], ws[j]) = self.p.power_candidate(self.x, lights[j], pairs[2 * j + 1]);
                }
            }
        }
        simd::dispatch(Make {
            p: self,
            x,
            pairs: &c.pairs,
            lights: &c.lights,
            ys: &mut c.ys,
            ws: &mut c.ws,
        });
    }

    /// g at receiver point x: the unshadowed contribution ρ/2 · L_e · G of point y on
    /// light `light`.
    #[inline]
    pub(crate) fn target(&self, x: Point, y: Point, light: u32) -> f64 {
        self.lights[light as usize].target(x, y)
    }

    /// One shadow ray: whether the open segment x → y passes every occluder, counted.
    #[inline]
    pub(crate) fn visible(&self, x: Point, y: Point, tally: &mut Tally) -> bool {
        let (visible, tests) = self.occluders.visible(x, y);
        tally.shadow_tests += 1;
        tally.occluder_tests += tests;
        visible
    }

    /// The error for a contribution to `pixel` beyond f64's range.
    #[cold]
    pub(crate) fn overflow(&self, pixel: usize, x: Point, value: f64) -> CoreError {
        CoreError::NonFinite {
            what: format!(
                "the contribution to pixel {pixel} of scene `{}`",
                self.scene.name
            ),
            x: x[0],
            value,
        }
    }
}
