//! Wrap objects and the wrapping of muscle paths over them, as OpenSim 4.6 computes them.
//!
//! * [`cylinder`]: `WrapCylinder::wrapLine`; [`sphere`]: `WrapSphere::wrapLine`;
//!   [`ellipsoid`]: `WrapEllipsoid::wrapLine` with the PathWrap's method; [`torus`]:
//!   `WrapTorus::wrapLine` (a cylinder on the centre circle's point nearest the segment,
//!   found by [`lmdif1`], OpenSim's MINPACK `lmdif`);
//! * [`path`]: `GeometryPath::applyWrapObjects` — every PathWrap of a path in turn, each
//!   trying every segment of its range and keeping the mandatory wrap or the one that
//!   lengthens the path least, with up to 8 passes over the PathWraps while the path length
//!   changes by 0.5 mm or more.

pub(crate) mod cylinder;
pub(crate) mod ellipsoid;
pub(crate) mod lmdif1;
pub(crate) mod path;
pub(crate) mod sphere;
pub(crate) mod torus;

use crate::spatial::{Transform, Vec3};
use cylinder::Cylinder;
use ellipsoid::Ellipsoid;
use sphere::Sphere;
use torus::Torus;

/// `SimmMacros`' `ROUNDOFF_ERROR` (of `EQUAL_WITHIN_ERROR`).
pub(crate) const ROUNDOFF_ERROR: f64 = 2e-13;

/// `PathWrap::WrapMethod`: how an ellipsoid finds the side the path passes (the other
/// surfaces ignore it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) enum Method {
    /// `hybrid` (OpenSim's default, and what `Unassigned` means).
    #[default]
    Hybrid,
    /// `midpoint`.
    Midpoint,
    /// `axial`.
    Axial,
}

impl Method {
    /// Parses OpenSim's method names (`hybrid`, `Hybrid`, `HYBRID`, … and `Unassigned`).
    pub(crate) fn parse(text: &str) -> Option<Method> {
        match text.trim() {
            "hybrid" | "Hybrid" | "HYBRID" | "Unassigned" => Some(Method::Hybrid),
            "midpoint" | "Midpoint" | "MIDPOINT" => Some(Method::Midpoint),
            "axial" | "Axial" | "AXIAL" => Some(Method::Axial),
            _ => None,
        }
    }
}

/// `WrapObject::WrapAction`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Action {
    /// The segment does not touch the object.
    NoWrap,
    /// An end point lies inside the object: no wrap.
    InsideRadius,
    /// The segment wraps; the wrap that lengthens the path least is kept.
    Wrapped,
    /// The segment passes through the object: this wrap is kept.
    Mandatory,
}

/// The tangent points (in the frame given to the surface) and the length on the surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Wrapped {
    /// Where the path meets the surface.
    pub r1: Vec3,
    /// Where it leaves it.
    pub r2: Vec3,
    /// The length along the surface between them, m.
    pub length: f64,
}

/// The shape of a wrap object that Impulso computes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Surface {
    /// `WrapCylinder`.
    Cylinder(Cylinder),
    /// `WrapSphere`.
    Sphere(Sphere),
    /// `WrapEllipsoid`.
    Ellipsoid(Ellipsoid),
    /// `WrapTorus`.
    Torus(Torus),
}

/// A wrap object ready for evaluation.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct CompiledWrapObject {
    /// Model index of its body.
    pub body: usize,
    /// `X_BW`: the object's frame in its body (`xyz_body_rotation`, `translation`).
    pub frame: Transform,
    /// Its shape.
    pub surface: Surface,
    /// `quadrant`: `(axis, sign)` of a constrained object, `None` for `all`.
    pub quadrant: Option<(usize, i8)>,
    /// `active`: an inactive object never wraps.
    pub active: bool,
}

