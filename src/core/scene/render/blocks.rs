//! The candidates of one receiver point as [`Blocks`] for the selection routines: the power
//! proposal's, or with a guide the guided ones ([`guided_candidates`]).

use crate::core::error::Result;
use crate::core::sampling::Blocks;
use crate::core::scene::geometry::Point;
use crate::core::scene::guide::PixelGuide;
use crate::core::scene::guide::proposal::guided_candidates;
use crate::core::scene::lights::{Candidates, Prepared};

/// The RIS candidates of receiver point `x`: an item is the point, its light and its place
/// t ∈ [0, 1) along the light.
pub(super) struct SceneBlocks<'a> {
    pub(super) p: &'a Prepared,
    pub(super) x: Point,
    pub(super) c: &'a mut Candidates,
    /// The pixel's guide (None: the power proposal and the target g).
    pub(super) guide: Option<PixelGuide<'a>>,
}

impl Blocks for SceneBlocks<'_> {
    type Item = (Point, u32, f64);
    const UNIFORMS: usize = 2;

    fn uniforms(&mut self) -> &mut Vec<f64> {
        &mut self.c.pairs
    }

    fn make(&mut self) -> Result<()> {
        match self.guide {
            Some(g) => guided_candidates(self.p, self.x, self.c, g),
            None => self.p.power_candidates(self.x, self.c),
        }
        Ok(())
    }

    fn weights(&self) -> &[f64] {
        &self.c.ws
    }

    fn item(&self, k: usize) -> ((Point, u32, f64), f64) {
        (self.c.item(k), self.c.ws[k])
    }
}
