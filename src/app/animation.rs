//! What changes from one frame of an animated export (a GIF) to the next. Each view says
//! which animation it makes ([`super::view::View::gif`], [`super::view::View::export`]) and
//! how its settings and state follow the frames; the headless export renders them.

use crate::core::limits;

/// The delay between the frames of a GIF by default, in milliseconds.
pub const FRAME_DELAY_MS: u64 = 500;

/// The delay between the frames of the scene's animation ([`Animation::SceneFrames`]) by
/// default, in milliseconds: 25 frames a second.
pub const SCENE_FRAME_DELAY_MS: u64 = 40;

/// What changes from one frame of an animated export to the next.
#[derive(Debug, Clone, PartialEq)]
pub enum Animation {
    /// One frame per M: the side panel's M (Distribution, Explainer) or, in Figure 1, the
    /// one finite M drawn against M = ∞.
    M(Vec<u64>),
    /// The explainer playing: `frames` frames, the first after `step` draws, each further
    /// one `step` draws later, the last at `draws` draws.
    Draws { frames: u64, step: u64, draws: u64 },
    /// The scene view in Play mode: its frames 0, 1, … `frames` − 1, one after the other
    /// (each method's reuse carried from frame to frame, as when it plays).
    SceneFrames(u64),
}

impl Animation {
    /// M = 1, 2, 4, … 256: what Record GIF makes of a view animated by M.
    pub fn doubling_m() -> Animation {
        Animation::M((0..=8).map(|k| 1u64 << k).collect())
    }

    /// The explainer's `draws` spread over at most [`limits::GIF_FRAMES`] frames.
    pub fn draws(draws: u64) -> Animation {
        let draws = draws.max(1);
        let step = draws.div_ceil(limits::GIF_FRAMES.max);
        Animation::Draws {
            frames: draws.div_ceil(step),
            step,
            draws,
        }
    }

    /// How many frames it makes.
    pub fn frames(&self) -> u64 {
        match self {
            Animation::M(ms) => ms.len() as u64,
            Animation::Draws { frames, .. } => *frames,
            Animation::SceneFrames(frames) => *frames,
        }
    }

    /// The delay between its frames unless one is asked for (ms).
    pub fn default_delay_ms(&self) -> u64 {
        match self {
            Animation::SceneFrames(_) => SCENE_FRAME_DELAY_MS,
            Animation::M(_) | Animation::Draws { .. } => FRAME_DELAY_MS,
        }
    }
}

/// What an export waits for before it takes the picture of a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameWait {
    /// The view's job for the frame's settings to finish.
    Job,
    /// The view to show frame `t` of its own playing ([`super::view::View::shows_frame`]).
    Shown(u64),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_spread_over_at_most_the_gif_limit() {
        let max = limits::GIF_FRAMES.max;
        for draws in [1, 2, 119, max, max + 1, 1000, 10_000_000] {
            let Animation::Draws {
                frames,
                step,
                draws: d,
            } = Animation::draws(draws)
            else {
                unreachable!()
            };
            assert!(frames <= max, "{draws}");
            // The last frame is at the last draw; the one before it is short of it.
            assert!(step * frames >= d && step * (frames - 1) < d, "{draws}");
        }
        assert_eq!(Animation::draws(0).frames(), 1);
    }

    #[test]
    fn doubling_m_is_nine_powers_of_two() {
        assert_eq!(
            Animation::doubling_m(),
            Animation::M(vec![1, 2, 4, 8, 16, 32, 64, 128, 256])
        );
    }
}