impl CompiledWrapObject {
    /// `WrapObject::wrapPathSegment`: wraps the segment `p1 → p2` (ground) with the object's
    /// frame at `x_gw` in ground by the PathWrap's `method`; the tangent points are returned
    /// in ground.
    pub(crate) fn wrap_segment(
        &self,
        x_gw: &Transform,
        p1: &Vec3,
        p2: &Vec3,
        single: bool,
        method: Method,
    ) -> (Action, Option<Wrapped>) {
        let rt = x_gw.r.transpose();
        let local = |p: &Vec3| rt * (p - x_gw.p);
        let (q1, q2) = (local(p1), local(p2));
        let (action, wrapped) = match &self.surface {
            Surface::Cylinder(c) => c.wrap_line(&q1, &q2, self.quadrant, single),
            Surface::Sphere(s) => s.wrap_line(&q1, &q2, self.quadrant),
            Surface::Ellipsoid(e) => e.wrap_line(&q1, &q2, self.quadrant, method),
            Surface::Torus(t) => t.wrap_line(&q1, &q2, self.quadrant, single),
        };
        let wrapped = wrapped.map(|w| Wrapped {
            r1: x_gw.apply(&w.r1),
            r2: x_gw.apply(&w.r2),
            length: w.length,
        });
        (action, wrapped)
    }
}

/// `SimmMacros`' `DSIGN`: 1 for `a ≥ 0`, else −1.
pub(crate) fn dsign(a: f64) -> i8 {
    if a >= 0.0 { 1 } else { -1 }
}

/// The tangent-point pair OpenSim's cylinder and sphere take without a quadrant: of
/// `(r1[i], r2[j])` the one whose directions `u1[i]`, `u2[j]` (unit, from the axis or centre)
/// have the largest dot product, in OpenSim's order of comparisons.
pub(crate) fn closest_pair(
    r1: [Vec3; 2],
    r2: [Vec3; 2],
    u1: [Vec3; 2],
    u2: [Vec3; 2],
) -> (Vec3, Vec3) {
    let dot1 = u1[0].dot(&u2[0]);
    let dot2 = u1[0].dot(&u2[1]);
    let dot3 = u1[1].dot(&u2[0]);
    let dot4 = u1[1].dot(&u2[1]);
    if dot1 > dot2 && dot1 > dot3 && dot1 > dot4 {
        (r1[0], r2[0])
    } else if dot2 > dot3 && dot2 > dot4 {
        (r1[0], r2[1])
    } else if dot3 > dot4 {
        (r1[1], r2[0])
    } else {
        (r1[1], r2[1])
    }
}

/// Where the segment `p2 + l·(p1 − p2)`, `l ∈ (0, 1)`, crosses the surface of the ellipsoid of
/// semi-axes `a` centred at the origin (a sphere: all three equal), as the sphere and the
/// ellipsoid of OpenSim solve it: `(l₁, l₂)` with `l₁ ≥ l₂`, `None` when the line misses or
/// either crossing lies outside the segment.
pub(crate) fn segment_crossings(p1: &Vec3, p2: &Vec3, a: &Vec3) -> Option<(f64, f64)> {
    let f1 = (p1 - p2).component_div(a);
    let f2 = p2.component_div(a);
    let aa = f1.dot(&f1);
    let bb = 2.0 * f1.dot(&f2);
    let cc = f2.dot(&f2) - 1.0;
    let disc = bb * bb - 4.0 * aa * cc;
    if disc < 0.0 {
        return None;
    }
    let l1 = (-bb + disc.sqrt()) / (2.0 * aa);
    let l2 = (-bb - disc.sqrt()) / (2.0 * aa);
    let inside = |l: f64| 0.0 < l && l < 1.0;
    (inside(l1) && inside(l2)).then_some((l1, l2))
}

/// Parses OpenSim's `quadrant` (`all`, `x`, `+x`, `-x`, … in either case).
pub(crate) fn parse_quadrant(text: &str) -> Option<Option<(usize, i8)>> {
    let t = text.trim();
    if t.eq_ignore_ascii_case("all") || t == "Unassigned" {
        return Some(None);
    }
    let (sign, axis) = match t.strip_prefix('-') {
        Some(rest) => (-1, rest),
        None => (1, t.strip_prefix('+').unwrap_or(t)),
    };
    let axis = match axis {
        "x" | "X" => 0,
        "y" | "Y" => 1,
        "z" | "Z" => 2,
        _ => return None,
    };
    Some(Some((axis, sign)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadrants_read_as_opensim_reads_them() {
        assert_eq!(parse_quadrant("all"), Some(None));
        assert_eq!(parse_quadrant("-x"), Some(Some((0, -1))));
        assert_eq!(parse_quadrant("+Y"), Some(Some((1, 1))));
        assert_eq!(parse_quadrant("z"), Some(Some((2, 1))));
        assert_eq!(parse_quadrant("w"), None);
    }
}
