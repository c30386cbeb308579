//! Curves as interpolating cubic splines through point sets: CEINMS's default points (SPEC §7)
//! or any set a user gives.

use impulso_core::spline::{CubicSpline, EndCondition, Extrapolation};

use super::packed::{MAX_POINTS, PackedSpline};
use super::{Curve, CurveHints};
use crate::{HillError, Result};

/// A curve's points: abscissae (strictly increasing) and ordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointSet<'a> {
    /// Abscissae, strictly increasing.
    pub x: &'a [f64],
    /// Ordinates.
    pub y: &'a [f64],
}

/// CEINMS's default active force–length points (normalised fibre length → force).
pub const CEINMS_ACTIVE_FORCE_LENGTH: PointSet<'static> = PointSet {
    x: &[
        -5.0, 0.0, 0.401, 0.402, 0.4035, 0.52725, 0.62875, 0.71875, 0.86125, 1.045, 1.2175,
        1.43875, 1.61875, 1.62, 1.621, 2.2, 5.0,
    ],
    y: &[
        0.0, 0.0, 0.0, 0.0, 0.0, 0.226667, 0.636667, 0.856667, 0.95, 0.993333, 0.77, 0.246667, 0.0,
        0.0, 0.0, 0.0, 0.0,
    ],
};

/// CEINMS's default passive force–length points.
pub const CEINMS_PASSIVE_FORCE_LENGTH: PointSet<'static> = PointSet {
    x: &[
        -5.0, 0.998, 0.999, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.601, 1.602, 5.0,
    ],
    y: &[
        0.0, 0.0, 0.0, 0.0, 0.035, 0.12, 0.26, 0.55, 1.17, 2.0, 2.0, 2.0, 2.0,
    ],
};

/// CEINMS's default force–velocity points (normalised velocity, negative = shortening).
pub const CEINMS_FORCE_VELOCITY: PointSet<'static> = PointSet {
    x: &[-10.0, -1.0, -0.6, -0.3, -0.1, 0.0, 0.1, 0.3, 0.6, 0.8, 10.0],
    y: &[0.0, 0.0, 0.08, 0.2, 0.55, 1.0, 1.4, 1.6, 1.7, 1.75, 1.75],
};

/// CEINMS's default tendon force–strain points.
pub const CEINMS_TENDON_FORCE_STRAIN: PointSet<'static> = PointSet {
    x: &[
        -10.0, -0.002, -0.001, 0.0, 0.00131, 0.00281, 0.00431, 0.00581, 0.00731, 0.00881, 0.0103,
        0.0118, 0.0123, 9.2, 9.201, 9.202, 20.0,
    ],
    y: &[
        0.0, 0.0, 0.0, 0.0, 0.0108, 0.0257, 0.0435, 0.0652, 0.0915, 0.123, 0.161, 0.208, 0.227,
        345.0, 345.0, 345.0, 345.0,
    ],
};

/// The end condition CEINMS's `Curve` class uses. Its comment says "natural splines", but its
/// code is the Forsythe–Malcolm–Moler `spline` routine (end third derivatives from divided
/// differences), and only that reproduces CEINMS's forces (see `docs/hill.md`).
pub const CEINMS_END_CONDITION: EndCondition = EndCondition::ForsytheMalcolmMoler;

/// The four curves of a spline-defined Hill model. Outside its points a curve holds its end
/// value (as CEINMS's `Curve::getValue` does), with zero slope.
#[derive(Debug, Clone, PartialEq)]
pub struct SplineCurves {
    splines: [CubicSpline; 4],
    active_force_length: PackedSpline,
    passive_force_length: PackedSpline,
    force_velocity: PackedSpline,
    tendon_force_strain: PackedSpline,
}

fn build(
    curve: &'static str,
    points: PointSet<'_>,
    end: EndCondition,
) -> Result<(CubicSpline, PackedSpline)> {
    let invalid = |reason: String| HillError::InvalidCurve { curve, reason };
    let spline = CubicSpline::new(points.x, points.y, end)
        .map_err(|e| invalid(e.to_string()))?
        .with_extrapolation(Extrapolation::Constant);
    let packed = PackedSpline::new(&spline).ok_or_else(|| {
        invalid(format!(
            "has {} points, at most {MAX_POINTS} are supported",
            points.x.len()
        ))
    })?;
    Ok((spline, packed))
}

