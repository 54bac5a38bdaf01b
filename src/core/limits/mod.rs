//! The one table of limits on what a user controls: counts, sizes, times, files and
//! expressions. The command line, the app and the core check against these same values, so a
//! refusal says the same thing wherever it happens: the value, the limit and why.
//!
//! Memory never grows with M, N or an expression's values (candidates are drawn in blocks,
//! outputs go into histograms): these limits bound time, output size and the few buffers
//! that do grow with a count (bins, pixels, curve points).
//!
//! The table is this file; how a limit is checked, refused and read from text (the one
//! syntax of counts) is in `range.rs` beside it.

mod range;

pub use range::{CountError, CountLimit, RealLimit, parse_count, parse_real};

use super::error::Result;
use super::num::Count;

/// Candidates per output.
pub const M: CountLimit = CountLimit {
    name: "M",
    min: 1,
    max: 10_000_000_000,
    why: "candidates are drawn in blocks, so memory does not grow with M, but one output \
          at 10^10 candidates already takes about a minute",
};

/// Outputs (samples) of one run.
pub const N: CountLimit = CountLimit {
    name: "N",
    min: 1,
    max: 1_000_000_000_000,
    why: "outputs go into histograms, so memory does not grow with N; 10^12 outputs take days",
};

/// M · N, the candidates of one run.
pub const CANDIDATES: CountLimit = CountLimit {
    name: "M·N (candidates)",
    min: 1,
    max: 100_000_000_000_000,
    why: "10^14 candidates take about two weeks on one core",
};

/// M · N within [`CANDIDATES`] (the product may not fit in u64: refused then too).
pub fn candidates(m: u64, n: u64) -> Result<u64> {
    match m.checked_mul(n) {
        Some(c) => CANDIDATES.check(c),
        None => Err(CANDIDATES.refuse(format!("{} × {}", Count(m), Count(n)))),
    }
}

/// Histogram bins.
pub const BINS: CountLimit = CountLimit {
    name: "bins",
    min: 1,
    max: 65_536,
    why: "each bin gets an exact-density average; beyond 65536 bins that costs seconds and \
          the bins are narrower than any screen or figure",
};

/// Worker threads.
pub const THREADS: CountLimit = CountLimit {
    name: "threads",
    min: 1,
    max: 256,
    why: "each thread reserves its own stack; more threads than cores only add overhead",
};

/// M values of one sweep (trade-off, scene sweeps, Figure 1).
pub const M_VALUES: CountLimit = CountLimit {
    name: "number of M values",
    min: 1,
    max: 64,
    why: "every M of a sweep is measured in turn",
};

/// Occluder counts of `scene --sweep-occluders`.
pub const OCCLUDER_COUNTS: CountLimit = CountLimit {
    name: "number of occluder counts",
    min: 1,
    max: 64,
    why: "every count is a whole sweep over M",
};

/// Receiver pixels of a scene rendering.
pub const PIXELS: CountLimit = CountLimit {
    name: "pixels",
    min: 1,
    max: 65_536,
    why: "each pixel keeps its own moments for each method and an exact reference",
};

/// Samples per pixel of a scene rendering.
pub const SPP: CountLimit = CountLimit {
    name: "spp",
    min: 1,
    max: 1_000_000_000,
    why: "samples are accumulated, not stored; 10^9 per pixel take hours",
};

/// Pixels × samples per pixel of one rendering.
pub const SCENE_SAMPLES: CountLimit = CountLimit {
    name: "pixels × spp",
    min: 1,
    max: 1_000_000_000_000,
    why: "10^12 samples, each with a shadow ray, take days",
};

/// Emitters of a scene (after rows are expanded).
pub const EMITTERS: CountLimit = CountLimit {
    name: "emitters",
    min: 0,
    max: 100_000,
    why: "the exact reference integrates every emitter for every pixel",
};

/// Occluders of a scene (after rows are expanded).
pub const OCCLUDERS: CountLimit = CountLimit {
    name: "occluders",
    min: 0,
    max: 100_000,
    why: "every shadow ray tests every occluder",
};

