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
    /// blocks (a collinear overlap has zero measure); a segment apart from the ray's box
    /// (by more than 1e-9 of the coordinates) never blocks, which decides the collinear
    /// rays that rounding leaves undecided. The one rule of every shadow ray.
    #[inline]
    pub fn blocks(&self, from: Point, to: Point) -> bool {
        let e = self.direction();
        Ray::new(from, to).blocks(self.a, e, &Bounds::of_segment(self.a, e))
    }
}

/// The margin of the box tests, relative to the coordinates' size: far above the rounding
/// of the cross products (~1e-15), far below any distance between parts of a scene.
pub(crate) const MARGIN: f64 = 1e-9;

/// The largest absolute coordinate of `p`.
#[inline(always)]
fn max_abs(p: Point) -> f64 {
    p[0].abs().max(p[1].abs())
}

/// Whether x + t r (0 < t < 1) meets p + u e (0 ≤ u ≤ 1), without divisions.
#[inline]
fn crosses(x: Point, r: Point, p: Point, e: Point) -> bool {
    let den = cross(r, e);
    let w = sub(p, x);
    let tn = cross(w, e);
    let un = cross(w, r);
    if den > 0.0 {
        tn > 0.0 && tn < den && un >= 0.0 && un <= den
    } else if den < 0.0 {
        tn < 0.0 && tn > den && un <= 0.0 && un >= den
    } else {
        false
    }
}

/// An axis-aligned box and the size of the coordinates inside it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bounds {
    pub(crate) lo: Point,
    pub(crate) hi: Point,
    /// Of a segment: the sum of its end points' largest coordinates; of a node: the
    /// largest of its segments'.
    pub(crate) scale: f64,
}

impl Bounds {
    pub(crate) const EMPTY: Bounds = Bounds {
        lo: [f64::INFINITY; 2],
        hi: [f64::NEG_INFINITY; 2],
        scale: 0.0,
    };

    pub(crate) fn of(p: Point, q: Point) -> Bounds {
        Bounds {
            lo: [p[0].min(q[0]), p[1].min(q[1])],
            hi: [p[0].max(q[0]), p[1].max(q[1])],
            scale: max_abs(p) + max_abs(q),
        }
    }

    /// The box of the segment p + u e, u ∈ [0, 1], as the crossing test sees it.
    pub(crate) fn of_segment(p: Point, e: Point) -> Bounds {
        Bounds::of(p, [p[0] + e[0], p[1] + e[1]])
    }

    pub(crate) fn union(self, o: Bounds) -> Bounds {
        Bounds {
            lo: [self.lo[0].min(o.lo[0]), self.lo[1].min(o.lo[1])],
            hi: [self.hi[0].max(o.hi[0]), self.hi[1].max(o.hi[1])],
            scale: self.scale.max(o.scale),
        }
    }

    /// Whether this box and the box `lo`–`hi`, each grown by `tol`, overlap.
    #[inline(always)]
    pub(crate) fn meets_box(&self, lo: Point, hi: Point, tol: f64) -> bool {
        lo[0] <= self.hi[0] + tol
            && self.lo[0] <= hi[0] + tol
            && lo[1] <= self.hi[1] + tol
            && self.lo[1] <= hi[1] + tol
    }

    /// The box's centre and half sizes, for [`Extent::reaches_side`].
    pub(crate) fn extent(&self) -> Extent {
        Extent {
            c: [
                0.5 * (self.lo[0] + self.hi[0]),
                0.5 * (self.lo[1] + self.hi[1]),
            ],
            h: [
                0.5 * (self.hi[0] - self.lo[0]),
                0.5 * (self.hi[1] - self.lo[1]),
            ],
        }
    }
}

/// A box as its centre `c` and half sizes `h` (computed once per node of a tree).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Extent {
    c: Point,
    h: Point,
}

impl Extent {
    /// How far the box reaches, across the line of direction `d`, from its centre (in
    /// units of |d|).
    #[inline(always)]
    fn reach(&self, d: Point) -> f64 {
        d[1].abs() * self.h[0] + d[0].abs() * self.h[1]
    }

    /// Whether the box may reach the inner side of the line through `p` with direction
    /// `d` (`side` = +1: where cross(d, · − p) ≥ 0; −1: ≤ 0), to within `tol` of the
    /// coordinates.
    #[inline(always)]
    pub(crate) fn reaches_side(&self, p: Point, d: Point, side: f64, tol: f64) -> bool {
        side * cross(d, sub(self.c, p)) + self.reach(d) + tol * (d[0].abs() + d[1].abs()) >= 0.0
    }

    /// Whether the box may reach the line through `p` with direction `d`, to within `tol`
    /// (both sides' [`Extent::reaches_side`] at once).
    #[inline(always)]
    pub(crate) fn reaches_line(&self, p: Point, d: Point, tol: f64) -> bool {
        cross(d, sub(self.c, p)).abs() <= self.reach(d) + tol * (d[0].abs() + d[1].abs())
    }
}

/// A shadow ray x → y and its box.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Ray {
    x: Point,
    r: Point,
    bounds: Bounds,
}

impl Ray {
    pub(crate) fn new(x: Point, y: Point) -> Ray {
        Ray {
            x,
            r: sub(y, x),
            bounds: Bounds::of(x, y),
        }
    }

    /// The margin for a box whose coordinates are of size `scale`.
    #[inline(always)]
    pub(crate) fn tol(&self, scale: f64) -> f64 {
        MARGIN * (self.bounds.scale + scale)
    }

    /// Whether the occluder p + u e (u ∈ [0, 1], of box `b`) blocks the ray: the one rule of
    /// every shadow ray, whether tested alone ([`Segment::blocks`]), in a loop or through
    /// the occluders' tree. Its tie rules:
    /// - the crossing test of [`crosses`]: the ray's own end points never count (an
    ///   occluder that merely touches x or y does not block), the occluder's end points do
    ///   (a ray through an occluder's end point is blocked), an occluder parallel to the ray
    ///   never blocks (a collinear overlap has zero measure);
    /// - and the occluder's box meets the ray's, each grown by [`MARGIN`] times the sum of
    ///   the four end points' largest coordinates. This decides only the rays that rounding
    ///   leaves undecided: a ray collinear with an occluder to within rounding but apart
    ///   from it along the line, which the rounded cross products of [`crosses`] may call
    ///   crossed or not at random.
    #[inline(always)]
    pub(crate) fn blocks(&self, p: Point, e: Point, b: &Bounds) -> bool {
        b.meets_box(self.bounds.lo, self.bounds.hi, self.tol(b.scale))
            && crosses(self.x, self.r, p, e)
    }

    /// The tree's test: whether the box `b` (of extent `e`) may hold an occluder that
    /// blocks the ray.
    #[inline(always)]
    pub(crate) fn may_meet(&self, b: &Bounds, e: &Extent) -> bool {
        let tol = self.tol(b.scale);
        b.meets_box(self.bounds.lo, self.bounds.hi, tol) && e.reaches_line(self.x, self.r, tol)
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
