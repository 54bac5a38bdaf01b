//! Reproducible parallel execution: fixed-size chunks of outputs, one random stream per chunk,
//! results folded in chunk order so that the outcome does not depend on the thread count.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use rayon::prelude::*;

use super::error::{CoreError, Result};
use super::sampling::rng::{ChunkRng, chunk_rng};

/// Outputs per chunk; each chunk owns one random stream.
pub const CHUNK: u64 = 4096;

/// Candidates a chunk of a sampling run holds (at most [`CHUNK`] outputs of M = 32).
const CHUNK_CANDIDATES: u64 = CHUNK * 32;

/// Outputs per chunk of a sampling run with `m` candidates each: [`CHUNK`] up to M = 32,
/// beyond it about [`CHUNK_CANDIDATES`] / M (at least one), so that a chunk is about a
/// millisecond of one core at every M and a run's pictures can come once a frame (with
/// 4096 outputs a chunk at M = 10⁴ took 0.2 s). It depends on M alone: the outputs of a
/// seed do not depend on the thread count.
pub fn sample_chunk(m: u64) -> u64 {
    (CHUNK_CANDIDATES / m.max(1)).clamp(1, CHUNK)
}

/// Chunks processed in parallel at most before their results are folded.
const BATCH: u64 = 64;

/// Cancellation, a deadline and progress, shared with whoever runs a job.
///
/// Cancelling stops a job with [`CoreError::Cancelled`]; a deadline stops it with what it
/// has done so far (runs of outputs return the outputs completed by then).
#[derive(Debug)]
pub struct Control {
    cancel: AtomicBool,
    done: AtomicU64,
    /// Candidates drawn by outputs still in progress (long draws report as they go).
    partial: AtomicU64,
    base: Instant,
    /// Nanoseconds after `base` at which the deadline passes (u64::MAX: none).
    deadline_ns: AtomicU64,
}

impl Default for Control {
    fn default() -> Self {
        Control {
            cancel: AtomicBool::new(false),
            done: AtomicU64::new(0),
            partial: AtomicU64::new(0),
            base: Instant::now(),
            deadline_ns: AtomicU64::new(u64::MAX),
        }
    }
}

/// Outputs or candidates between two looks at a [`Control`] inside a loop.
pub const CHECK_EVERY: u64 = 16;

impl Control {
    /// A control that is not cancelled and has no deadline.
    pub fn new() -> Control {
        Control::default()
    }

    /// Asks the running job to stop at its next check.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// Whether cancellation was requested.
    pub fn is_cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    /// Sets a deadline `after` from now (None removes it).
    pub fn set_deadline(&self, after: Option<Duration>) {
        let ns = after
            .map(|d| {
                let at = self.base.elapsed() + d;
                u64::try_from(at.as_nanos()).unwrap_or(u64::MAX - 1)
            })
            .unwrap_or(u64::MAX);
        self.deadline_ns.store(ns, Ordering::Relaxed);
    }

    /// Runs `f` with a deadline `after` from now (or the control's own, if that is sooner),
    /// then restores the control's own deadline.
    pub fn within<T>(&self, after: Duration, f: impl FnOnce() -> T) -> T {
        let own = self.deadline_ns.load(Ordering::Relaxed);
        let at = u64::try_from((self.base.elapsed() + after).as_nanos()).unwrap_or(u64::MAX - 1);
        self.deadline_ns.store(own.min(at), Ordering::Relaxed);
        let out = f();
        self.deadline_ns.store(own, Ordering::Relaxed);
        out
    }

    /// Whether the deadline has passed.
    pub fn expired(&self) -> bool {
        let d = self.deadline_ns.load(Ordering::Relaxed);
        d != u64::MAX && self.base.elapsed().as_nanos() >= d as u128
    }

    /// `Err(Cancelled)` when cancelled, `Ok(true)` when the deadline has passed (stop with
    /// what is done), `Ok(false)` to go on.
    #[inline]
    pub fn stop(&self) -> Result<bool> {
        if self.is_cancelled() {
            Err(CoreError::Cancelled)
        } else {
            Ok(self.expired())
        }
    }

