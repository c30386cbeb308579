//! `WrapEllipsoid::wrapLine` as OpenSim 4.6 computes it (read from
//! `OpenSim/Simulation/Wrap/WrapEllipsoid.cpp`; written anew).
//!
//! Everything is in the ellipsoid's frame (centre at the origin, semi-axes `radii` along x, y,
//! z), scaled by `3 / Σ radii` as OpenSim scales it. The steps, with OpenSim's approximations
//! kept:
//! 1. an end point inside the ellipsoid (`Σ(p/a)² − 1 < −1e-4`): `insideRadius`; end points in
//!    almost the same direction from the centre, a line that misses the ellipsoid or meets it
//!    outside the segment: no wrap;
//! 2. a point `c1` of the surface that the path will pass: with the `axial` method (and the
//!    `hybrid` method when the segment runs within 45° of an axis) the surface point nearest
//!    where the segment crosses the plane normal to the axis most aligned with it; with the
//!    `hybrid` method otherwise the "fan" (the mean direction from 298 points of the chord to
//!    their nearest surface points, set off from the chord's middle), blended between 0.7073
//!    and 0.9 of the alignment; with `midpoint`, the surface point nearest the chord's middle;
//! 3. with a `quadrant`, `c1` mirrored onto the active side (and pulled back to the surface);
//! 4. the tangent points from each end point in the plane through `p1`, `p2` and `c1`
//!    (`calcTangentPoint`: Levenberg–Marquardt, up to 50 steps to a squared residual of 1e-8);
//! 5. the length: a polyline over the ellipsoid's section by that plane, with 1 mm segments
//!    (at most 499) swept from the plane's intercept with its most normal axis; with a
//!    quadrant, the far way round when the first or last segment turns back towards its end
//!    point.
//!
//! An ellipsoid's wrap is always mandatory.

use super::cylinder::normalize_or_zero;
use super::{Action, Method, ROUNDOFF_ERROR, Wrapped, dsign, segment_crossings};
use crate::spatial::Vec3;

/// `ELLIPSOID_TINY`: the squared residual at which `calcTangentPoint` stops.
const TINY: f64 = 1e-8;
/// `MU_BLEND_MIN`: below this alignment with an axis, the hybrid method is all fan.
const MU_BLEND_MIN: f64 = 0.7073;
/// `MU_BLEND_MAX`: above it, all axial.
const MU_BLEND_MAX: f64 = 0.9;
/// `NUM_FAN_SAMPLES`.
const FAN_SAMPLES: usize = 300;
/// `SV_BOUNDARY_BLEND`.
const BOUNDARY_BLEND: f64 = 0.3;
/// The polyline's segment length, m (before scaling).
const SEGMENT: f64 = 0.001;
/// At most this many polyline segments.
const MAX_SEGMENTS: usize = 499;

/// An ellipsoid of OpenSim's `WrapEllipsoid`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Ellipsoid {
    /// Semi-axes along x, y, z, m (> 0): `dimensions`.
    pub radii: Vec3,
}

/// `Σ(p/a)² − 1`: negative inside the ellipsoid of semi-axes `a`.
fn level(p: &Vec3, a: &Vec3) -> f64 {
    p.component_div(a).norm_squared() - 1.0
}

/// `closestPointToEllipse` (Eberly): the point of the ellipse `(x/a)² + (y/b)² = 1` nearest
/// `(u, v)`.
fn closest_on_ellipse(a: f64, b: f64, u: f64, v: f64) -> (f64, f64) {
    let (a2, b2) = (a * a, b * b);
    let (a2u2, b2v2) = (a2 * u * u, b2 * v * v);
    let near_x = u.abs() <= ROUNDOFF_ERROR;
    let near_y = v.abs() <= ROUNDOFF_ERROR;
    if near_x && near_y {
        return if a < b {
            (if u < 0.0 { -a } else { a }, v)
        } else {
            (u, if v < 0.0 { -b } else { b })
        };
    }
    if near_x {
        if a >= b || v.abs() >= b - a2 / b {
            return (u, if v >= 0.0 { b } else { -b });
        }
        let y = b2 * v / (b2 - a2);
        let ydb = y / b;
        return (a * (1.0 - ydb * ydb).abs().sqrt(), y);
    }
    if near_y {
        if b >= a || u.abs() >= a - b2 / a {
            return (if u >= 0.0 { a } else { -a }, v);
        }
        let x = a2 * u / (a2 - b2);
        let xda = x / a;
        return (x, b * (1.0 - xda * xda).abs().sqrt());
    }
    let mut t = if (u / a).powi(2) + (v / b).powi(2) < 1.0 {
        0.0
    } else {
        a.max(b) * (u * u + v * v).sqrt()
    };
    let (mut p, mut q) = (0.0, 0.0);
    for _ in 0..64 {
        p = t + a2;
        q = t + b2;
        let f = p * p * q * q - a2u2 * q * q - b2v2 * p * p;
        if f.abs() < 1e-9 {
            break;
        }
        let fp = 2.0 * (p * q * (p + q) - a2u2 * q - b2v2 * p);
        t -= f / fp;
    }
    (a2 * u / p, b2 * v / q)
}

