//! What a view is.
//!
//! A view (in the spirit of egui_demo_lib's `View`/`Demo`) owns its runtime state and its
//! latest result; its persisted settings are its own [`View::Settings`], kept beside the
//! shared [`Settings`] (in [`super::views::AppSettings::views`]). It says which job it wants
//! for the current settings, receives that job's results, draws itself, and says what it
//! exports: its data, the GIF it records, the `ris-lab export` flags it takes. The list of
//! views is [`super::views`] (its `views!` macro). Adding a view is one file implementing
//! [`View`] and one line in the list.
//!
//! This file imports only leaves (the shared settings, the animation, the export's flags,
//! the commands), so that the views, which import it, and the list, which imports the views,
//! make no circle.

use std::time::Duration;

use egui::Ui;
use serde::Serialize;
use serde::de::DeserializeOwned;

use super::animation::{Animation, FrameWait};
use super::export_flags::{ExportFlags, check_sampling};
use super::settings::Settings;
use super::shortcuts::Command;
use super::status::Status;
use crate::core::lesson::LessonStep;
use crate::core::{CoreError, Preset};
use crate::worker::{Job, Output, ProblemSource};

/// What the app gives a view besides its settings.
pub struct ViewCtx<'a> {
    /// The source of the current problem (an error while it is invalid).
    pub problem: &'a Result<ProblemSource, String>,
    /// The built problem (an error while it is invalid or not built yet).
    pub built: &'a Result<std::sync::Arc<crate::core::Problem>, String>,
}

/// What a view drew and asks of the app.
#[derive(Debug, Clone, Default)]
pub struct ViewResponse {
    /// Screen rectangle of the view's main plot (for "save plot").
    pub plot_rect: Option<egui::Rect>,
    /// Open the 1-D problem at receiver point x in the distribution view.
    pub open_point: Option<f64>,
}

/// A tab of the central area.
pub trait View: Default {
    /// Its part of the persisted settings.
    type Settings: Default + Clone + PartialEq + std::fmt::Debug + Serialize + DeserializeOwned;
    /// Tab title.
    const TITLE: &'static str;
    /// Name on the command line (`--view`) and in lesson files.
    const CLI_NAME: &'static str;

    /// Adjusts its settings to a preset just loaded.
    fn apply_preset(_own: &mut Self::Settings, _preset: &Preset) {}

    /// The job it needs for the current settings (None: none, or it computes on its own).
    fn job(&self, own: &Self::Settings, s: &Settings, ctx: &ViewCtx)
    -> Result<Option<Job>, String>;

    /// A result of its job (its own result type is taken with [`Output::take`]).
    fn receive(&mut self, output: Output);

    /// Keeps its own state up to date before it is drawn (the explainer rebuilds its sampler
    /// here); returns whether to repaint at once.
    fn update(&mut self, _own: &Self::Settings, _s: &Settings, _ctx: &ViewCtx) -> bool {
        false
    }

    /// Draws it.
    fn show(
        &mut self,
        ui: &mut Ui,
        own: &mut Self::Settings,
        s: &Settings,
        ctx: &ViewCtx,
    ) -> ViewResponse;

    /// Its data as CSV (None before its first result).
    fn csv(&self, own: &Self::Settings, s: &Settings) -> Option<String>;

    /// A status to show instead of the worker's (for a view without a job).
    fn status(&self, _own: &Self::Settings, _ctx: &ViewCtx) -> Option<Status> {
        None
    }

    /// Carries out a keyboard or button command meant for it; returns whether it did.
    fn command(&mut self, _cmd: Command, _own: &mut Self::Settings, _s: &mut Settings) -> bool {
        false
    }

    /// Stops what it plays (a lesson step and "Reset to defaults" start it still).
    fn stop(&mut self) {}

    /// Adjusts its settings to a lesson step, after the step's preset, M and method.
    fn apply_lesson_step(_own: &mut Self::Settings, _step: &LessonStep) {}

    /// What Record GIF records of it, for the toolbar's hints (None: it records none).
    const GIF: Option<&'static str> = None;

    /// The GIF Record GIF makes of it for its settings (None: none now).
    fn gif(_own: &Self::Settings) -> Option<Animation> {
        None
    }

    /// The flags of `ris-lab export` that only some views take
    /// ([`super::export_flags::VIEW_FLAGS`]) which it takes.
    const EXPORT_FLAGS: &'static [&'static str] = &[];

    /// Takes the flags of `ris-lab export` meant for it (those of [`Self::EXPORT_FLAGS`]
    /// only given to it), checked as its job will check them, before any work; returns the
    /// animation they ask for (None: a picture). By default: a still picture of a view that
    /// samples N outputs of the side panel's M.
    fn export(
        _own: &mut Self::Settings,
        s: &mut Settings,
        _flags: &ExportFlags,
    ) -> Result<Option<Animation>, CoreError> {
        check_sampling(s, &[])?;
        Ok(None)
    }

    /// Bounds its own work in an export (the explainer's start draws) by `timeout`.
    fn bound_export(_own: &mut Self::Settings, _timeout: Duration) {}

    /// Its settings for frame `k` of `animation`. By default an animation by M sets the side
    /// panel's M.
    fn animate(_own: &mut Self::Settings, s: &mut Settings, animation: &Animation, k: usize) {
        if let Animation::M(ms) = animation {
            s.m = ms.get(k).copied().unwrap_or(1);
        }
    }

    /// Moves its own state to frame `k` of `animation` (its settings already
    /// [`Self::animate`]d); says what the export waits for before the picture.
    fn advance(
        &mut self,
        _own: &Self::Settings,
        _animation: &Animation,
        _k: usize,
    ) -> Result<FrameWait, String> {
        Ok(FrameWait::Job)
    }

    /// Whether it shows frame `t` of its own playing, ready for the picture
    /// ([`FrameWait::Shown`]).
    fn shows_frame(&self, _t: u64) -> bool {
        true
    }
}