/// The exact reference's work: pixels × emitters × (occluders + 1).
pub const REFERENCE_WORK: CountLimit = CountLimit {
    name: "pixels × emitters × (occluders + 1)",
    min: 1,
    max: 2_000_000_000,
    why: "the exact reference integrates every emitter past the occluders in front of it at \
          every pixel, at worst past every occluder (about 10 ns a pair); this much takes up \
          to about 20 s of one core",
};

/// Explainer draws made before a picture is exported.
pub const DRAWS: CountLimit = CountLimit {
    name: "draws",
    min: 1,
    max: 10_000_000,
    why: "the explainer draws one output at a time for teaching",
};

/// Candidates the explainer's merges draw before an exported picture (three inputs of M
/// each per merge).
pub const MERGE_CANDIDATES: CountLimit = CountLimit {
    name: "merge candidates (3 × M × merges)",
    min: 1,
    max: 1_000_000_000,
    why: "a merge records every candidate of its three inputs for the picture (some 40 ns \
          each): 10⁹ take about 40 s, 10⁵ merges at M = 1024 more than any lesson shows",
};

/// `merges` merges of three inputs of `m` candidates each, within [`MERGE_CANDIDATES`].
pub fn merge_candidates(m: u64, merges: u64) -> Result<u64> {
    match m.checked_mul(3).and_then(|c| c.checked_mul(merges)) {
        Some(c) => MERGE_CANDIDATES.check(c),
        None => Err(MERGE_CANDIDATES.refuse(format!("3 × {} × {}", Count(m), Count(merges)))),
    }
}

/// Candidates per draw in the explainer (one block of batch SIR).
pub const EXPLAINER_M: CountLimit = CountLimit {
    name: "M",
    min: 1,
    max: 1024,
    why: "the explainer shows at most M = 1024 candidates: every candidate of a draw, drawn \
          on the UI thread in under a millisecond",
};

/// Bins of the explainer's running histogram.
pub const EXPLAINER_BINS: CountLimit = CountLimit {
    name: "explainer bins",
    min: 1,
    max: 1000,
    why: "the running histogram is drawn on the UI thread every frame; beyond 1000 bins a \
          bar is narrower than a pixel on any projector",
};

/// Outputs of `bench`.
pub const BENCH_N: CountLimit = CountLimit {
    name: "N",
    min: 4096,
    max: 1_000_000_000,
    why: "a benchmark needs at least one chunk of 4096 outputs per thread to be timed",
};

/// Seconds of a time budget (scene rendering, trade-off points, benchmark configurations).
pub const SECONDS: RealLimit = RealLimit {
    name: "time budget (seconds)",
    min: 0.0,
    min_exclusive: true,
    max: 600.0,
    why: "a budget is spent on every method or point in turn; ten minutes each is plenty",
};

/// A timeout in seconds (`export --timeout`).
pub const TIMEOUT: RealLimit = RealLimit {
    name: "timeout",
    min: 0.0,
    min_exclusive: true,
    max: 86_400.0,
    why: "a timeout longer than a day is no timeout",
};

/// Trade-off: the standard error asked for.
pub const TARGET_ERROR: RealLimit = RealLimit {
    name: "target error",
    min: 0.0,
    min_exclusive: true,
    max: f64::MAX,
    why: "a standard error is a positive, finite number",
};

/// Trade-off: the time budget asked about (predicted from the sweep, not spent).
pub const BUDGET: RealLimit = RealLimit {
    name: "budget (seconds)",
    min: 0.0,
    min_exclusive: true,
    max: 3.2e9,
    why: "a budget is a positive time in seconds; a century (3.2e9 s) is the most a \
          prediction is asked for",
};

/// Smallest and largest exported image side (the GPU may allow less, see
/// `app::headless`).
pub const IMAGE_SIDE: CountLimit = CountLimit {
    name: "image size",
    min: 256,
    max: 4096,
    why: "the app's layout needs 256 pixels; larger images than 4096 pixels a side time out \
          on a software rasteriser (Mesa's lavapipe) and are more than papers and slides need",
};

