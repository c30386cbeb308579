//! `GeometryPath::applyWrapObjects` and `calcLengthAfterPathComputation` of OpenSim 4.6 (read
//! from `OpenSim/Simulation/Model/GeometryPath.cpp`; written anew).
//!
//! The current path starts as the active path points. Then, for each PathWrap in turn (in
//! the path's order, the first two swapped after the first pass when the first did not wrap
//! and the second found a point inside its object):
//! 1. its two tangent points are taken out of the path;
//! 2. its range (`range`, 1-based, −1 for the first/last point) is narrowed to the first and
//!    last *active* path points within it (none: wrapping stops for the whole path, as in
//!    OpenSim);
//! 3. every segment of the current path between them (except one running between two
//!    tangent points of the same object) is wrapped: the first mandatory wrap is kept,
//!    otherwise the wrap with the smallest length change `|p₁r₁| + arc + |r₂p₂| − |p₁p₂|`;
//! 4. the kept wrap's tangent points are inserted in the path after the segment's start.
//!
//! With one PathWrap this runs once; with more, up to 8 passes, stopping when the path length
//! changes by less than 0.5 mm between passes (a segment whose end points are bitwise those of
//! an earlier pass's segment is not wrapped again: its wrap is reused). The length is the sum
//! of the straight segments plus, between the two tangent points of one object, its arc
//! length.
//!
//! One behaviour of OpenSim's is kept on purpose: a tangent point's position *in ground* is
//! cached (`Point::getLocationInGround`, a Position-stage cache variable) the first time it is
//! read at a pose, and moving the point later (`PathWrapPoint::setLocation`, when a later pass
//! wraps the object again) does not refresh it. So with several PathWraps the straight
//! segments of the length, the length changes that pick the best wrap and the directions of
//! the unit tension use each tangent point where it was first read, while the wrap
//! computations and the points where the tension is applied use where it is now. With one
//! PathWrap both are the same.

use super::{Action, CompiledWrapObject, Method, Wrapped};
use crate::spatial::{Transform, Vec3};

/// Passes over the PathWraps of a path with more than one.
const MAX_PASSES: usize = 8;
/// The length change between passes below which they stop, m.
const PASS_TOLERANCE: f64 = 0.0005;

/// An element of the current path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Element {
    /// Path point `j` (index into the path's points).
    Point(usize),
    /// The first (`false`) or second (`true`) tangent point of PathWrap `w`.
    Tangent(usize, bool),
}

/// A PathWrap of a path, resolved.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PreparedWrap {
    /// Index of its object in the evaluator's objects.
    pub object: usize,
    /// First and last path point (0-based, inclusive) of its range.
    pub range: [usize; 2],
    /// Its `method` (read by ellipsoids).
    pub method: Method,
}

/// Per-frame storage of a path's wrapping, sized once.
#[derive(Debug, Clone, Default)]
pub(crate) struct WrapScratch {
    /// The current path.
    pub current: Vec<Element>,
    /// Per PathWrap: its tangent points in ground and arc length when in the path.
    pub tangents: Vec<Wrapped>,
    /// Per PathWrap: its tangent points in ground where first read at this pose (OpenSim's
    /// cached `getLocationInGround`).
    pub cached: Vec<[Option<Vec3>; 2]>,
    result: Vec<Action>,
    order: Vec<usize>,
    /// The segments wrapped so far at this pose: a later pass meets most of them again, with
    /// the same end points (only those next to another object's tangent points change).
    wrapped: Vec<SegmentWrap>,
}

/// One wrap of a segment by a PathWrap, kept for the later passes of a pose.
#[derive(Debug, Clone, Copy)]
struct SegmentWrap {
    wrap: usize,
    ends: [Vec3; 2],
    action: Action,
    wrapped: Option<Wrapped>,
}

