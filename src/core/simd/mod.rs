//! The machine's wide units, chosen at run time: one binary runs its block loops (expression
//! tapes, built-in targets, proposals, weights) as AVX-512, AVX2 + FMA or baseline x86-64
//! code, whichever the CPU has (through `pulp`'s dispatch), with no `target-cpu` needed.
//!
//! The level can be forced with the environment variable `RIS_LAB_SIMD` (`baseline`, `avx2`,
//! `avx512` or `auto`) or [`set_level`] (tests and `ris-lab bench`); a level the CPU lacks
//! falls back to the best one it has. The loops use only IEEE operations in a fixed order
//! (no fused multiply–add, no reassociation) and the kernels of [`math`] instead of libm, so
//! every level computes the same bits: a seed gives the same samples on every CPU level.
//!
//! Closures given to [`map`] and the others should be `#[inline(always)]` (as should
//! everything they call): a closure that is not inlined is compiled for the baseline only.

pub mod math;

use std::fmt;
use std::sync::atomic::{AtomicU8, Ordering};

use pulp::{Simd, WithSimd};

/// A level of vector instructions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Level {
    /// x86-64 baseline (SSE2), or any other architecture.
    Baseline,
    /// AVX2 with FMA (x86-64-v3).
    Avx2,
    /// AVX-512 F/BW/CD/DQ/VL (x86-64-v4).
    Avx512,
}

impl Level {
    /// Every level, narrowest first.
    pub const ALL: [Level; 3] = [Level::Baseline, Level::Avx2, Level::Avx512];

    /// The name used by `RIS_LAB_SIMD` and `ris-lab bench`.
    pub fn name(self) -> &'static str {
        match self {
            Level::Baseline => "baseline",
            Level::Avx2 => "avx2",
            Level::Avx512 => "avx512",
        }
    }

    /// The level called `name` (None for `auto` or an unknown name).
    pub fn from_name(name: &str) -> Option<Level> {
        Level::ALL
            .into_iter()
            .find(|l| l.name() == name.trim().to_ascii_lowercase())
    }

    /// Whether this CPU has the level.
    pub fn available(self) -> bool {
        match self {
            Level::Baseline => true,
            Level::Avx2 => pulp::x86::V3::try_new().is_some(),
            Level::Avx512 => pulp::x86::V4::try_new().is_some(),
        }
    }

    /// The widest level this CPU has.
    pub fn best() -> Level {
        Level::ALL
            .into_iter()
            .rev()
            .find(|l| l.available())
            .unwrap_or(Level::Baseline)
    }

    /// The levels this CPU has, narrowest first.
    pub fn available_levels() -> Vec<Level> {
        Level::ALL.into_iter().filter(|l| l.available()).collect()
    }

    /// This level if the CPU has it, else the widest narrower one it has.
    fn or_below(self) -> Level {
        Level::ALL
            .into_iter()
            .rev()
            .filter(|l| *l <= self)
            .find(|l| l.available())
            .unwrap_or(Level::Baseline)
    }
}

