//! One tensor-product cubic B-spline over 1 to 4 joint angles.
//!
//! `l(q) = Σ_k c_k Π_i B_{k_i}(q_i)` with `k_i = 0..n_i + 2` ([`crate::axis`]). Coefficients are
//! stored with axis 0 varying fastest, `index = k_0 + (n_0 + 3)·(k_1 + (n_1 + 3)·(k_2 + …))`,
//! which is CEINMS-RT's order, so its files are read as they are.

use crate::axis::{Axis, Basis, Clamp};
use crate::collocation::{EndCondition, Interpolator, apply_along_axis};
use crate::error::{KinematicsError, Result, ensure_finite};

/// The most axes a spline may have (SPEC §8: an MTU spans at most 4 DOFs of the leg).
pub const MAX_DIMS: usize = 4;

/// A tensor-product uniform cubic B-spline over 1 to [`MAX_DIMS`] axes.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "SplineFields", into = "SplineFields")
)]
pub struct TensorSpline {
    axes: Vec<Axis>,
    coefficients: Vec<f64>,
}

#[cfg(feature = "serde")]
#[derive(serde::Serialize, serde::Deserialize)]
struct SplineFields {
    axes: Vec<Axis>,
    coefficients: Vec<f64>,
}

#[cfg(feature = "serde")]
impl TryFrom<SplineFields> for TensorSpline {
    type Error = KinematicsError;
    fn try_from(f: SplineFields) -> Result<Self> {
        TensorSpline::new(f.axes, f.coefficients)
    }
}

#[cfg(feature = "serde")]
impl From<TensorSpline> for SplineFields {
    fn from(s: TensorSpline) -> Self {
        SplineFields {
            axes: s.axes,
            coefficients: s.coefficients,
        }
    }
}

/// Number of coefficients of a spline over `axes`: `Π (n_i + 3)`.
pub fn n_coefficients(axes: &[Axis]) -> usize {
    axes.iter().map(Axis::n_coefficients).product()
}

/// Number of grid nodes over `axes`: `Π (n_i + 1)`.
pub fn n_nodes(axes: &[Axis]) -> usize {
    axes.iter().map(Axis::n_nodes).product()
}

/// Strides of the coefficient array along each axis (axis 0 fastest).
pub(crate) fn strides(axes: &[Axis]) -> [usize; MAX_DIMS] {
    let mut s = [0; MAX_DIMS];
    let mut stride = 1;
    for (i, a) in axes.iter().enumerate() {
        s[i] = stride;
        stride *= a.n_coefficients();
    }
    s
}

/// The strides as the SIMD kernel takes them ([`crate::lanes`]): `u32`, which they fit, as
/// [`TensorSpline::new`] and `MtuKinematics::new` accept at most `u32::MAX` coefficients.
pub(crate) fn lane_strides(strides: [usize; MAX_DIMS]) -> [u32; MAX_DIMS] {
    strides.map(|s| u32::try_from(s).unwrap_or(u32::MAX))
}

/// The most coefficients a spline or a set of splines may have (32 GB): the SIMD kernel
/// indexes them with `u32` strides.
pub(crate) const MAX_COEFFICIENTS: usize = u32::MAX as usize;

fn check_dims(dims: usize) -> Result<()> {
    if (1..=MAX_DIMS).contains(&dims) {
        Ok(())
    } else {
        Err(KinematicsError::invalid(
            "number of spline axes",
            dims,
            format!("valid range 1..={MAX_DIMS}"),
        ))
    }
}

impl TensorSpline {
    /// A spline from its axes and coefficients (axis 0 fastest). Fails unless there are 1 to 4
    /// axes, exactly `Π (n_i + 3)` coefficients, all finite.
    pub fn new(axes: Vec<Axis>, coefficients: Vec<f64>) -> Result<Self> {
        check_dims(axes.len())?;
        let expected = n_coefficients(&axes);
        if expected > MAX_COEFFICIENTS {
            return Err(KinematicsError::invalid(
                "spline coefficients",
                expected,
                format!("at most {MAX_COEFFICIENTS}"),
            ));
        }
        if coefficients.len() != expected {
            return Err(KinematicsError::LengthMismatch {
                what: "spline coefficients".into(),
                expected,
                found: coefficients.len(),
            });
        }
        for (i, &c) in coefficients.iter().enumerate() {
            ensure_finite(c, || format!("spline coefficient {i}"))?;
        }
        Ok(TensorSpline { axes, coefficients })
    }

    /// The spline that interpolates `values` at the grid nodes of `axes` (node `j_0` of axis 0
    /// varying fastest, as the coefficients), with `end` conditions on every axis. The system
    /// is solved dimension by dimension ([`crate::collocation`]).
    pub fn interpolate(axes: Vec<Axis>, values: &[f64], end: EndCondition) -> Result<Self> {
        check_dims(axes.len())?;
        let expected = n_nodes(&axes);
        if values.len() != expected {
            return Err(KinematicsError::LengthMismatch {
                what: "grid values".into(),
                expected,
                found: values.len(),
            });
        }
        for (i, &v) in values.iter().enumerate() {
            ensure_finite(v, || format!("grid value {i}"))?;
        }
        let mut shape: Vec<usize> = axes.iter().map(Axis::n_nodes).collect();
        let mut data = values.to_vec();
        for (k, axis) in axes.iter().enumerate() {
            let op = Interpolator::new(axis.intervals(), end)
                .map_err(|e| context(e, &format!("axis {k}")))?;
            data = apply_along_axis(&data, &shape, k, &op);
            shape[k] = axis.n_coefficients();
        }
        TensorSpline::new(axes, data)
    }

