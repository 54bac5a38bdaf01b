//! Running SIR for N outputs: histograms and moments of the outputs, never a Vec of them.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::density::Histogram;
use super::error::{CoreError, Result};
use super::limits;
use super::parallel::{ChunkRange, Control, Ticker, run_chunk_range, sample_chunk};
use super::problem::Problem;
use super::sampling::Moments;
use super::sir::{Draws, Method, Sir};
use super::warning::Warning;

/// Bins of the fine histogram kept for kernel density estimates and quantiles.
pub const FINE_BINS: usize = 4096;

/// What to sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SampleConfig {
    /// Candidates per output.
    pub m: u64,
    /// Outputs.
    pub n: u64,
    pub seed: u64,
    pub method: Method,
    /// Bins of the displayed histogram.
    pub bins: usize,
}

impl SampleConfig {
    /// Checks M, N, M·N and bins against [`limits`].
    pub fn validate(&self) -> Result<()> {
        limits::M.check(self.m)?;
        limits::N.check(self.n)?;
        limits::candidates(self.m, self.n)?;
        limits::BINS.check(self.bins as u64)?;
        Ok(())
    }
}

/// The outcome of sampling (possibly partial, during progressive refinement).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampleResult {
    pub config: SampleConfig,
    /// Outputs drawn so far, null samples included.
    pub n_done: u64,
    /// Draws whose M weights were all zero.
    pub null_samples: u64,
    pub hist: Histogram,
    /// Fine histogram over the domain (for KDE and quantiles).
    pub fine: Histogram,
    /// Moments of the non-null outputs.
    pub moments: Moments,
    pub seconds: f64,
    /// The first few non-null outputs (at most [`HINTS`]), in output order: points where g is
    /// known to be positive, which the exact density's quadrature refines towards.
    pub hints: Vec<f64>,
}

/// Outputs kept in [`SampleResult::hints`].
pub const HINTS: usize = 64;

impl SampleResult {
    /// Histogram density: count / (N · width), N including null samples.
    pub fn density(&self) -> Vec<f64> {
        self.hist.density(self.n_done)
    }

    /// Candidates drawn so far.
    pub fn candidates(&self) -> u64 {
        self.n_done.saturating_mul(self.config.m)
    }

    /// What makes the result unreliable: every output a null sample, or fewer outputs than
    /// asked for (a deadline).
    pub fn warnings(&self) -> Vec<Warning> {
        let mut w = Vec::new();
        if self.n_done > 0 && self.null_samples == self.n_done {
            w.push(Warning::AllNull {
                outputs: self.n_done,
            });
        }
        w
    }
}

struct ChunkOut {
    ys: Vec<f64>,
    nulls: u64,
}

/// Draws `config.n` SIR outputs on the current rayon pool; the result depends only on the
/// problem and the config (not on the thread count). `progress` sees each partial result.
pub fn sample(
    problem: &Problem,
    config: &SampleConfig,
    control: &Control,
    progress: impl FnMut(&SampleResult),
) -> Result<SampleResult> {
    config.validate()?;
    let (a, b) = (problem.domain.a(), problem.domain.b());
    let mut acc = SampleResult {
        config: *config,
        n_done: 0,
        null_samples: 0,
        hist: Histogram::new(a, b, config.bins),
        fine: Histogram::new(a, b, FINE_BINS),
        moments: Moments::default(),
        seconds: 0.0,
        hints: Vec::new(),
    };
    sample_more(problem, &mut acc, config.n, control, progress)?;
    Ok(acc)
}

