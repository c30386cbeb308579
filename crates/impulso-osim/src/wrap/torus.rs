//! `WrapTorus::wrapLine` as OpenSim 4.6 computes it (read from
//! `OpenSim/Simulation/Wrap/WrapTorus.cpp`; written anew).
//!
//! In the torus's frame (centre at the origin, the centre circle of radius `outer` in the
//! plane z = 0):
//! 1. `findClosestPoint`: the point of the segment's line nearest the centre circle, found by
//!    [`lmdif1`] (OpenSim's `Lmdif.cpp`) on the derivative of the squared distance from
//!    `p₁ + u·n` to the circle (`calcCircleResids`), from `u = 0` at each end point in turn;
//!    of the two points, with a `quadrant` the one on the active side (both: the nearer; none:
//!    no wrap), without one the nearer; then its projection on the circle, `c`;
//! 2. a `WrapCylinder` of the *inner* radius and length 10 000 m is placed at `c` with axes
//!    x = −c/|c|, y = (0, 0, −1), z = x × y (its axis the circle's tangent), and the segment is
//!    wrapped over it with quadrant `+x` (towards the torus's centre). OpenSim builds that
//!    cylinder without finalising it, so its quadrant is WrapObject's default, `_wrapAxis =
//!    0`, `_wrapSign = 1`: `+x` too;
//! 3. the tangent points come back to the torus frame.
//!
//! OpenSim returns `wrapped` whatever the cylinder did, mandatory wraps and misses included:
//! kept here (a torus's wrap is never `mandatory` nor `insideRadius`). When the cylinder did
//! not wrap, OpenSim's result has no surface points and is never inserted in the path, but its
//! tangent points are the *previous* pose's (PathWrap state) and still enter the length
//! change that picks the best segment, where they can displace a real wrap of another
//! segment of the same range. Impulso keeps no such state: such a result is no candidate. The
//! two agree whenever a torus's range has one segment (two path points, or one wrap per
//! range), as in the reference model.

use super::cylinder::{Cylinder, normalize_or_zero};
use super::lmdif1::{Settings, lmdif1};
use super::{Action, Wrapped, dsign};
use crate::spatial::{Mat3, Vec3};

/// `CYL_LENGTH`: the length of the cylinder put on the circle, m.
const CYLINDER_LENGTH: f64 = 10000.0;

/// A torus of OpenSim's `WrapTorus`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Torus {
    /// `inner_radius`: the tube's radius, m (> 0).
    pub inner: f64,
    /// `outer_radius`: the centre circle's radius, m (> `inner`).
    pub outer: f64,
}

/// `calcCircleResids`: d/du of the squared distance from `p1 + u·n` (`n` the unit vector
/// towards `p2`) to the circle of `radius` about the z axis, in OpenSim's order of operations.
pub(super) fn circle_residual(p1: &Vec3, p2: &Vec3, radius: f64, u: f64) -> f64 {
    let d = p2 - p1;
    let mag = (d.x * d.x + d.y * d.y + d.z * d.z).sqrt();
    let (nx, ny, nz) = (d.x / mag, d.y / mag, d.z / mag);
    let c2 = 2.0 * (p1.x * nx + p1.y * ny + p1.z * nz);
    let c3 = p1.x * nx + p1.y * ny;
    let c4 = nx * nx + ny * ny;
    let c5 = p1.x * p1.x + p1.y * p1.y;
    c2 + 2.0 * u
        - 2.0 * radius * (2.0 * c4 * u + 2.0 * c3) / (u * u * c4 + 2.0 * c3 * u + c5).sqrt()
}

/// One pass of `findClosestPoint`: the point of the line from `p1` towards `p2` nearest the
/// circle, and its distance to it.
fn closest_from(p1: &Vec3, p2: &Vec3, radius: f64) -> (Vec3, f64) {
    let u = lmdif1(
        |u| circle_residual(p1, p2, radius, u),
        0.0,
        &Settings::OPENSIM_TORUS,
    )
    .x;
    let d = p2 - p1;
    let mag = (d.x * d.x + d.y * d.y + d.z * d.z).sqrt();
    let n = Vec3::new(d.x / mag, d.y / mag, d.z / mag);
    let a = Vec3::new(p1.x + u * n.x, p1.y + u * n.y, p1.z + u * n.z);
    let planar = a.x * a.x + a.y * a.y;
    let distance = (planar + a.z * a.z + radius * radius - 2.0 * radius * planar.sqrt()).sqrt();
    (a, distance)
}

impl Torus {
    /// `findClosestPoint`: the point of the centre circle nearest the segment's line, `None`
    /// when neither pass's point lies on the active side of a constrained torus.
    fn closest_point(&self, p1: &Vec3, p2: &Vec3, quadrant: Option<(usize, i8)>) -> Option<Vec3> {
        let radius = self.outer;
        let (a1, distance1) = closest_from(p1, p2, radius);
        let (a2, distance2) = closest_from(p2, p1, radius);
        let nearer = if distance1 < distance2 { a1 } else { a2 };
        let a = match quadrant {
            None => nearer,
            Some((axis, sign)) => match (dsign(a1[axis]) == sign, dsign(a2[axis]) == sign) {
                (true, true) => nearer,
                (true, false) => a1,
                (false, true) => a2,
                (false, false) => return None,
            },
        };
        let mag = (a.x * a.x + a.y * a.y).sqrt();
        Some(Vec3::new(a.x * radius / mag, a.y * radius / mag, 0.0))
    }

    /// Wraps the segment `p1 → p2` (torus frame). `single`: the path has only this PathWrap.
    pub(super) fn wrap_line(
        &self,
        p1: &Vec3,
        p2: &Vec3,
        quadrant: Option<(usize, i8)>,
        single: bool,
    ) -> (Action, Option<Wrapped>) {
        let Some(c) = self.closest_point(p1, p2, quadrant) else {
            return (Action::NoWrap, None);
        };
        let x = normalize_or_zero(&(-c)).0;
        let y = Vec3::new(0.0, 0.0, -1.0);
        let z = x.cross(&y);
        // Rows: the cylinder's axes in the torus frame; `rotation · v` is `v` in the cylinder.
        let rotation = Mat3::from_rows(&[x.transpose(), y.transpose(), z.transpose()]);
        let origin = rotation * (-c);
        let to_cylinder = |p: &Vec3| rotation * p + origin;
        let cylinder = Cylinder {
            radius: self.inner,
            length: CYLINDER_LENGTH,
        };
        let (_, wrapped) =
            cylinder.wrap_line(&to_cylinder(p1), &to_cylinder(p2), Some((0, 1)), single);
        let back = |r: &Vec3| rotation.transpose() * (r - origin);
        let wrapped = wrapped.map(|w| Wrapped {
            r1: back(&w.r1),
            r2: back(&w.r2),
            length: w.length,
        });
        (Action::Wrapped, wrapped)
    }
}
