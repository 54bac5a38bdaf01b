//! The parts of a scene — the receiver, emitters, occluders — and why one may be unusable:
//! the checks that scene files and scenes built in code both pass.

use serde::{Deserialize, Serialize};

use super::geometry::{self, Point, Segment};
use super::motion::{Flicker, Motion, checked_frames};

/// The receiver: the floor from (0, 0) to (1, 0), facing up ([`RECEIVER_NORMAL`]).
pub const RECEIVER: Segment = Segment::new([0.0, 0.0], [1.0, 0.0]);

/// A light source: a segment with constant radiance, emitting on its normal side.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Emitter {
    /// Where it is; it emits to the right of a → b.
    pub segment: Segment,
    /// Emitted radiance L_e ≥ 0.
    pub radiance: f64,
}

impl Emitter {
    /// Radiance × length, the weight of the emitter when IS picks a light.
    pub fn power(&self) -> f64 {
        self.radiance * self.segment.length()
    }

    /// Whether `p` lies strictly on the emitting side of the emitter's line.
    pub fn faces(&self, p: Point) -> bool {
        geometry::dot(self.segment.normal(), geometry::sub(p, self.segment.a)) > 0.0
    }
}

/// Why a segment is unusable, if it is.
pub(super) fn segment_problem(s: &Segment) -> Option<String> {
    for (end, p) in [("a", s.a), ("b", s.b)] {
        for (axis, v) in ["x", "y"].into_iter().zip(p) {
            if !v.is_finite() {
                return Some(format!(
                    "coordinate {end}.{axis} is {v} (coordinates must be finite)"
                ));
            }
        }
    }
    if !(s.length() > 0.0) {
        return Some(format!(
            "zero-length segment (a = b = [{}, {}])",
            s.a[0], s.a[1]
        ));
    }
    None
}

/// Why an emitter is unusable, if it is: its segment and radiance, and with a motion or a
/// flicker those too. It must face the receiver — a moving one at some frame (the frames of
/// [`checked_frames`]), and never pass through it.
pub(super) fn emitter_problem(
    e: &Emitter,
    motion: Option<&Motion>,
    flicker: Option<&Flicker>,
) -> Option<String> {
    if let Some(p) = segment_problem(&e.segment) {
        return Some(p);
    }
    if let Some(p) = radiance_problem(e).or_else(|| flicker.and_then(Flicker::problem)) {
        return Some(p);
    }
    let Some(m) = motion else {
        return (!e.faces(RECEIVER.a) && !e.faces(RECEIVER.b)).then(|| {
            format!(
                "faces away from the whole receiver (an emitter emits to the right of a → b; \
                 swap a = [{}, {}] and b = [{}, {}])",
                e.segment.a[0], e.segment.a[1], e.segment.b[0], e.segment.b[1]
            )
        });
    };
    if let Some(p) = m.problem().or_else(|| crosses_receiver(&e.segment, m)) {
        return Some(p);
    }
    let faces = checked_frames(m.period).any(|t| {
        let f = Emitter {
            segment: m.apply(&e.segment, t),
            ..*e
        };
        f.faces(RECEIVER.a) || f.faces(RECEIVER.b)
    });
    (!faces).then(|| "faces away from the whole receiver at every frame of its motion".into())
}

/// Why an occluder is unusable, if it is: its segment, and with a motion that too (it must
/// never pass through the receiver).
pub(super) fn occluder_problem(s: &Segment, motion: Option<&Motion>) -> Option<String> {
    segment_problem(s)
        .or_else(|| motion.and_then(|m| m.problem().or_else(|| crosses_receiver(s, m))))
}

/// Whether `motion` carries `s` through the receiver ([`Motion::sweep_touches`]).
fn crosses_receiver(s: &Segment, motion: &Motion) -> Option<String> {
    motion
        .sweep_touches(s, &RECEIVER)
        .map(|t| format!("its motion carries it through the receiver (near frame {t})"))
}

/// Why an emitter's radiance (and power) is unusable, if it is.
pub(super) fn radiance_problem(e: &Emitter) -> Option<String> {
    if e.radiance.is_nan() || e.radiance.is_infinite() {
        return Some(format!(
            "radiance is {} (it must be finite and ≥ 0)",
            e.radiance
        ));
    }
    if e.radiance < 0.0 {
        return Some(format!("negative radiance {} (it must be ≥ 0)", e.radiance));
    }
    if !e.power().is_finite() {
        return Some(format!(
            "radiance × length overflows ({} × {})",
            e.radiance,
            e.segment.length()
        ));
    }
    None
}
