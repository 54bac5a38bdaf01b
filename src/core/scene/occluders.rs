//! The occluders laid out for shadow rays and shadow queries: a bounding-volume hierarchy
//! over the segments, built once per geometry in O(K log K) for K occluders, so that a
//! shadow ray tests O(log K) segments instead of all of them.
//!
//! Whether an occluder blocks a ray is decided by one predicate, [`Ray::blocks`] (its tie
//! rules are there), the same in the tree and in the brute-force loop
//! ([`Occluders::visible_brute`], kept as the tree's independent check in the tests). The tree prunes a
//! node only when its box is apart from the ray by more than the same kind of margin (on
//! the axes, exactly as the predicate's box test: a node's box contains its segments' boxes
//! and its margin is at least theirs) or its box lies off the ray's line by more than the
//! margin (any occluder the crossing test accepts lies on the ray's line to within
//! rounding, about 1e-15 of the coordinates, far inside the margin). So the tree's answer
//! is the brute force's on every ray, bit for bit: grazing rays and rays through end points
//! included (the property tests in this file check it on random scenes).

use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};

use super::geometry::{Bounds, Extent, MARGIN, Point, Ray, Segment, cross, sub};

/// Whether the tree is bypassed (see [`set_brute_force`]).
static BRUTE_FORCE: AtomicBool = AtomicBool::new(false);

/// For `ris-lab bench --no-tree` only: with `on`, every shadow ray of the process tests
/// every occluder and the exact reference tests every occluder for every emitter, as before
/// the tree (the same answers, at the old cost), so one build measures both.
pub fn set_brute_force(on: bool) {
    BRUTE_FORCE.store(on, Ordering::Relaxed);
}

/// Whether [`set_brute_force`] is on.
pub(crate) fn brute_force() -> bool {
    BRUTE_FORCE.load(Ordering::Relaxed)
}

/// Segments per leaf at most.
const LEAF: usize = 4;

/// One occluder: its segment, first end point and direction, and box.
#[derive(Debug, Clone, Copy)]
struct Item {
    segment: Segment,
    p: Point,
    e: Point,
    bounds: Bounds,
}

impl Item {
    fn of(s: &Segment) -> Item {
        let e = s.direction();
        Item {
            segment: *s,
            p: s.a,
            e,
            bounds: Bounds::of_segment(s.a, e),
        }
    }
}

/// A node of the tree: its box, and either its segments (`count` > 0: items
/// `first .. first + count`) or its children (`count` = 0: the next node and node `first`).
#[derive(Debug, Clone, Copy)]
struct Node {
    bounds: Bounds,
    extent: Extent,
    first: u32,
    count: u32,
}

/// The occluders of a scene in a bounding-volume hierarchy.
#[derive(Debug, Clone, Default)]
pub(crate) struct Occluders {
    /// In the tree's order.
    items: Vec<Item>,
    /// Depth first, the root first (none without occluders).
    nodes: Vec<Node>,
}

/// Deep enough for any tree of up to 2³² items: the median split halves each level.
const STACK: usize = 64;

impl Occluders {
    /// The tree over `occluders`, in O(K log K).
    pub(crate) fn new(occluders: &[Segment]) -> Occluders {
        let mut items: Vec<Item> = occluders.iter().map(Item::of).collect();
        let mut nodes = Vec::with_capacity(2 * items.len() / LEAF + 1);
        if !items.is_empty() {
            build(&mut items, 0, &mut nodes);
        }
        Occluders { items, nodes }
    }

    /// The one blocking predicate ([`Ray::blocks`]).
    #[inline(always)]
    fn blocks(ray: &Ray, item: &Item) -> bool {
        ray.blocks(item.p, item.e, &item.bounds)
    }

