//! Reading [`ActivationParameters`] checks them (the `serde` feature).

use crate::params::{FILTER_COEFFICIENT_RANGE, SHAPE_FACTOR_RANGE};
use crate::{ActivationParameters, PIECEWISE_SHAPE_FACTOR_RANGE};

/// The parameters as written, before their ranges are checked.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct UncheckedActivation {
    c1: f64,
    c2: f64,
    shape_factor: f64,
}

impl TryFrom<UncheckedActivation> for ActivationParameters {
    type Error = String;

    /// `C1`, `C2` in `(−1, 0)`; `A` in `(−3, 0]` (exponential) or `(0, 0.12]` (piecewise).
    fn try_from(u: UncheckedActivation) -> Result<Self, String> {
        let (lo, hi) = FILTER_COEFFICIENT_RANGE;
        for (field, value) in [("c1", u.c1), ("c2", u.c2)] {
            if !(value > lo && value < hi) {
                return Err(format!("invalid {field} = {value}: must be in (-1, 0)"));
            }
        }
        let (lo, _) = SHAPE_FACTOR_RANGE;
        let (_, hi) = PIECEWISE_SHAPE_FACTOR_RANGE;
        if !(u.shape_factor > lo && u.shape_factor <= hi) {
            return Err(format!(
                "invalid shape_factor = {}: must be in (-3, 0] (exponential) or (0, 0.12] \
                 (piecewise)",
                u.shape_factor
            ));
        }
        Ok(ActivationParameters::new(u.c1, u.c2, u.shape_factor))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reading_checks_the_ranges_naming_the_field() {
        let p: ActivationParameters =
            serde_json::from_str(r#"{"c1": -0.3, "c2": -0.4, "shape_factor": -1.5}"#).unwrap();
        assert_eq!(p, ActivationParameters::new(-0.3, -0.4, -1.5));
        let text = serde_json::to_string(&p).unwrap();
        assert_eq!(text, r#"{"c1":-0.3,"c2":-0.4,"shape_factor":-1.5}"#);
        for (json, needle) in [
            (
                r#"{"c1": 0.3, "c2": -0.4, "shape_factor": -1.5}"#,
                "invalid c1 = 0.3",
            ),
            (
                r#"{"c1": -0.3, "c2": -1, "shape_factor": -1.5}"#,
                "invalid c2 = -1",
            ),
            (
                r#"{"c1": -0.3, "c2": -0.4, "shape_factor": 0.2}"#,
                "invalid shape_factor = 0.2",
            ),
            (
                r#"{"c1": -0.3, "c2": -0.4}"#,
                "missing field `shape_factor`",
            ),
            (
                r#"{"c1": -0.3, "c2": -0.4, "shape_factor": -1, "A": 1}"#,
                "unknown field `A`",
            ),
        ] {
            let e = serde_json::from_str::<ActivationParameters>(json).unwrap_err();
            assert!(e.to_string().contains(needle), "{needle}: {e}");
        }
        // The piecewise curve's range reads too.
        assert!(
            serde_json::from_str::<ActivationParameters>(
                r#"{"c1": -0.3, "c2": -0.4, "shape_factor": 0.1}"#
            )
            .is_ok()
        );
    }

    proptest::proptest! {
        /// Parameters in range read back exactly; a coefficient outside `(−1, 0)` is refused.
        #[test]
        fn in_range_round_trips_and_out_of_range_is_refused(
            c1 in -0.999f64..-0.001,
            c2 in -0.999f64..-0.001,
            shape in -2.999f64..0.12,
            outside in 0.0f64..2.0,
        ) {
            let p = ActivationParameters::new(c1, c2, shape);
            let text = serde_json::to_string(&p).unwrap();
            proptest::prop_assert_eq!(serde_json::from_str::<ActivationParameters>(&text).unwrap(), p);
            let bad = ActivationParameters::new(c1, outside, shape);
            let e = serde_json::from_str::<ActivationParameters>(&serde_json::to_string(&bad).unwrap())
                .unwrap_err()
                .to_string();
            proptest::prop_assert!(e.contains("invalid c2"), "{}", e);
        }
    }
}
