//! Moving scenes: emitters and occluders that move, and emitters that flicker, frame by
//! frame.
//!
//! At frame t = 0, 1, 2, … a part with period P is at phase s(t) = (1 − cos(2πt/P))/2 ∈
//! [0, 1] (at rest at frame 0, farthest at t = P/2). A [`Motion`] rotates the segment's
//! given end points by θ·s(t) counter-clockwise about its midpoint, then shifts them by
//! s(t)·(dx, dy); a [`Flicker`] scales an emitter's radiance by 1 − (1 − low)·s(t). A still
//! scene of frame t ([`super::Scene::at_frame`]) is what every method and the exact
//! reference render at that frame.

use serde::{Deserialize, Serialize};

use super::geometry::{Point, Segment};
use crate::core::limits;

/// How a segment moves: a rotation about its midpoint and a shift, over a period.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Motion {
    /// The shift at the farthest phase, (dx, dy).
    #[serde(default)]
    pub offset: Point,
    /// The rotation at the farthest phase, in radians, counter-clockwise.
    #[serde(default)]
    pub rotate: f64,
    /// Frames per cycle.
    pub period: f64,
}

/// How an emitter's radiance varies: down to `low` times its own, over a period.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Flicker {
    /// The radiance factor at the farthest phase, in [0, 1].
    pub low: f64,
    /// Frames per cycle.
    pub period: f64,
}

/// The phase s(t) = (1 − cos(2πt/P))/2 of frame t for period P.
pub fn phase(t: u64, period: f64) -> f64 {
    // t mod P first, so that the angle keeps its precision for large frame numbers.
    let turns = (t as f64 % period) / period;
    0.5 * (1.0 - (std::f64::consts::TAU * turns).cos())
}

impl Motion {
    /// The segment at frame t.
    pub fn apply(&self, s: &Segment, t: u64) -> Segment {
        self.at_phase(s, phase(t, self.period))
    }

    /// The segment at phase `phase` ∈ [0, 1].
    pub fn at_phase(&self, s: &Segment, phase: f64) -> Segment {
        let m = [0.5 * (s.a[0] + s.b[0]), 0.5 * (s.a[1] + s.b[1])];
        let (sin, cos) = (self.rotate * phase).sin_cos();
        let shift = [phase * self.offset[0], phase * self.offset[1]];
        let turn = |p: Point| {
            let (x, y) = (p[0] - m[0], p[1] - m[1]);
            [
                m[0] + cos * x - sin * y + shift[0],
                m[1] + sin * x + cos * y + shift[1],
            ]
        };
        Segment::new(turn(s.a), turn(s.b))
    }

    /// The first frame near which the segment, moving so, touches `other` (None if it never
    /// does). The motion is followed through [`SWEEP_STEPS`] phases, each step's sweep taken
    /// as the quadrilateral between the segment's two places: exact for a shift (which is
    /// linear in the phase), within θ/1024 of the arc for a rotation.
    pub fn sweep_touches(&self, s: &Segment, other: &Segment) -> Option<u64> {
        let mut last = self.at_phase(s, 0.0);
        if last.touches(other) {
            return Some(0);
        }
        for k in 1..=SWEEP_STEPS {
            let phase = k as f64 / SWEEP_STEPS as f64;
            let next = self.at_phase(s, phase);
            let sides = [
                Segment::new(last.a, next.a),
                Segment::new(last.b, next.b),
                next,
            ];
            let inside = point_in_quad(other.a, [last.a, last.b, next.b, next.a]);
            if inside || sides.iter().any(|e| e.touches(other)) {
                // The frame of this phase: s(t) = phase at t = P · acos(1 − 2 phase) / 2π.
                let t = self.period * (1.0 - 2.0 * phase).clamp(-1.0, 1.0).acos()
                    / std::f64::consts::TAU;
                return Some(t.round() as u64);
            }
            last = next;
        }
        None
    }

    /// Why the motion is unusable, if it is: its period and amplitudes against the limits.
    pub fn problem(&self) -> Option<String> {
        let checks = [
            limits::MOTION_PERIOD.check(self.period).err(),
            limits::MOTION_OFFSET.check(self.offset[0].abs()).err(),
            limits::MOTION_OFFSET.check(self.offset[1].abs()).err(),
            limits::MOTION_ROTATE.check(self.rotate.abs()).err(),
        ];
        let nan = |v: f64, what: &str| v.is_nan().then(|| format!("{what} is NaN"));
        nan(self.offset[0], "motion offset dx")
            .or_else(|| nan(self.offset[1], "motion offset dy"))
            .or_else(|| nan(self.rotate, "motion rotate"))
            .or_else(|| checks.into_iter().flatten().next().map(|e| e.to_string()))
    }
}

impl Flicker {
    /// The radiance factor at frame t.
    pub fn factor(&self, t: u64) -> f64 {
        1.0 - (1.0 - self.low) * phase(t, self.period)
    }