/// Frames of an animated export (`ris-lab export --animate-m`, `--animate`, `--frames`).
pub const GIF_FRAMES: CountLimit = CountLimit {
    name: "frames",
    min: 1,
    max: 120,
    why: "each frame is rendered and colour-quantised in turn (about a second each on a \
          software rasteriser) and a GIF of more frames grows past what a slide should carry; \
          the explainer's draws are spread over at most this many frames",
};

/// Delay between the frames of an animated export, in milliseconds.
pub const FRAME_DELAY_MS: CountLimit = CountLimit {
    name: "frame delay (ms)",
    min: 20,
    max: 60_000,
    why: "browsers and slide programs show GIF frames shorter than 20 ms at 100 ms instead, \
          and a frame longer than a minute is a still picture",
};

/// The zoom of presentation mode (also of `ris-lab export --presentation --zoom`).
pub const ZOOM: RealLimit = RealLimit {
    name: "zoom",
    min: 0.5,
    min_exclusive: false,
    max: 4.0,
    why: "below half size text is unreadable, above 4× a 1024×768 projector holds no plot",
};

/// A random seed.
pub const SEED: CountLimit = CountLimit {
    name: "seed",
    min: 0,
    max: u64::MAX,
    why: "a seed is a whole number from 0 to 2^64 − 1",
};

/// Bytes of a scene or preset file.
pub const FILE_BYTES: CountLimit = CountLimit {
    name: "file size",
    min: 0,
    max: 16 * 1024 * 1024,
    why: "scene and preset files are text written by hand or by ris-lab",
};

/// Presets in one preset file.
pub const PRESETS: CountLimit = CountLimit {
    name: "number of presets",
    min: 0,
    max: 50_000,
    why: "every preset is checked as it loads (its expressions evaluated across the domain), \
          which takes about a second per few thousand presets",
};

/// Nesting of arrays and tables in a TOML file.
pub const TOML_NESTING: CountLimit = CountLimit {
    name: "nesting of [ ] and { }",
    min: 0,
    max: 32,
    why: "no scene or preset needs more, and deeper nesting would exhaust the parser's stack",
};

/// Characters of one expression.
pub const EXPRESSION_CHARS: CountLimit = CountLimit {
    name: "expression length",
    min: 1,
    max: 10_000,
    why: "longer expressions are not written by hand",
};

/// Characters one text box of the app holds (an expression, a domain end, a proposal or
/// mixture, a list of M, a path, a name). Beyond it a typed or pasted text is cut: egui lays
/// a box's whole text out again after every keystroke, so an unbounded box is a memory and
/// time sink. Twice an expression's length, so that an over-long expression still reaches
/// the parser and is refused there with its message.
pub const TEXT_BOX_CHARS: CountLimit = CountLimit {
    name: "characters in a text box",
    min: 0,
    max: 2 * EXPRESSION_CHARS.max,
    why: "a box is laid out whole after every keystroke; no expression, list or path needs more",
};

/// Nesting of parentheses, function calls and powers in one expression.
pub const EXPRESSION_NESTING: CountLimit = CountLimit {
    name: "expression nesting",
    min: 0,
    max: 64,
    why: "deeper nesting would exhaust the parser's stack",
};

/// Kernel bandwidth of a KDE, relative to the domain width: from a fraction of one of the
/// 4096 fine bins the samples are binned into, to a hundred domain widths.
pub const BANDWIDTH_FINE_BINS: f64 = 0.25;
/// Largest kernel bandwidth, in domain widths.
pub const BANDWIDTH_DOMAINS: f64 = 100.0;

/// The allowed kernel bandwidth for a domain of width `width` whose samples are binned into
/// `fine_bins` bins: below a quarter of a bin the estimate is a comb of spikes at the bin
/// centres; above a hundred widths it is flat.
pub fn bandwidth(width: f64, fine_bins: usize) -> RealLimit {
    RealLimit {
        name: "bandwidth",
        min: BANDWIDTH_FINE_BINS * width / fine_bins.max(1) as f64,
        min_exclusive: false,
        max: BANDWIDTH_DOMAINS * width,
        why: "samples are binned into 4096 fine bins before the kernel is applied: a narrower \
              kernel gives spikes at the bin centres; a much wider one is flat",
    }
}

