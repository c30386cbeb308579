//! `WrapCylinder::wrapLine` and its spiral path, as OpenSim 4.6 computes them (read from
//! `OpenSim/Simulation/Wrap/WrapCylinder.cpp` and `WrapMath.cpp`; written anew).
//!
//! Everything is in the cylinder's frame: axis z through the origin, the cylinder spanning
//! `z ∈ [−length/2, length/2]`. The steps, with OpenSim's own approximations kept:
//! 1. either end point closer than the radius to the *infinite* axis: `insideRadius`;
//! 2. the segment's closest approach to the axis segment `z ∈ [−l/2, l/2]`: when it passes
//!    within the radius (and between the ends of the path segment) the wrap is mandatory;
//!    otherwise an unconstrained cylinder does not wrap, a constrained one (`quadrant`) wraps
//!    only when the end points lie on opposite sides and the closest point is off the active
//!    side;
//! 3. the tangent-line candidates from each end point in its plane normal to the axis, chosen
//!    by quadrant (or by the smallest angle between them), and whether the wrap is "long" (the
//!    far side);
//! 4. the tangent points slid along the axis to the plane through both end points and the
//!    *apex* (the point of the surface under the point of the segment at the ratio of the end
//!    points' distances to the axis);
//! 5. no wrap when both tangent points lie beyond the cylinder's `length`;
//! 6. the helix between the tangent points: `√((r·θ)² + Δz²)`. With more than one PathWrap on
//!    the path (not `singleWrap`), the tangent points are first refined (up to 100 times) until
//!    the lines to the end points are tangent to the helix within 0.1°, probing the helix at
//!    its first and last 2 mm samples. A refinement step moves the tangent points only along
//!    the axis, so what does not depend on their heights is computed once per wrap (per
//!    number of samples), not at every step as OpenSim does: the same numbers, within
//!    rounding.

use super::{Action, ROUNDOFF_ERROR, Wrapped, closest_pair, dsign};
use crate::spatial::Vec3;

/// The cosine of OpenSim's `TANGENCY_THRESHOLD`, 0.1° (a unit test checks it).
const COS_TANGENCY_THRESHOLD: f64 = 0.999_998_476_913_287_7;
/// `MAX_ITERATIONS` of the tangent refinement.
const MAX_ITERATIONS: usize = 100;
/// `WrapMath`'s `LINE_EPSILON`.
const LINE_EPSILON: f64 = 1e-5;
/// The helix sampling step OpenSim uses for display and refinement, m.
const SEGMENT: f64 = 0.002;

/// The axis direction OpenSim's WrapCylinder uses (its axis point is (0, 0, −1)).
const DN: Vec3 = Vec3::new(0.0, 0.0, 1.0);

/// `WrapMath::NormalizeOrZero`: the unit vector and the norm (zero below machine epsilon).
pub(super) fn normalize_or_zero(v: &Vec3) -> (Vec3, f64) {
    let mag = v.norm();
    if mag >= f64::EPSILON {
        (v * (1.0 / mag), mag)
    } else {
        (Vec3::zeros(), mag)
    }
}

/// `WrapMath::GetClosestPointOnLineToPoint` (`line` need not be a unit vector).
pub(super) fn closest_on_line(point: &Vec3, line_point: &Vec3, line: &Vec3) -> Vec3 {
    let (v1, mag) = normalize_or_zero(&(point - line_point));
    let (v2, _) = normalize_or_zero(line);
    let t = v1.dot(&v2) * mag;
    line_point + v2 * t
}

/// `GetClosestPointOnLineToPoint(point, P0, DN)`: the point's foot on the axis, written for
/// the axis (OpenSim's normalisations round it to within an ulp or two of this).
fn axis_foot(point: &Vec3) -> Vec3 {
    Vec3::new(0.0, 0.0, point.z)
}

/// `CalcDistanceSquaredPointToLine(point, P0, DN)`, written for the axis.
fn distance_squared_to_axis(point: &Vec3) -> f64 {
    point.x * point.x + point.y * point.y
}

