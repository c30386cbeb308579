//! Per-MTU activation parameters and their valid ranges (Lloyd & Besier 2003; SPEC §6, §9).

/// Open interval of the filter coefficients `C1`, `C2`: poles `−C1`, `−C2` real, positive and
/// inside the unit circle, so the response is stable, non-oscillating and positive.
pub const FILTER_COEFFICIENT_RANGE: (f64, f64) = (-1.0, 0.0);

/// Range of the shape factor `A`: `(−3, 0]`. `A = 0` is accepted as the linear limit
/// `a = u` that the exponential form tends to (SPEC §6: "A → 0 is linear").
pub const SHAPE_FACTOR_RANGE: (f64, f64) = (-3.0, 0.0);

/// The three activation parameters of one MTU.
///
/// `C1`, `C2` define the recursive filter (`β1 = C1 + C2`, `β2 = C1·C2`, `α = 1 + β1 + β2`);
/// `shape_factor` is the `A` of the non-linearity `a = (e^{A·u} − 1)/(e^{A} − 1)`.
/// Plain data: [`crate::ActivationFilter::new`] validates it, naming the MTU and the field.
/// With the `serde` feature it reads and writes as `{"c1": …, "c2": …, "shape_factor": …}`;
/// reading checks `C1`, `C2` and that `A` is in the range of one of the non-linearities (the
/// error names the field), the non-linearity's own range being checked with the MTU.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "crate::serde_impl::UncheckedActivation")
)]
pub struct ActivationParameters {
    /// First filter coefficient, in `(−1, 0)`.
    pub c1: f64,
    /// Second filter coefficient, in `(−1, 0)`.
    pub c2: f64,
    /// Shape factor `A`, in `(−3, 0]`.
    pub shape_factor: f64,
}

impl ActivationParameters {
    /// CEINMS's uncalibrated starting point (and the paper's): `C1 = C2 = −0.5`, `A = −0.5`.
    pub const CEINMS_DEFAULT: ActivationParameters = ActivationParameters {
        c1: -0.5,
        c2: -0.5,
        shape_factor: -0.5,
    };

    /// The three values.
    pub fn new(c1: f64, c2: f64, shape_factor: f64) -> Self {
        ActivationParameters {
            c1,
            c2,
            shape_factor,
        }
    }

    /// Checks the ranges for the exponential non-linearity; the error names `mtu` and the
    /// offending field.
    pub fn validate(&self, mtu: &str) -> crate::Result<()> {
        self.validate_with(mtu, crate::ActivationShape::Exponential)
    }

    /// Checks the ranges for the non-linearity `kind` (the shape factor's range depends on it:
    /// [`SHAPE_FACTOR_RANGE`] or [`crate::PIECEWISE_SHAPE_FACTOR_RANGE`]).
    pub fn validate_with(&self, mtu: &str, kind: crate::ActivationShape) -> crate::Result<()> {
        let (lo, hi) = FILTER_COEFFICIENT_RANGE;
        for (field, value) in [("c1", self.c1), ("c2", self.c2)] {
            if !(value > lo && value < hi) {
                return Err(crate::ActivationError::InvalidParameter {
                    mtu: mtu.to_string(),
                    field,
                    value,
                    range: "(-1, 0)",
                });
            }
        }
        if kind == crate::ActivationShape::Piecewise {
            // The piecewise range (and the node solve) is checked by `PiecewiseShape::new`.
            return crate::PiecewiseShape::new(mtu, self.shape_factor).map(|_| ());
        }
        let (lo, hi) = SHAPE_FACTOR_RANGE;
        if !(self.shape_factor > lo && self.shape_factor <= hi) {
            return Err(crate::ActivationError::InvalidParameter {
                mtu: mtu.to_string(),
                field: "shape_factor",
                value: self.shape_factor,
                range: "(-3, 0]",
            });
        }
        Ok(())
    }
}

impl Default for ActivationParameters {
    fn default() -> Self {
        Self::CEINMS_DEFAULT
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ActivationError;

    #[test]
    fn ranges_are_enforced_with_named_fields() {
        assert!(
            ActivationParameters::CEINMS_DEFAULT
                .validate("soleus_r")
                .is_ok()
        );
        assert!(
            ActivationParameters::new(-0.95, -0.05, 0.0)
                .validate("x")
                .is_ok()
        );
        for (p, field) in [
            (ActivationParameters::new(0.0, -0.5, -0.5), "c1"),
            (ActivationParameters::new(-1.0, -0.5, -0.5), "c1"),
            (ActivationParameters::new(-0.5, 0.1, -0.5), "c2"),
            (ActivationParameters::new(-0.5, f64::NAN, -0.5), "c2"),
            (ActivationParameters::new(-0.5, -0.5, -3.0), "shape_factor"),
            (ActivationParameters::new(-0.5, -0.5, 0.2), "shape_factor"),
        ] {
            match p.validate("tib_ant_r") {
                Err(ActivationError::InvalidParameter { mtu, field: f, .. }) => {
                    assert_eq!(mtu, "tib_ant_r");
                    assert_eq!(f, field);
                }
                other => panic!("{p:?}: {other:?}"),
            }
        }
        let msg = ActivationParameters::new(-0.5, -0.5, 1.0)
            .validate("sol")
            .unwrap_err()
            .to_string();
        assert_eq!(
            msg,
            "MTU 'sol': invalid shape_factor = 1: must be in (-3, 0]"
        );
    }
}
