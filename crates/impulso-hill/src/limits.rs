//! Plausibility limits: the physiological ranges a subject's parameters must lie in, stated
//! once here for every reader of subjects (`impulso-model`'s `Subject::validate`, the CEINMS
//! subject reader, calibration bounds) and listed in `docs/reliability.md`.
//!
//! [`MtuParameters::validate`] says what the equations can compute with (a positive force);
//! these limits say what a human muscle can be. They are wide: the largest muscles of big
//! scaled models (soleus ≈ 6–10 kN, sartorius fibres ≈ 0.5 m, long tendons ≈ 0.45 m) pass
//! with room, and so do small muscles of a few newtons; `1e300 N` or a 5 m fibre do not,
//! because such values give silently wrong results (forces that overflow, or zero force for a
//! whole trial) rather than errors.
//!
//! ```
//! use impulso_hill::MtuParameters;
//! let soleus = MtuParameters::new("soleus_r", 3549.0, 0.05, 0.25, 0.4363);
//! assert!(soleus.check_plausible().is_ok());
//! let absurd = MtuParameters::new("soleus_r", 1e307, 0.05, 0.25, 0.4363);
//! let err = absurd.check_plausible().unwrap_err().to_string();
//! assert!(err.contains("soleus_r") && err.contains("max_isometric_force"), "{err}");
//! ```

use crate::error::{HillError, Result};
use crate::params::MtuParameters;

/// A closed range a quantity must lie in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    /// The field it applies to, as subject files name it.
    pub field: &'static str,
    /// Smallest plausible value.
    pub min: f64,
    /// Largest plausible value.
    pub max: f64,
    /// Unit of `min` and `max`.
    pub unit: &'static str,
}

impl Limit {
    /// True when `value` is finite and in `[min, max]`.
    pub fn contains(&self, value: f64) -> bool {
        value.is_finite() && (self.min..=self.max).contains(&value)
    }

    fn describe(&self) -> String {
        format!("[{}, {}] {}", self.min, self.max, self.unit)
    }
}

/// `F_max`: a few newtons (small muscles) to ~10 kN (soleus of a large scaled model), with
/// room.
pub const MAX_ISOMETRIC_FORCE: Limit = Limit {
    field: "max_isometric_force",
    min: 1.0,
    max: 30_000.0,
    unit: "N",
};
/// `l_opt`: millimetres to ~0.5 m (gait2392's sartorius, 0.52 m), with room.
pub const OPTIMAL_FIBER_LENGTH: Limit = Limit {
    field: "optimal_fiber_length",
    min: 1e-3,
    max: 1.0,
    unit: "m",
};
/// `l_ts`: up to ~0.6 m (the long tendons of the foot), with room.
pub const TENDON_SLACK_LENGTH: Limit = Limit {
    field: "tendon_slack_length",
    min: 1e-4,
    max: 1.0,
    unit: "m",
};
/// `φ0`: below 90° (a fibre across the tendon pulls on nothing); the equations' own range.
pub const PENNATION_ANGLE_AT_OPTIMAL: Limit = Limit {
    field: "pennation_angle_at_optimal",
    min: 0.0,
    max: 1.5533, // 89°
    unit: "rad",
};
/// `v_max`: 10 l_opt/s is the usual value; 0.5 to 50 covers any published one.
pub const MAX_CONTRACTION_VELOCITY: Limit = Limit {
    field: "max_contraction_velocity",
    min: 0.5,
    max: 50.0,
    unit: "optimal fibre lengths/s",
};
/// The strength coefficient scaling `F_max` (calibration uses 0.5–2).
pub const STRENGTH: Limit = Limit {
    field: "strength",
    min: 0.01,
    max: 10.0,
    unit: "",
};
/// A musculotendon length computed from the geometry (splines or MuscleAnalysis files).
pub const MTU_LENGTH: Limit = Limit {
    field: "mtu_length",
    min: 1e-3,
    max: 3.0,
    unit: "m",
};
/// A moment arm computed from the geometry.
pub const MOMENT_ARM: Limit = Limit {
    field: "moment_arm",
    min: -0.5,
    max: 0.5,
    unit: "m",
};

