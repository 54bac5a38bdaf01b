//! Guiding: what a rendering learns from its own shadow rays about where light comes
//! through, and how it draws and weighs candidates with it. This is adaptive importance
//! sampling in the manner of the path-guiding literature (Vorba et al. 2014 and the
//! SIGGRAPH 2019 course "Path Guiding in Production"; Müller, Gross and Novák 2017, whose
//! learned distributions are also rebuilt on a doubling schedule), reduced to flatland's
//! direct light, with a defensive mixture (Hesterberg 1995; Owen and Zhou 2000) that keeps it
//! unbiased.
//!
//! The **guide** has two parts:
//! - the *visibility cache* ([`Cache`]): for each pixel, light and bin along the light (a
//!   *cell*), the shadow rays the pixel traced into the cell and how many were unoccluded,
//!   and the same counts for the pixel's tile of [`TILE`] pixels. A cell's visibility
//!   estimate Ṽ ([`estimate`]) is computed where it is read, from three levels of counts,
//!   each the prior of the next and worth [`PRIOR_RAYS`] rays of its own: the tile's rate
//!   over the cell's *group* of [`GROUP`] neighbouring bins (Laplace's rule), then the
//!   pixel's rate over the group, then the pixel's rate in the cell. So a pixel learns from
//!   its neighbours and from the neighbouring bins until it has seen enough itself (on
//!   many-lights at M = 1, 2048 frames, the groups cut the error by 29 % with 32 bins and
//!   by 11 % with 16). Ṽ is never below [`FLOOR`]: a resampling target g · Ṽ keeps g's
//!   support, which unbiased weights need, and a bin that was unlucky keeps being drawn.
//! - the *learned proposal* ([`proposal`]): for each pixel an alias table over its cells
//!   weighted by Ṽ · g(cell's centre) · the cell's length, about the cell's share of the
//!   shadowed integrand. Candidates come from the mixture of the power proposal (the
//!   *defensive share* [`GuideSettings::defensive`], positive wherever g is) and that table
//!   (a cell, then a uniform place in it), weighted by the mixture's exact density.
//!
//! Everything a frame reads was learned from earlier frames only: the frame's shadow rays
//! teach the cache after the frame, and the tables are rebuilt after frames 1, 2, 4, … and
//! then every [`GuideSettings::rebuild`] frames. A guided estimate is therefore unbiased:
//! given the past, g · Ṽ is a fixed positive target on g's support and the mixture a fixed
//! density positive there.

pub(crate) mod proposal;

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::geometry::Point;
use super::lights::Prepared;
use crate::core::error::Result;
use crate::core::limits;
use crate::core::num::Num;
use crate::core::sampling::AliasTable;

/// How a guide learns and draws.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, rename_all = "kebab-case")]
pub struct GuideSettings {
    /// Bins per light of the visibility cache.
    pub bins: u32,
    /// The probability that a candidate comes from the power proposal rather than the
    /// learned one, in (0, 1]: 1 draws every candidate from the power proposal, and the
    /// guide then only weighs the resampling targets by Ṽ.
    pub defensive: f64,
    /// Frames between rebuilds of the learned proposal, once the doubling schedule
    /// (after frames 1, 2, 4, …) reaches it.
    pub rebuild: u64,
}

/// The learned proposal's rebuild interval by default.
pub const DEFAULT_REBUILD: u64 = 128;

impl Default for GuideSettings {
    /// 32 bins, a defensive tenth, rebuilds every 128 frames: on many-lights at M = 1 a
    /// tenth had 10–16 % less error than a quarter over three seeds (0.05 was within the
    /// noise of 0.1), and 32 bins beat 16 (`ris-lab bench --scene`).
    fn default() -> Self {
        GuideSettings {
            bins: 32,
            defensive: 0.1,
            rebuild: DEFAULT_REBUILD,
        }
    }
}

impl GuideSettings {
    /// Checks the settings against the limits.
    pub fn check(&self) -> Result<()> {
        limits::GUIDE_BINS.check(self.bins as u64)?;
        limits::GUIDE_DEFENSIVE.check(self.defensive)?;
        limits::GUIDE_REBUILD.check(self.rebuild)?;
        Ok(())
    }

    /// Whether candidates come from the learned proposal at all.
    pub fn learns_proposal(&self) -> bool {
        self.defensive < 1.0
    }

    /// A short description, e.g. `guide 32 bins · defensive 0.1 · rebuild 128`.
    pub fn label(&self) -> String {
        if self.learns_proposal() {
            format!(
                "guide {} bins · defensive {} · rebuild {}",
                self.bins,
                Num(self.defensive),
                self.rebuild
            )
        } else {
            format!("guide {} bins · targets only", self.bins)
        }
    }

