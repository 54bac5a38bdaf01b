//! What a view is, and the one list of views.
//!
//! A view (in the spirit of egui_demo_lib's `View`/`Demo`) owns its runtime state and its
//! latest result; its persisted settings are its own [`View::Settings`], kept in
//! [`Settings::views`]. It says which job it wants for the current settings, receives that
//! job's results, draws itself and says what it exports. [`views!`] declares the list once:
//! the [`ViewKind`] enum (tabs, keys 1…, `--view`), the settings of every view and the views
//! themselves. Adding a view is one file implementing [`View`] and one line in the list.

use egui::Ui;
use serde::Serialize;
use serde::de::DeserializeOwned;

use super::Status;
use super::settings::Settings;
use super::shortcuts::Command;
use crate::core::Preset;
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

    /// A result of its job.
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
}

/// Declares the views: `Kind = field: ViewType`, in tab order.
macro_rules! views {
    ($($kind:ident = $field:ident : $view:ty),* $(,)?) => {
        /// The tabs of the central area, in order (keys 1, 2, … select them; `ris-lab export
        /// --view` names them by [`ViewKind::cli_name`]).
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, serde::Deserialize)]
        pub enum ViewKind {
            $($kind),*
        }

        impl Default for ViewKind {
            fn default() -> ViewKind {
                ViewKind::ALL[0]
            }
        }

        impl ViewKind {
            /// Every view, in tab order.
            pub const ALL: &'static [ViewKind] = &[$(ViewKind::$kind),*];

            /// Tab title.
            pub fn title(self) -> &'static str {
                match self {
                    $(ViewKind::$kind => <$view as View>::TITLE),*
                }
            }

            /// Name used on the command line (`--view`) and in lesson files.
            pub fn cli_name(self) -> &'static str {
                match self {
                    $(ViewKind::$kind => <$view as View>::CLI_NAME),*
                }
            }

            /// The view named `name` on the command line or in a lesson file.
            pub fn from_cli_name(name: &str) -> Option<ViewKind> {
                ViewKind::ALL.iter().copied().find(|v| v.cli_name() == name)
            }
        }

        impl clap::ValueEnum for ViewKind {
            fn value_variants<'a>() -> &'a [Self] {
                ViewKind::ALL
            }

            fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
                Some(clap::builder::PossibleValue::new(self.cli_name()))
            }
        }

        /// The persisted settings of every view.
        #[derive(Debug, Clone, PartialEq, Default, Serialize, serde::Deserialize)]
        #[serde(default)]
        pub struct ViewSettings {
            $(pub $field: <$view as View>::Settings),*
        }

        impl ViewSettings {
            /// Lets every view adjust its settings to a preset just loaded.
            pub fn apply_preset(&mut self, p: &Preset) {
                $(<$view as View>::apply_preset(&mut self.$field, p);)*
            }
        }

        /// Every view, with its runtime state and latest result.
        #[derive(Default)]
        pub struct Views {
            $(pub $field: $view),*
        }

        impl Views {
            /// The job `kind` needs.
            pub fn job(&self, kind: ViewKind, s: &Settings, ctx: &ViewCtx)
                -> Result<Option<Job>, String> {
                match kind {
                    $(ViewKind::$kind => self.$field.job(&s.views.$field, s, ctx)),*
                }
            }

            /// A result of `kind`'s job.
            pub fn receive(&mut self, kind: ViewKind, output: Output) {
                match kind {
                    $(ViewKind::$kind => self.$field.receive(output)),*
                }
            }

            /// Updates `kind` before it is drawn; whether to repaint.
            pub fn update(&mut self, kind: ViewKind, s: &Settings, ctx: &ViewCtx) -> bool {
                match kind {
                    $(ViewKind::$kind => self.$field.update(&s.views.$field, s, ctx)),*
                }
            }

            /// Draws `kind`. Its own settings are handed to it apart from the shared ones.
            pub fn show(&mut self, kind: ViewKind, ui: &mut Ui, s: &mut Settings, ctx: &ViewCtx)
                -> ViewResponse {
                match kind {
                    $(ViewKind::$kind => {
                        let mut own = std::mem::take(&mut s.views.$field);
                        let r = self.$field.show(ui, &mut own, s, ctx);
                        s.views.$field = own;
                        r
                    }),*
                }
            }

            /// `kind`'s data as CSV.
            pub fn csv(&self, kind: ViewKind, s: &Settings) -> Option<String> {
                match kind {
                    $(ViewKind::$kind => self.$field.csv(&s.views.$field, s)),*
                }
            }

            /// `kind`'s own status, if it has one.
            pub fn status(&self, kind: ViewKind, s: &Settings, ctx: &ViewCtx) -> Option<Status> {
                match kind {
                    $(ViewKind::$kind => self.$field.status(&s.views.$field, ctx)),*
                }
            }

            /// Gives `cmd` to `kind`; whether it carried it out.
            pub fn command(&mut self, kind: ViewKind, cmd: Command, s: &mut Settings) -> bool {
                match kind {
                    $(ViewKind::$kind => {
                        let mut own = std::mem::take(&mut s.views.$field);
                        let done = self.$field.command(cmd, &mut own, s);
                        s.views.$field = own;
                        done
                    }),*
                }
            }
        }
    };
}

views! {
    Distribution = distribution: super::distribution::DistributionView,
    Figure1 = figure: super::figure1::Figure1View,
    Integrate = integrate: super::integrate::IntegrateView,
    Tradeoff = tradeoff: super::tradeoff::TradeoffView,
    Explainer = explainer: super::explainer::ExplainerView,
    Scene = scene: super::scene::SceneView,
}