/// Neighbours per spatial reuse step of ReSTIR (0: no spatial reuse).
pub const REUSE_NEIGHBOURS: CountLimit = CountLimit {
    name: "spatial neighbours",
    min: 0,
    max: 32,
    why: "the balance heuristic evaluates every neighbour's target at every neighbour's \
          sample (k² work per pixel); beyond 32 neighbours reuse costs more than it gives",
};

/// Radius, in pixels, of the window spatial reuse picks neighbours from.
pub const REUSE_RADIUS: CountLimit = CountLimit {
    name: "spatial radius (pixels)",
    min: 1,
    max: 65_536,
    why: "neighbours are picked among the receiver's pixels",
};

/// Spatial reuse iterations per pass of ReSTIR.
pub const REUSE_ITERATIONS: CountLimit = CountLimit {
    name: "spatial iterations",
    min: 0,
    max: 16,
    why: "each iteration resamples every pixel again; a few iterations already spread a \
          sample across the receiver",
};

/// Bins per light of the guide's visibility cache (guided sampling, and ReSTIR with
/// `--guide`).
pub const GUIDE_BINS: CountLimit = CountLimit {
    name: "guide bins (per light)",
    min: 1,
    max: 1024,
    why: "finer bins than a light's shadow pattern only learn more slowly",
};

/// Cells of a guide: pixels × lights × bins per light.
pub const GUIDE_CELLS: CountLimit = CountLimit {
    name: "guide cells (pixels × lights × bins)",
    min: 0,
    max: 1 << 21,
    why: "each cell holds 8 bytes of the pixel's counts, up to 8 of its tile's and, with \
          the learned proposal, 32 more; a pass keeps a copy of the counts to fall back on \
          and a rebuilt proposal replaces the old one, so the cells take 2 × 48 bytes each \
          at most (~200 MiB)",
};

/// The guide's defensive share: the probability that a candidate comes from the power
/// proposal rather than the learned one.
pub const GUIDE_DEFENSIVE: RealLimit = RealLimit {
    name: "defensive share",
    min: 0.0,
    min_exclusive: true,
    max: 1.0,
    why: "the power proposal's share must be positive, so that the mixture's density is \
          positive wherever the target is (the estimate stays unbiased and its weights \
          bounded); 1 draws every candidate from it (the guide then weighs the targets only)",
};

/// Frames between rebuilds of the guide's learned proposal (after the first rebuilds at
/// frames 1, 2, 4, …).
pub const GUIDE_REBUILD: CountLimit = CountLimit {
    name: "rebuild interval (frames)",
    min: 1,
    max: 1_000_000,
    why: "a rebuild builds one table per pixel over all its cells; every frame is the \
          fastest schedule, and a proposal rebuilt less than once in 10^6 frames never is",
};

/// The confidence cap of temporal reuse, in multiples of M.
pub const CONFIDENCE_CAP: RealLimit = RealLimit {
    name: "confidence cap",
    min: 0.0,
    min_exclusive: true,
    max: 1e6,
    why: "the previous frame's reservoir counts for at most this many times M candidates \
          (20 is the usual choice); a larger cap lets an old sample stay for ever",
};

/// The period of a moving part of a scene, in frames.
pub const MOTION_PERIOD: RealLimit = RealLimit {
    name: "motion period (frames)",
    min: 0.0,
    min_exclusive: true,
    max: 1e6,
    why: "a part moves through its cycle once a period; one of more than 10^6 frames does not \
          move within any animation that can be rendered",
};

/// The shift of a moving part at its farthest, per coordinate.
pub const MOTION_OFFSET: RealLimit = RealLimit {
    name: "motion offset",
    min: 0.0,
    min_exclusive: false,
    max: 1e3,
    why: "the receiver is 1 long; a part shifted farther than 1000 of it leaves every view",
};