impl Ellipsoid {
    /// `findClosestPoint` (Eberly): the surface point of the (scaled) ellipsoid `a` nearest
    /// `p`, written to `out`. `axis`: the plane section to use (OpenSim's `specialCaseAxis`),
    /// `None` to pick one when a coordinate is within round-off of zero. When Newton's method
    /// does not converge in 64 steps OpenSim leaves `out` as it was, and so does this.
    fn closest_point(&self, a: &Vec3, p: &Vec3, axis: Option<usize>, out: &mut Vec3) {
        let axis = axis.or_else(|| {
            let mut best = None;
            let mut min_sum = f64::INFINITY;
            for i in 0..3 {
                if p[i].abs() <= ROUNDOFF_ERROR {
                    let sum = self.radii.sum() - self.radii[i];
                    if min_sum > sum {
                        best = Some(i);
                        min_sum = sum;
                    }
                }
            }
            best
        });
        // The section normal to `axis`: its other two axes in OpenSim's order.
        let section = |i: usize, j: usize, out: &mut Vec3| {
            (out[i], out[j]) = closest_on_ellipse(a[i], a[j], p[i], p[j]);
        };
        match axis {
            Some(0) => {
                out.x = p.x;
                section(1, 2, out);
            }
            Some(1) => {
                out.y = p.y;
                section(2, 0, out);
            }
            Some(_) => {
                out.z = p.z;
                section(0, 1, out);
            }
            None => {
                let a2 = a.component_mul(a);
                let a2p2 = a2.component_mul(&p.component_mul(p));
                let mut t = if level(p, a) < 0.0 {
                    0.0
                } else {
                    a.max() * p.norm()
                };
                for _ in 0..64 {
                    let (pp, q, r) = (t + a2.x, t + a2.y, t + a2.z);
                    let f = pp * pp * q * q * r * r
                        - a2p2.x * q * q * r * r
                        - a2p2.y * pp * pp * r * r
                        - a2p2.z * pp * pp * q * q;
                    if f.abs() < 1e-9 {
                        *out = Vec3::new(a2.x * p.x / pp, a2.y * p.y / q, a2.z * p.z / r);
                        return;
                    }
                    let fp = 2.0
                        * (pp * q * r * (q * r + pp * r + pp * q)
                            - a2p2.x * q * r * (q + r)
                            - a2p2.y * pp * r * (pp + r)
                            - a2p2.z * pp * q * (pp + q));
                    t -= f / fp;
                }
            }
        }
    }

