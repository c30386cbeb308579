//! The four force curves of a subject as point sets a person can read and edit; CEINMS's
//! default points unless the subject file gives others.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use impulso_hill::{
    CEINMS_ACTIVE_FORCE_LENGTH, CEINMS_END_CONDITION, CEINMS_FORCE_VELOCITY,
    CEINMS_PASSIVE_FORCE_LENGTH, CEINMS_TENDON_FORCE_STRAIN, CurveSet, PointSet, SplineCurves,
};

use crate::Result;

/// One curve's points: abscissae (strictly increasing) and ordinates, the same number.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurvePoints {
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
}

impl CurvePoints {
    fn from_set(points: PointSet<'_>) -> Self {
        CurvePoints {
            x: points.x.to_vec(),
            y: points.y.to_vec(),
        }
    }

    fn as_set(&self) -> PointSet<'_> {
        PointSet {
            x: &self.x,
            y: &self.y,
        }
    }
}

/// The force–length, force–velocity and tendon curves of every MTU of a subject (SPEC §7).
/// They are interpolated as CEINMS 0.9 interpolates them (Forsythe–Malcolm–Moler cubic
/// splines, held constant beyond their end points; `docs/hill.md`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Curves {
    /// `f_A(l̃_a)`: active force against normalised fibre length.
    pub active_force_length: CurvePoints,
    /// `f_P(l̃)`: passive force against normalised fibre length.
    pub passive_force_length: CurvePoints,
    /// `f_V(ṽ)`: force against normalised fibre velocity (negative = shortening).
    pub force_velocity: CurvePoints,
    /// `f_T(ε)`: tendon force against tendon strain.
    pub tendon_force_strain: CurvePoints,
}

impl Default for Curves {
    /// CEINMS's default points (SPEC §7).
    fn default() -> Self {
        Curves {
            active_force_length: CurvePoints::from_set(CEINMS_ACTIVE_FORCE_LENGTH),
            passive_force_length: CurvePoints::from_set(CEINMS_PASSIVE_FORCE_LENGTH),
            force_velocity: CurvePoints::from_set(CEINMS_FORCE_VELOCITY),
            tendon_force_strain: CurvePoints::from_set(CEINMS_TENDON_FORCE_STRAIN),
        }
    }
}

impl Curves {
    /// Checks every curve's ordinates against [`impulso_hill::limits::check_curve_values`]:
    /// non-negative, not all zero.
    pub fn check_plausible(&self) -> Result<()> {
        use impulso_hill::limits::check_curve_values;
        check_curve_values("activeForceLength", &self.active_force_length.y)?;
        check_curve_values("passiveForceLength", &self.passive_force_length.y)?;
        check_curve_values("forceVelocity", &self.force_velocity.y)?;
        check_curve_values("tendonForceStrain", &self.tendon_force_strain.y)?;
        Ok(())
    }

    /// The curve set the MTUs share (one copy behind an `Arc`). Fails naming the curve when
    /// its points are not usable (lengths differ, abscissae not increasing, non-finite).
    pub fn curve_set(&self) -> Result<CurveSet> {
        Ok(CurveSet::Spline(Arc::new(SplineCurves::from_points(
            self.active_force_length.as_set(),
            self.passive_force_length.as_set(),
            self.force_velocity.as_set(),
            self.tendon_force_strain.as_set(),
            CEINMS_END_CONDITION,
        )?)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_ceinms_and_bad_points_are_named() {
        let c = Curves::default();
        assert_eq!(c.active_force_length.x, CEINMS_ACTIVE_FORCE_LENGTH.x);
        assert!(c.curve_set().is_ok());
        let mut bad = c.clone();
        bad.force_velocity.x[3] = 5.0;
        let msg = bad.curve_set().unwrap_err().to_string();
        assert!(msg.contains("forceVelocity"), "{msg}");
    }
}