/// `WrapMath::IntersectLines`: the closest points of lines p1→p2 and p3→p4 with their
/// parameters along each segment (`None` when parallel).
pub(super) fn intersect_lines(
    p1: &Vec3,
    p2: &Vec3,
    p3: &Vec3,
    p4: &Vec3,
) -> Option<(Vec3, f64, Vec3, f64)> {
    let (vec1, mag1) = normalize_or_zero(&(p2 - p1));
    let (vec2, mag2) = normalize_or_zero(&(p4 - p3));
    let cross = vec1.cross(&vec2);
    let denom = cross.norm_squared();
    if denom.abs() <= ROUNDOFF_ERROR {
        return None;
    }
    let d = p3 - p1;
    let det = |row1: &Vec3| {
        nalgebra::Matrix3::new(
            d.x, d.y, d.z, row1.x, row1.y, row1.z, cross.x, cross.y, cross.z,
        )
        .determinant()
    };
    let t = det(&vec1) / denom;
    let s = det(&vec2) / denom;
    Some((p1 + vec1 * s, s / mag1, p3 + vec2 * t, t / mag2))
}

/// `WrapMath::IntersectLineSegPlane` with the plane `n·x + d = 0`.
fn intersect_segment_plane(p1: &Vec3, p2: &Vec3, normal: &Vec3, d: f64) -> Option<Vec3> {
    let v = p2 - p1;
    let dot = v.dot(normal);
    if dot.abs() < LINE_EPSILON {
        return None;
    }
    let t = (-d - normal.dot(p1)) / dot;
    if !(-LINE_EPSILON..=1.0 + LINE_EPSILON).contains(&t) {
        return None;
    }
    Some(p1 + v * t)
}

/// The two tangent-point candidates from `point` (in the plane normal to the axis through
/// `point`), the point's foot on the axis and its distance to the axis.
fn tangent_candidates(point: &Vec3, radius: f64) -> ([Vec3; 2], Vec3, f64) {
    let foot = axis_foot(point);
    let (vv, dist_axis) = normalize_or_zero(&(point - foot));
    let sin_theta = radius / dist_axis;
    let along = radius * sin_theta;
    let pp = foot + vv * along;
    let across = (radius * radius - along * along).sqrt();
    let uu = DN.cross(&vv);
    ([pp + uu * across, pp - uu * across], foot, dist_axis)
}

fn angle_between(a: &Vec3, b: &Vec3) -> f64 {
    (a.dot(b) / (a.norm() * b.norm())).acos()
}

/// A cylinder of OpenSim's `WrapCylinder`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Cylinder {
    /// Radius, m (> 0).
    pub radius: f64,
    /// Length along the axis, m (≥ 0).
    pub length: f64,
}

