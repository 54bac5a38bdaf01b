//! What the two step-by-step panels (one draw and the merge step) share: the play clock and
//! its frame budget, the Play/Pause and Reset buttons, the switch between the panels, and the
//! format of their numbers.

use std::time::{Duration, Instant};

use egui::Ui;

/// Longest time the explainer may spend drawing in one frame while playing.
pub(super) const FRAME_BUDGET: Duration = Duration::from_millis(4);

/// The clock of a playing panel (the draw and the merge step): how many steps a speed in
/// steps per second calls for since the last frame, a fraction carried to the next; a slow
/// frame is not caught up later.
#[derive(Debug, Default)]
pub(super) struct PlayClock {
    last_tick: Option<Instant>,
    carry: f64,
}

impl PlayClock {
    /// Counts from the next frame on (when play starts).
    pub(super) fn restart(&mut self) {
        self.last_tick = None;
        self.carry = 0.0;
    }

    /// The whole steps due at this frame at `speed` (1 … 1000) steps per second; at most a
    /// quarter of a second counts, however long the frame was.
    pub(super) fn due(&mut self, speed: f64) -> u64 {
        let now = Instant::now();
        let dt = self
            .last_tick
            .map(|t| now.duration_since(t).as_secs_f64())
            .unwrap_or(0.0)
            .min(0.25);
        self.last_tick = Some(now);
        self.carry += dt * speed.clamp(1.0, 1000.0);
        self.carry.floor() as u64
    }

    /// `done` of the due steps were made (the frame's budget may stop short): what is left
    /// carries over, at most one step.
    pub(super) fn made(&mut self, done: u64) {
        self.carry = (self.carry - done as f64).min(1.0);
    }
}

/// The switch between one draw and the merge step.
pub(super) fn merge_toggle(ui: &mut Ui, merge: &mut bool) {
    ui.checkbox(merge, "Merge reservoirs (reuse)")
        .on_hover_text(
            "Instead of one draw: three reservoirs filled from different proposals and merged one \
         step at a time, as ReSTIR merges a pixel's reservoir with its neighbours'.",
        );
}

/// What the Play/Pause and Reset buttons ask for.
pub(super) enum Transport {
    TogglePlay,
    Reset,
}

/// The Play/Pause and Reset buttons of a step-by-step panel, with their hover texts.
pub(super) fn transport(
    ui: &mut Ui,
    playing: bool,
    play_tip: &str,
    reset_tip: &str,
) -> Option<Transport> {
    let mut clicked = None;
    let play = if playing { "Pause" } else { "Play" };
    if ui.button(play).on_hover_text(play_tip).clicked() {
        clicked = Some(Transport::TogglePlay);
    }
    if ui.button("Reset").on_hover_text(reset_tip).clicked() {
        clicked = Some(Transport::Reset);
    }
    clicked
}

/// A number of the explainer's panels: four decimals between 10⁻³ and 10⁶, else four
/// significant digits with an exponent (never hundreds of digits on a domain of ±10³⁰⁰,
/// never 0.0000 for a value of 10⁻³⁰⁰). Probabilities and uniforms, in [0, 1], keep their
/// four decimals.
pub(super) fn f4(v: f64) -> String {
    if v == 0.0 || (1e-3..1e6).contains(&v.abs()) {
        format!("{v:.4}")
    } else {
        format!("{v:.3e}")
    }
}

#[cfg(test)]
mod tests {
    use super::{PlayClock, f4};
    use std::time::{Duration, Instant};

    /// Steps come at the speed asked, a frame's fraction is carried, a frame that could not
    /// make its steps is not caught up later, and a long pause counts as a quarter second.
    #[test]
    fn the_play_clock_keeps_time_without_catching_up() {
        let mut c = PlayClock::default();
        assert_eq!(c.due(100.0), 0, "the first frame only starts the clock");
        // 0.2 s at 10 a second: 2 steps (a stall of up to 0.1 s on a busy machine changes
        // nothing), and what is left is the stall's fraction.
        c.last_tick = Some(Instant::now() - Duration::from_millis(200));
        assert_eq!(c.due(10.0), 2);
        c.made(2);
        assert!((0.0..1.0).contains(&c.carry), "{}", c.carry);
        // A slow frame made 1 of 30 due steps: at most one is carried.
        c.carry = 30.2;
        c.made(1);
        assert_eq!(c.carry, 1.0);
        // A pause of a minute counts a quarter second: 250 steps at 1000 a second.
        c.carry = 0.0;
        c.last_tick = Some(Instant::now() - Duration::from_secs(60));
        assert_eq!(c.due(5000.0), 250);
        c.restart();
        assert_eq!((c.last_tick, c.carry), (None, 0.0));
    }

    /// The panels' numbers stay short at the ends of f64 and keep four decimals between.
    #[test]
    fn panel_numbers_stay_short() {
        assert_eq!(f4(0.0), "0.0000");
        assert_eq!(f4(0.5), "0.5000");
        assert_eq!(f4(-123.456_78), "-123.4568");
        assert_eq!(f4(1e300), "1.000e300");
        assert_eq!(f4(-2.5e-300), "-2.500e-300");
        assert_eq!(f4(1e-4), "1.000e-4");
        assert!(f4(f64::MAX).len() < 12);
    }
}