    /// Outputs completed so far.
    pub fn done(&self) -> u64 {
        self.done.load(Ordering::Relaxed)
    }

    /// Counts `n` more outputs done (the workers of [`run_chunks`] call it as they go, so
    /// that progress moves inside long chunks too).
    pub fn add_done(&self, n: u64) {
        self.done.fetch_add(n, Ordering::Relaxed);
    }

    /// Counts `n` more candidates drawn by an output still in progress (a long draw, every
    /// few tens of thousands of candidates).
    pub fn add_partial(&self, n: u64) {
        self.partial.fetch_add(n, Ordering::Relaxed);
    }

    /// Takes back `n` candidates of [`Control::add_partial`] when their output ends (it is
    /// then counted by [`Control::add_done`]).
    pub fn sub_partial(&self, n: u64) {
        let _ = self
            .partial
            .fetch_update(Ordering::Relaxed, Ordering::Relaxed, |p| {
                Some(p.saturating_sub(n))
            });
    }

    /// The work done by a run of outputs of `m` candidates each: the candidates of the
    /// outputs done and of those in progress. Progress counted in candidates moves while
    /// one huge output is drawn, and its time left follows the work, not the outputs.
    pub fn candidates(&self, m: u64) -> u64 {
        self.done()
            .saturating_mul(m)
            .saturating_add(self.partial.load(Ordering::Relaxed))
    }
}

/// A loop's progress inside one chunk: every [`CHECK_EVERY`] outputs it reports what is
/// done to the control and looks at it.
#[derive(Debug, Default)]
pub struct Ticker {
    reported: u64,
}

impl Ticker {
    /// Before output `i` (0-based) of the chunk: whether to stop with what is done (the
    /// deadline passed), or the cancellation.
    #[inline]
    pub fn tick(&mut self, control: &Control, i: u64) -> Result<bool> {
        if !i.is_multiple_of(CHECK_EVERY) {
            return Ok(false);
        }
        control.add_done(i - self.reported);
        self.reported = i;
        control.stop()
    }

    /// After the loop, with the number of outputs it completed.
    pub fn finish(&mut self, control: &Control, done: u64) {
        control.add_done(done.saturating_sub(self.reported));
        self.reported = done;
    }
}

/// Runs `work(rng, chunk_index, outputs_in_chunk)` for every chunk covering outputs
/// `[0, n)`, in parallel on the current rayon pool, and folds the results with `fold`
/// in chunk order. `after_batch` sees the accumulator after each batch of chunks
/// (for progressive display). Returns the first error in chunk order. The workers count
/// their outputs with [`Control::add_done`]. After the control's
/// deadline no further batch starts (the workers, which check the control themselves, return
/// what they have done by then).
pub fn run_chunks<A, R, W, F, P>(
    n: u64,
    seed: u64,
    control: &Control,
    acc: &mut A,
    work: W,
    fold: F,
    after_batch: P,
) -> Result<()>
where
    R: Send,
    W: Fn(&mut ChunkRng, u64, u64) -> Result<R> + Sync,
    F: FnMut(&mut A, R),
    P: FnMut(&mut A, u64),
{
    run_chunk_range(
        ChunkRange {
            outputs: 0..n,
            chunk: CHUNK,
            seed,
        },
        control,
        acc,
        |rng, k, skip, count| {
            debug_assert_eq!(skip, 0);
            work(rng, k, count)
        },
        fold,
        after_batch,
    )
}

/// Which outputs [`run_chunk_range`] makes, in chunks of how many, from which seed (chunk k
/// draws from `chunk_rng(seed, k)` whatever the range).
#[derive(Debug, Clone)]
pub struct ChunkRange {
    /// The outputs to make.
    pub outputs: std::ops::Range<u64>,
    /// Outputs per chunk (≥ 1; 0 is taken as 1).
    pub chunk: u64,
    pub seed: u64,
}

