//! What the keys and buttons do: the app-wide commands (M, seed, views, export,
//! presentation, lesson), each view's own ones handed to it, saving a preset and opening a
//! receiver point.

use super::RisLabApp;
use super::lesson::LessonNav;
use super::settings::{Settings, ViewKind, ZOOM_RANGE, parse_m_list};
use super::shortcuts::Command;
use super::{export, side_panel};
use crate::core::Presets;

impl RisLabApp {
    /// Carries out a shortcut's command (buttons call this too).
    pub fn run(&mut self, cmd: Command, ctx: &egui::Context) {
        let view = self.settings.view;
        if self.views.command(view, cmd, &mut self.settings) {
            return;
        }
        let s = &mut self.settings;
        match cmd {
            Command::HalveM => s.halve_m(),
            Command::DoubleM => s.double_m(),
            Command::MoreN => s.n = crate::core::limits::N.clamp(s.n.saturating_mul(10)),
            Command::FewerN => s.n = (s.n / 10).max(1_000),
            Command::Reseed => s.seed = side_panel::fresh_seed(s.seed),
            Command::View(k) => {
                if let Some(v) = ViewKind::ALL.get(k) {
                    s.view = *v;
                }
            }
            Command::Screenshot => self.exporter.request_screenshot(ctx, None, s),
            Command::ExportCsv => {
                let csv = self.views.csv(view, s);
                self.status.message = Some(self.exporter.save_csv(s, csv));
            }
            Command::ToggleShortcuts => self.show_shortcuts = !self.show_shortcuts,
            Command::ResetToDefaults => self.reset_to_defaults(),
            Command::TogglePresentation => s.presentation.on = !s.presentation.on,
            Command::TogglePanel => s.toggle_panel(),
            Command::NextLessonStep => self.navigate(LessonNav::Next),
            Command::PreviousLessonStep => self.navigate(LessonNav::Previous),
            Command::Escape => {
                if self.show_shortcuts {
                    self.show_shortcuts = false;
                } else {
                    s.presentation.on = false;
                }
            }
            // The explainer's commands mean nothing in the other views.
            Command::PlayPause
            | Command::NextDraw
            | Command::NextCandidate
            | Command::ResetExplainer => {}
        }
    }

    /// Moves through the lesson: each step starts clean ([`RisLabApp::lesson_state`]).
    pub fn navigate(&mut self, nav: LessonNav) {
        let n = self.lesson.len();
        if n == 0 {
            return;
        }
        let current = self.settings.lesson_step;
        let next = match (nav, current) {
            (LessonNav::Start, _) => Some(0),
            (LessonNav::End, _) => None,
            (LessonNav::Next, None) => Some(0),
            (LessonNav::Next, Some(k)) => Some((k + 1).min(n - 1)),
            (LessonNav::Previous, None) => None,
            (LessonNav::Previous, Some(k)) => Some(k.saturating_sub(1)),
        };
        self.settings.lesson_step = next;
        let Some(k) = next else { return };
        if Some(k) == current {
            return;
        }
        if let Some(s) = self.lesson_state(k) {
            self.settings = s;
        }
        self.views.explainer.merge.playing = false;
        self.views.explainer.state.playing = false;
        self.views.scene.player.pause();
    }

    /// The settings of lesson step `k`: a clean start on its preset ([`Settings::clean`]:
    /// every ReSTIR, scene and view option at its default, the bug switches off), then what
    /// the step sets ([`super::lesson::apply_step`]). A step thus sets every option it relies
    /// on, whatever was changed before it.
    pub fn lesson_state(&self, k: usize) -> Option<Settings> {
        let step = self.lesson.steps().get(k)?;
        let mut s = self.settings.clean(self.presets.get(&step.preset).ok());
        s.lesson_step = Some(k);
        super::lesson::apply_step(step, &mut s);
        Some(s)
    }

    /// What the current options are compared with: the lesson step's settings in a lesson,
    /// else a clean start on the current preset.
    pub fn reference_settings(&self) -> Settings {
        self.settings
            .lesson_step
            .and_then(|k| self.lesson_state(k))
            .unwrap_or_else(|| {
                self.settings
                    .clean(self.presets.get(&self.settings.preset).ok())
            })
    }