    /// Whether the open segment x → y is unblocked, and how many occluders were tested
    /// (testing stops at the first blocker).
    #[inline]
    pub(crate) fn visible(&self, x: Point, y: Point) -> (bool, u64) {
        if brute_force() {
            return self.visible_brute(x, y);
        }
        let ray = Ray::new(x, y);
        let mut tests = 0u64;
        let blocked = self.walk(
            |n| ray.may_meet(&n.bounds, &n.extent),
            |items| {
                for item in items {
                    tests += 1;
                    if Self::blocks(&ray, item) {
                        return ControlFlow::Break(());
                    }
                }
                ControlFlow::Continue(())
            },
        );
        (blocked.is_none(), tests)
    }

    /// Walks the tree depth first, into every node `may_meet` lets in, calling `leaf` with
    /// the items of each leaf reached, until one breaks (its value; None when none does).
    /// The one walk of the tree: shadow rays and the reference's triangles differ only in
    /// the test and the leaf's action (monomorphised, so the hot loop stays as written).
    #[inline]
    fn walk<B>(
        &self,
        may_meet: impl Fn(&Node) -> bool,
        mut leaf: impl FnMut(&[Item]) -> ControlFlow<B>,
    ) -> Option<B> {
        if self.nodes.is_empty() {
            return None;
        }
        let mut stack = [0u32; STACK];
        let mut top = 0usize;
        let mut node = 0usize;
        loop {
            let n = &self.nodes[node];
            if may_meet(n) {
                if n.count > 0 {
                    let items = &self.items[n.first as usize..(n.first + n.count) as usize];
                    if let ControlFlow::Break(b) = leaf(items) {
                        return Some(b);
                    }
                } else {
                    stack[top] = n.first;
                    top += 1;
                    node += 1;
                    continue;
                }
            }
            if top == 0 {
                return None;
            }
            top -= 1;
            node = stack[top] as usize;
        }
    }

    /// [`Occluders::visible`] by testing every occluder, in the tree's order (the tree's
    /// check in the tests, and the old cost with [`set_brute_force`]).
    pub(crate) fn visible_brute(&self, x: Point, y: Point) -> (bool, u64) {
        let ray = Ray::new(x, y);
        for (i, item) in self.items.iter().enumerate() {
            if Self::blocks(&ray, item) {
                return (false, i as u64 + 1);
            }
        }
        (true, self.items.len() as u64)
    }

    /// Calls `f` with every occluder that may meet the closed triangle x, a, b (every one
    /// that meets it, to within the margin, and the others of the tree's leaves that may),
    /// each once.
    pub(crate) fn near_triangle(&self, x: Point, a: Point, b: Point, mut f: impl FnMut(&Segment)) {
        let tri = Bounds::of(x, a).union(Bounds::of(a, b));
        // The triangle's inner side of each edge (none when it is flat: the box test alone).
        let area = cross(sub(a, x), sub(b, x));
        let side = if area > 0.0 {
            1.0
        } else if area < 0.0 {
            -1.0
        } else {
            0.0
        };
        let edges = [(x, sub(a, x)), (a, sub(b, a)), (b, sub(x, b))];
        let may_meet = |n: &Node| {
            let tol = MARGIN * (tri.scale + n.bounds.scale);
            n.bounds.meets_box(tri.lo, tri.hi, tol)
                && (side == 0.0
                    || edges
                        .iter()
                        .all(|&(p, d)| n.extent.reaches_side(p, d, side, tol)))
        };
        // Every segment of a leaf the triangle may meet (the caller's test is exact and
        // about as cheap as another box test).
        self.walk::<()>(may_meet, |items| {
            for item in items {
                f(&item.segment);
            }
            ControlFlow::Continue(())
        });
    }
}