/// [`run_chunks`] for the outputs `chunks.outputs` only, in chunks of `chunk` outputs (≥ 1):
/// `work(rng, chunk, skip, count)` makes the chunk's outputs `skip .. skip + count` (drawing and dropping the first `skip`, so that
/// they are the outputs a run from 0 makes there). A run can so be continued where a
/// complete earlier one stopped, with the same outputs as one run. Batches of chunks grow
/// from one per thread while they take under [`BATCH_SECONDS`], so that the first results
/// show early even when a chunk is long; the results do not depend on the batching.
pub fn run_chunk_range<A, R, W, F, P>(
    chunks: ChunkRange,
    control: &Control,
    acc: &mut A,
    work: W,
    mut fold: F,
    mut after_batch: P,
) -> Result<()>
where
    R: Send,
    W: Fn(&mut ChunkRng, u64, u64, u64) -> Result<R> + Sync,
    F: FnMut(&mut A, R),
    P: FnMut(&mut A, u64),
{
    let ChunkRange {
        outputs,
        chunk,
        seed,
    } = chunks;
    let (first, end_out) = (outputs.start, outputs.end);
    if first >= end_out {
        return Ok(());
    }
    let chunk = chunk.max(1);
    let chunks_end = end_out.div_ceil(chunk);
    let mut start = first / chunk;
    let mut batch = rayon::current_num_threads().max(1) as u64;
    while start < chunks_end {
        if control.stop()? {
            break;
        }
        let end = (start + batch).min(chunks_end);
        let t = Instant::now();
        let results: Vec<Result<R>> = (start..end)
            .into_par_iter()
            .map(|k| {
                if control.is_cancelled() {
                    return Err(CoreError::Cancelled);
                }
                let lo = (k * chunk).max(first);
                let hi = ((k + 1) * chunk).min(end_out);
                let mut rng = chunk_rng(seed, k);
                work(&mut rng, k, lo - k * chunk, hi - lo)
            })
            .collect();
        for r in results {
            fold(acc, r?);
        }
        let outputs_done = end.saturating_mul(chunk).min(end_out);
        after_batch(acc, outputs_done);
        if t.elapsed().as_secs_f64() < BATCH_SECONDS {
            batch = (batch * 2).min(BATCH);
        }
        start = end;
    }
    Ok(())
}

/// A batch of chunks that takes less than this is followed by one twice as large: batches
/// stay under about half a frame of a 60 Hz display, so a progressive picture can be sent
/// (after each batch) once a frame.
const BATCH_SECONDS: f64 = 1.0 / 240.0;

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    #[test]
    fn fold_order_is_fixed() {
        let run = |threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let mut acc = Vec::new();
                run_chunks(
                    CHUNK * 200 + 7,
                    9,
                    &Control::new(),
                    &mut acc,
                    |rng, k, count| Ok((k, count, rng.random::<u64>())),
                    |acc: &mut Vec<_>, r| acc.push(r),
                    |_, _| {},
                )
                .unwrap();
                acc
            })
        };
        let one = run(1);
        assert_eq!(one.len(), 201);
        assert_eq!(one[200].1, 7);
        assert_eq!(one, run(3));
    }

    #[test]
    fn a_deadline_stops_with_what_is_done() {
        let c = Control::new();
        assert!(!c.expired() && c.stop() == Ok(false));
        c.set_deadline(Some(Duration::ZERO));
        assert!(c.expired() && c.stop() == Ok(true));
        let mut acc = 0u64;
        run_chunks(
            CHUNK * 100,
            1,
            &c,
            &mut acc,
            |_, _, n| Ok(n),
            |a, n| *a += n,
            |_, _| {},
        )
        .unwrap();
        assert_eq!(acc, 0, "no batch starts after the deadline");
        c.set_deadline(None);
        assert!(!c.expired());
        c.cancel();
        assert_eq!(c.stop(), Err(CoreError::Cancelled));
    }

    #[test]
    fn cancel_stops() {
        let c = Control::new();
        c.cancel();
        let mut acc = 0u64;
        let r = run_chunks(
            CHUNK * 10,
            1,
            &c,
            &mut acc,
            |_, _, n| Ok(n),
            |a, n| *a += n,
            |_, _| {},
        );
        assert_eq!(r, Err(CoreError::Cancelled));
    }
}
