//! Resampling in blocks: one candidate of M chosen with probability w / Σw while at most
//! [`BLOCK`] candidates are held at once, whatever M, by batch selection ([`select_batch`]:
//! a block of weights and one uniform number) or streaming selection ([`select_streaming`]:
//! a weighted reservoir and one uniform number per candidate). SIR's draws, the scene's RIS
//! and the explainer's streamed draw all select through these two.

use rand::RngExt;

use super::rng::Uniforms;
use super::{Reservoir, Total, split_exponent};
use crate::core::error::{CoreError, Result};
use crate::core::parallel::Control;

/// Candidates per block of a draw: a draw holds at most this many candidates.
pub const BLOCK: usize = 1024;

/// Blocks of candidates between two looks at the control inside one draw (about 65 000
/// candidates, well under a millisecond for a cheap target).
pub const CHECK_BLOCKS: u64 = 64;

/// The candidates of a draw, made one block at a time from uniform numbers.
pub trait Blocks {
    /// What a chosen candidate yields.
    type Item;

    /// Uniform numbers one candidate is made from.
    const UNIFORMS: usize;

    /// The buffer a selection writes the next block's uniform numbers into before
    /// [`Blocks::make`]: [`Blocks::UNIFORMS`] per candidate, candidate after candidate.
    fn uniforms(&mut self) -> &mut Vec<f64>;

    /// Makes the candidates of the numbers in [`Blocks::uniforms`], with their weights
    /// ([`Blocks::weights`]).
    fn make(&mut self) -> Result<()>;

    /// The last block's weights (finite, ≥ 0).
    fn weights(&self) -> &[f64];

    /// Candidate `k` of the last block and its weight.
    fn item(&self, k: usize) -> (Self::Item, f64);
}

/// Makes the next `n` ≤ [`BLOCK`] candidates of `blocks` from the next uniform numbers of
/// `rng`.
#[inline]
fn draw<B: Blocks, R: Uniforms + ?Sized>(blocks: &mut B, rng: &mut R, n: usize) -> Result<()> {
    let us = blocks.uniforms();
    us.resize(B::UNIFORMS * n, 0.0);
    rng.fill_uniforms(us);
    blocks.make()
}

/// The outcome of a draw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Selection<T> {
    /// The chosen candidate (None: every weight was 0).
    pub item: Option<T>,
    /// Σw / M, the mean weight: the chosen candidate's RIS estimate is f/g there times this.
    pub mean_weight: f64,
}

/// A long draw's looks at its control: every [`CHECK_BLOCKS`] blocks it reports the
/// candidates drawn since the last look ([`Control::add_partial`], so that progress moves
/// inside one output of 10⁹ candidates) and stops on a cancellation or a deadline; when the
/// draw ends, however it ends, what it reported is taken back (the output is then counted
/// as done by its loop).
struct Looks<'a> {
    control: Option<&'a Control>,
    reported: u64,
}

impl<'a> Looks<'a> {
    fn new(control: Option<&'a Control>) -> Self {
        Looks {
            control,
            reported: 0,
        }
    }

    /// Before block `blocks` (1-based), `drawn` candidates into the draw: `Err(Cancelled)`
    /// or `Err(Deadline)` to stop.
    #[inline]
    fn look(&mut self, blocks: u64, drawn: u64) -> Result<()> {
        if blocks.is_multiple_of(CHECK_BLOCKS)
            && let Some(c) = self.control
        {
            c.add_partial(drawn - self.reported);
            self.reported = drawn;
            if c.stop()? {
                return Err(CoreError::Deadline);
            }
        }
        Ok(())
    }
}

impl Drop for Looks<'_> {
    fn drop(&mut self) {
        if let Some(c) = self.control
            && self.reported > 0
        {
            c.sub_partial(self.reported);
        }
    }
}

/// Chooses one of `m` ≥ 1 candidates with probability w / Σw.
///
/// For M ≤ [`BLOCK`] one uniform number after the candidates selects among all of them by
/// their prefix sums; beyond, each block selects its own candidate (one uniform number) and
/// the blocks' choices are combined by a [`Reservoir`] weighted by the blocks' sums (one
/// more uniform number each), which chooses every candidate with the same probability
/// w / Σw. `control` is looked at every [`CHECK_BLOCKS`] blocks.
pub fn select_batch<B: Blocks, R: Uniforms + ?Sized>(
    blocks: &mut B,
    m: u64,
    rng: &mut R,
    control: Option<&Control>,
) -> Result<Selection<B::Item>> {
    if m <= BLOCK as u64 {
        draw(blocks, rng, m as usize)?;
        let u = rng.random::<f64>();
        let t = Total::of(blocks.weights());
        return Ok(match t.pick(blocks.weights(), u) {
            Some(k) => Selection {
                item: Some(blocks.item(k).0),
                mean_weight: (t.sum / m as f64) * t.scale,
            },
            None => Selection {
                item: None,
                mean_weight: 0.0,
            },
        });
    }
    let mut r = Reservoir::<B::Item>::new();
    let mut left = m;
    let mut count = 0u64;
    let mut looks = Looks::new(control);
    while left > 0 {
        count += 1;
        looks.look(count, m - left)?;
        let n = left.min(BLOCK as u64) as usize;
        draw(blocks, rng, n)?;
        let (u_select, u_keep) = (rng.random::<f64>(), rng.random::<f64>());
        left -= n as u64;
        let t = Total::of(blocks.weights());
        let Some(k) = t.pick(blocks.weights(), u_select) else {
            r.offer_none(n as u64);
            continue;
        };
        let (w, shift) = if t.scale == 1.0 {
            (t.sum, 0)
        } else {
            let (mant, e) = split_exponent(t.scale);
            (t.sum * mant, e)
        };
        let (item, own) = blocks.item(k);
        r.offer(item, w, shift, own, n as u64, u_keep);
    }
    let mean_weight = r.mean_weight();
    Ok(Selection {
        item: r.into_sample(),
        mean_weight,
    })
}