    /// The axes.
    pub fn axes(&self) -> &[Axis] {
        &self.axes
    }

    /// Number of axes (1 to 4).
    pub fn dims(&self) -> usize {
        self.axes.len()
    }

    /// The coefficients (axis 0 fastest).
    pub fn coefficients(&self) -> &[f64] {
        &self.coefficients
    }

    /// The value at `q` (one angle per axis, radians, clamped into the axes) and its
    /// derivative along each axis, written into `gradient[..dims]`; the returned flag is
    /// `true` when some angle was clamped. Fails on a wrong length or a non-finite angle.
    pub fn evaluate(&self, q: &[f64], gradient: &mut [f64]) -> Result<(f64, bool)> {
        let dims = self.dims();
        for (what, len) in [("angles", q.len()), ("gradient", gradient.len())] {
            if len < dims {
                return Err(KinematicsError::LengthMismatch {
                    what: what.into(),
                    expected: dims,
                    found: len,
                });
            }
        }
        let mut bases = [self.axes[0].basis(0.0); MAX_DIMS];
        let mut clamped = false;
        for (i, axis) in self.axes.iter().enumerate() {
            ensure_finite(q[i], || format!("angle of axis {i}"))?;
            bases[i] = axis.basis(q[i]);
            clamped |= bases[i].clamp != Clamp::Inside;
        }
        Ok((self.evaluate_bases(&bases, gradient), clamped))
    }

    /// The value alone at `q` (see [`TensorSpline::evaluate`]).
    pub fn value(&self, q: &[f64]) -> Result<f64> {
        let mut g = [0.0; MAX_DIMS];
        Ok(self.evaluate(q, &mut g)?.0)
    }

    fn evaluate_bases(&self, bases: &[Basis; MAX_DIMS], gradient: &mut [f64]) -> f64 {
        let s = strides(&self.axes);
        let base: usize = (0..self.dims()).map(|i| bases[i].first * s[i]).sum();
        let refs = [&bases[0], &bases[1], &bases[2], &bases[3]];
        // The SIMD kernel, as `MtuKinematics::evaluate`: a set and its splines agree exactly.
        crate::lanes::run(crate::lanes::Kernel {
            dims: self.dims(),
            coefficients: &self.coefficients[base..],
            strides: &lane_strides(s),
            bases: &refs,
            gradient,
        })
    }
}

/// Prefixes the name of an [`KinematicsError::InvalidParameter`] with `what`.
pub(crate) fn context(error: KinematicsError, what: &str) -> KinematicsError {
    match error {
        KinematicsError::InvalidParameter {
            name,
            value,
            reason,
        } => KinematicsError::InvalidParameter {
            name: format!("{name} of {what}"),
            value,
            reason,
        },
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(axes: &[Axis], f: impl Fn(&[f64]) -> f64) -> Vec<f64> {
        let total = n_nodes(axes);
        let mut out = Vec::with_capacity(total);
        let mut q = vec![0.0; axes.len()];
        for flat in 0..total {
            let mut rest = flat;
            for (i, a) in axes.iter().enumerate() {
                q[i] = a.node(rest % a.n_nodes());
                rest /= a.n_nodes();
            }
            out.push(f(&q));
        }
        out
    }

    #[test]
    fn a_tensor_cubic_is_reproduced_with_its_gradient() {
        let axes = vec![
            Axis::new(-1.0, 1.0, 4).unwrap(),
            Axis::new(0.0, 2.0, 3).unwrap(),
            Axis::new(-0.5, 0.5, 5).unwrap(),
        ];
        let f = |q: &[f64]| q[0].powi(3) * q[1] - 2.0 * q[1].powi(2) * q[2] + q[2].powi(3) + 0.3;
        let df = |q: &[f64]| {
            [
                3.0 * q[0].powi(2) * q[1],
                q[0].powi(3) - 4.0 * q[1] * q[2],
                -2.0 * q[1].powi(2) + 3.0 * q[2].powi(2),
            ]
        };
        assert!(
            TensorSpline::interpolate(axes.clone(), &[0.0; 3], EndCondition::NotAKnot).is_err()
        );
        let s = TensorSpline::interpolate(axes.clone(), &grid(&axes, f), EndCondition::NotAKnot)
            .unwrap();
        let mut g = [0.0; 3];
        for q in [[0.13, 1.7, -0.41], [-0.99, 0.01, 0.5], [0.5, 1.0, 0.0]] {
            let (v, clamped) = s.evaluate(&q, &mut g).unwrap();
            assert!(!clamped);
            assert!((v - f(&q)).abs() < 1e-12, "{v} vs {}", f(&q));
            for (a, b) in g.iter().zip(df(&q)) {
                assert!((a - b).abs() < 1e-11, "{a} vs {b}");
            }
        }
        let (_, clamped) = s.evaluate(&[2.0, 1.0, 0.0], &mut g).unwrap();
        assert!(clamped);
        assert!(s.evaluate(&[f64::NAN, 1.0, 0.0], &mut g).is_err());
    }

    #[test]
    fn wrong_coefficient_counts_are_rejected() {
        let axes = vec![Axis::new(0.0, 1.0, 3).unwrap()];
        assert!(TensorSpline::new(axes.clone(), vec![0.0; 5]).is_err());
        assert!(TensorSpline::new(axes.clone(), vec![f64::NAN; 6]).is_err());
        assert!(TensorSpline::new(vec![axes[0]; 5], vec![0.0; 6usize.pow(5)]).is_err());
    }
}