/// Builds the subtree over `items` (which start at item `offset`) at the end of `nodes`:
/// a leaf of at most [`LEAF`] items, or a split at the median of the box centres along the
/// wider side of their spread (O(n) per level, so O(n log n) in all).
fn build(items: &mut [Item], offset: usize, nodes: &mut Vec<Node>) {
    let bounds = items.iter().fold(Bounds::EMPTY, |b, i| b.union(i.bounds));
    let at = nodes.len();
    nodes.push(Node {
        bounds,
        extent: bounds.extent(),
        first: offset as u32,
        count: items.len() as u32,
    });
    if items.len() <= LEAF {
        return;
    }
    let centre = |i: &Item, k: usize| i.bounds.lo[k] + i.bounds.hi[k];
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for i in items.iter() {
        for k in 0..2 {
            lo[k] = lo[k].min(centre(i, k));
            hi[k] = hi[k].max(centre(i, k));
        }
    }
    let k = usize::from(hi[1] - lo[1] > hi[0] - lo[0]);
    let mid = items.len() / 2;
    items.select_nth_unstable_by(mid, |p, q| centre(p, k).total_cmp(&centre(q, k)));
    let (left, right) = items.split_at_mut(mid);
    build(left, offset, nodes);
    let right_at = nodes.len();
    build(right, offset + mid, nodes);
    nodes[at].first = right_at as u32;
    nodes[at].count = 0;
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn segment(v: [f64; 4]) -> Segment {
        Segment::new([v[0], v[1]], [v[2], v[3]])
    }

    /// A point on segment `s`'s line at parameter `t` (0, 1: its end points).
    fn along(s: &Segment, t: f64) -> Point {
        s.point(t)
    }

    /// Rays of every kind against `segs`: random, through end points (and stopping on
    /// them), starting on an occluder, grazing (along an occluder's line, and barely
    /// missing or barely touching an end point).
    fn rays(segs: &[Segment], seeds: &[(f64, f64, f64, f64)]) -> Vec<(Point, Point)> {
        let mut out = Vec::new();
        for (i, &(a, b, c, d)) in seeds.iter().enumerate() {
            let x = [a, b];
            out.push((x, [c, d]));
            if segs.is_empty() {
                continue;
            }
            let s = &segs[i % segs.len()];
            let o = &segs[(i * 7 + 3) % segs.len()];
            for end in [s.a, s.b] {
                // Through the end point, and stopping on it.
                out.push((
                    x,
                    [x[0] + 2.0 * (end[0] - x[0]), x[1] + 2.0 * (end[1] - x[1])],
                ));
                out.push((x, end));
                out.push((end, x));
                // Barely past it on either side.
                for eps in [1e-12, -1e-12, 1e-15] {
                    let y = [end[0] + eps, end[1] - eps];
                    out.push((x, [x[0] + 3.0 * (y[0] - x[0]), x[1] + 3.0 * (y[1] - x[1])]));
                }
            }
            // Along the occluder's own line: overlapping it, beyond it, from inside it.
            out.push((along(s, -0.5), along(s, 1.5)));
            out.push((along(s, 1.5), along(s, 3.0)));
            out.push((along(s, 0.25), along(s, 0.75)));
            out.push((along(s, c.fract().abs()), [c, d]));
            // From one occluder's end point to another's.
            out.push((s.a, o.b));
            out.push((s.b, o.a));
            // Nearly parallel to an occluder, just beside it.
            let n = s.normal();
            let off = 1e-13 * (1.0 + a.abs());
            let p = along(s, -0.2);
            let q = along(s, 1.2);
            out.push(([p[0] + off * n[0], p[1] + off * n[1]], q));
        }
        out
    }

    fn check(segs: &[Segment], seeds: &[(f64, f64, f64, f64)]) -> Result<(), TestCaseError> {
        let occ = Occluders::new(segs);
        for (x, y) in rays(segs, seeds) {
            let (tree, tested) = occ.visible(x, y);
            let (brute, _) = occ.visible_brute(x, y);
            prop_assert_eq!(tree, brute, "ray {:?} → {:?}", x, y);
            prop_assert!(tested <= segs.len() as u64);
            // The one rule is also every segment's own (Segment::blocks).
            let any = segs.iter().any(|s| s.blocks(x, y));
            prop_assert_eq!(!any, brute, "ray {:?} → {:?}", x, y);
        }
        Ok(())
    }

    fn coord() -> impl Strategy<Value = f64> {
        prop_oneof![
            -2.0..2.0f64,
            // Shared values make collinear, axis-parallel and touching parts.
            prop::sample::select(vec![-1.0, -0.5, 0.0, 0.25, 0.5, 1.0]),
            -1e6..1e6f64,
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// The tree and the brute force give the same answer on every ray.
        #[test]
        fn tree_matches_brute_force(
            segs in prop::collection::vec(prop::array::uniform4(coord()), 0..60),
            seeds in prop::collection::vec((coord(), coord(), coord(), coord()), 1..12),
        ) {
            let segs: Vec<Segment> = segs.into_iter().map(segment).collect();
            check(&segs, &seeds)?;
        }

        /// A louvre like the shipped scenes' (many slats in rows, many rays from the
        /// floor), where the tree prunes most of them.
        #[test]
        fn tree_matches_brute_force_on_louvres(
            shift in 0.0..0.07f64,
            seeds in prop::collection::vec((0.0..1.0f64, Just(0.0), -3.0..4.0f64, 0.9..1.2f64), 1..40),
        ) {
            let mut segs = Vec::new();
            for l in 0..4 {
                for i in 0..200 {
                    let cx = -3.0 + 7.0 * (i as f64 + 0.5 + l as f64 / 4.0) / 200.0 + shift;
                    let cy = 0.6 + 0.08 * l as f64;
                    segs.push(Segment::new([cx - 0.002, cy - 0.003464], [cx + 0.002, cy + 0.003464]));
                }
            }
            check(&segs, &seeds)?;
            let occ = Occluders::new(&segs);
            let tested: u64 = seeds.iter().map(|&(a, _, c, d)| occ.visible([a, 0.0], [c, d]).1).sum();
            prop_assert!(tested < seeds.len() as u64 * 100, "{} tests", tested);
        }

        /// Every occluder whose shadow on the emitter is not empty is among those
        /// `near_triangle` offers.
        #[test]
        fn near_triangle_offers_every_occluder_in_the_triangle(
            segs in prop::collection::vec(prop::array::uniform4(coord()), 0..60),
            tri in prop::array::uniform6(coord()),
        ) {
            let segs: Vec<Segment> = segs.into_iter().map(segment).collect();
            let occ = Occluders::new(&segs);
            let (x, a, b) = ([tri[0], tri[1]], [tri[2], tri[3]], [tri[4], tri[5]]);
            let mut offered = Vec::new();
            occ.near_triangle(x, a, b, |s| offered.push(*s));
            for s in &segs {
                // A ray from x to a point of a–b that s blocks means s meets the triangle.
                let hit = (0..=64).any(|k| {
                    let t = k as f64 / 64.0;
                    s.blocks(x, [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])])
                });
                if hit {
                    prop_assert!(offered.contains(s), "{:?} not offered", s);
                }
            }
        }
    }

    #[test]
    fn empty_and_single() {
        let none = Occluders::new(&[]);
        assert_eq!(none.visible([0.0, 0.0], [1.0, 1.0]), (true, 0));
        let wall = Segment::new([0.4, 0.5], [0.6, 0.5]);
        let one = Occluders::new(&[wall]);
        assert_eq!(one.visible([0.5, 0.0], [0.5, 1.0]), (false, 1));
        // Through the wall's end point: blocked; touching the ray's end point: not.
        assert!(!one.visible([0.4, 0.0], [0.4, 1.0]).0);
        assert!(one.visible([0.5, 0.0], [0.5, 0.5]).0);
        // Along the wall's line, overlapping it or beyond it: parallel never blocks.
        assert!(one.visible([0.0, 0.5], [1.0, 0.5]).0);
        assert!(one.visible([0.7, 0.5], [1.0, 0.5]).0);
    }
}