/// The rotation of a moving part at its farthest, in radians.
pub const MOTION_ROTATE: RealLimit = RealLimit {
    name: "motion rotate (radians)",
    min: 0.0,
    min_exclusive: false,
    max: std::f64::consts::TAU,
    why: "a part turns back and forth through at most this angle; beyond a whole turn it \
          only spins round again",
};

/// Frames of an animated rendering (`scene --frames`).
pub const FRAMES: CountLimit = CountLimit {
    name: "frames",
    min: 1,
    max: 100_000,
    why: "every frame is rendered by every method, and its exact reference computed",
};

/// The frame of a still rendering of a moving scene (`scene --at-frame`).
pub const AT_FRAME: CountLimit = CountLimit {
    name: "frame",
    min: 0,
    max: 1_000_000_000,
    why: "frame numbers beyond 10^9 lose the precision of their phase",
};

/// Frames of an animation left out of its scores at the start (`scene --warmup`).
pub const WARMUP: CountLimit = CountLimit {
    name: "warm-up frames",
    min: 0,
    max: FRAMES.max - 1,
    why: "a warm-up must leave at least one of the frames to score",
};

/// The time of one frame of an animation at equal time per frame (`scene --frame-budget`).
pub const FRAME_BUDGET_MS: RealLimit = RealLimit {
    name: "frame budget (ms)",
    min: 0.0,
    min_exclusive: true,
    max: 60_000.0,
    why: "a frame's time, in milliseconds; a minute per frame is no longer an animation",
};

/// Samples of an animated rendering: frames × pixels × samples per pixel and frame.
pub const ANIMATION_SAMPLES: CountLimit = CountLimit {
    name: "samples (frames × pixels × samples per frame)",
    min: 1,
    max: 1_000_000_000_000,
    why: "every sample costs a shadow ray; 10^12 of them take days",
};

/// Components of a mixture proposal (`mix:W1*P1,W2*P2,…`).
pub const MIX_COMPONENTS: CountLimit = CountLimit {
    name: "mixture components",
    min: 1,
    max: 16,
    why: "every candidate's density sums every component's",
};

/// Independent repetitions of a scene rendering (`scene --runs`).
pub const RUNS: CountLimit = CountLimit {
    name: "runs",
    min: 1,
    max: 10_000,
    why: "every run renders every method again",
};

/// Independent repetitions of a scene rendering in the app, below [`RUNS`]: the Scene view
/// keeps every run of every method and redraws them all after each pass.
pub const APP_RUNS: CountLimit = CountLimit {
    name: "runs",
    min: 1,
    max: 16,
    why: "the app keeps every run of every method and redraws them after each pass; \
          `ris-lab scene --runs` renders up to 10^4",
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refusals_name_value_range_and_reason() {
        let e = M.check(0).unwrap_err().to_string();
        assert!(e.contains("M = 0") && e.contains("1 … 10^10"), "{e}");
        assert!(M.check(1).is_ok() && M.check(M.max).is_ok());
        assert!(M.check(M.max + 1).is_err());
        let e = SECONDS.check(0.0).unwrap_err().to_string();
        assert!(e.contains("(0, 600]"), "{e}");
        assert!(SECONDS.check(f64::NAN).is_err());
        assert!(SECONDS.check(f64::INFINITY).is_err());
        assert_eq!(SECONDS.check(600.0), Ok(600.0));
        let e = N.refuse("-3").to_string();
        assert!(e.contains("N = -3") && e.contains("out of range"), "{e}");
    }

    #[test]
    fn products_are_checked() {
        assert_eq!(candidates(8, 1_000_000), Ok(8_000_000));
        assert!(candidates(M.max, N.max).is_err());
        assert!(candidates(u64::MAX, u64::MAX).is_err());
        assert!(PIXELS.max.checked_mul(SPP.max).is_some());
        assert!(SECONDS.clamp(f64::NAN) > 0.0 && SECONDS.check(SECONDS.clamp(-1.0)).is_ok());
    }
}