impl fmt::Display for Level {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// 0: not chosen yet; otherwise 1 + the index in [`Level::ALL`].
static LEVEL: AtomicU8 = AtomicU8::new(0);

/// The level the block loops run at: forced by [`set_level`], else `RIS_LAB_SIMD`, else the
/// widest the CPU has.
#[inline]
pub fn level() -> Level {
    match LEVEL.load(Ordering::Relaxed) {
        1 => Level::Baseline,
        2 => Level::Avx2,
        3 => Level::Avx512,
        _ => init(),
    }
}

#[cold]
fn init() -> Level {
    let wanted = std::env::var("RIS_LAB_SIMD")
        .ok()
        .and_then(|v| Level::from_name(&v))
        .map(Level::or_below)
        .unwrap_or_else(Level::best);
    store(wanted);
    wanted
}

fn store(l: Level) {
    let i = Level::ALL.iter().position(|x| *x == l).unwrap_or(0);
    LEVEL.store(i as u8 + 1, Ordering::Relaxed);
}

/// Runs the block loops at `level` from now on (or the widest narrower level the CPU has);
/// returns the level taken. For tests and benchmarks: the results are the same bits at
/// every level.
pub fn set_level(level: Level) -> Level {
    let l = level.or_below();
    store(l);
    l
}

/// Runs `op` compiled for the current [`level`]. Everything `op` does must be inlined
/// into it (`#[inline(always)]` down to the kernels) to be compiled for the wide units.
#[inline(always)]
pub fn dispatch<Op: WithSimd>(op: Op) -> Op::Output {
    match level() {
        Level::Avx512 => match pulp::x86::V4::try_new() {
            Some(s) => Simd::vectorize(s, op),
            None => Simd::vectorize(pulp::Scalar::new(), op),
        },
        Level::Avx2 => match pulp::x86::V3::try_new() {
            Some(s) => Simd::vectorize(s, op),
            None => Simd::vectorize(pulp::Scalar::new(), op),
        },
        Level::Baseline => Simd::vectorize(pulp::Scalar::new(), op),
    }
}

/// `f` applied to every element of `v` in place, at the current level.
#[inline(always)]
pub fn map(v: &mut [f64], f: impl Fn(f64) -> f64) {
    struct Map<'a, F>(&'a mut [f64], F);
    impl<F: Fn(f64) -> f64> WithSimd for Map<'_, F> {
        type Output = ();
        #[inline(always)]
        fn with_simd<S: Simd>(self, _: S) {
            for x in self.0.iter_mut() {
                *x = (self.1)(*x);
            }
        }
    }
    dispatch(Map(v, f))
}

/// `out[i] = f(xs[i])` for every i, at the current level (`out` as long as `xs`).
#[inline(always)]
pub fn map_to(xs: &[f64], out: &mut [f64], f: impl Fn(f64) -> f64) {
    struct MapTo<'a, F>(&'a [f64], &'a mut [f64], F);
    impl<F: Fn(f64) -> f64> WithSimd for MapTo<'_, F> {
        type Output = ();
        #[inline(always)]
        fn with_simd<S: Simd>(self, _: S) {
            let n = self.0.len().min(self.1.len());
            let (xs, out) = (&self.0[..n], &mut self.1[..n]);
            for i in 0..n {
                out[i] = (self.2)(xs[i]);
            }
        }
    }
    dispatch(MapTo(xs, out, f))
}

/// `out[i] = f(a[i], b[i])` for every i, at the current level (`out` as long as `a`, `b`).
#[inline(always)]
pub fn zip_map(a: &[f64], b: &[f64], out: &mut [f64], f: impl Fn(f64, f64) -> f64) {
    struct Zip<'a, F>(&'a [f64], &'a [f64], &'a mut [f64], F);
    impl<F: Fn(f64, f64) -> f64> WithSimd for Zip<'_, F> {
        type Output = ();
        #[inline(always)]
        fn with_simd<S: Simd>(self, _: S) {
            let n = self.2.len().min(self.0.len()).min(self.1.len());
            let (a, b, out) = (&self.0[..n], &self.1[..n], &mut self.2[..n]);
            for i in 0..n {
                out[i] = (self.3)(a[i], b[i]);
            }
        }
    }
    dispatch(Zip(a, b, out, f))
}

/// `a[i] = f(a[i], b[i])` for every i, at the current level.
#[inline(always)]
pub fn zip_in_place(a: &mut [f64], b: &[f64], f: impl Fn(f64, f64) -> f64) {
    struct ZipIn<'a, F>(&'a mut [f64], &'a [f64], F);
    impl<F: Fn(f64, f64) -> f64> WithSimd for ZipIn<'_, F> {
        type Output = ();
        #[inline(always)]
        fn with_simd<S: Simd>(self, _: S) {
            let n = self.0.len().min(self.1.len());
            let (a, b) = (&mut self.0[..n], &self.1[..n]);
            for i in 0..n {
                a[i] = (self.2)(a[i], b[i]);
            }
        }
    }
    dispatch(ZipIn(a, b, f))
}

