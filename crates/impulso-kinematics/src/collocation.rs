//! Interpolation on a uniform grid: from node values to B-spline coefficients.
//!
//! On one axis with `n` intervals, interpolating the `n + 1` node values `y_j` gives `n + 1`
//! equations in the `n + 3` coefficients (the basis at node `j` is 1, 4, 1 on `c_j, c_{j+1},
//! c_{j+2}`):
//!
//! ```text
//! c_j + 4 c_{j+1} + c_{j+2} = y_j,   j = 0..n,
//! ```
//!
//! and two end conditions close the system ([`EndCondition`]). The (n + 3) × (n + 3) system is
//! factorised once (LU with partial pivoting) into the operator `S = A⁻¹R` that maps node
//! values to coefficients; a tensor-product grid is then solved *dimension by dimension*
//! (de Boor 1979): `S_0` along every line of axis 0, then `S_1` along axis 1 of the result,
//! and so on, which is exactly the solution of the full tensor interpolation system.

use faer::Mat;
use faer::linalg::solvers::Solve as _;

use crate::error::{KinematicsError, Result};

/// The two conditions that complete the interpolation system on each axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum EndCondition {
    /// Continuous third derivative at the second and the last-but-one node (de Boor's
    /// "not-a-knot"; MATLAB `spline`, scipy `CubicSpline`): `c_0 − 4c_1 + 6c_2 − 4c_3 + c_4 = 0`
    /// and the same at the other end. Reproduces cubics exactly, so the error is O(h⁴) up to
    /// the bounds. Needs at least 3 intervals. The default.
    #[default]
    NotAKnot,
    /// CEINMS-RT's (`MTUSpline<1>::computeCoefficients`): the second derivative at each end
    /// equals the second difference of the three end node values, `6(c_0 − 2c_1 + c_2)/h² =
    /// (y_0 − 2y_1 + y_2)/h²`. Reproduces quadratics; O(h³) near the bounds. Needs at least 2
    /// intervals. Use it to reproduce CEINMS-RT coefficient files.
    CeinmsRt,
}

impl EndCondition {
    /// Fewest intervals the condition works with.
    pub fn min_intervals(self) -> usize {
        match self {
            EndCondition::NotAKnot => 3,
            EndCondition::CeinmsRt => 2,
        }
    }
}

/// The node-values → coefficients operator of one axis, `(n + 3) × (n + 1)`, row-major.
#[derive(Debug, Clone)]
pub(crate) struct Interpolator {
    n_nodes: usize,
    n_coefficients: usize,
    matrix: Vec<f64>,
}

impl Interpolator {
    /// Builds the operator for `intervals` intervals and `end` conditions.
    pub(crate) fn new(intervals: usize, end: EndCondition) -> Result<Self> {
        if intervals < end.min_intervals() {
            return Err(KinematicsError::invalid(
                "intervals",
                intervals,
                format!(
                    "{end:?} end conditions need at least {}",
                    end.min_intervals()
                ),
            ));
        }
        let n = intervals;
        let (rows, cols) = (n + 3, n + 1);
        let mut a = Mat::<f64>::zeros(rows, rows);
        let mut r = Mat::<f64>::zeros(rows, cols);
        for j in 0..=n {
            a[(j, j)] = 1.0;
            a[(j, j + 1)] = 4.0;
            a[(j, j + 2)] = 1.0;
            r[(j, j)] = 1.0;
        }
        match end {
            EndCondition::NotAKnot => {
                for (row, start) in [(n + 1, 0), (n + 2, n - 2)] {
                    for (k, w) in [1.0, -4.0, 6.0, -4.0, 1.0].into_iter().enumerate() {
                        a[(row, start + k)] = w;
                    }
                }
            }
            EndCondition::CeinmsRt => {
                // Row, first coefficient, first node: c_0..c_2 with y_0..y_2 at the left end,
                // c_n..c_{n+2} with y_{n-2}..y_n at the right end.
                for (row, coefficient, node) in [(n + 1, 0, 0), (n + 2, n, n - 2)] {
                    for (k, w) in [1.0, -2.0, 1.0].into_iter().enumerate() {
                        a[(row, coefficient + k)] = w;
                        r[(row, node + k)] = w / 6.0;
                    }
                }
            }
        }
        let solution = a.partial_piv_lu().solve(&r);
        let mut matrix = Vec::with_capacity(rows * cols);
        for i in 0..rows {
            for j in 0..cols {
                matrix.push(solution[(i, j)]);
            }
        }
        if matrix.iter().any(|v| !v.is_finite()) {
            return Err(KinematicsError::invalid(
                "intervals",
                intervals,
                format!("the {end:?} interpolation system is singular"),
            ));
        }
        Ok(Interpolator {
            n_nodes: cols,
            n_coefficients: rows,
            matrix,
        })
    }
}