impl Cylinder {
    /// Wraps the segment `p1 → p2` (cylinder frame). `quadrant`: `(axis, sign)` of a
    /// constrained cylinder, `None` for `all`. `single`: the path has only this PathWrap.
    pub(super) fn wrap_line(
        &self,
        p1: &Vec3,
        p2: &Vec3,
        quadrant: Option<(usize, i8)>,
        single: bool,
    ) -> (Action, Option<Wrapped>) {
        let radius = self.radius;
        let r_squared = radius * radius;
        if distance_squared_to_axis(p1) < r_squared || distance_squared_to_axis(p2) < r_squared {
            return (Action::InsideRadius, None);
        }
        let half = 0.5 * self.length;
        let near = intersect_lines(
            p1,
            p2,
            &Vec3::new(0.0, 0.0, -half),
            &Vec3::new(0.0, 0.0, half),
        );
        let intersects = near.is_some_and(|(near12, t12, near00, _)| {
            (near12 - near00).norm_squared() < r_squared && t12 > 0.0 && t12 < 1.0
        });
        let mut action = Action::Wrapped;
        if quadrant.is_none() {
            if intersects {
                action = Action::Mandatory;
            } else {
                return (Action::NoWrap, None);
            }
        }
        let ([r1a, r1b], p11, p11_dist) = tangent_candidates(p1, radius);
        let ([r2a, r2b], p22, p22_dist) = tangent_candidates(p2, radius);
        let (mut r1, mut r2);
        let mut far_side = false;
        let mut long_wrap = false;
        if let Some((axis, sign)) = quadrant {
            let on = |v: &Vec3| dsign(v[axis]) == sign;
            if on(p1) || on(p2) {
                if intersects {
                    action = Action::Mandatory;
                } else {
                    // With parallel lines OpenSim reads an unset point here; Impulso takes the
                    // case as "not off the active side": no wrap.
                    let near_off = near.is_some_and(|(near12, ..)| !on(&near12));
                    if dsign(p1[axis]) != dsign(p2[axis]) && near_off {
                        action = Action::Wrapped;
                    } else {
                        return (Action::NoWrap, None);
                    }
                }
            }
            let alpha = angle_between(&(r1a - p11), &(r2b - p22));
            let beta = angle_between(&(r1b - p11), &(r2a - p22));
            let ab = alpha > beta;
            // (r1, r2, far side) of OpenSim's four cases.
            let choice = if on(&r1a) && on(&r1b) {
                if on(&r2a) {
                    (r1b, r2a, !ab)
                } else {
                    (r1a, r2b, ab)
                }
            } else if on(&r1a) {
                (r1a, r2b, ab)
            } else if on(&r1b) || on(&r2a) {
                // r1a is off; r1b on, or both off and r2a on.
                (r1b, r2a, !ab)
            } else if on(&r2b) {
                (r1a, r2b, ab)
            } else if ab {
                (r1a, r2b, true)
            } else {
                (r1b, r2a, true)
            };
            (r1, r2, far_side) = choice;
            let sum_musc = (r1 - p1) + (r2 - p2);
            let sum_r = (r1 - p11) + (r2 - p22);
            long_wrap = sum_r.dot(&sum_musc) < 0.0;
        } else {
            let unit = |v: Vec3| normalize_or_zero(&v).0;
            let (u1a, u1b) = (unit(r1a - p11), unit(r1b - p11));
            let (u2a, u2b) = (unit(r2a - p22), unit(r2b - p22));
            (r1, r2) = closest_pair([r1a, r1b], [r2a, r2b], [u1a, u1b], [u2a, u2b]);
        }
        // The apex: on the surface under the point of the segment at the ratio of the end
        // points' distances to the axis, on the near (or far) side.
        let t = p11_dist / (p11_dist + p22_dist);
        let mpt = p1 + (p2 - p1) * t;
        let axispt = axis_foot(&mpt);
        let l1 = normalize_or_zero(&(p1 - axispt)).0;
        let l2 = normalize_or_zero(&(p2 - axispt)).0;
        let plane_normal = l1.cross(&l2).normalize();
        let vert1 = normalize_or_zero(&DN.cross(&plane_normal)).0;
        let vert2 = normalize_or_zero(&plane_normal.cross(&DN)).0;
        let apex1 = axispt + vert1 * radius;
        let apex2 = axispt + vert2 * radius;
        let first_nearer = (mpt - apex1).norm_squared() < (mpt - apex2).norm_squared();
        let apex = if first_nearer != far_side {
            apex1
        } else {
            apex2
        };
        // Slide r1, r2 along the axis to the plane through p1, p2 and the apex.
        let uu = normalize_or_zero(&(p1 - apex)).0;
        let vv = normalize_or_zero(&(p2 - apex)).0;
        let normal = uu.cross(&vv).normalize();
        let d = -p1.dot(&normal);
        let slide =
            |r: &Vec3| intersect_segment_plane(&(r - DN * 10.0), &(r + DN * 10.0), &normal, d);
        if let Some(r1p) = slide(&r1) {
            // OpenSim passes the point p22 as the line's direction here.
            let foot = closest_on_line(&r1p, &p11, &p22);
            if (foot - p22).norm_squared() < (p11 - p22).norm_squared() {
                r1 = r1p;
            }
        }
        if let Some(r2p) = slide(&r2) {
            let foot = closest_on_line(&r2p, &p11, &p22);
            if (foot - p11).norm_squared() < (p22 - p11).norm_squared() {
                r2 = r2p;
            }
        }
        let beyond = |r: &Vec3| r.z < -half || r.z > half;
        if beyond(&r1) && beyond(&r2) {
            return (Action::NoWrap, None);
        }
        let length = self.spiral(p1, p2, long_wrap, single, &mut r1, &mut r2);
        (action, Some(Wrapped { r1, r2, length }))
    }