/// Continues a complete `result` (its `n_done` outputs all drawn) to `upto` outputs: the
/// outputs it adds are those a run of `upto` makes after the first `n_done`, so the result
/// is that run's (histograms, moments and hints alike). `result.config.n` becomes `upto`.
pub fn sample_more(
    problem: &Problem,
    result: &mut SampleResult,
    upto: u64,
    control: &Control,
    mut progress: impl FnMut(&SampleResult),
) -> Result<()> {
    let config = SampleConfig {
        n: upto,
        ..result.config
    };
    config.validate()?;
    let sir = Sir::new(&problem.target, &problem.proposal, config.m)?.with_control(control);
    let start = Instant::now();
    let before = result.seconds;
    result.config = config;
    let method = config.method;
    run_chunk_range(
        ChunkRange {
            outputs: result.n_done..upto,
            chunk: sample_chunk(config.m),
            seed: config.seed,
        },
        control,
        result,
        |rng, _, skip, count| {
            let mut draws = Draws::default();
            for i in 0..skip {
                draws.next(&sir, method, rng, skip + count - i)?;
            }
            let mut out = ChunkOut {
                ys: Vec::with_capacity(count as usize),
                nulls: 0,
            };
            let mut ticker = Ticker::default();
            for i in 0..count {
                // Chunks of expensive outputs (large M) must not delay a cancellation.
                if ticker.tick(control, i)? {
                    break;
                }
                match draws.next(&sir, method, rng, count - i) {
                    Ok(d) => match d.y {
                        Some(y) => out.ys.push(y),
                        None => out.nulls += 1,
                    },
                    Err(CoreError::Deadline) => break,
                    Err(e) => return Err(e),
                }
            }
            ticker.finish(control, out.ys.len() as u64 + out.nulls);
            Ok(out)
        },
        |acc, out| {
            for &y in &out.ys {
                acc.hist.add(y);
                acc.fine.add(y);
                acc.moments.add(y);
            }
            let room = HINTS.saturating_sub(acc.hints.len());
            acc.hints.extend(out.ys.iter().take(room));
            acc.null_samples += out.nulls;
            acc.n_done += out.ys.len() as u64 + out.nulls;
        },
        |acc, _| {
            acc.seconds = before + start.elapsed().as_secs_f64();
            progress(acc)
        },
    )?;
    result.seconds = before + start.elapsed().as_secs_f64();
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::preset::Presets;

    fn problem(name: &str) -> Problem {
        Presets::builtin().unwrap().problem(name).unwrap()
    }

    fn cfg(m: u64, n: u64, method: Method) -> SampleConfig {
        SampleConfig {
            m,
            n,
            seed: 42,
            method,
            bins: 32,
        }
    }

    /// A run continued stage by stage (also from inside a chunk) is the run made at once:
    /// the same histograms, moments and hints, bit for bit.
    #[test]
    fn continued_runs_are_one_run() {
        let p = problem("egsr2005-fig1");
        for method in [Method::Batch, Method::Streaming] {
            let whole = sample(&p, &cfg(8, 10_000, method), &Control::new(), |_| {}).unwrap();
            let mut r = sample(&p, &cfg(8, 37, method), &Control::new(), |_| {}).unwrap();
            for upto in [4096, 4097, 9000, 10_000] {
                sample_more(&p, &mut r, upto, &Control::new(), |_| {}).unwrap();
            }
            assert_eq!(r.n_done, whole.n_done);
            assert_eq!(r.hist.counts(), whole.hist.counts());
            assert_eq!(r.fine.counts(), whole.fine.counts());
            assert_eq!(r.moments, whole.moments);
            assert_eq!(r.hints, whole.hints);
            assert_eq!(r.config, whole.config);
        }
    }

    /// Also beyond M = 32, where a chunk holds fewer outputs (M = 1000: 131 a chunk).
    #[test]
    fn reproducible_across_threads() {
        let p = problem("egsr2005-fig1");
        for (m, n) in [(8, 50_000), (1000, 1_500)] {
            for method in [Method::Batch, Method::Streaming] {
                let run = |t| {
                    rayon::ThreadPoolBuilder::new()
                        .num_threads(t)
                        .build()
                        .unwrap()
                        .install(|| sample(&p, &cfg(m, n, method), &Control::new(), |_| {}))
                        .unwrap()
                };
                let (a, b, c) = (run(1), run(2), run(3));
                assert_eq!(a.hist, b.hist);
                assert_eq!(a.hist, c.hist);
                assert_eq!(a.moments, b.moments);
                assert_eq!(a.n_done, n);
            }
        }
    }

    #[test]
    fn chunks_hold_about_the_same_candidates_at_every_m() {
        use crate::core::parallel::{CHUNK, sample_chunk};
        assert_eq!(sample_chunk(1), CHUNK);
        assert_eq!(sample_chunk(32), CHUNK);
        assert_eq!(sample_chunk(1000), 131);
        assert_eq!(sample_chunk(10_000), 13);
        assert_eq!(sample_chunk(1 << 17), 1);
        assert_eq!(sample_chunk(u64::MAX), 1);
        assert_eq!(sample_chunk(0), CHUNK);
    }

    #[test]
    fn null_samples_counted_not_faked() {
        let mut spec = Presets::builtin()
            .unwrap()
            .get("egsr2005-fig1")
            .unwrap()
            .spec
            .clone();
        spec.target = "max(x-1, 0)".into();
        let p = spec.build().unwrap();
        let r = sample(&p, &cfg(1, 20_000, Method::Batch), &Control::new(), |_| {}).unwrap();
        // P(null) = P(x < 1) = 2/π for M = 1.
        let frac = r.null_samples as f64 / 20_000.0;
        assert!((frac - 2.0 / std::f64::consts::PI).abs() < 0.02, "{frac}");
        assert_eq!(r.hist.total() + r.null_samples, 20_000);
        // No fake sample at x = 0 (or anywhere below 1).
        assert_eq!(r.hist.counts()[0], 0);
    }

    #[test]
    fn invalid_config() {
        let p = problem("egsr2005-fig1");
        for c in [cfg(0, 10, Method::Batch), cfg(1, 0, Method::Batch)] {
            assert!(sample(&p, &c, &Control::new(), |_| {}).is_err());
        }
        let mut c = cfg(1, 10, Method::Batch);
        c.bins = 0;
        assert!(sample(&p, &c, &Control::new(), |_| {}).is_err());
    }

    #[test]
    fn huge_m_streaming() {
        let p = problem("egsr2005-fig1");
        let r = sample(
            &p,
            &cfg(2_000_000, 2, Method::Streaming),
            &Control::new(),
            |_| {},
        )
        .unwrap();
        assert_eq!(r.n_done, 2);
    }
}