    /// The cells of a guide of these settings for `pixels` pixels and `lights` lights,
    /// within [`limits::GUIDE_CELLS`].
    pub fn cells(&self, pixels: usize, lights: usize) -> Result<u64> {
        limits::GUIDE_CELLS.check(
            (pixels as u64)
                .saturating_mul(lights as u64)
                .saturating_mul(self.bins as u64),
        )
    }
}

/// Pixels per tile of the visibility cache's prior.
pub const TILE: usize = 8;

/// Neighbouring bins of a light whose rays together are the prior of each.
pub const GROUP: usize = 4;

/// What a prior weighs in a rate of the visibility cache, in rays.
const PRIOR_RAYS: f64 = 2.0;

/// The visibility cache's lowest estimate.
pub const FLOOR: f64 = 0.05;

/// Shadow rays into one cell: how many, and how many were unoccluded.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Rays {
    seen: u32,
    lit: u32,
}

impl Rays {
    /// The rays of `cells` together: [seen, lit].
    #[inline]
    fn sum(cells: &[Rays]) -> [f64; 2] {
        cells.iter().fold([0.0, 0.0], |[s, l], r| {
            [s + r.seen as f64, l + r.lit as f64]
        })
    }

    fn add(&mut self, visible: bool) {
        self.seen = self.seen.saturating_add(1);
        self.lit = self.lit.saturating_add(visible as u32);
    }
}

/// Ṽ of cell `cell` (of `bins` per light) from a pixel whose rays into its cells are `own`
/// and whose tile's are `tile` (see the module's description).
#[inline]
pub(crate) fn estimate(own: &[Rays], tile: &[Rays], bins: usize, cell: usize) -> f64 {
    let b = cell % bins;
    let lo = cell - b % GROUP;
    let hi = (lo + GROUP).min(cell - b + bins);
    let ([own_seen, own_lit], [tile_seen, tile_lit]) =
        (Rays::sum(&own[lo..hi]), Rays::sum(&tile[lo..hi]));
    let rate = |seen: f64, lit: f64, prior: f64| (lit + PRIOR_RAYS * prior) / (seen + PRIOR_RAYS);
    // With PRIOR_RAYS = 2 the tile's rate under the prior ½ is Laplace's rule.
    let group = rate(own_seen, own_lit, rate(tile_seen, tile_lit, 0.5));
    let r = own[cell];
    FLOOR + (1.0 - FLOOR) * rate(r.seen as f64, r.lit as f64, group)
}

/// The cell of place t ∈ [0, 1] on `light` (of `bins` bins per light).
#[inline]
pub(crate) fn cell(bins: usize, light: u32, t: f64) -> usize {
    light as usize * bins + ((t * bins as f64) as usize).min(bins - 1)
}

/// A shadow ray's outcome from a pixel, for the cache: the light, the place along it, and
/// whether it came through.
pub(crate) type Ray = Option<(u32, f64, bool)>;

/// One pixel's part of the guide.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PixelGuide<'a> {
    own: &'a [Rays],
    tile: &'a [Rays],
    bins: usize,
    /// The pixel's learned proposal (None before the first rebuild, where all its weights
    /// were 0, or when the defensive share is 1).
    pub(crate) proposal: Option<&'a AliasTable>,
    /// The defensive share of the proposal's mixture.
    pub(crate) defensive: f64,
}

impl PixelGuide<'_> {
    /// Ṽ of cell `cell`.
    #[inline]
    pub(crate) fn visibility_of_cell(&self, cell: usize) -> f64 {
        estimate(self.own, self.tile, self.bins, cell)
    }

    /// Ṽ of place t on `light`.
    #[inline]
    pub(crate) fn visibility(&self, light: u32, t: f64) -> f64 {
        self.visibility_of_cell(cell(self.bins, light, t))
    }

    pub(crate) fn bins(&self) -> usize {
        self.bins
    }
}

/// A rendering's guide: the visibility cache's counts and the learned proposal, as the
/// frames so far have taught them.
#[derive(Debug, Clone)]
pub(crate) struct Guide {
    settings: GuideSettings,
    lights: usize,
    pixels: usize,
    /// Each pixel's rays, pixel-major then light-major.
    own: Vec<Rays>,
    /// Each tile's rays, tile-major then light-major.
    tile: Vec<Rays>,
    /// The frames that taught it.
    frames: u64,
    /// Each pixel's learned proposal (empty before the first rebuild), shared with the
    /// copies a pass makes.
    tables: Arc<Vec<Option<AliasTable>>>,
}

impl Guide {
    /// An empty guide (its size was checked with the settings, [`GuideSettings::cells`]).
    pub(crate) fn new(settings: GuideSettings, lights: usize, pixels: usize) -> Guide {
        let row = lights * settings.bins as usize;
        Guide {
            settings,
            lights,
            pixels,
            own: vec![Rays::default(); pixels * row],
            tile: vec![Rays::default(); pixels.div_ceil(TILE) * row],
            frames: 0,
            tables: Arc::default(),
        }
    }