/// Bitwise equality of two points: the memo returns a wrap only for the very same input.
fn same(a: &Vec3, b: &Vec3) -> bool {
    a.iter()
        .zip(b.iter())
        .all(|(x, y)| x.to_bits() == y.to_bits())
}

impl WrapScratch {
    /// Storage for paths of up to `points` points and `wraps` PathWraps.
    pub fn with_capacity(points: usize, wraps: usize) -> Self {
        let zero = Vec3::zeros();
        WrapScratch {
            current: Vec::with_capacity(points + 2 * wraps),
            tangents: vec![
                Wrapped {
                    r1: zero,
                    r2: zero,
                    length: 0.0
                };
                wraps
            ],
            cached: vec![[None; 2]; wraps],
            result: vec![Action::NoWrap; wraps],
            order: Vec::with_capacity(wraps),
            wrapped: Vec::with_capacity(MAX_PASSES * wraps * (points + 2 * wraps)),
        }
    }

    /// The wrap of `p1 → p2` by PathWrap `w` at this pose, computed once.
    fn wrap_segment(
        &mut self,
        w: usize,
        p1: Vec3,
        p2: Vec3,
        compute: impl FnOnce() -> (Action, Option<Wrapped>),
    ) -> (Action, Option<Wrapped>) {
        if let Some(known) = self
            .wrapped
            .iter()
            .find(|k| k.wrap == w && same(&k.ends[0], &p1) && same(&k.ends[1], &p2))
        {
            return (known.action, known.wrapped);
        }
        let (action, wrapped) = compute();
        self.wrapped.push(SegmentWrap {
            wrap: w,
            ends: [p1, p2],
            action,
            wrapped,
        });
        (action, wrapped)
    }
}

/// What the wrapping of one path reads.
pub(crate) struct PathGeometry<'a> {
    /// Ground positions of the path points (meaningful where active).
    pub positions: &'a [Vec3],
    /// Whether each path point is active.
    pub active: &'a [bool],
    /// The path's PathWraps.
    pub wraps: &'a [PreparedWrap],
    /// The evaluator's wrap objects and their frames in ground.
    pub objects: &'a [CompiledWrapObject],
    /// `X_GW` of each object.
    pub placed: &'a [Transform],
}