    /// Wraps the segment `point1 → point2` (ellipsoid frame) by `method`; `quadrant`:
    /// `(axis, sign)` of a constrained ellipsoid, `None` for `all`.
    pub(super) fn wrap_line(
        &self,
        point1: &Vec3,
        point2: &Vec3,
        quadrant: Option<(usize, i8)>,
        method: Method,
    ) -> (Action, Option<Wrapped>) {
        let factor = 3.0 / self.radii.sum();
        let p1 = point1 * factor;
        let p2 = point2 * factor;
        let a = self.radii * factor;
        let p1e = level(&p1, &a);
        let p2e = level(&p2, &a);
        if p1e < -0.0001 || p2e < -0.0001 {
            return (Action::InsideRadius, None);
        }
        let p1p2 = p1 - p2;
        let ppm = normalize_or_zero(&p1).0.dot(&normalize_or_zero(&p2).0) - 1.0;
        if ppm.abs() < 0.0001 {
            return (Action::NoWrap, None);
        }
        let Some((l1, l2)) = segment_crossings(&p1, &p2, &a) else {
            return (Action::NoWrap, None);
        };
        let mut r1 = p2 + p1p2 * l1;
        let mut r2 = p2 + p1p2 * l2;
        let r1r2 = r2 - r1;
        let mut mu = normalize_or_zero(&p1p2).0.abs();
        let mut best = 0;
        for i in 1..3 {
            if mu[i] > mu[best] {
                best = i;
            }
        }
        // Where the chord crosses the plane normal to each axis (its parameter along the chord
        // for the most aligned one), and the surface point nearest that.
        let t = -r1[best] / r1r2[best];
        let mut t_c1 = [Vec3::zeros(); 3];
        for (i, c) in t_c1.iter_mut().enumerate() {
            let t_i = -r1[i] / r1r2[i];
            self.closest_point(&a, &(r1 + r1r2 * t_i), Some(i), c);
        }
        let mut c1 = Vec3::zeros();
        let mut fan_weight = f64::NEG_INFINITY;
        match method {
            Method::Hybrid | Method::Axial => {
                if method == Method::Hybrid && mu[best] > MU_BLEND_MIN {
                    let s = if !(0.0..=1.0).contains(&t) {
                        0.0
                    } else if t < BOUNDARY_BLEND {
                        t / BOUNDARY_BLEND
                    } else if t > 1.0 - BOUNDARY_BLEND {
                        (1.0 - t) / BOUNDARY_BLEND
                    } else {
                        1.0
                    };
                    if s < 1.0 {
                        mu[best] = MU_BLEND_MIN + s * (mu[best] - MU_BLEND_MIN);
                    }
                }
                if method == Method::Axial || mu[best] > MU_BLEND_MIN {
                    c1 = t_c1[best];
                }
                if method == Method::Hybrid && mu[best] < MU_BLEND_MAX {
                    let middle = r1 + r1r2 * 0.5;
                    let mut v_sum = Vec3::zeros();
                    let mut nearest = t_c1[0];
                    for i in 1..FAN_SAMPLES - 1 {
                        let sample = r1 + r1r2 * (i as f64 / FAN_SAMPLES as f64);
                        self.closest_point(&a, &sample, None, &mut nearest);
                        v_sum += normalize_or_zero(&(nearest - sample)).0;
                    }
                    let fan = middle + normalize_or_zero(&v_sum).0;
                    if mu[best] <= MU_BLEND_MIN {
                        self.closest_point(&a, &fan, None, &mut c1);
                        fan_weight = 1.0;
                    } else {
                        let tt = (mu[best] - MU_BLEND_MIN) / (MU_BLEND_MAX - MU_BLEND_MIN);
                        let mut on_fan = t_c1[1];
                        self.closest_point(&a, &fan, None, &mut on_fan);
                        let blend = c1 * tt + on_fan * (1.0 - tt);
                        self.closest_point(&a, &blend, None, &mut c1);
                        fan_weight = 1.0 - tt;
                    }
                }
            }
            Method::Midpoint => {
                let middle = r1 + (r2 - r1) * 0.5;
                self.closest_point(&a, &middle, None, &mut c1);
            }
        }
        if method != Method::Axial || (t > 0.0 && t < 1.0) {
            r1 = c1;
            r2 = c1;
        }
        if let Some((axis, sign)) = quadrant
            && dsign(c1[axis]) != sign
        {
            let original = c1;
            c1[axis] = -c1[axis];
            r1 = c1;
            r2 = c1;
            // OpenSim tests `EQUAL_WITHIN_ERROR(fanWeight, -Infinity)`, which is never true
            // (−∞ − −∞ is NaN): an unset weight stays −∞ and nothing is pulled back.
            let weight = fan_weight.min(1.0);
            if weight > 0.0 {
                let bisection = (original[axis] + c1[axis]) / 2.0;
                c1[axis] += weight * (bisection - c1[axis]);
                let moved = c1;
                self.closest_point(&a, &moved, None, &mut c1);
            }
        }
        // The plane of the wrap: through p1, p2 and c1.
        let vs = normalize_or_zero(&p1p2.cross(&(p1 - c1))).0;
        let vs4 = -vs.dot(&c1);
        let plane = Plane { normal: vs, d: vs4 };
        tangent_point(p1e, &mut r1, &p1, &a, &plane);
        tangent_point(p2e, &mut r2, &p2, &a, &plane);
        let mut far_side = false;
        let length = loop {
            let arc = arc_on_ellipsoid(&r1, &r2, &a, &plane, far_side, factor);
            if quadrant.is_some()
                && let Some((w1, w2)) = arc.inner
                && !far_side
            {
                let back = |p: &Vec3, r: &Vec3, w: &Vec3| {
                    normalize_or_zero(&(p - r))
                        .0
                        .dot(&normalize_or_zero(&(w - r)).0)
                        > 0.0
                };
                if back(&p1, &r1, &w1) || back(&p2, &r2, &w2) {
                    far_side = true;
                    continue;
                }
            }
            break arc.length;
        };
        (
            Action::Mandatory,
            Some(Wrapped {
                r1: r1 / factor,
                r2: r2 / factor,
                length: length / factor,
            }),
        )
    }
}

