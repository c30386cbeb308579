//! `WrapSphere::wrapLine` as OpenSim 4.6 computes it (read from
//! `OpenSim/Simulation/Wrap/WrapSphere.cpp`; written anew).
//!
//! In the sphere's frame (centre at the origin): an end point inside the sphere, or a segment
//! whose line misses it or meets it outside the segment, does not wrap. The tangent points
//! from each end point lie in the plane through both end points and the centre, at the angle
//! `asin(r/|p|)` from the line to the centre; of the four pairs the one with the smallest
//! angle between them is kept, or, with a `quadrant`, the pair on the active side (possibly
//! the far way round, mandatory when the segment passes through the sphere). The length is the
//! great-circle arc `r·θ`; OpenSim's far-side arc is `−r(2π − θ)` (a *negative* length, kept as
//! OpenSim has it).

use super::cylinder::{closest_on_line, normalize_or_zero};
use super::{Action, Wrapped, closest_pair, dsign, segment_crossings};
use crate::spatial::Vec3;

/// A sphere of OpenSim's `WrapSphere`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Sphere {
    /// Radius, m (> 0).
    pub radius: f64,
}

/// The two tangent points from `p` in the plane of normal `n` (unit) through the centre.
fn tangents(p: &Vec3, n: &Vec3, radius: f64) -> [Vec3; 2] {
    let y = normalize_or_zero(&(-p)).0;
    let z = n.cross(&y);
    let distance = p.norm();
    let a = (radius / distance).asin();
    // OpenSim: the second column of [n y z]·Rx(±a)ᵀ, times |p|·cos a.
    let along = distance * a.cos();
    let column = |angle: f64| {
        let (s, c) = angle.sin_cos();
        y * c - z * s
    };
    [p + column(a) * along, p + column(-a) * along]
}

impl Sphere {
    /// Wraps the segment `p1 → p2` (sphere frame).
    pub(super) fn wrap_line(
        &self,
        p1: &Vec3,
        p2: &Vec3,
        quadrant: Option<(usize, i8)>,
    ) -> (Action, Option<Wrapped>) {
        let radius = self.radius;
        if p1.norm() < radius || p2.norm() < radius {
            return (Action::InsideRadius, None);
        }
        if segment_crossings(p1, p2, &Vec3::repeat(radius)).is_none() {
            return (Action::NoWrap, None);
        }
        let ri = p1 - p2;
        let p1p2 = normalize_or_zero(&ri).0;
        let np2 = normalize_or_zero(p2).0;
        let hp2 = p1p2.cross(&np2);
        if hp2.norm() < 1e-5 {
            // The segment runs through the centre: OpenSim reuses the previous pose's tangent
            // points (state Impulso does not keep); no wrap.
            return (Action::NoWrap, None);
        }
        let n = normalize_or_zero(&hp2).0;
        let [r1a, r1b] = tangents(p1, &n, radius);
        let [r2a, r2b] = tangents(p2, &n, radius);
        let unit = |v: &Vec3| normalize_or_zero(v).0;
        let (u1a, u1b, u2a, u2b) = (unit(&r1a), unit(&r1b), unit(&r2a), unit(&r2b));
        let (mut r1, mut r2) = closest_pair([r1a, r1b], [r2a, r2b], [u1a, u1b], [u2a, u2b]);
        let mut action = Action::Wrapped;
        let mut far_side = false;
        if let Some((axis, sign)) = quadrant {
            if dsign(p1[axis]) == sign || dsign(p2[axis]) == sign {
                // OpenSim's p1p2 runs from p2 to p1, hence −t.
                let mm = closest_on_line(&Vec3::zeros(), p1, &p1p2);
                // OpenSim's parameter is in metres along the unit p1p2, not a fraction.
                let tt = -(mm - p1).dot(&p1p2);
                if mm.norm_squared() < radius * radius && tt > 0.0 && tt < 1.0 {
                    action = Action::Mandatory;
                } else if dsign(p1[axis]) != dsign(p2[axis]) && dsign(mm[axis]) != sign {
                    action = Action::Wrapped;
                } else {
                    return (Action::NoWrap, None);
                }
            }
            if dsign(p1[axis]) != sign || dsign(p2[axis]) != sign {
                let mut wrap_axis = Vec3::zeros();
                wrap_axis[axis] = f64::from(sign);
                let sum = normalize_or_zero(&(-p1 - p2)).0;
                let r11;
                let r22;
                (r1, r11) = if u1a.dot(&sum) > u1b.dot(&sum) {
                    (r1a, r1b)
                } else {
                    (r1b, r1a)
                };
                (r2, r22) = if u2a.dot(&sum) > u2b.dot(&sum) {
                    (r2a, r2b)
                } else {
                    (r2b, r2a)
                };
                let sum = normalize_or_zero(&((r1 - p1) + (r2 - p2))).0;
                if sum.dot(&wrap_axis) < 0.0 {
                    (r1, r2) = (r11, r22);
                }
                let sum_musc = (r1 - p1) + (r2 - p2);
                let sum_r = r1 + r2;
                far_side = sum_r.dot(&sum_musc) < 0.0;
            }
        }
        let r1n = normalize_or_zero(&r1).0;
        let r2n = normalize_or_zero(&r2).0;
        let mut angle = r1n.dot(&r2n).acos();
        if far_side {
            angle = -(2.0 * std::f64::consts::PI - angle);
        }
        (
            action,
            Some(Wrapped {
                r1,
                r2,
                length: radius * angle,
            }),
        )
    }
}
