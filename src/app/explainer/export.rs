//! The explainer in an export: what `ris-lab export`'s flags ask of it and how its frames
//! follow a GIF's.

use super::super::animation::{Animation, FrameWait};
use super::super::export_flags::{ExportFlags, check_sampling};
use super::super::settings::Settings;
use super::{ExplainerSettings, ExplainerView};
use crate::core::{CoreError, limits};

/// `--draws` draws (or merges) before the picture, the merge step and its bugs; `--animate`
/// plays the draws. Refused before any work: an M the explainer cannot show, merges beyond
/// their limit, sampling beyond its own.
pub(super) fn take_flags(
    own: &mut ExplainerSettings,
    s: &mut Settings,
    flags: &ExportFlags,
) -> Result<Option<Animation>, CoreError> {
    limits::EXPLAINER_M.check(s.m)?;
    own.start_draws = flags.draws;
    if flags.merge {
        limits::merge_candidates(s.m, flags.draws)?;
    }
    own.merge = flags.merge;
    own.merge_bugs = flags.merge_bugs;
    check_sampling(s, &[])?;
    Ok(flags.animate.then(|| Animation::draws(flags.draws)))
}

/// The first frame of a playing animation shows its first step of draws.
pub(super) fn animate(own: &mut ExplainerSettings, animation: &Animation) {
    if let Animation::Draws { step, draws, .. } = animation {
        own.start_draws = (*step).min(*draws);
    }
}

/// The draws (or merges) from frame k − 1 to frame k.
pub(super) fn advance(
    view: &mut ExplainerView,
    own: &ExplainerSettings,
    animation: &Animation,
    k: usize,
) -> Result<FrameWait, String> {
    if let Animation::Draws { step, draws, .. } = animation
        && k > 0
    {
        let done = (*step * k as u64).min(*draws);
        let next = (*step * (k as u64 + 1)).min(*draws);
        if own.merge {
            view.merge.advance(next - done)?;
        } else {
            view.state.advance(next - done)?;
        }
    }
    Ok(FrameWait::Job)
}