/// Applies `op` along `axis` of a tensor of shape `shape` (axis 0 varies fastest), turning that
/// dimension from `n + 1` node values into `n + 3` coefficients. Returns the new tensor; its
/// shape is `shape` with `shape[axis]` replaced by `n + 3`.
pub(crate) fn apply_along_axis(
    input: &[f64],
    shape: &[usize],
    axis: usize,
    op: &Interpolator,
) -> Vec<f64> {
    debug_assert_eq!(shape[axis], op.n_nodes);
    debug_assert_eq!(input.len(), shape.iter().product::<usize>());
    let inner: usize = shape[..axis].iter().product();
    let outer: usize = shape[axis + 1..].iter().product();
    let (m, k) = (op.n_coefficients, op.n_nodes);
    let mut out = vec![0.0; inner * m * outer];
    for o in 0..outer {
        let src = &input[o * k * inner..(o + 1) * k * inner];
        let dst = &mut out[o * m * inner..(o + 1) * m * inner];
        for (row, weights) in op.matrix.chunks_exact(k).enumerate() {
            let d = &mut dst[row * inner..(row + 1) * inner];
            for (node, &w) in weights.iter().enumerate() {
                if w == 0.0 {
                    continue;
                }
                let s = &src[node * inner..(node + 1) * inner];
                for (x, &y) in d.iter_mut().zip(s) {
                    *x += w * y;
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn coefficients(y: &[f64], end: EndCondition) -> Vec<f64> {
        let op = Interpolator::new(y.len() - 1, end).unwrap();
        apply_along_axis(y, &[y.len()], 0, &op)
    }

    #[test]
    fn interpolates_the_nodes() {
        let y: Vec<f64> = (0..8).map(|j| (j as f64 * 0.7).sin()).collect();
        for end in [EndCondition::NotAKnot, EndCondition::CeinmsRt] {
            let c = coefficients(&y, end);
            for (j, yj) in y.iter().enumerate() {
                let s = c[j] + 4.0 * c[j + 1] + c[j + 2];
                assert!((s - yj).abs() < 1e-13, "{end:?} node {j}");
            }
        }
    }

    #[test]
    fn end_conditions_hold() {
        let y: Vec<f64> = (0..7).map(|j| (j as f64).powi(4) * 0.01).collect();
        let c = coefficients(&y, EndCondition::NotAKnot);
        let n = y.len() - 1;
        let jump = |s: usize| c[s] - 4.0 * c[s + 1] + 6.0 * c[s + 2] - 4.0 * c[s + 3] + c[s + 4];
        assert!(jump(0).abs() < 1e-13 && jump(n - 2).abs() < 1e-13);
        let c = coefficients(&y, EndCondition::CeinmsRt);
        let left = 6.0 * (c[0] - 2.0 * c[1] + c[2]);
        assert!((left - (y[0] - 2.0 * y[1] + y[2])).abs() < 1e-13);
        let right = 6.0 * (c[n] - 2.0 * c[n + 1] + c[n + 2]);
        assert!((right - (y[n] - 2.0 * y[n - 1] + y[n - 2])).abs() < 1e-13);
    }

    #[test]
    fn too_few_intervals_are_rejected() {
        assert!(Interpolator::new(2, EndCondition::NotAKnot).is_err());
        assert!(Interpolator::new(2, EndCondition::CeinmsRt).is_ok());
        assert!(Interpolator::new(1, EndCondition::CeinmsRt).is_err());
    }
}
