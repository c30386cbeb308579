//! Per-MTU musculotendon parameters and their valid ranges.

use crate::{HillError, Result};

/// The parameters of one musculotendon unit (OpenSim property names; CEINMS's in the docs).
///
/// Plain data: [`crate::Mtu::new`] validates it, naming the MTU and the field. With the
/// `serde` feature it reads and writes with these field names (`max_contraction_velocity`,
/// `damping`, `strength` and `optimal_length_change` may be left out: [`MtuParameters::new`]'s
/// defaults), and reading validates it ([`MtuParameters::validate`]).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "crate::serde_impl::UncheckedMtuParameters")
)]
pub struct MtuParameters {
    /// The MTU's name (e.g. `soleus_r`), used in every error.
    pub name: String,
    /// `F_max`, N (> 0). CEINMS `maxIsometricForce`.
    pub max_isometric_force: f64,
    /// `l_opt`, m (> 0). CEINMS `optimalFibreLength`.
    pub optimal_fiber_length: f64,
    /// `l_ts`, m (> 0). CEINMS `tendonSlackLength`.
    pub tendon_slack_length: f64,
    /// `φ0`, rad, in `[0, π/2)`. CEINMS `pennationAngle`.
    pub pennation_angle_at_optimal: f64,
    /// `v_max`, optimal fibre lengths per second (> 0; 10 by default).
    /// CEINMS `maxContractionVelocity`.
    pub max_contraction_velocity: f64,
    /// `δ`, the damping coefficient on normalised fibre velocity (≥ 0; 0 reproduces the
    /// paper's Eq. 4, CEINMS uses 0.1–0.5). CEINMS `damping`.
    pub damping: f64,
    /// `s`, the strength coefficient (> 0; 1 by default). Scales `F_max` everywhere: the
    /// fibre forces and the tendon force. CEINMS `strengthCoefficient`.
    pub strength: f64,
    /// `γ` of the activation-dependent optimal fibre length `l_opt(a) = l_opt (1 + γ (1 − a))`
    /// (in `[0, 1)`; 0.15 by default). CEINMS `percentageChange`.
    pub optimal_length_change: f64,
}

/// A field's name, its value, the test it must pass and the valid range in words.
type Check = (&'static str, f64, fn(f64) -> bool, &'static str);

impl MtuParameters {
    /// An MTU with `v_max = 10 l_opt/s`, no damping, strength 1 and `γ = 0.15`.
    pub fn new(
        name: impl Into<String>,
        max_isometric_force: f64,
        optimal_fiber_length: f64,
        tendon_slack_length: f64,
        pennation_angle_at_optimal: f64,
    ) -> Self {
        MtuParameters {
            name: name.into(),
            max_isometric_force,
            optimal_fiber_length,
            tendon_slack_length,
            pennation_angle_at_optimal,
            max_contraction_velocity: 10.0,
            damping: 0.0,
            strength: 1.0,
            optimal_length_change: 0.15,
        }
    }

    /// Sets `v_max` (optimal fibre lengths per second).
    pub fn with_max_contraction_velocity(mut self, v: f64) -> Self {
        self.max_contraction_velocity = v;
        self
    }

    /// Sets the damping `δ`.
    pub fn with_damping(mut self, damping: f64) -> Self {
        self.damping = damping;
        self
    }

    /// Sets the strength coefficient `s`.
    pub fn with_strength(mut self, strength: f64) -> Self {
        self.strength = strength;
        self
    }

    /// Sets `γ` of the activation-dependent optimal fibre length.
    pub fn with_optimal_length_change(mut self, gamma: f64) -> Self {
        self.optimal_length_change = gamma;
        self
    }

    /// Checks every range; the error names the MTU and the field.
    pub fn validate(&self) -> Result<()> {
        let fields: [Check; 8] = [
            (
                "max_isometric_force",
                self.max_isometric_force,
                |v| v > 0.0,
                "> 0 N",
            ),
            (
                "optimal_fiber_length",
                self.optimal_fiber_length,
                |v| v > 0.0,
                "> 0 m",
            ),
            (
                "tendon_slack_length",
                self.tendon_slack_length,
                |v| v > 0.0,
                "> 0 m",
            ),
            (
                "pennation_angle_at_optimal",
                self.pennation_angle_at_optimal,
                |v| (0.0..std::f64::consts::FRAC_PI_2).contains(&v),
                "in [0, pi/2) rad",
            ),
            (
                "max_contraction_velocity",
                self.max_contraction_velocity,
                |v| v > 0.0,
                "> 0 optimal fibre lengths per second",
            ),
            ("damping", self.damping, |v| v >= 0.0, ">= 0"),
            ("strength", self.strength, |v| v > 0.0, "> 0"),
            (
                "optimal_length_change",
                self.optimal_length_change,
                |v| (0.0..1.0).contains(&v),
                "in [0, 1)",
            ),
        ];
        for (field, value, ok, range) in fields {
            if !(value.is_finite() && ok(value)) {
                return Err(HillError::InvalidParameter {
                    mtu: self.name.clone(),
                    field,
                    value,
                    range,
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_field_is_checked_by_name() {
        let good = MtuParameters::new("soleus_r", 3549.0, 0.05, 0.25, 0.4363);
        assert!(good.validate().is_ok());
        let cases: [(MtuParameters, &str); 9] = [
            (
                MtuParameters {
                    max_isometric_force: 0.0,
                    ..good.clone()
                },
                "max_isometric_force",
            ),
            (
                MtuParameters {
                    optimal_fiber_length: -0.1,
                    ..good.clone()
                },
                "optimal_fiber_length",
            ),
            (
                MtuParameters {
                    tendon_slack_length: f64::NAN,
                    ..good.clone()
                },
                "tendon_slack_length",
            ),
            (
                MtuParameters {
                    pennation_angle_at_optimal: 1.6,
                    ..good.clone()
                },
                "pennation_angle_at_optimal",
            ),
            (
                good.clone().with_max_contraction_velocity(0.0),
                "max_contraction_velocity",
            ),
            (good.clone().with_damping(-0.1), "damping"),
            (good.clone().with_strength(0.0), "strength"),
            (
                good.clone().with_optimal_length_change(1.0),
                "optimal_length_change",
            ),
            (good.clone().with_strength(f64::INFINITY), "strength"),
        ];
        for (p, name) in cases {
            match p.validate() {
                Err(HillError::InvalidParameter { mtu, field, .. }) => {
                    assert_eq!((mtu.as_str(), field), ("soleus_r", name));
                }
                other => panic!("{name}: {other:?}"),
            }
        }
        let msg = good.with_damping(-1.0).validate().unwrap_err().to_string();
        assert_eq!(msg, "MTU 'soleus_r': invalid damping = -1: must be >= 0");
    }
}
