//! The one list of views, and the settings of the app: the shared [`Settings`], the view
//! shown and every view's own settings ([`AppSettings`]).
//!
//! [`views!`] declares the list once: the [`ViewKind`] enum (tabs, keys 1…, `--view`), the
//! settings of every view ([`ViewSettings`]) and the views themselves ([`Views`]), and hands
//! each call to the view it is for. Adding a view is one file implementing [`View`] and one
//! line in the list. Only this file (and the app around it) imports the views.

use std::ops::{Deref, DerefMut};
use std::time::Duration;

use egui::Ui;
use serde::{Deserialize, Serialize};

use super::animation::{Animation, FrameWait};
use super::export_flags::ExportFlags;
use super::settings::Settings;
use super::shortcuts::Command;
use super::status::Status;
use super::view::{View, ViewCtx, ViewResponse};
use crate::core::lesson::LessonStep;
use crate::core::{CoreError, Preset};
use crate::worker::{Job, Output};

/// Declares the views: `Kind = field: ViewType`, in tab order.
macro_rules! views {
    ($($kind:ident = $field:ident : $view:ty),* $(,)?) => {
        /// The tabs of the central area, in order (keys 1, 2, … select them; `ris-lab export
        /// --view` names them by [`ViewKind::cli_name`]).
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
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

            /// Every view's command-line name with the export flags it takes
            /// ([`View::EXPORT_FLAGS`]).
            pub const EXPORT_FLAGS: &'static [(&'static str, &'static [&'static str])] =
                &[$((<$view as View>::CLI_NAME, <$view as View>::EXPORT_FLAGS)),*];

            /// Every view's title with what Record GIF records of it ([`View::GIF`]).
            pub const GIFS: &'static [(&'static str, Option<&'static str>)] =
                &[$((<$view as View>::TITLE, <$view as View>::GIF)),*];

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
        #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
        #[serde(default)]
        pub struct ViewSettings {
            $(pub $field: <$view as View>::Settings),*
        }

        impl ViewSettings {
            /// Lets every view adjust its settings to a preset just loaded.
            pub fn apply_preset(&mut self, p: &Preset) {
                $(<$view as View>::apply_preset(&mut self.$field, p);)*
            }

            /// Lets every view adjust its settings to a lesson step.
            pub fn apply_lesson_step(&mut self, step: &LessonStep) {
                $(<$view as View>::apply_lesson_step(&mut self.$field, step);)*
            }

            /// Bounds every view's own work in an export by `timeout`.
            pub fn bound_export(&mut self, timeout: Duration) {
                $(<$view as View>::bound_export(&mut self.$field, timeout);)*
            }
        }

        impl AppSettings {
            /// The GIF Record GIF makes of the view shown, if it makes one now.
            pub fn gif(&self) -> Option<Animation> {
                match self.view {
                    $(ViewKind::$kind => <$view as View>::gif(&self.views.$field)),*
                }
            }

            /// Lets the view shown take the flags of `ris-lab export` (checked, before any
            /// work); the animation they ask for.
            pub fn export(&mut self, flags: &ExportFlags) -> Result<Option<Animation>, CoreError> {
                let s = &mut self.shared;
                match self.view {
                    $(ViewKind::$kind => <$view as View>::export(&mut self.views.$field, s, flags)),*
                }
            }

            /// The settings of frame `k` of `animation` of the view shown.
            pub fn animate(&mut self, animation: &Animation, k: usize) {
                let s = &mut self.shared;
                match self.view {
                    $(ViewKind::$kind => {
                        <$view as View>::animate(&mut self.views.$field, s, animation, k)
                    }),*
                }
            }
        }

        /// Every view, with its runtime state and latest result.
        #[derive(Default)]
        pub struct Views {
            $(pub $field: $view),*
        }

        impl Views {
            /// The job `kind` needs.
            pub fn job(&self, s: &AppSettings, ctx: &ViewCtx) -> Result<Option<Job>, String> {
                match s.view {
                    $(ViewKind::$kind => self.$field.job(&s.views.$field, &s.shared, ctx)),*
                }
            }

            /// A result of `kind`'s job.
            pub fn receive(&mut self, kind: ViewKind, output: Output) {
                match kind {
                    $(ViewKind::$kind => self.$field.receive(output)),*
                }
            }

            /// Updates the view shown before it is drawn; whether to repaint.
            pub fn update(&mut self, s: &AppSettings, ctx: &ViewCtx) -> bool {
                match s.view {
                    $(ViewKind::$kind => self.$field.update(&s.views.$field, &s.shared, ctx)),*
                }
            }

            /// Draws the view shown. Its own settings are handed to it apart from the shared
            /// ones.
            pub fn show(&mut self, ui: &mut Ui, s: &mut AppSettings, ctx: &ViewCtx)
                -> ViewResponse {
                match s.view {
                    $(ViewKind::$kind => self.$field.show(ui, &mut s.views.$field, &s.shared, ctx)),*
                }
            }

            /// The data of the view shown as CSV.
            pub fn csv(&self, s: &AppSettings) -> Option<String> {
                match s.view {
                    $(ViewKind::$kind => self.$field.csv(&s.views.$field, &s.shared)),*
                }
            }

            /// The view shown's own status, if it has one.
            pub fn status(&self, s: &AppSettings, ctx: &ViewCtx) -> Option<Status> {
                match s.view {
                    $(ViewKind::$kind => self.$field.status(&s.views.$field, ctx)),*
                }
            }

            /// Gives `cmd` to the view shown; whether it carried it out.
            pub fn command(&mut self, cmd: Command, s: &mut AppSettings) -> bool {
                match s.view {
                    $(ViewKind::$kind => {
                        self.$field.command(cmd, &mut s.views.$field, &mut s.shared)
                    }),*
                }
            }

            /// Stops what every view plays.
            pub fn stop(&mut self) {
                $(self.$field.stop();)*
            }

            /// Moves the view shown to frame `k` of `animation`; what the export waits for.
            pub fn advance(&mut self, s: &AppSettings, animation: &Animation, k: usize)
                -> Result<FrameWait, String> {
                match s.view {
                    $(ViewKind::$kind => self.$field.advance(&s.views.$field, animation, k)),*
                }
            }

            /// Whether the view `kind` shows frame `t` of its playing.
            pub fn shows_frame(&self, kind: ViewKind, t: u64) -> bool {
                match kind {
                    $(ViewKind::$kind => self.$field.shows_frame(t)),*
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

/// Everything persisted: the shared settings, the view shown and each view's own.
///
/// It reads as its [`Settings`] (`app.settings.m`): those are what most code reads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct AppSettings {
    /// The problem, the shared parameters and the app's own options.
    pub shared: Settings,
    /// The view shown.
    pub view: ViewKind,
    /// Each view's own settings.
    pub views: ViewSettings,
}

impl Deref for AppSettings {
    type Target = Settings;
    fn deref(&self) -> &Settings {
        &self.shared
    }
}

impl DerefMut for AppSettings {
    fn deref_mut(&mut self) -> &mut Settings {
        &mut self.shared
    }
}

impl Default for AppSettings {
    /// Every option at its default, on the preset `egsr2005-fig1`.
    fn default() -> Self {
        let mut s = AppSettings::unloaded();
        if let Ok(presets) = crate::core::Presets::builtin()
            && let Ok(p) = presets.get(super::settings::DEFAULT_PRESET)
        {
            s.apply_preset(p);
        }
        s
    }
}

/// Key of the persisted settings in eframe's storage ([`AppSettings`] as they are).
pub const STORAGE_KEY: &str = "ris-lab-state";

/// Key under which versions before the split of the settings stored them: one flat record
/// of the shared settings with `view` and `views` among them. Read when [`STORAGE_KEY`] is
/// absent, so that a user's options survive the update.
pub const LEGACY_STORAGE_KEY: &str = "ris-lab-settings";

impl AppSettings {
    /// Every option at its default, before a preset is loaded.
    fn unloaded() -> AppSettings {
        AppSettings {
            shared: Settings::unloaded(),
            view: ViewKind::default(),
            views: ViewSettings::default(),
        }
    }

    /// The persisted settings: those stored under [`STORAGE_KEY`], else those an earlier
    /// version stored under [`LEGACY_STORAGE_KEY`], else (none, or they do not parse) the
    /// defaults.
    pub fn load(storage: Option<&dyn eframe::Storage>) -> AppSettings {
        let Some(storage) = storage else {
            return AppSettings::default();
        };
        if storage.get_string(STORAGE_KEY).is_some() {
            return eframe::get_value(storage, STORAGE_KEY).unwrap_or_default();
        }
        // The flat record read twice: as the shared settings, and for the view's fields
        // (each ignores the other's fields).
        #[derive(Default, Deserialize)]
        #[serde(default)]
        struct ViewPart {
            view: ViewKind,
            views: ViewSettings,
        }
        match (
            eframe::get_value::<Settings>(storage, LEGACY_STORAGE_KEY),
            eframe::get_value::<ViewPart>(storage, LEGACY_STORAGE_KEY),
        ) {
            (Some(shared), Some(own)) => AppSettings {
                shared,
                view: own.view,
                views: own.views,
            },
            _ => AppSettings::default(),
        }
    }

    /// Stores them under [`STORAGE_KEY`].
    pub fn save(&self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, STORAGE_KEY, self);
    }

    /// Loads a preset's problem and defaults (keeping N, seed, view and display choices).
    pub fn apply_preset(&mut self, p: &Preset) {
        self.views.scene.point = None;
        self.shared.apply_preset(p);
        self.views.apply_preset(p);
    }

    /// A clean start on `preset` (the default one when None): every option at its default
    /// and the preset loaded, keeping only what a user expects to keep
    /// ([`Settings::keeping`]) and the view shown. `gui --preset`, "Reset to defaults" and
    /// every lesson step start from it.
    pub fn clean(&self, preset: Option<&Preset>) -> AppSettings {
        let base = match preset {
            Some(_) => AppSettings::unloaded(),
            None => AppSettings::default(),
        };
        let mut s = AppSettings {
            shared: self.shared.keeping(base.shared),
            view: self.view,
            views: base.views,
        };
        if let Some(p) = preset {
            s.apply_preset(p);
        }
        s
    }

    /// The options set differently from `reference`, by their names in the settings file
    /// without its `shared` and `views` levels (`m`, `scene.restir`,
    /// `explainer.merge_bugs.count_unsupported`), in file order.
    pub fn changed_options(&self, reference: &AppSettings) -> Vec<String> {
        let (Ok(a), Ok(b)) = (serde_json::to_value(self), serde_json::to_value(reference)) else {
            return Vec::new();
        };
        let mut out = Vec::new();
        differences(&a, &b, "", &mut out);
        out
    }
}

/// Appends to `out` the dotted paths (without the `shared.` and `views.` levels) at which
/// `a` and `b` differ.
fn differences(a: &serde_json::Value, b: &serde_json::Value, at: &str, out: &mut Vec<String>) {
    use serde_json::Value;
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, v) in x {
                let path = match at {
                    "" | "shared" | "views" => k.clone(),
                    _ => format!("{at}.{k}"),
                };
                match y.get(k) {
                    Some(w) => differences(v, w, &path, out),
                    None => out.push(path),
                }
            }
        }
        _ if a != b => out.push(at.to_string()),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn command_line_view_names_are_the_cli_names() {
        use clap::ValueEnum;
        for &v in ViewKind::ALL {
            let name = v.to_possible_value().unwrap();
            assert_eq!(name.get_name(), v.cli_name());
            assert_eq!(ViewKind::from_cli_name(v.cli_name()), Some(v));
        }
        assert_eq!(ViewKind::value_variants().len(), ViewKind::ALL.len());
    }

    #[test]
    fn changed_options_are_named_without_the_levels() {
        let a = AppSettings::default();
        let mut b = a.clone();
        b.m = 3;
        b.views.figure.reflect = !a.views.figure.reflect;
        b.views.explainer.merge_bugs.count_unsupported = true;
        assert_eq!(
            b.changed_options(&a),
            vec![
                "m",
                "figure.reflect",
                "explainer.merge_bugs.count_unsupported"
            ]
        );
        assert!(a.changed_options(&a).is_empty());
    }

    fn shown(view: ViewKind) -> AppSettings {
        AppSettings {
            view,
            ..AppSettings::default()
        }
    }

    #[test]
    fn record_gif_makes_each_views_own_animation() {
        let doubling = Some(Animation::M(vec![1, 2, 4, 8, 16, 32, 64, 128, 256]));
        assert_eq!(shown(ViewKind::Distribution).gif(), doubling);
        assert_eq!(shown(ViewKind::Figure1).gif(), doubling);
        assert_eq!(
            shown(ViewKind::Explainer).gif(),
            Some(Animation::Draws {
                frames: 100,
                step: 1,
                draws: 100
            })
        );
        assert_eq!(shown(ViewKind::Integrate).gif(), None);
        assert_eq!(shown(ViewKind::Tradeoff).gif(), None);
        let mut scene = shown(ViewKind::Scene);
        assert_eq!(scene.gif(), None, "only in Play mode");
        scene.views.scene.play.on = true;
        assert_eq!(scene.gif(), Some(Animation::SceneFrames(120)));
        // The toolbar's hints name exactly the views that record.
        let recording: Vec<&str> = ViewKind::GIFS
            .iter()
            .filter(|(_, g)| g.is_some())
            .map(|(t, _)| *t)
            .collect();
        assert_eq!(recording.len(), 4, "{recording:?}");
    }

    #[test]
    fn each_view_takes_its_own_export_flags() {
        let flags = ExportFlags {
            m: Some(16),
            n: Some(5000),
            draws: 7,
            merge: true,
            merge_bugs: crate::core::merge::MergeBugs {
                count_unsupported: true,
                wsum_as_weight: false,
            },
            estimate: super::super::export_flags::FigureEstimate::Histogram,
            reflect: true,
            kde: true,
            scene: "penumbra".into(),
            spp: 9,
            pixels: 33,
            time_budget: Some(2.0),
            ..ExportFlags::default()
        };
        let take = |view| {
            let mut s = shown(view);
            s.n = 5000;
            let animation = s.export(&flags).unwrap();
            (s, animation)
        };
        let (f, a) = take(ViewKind::Figure1);
        assert_eq!(a, None);
        assert_eq!(f.views.figure.n, 5000);
        assert!(f.views.figure.reflect);
        assert_eq!(
            f.views.figure.estimate,
            super::super::export_flags::FigureEstimate::Histogram
        );
        let (i, _) = take(ViewKind::Integrate);
        assert_eq!(i.views.integrate.n, 5000);
        assert_eq!(i.views.figure, AppSettings::default().views.figure);
        let (d, _) = take(ViewKind::Distribution);
        assert!(d.views.distribution.show_kde);
        let (e, _) = take(ViewKind::Explainer);
        let ex = &e.views.explainer;
        assert_eq!((ex.start_draws, ex.merge), (7, true));
        assert!(ex.merge_bugs.count_unsupported && !ex.merge_bugs.wsum_as_weight);
        let (sc, _) = take(ViewKind::Scene);
        let sc = &sc.views.scene;
        assert_eq!(
            (sc.scene.as_str(), sc.spp, sc.pixels, sc.m),
            ("penumbra", 9, 33, 16)
        );
        assert!(sc.equal_time && sc.seconds == 2.0);
        // An animation each view asks for.
        let animate = ExportFlags {
            animate: true,
            frames: Some(4),
            draws: 300,
            scene: "penumbra".into(),
            ..ExportFlags::default()
        };
        let mut e = shown(ViewKind::Explainer);
        assert_eq!(e.export(&animate).unwrap(), Some(Animation::draws(300)));
        let mut sc = shown(ViewKind::Scene);
        assert_eq!(
            sc.export(&animate).unwrap(),
            Some(Animation::SceneFrames(4))
        );
        let by_m = ExportFlags {
            animate_m: Some(vec![1, 3]),
            ..ExportFlags::default()
        };
        let mut d = shown(ViewKind::Distribution);
        assert_eq!(d.export(&by_m).unwrap(), Some(Animation::M(vec![1, 3])));
        // Refused before any work: the explainer's M, the scene's name.
        let mut e = shown(ViewKind::Explainer);
        e.m = 2000;
        assert!(e.export(&ExportFlags::default()).is_err());
        let mut sc = shown(ViewKind::Scene);
        let bad = ExportFlags {
            scene: "no-such-scene".into(),
            ..ExportFlags::default()
        };
        assert!(
            sc.export(&bad)
                .unwrap_err()
                .to_string()
                .contains("no-such-scene")
        );
    }

    #[test]
    fn frames_set_what_each_view_animates() {
        let by_m = Animation::M(vec![1, 2, 8]);
        let mut f = shown(ViewKind::Figure1);
        f.animate(&by_m, 2);
        assert_eq!(f.views.figure.m_values, "8");
        let m = f.m;
        let mut d = shown(ViewKind::Distribution);
        d.animate(&by_m, 2);
        assert_eq!(d.m, 8);
        assert_eq!(f.m, m, "Figure 1 keeps the panel's M");
        let mut e = shown(ViewKind::Explainer);
        e.animate(&Animation::draws(1000), 0);
        assert_eq!(
            e.views.explainer.start_draws, 9,
            "1000 draws in 112 frames of 9"
        );
        let mut sc = shown(ViewKind::Scene);
        sc.animate(&Animation::SceneFrames(3), 0);
        assert!(sc.views.scene.play.on);
    }

    #[test]
    fn default_is_figure_one() {
        let s = AppSettings::default();
        assert_eq!(s.preset, "egsr2005-fig1");
        assert_eq!(s.view, ViewKind::Distribution);
        s.spec().build().unwrap();
    }
}