    /// `_make_spiral_path`: the helix length between `r1` and `r2`, after refining them when
    /// the path has several PathWraps.
    ///
    /// The refinement moves the tangent points only along the axis (see
    /// [`adjust_tangent_point`]), so the angle between them about the axis, and with it the
    /// helix's rotations for a given number of 2 mm samples, are computed once, not at every
    /// step as OpenSim does; only the axial lengths change between steps.
    fn spiral(
        &self,
        p1: &Vec3,
        p2: &Vec3,
        long_wrap: bool,
        single: bool,
        r1: &mut Vec3,
        r2: &mut Vec3,
    ) -> f64 {
        // The tangent points from their feet on the axis, (x, y, 0).
        let mut theta = (r1.x * r2.y - r1.y * r2.x).atan2(r1.x * r2.x + r1.y * r2.y);
        if long_wrap {
            theta = 2.0 * std::f64::consts::PI - theta;
        }
        let x = self.radius * theta;
        let sense = if long_wrap { -1.0 } else { 1.0 };
        // For the current number of samples: the helix's first and last samples about the
        // axis (`Rotation(sense·t·θ, z)·r1`, x and y) and the two ends' refinement steps.
        let mut samples: Option<(i64, f64, EndStep, EndStep)> = None;
        let mut iterations = 0;
        loop {
            let axial = r2.z - r1.z;
            let length = (x * x + axial * axial).sqrt();
            let n = ((length / SEGMENT) as i64).max(1);
            if single || n < 2 || iterations >= MAX_ITERATIONS {
                return length;
            }
            let (t, first, last) = match samples {
                Some((k, t, first, last)) if k == n => (t, first, last),
                _ => {
                    let t = 1.0 / n as f64;
                    let rotate = |angle: f64| {
                        let (s, c) = angle.sin_cos();
                        [r1.x * c - r1.y * s, r1.x * s + r1.y * c]
                    };
                    let first = EndStep::new(p1, r1, rotate(sense * t * theta));
                    let last = EndStep::new(p2, r2, rotate(sense * (1.0 - t) * theta));
                    samples = Some((n, t, first, last));
                    (t, first, last)
                }
            };
            let adjusted1 = first.adjust(p1, r1, r1.z + t * axial);
            // OpenSim's helix reads the already adjusted r1 here.
            let adjusted2 = last.adjust(p2, r2, r1.z + (1.0 - t) * axial);
            if !(adjusted1 || adjusted2) {
                return length;
            }
            iterations += 1;
        }
    }
}

/// One end's step of the refinement (path point `p`, tangent point `r`, helix sample `w`)
/// with what does not change while only the heights `r.z`, `w.z` do: the horizontal parts of
/// `r − p`, `w − r` and `w − p`.
#[derive(Debug, Clone, Copy)]
struct EndStep {
    /// x and y of the helix sample.
    w: [f64; 2],
    /// `|(r − p)ₓᵧ|²`, `|(w − r)ₓᵧ|²` and the root of their product.
    pr: f64,
    rw: f64,
    sines: f64,
    /// `|(w − p)ₓᵧ|²` and where along `p → w` the line comes closest to the axis-parallel
    /// line through `r` (as a fraction of `w − p`).
    horizontal: f64,
    along: f64,
}

impl EndStep {
    fn new(p: &Vec3, r: &Vec3, w: [f64; 2]) -> Self {
        let (prx, pry) = (r.x - p.x, r.y - p.y);
        let (rwx, rwy) = (w[0] - r.x, w[1] - r.y);
        let (dx, dy) = (w[0] - p.x, w[1] - p.y);
        let pr = prx * prx + pry * pry;
        let rw = rwx * rwx + rwy * rwy;
        let horizontal = dx * dx + dy * dy;
        EndStep {
            w,
            pr,
            rw,
            sines: (pr * rw).sqrt(),
            horizontal,
            along: (prx * dx + pry * dy) / horizontal,
        }
    }

