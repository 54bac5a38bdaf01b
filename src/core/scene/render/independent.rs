//! Independent samples — IS, RIS and streaming RIS — and their passes.
//!
//! IS returns V(y) · w for one candidate of the power proposal; RIS draws M candidates,
//! selects one ∝ w and returns V(y) · (1/M) Σw, the RIS estimate f(Y)/g(Y) · (1/M) Σw with
//! f/g = V known exactly. A candidate with w = 0 (facing away, below the horizon) needs no
//! shadow ray, nor does a RIS sample whose candidates all have w = 0 (a null sample).
//!
//! Within a pass, outputs are numbered pixel-major (output j is sample j mod spp of pixel
//! j / spp) and run in reproducible chunks ([`parallel::run_chunks`]), so an image depends
//! only on the seed and the pass sizes. A candidate consumes two uniform numbers (light,
//! then place on it) and a streamed one a third for the reservoir; IS consumes one more per
//! sample, the selection number of a one-candidate batch draw, so RIS with M = 1
//! reproduces IS sample for sample.

use rand::RngExt;

use super::blocks::SceneBlocks;
use crate::core::error::{CoreError, Result};
use crate::core::limits;
use crate::core::parallel::{self, Control, Ticker};
use crate::core::sampling::{BLOCK, Moments, Uniforms, select_batch, select_streaming};
use crate::core::scene::Scene;
use crate::core::scene::geometry::Point;
use crate::core::scene::lights::{Candidates, Prepared, Tally};
use crate::core::scene::method::SceneMethod;

/// One independent sample of L_o(x); `control` is looked at during a sample with many
/// candidates.
#[inline]
fn sample<R: Uniforms + ?Sized>(
    pass: &Pass<'_>,
    x: Point,
    rng: &mut R,
    c: &mut Candidates,
    tally: &mut Tally,
) -> Result<f64> {
    let p = pass.p;
    let selection = match pass.method {
        SceneMethod::Is => {
            // One candidate, then the selection number of a one-candidate batch draw
            // (stream alignment with RIS at M = 1).
            let light = p.pick_light(rng.random::<f64>());
            let (y, w) = p.power_candidate(x, light, rng.random::<f64>());
            let _ = rng.random::<f64>();
            tally.candidates += 1;
            return Ok(if w > 0.0 && p.visible(x, y, tally) {
                w
            } else {
                0.0
            });
        }
        SceneMethod::Ris => {
            let mut blocks = SceneBlocks {
                p,
                x,
                c,
                guide: None,
            };
            select_batch(&mut blocks, pass.m, rng, Some(pass.control))?
        }
        SceneMethod::StreamingRis => {
            let mut keep = std::mem::take(&mut c.keep);
            let mut blocks = SceneBlocks {
                p,
                x,
                c,
                guide: None,
            };
            let sel = select_streaming(
                &mut blocks,
                pass.m,
                rng,
                Some(pass.control),
                &mut keep,
                BLOCK,
                |_, _, _, _| {},
            );
            c.keep = keep;
            sel?
        }
        SceneMethod::Guided | SceneMethod::Restir => {
            return Err(CoreError::parameter(
                "method",
                format!("{} renders in frames, not independent samples", pass.method),
            ));
        }
    };
    tally.candidates += pass.m;
    Ok(match selection.item {
        Some((y, _, _)) if p.visible(x, y, tally) => selection.mean_weight,
        Some(_) => 0.0,
        None => {
            tally.nulls += 1;
            0.0
        }
    })
}

/// One pass of independent samples: the method, its M and `spp` samples per pixel.
pub(super) struct Pass<'a> {
    pub(super) p: &'a Prepared,
    pub(super) method: SceneMethod,
    pub(super) m: u64,
    pub(super) spp: u64,
    pub(super) seed: u64,
    pub(super) control: &'a Control,
}

/// What one chunk yields: moments of the pixels it touched, in order, and its counters.
#[derive(Debug, Default)]
struct ChunkOut {
    pixels: Vec<(usize, Moments)>,
    tally: Tally,
}

/// Outputs [first, first + count) of a pass over `pixels` pixels.
fn chunk<R: Uniforms + ?Sized>(
    pass: &Pass<'_>,
    pixels: usize,
    first: u64,
    count: u64,
    rng: &mut R,
) -> Result<ChunkOut> {
    let mut out = ChunkOut::default();
    let mut candidates = Candidates::default();
    let mut current: Option<(usize, Moments)> = None;
    let mut ticker = Ticker::default();
    for j in first..first + count {
        // A pass is whole or nothing: the deadline ends it like a cancellation.
        if ticker.tick(pass.control, j - first)? {
            return Err(CoreError::Deadline);
        }
        let pixel = (j / pass.spp) as usize;
        let x = Scene::pixel_centre(pixel, pixels);
        let c = sample(pass, x, rng, &mut candidates, &mut out.tally)?;
        if !c.is_finite() {
            return Err(pass.p.overflow(pixel, x, c));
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
    ticker.finish(pass.control, count);
    Ok(out)
}

impl Pass<'_> {
    /// Renders the pass, folded into `moments` and `tally` only when it is whole: a pass cut
    /// by the control's deadline is [`CoreError::Deadline`] and leaves them as they were.
    pub(super) fn run(&self, moments: &mut [Moments], tally: &mut Tally) -> Result<()> {
        let pixels = moments.len();
        let n = limits::SCENE_SAMPLES.check((pixels as u64).saturating_mul(self.spp))?;
        let mut acc = (vec![Moments::default(); pixels], Tally::default(), 0u64);
        parallel::run_chunks(
            n,
            self.seed,
            self.control,
            &mut acc,
            |rng, k, count| {
                chunk(self, pixels, k * parallel::CHUNK, count, rng).map(|out| (out, count))
            },
            |(moments, tally, done), (r, count): (ChunkOut, u64)| {
                for (p, mo) in &r.pixels {
                    moments[*p].merge(mo);
                }
                tally.add(&r.tally);
                *done += count;
            },
            |_, _| {},
        )?;
        let (pass, pass_tally, done) = acc;
        if done < n {
            return Err(CoreError::Deadline);
        }
        for (mo, p) in moments.iter_mut().zip(&pass) {
            mo.merge(p);
        }
        tally.add(&pass_tally);
        Ok(())
    }
}