    /// Why the flicker is unusable, if it is.
    pub fn problem(&self) -> Option<String> {
        if let Err(e) = limits::MOTION_PERIOD.check(self.period) {
            return Some(e.to_string());
        }
        if !(0.0..=1.0).contains(&self.low) {
            return Some(format!(
                "flicker low = {} is outside [0, 1] (the radiance's factor at its lowest)",
                self.low
            ));
        }
        None
    }
}

/// Phases at which a moving part's sweep is checked for passing through the receiver
/// ([`Motion::sweep_touches`]).
pub const SWEEP_STEPS: usize = 1024;

/// Frames at which a moving emitter is checked for facing the receiver: this many spread
/// evenly over one period, and frame 0.
pub const CHECKED_FRAMES: u64 = 256;

/// The frames at which a part of period `period` is checked: frame 0 and the frames nearest
/// to k · P / [`CHECKED_FRAMES`], k = 1 … [`CHECKED_FRAMES`] (every frame of a shorter
/// period).
pub fn checked_frames(period: f64) -> impl Iterator<Item = u64> {
    let step = period / CHECKED_FRAMES as f64;
    (0..=CHECKED_FRAMES).map(move |k| (k as f64 * step).round() as u64)
}

/// Whether `p` lies inside the quadrilateral `q` (its corners in order; crossing number).
fn point_in_quad(p: Point, q: [Point; 4]) -> bool {
    let mut inside = false;
    for k in 0..4 {
        let (a, b) = (q[k], q[(k + 1) % 4]);
        if (a[1] > p[1]) != (b[1] > p[1])
            && p[0] < a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0])
        {
            inside = !inside;
        }
    }
    inside
}

/// The moving parts of a scene, by their index among the scene's emitters and occluders.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Animation {
    pub emitters: Vec<MovingEmitter>,
    pub occluders: Vec<MovingOccluder>,
}

/// An emitter that moves, flickers, or both.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MovingEmitter {
    pub index: usize,
    pub motion: Option<Motion>,
    pub flicker: Option<Flicker>,
}

/// An occluder that moves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MovingOccluder {
    pub index: usize,
    pub motion: Motion,
}

impl Animation {
    /// Whether nothing moves.
    pub fn is_still(&self) -> bool {
        self.emitters.is_empty() && self.occluders.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_motion_rotates_about_the_midpoint_then_shifts() {
        let s = Segment::new([0.0, 1.0], [2.0, 1.0]);
        let m = Motion {
            offset: [0.5, -0.25],
            rotate: std::f64::consts::FRAC_PI_2,
            period: 4.0,
        };
        // Frame 0: at rest. Frame 2 (half the period): the whole rotation and shift.
        assert_eq!(m.apply(&s, 0), s);
        let half = m.apply(&s, 2);
        let close = |p: Point, q: Point| (p[0] - q[0]).abs() < 1e-12 && (p[1] - q[1]).abs() < 1e-12;
        assert!(
            close(half.a, [1.5, -0.25]) && close(half.b, [1.5, 1.75]),
            "{half:?}"
        );
        // Frame 1: phase ½; frame 4: back at rest; lengths are kept.
        assert!((phase(1, 4.0) - 0.5).abs() < 1e-15);
        assert!(close(m.apply(&s, 4).a, s.a));
        assert!((m.apply(&s, 1).length() - 2.0).abs() < 1e-12);
        // The phase of huge frame numbers keeps its precision.
        assert!(phase(4_000_000_000, 4.0).abs() < 1e-12);
    }

    #[test]
    fn flicker_and_checks() {
        let f = Flicker {
            low: 0.25,
            period: 10.0,
        };
        assert_eq!(f.factor(0), 1.0);
        assert!((f.factor(5) - 0.25).abs() < 1e-12);
        assert!(f.problem().is_none());
        assert!(Flicker { low: 1.5, ..f }.problem().is_some());
        assert!(Flicker { period: 0.0, ..f }.problem().is_some());
        let m = Motion {
            offset: [0.0, 0.0],
            rotate: 0.0,
            period: 3.0,
        };
        assert!(m.problem().is_none());
        for bad in [
            Motion { period: 0.0, ..m },
            Motion {
                period: f64::NAN,
                ..m
            },
            Motion {
                offset: [f64::NAN, 0.0],
                ..m
            },
            Motion {
                rotate: f64::INFINITY,
                ..m
            },
            Motion {
                offset: [1e9, 0.0],
                ..m
            },
        ] {
            assert!(bad.problem().is_some(), "{bad:?}");
        }
        let frames: Vec<u64> = checked_frames(3.0).collect();
        assert_eq!(frames.first(), Some(&0));
        assert_eq!(frames.last(), Some(&3));
        assert_eq!(checked_frames(1e6).last(), Some(1_000_000));
    }
}