/// The plane `normal·x + d = 0` of a wrap (OpenSim's `vs`, `vs4`).
struct Plane {
    normal: Vec3,
    d: f64,
}

/// The residuals of `calcTangentPoint`: `r` in the plane, on the surface, and the tangent
/// plane at `r` (offset `d1`) through `r` and through `p`.
fn residuals(r: &Vec3, d1: f64, p: &Vec3, a: &Vec3, plane: &Plane) -> [f64; 4] {
    let n = 2.0 * r.component_div(&a.component_mul(a));
    [
        plane.normal.dot(r) + plane.d,
        level(r, a),
        n.dot(r) + d1,
        n.dot(p) + d1,
    ]
}

fn squared(e: &[f64; 4]) -> f64 {
    e.iter().map(|x| x * x).sum()
}

/// `calcTangentPoint`: moves `r` (from `c1`) to where the line from `p` touches the surface in
/// the plane, by OpenSim's damped Gauss–Newton steps (up to 50, each with up to 1000
/// damping and 1000 doubling trials); `r = p` for an end point on the surface.
fn tangent_point(pe: f64, r: &mut Vec3, p: &Vec3, a: &Vec3, plane: &Plane) {
    if pe.abs() < 0.0001 {
        *r = *p;
        return;
    }
    let a2 = a.component_mul(a);
    let mut d1 = -(2.0 * r.component_div(&a2)).dot(r);
    let mut ee = residuals(r, d1, p, a, plane);
    let mut ssqo = squared(&ee);
    let mut ssq = ssqo;
    let mut alpha = 0.01;
    let p_dir = normalize_or_zero(p).0;
    for _ in 0..50 {
        if ssq <= TINY {
            break;
        }
        // d e_j / d θ_i, θ = (r, d1).
        let mut dedth = nalgebra::Matrix4::<f64>::zeros();
        for i in 0..3 {
            dedth[(i, 0)] = plane.normal[i];
            dedth[(i, 1)] = 2.0 * r[i] / a2[i];
            dedth[(i, 2)] = 2.0 * (2.0 * r[i]) / a2[i];
            dedth[(i, 3)] = 2.0 * p[i] / a2[i];
        }
        dedth[(3, 2)] = 1.0;
        dedth[(3, 3)] = 1.0;
        let pcos = normalize_or_zero(&(p - *r)).0.dot(&p_dir);
        let dd = if pcos > 0.1 {
            1.0 - pcos.powi(100)
        } else {
            1.0
        };
        let v = -(dedth * nalgebra::Vector4::from(ee));
        let mut normal = dedth * dedth.transpose();
        let diag = normal.diagonal();
        let mut vt = nalgebra::Vector4::zeros();
        let step = |r: &mut Vec3, d1: &mut f64, vt: &nalgebra::Vector4<f64>, k: f64| {
            *r += Vec3::new(vt[0], vt[1], vt[2]) * k;
            *d1 += vt[3] * k;
        };
        let mut tries = 0;
        while ssq >= ssqo && tries < 1000 {
            for i in 0..4 {
                normal[(i, i)] = diag[i] * (1.0 + alpha);
            }
            let Some(inverse) = normal.try_inverse() else {
                return;
            };
            vt = inverse * v * (dd / 16.0);
            step(r, &mut d1, &vt, 1.0);
            ee = residuals(r, d1, p, a, plane);
            ssqo = ssq;
            ssq = squared(&ee);
            alpha *= 4.0;
            tries += 1;
        }
        alpha /= 8.0;
        let mut fakt = 0.5;
        tries = 0;
        while ssq <= ssqo && tries < 1000 {
            fakt *= 2.0;
            step(r, &mut d1, &vt, fakt);
            ee = residuals(r, d1, p, a, plane);
            ssqo = ssq;
            ssq = squared(&ee);
            tries += 1;
        }
        step(r, &mut d1, &vt, -fakt);
        ee = residuals(r, d1, p, a, plane);
        ssq = squared(&ee);
        ssqo = ssq;
    }
}