/// Chooses one of `m` ≥ 1 candidates with probability w / Σw by streaming them through a
/// [`Reservoir`]: the candidates are made `block` ≤ [`BLOCK`] at a time, each from its
/// [`Blocks::UNIFORMS`] numbers followed by one more for the reservoir's choice, and offered
/// in order. `observe(blocks, reservoir, picked, keep)` runs after each block (`picked`: the
/// block's candidate the reservoir took last, if it took one; `keep`: the block's reservoir
/// numbers), for a caller who shows the stream step by step; `keep` is the buffer of those
/// numbers. `control` is looked at every [`CHECK_BLOCKS`] blocks.
pub fn select_streaming<B: Blocks, R: Uniforms + ?Sized>(
    blocks: &mut B,
    m: u64,
    rng: &mut R,
    control: Option<&Control>,
    keep: &mut Vec<f64>,
    block: usize,
    mut observe: impl FnMut(&B, &Reservoir<B::Item>, Option<usize>, &[f64]),
) -> Result<Selection<B::Item>> {
    let mut r = Reservoir::<B::Item>::new();
    let (mut left, mut count) = (m, 0u64);
    let block = block.clamp(1, BLOCK) as u64;
    let k = B::UNIFORMS;
    let mut looks = Looks::new(control);
    while left > 0 {
        count += 1;
        looks.look(count, m - left)?;
        let n = left.min(block) as usize;
        left -= n as u64;
        // (k + 1) numbers per candidate as drawn; the candidates' own k moved to the front.
        let us = blocks.uniforms();
        us.resize((k + 1) * n, 0.0);
        rng.fill_uniforms(us);
        keep.clear();
        for j in 0..n {
            keep.push(us[j * (k + 1) + k]);
            us.copy_within(j * (k + 1)..j * (k + 1) + k, j * k);
        }
        us.truncate(k * n);
        blocks.make()?;
        let picked = r.add_block(blocks.weights(), keep, |j| blocks.item(j).0);
        observe(blocks, &r, picked, keep);
    }
    let mean_weight = r.mean_weight();
    Ok(Selection {
        item: r.into_sample(),
        mean_weight,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_pcg::Pcg64;

    /// Candidates 0, 1, 2, … with weights given by their index modulo a pattern.
    struct Pattern {
        pattern: Vec<f64>,
        next: usize,
        first: usize,
        us: Vec<f64>,
        ws: Vec<f64>,
    }

    impl Blocks for Pattern {
        type Item = usize;
        const UNIFORMS: usize = 1;
        fn uniforms(&mut self) -> &mut Vec<f64> {
            &mut self.us
        }
        fn make(&mut self) -> Result<()> {
            self.first = self.next;
            self.ws.clear();
            for _ in 0..self.us.len() {
                self.ws.push(self.pattern[self.next % self.pattern.len()]);
                self.next += 1;
            }
            Ok(())
        }
        fn weights(&self) -> &[f64] {
            &self.ws
        }
        fn item(&self, k: usize) -> (usize, f64) {
            (self.first + k, self.ws[k])
        }
    }

    fn pattern(weights: &[f64]) -> Pattern {
        Pattern {
            pattern: weights.to_vec(),
            next: 0,
            first: 0,
            us: Vec::new(),
            ws: Vec::new(),
        }
    }

    /// Across blocks, each candidate's frequency is w / Σw. M = 2.5 blocks whose weights
    /// are 1, 4 and 2 per block (tripled on odd candidates): the blocks carry 1/6, 2/3 and 1/6
    /// of the mass and the odd candidates 3/4. Weighting the blocks by their candidate
    /// counts (0.4, 0.4, 0.2) or equally (1/3 each) fails by more than 30 σ.
    #[test]
    fn chooses_in_proportion_across_blocks() {
        let m = BLOCK * 5 / 2;
        let weights: Vec<f64> = (0..m)
            .map(|k| [1.0, 4.0, 2.0][k / BLOCK] * if k % 2 == 1 { 3.0 } else { 1.0 })
            .collect();
        let mut rng = Pcg64::seed_from_u64(7);
        let trials = 40_000u32;
        let mut odd = 0u32;
        let mut per_block = [0u32; 3];
        for _ in 0..trials {
            let mut p = pattern(&weights);
            let s = select_batch(&mut p, m as u64, &mut rng, None).unwrap();
            let k = s.item.unwrap();
            assert!((s.mean_weight - 12288.0 / m as f64).abs() < 1e-12);
            odd += (k % 2) as u32;
            per_block[k / BLOCK] += 1;
        }
        // 6 σ of the binomial counts: a correct selection fails about once in 10^8 runs.
        let want = [
            (odd, 0.75),
            (per_block[0], 1.0 / 6.0),
            (per_block[1], 2.0 / 3.0),
        ];
        for (got, p) in want {
            let mean = trials as f64 * p;
            let sd = (trials as f64 * p * (1.0 - p)).sqrt();
            assert!((got as f64 - mean).abs() < 6.0 * sd, "{got} vs {mean}");
        }
    }

    #[test]
    fn zero_weights_choose_nothing() {
        let mut rng = Pcg64::seed_from_u64(1);
        for m in [1, BLOCK as u64, 3 * BLOCK as u64 + 5] {
            let s = select_batch(&mut pattern(&[0.0]), m, &mut rng, None).unwrap();
            assert_eq!(s.item, None);
            assert_eq!(s.mean_weight, 0.0);
        }
    }

    /// Weights near f64::MAX overflow every plain sum; the choice and Σw/M stay right.
    #[test]
    fn huge_weights_across_blocks() {
        let mut rng = Pcg64::seed_from_u64(3);
        let m = 4 * BLOCK as u64;
        let s = select_batch(&mut pattern(&[f64::MAX]), m, &mut rng, None).unwrap();
        assert!(s.item.is_some());
        assert!(
            (s.mean_weight / f64::MAX - 1.0).abs() < 1e-12,
            "{}",
            s.mean_weight
        );
    }

    #[test]
    fn a_cancelled_control_stops_a_long_draw() {
        let c = Control::new();
        c.cancel();
        let mut rng = Pcg64::seed_from_u64(3);
        let m = CHECK_BLOCKS * BLOCK as u64 * 2;
        let r = select_batch(&mut pattern(&[1.0]), m, &mut rng, Some(&c));
        assert!(matches!(r, Err(CoreError::Cancelled)), "{r:?}");
    }

    /// Candidates 0, 1, 2, … of weight 1 that note the control's count of candidates in
    /// progress before each block.
    struct Watched<'a> {
        inner: Pattern,
        control: &'a Control,
        seen: Vec<u64>,
    }

    impl Blocks for Watched<'_> {
        type Item = usize;
        const UNIFORMS: usize = 1;
        fn uniforms(&mut self) -> &mut Vec<f64> {
            self.inner.uniforms()
        }
        fn make(&mut self) -> Result<()> {
            self.seen.push(self.control.candidates(0));
            self.inner.make()
        }
        fn weights(&self) -> &[f64] {
            self.inner.weights()
        }
        fn item(&self, k: usize) -> (usize, f64) {
            self.inner.item(k)
        }
    }

    /// One output of many blocks moves the control's count of candidates as it is drawn
    /// (every CHECK_BLOCKS blocks, by the candidates drawn before that look), and the count
    /// is taken back when the output ends, in both forms.
    #[test]
    fn a_long_draw_reports_its_candidates_as_it_goes() {
        let blocks = 3 * CHECK_BLOCKS + 5;
        let m = blocks * BLOCK as u64;
        let mut rng = Pcg64::seed_from_u64(5);
        for streaming in [false, true] {
            let c = Control::new();
            let mut w = Watched {
                inner: pattern(&[1.0]),
                control: &c,
                seen: Vec::new(),
            };
            if streaming {
                let mut keep = Vec::new();
                select_streaming(
                    &mut w,
                    m,
                    &mut rng,
                    Some(&c),
                    &mut keep,
                    BLOCK,
                    |_, _, _, _| {},
                )
                .unwrap();
            } else {
                select_batch(&mut w, m, &mut rng, Some(&c)).unwrap();
            }
            assert_eq!(w.seen.len() as u64, blocks);
            let step = (CHECK_BLOCKS - 1) * BLOCK as u64;
            // Block b (0-based) is made after the looks at blocks 64, 128, … up to b + 1.
            for (b, &seen) in w.seen.iter().enumerate() {
                let looks = (b as u64 + 1) / CHECK_BLOCKS;
                let want = if looks == 0 {
                    0
                } else {
                    (looks * CHECK_BLOCKS - 1) * BLOCK as u64
                };
                assert_eq!(seen, want, "block {b} (streaming {streaming})");
            }
            assert!(w.seen.last().copied().unwrap_or(0) >= 3 * step);
            assert_eq!(c.candidates(0), 0, "taken back when the output ends");
        }
    }
}