/// Partial sums of [`sum_zip`].
const SUM_LANES: usize = 8;

/// Σ f(a[i], b[i]) over the common length, at the current level: [`SUM_LANES`] interleaved
/// partial sums (lane l holds the terms i ≡ l mod 8, each in order), added in order at the
/// end, so that the sum vectorises and gives the same bits at every level.
#[inline(always)]
pub fn sum_zip(a: &[f64], b: &[f64], f: impl Fn(f64, f64) -> f64) -> f64 {
    struct Sum<'a, F>(&'a [f64], &'a [f64], F);
    impl<F: Fn(f64, f64) -> f64> WithSimd for Sum<'_, F> {
        type Output = f64;
        #[inline(always)]
        fn with_simd<S: Simd>(self, _: S) -> f64 {
            let n = self.0.len().min(self.1.len());
            let full = n / SUM_LANES * SUM_LANES;
            let mut acc = [0.0; SUM_LANES];
            for (ac, bc) in self.0[..full]
                .chunks_exact(SUM_LANES)
                .zip(self.1[..full].chunks_exact(SUM_LANES))
            {
                for l in 0..SUM_LANES {
                    acc[l] += (self.2)(ac[l], bc[l]);
                }
            }
            for (l, (x, y)) in self.0[full..n].iter().zip(&self.1[full..n]).enumerate() {
                acc[l] += (self.2)(*x, *y);
            }
            acc.iter().fold(0.0, |s, v| s + v)
        }
    }
    dispatch(Sum(a, b, f))
}

/// Runs `f` with the level forced, restoring the previous one after (tests only: the level
/// is global, so tests that change it take this lock).
#[cfg(test)]
pub(crate) fn with_level<T>(l: Level, f: impl FnOnce() -> T) -> T {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _g = LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let before = level();
    set_level(l);
    let out = f();
    set_level(before);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_the_best_level_is_available() {
        for l in Level::ALL {
            assert_eq!(Level::from_name(l.name()), Some(l));
        }
        assert_eq!(Level::from_name("AVX2 "), Some(Level::Avx2));
        assert_eq!(Level::from_name("auto"), None);
        assert!(Level::best().available());
        assert!(Level::Baseline.available());
        assert_eq!(Level::available_levels().last(), Some(&Level::best()));
    }

    /// The lane sum is the sum (to rounding) at every length, and the same bits at every
    /// level; a wrong tail (a term dropped) would be off by that term.
    #[test]
    fn sum_zip_sums_every_term_with_the_same_bits() {
        for n in [0usize, 1, 7, 8, 9, 63, 64, 1001] {
            let a: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
            let b: Vec<f64> = (0..n).map(|i| 0.5 + (i % 3) as f64).collect();
            let run = || {
                sum_zip(
                    &a,
                    &b,
                    #[inline(always)]
                    |x, y| x * y,
                )
            };
            let want: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
            let base = with_level(Level::Baseline, run);
            assert!(
                (base - want).abs() <= 1e-12 * want.abs(),
                "{n}: {base} vs {want}"
            );
            for l in Level::available_levels() {
                assert_eq!(with_level(l, run).to_bits(), base.to_bits(), "{n} {l}");
            }
        }
    }

    /// The loops compute the same bits at every level.
    #[test]
    fn every_level_computes_the_same_bits() {
        let xs: Vec<f64> = (0..1000).map(|i| -50.0 + 0.1037 * i as f64).collect();
        let run = || {
            let mut v = xs.clone();
            map(
                &mut v,
                #[inline(always)]
                |x| math::sin(x) * math::exp(0.01 * x) + math::ln(x.abs() + 1.0),
            );
            v
        };
        let want = with_level(Level::Baseline, run);
        for l in Level::available_levels() {
            let got = with_level(l, run);
            assert!(
                got.iter()
                    .zip(&want)
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "{l}"
            );
        }
    }
}
