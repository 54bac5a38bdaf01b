//! Flatland geometry: segments, the 2D geometry term and segment–segment visibility.

use serde::{Deserialize, Serialize};

/// A point or vector of the plane.
pub type Point = [f64; 2];

/// The receiver's unit normal: the floor faces up (+y).
pub const RECEIVER_NORMAL: Point = [0.0, 1.0];

#[inline(always)]
pub(crate) fn sub(a: Point, b: Point) -> Point {
    [a[0] - b[0], a[1] - b[1]]
}

#[inline(always)]
pub(crate) fn dot(a: Point, b: Point) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// The z component of the 3D cross product of two plane vectors.
#[inline]
pub(crate) fn cross(a: Point, b: Point) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// A straight segment from `a` to `b`.
///
/// As an emitter it emits to the right of the direction a → b (its [`Segment::normal`]
/// side): a ceiling light listed left to right faces down.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    /// First endpoint.
    pub a: Point,
    /// Second endpoint.
    pub b: Point,
}

impl Segment {
    /// The segment from `a` to `b`.
    pub const fn new(a: Point, b: Point) -> Segment {
        Segment { a, b }
    }

    /// The direction vector b − a.
    #[inline]
    pub fn direction(&self) -> Point {
        sub(self.b, self.a)
    }

    /// Euclidean length |b − a|.
    pub fn length(&self) -> f64 {
        let d = self.direction();
        d[0].hypot(d[1])
    }

    /// The point a + t (b − a).
    #[inline]
    pub fn point(&self, t: f64) -> Point {
        let d = self.direction();
        [self.a[0] + t * d[0], self.a[1] + t * d[1]]
    }

    /// The unit normal on the right of a → b, (d_y, −d_x)/|d| (NaN for a zero-length
    /// segment).
    pub fn normal(&self) -> Point {
        let d = self.direction();
        let l = self.length();
        [d[1] / l, -d[0] / l]
    }

    /// Whether the two closed segments have a point in common (touching counts, a collinear
    /// overlap too).
    pub fn touches(&self, other: &Segment) -> bool {
        let side = |p: Point, q: Point, r: Point| cross(sub(q, p), sub(r, p));
        let on = |p: Point, q: Point, r: Point| {
            r[0] >= p[0].min(q[0])
                && r[0] <= p[0].max(q[0])
                && r[1] >= p[1].min(q[1])
                && r[1] <= p[1].max(q[1])
        };
        let (a, b, c, d) = (self.a, self.b, other.a, other.b);
        let (d1, d2) = (side(c, d, a), side(c, d, b));
        let (d3, d4) = (side(a, b, c), side(a, b, d));
        if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
            && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
        {
            return true;
        }
        (d1 == 0.0 && on(c, d, a))
            || (d2 == 0.0 && on(c, d, b))
            || (d3 == 0.0 && on(a, b, c))
            || (d4 == 0.0 && on(a, b, d))
    }

    /// Whether the segment from `from` to `to` crosses this one. The ray's endpoints
    /// themselves never count as crossings (so a segment that merely touches `from` or `to`
    /// does not block), the segment's own endpoints do; a segment parallel to the ray never
    /// blocks (a collinear overlap has zero measure). The one rule of every shadow ray
    /// (see [`super::occluders`]).
    #[inline]
    pub fn blocks(&self, from: Point, to: Point) -> bool {
        super::occluders::segment_blocks(self, from, to)
    }
}

/// The 2D geometry term G = cos θ_x cos θ_y / |x − y| between a point `x` with unit normal
/// `nx` and a point `y` with unit normal `ny`; each cosine is clamped at 0, so G = 0 when
/// either point faces away from the other (and when x = y).
#[inline(always)]
pub fn geometry(x: Point, nx: Point, y: Point, ny: Point) -> f64 {
    let d = sub(y, x);
    let r2 = dot(d, d);
    let cx = dot(nx, d);
    let cy = -dot(ny, d);
    if !(r2 > 0.0) || cx <= 0.0 || cy <= 0.0 {
        return 0.0;
    }
    // cos θ_x = cx / r, cos θ_y = cy / r, divided by r once more.
    cx * cy / (r2 * r2.sqrt())
}

#[cfg(test)]
mod tests {
    use super::super::occluders::Occluders;
    use super::*;

    #[test]
    fn geometry_term_values() {
        let down = [0.0, -1.0];
        let x = [0.5, 0.0];
        assert_eq!(geometry(x, RECEIVER_NORMAL, [0.5, 1.0], down), 1.0);
        assert_eq!(geometry(x, RECEIVER_NORMAL, [0.5, 2.0], down), 0.5);
        let g = geometry(x, RECEIVER_NORMAL, [1.5, 1.0], down);
        assert!((g - 0.5 / 2f64.sqrt()).abs() < 1e-15, "{g}");
        // One-sided at both ends.
        assert_eq!(geometry(x, RECEIVER_NORMAL, [0.5, 1.0], [0.0, 1.0]), 0.0);
        assert_eq!(geometry(x, RECEIVER_NORMAL, [0.5, -1.0], [0.0, 1.0]), 0.0);
        assert_eq!(geometry(x, RECEIVER_NORMAL, x, down), 0.0);
    }

    #[test]
    fn normal_is_on_the_right() {
        let ceiling = Segment::new([0.2, 1.0], [0.4, 1.0]);
        assert_eq!(ceiling.normal(), [0.0, -1.0]);
        assert_eq!(Segment::new([0.0, 0.0], [0.0, 2.0]).normal(), [1.0, 0.0]);
        assert!((ceiling.length() - 0.2).abs() < 1e-15);
        let m = ceiling.point(0.5);
        assert!((m[0] - 0.3).abs() < 1e-15 && m[1] == 1.0);
    }

    #[test]
    fn blockers() {
        let wall = Segment::new([0.4, 0.5], [0.6, 0.5]);
        let x = [0.5, 0.0];
        assert!(wall.blocks(x, [0.5, 1.0]));
        assert!(wall.blocks([0.5, 1.0], x));
        assert!(!wall.blocks(x, [2.0, 1.0]));
        // Stops short of the wall / starts beyond it.
        assert!(!wall.blocks(x, [0.5, 0.4]));
        assert!(!wall.blocks([0.5, 0.6], [0.5, 1.0]));
        // The wall's endpoint counts; touching the ray's endpoint does not.
        assert!(wall.blocks([0.4, 0.0], [0.4, 1.0]));
        assert!(!wall.blocks([0.5, 0.0], [0.5, 0.5]));
        // Parallel.
        assert!(!wall.blocks([0.0, 0.5], [1.0, 0.5]));
        // Closed segments touching, crossing, overlapping, apart.
        let floor = Segment::new([0.0, 0.0], [1.0, 0.0]);
        assert!(Segment::new([0.5, -1.0], [0.5, 1.0]).touches(&floor));
        assert!(Segment::new([1.0, 0.0], [2.0, 3.0]).touches(&floor));
        assert!(Segment::new([0.2, 0.0], [3.0, 0.0]).touches(&floor));
        assert!(!Segment::new([0.5, 0.1], [0.7, 1.0]).touches(&floor));
        assert!(!Segment::new([1.1, -1.0], [1.1, 1.0]).touches(&floor));
        let occ = Occluders::new(&[Segment::new([5.0, 5.0], [6.0, 5.0]), wall]);
        assert_eq!(occ.visible(x, [0.5, 1.0]), (false, 2));
        assert_eq!(occ.visible(x, [2.0, 1.0]), (true, 2));
    }
}
