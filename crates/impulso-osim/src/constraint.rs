//! `CoordinateCouplerConstraint`: a dependent coordinate that follows an independent one,
//! `q_d = s · f(q_i)` (Rajagopal's patellae: `knee_angle_r_beta` follows `knee_angle_r`).
//!
//! OpenSim's `computeMomentArm` about a coordinate sums the generalised forces of a unit
//! tension over the coordinates the constraints couple to it, weighted by the coupling
//! vector `C` its `MomentArmSolver` finds (the projection of a unit speed of the coordinate
//! onto the constraint manifold, divided by the coordinate's own speed). For a coupler
//! `q_d = s·f(q_i)`, with `k = s·f'(q_i)`: about `q_i`, `C` is 1 on `q_i` and `k_d` on every
//! coordinate `d` that follows it (the chain rule); about a dependent `q_d`, it is `1/k_d`
//! times the same vector.

use crate::function::Function;

/// One coupler.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Coupler {
    /// The constraint's name.
    pub name: String,
    /// Model index of the independent coordinate.
    pub independent: usize,
    /// Model index of the dependent coordinate.
    pub dependent: usize,
    /// `f`.
    pub function: Function,
    /// `s` (`scale_factor`).
    pub scale: f64,
}

impl Coupler {
    /// `(q_d, ∂q_d/∂q_i)` at the independent coordinate's value in `q`.
    pub fn eval(&self, q: &[f64]) -> (f64, f64) {
        let (value, slope) = self.function.eval(q[self.independent]);
        (self.scale * value, self.scale * slope)
    }
}

/// Sets every dependent coordinate of `couplers` in `q` from its independent one (indices
/// beyond `q` are left alone).
pub(crate) fn apply(couplers: &[Coupler], q: &mut [f64]) {
    for coupler in couplers {
        if coupler.independent < q.len() && coupler.dependent < q.len() {
            q[coupler.dependent] = coupler.eval(q).0;
        }
    }
}
