//! Validated muscle parameters, as every OpenSim muscle class stores them.

use serde::{Deserialize, Serialize};

/// The five parameters every OpenSim muscle class (`Thelen2003Muscle`,
/// `Millard2012EquilibriumMuscle`, `RigidTendonMuscle`, `DeGrooteFregly2016Muscle`, …) has,
/// in SI units. Built through [`MuscleParameters::new`], which rejects values outside their
/// physical range, so a value of this type is always valid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawParameters")]
pub struct MuscleParameters {
    max_isometric_force: f64,
    optimal_fiber_length: f64,
    tendon_slack_length: f64,
    pennation_angle_at_optimal: f64,
    max_contraction_velocity: f64,
}

/// The unvalidated form, for deserialisation.
#[derive(Deserialize)]
struct RawParameters {
    max_isometric_force: f64,
    optimal_fiber_length: f64,
    tendon_slack_length: f64,
    pennation_angle_at_optimal: f64,
    max_contraction_velocity: f64,
}

impl TryFrom<RawParameters> for MuscleParameters {
    type Error = ParameterError;
    fn try_from(raw: RawParameters) -> Result<Self, ParameterError> {
        MuscleParameters::new(
            raw.max_isometric_force,
            raw.optimal_fiber_length,
            raw.tendon_slack_length,
            raw.pennation_angle_at_optimal,
            raw.max_contraction_velocity,
        )
    }
}

/// A parameter outside its valid range: which one, its value and the range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid {field} = {value}: {reason}")]
pub struct ParameterError {
    /// The parameter, as OpenSim names it.
    pub field: &'static str,
    /// The rejected value.
    pub value: f64,
    /// The valid range.
    pub reason: &'static str,
}

/// OpenSim's defaults when a muscle does not state a parameter (class `Muscle` in OpenSim 4.6).
pub const DEFAULT_PARAMETERS: [(&str, f64); 5] = [
    ("max_isometric_force", 1000.0),
    ("optimal_fiber_length", 0.1),
    ("tendon_slack_length", 0.2),
    ("pennation_angle_at_optimal", 0.0),
    ("max_contraction_velocity", 10.0),
];

impl MuscleParameters {
    /// Validates and builds the parameters: maximum isometric force in N (≥ 0), optimal fibre
    /// length in m (> 0), tendon slack length in m (≥ 0), pennation angle at optimal fibre
    /// length in rad (in [0, π/2)), maximum contraction velocity in optimal fibre lengths per
    /// second (> 0). All must be finite.
    pub fn new(
        max_isometric_force: f64,
        optimal_fiber_length: f64,
        tendon_slack_length: f64,
        pennation_angle_at_optimal: f64,
        max_contraction_velocity: f64,
    ) -> Result<Self, ParameterError> {
        let check = |field: &'static str, value: f64, ok: bool, reason: &'static str| {
            if value.is_finite() && ok {
                Ok(())
            } else {
                Err(ParameterError {
                    field,
                    value,
                    reason,
                })
            }
        };
        check(
            "max_isometric_force",
            max_isometric_force,
            max_isometric_force >= 0.0,
            "must be a finite force >= 0 N",
        )?;
        check(
            "optimal_fiber_length",
            optimal_fiber_length,
            optimal_fiber_length > 0.0,
            "must be a finite length > 0 m",
        )?;
        check(
            "tendon_slack_length",
            tendon_slack_length,
            tendon_slack_length >= 0.0,
            "must be a finite length >= 0 m",
        )?;
        check(
            "pennation_angle_at_optimal",
            pennation_angle_at_optimal,
            (0.0..std::f64::consts::FRAC_PI_2).contains(&pennation_angle_at_optimal),
            "must be an angle in [0, pi/2) rad",
        )?;
        check(
            "max_contraction_velocity",
            max_contraction_velocity,
            max_contraction_velocity > 0.0,
            "must be > 0 optimal fibre lengths per second",
        )?;
        Ok(MuscleParameters {
            max_isometric_force,
            optimal_fiber_length,
            tendon_slack_length,
            pennation_angle_at_optimal,
            max_contraction_velocity,
        })
    }

    /// Maximum isometric force, N.
    pub fn max_isometric_force(&self) -> f64 {
        self.max_isometric_force
    }

    /// Optimal fibre length, m.
    pub fn optimal_fiber_length(&self) -> f64 {
        self.optimal_fiber_length
    }

    /// Tendon slack length, m.
    pub fn tendon_slack_length(&self) -> f64 {
        self.tendon_slack_length
    }

    /// Pennation angle at optimal fibre length, rad.
    pub fn pennation_angle_at_optimal(&self) -> f64 {
        self.pennation_angle_at_optimal
    }

    /// Maximum contraction velocity, optimal fibre lengths per second.
    pub fn max_contraction_velocity(&self) -> f64 {
        self.max_contraction_velocity
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_enforced() {
        assert!(MuscleParameters::new(1000.0, 0.1, 0.2, 0.1, 10.0).is_ok());
        let err = MuscleParameters::new(1000.0, 0.0, 0.2, 0.1, 10.0).unwrap_err();
        assert_eq!(err.field, "optimal_fiber_length");
        let err = MuscleParameters::new(1000.0, 0.1, 0.2, 1.6, 10.0).unwrap_err();
        assert_eq!(err.field, "pennation_angle_at_optimal");
        assert!(err.to_string().contains("[0, pi/2)"));
        assert!(MuscleParameters::new(f64::NAN, 0.1, 0.2, 0.0, 10.0).is_err());
        assert!(MuscleParameters::new(1.0, 0.1, -0.2, 0.0, 10.0).is_err());
        assert!(MuscleParameters::new(1.0, 0.1, 0.2, 0.0, 0.0).is_err());
    }

    #[test]
    fn serde_validates() {
        let p = MuscleParameters::new(1169.0, 0.114, 0.31, 0.0873, 10.0).unwrap();
        let json = serde_json::to_string(&p).unwrap();
        assert!(json.contains("\"tendon_slack_length\":0.31"));
        let back: MuscleParameters = serde_json::from_str(&json).unwrap();
        assert_eq!(back, p);
        let bad = json.replace("0.114", "-1");
        assert!(serde_json::from_str::<MuscleParameters>(&bad).is_err());
    }
}
