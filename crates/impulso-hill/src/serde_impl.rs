//! Reading [`MtuParameters`] validates them (the `serde` feature).

use crate::{HillError, MtuParameters};

fn default_max_contraction_velocity() -> f64 {
    10.0
}

fn default_strength() -> f64 {
    1.0
}

fn default_optimal_length_change() -> f64 {
    0.15
}

/// The parameters as written, before [`MtuParameters::validate`]; the defaults are
/// [`MtuParameters::new`]'s.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct UncheckedMtuParameters {
    name: String,
    max_isometric_force: f64,
    optimal_fiber_length: f64,
    tendon_slack_length: f64,
    pennation_angle_at_optimal: f64,
    #[serde(default = "default_max_contraction_velocity")]
    max_contraction_velocity: f64,
    #[serde(default)]
    damping: f64,
    #[serde(default = "default_strength")]
    strength: f64,
    #[serde(default = "default_optimal_length_change")]
    optimal_length_change: f64,
}

impl TryFrom<UncheckedMtuParameters> for MtuParameters {
    type Error = HillError;

    fn try_from(u: UncheckedMtuParameters) -> Result<Self, HillError> {
        let p = MtuParameters::new(
            u.name,
            u.max_isometric_force,
            u.optimal_fiber_length,
            u.tendon_slack_length,
            u.pennation_angle_at_optimal,
        )
        .with_max_contraction_velocity(u.max_contraction_velocity)
        .with_damping(u.damping)
        .with_strength(u.strength)
        .with_optimal_length_change(u.optimal_length_change);
        p.validate()?;
        Ok(p)
    }
}

#[cfg(test)]
mod tests {
    use crate::{MtuParameters, TendonModel};

    #[test]
    fn reading_validates_and_fills_the_defaults() {
        let p: MtuParameters = serde_json::from_str(
            r#"{"name": "soleus_r", "max_isometric_force": 3549, "optimal_fiber_length": 0.05,
                "tendon_slack_length": 0.25, "pennation_angle_at_optimal": 0.4363}"#,
        )
        .unwrap();
        assert_eq!(
            p,
            MtuParameters::new("soleus_r", 3549.0, 0.05, 0.25, 0.4363)
        );
        let back: MtuParameters =
            serde_json::from_str(&serde_json::to_string(&p.clone().with_damping(0.1)).unwrap())
                .unwrap();
        assert_eq!(back, p.clone().with_damping(0.1));
        for (json, needle) in [
            (
                r#"{"name": "sol", "max_isometric_force": 3549, "optimal_fiber_length": 0.05,
                    "tendon_slack_length": 0.25, "pennation_angle_at_optimal": 0.4363,
                    "damping": -1}"#,
                "MTU 'sol': invalid damping = -1: must be >= 0",
            ),
            (
                r#"{"name": "sol", "max_isometric_force": 3549, "optimal_fiber_length": 0.05,
                    "pennation_angle_at_optimal": 0.4363}"#,
                "missing field `tendon_slack_length`",
            ),
            (
                r#"{"name": "sol", "max_isometric_force": 3549, "optimal_fiber_length": 0.05,
                    "tendon_slack_length": 0.25, "pennation_angle_at_optimal": 0.4363,
                    "strenght": 2}"#,
                "unknown field `strenght`",
            ),
        ] {
            let e = serde_json::from_str::<MtuParameters>(json).unwrap_err();
            assert!(e.to_string().contains(needle), "{needle}: {e}");
        }
        let tendon: TendonModel = serde_json::from_str(r#""elastic_equilibrium""#).unwrap();
        assert_eq!(tendon, TendonModel::ElasticEquilibrium);
        assert_eq!(
            serde_json::to_string(&TendonModel::Rigid).unwrap(),
            r#""rigid""#
        );
    }

    proptest::proptest! {
        /// Any valid parameters read back exactly; any field made invalid is refused by name.
        #[test]
        fn valid_parameters_round_trip_and_invalid_ones_are_named(
            f_max in 1.0f64..1e4,
            l_opt in 0.01f64..0.5,
            l_ts in 0.01f64..0.6,
            pennation in 0.0f64..1.5,
            v_max in 0.5f64..20.0,
            damping in 0.0f64..0.5,
            strength in 0.1f64..3.0,
            gamma in 0.0f64..0.9,
            bad in 0usize..3,
        ) {
            let p = MtuParameters::new("m", f_max, l_opt, l_ts, pennation)
                .with_max_contraction_velocity(v_max)
                .with_damping(damping)
                .with_strength(strength)
                .with_optimal_length_change(gamma);
            let text = serde_json::to_string(&p).unwrap();
            proptest::prop_assert_eq!(serde_json::from_str::<MtuParameters>(&text).unwrap(), p.clone());
            let (field, value) = [("damping", -damping - 0.1), ("strength", -strength), ("max_isometric_force", 0.0)][bad];
            let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
            v[field] = serde_json::json!(value);
            let e = serde_json::from_value::<MtuParameters>(v).unwrap_err().to_string();
            proptest::prop_assert!(e.contains(&format!("invalid {field}")), "{}", e);
        }
    }
}