impl PathGeometry<'_> {
    /// Where the element is now (ground).
    pub fn fresh(&self, s: &WrapScratch, e: Element) -> Vec3 {
        match e {
            Element::Point(j) => self.positions[j],
            Element::Tangent(w, false) => s.tangents[w].r1,
            Element::Tangent(w, true) => s.tangents[w].r2,
        }
    }

    /// Where OpenSim reads the element in ground: a tangent point where it was first read at
    /// this pose.
    pub fn ground(&self, s: &mut WrapScratch, e: Element) -> Vec3 {
        match e {
            Element::Point(j) => self.positions[j],
            Element::Tangent(w, second) => {
                let now = self.fresh(s, e);
                *s.cached[w][usize::from(second)].get_or_insert(now)
            }
        }
    }

    /// The wrap object of a tangent point.
    fn object_of(&self, e: Element) -> Option<usize> {
        match e {
            Element::Point(_) => None,
            Element::Tangent(w, _) => Some(self.wraps[w].object),
        }
    }

    /// True for a segment that runs over an object's surface (between two tangent points of
    /// one object).
    pub fn on_surface(&self, a: Element, b: Element) -> bool {
        matches!((self.object_of(a), self.object_of(b)), (Some(x), Some(y)) if x == y)
    }

    /// The path length of `s.current` (`calcLengthAfterPathComputation`; it reads every
    /// element in ground).
    pub fn length(&self, s: &mut WrapScratch) -> f64 {
        let mut length = 0.0;
        let Some(&first) = s.current.first() else {
            return 0.0;
        };
        let mut a = first;
        let mut pa = self.ground(s, a);
        for k in 1..s.current.len() {
            let b = s.current[k];
            let pb = self.ground(s, b);
            if self.on_surface(a, b) {
                if let Element::Tangent(w, true) = b {
                    length += s.tangents[w].length;
                }
            } else {
                length += (pa - pb).norm();
            }
            (a, pa) = (b, pb);
        }
        length
    }

    fn remove(s: &mut WrapScratch, w: usize) {
        if let Some(k) = s
            .current
            .iter()
            .position(|&e| e == Element::Tangent(w, false))
        {
            s.current.remove(k);
            s.current.remove(k);
        }
    }

    /// Wraps the path: `s.current` must hold the active points in order.
    pub fn apply(&self, s: &mut WrapScratch) {
        let n = self.wraps.len();
        if n == 0 {
            return;
        }
        s.order.clear();
        s.order.extend(0..n);
        s.cached.fill([None; 2]);
        s.wrapped.clear();
        let passes = if n < 2 { 1 } else { MAX_PASSES };
        let mut last_length = f64::INFINITY;
        for pass in 0..passes {
            for i in 0..n {
                if !self.wrap_one(s, i) {
                    return;
                }
            }
            if passes == 1 {
                break;
            }
            let length = self.length(s);
            if (length - last_length).abs() < PASS_TOLERANCE {
                break;
            }
            last_length = length;
            if pass == 0
                && n > 1
                && s.result[0] == Action::NoWrap
                && s.result[1] == Action::InsideRadius
            {
                s.order.swap(0, 1);
                Self::remove(s, 0);
            }
        }
    }

    /// One PathWrap (the `i`-th in the current order); false when its range has no active
    /// point (OpenSim then stops wrapping the path).
    fn wrap_one(&self, s: &mut WrapScratch, i: usize) -> bool {
        s.result[i] = Action::NoWrap;
        let w = s.order[i];
        let wrap = &self.wraps[w];
        let object = &self.objects[wrap.object];
        Self::remove(s, w);
        if !object.active {
            return true;
        }
        let [from, to] = wrap.range;
        let Some(first) = (from..=to).find(|&j| self.active[j]) else {
            return false;
        };
        let Some(last) = (from..=to).rev().find(|&j| self.active[j]) else {
            return false;
        };
        let find = |j| s.current.iter().position(|&e| e == Element::Point(j));
        let (Some(start), Some(end)) = (find(first), find(last)) else {
            return false;
        };
        let single = self.wraps.len() == 1;
        let x_gw = &self.placed[wrap.object];
        let mut best: Option<(usize, Wrapped)> = None;
        let mut min_change = f64::INFINITY;
        for k in start..end {
            let (a, b) = (s.current[k], s.current[k + 1]);
            if self.on_surface(a, b) {
                continue;
            }
            let (p1, p2) = (self.fresh(s, a), self.fresh(s, b));
            let compute = || object.wrap_segment(x_gw, &p1, &p2, single, wrap.method);
            // One PathWrap: one pass, no segment wrapped twice.
            let (action, wrapped) = if single {
                compute()
            } else {
                s.wrap_segment(w, p1, p2, compute)
            };
            s.result[i] = action;
            match (action, wrapped) {
                (Action::Mandatory, Some(wrapped)) => {
                    best = Some((k + 1, wrapped));
                    break;
                }
                (Action::Wrapped, Some(wrapped)) => {
                    let (g1, g2) = (self.ground(s, a), self.ground(s, b));
                    let change =
                        (g1 - wrapped.r1).norm() + wrapped.length + (g2 - wrapped.r2).norm()
                            - (g1 - g2).norm();
                    if change < min_change {
                        best = Some((k + 1, wrapped));
                        min_change = change;
                    }
                }
                _ => {}
            }
        }
        if let Some((at, wrapped)) = best {
            s.tangents[w] = wrapped;
            s.current.insert(at, Element::Tangent(w, false));
            s.current.insert(at + 1, Element::Tangent(w, true));
        }
        true
    }
}
