//! Keyboard shortcuts: what each key does, read from the input once per frame, and the
//! overlay that lists them (?). Every shortcut has a button or widget too.

use egui::{Context, Key, KeyboardShortcut, Modifiers, RichText, Ui};

/// What a shortcut asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    HalveM,
    DoubleM,
    MoreN,
    FewerN,
    PlayPause,
    NextDraw,
    NextCandidate,
    ResetExplainer,
    Reseed,
    View(usize),
    Screenshot,
    ExportCsv,
    ToggleShortcuts,
    ResetToDefaults,
    TogglePresentation,
    TogglePanel,
    NextLessonStep,
    PreviousLessonStep,
    Escape,
}

/// The shortcuts as shown in the overlay: (keys, what they do); the overlay adds one row
/// per view (its number key).
pub const SHORTCUTS: [(&str, &str); 17] = [
    (
        "Left / Right",
        "halve / double M (in the Scene view, its own M)",
    ),
    (
        "Up / Down",
        "N of the current view times 10 / divided by 10",
    ),
    ("Space", "explainer, scene in Play mode: play / pause"),
    (".", "explainer: next draw; scene in Play mode: next frame"),
    (",", "explainer: next candidate (streaming form)"),
    ("Home", "explainer: reset"),
    ("R", "new random seed"),
    ("Ctrl+S", "save a screenshot of the window"),
    ("Ctrl+E", "export the current view's data as CSV"),
    (
        "Ctrl+R",
        "reset to defaults: every option back to the preset's (or the lesson step's)",
    ),
    ("F11", "presentation mode (full screen, larger text)"),
    (
        "Ctrl+Plus / Ctrl+Minus",
        "zoom in / out (kept for presentation mode)",
    ),
    ("H", "hide / show the parameter panel"),
    ("PageDown / PageUp", "lesson: next / previous step"),
    ("? or F1", "show / hide this list"),
    ("Esc", "close this list, leave presentation mode"),
    (
        "(typing in a box)",
        "keys go to the box, not to these shortcuts",
    ),
];

const CTRL_S: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::S);
const CTRL_E: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::E);
const CTRL_R: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::R);

const DIGITS: [Key; 9] = [
    Key::Num1,
    Key::Num2,
    Key::Num3,
    Key::Num4,
    Key::Num5,
    Key::Num6,
    Key::Num7,
    Key::Num8,
    Key::Num9,
];

/// The commands pressed this frame. Ctrl shortcuts always work; single keys only while no
/// text box has the keyboard (so typing "1" in an expression stays typing).
pub fn read(ctx: &Context) -> Vec<Command> {
    let typing = ctx.text_edit_focused();
    ctx.input_mut(|i| {
        let mut out = Vec::new();
        if i.consume_shortcut(&CTRL_S) {
            out.push(Command::Screenshot);
        }
        if i.consume_shortcut(&CTRL_E) {
            out.push(Command::ExportCsv);
        }
        if i.consume_shortcut(&CTRL_R) {
            out.push(Command::ResetToDefaults);
        }
        if i.consume_key(Modifiers::NONE, Key::F11) {
            out.push(Command::TogglePresentation);
        }
        if i.consume_key(Modifiers::NONE, Key::F1) {
            out.push(Command::ToggleShortcuts);
        }
        if i.consume_key(Modifiers::NONE, Key::Escape) {
            out.push(Command::Escape);
        }
        if typing {
            return out;
        }
        let plain = [
            (Key::ArrowLeft, Command::HalveM),
            (Key::ArrowRight, Command::DoubleM),
            (Key::ArrowUp, Command::MoreN),
            (Key::ArrowDown, Command::FewerN),
            (Key::Space, Command::PlayPause),
            (Key::Period, Command::NextDraw),
            (Key::Comma, Command::NextCandidate),
            (Key::Home, Command::ResetExplainer),
            (Key::R, Command::Reseed),
            (Key::H, Command::TogglePanel),
            (Key::PageDown, Command::NextLessonStep),
            (Key::PageUp, Command::PreviousLessonStep),
        ];
        for (key, cmd) in plain {
            if i.consume_key(Modifiers::NONE, key) {
                out.push(cmd);
            }
        }
        // "?" arrives with Shift on most layouts.
        if i.consume_key(Modifiers::SHIFT, Key::Questionmark)
            || i.consume_key(Modifiers::NONE, Key::Questionmark)
        {
            out.push(Command::ToggleShortcuts);
        }
        for (k, key) in DIGITS.into_iter().enumerate() {
            if i.consume_key(Modifiers::NONE, key) {
                out.push(Command::View(k));
            }
        }
        out
    })
}

/// The overlay listing every shortcut and each view's number key (`views`: the views'
/// titles in tab order); returns false when the user closed it.
pub fn overlay(ctx: &Context, views: &[&str]) -> bool {
    let mut open = true;
    egui::Window::new("Keyboard shortcuts")
        .open(&mut open)
        .collapsible(false)
        .resizable(false)
        .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
        .show(ctx, |ui: &mut Ui| {
            egui::Grid::new("shortcuts")
                .striped(true)
                .num_columns(2)
                .show(ui, |ui| {
                    for (keys, what) in SHORTCUTS {
                        ui.label(RichText::new(keys).monospace().strong());
                        ui.label(what);
                        ui.end_row();
                    }
                    for (k, v) in views.iter().enumerate().take(DIGITS.len()) {
                        ui.label(RichText::new(format!("{}", k + 1)).monospace().strong());
                        ui.label(format!("the {v} view"));
                        ui.end_row();
                    }
                });
        });
    open
}