impl SplineCurves {
    /// CEINMS's default curves, built as CEINMS builds them ([`CEINMS_END_CONDITION`]).
    pub fn ceinms_default() -> Self {
        Self::from_points(
            CEINMS_ACTIVE_FORCE_LENGTH,
            CEINMS_PASSIVE_FORCE_LENGTH,
            CEINMS_FORCE_VELOCITY,
            CEINMS_TENDON_FORCE_STRAIN,
            CEINMS_END_CONDITION,
        )
        .expect("the CEINMS default points are valid")
    }

    /// Curves through user-given points (2 to 64 each, `x` strictly increasing, all
    /// finite), with the given end condition (CEINMS: [`CEINMS_END_CONDITION`]; SPEC §7 names
    /// natural splines).
    pub fn from_points(
        active_force_length: PointSet<'_>,
        passive_force_length: PointSet<'_>,
        force_velocity: PointSet<'_>,
        tendon_force_strain: PointSet<'_>,
        end: EndCondition,
    ) -> Result<Self> {
        let (a, pa) = build("activeForceLength", active_force_length, end)?;
        let (p, pp) = build("passiveForceLength", passive_force_length, end)?;
        let (v, pv) = build("forceVelocity", force_velocity, end)?;
        let (t, pt) = build("tendonForceStrain", tendon_force_strain, end)?;
        Ok(SplineCurves {
            splines: [a, p, v, t],
            active_force_length: pa,
            passive_force_length: pp,
            force_velocity: pv,
            tendon_force_strain: pt,
        })
    }

    /// Active force–length multiplier and its slope at normalised fibre length `x`.
    #[inline]
    pub fn active_force_length(&self, x: f64) -> (f64, f64) {
        self.active_force_length.eval(x)
    }

    /// Passive force–length multiplier and its slope.
    #[inline]
    pub fn passive_force_length(&self, x: f64) -> (f64, f64) {
        self.passive_force_length.eval(x)
    }

    /// Force–velocity multiplier and its slope at normalised velocity `x`.
    #[inline]
    pub fn force_velocity(&self, x: f64) -> (f64, f64) {
        self.force_velocity.eval(x)
    }

    /// Normalised tendon force and its slope at tendon strain `x`.
    #[inline]
    pub fn tendon_force_strain(&self, x: f64) -> (f64, f64) {
        self.tendon_force_strain.eval(x)
    }

    /// The four curves with interval hints (`hints`: active, passive, force–velocity,
    /// tendon).
    #[inline(always)]
    pub(crate) fn hinted(&self, curve: Curve, x: f64, hints: &mut CurveHints) -> (f64, f64) {
        let (spline, hint) = match curve {
            Curve::Active => (&self.active_force_length, &mut hints.0[0]),
            Curve::Passive => (&self.passive_force_length, &mut hints.0[1]),
            Curve::Velocity => (&self.force_velocity, &mut hints.0[2]),
            Curve::Tendon => (&self.tendon_force_strain, &mut hints.0[3]),
        };
        spline.eval_hinted(x, hint)
    }

    /// The underlying splines: active, passive, force–velocity, tendon.
    pub fn splines(&self) -> &[CubicSpline; 4] {
        &self.splines
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_curves_hold_their_end_values_outside() {
        let c = SplineCurves::ceinms_default();
        assert_eq!(c.active_force_length(-7.0), (0.0, 0.0));
        assert_eq!(c.passive_force_length(6.0), (2.0, 0.0));
        assert_eq!(c.force_velocity(11.0), (1.75, 0.0));
        assert_eq!(c.tendon_force_strain(25.0), (345.0, 0.0));
        assert_eq!(c.force_velocity(0.0).0, 1.0);
    }

    #[test]
    fn bad_points_name_the_curve() {
        let bad = PointSet {
            x: &[0.0, 0.0],
            y: &[1.0, 2.0],
        };
        let err = SplineCurves::from_points(
            CEINMS_ACTIVE_FORCE_LENGTH,
            bad,
            CEINMS_FORCE_VELOCITY,
            CEINMS_TENDON_FORCE_STRAIN,
            EndCondition::Natural,
        )
        .unwrap_err();
        assert!(
            err.to_string().starts_with("curve 'passiveForceLength'"),
            "{err}"
        );
    }
}