/// The polyline over the surface and what the quadrant test reads of it.
struct Arc {
    /// Its length (scaled).
    length: f64,
    /// Its second and next-to-last points, when it has more than two.
    inner: Option<(Vec3, Vec3)>,
}

/// `CalcDistanceOnEllipsoid`: the polyline from `r1` to `r2` over the section of the
/// ellipsoid by the plane, its points where rays from the plane's intercept with its most
/// normal axis, swept in equal angles (the long way round on the far side), leave the surface.
fn arc_on_ellipsoid(r1: &Vec3, r2: &Vec3, a: &Vec3, plane: &Plane, far: bool, factor: f64) -> Arc {
    let chord = (r1 - r2).norm();
    let unscaled = chord / factor;
    if unscaled < SEGMENT {
        return Arc {
            length: chord,
            inner: None,
        };
    }
    let segments = ((unscaled / SEGMENT) as usize).min(MAX_SEGMENTS);
    let vs = &plane.normal;
    let mut imax = 0;
    for i in 1..3 {
        if vs[i].abs() > vs[imax].abs() {
            imax = i;
        }
    }
    let mut a0 = Vec3::zeros();
    a0[imax] = -plane.d / vs[imax];
    let ar1 = normalize_or_zero(&(r1 - a0)).0;
    let ar2 = normalize_or_zero(&(r2 - a0)).0;
    let phi0 = ar1.dot(&ar2).acos();
    let dphi = if far {
        -(2.0 * std::f64::consts::PI - phi0) / segments as f64
    } else {
        phi0 / segments as f64
    };
    let vsz = normalize_or_zero(&ar1.cross(&ar2)).0;
    let vsy = vsz.cross(&ar1);
    let f2 = a0.component_div(a);
    let cc = f2.dot(&f2) - 1.0;
    let mut length = 0.0;
    let mut previous = *r1;
    let mut first = *r2;
    for i in 1..segments {
        let (s, c) = (i as f64 * dphi).sin_cos();
        let ray = ar1 * c + vsy * s;
        let f1 = ray.component_div(a);
        let aa = f1.dot(&f1);
        let bb = 2.0 * f1.dot(&f2);
        let mu = (-bb + (bb * bb - 4.0 * aa * cc).sqrt()) / (2.0 * aa);
        let point = a0 + ray * mu;
        if i == 1 {
            first = point;
        }
        length += (point - previous).norm();
        previous = point;
    }
    let last = previous;
    length += (r2 - previous).norm();
    Arc {
        length,
        inner: (segments > 1).then_some((first, last)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_closest_point_of_a_round_ellipsoid_is_radial() {
        // In OpenSim's scaled units (radii summing to 3), where its Newton tolerance is meant.
        let e = Ellipsoid {
            radii: Vec3::repeat(1.0),
        };
        let a = e.radii;
        for p in [
            Vec3::new(2.0, 0.4, -0.6),
            Vec3::new(0.0, 1.4, 0.2),
            Vec3::new(0.0, 0.0, -4.0),
        ] {
            let mut out = Vec3::zeros();
            e.closest_point(&a, &p, None, &mut out);
            assert!((out - p.normalize()).norm() < 1e-9, "{p:?}: {out:?}");
        }
    }

    #[test]
    fn a_segment_through_an_ellipsoid_wraps_it_by_each_method() {
        let e = Ellipsoid {
            radii: Vec3::new(0.03, 0.02, 0.05),
        };
        let (p1, p2) = (Vec3::new(-0.1, 0.001, 0.0), Vec3::new(0.1, 0.002, 0.01));
        for method in [Method::Hybrid, Method::Midpoint, Method::Axial] {
            let (action, wrapped) = e.wrap_line(&p1, &p2, None, method);
            assert_eq!(action, Action::Mandatory);
            let w = wrapped.unwrap();
            // On the surface (to OpenSim's 1e-8 squared residual), and longer than the chord
            // between them.
            for r in [w.r1, w.r2] {
                assert!(level(&r, &e.radii).abs() < 1e-3, "{method:?}: {r:?}");
            }
            assert!(w.length > (w.r1 - w.r2).norm(), "{method:?}");
        }
        assert_eq!(
            e.wrap_line(&Vec3::new(0.0, 0.0, 0.01), &p2, None, Method::Hybrid)
                .0,
            Action::InsideRadius
        );
        let above = Vec3::new(0.0, 0.1, 0.0);
        assert_eq!(
            e.wrap_line(&(p1 + above), &(p2 + above), None, Method::Hybrid)
                .0,
            Action::NoWrap
        );
    }
}