    /// The options that differ from [`RisLabApp::reference_settings`] (the status bar
    /// shows them; found again only when the settings changed).
    pub fn changed_options(&self) -> Vec<String> {
        let mut cache = self.changed.borrow_mut();
        if let Some((s, changed)) = cache.as_ref()
            && *s == self.settings
        {
            return changed.clone();
        }
        let changed = self.settings.changed_options(&self.reference_settings());
        *cache = Some((self.settings.clone(), changed.clone()));
        changed
    }

    /// Everything back to the current preset's defaults (the lesson step's, in a lesson);
    /// the theme, presentation mode, panel, view, folders and saved presets stay.
    pub fn reset_to_defaults(&mut self) {
        self.settings = self.reference_settings();
        self.views.explainer.merge.playing = false;
        self.views.explainer.state.playing = false;
        self.status.message = Some("every option reset to the preset's defaults".into());
    }

    /// A clean start on the preset `name` (`ris-lab gui --preset NAME`): its complete state,
    /// not the persisted options; an unknown name is refused with the known ones.
    pub fn start_on_preset(&mut self, name: &str) -> Result<(), String> {
        let p = self.presets.get(name).map_err(|e| e.to_string())?;
        self.settings = self.settings.clean(Some(p));
        Ok(())
    }

    /// Gives egui the zoom and the window the full-screen state the settings ask for; a
    /// zoom changed with Ctrl+Plus/Minus while presenting is kept.
    pub(super) fn apply_presentation(&mut self, ctx: &egui::Context) {
        let p = &mut self.settings.presentation;
        p.zoom = p.zoom.clamp(*ZOOM_RANGE.start(), *ZOOM_RANGE.end());
        let want = if p.on { p.zoom } else { 1.0 };
        let actual = ctx.zoom_factor();
        if p.on
            && self.applied_zoom == Some(want)
            && (actual - want).abs() > 1e-3
            && ZOOM_RANGE.contains(&actual)
        {
            p.zoom = actual;
            self.applied_zoom = Some(actual);
        } else if self.applied_zoom != Some(want) {
            ctx.set_zoom_factor(want);
            self.applied_zoom = Some(want);
        }
        if self.applied_fullscreen != Some(p.on) {
            if self.applied_fullscreen.is_some() || p.on {
                ctx.send_viewport_cmd(egui::ViewportCommand::Fullscreen(p.on));
            }
            self.applied_fullscreen = Some(p.on);
        }
    }

    /// Shows the 1-D resampling problem of receiver point `x` of the scene in the
    /// distribution view.
    pub fn open_receiver_point(&mut self, x: f64) {
        self.settings.views.scene.point = Some((x * 1e4).round() / 1e4);
        self.settings.view = ViewKind::Distribution;
        self.settings.lesson_step = None;
    }

    /// Writes the current problem as a preset file in the export folder.
    pub(super) fn save_preset(&mut self) {
        let name = self.settings.save_name.trim().to_string();
        let outcome = (|| -> Result<String, String> {
            if name.is_empty()
                || !name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
            {
                return Err(format!(
                    "`{}` is not a preset name: use letters, digits, - and _",
                    crate::core::text::shorten(&name)
                ));
            }
            if let Err(e) = self.problem() {
                return Err(format!("the problem is not valid: {e}"));
            }
            let preset = crate::core::Preset {
                name: name.clone(),
                title: name.clone(),
                description: format!(
                    "saved from ris-lab: g = {}",
                    crate::core::text::shorten(self.settings.target.trim())
                ),
                caption: String::new(),
                spec: self.settings.spec(),
                m: self.settings.m,
                figure_m: parse_m_list(&self.settings.views.figure.m_values)
                    .unwrap_or_else(|_| vec![1, 2, 8]),
            };
            let text =
                Presets::to_toml(std::slice::from_ref(&preset)).map_err(|e| e.to_string())?;
            // The file must read back as it will on the command line.
            let parsed = Presets::parse(&text, &name).map_err(|e| e.to_string())?;
            let path =
                std::path::Path::new(self.settings.export_dir.trim()).join(format!("{name}.toml"));
            let written = export::write_atomic(&path, text.as_bytes())
                .map_err(|e| format!("could not save the preset: {e}"))?;
            self.presets.extend(parsed);
            self.settings.user_presets.retain(|p| p.name != name);
            self.settings.user_presets.push(preset);
            self.settings.preset = name.clone();
            Ok(format!(
                "saved preset {}: ris-lab sample --preset-file {} --preset {name}",
                written.display(),
                written.display()
            ))
        })();
        self.status.message = Some(outcome.unwrap_or_else(|e| e));
    }
}