    /// Whether this guide was made for these settings, lights and pixels.
    pub(crate) fn fits(&self, settings: GuideSettings, lights: usize, pixels: usize) -> bool {
        self.settings == settings && self.lights == lights && self.pixels == pixels
    }

    /// Pixel `pixel`'s part.
    pub(crate) fn pixel(&self, pixel: usize) -> PixelGuide<'_> {
        let n = self.lights * self.settings.bins as usize;
        let (row, tile) = (pixel * n, pixel / TILE * n);
        PixelGuide {
            own: &self.own[row..row + n],
            tile: &self.tile[tile..tile + n],
            bins: self.settings.bins as usize,
            proposal: self.tables.get(pixel).and_then(Option::as_ref),
            defensive: self.settings.defensive,
        }
    }

    /// Teaches the cache a frame's shadow rays, two per pixel at most (`first[i]`, then
    /// `second[i]`, for pixel i). Then the frame is counted and the learned proposals are
    /// rebuilt when due.
    pub(crate) fn learn(&mut self, p: &Prepared, first: &[Ray], second: &[Ray]) {
        let bins = self.settings.bins as usize;
        let row = self.lights * bins;
        for i in 0..self.pixels {
            for ray in [first.get(i), second.get(i)] {
                let Some(&Some((light, t, visible))) = ray else {
                    continue;
                };
                let c = cell(bins, light, t);
                self.own[i * row + c].add(visible);
                self.tile[i / TILE * row + c].add(visible);
            }
        }
        self.frames += 1;
        let due =
            self.frames.is_power_of_two() || self.frames.is_multiple_of(self.settings.rebuild);
        if self.settings.learns_proposal() && due {
            self.tables = Arc::new(proposal::rebuild(self, p));
        }
    }

    /// The receiver point of pixel `i`.
    fn x(&self, i: usize) -> Point {
        super::Scene::pixel_centre(i, self.pixels)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The estimate's three levels: with no rays it is the prior ½ above the floor; the
    /// tile's rays into any bin of the cell's group move it, those into the next group do
    /// not; the pixel's own rays in the group outweigh the tile's, and its rays in the cell
    /// outweigh the group's. A group is cut at the light's last bin.
    #[test]
    fn the_estimate_learns_from_the_tile_the_group_and_the_cell() {
        let bins = 6; // groups of 4 and 2 bins per light
        let est = |own: &[Rays], tile: &[Rays], cell| estimate(own, tile, bins, cell);
        let none = vec![Rays::default(); 2 * bins];
        let half = FLOOR + (1.0 - FLOOR) * 0.5;
        assert_eq!(est(&none, &none, 0), half);
        let rays = |seen, lit| Rays { seen, lit };
        // The tile saw bin 3 (group 0) occluded 98 times: every bin of group 0 darkens.
        let mut tile = none.clone();
        tile[3] = rays(98, 0);
        for cell in 0..4 {
            assert!(est(&none, &tile, cell) < 0.1, "{cell}");
        }
        // Bins 4 and 5 are the light's second group, and bin 6 starts the next light.
        for cell in [4, 5, 6] {
            assert_eq!(est(&none, &tile, cell), half, "{cell}");
        }
        // The pixel's own 20 lit rays into bin 1 outweigh the tile's prior in the group…
        let mut own = none.clone();
        own[1] = rays(20, 20);
        assert!(est(&own, &tile, 0) > 0.8, "{}", est(&own, &tile, 0));
        // …and 40 occluded rays into bin 0 itself outweigh the group's rate.
        own[0] = rays(40, 0);
        assert!(est(&own, &tile, 0) < 0.15, "{}", est(&own, &tile, 0));
        assert!(est(&own, &tile, 2) > 0.3, "{}", est(&own, &tile, 2));
        // All lit: the estimate nears 1 and never exceeds it.
        let lit = vec![rays(u32::MAX, u32::MAX); 2 * bins];
        let e = est(&lit, &lit, 5);
        assert!(e <= 1.0 && e > 0.999, "{e}");
    }

    #[test]
    fn settings_are_checked_and_labelled() {
        let g = GuideSettings::default();
        assert!(g.check().is_ok());
        assert_eq!(g.label(), "guide 32 bins · defensive 0.1 · rebuild 128");
        let targets = GuideSettings {
            defensive: 1.0,
            ..g
        };
        assert!(!targets.learns_proposal() && targets.check().is_ok());
        assert_eq!(targets.label(), "guide 32 bins · targets only");
        for bad in [
            GuideSettings { bins: 0, ..g },
            GuideSettings {
                defensive: 0.0,
                ..g
            },
            GuideSettings {
                defensive: f64::NAN,
                ..g
            },
            GuideSettings { rebuild: 0, ..g },
        ] {
            assert!(bad.check().is_err(), "{bad:?}");
        }
        assert!(g.cells(1 << 16, 1 << 10).is_err());
    }
}
