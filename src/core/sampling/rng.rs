//! Random streams and seeds, each made one way: a chunk's stream ([`chunk_rng`]: four
//! interleaved PCG-64 lanes, seeded from a hash of the seed and the chunk), bulk uniform
//! numbers ([`Uniforms`]), and the seeds of a run's parts ([`derive_seed`] for pass k,
//! frame k or stage k of a rendering; [`run_seed`] for independent run r). The 1-D core,
//! the scene, the explainer and the merge step all draw through these.

use rand_pcg::Pcg64;

fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// PCG streams interleaved in a chunk's random stream.
pub const RNG_LANES: usize = 4;

/// Numbers generated per refill of a [`ChunkRng`].
const RNG_BUFFER: usize = 64;

/// A chunk's random stream: [`RNG_LANES`] PCG-64 streams (rand_pcg's `Pcg64`) taken in
/// turn, number k from lane k mod 4. The four generators are independent, so the CPU steps
/// them in parallel: a 128-bit LCG step waits on the previous one, four of them do not
/// wait on each other. Numbers are made [`RNG_BUFFER`] at a time.
#[derive(Debug, Clone)]
pub struct ChunkRng {
    lanes: [Pcg64; RNG_LANES],
    buf: [u64; RNG_BUFFER],
    next: usize,
}

impl ChunkRng {
    #[cold]
    fn refill(&mut self) {
        use rand::Rng as _;
        for round in self.buf.chunks_exact_mut(RNG_LANES) {
            for (v, lane) in round.iter_mut().zip(self.lanes.iter_mut()) {
                *v = lane.next_u64();
            }
        }
        self.next = 0;
    }
}

impl rand::TryRng for ChunkRng {
    type Error = std::convert::Infallible;

    #[inline]
    fn try_next_u32(&mut self) -> std::result::Result<u32, Self::Error> {
        self.try_next_u64().map(|v| (v >> 32) as u32)
    }

    #[inline]
    fn try_next_u64(&mut self) -> std::result::Result<u64, Self::Error> {
        if self.next == RNG_BUFFER {
            self.refill();
        }
        let v = self.buf[self.next];
        self.next += 1;
        Ok(v)
    }

    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> std::result::Result<(), Self::Error> {
        for c in dst.chunks_mut(8) {
            let v = self.try_next_u64()?.to_le_bytes();
            c.copy_from_slice(&v[..c.len()]);
        }
        Ok(())
    }
}

/// Uniform numbers in [0, 1) in bulk: the same numbers as one `random::<f64>()` after
/// another (53 random bits each), made faster where the generator can.
pub trait Uniforms: rand::Rng {
    /// Fills `out` with the next uniform numbers.
    #[inline]
    fn fill_uniforms(&mut self, out: &mut [f64]) {
        use rand::RngExt as _;
        for o in out {
            *o = self.random::<f64>();
        }
    }
}

impl Uniforms for Pcg64 {}

/// 2^-53: a 53-bit integer times this is a uniform number in [0, 1).
const UNIT: f64 = 1.0 / (1u64 << 53) as f64;

impl Uniforms for ChunkRng {
    #[inline]
    fn fill_uniforms(&mut self, out: &mut [f64]) {
        let mut i = 0;
        while i < out.len() {
            if self.next == RNG_BUFFER {
                self.refill();
            }
            let k = (RNG_BUFFER - self.next).min(out.len() - i);
            to_unit(&self.buf[self.next..self.next + k], &mut out[i..i + k]);
            self.next += k;
            i += k;
        }
    }
}

/// `out[i]` = the uniform number of `bits[i]`, as `random::<f64>()` makes it (the top 53
/// bits times 2⁻⁵³), on the widest vector units: baseline x86-64 has no vector u64 → f64
/// conversion, AVX-512 has one.
#[inline]
fn to_unit(bits: &[u64], out: &mut [f64]) {
    struct ToUnit<'a>(&'a [u64], &'a mut [f64]);
    impl pulp::WithSimd for ToUnit<'_> {
        type Output = ();
        #[inline(always)]
        fn with_simd<S: pulp::Simd>(self, _: S) {
            for (o, v) in self.1.iter_mut().zip(self.0) {
                *o = (v >> 11) as f64 * UNIT;
            }
        }
    }
    crate::core::simd::dispatch(ToUnit(bits, out))
}

