//! Typed text arrives one character per event; egui's `TextEdit` lays its whole text out
//! again after every event it applies. When characters arrive faster than frames (a fast
//! typist, `xdotool type`, a frame delayed by the worker), a pass with k queued characters
//! in a box of n characters lays out k galleys of about n glyphs, every one kept in egui's
//! galley cache until the next pass: O(k·n) memory and time, and a slower pass queues more
//! characters for the next one. Measured in the real window under Xvfb (issue 26), typing a
//! 6000-character `x+x+…` at 250 characters a second grew the process from 141 MB to 612 MB.
//! Joining each run of typed characters into one event makes a pass lay the text out once
//! per run.

use egui::Event;

/// Joins consecutive `Text` events into one. An event between two of them is kept where it
/// is if it cannot edit text — a character key without Ctrl, Alt or Command (its character
/// is the `Text` event itself) or a modifier key (Shift, pressed and released around every
/// `+`: a run that stopped there was one character long, and under Xvfb the join then
/// changed nothing), a change of the modifiers, a pointer move; any other event ends the
/// run.
pub fn join_typed_text(events: &mut Vec<Event>) {
    let mut out: Vec<Event> = Vec::with_capacity(events.len());
    // Index in `out` of the Text event the current run extends.
    let mut run: Option<usize> = None;
    for e in events.drain(..) {
        match e {
            Event::Text(t) => match run {
                Some(i) => {
                    if let Event::Text(first) = &mut out[i] {
                        first.push_str(&t);
                    }
                }
                None => {
                    run = Some(out.len());
                    out.push(Event::Text(t));
                }
            },
            Event::Key { key, modifiers, .. } if inert(key, modifiers) => out.push(e),
            Event::ModifiersChanged(_) | Event::PointerMoved(_) => out.push(e),
            other => {
                run = None;
                out.push(other);
            }
        }
    }
    *events = out;
}

/// A key event a text box does nothing with: a modifier key itself (egui reports Shift, Ctrl,
/// Alt and Super as keys of their own, and X sends Shift's press and release around every
/// `+`), or a key that types one character (or the space bar) without the modifiers of a
/// shortcut.
fn inert(key: egui::Key, m: egui::Modifiers) -> bool {
    use egui::Key;
    if matches!(
        key,
        Key::ShiftLeft
            | Key::ShiftRight
            | Key::ControlLeft
            | Key::ControlRight
            | Key::AltLeft
            | Key::AltRight
            | Key::SuperLeft
            | Key::SuperRight
    ) {
        return true;
    }
    let arrow = matches!(
        key,
        Key::ArrowLeft | Key::ArrowRight | Key::ArrowUp | Key::ArrowDown
    );
    // Letters, digits and punctuation have a one-character symbol; so have the arrows,
    // which move the cursor.
    !(m.ctrl || m.alt || m.command || m.mac_cmd)
        && (key == Key::Space || (!arrow && key.symbol_or_name().chars().count() == 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(key: egui::Key, modifiers: egui::Modifiers) -> Event {
        Event::Key {
            key,
            physical_key: None,
            pressed: true,
            repeat: false,
            modifiers,
        }
    }

    #[test]
    fn a_run_of_characters_is_one_event_and_editing_keys_end_it() {
        let none = egui::Modifiers::NONE;
        let mut ev = vec![
            key(egui::Key::X, none),
            Event::Text("x".into()),
            key(egui::Key::ShiftLeft, none),
            Event::ModifiersChanged(egui::Modifiers::SHIFT),
            key(egui::Key::Plus, egui::Modifiers::SHIFT),
            Event::Text("+".into()),
            key(egui::Key::ShiftLeft, egui::Modifiers::SHIFT),
            Event::ModifiersChanged(none),
            Event::PointerMoved(egui::pos2(1.0, 2.0)),
            Event::Text("x".into()),
            key(egui::Key::Backspace, none),
            Event::Text("y".into()),
            key(egui::Key::A, egui::Modifiers::COMMAND),
            Event::Text("z".into()),
        ];
        join_typed_text(&mut ev);
        let texts: Vec<&str> = ev
            .iter()
            .filter_map(|e| match e {
                Event::Text(t) => Some(t.as_str()),
                _ => None,
            })
            .collect();
        // Backspace and Ctrl+A act on the text between the runs, so they split them.
        assert_eq!(texts, ["x+x", "y", "z"]);
        assert_eq!(ev.len(), 12, "the other events stay: {ev:?}");
    }
}