    /// [`adjust_tangent_point`] with the sample at height `wz`, from the heights alone: with
    /// `a = cos α`, `b = cos ω`, `a·b + √((1 − a²)(1 − b²)) ≥ cos 0.1°` multiplied through by
    /// `|r − p|·|w − r|`. Degenerate steps (a point within machine epsilon of the next) take
    /// the general function.
    fn adjust(&self, p: &Vec3, r: &mut Vec3, wz: f64) -> bool {
        let (prz, rwz) = (r.z - p.z, wz - r.z);
        let pr = self.pr + prz * prz;
        let rw = self.rw + rwz * rwz;
        let tiny = f64::EPSILON * f64::EPSILON;
        if pr < tiny || rw < tiny {
            return adjust_tangent_point(p, r, &Vec3::new(self.w[0], self.w[1], wz));
        }
        if prz * rwz + self.sines >= COS_TANGENCY_THRESHOLD * (pr * rw).sqrt() {
            return false;
        }
        let dz = wz - p.z;
        if self.horizontal <= ROUNDOFF_ERROR * (self.horizontal + dz * dz)
            || dz.abs() < f64::EPSILON
        {
            return false;
        }
        let z = p.z + self.along * dz;
        r.z += (z - r.z) * 1.5;
        true
    }
}

/// `_adjust_tangent_point`: when the line `p → r` and the helix leaving `r` towards `w` make
/// angles with the axis that differ by more than 0.1°, moves `r` 1.5 times towards where the
/// line `p → w` meets the axis-parallel line through `r`.
///
/// Written for that line: the closest point of `p → w` to it (OpenSim's `IntersectLines`
/// with the line's two points `GetClosestPointOnLineToPoint` gives) lies on it, so `r` moves
/// only along the axis; and the angles are compared by their cosines (`|α − ω| ≤ 0.1°` ⇔
/// `cos(α − ω) ≥ cos 0.1°`), without their arc cosines.
fn adjust_tangent_point(p: &Vec3, r: &mut Vec3, w: &Vec3) -> bool {
    let cos_alpha = normalize_or_zero(&(*r - p)).0.z;
    let cos_omega = normalize_or_zero(&(w - *r)).0.z;
    // Beyond ±1 by rounding, OpenSim's arc cosine is NaN and its comparison stops.
    if !(cos_alpha.abs() <= 1.0 && cos_omega.abs() <= 1.0) {
        return false;
    }
    let sines = ((1.0 - cos_alpha * cos_alpha) * (1.0 - cos_omega * cos_omega)).sqrt();
    if cos_alpha * cos_omega + sines >= COS_TANGENCY_THRESHOLD {
        return false;
    }
    let d = w - p;
    let horizontal = d.x * d.x + d.y * d.y;
    // Parallel lines (`IntersectLines`' |v₁ × v₂|² ≤ ROUNDOFF_ERROR with unit directions), or
    // `p` and `w` at one height (a line of no length through r): OpenSim reads an unset point;
    // Impulso leaves r where it is.
    if horizontal <= ROUNDOFF_ERROR * d.norm_squared() || d.z.abs() < f64::EPSILON {
        return false;
    }
    let s = ((r.x - p.x) * d.x + (r.y - p.y) * d.y) / horizontal;
    let z = p.z + s * d.z;
    r.z += (z - r.z) * 1.5;
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `TANGENCY_THRESHOLD`: 0.1° in radians.
    const TANGENCY_THRESHOLD: f64 = 0.1 * std::f64::consts::PI / 180.0;

    #[test]
    fn the_cosine_of_the_tangency_threshold_is_its_cosine() {
        assert_eq!(COS_TANGENCY_THRESHOLD, TANGENCY_THRESHOLD.cos());
    }
}