/// The random stream of chunk `chunk` under `seed`, independent of every other chunk's
/// (and each of its lanes of the others: distinct PCG states and stream constants).
pub fn chunk_rng(seed: u64, chunk: u64) -> ChunkRng {
    // State and stream constant of each lane from a hash of (seed, chunk, lane): streams
    // whose constants differ in a few bits are correlated (Vigna, "The wrong way to
    // generate PCG streams"), hashed ones are not.
    let lane = |l: u64| {
        let h = splitmix64(seed ^ splitmix64(chunk ^ splitmix64(l)));
        let words: [u64; 4] = std::array::from_fn(|i| splitmix64(h ^ splitmix64(i as u64 + 1)));
        let state = ((words[0] as u128) << 64) | words[1] as u128;
        let stream = ((words[2] as u128) << 64) | words[3] as u128;
        Pcg64::new(state, stream)
    };
    ChunkRng {
        lanes: [lane(0), lane(1), lane(2), lane(3)],
        buf: [0; RNG_BUFFER],
        next: RNG_BUFFER,
    }
}

/// The seed of part `k` of a computation seeded with `seed` (pass k of a rendering, frame k
/// of an animation, stage k of a frame); part 0 uses the seed itself. The parts' streams
/// are then made by [`chunk_rng`], whose hash decorrelates nearby seeds.
pub fn derive_seed(seed: u64, k: u64) -> u64 {
    seed ^ k.wrapping_mul(0x9E37_79B9_7F4A_7C15)
}

/// The seed of independent run `r` of a computation seeded with `seed` (run 0 uses the seed
/// itself), for `scene --runs`, the app's runs and the benchmarks alike.
pub fn run_seed(seed: u64, r: u64) -> u64 {
    if r == 0 {
        seed
    } else {
        derive_seed(seed ^ 0x52_554E_5321, r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    /// A chunk's stream is reproducible, differs from chunk to chunk and seed to seed, and its
    /// uniforms have the mean and the serial correlation of independent uniforms (6 σ).
    #[test]
    fn chunk_streams_are_reproducible_and_look_independent() {
        let take = |seed, chunk| {
            let mut r = chunk_rng(seed, chunk);
            (0..200_000).map(|_| r.random::<f64>()).collect::<Vec<_>>()
        };
        let a = take(1, 0);
        assert_eq!(a, take(1, 0));
        // Bulk uniforms are the same numbers, across refills.
        let mut r = chunk_rng(1, 0);
        let mut bulk = vec![0.0; 1000];
        r.fill_uniforms(&mut bulk[..3]);
        r.fill_uniforms(&mut bulk[3..]);
        assert_eq!(bulk[..], a[..1000]);
        assert_ne!(a[..8], take(1, 1)[..8]);
        assert_ne!(a[..8], take(2, 0)[..8]);
        let n = a.len() as f64;
        let mean = a.iter().sum::<f64>() / n;
        assert!((mean - 0.5).abs() < 6.0 * (1.0 / 12.0 / n).sqrt(), "{mean}");
        // Lag-1 to lag-8 correlations (the lanes repeat with period 4): each within 6 σ.
        for lag in 1..=8 {
            let c: f64 = a
                .windows(lag + 1)
                .map(|w| (w[0] - 0.5) * (w[lag] - 0.5))
                .sum::<f64>()
                / (n - lag as f64)
                * 12.0;
            assert!(c.abs() < 6.0 / n.sqrt(), "lag {lag}: {c}");
        }
    }

    #[test]
    fn streams_differ_and_repeat() {
        let a: f64 = chunk_rng(1, 0).random();
        let b: f64 = chunk_rng(1, 1).random();
        let c: f64 = chunk_rng(2, 0).random();
        assert_ne!(a, b);
        assert_ne!(a, c);
        assert_eq!(a, chunk_rng(1, 0).random::<f64>());
    }

    #[test]
    fn derived_seeds_keep_part_zero_and_differ() {
        assert_eq!(derive_seed(7, 0), 7);
        assert_eq!(run_seed(7, 0), 7);
        let parts: std::collections::HashSet<u64> = (0..1000).map(|k| derive_seed(7, k)).collect();
        assert_eq!(parts.len(), 1000);
        assert_ne!(run_seed(7, 1), derive_seed(7, 1));
    }
}