impl MtuParameters {
    /// Checks the parameters against the plausibility limits of this module; the error names
    /// the MTU, the field, the value and the range.
    pub fn check_plausible(&self) -> Result<()> {
        let checks = [
            (MAX_ISOMETRIC_FORCE, self.max_isometric_force),
            (OPTIMAL_FIBER_LENGTH, self.optimal_fiber_length),
            (TENDON_SLACK_LENGTH, self.tendon_slack_length),
            (PENNATION_ANGLE_AT_OPTIMAL, self.pennation_angle_at_optimal),
            (MAX_CONTRACTION_VELOCITY, self.max_contraction_velocity),
            (STRENGTH, self.strength),
        ];
        for (limit, value) in checks {
            check(&self.name, &limit, value)?;
        }
        Ok(())
    }
}

/// A number for a message: plain for ordinary magnitudes, in exponent notation otherwise
/// (`1e307`, not 308 digits).
pub fn short(value: f64) -> String {
    if value == 0.0 || (1e-4..1e7).contains(&value.abs()) {
        format!("{value}")
    } else {
        format!("{value:e}")
    }
}

/// Checks every value of a trace (one value per frame at `time`) against `limit`; the error
/// gives the first value outside, its frame and time, and the range.
pub fn check_trace(limit: &Limit, time: &[f64], values: &[f64]) -> Result<(), String> {
    match values.iter().position(|v| !limit.contains(*v)) {
        None => Ok(()),
        Some(i) => Err(format!(
            "{} = {} {} at frame {i}{} is outside the plausible range {}",
            limit.field,
            short(values[i]),
            limit.unit,
            time.get(i)
                .map_or_else(String::new, |t| format!(" (t = {t} s)")),
            limit.describe()
        )),
    }
}

/// Checks one value of MTU `mtu` against `limit`.
pub fn check(mtu: &str, limit: &Limit, value: f64) -> Result<()> {
    if limit.contains(value) {
        Ok(())
    } else {
        Err(HillError::Implausible {
            mtu: mtu.to_string(),
            field: limit.field,
            value,
            range: limit.describe(),
        })
    }
}

/// Checks the ordinates of a force curve (normalised force as a function of length,
/// velocity or strain): every one finite and non-negative, and at least one positive. A
/// negative curve would give negative (pushing) muscle forces everywhere.
pub fn check_curve_values(curve: &'static str, y: &[f64]) -> Result<()> {
    if let Some((i, v)) = y
        .iter()
        .enumerate()
        .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
    {
        return Err(HillError::InvalidCurve {
            curve,
            reason: format!(
                "point {} has the normalised force {v}: a muscle's force curves are never \
                 negative",
                i + 1
            ),
        });
    }
    if !y.iter().any(|v| *v > 0.0) {
        return Err(HillError::InvalidCurve {
            curve,
            reason: "every point is 0: the muscle would never produce force".into(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn real_models_pass_and_absurd_values_are_named() {
        // gait2392's extremes and Rajagopal's soleus.
        for p in [
            MtuParameters::new("sar_r", 156.0, 0.52, 0.1, 0.0),
            MtuParameters::new("soleus_r", 6194.84, 0.044, 0.277, 0.4222),
            MtuParameters::new("flex_hal_r", 322.0, 0.043, 0.425, 0.17),
        ] {
            p.check_plausible().unwrap();
        }
        let cases = [
            (
                MtuParameters::new("a", 1e307, 0.05, 0.25, 0.1),
                "max_isometric_force",
            ),
            (
                MtuParameters::new("a", 100.0, 5.0, 0.25, 0.1),
                "optimal_fiber_length",
            ),
            (
                MtuParameters::new("a", 100.0, 0.05, 2.0, 0.1),
                "tendon_slack_length",
            ),
            (
                MtuParameters::new("a", 100.0, 0.05, 0.2, 0.1).with_strength(100.0),
                "strength",
            ),
        ];
        for (p, field) in cases {
            let err = p.check_plausible().unwrap_err().to_string();
            assert!(err.contains(field) && err.contains("MTU 'a'"), "{err}");
        }
    }

    #[test]
    fn negative_or_zero_curves_are_refused() {
        assert!(check_curve_values("activeForceLength", &[0.0, 1.0, 0.0]).is_ok());
        let err = check_curve_values("activeForceLength", &[0.0, -1.0, 0.0]).unwrap_err();
        assert!(err.to_string().contains("point 2"), "{err}");
        assert!(check_curve_values("forceVelocity", &[0.0, 0.0]).is_err());
    }
}
