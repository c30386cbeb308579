//! CEINMS's calibration objective `minimizeTorqueError` (`MinTorqueError::calculate`):
//!
//! `f = Σ_trials Σ_{j ∈ calibrated DOFs} (SSE_j / var_j + P) / N`
//!
//! with `SSE_j = Σ_frames (M̂_j − M_j)²` against the external (inverse-dynamics) torque `M̂_j`,
//! `var_j` its sample variance over the trial (CEINMS's two-pass formula with the round-off
//! correction, `(Σ d² − (Σ d)²/N)/(N − 1)`), `P` the sum over frames and MTUs of every MTU's
//! penalty (`MTU::getPenalty`), and `N` the number of frames. Note that CEINMS adds the
//! penalty once **per calibrated DOF**.
//!
//! CEINMS indexes the variances by the position of the DOF among the calibrated ones but
//! reads them by its position in the trial; the two agree when the calibrated DOFs are the
//! subject's, in its order (as in every CEINMS example). Impulso uses each DOF's own variance.

use crate::error::{CeinmsError, Result};
use crate::run::{CeinmsModel, ScheduledTrial};

/// CEINMS's sample variance (`MinTorqueError::computeVariance`).
pub fn ceinms_variance(values: &[f64]) -> f64 {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let (mut squares, mut sum) = (0.0, 0.0);
    for v in values {
        squares += (v - mean) * (v - mean);
        sum += v - mean;
    }
    (squares - sum * sum / n) / (n - 1.0)
}

/// The objective on one prepared trial: the external torques and variances of its
/// calibrated DOFs.
#[derive(Debug, Clone, PartialEq)]
pub struct TorqueErrorObjective {
    /// Indices of the calibrated DOFs among the model's.
    dofs: Vec<usize>,
    /// Per calibrated DOF: the external torque at each frame.
    external: Vec<Vec<f64>>,
    /// Per calibrated DOF: the variance of its external torque.
    variance: Vec<f64>,
}

impl TorqueErrorObjective {
    /// The objective of `trial` (which must have external torques) for the DOFs named
    /// `dofs` of `model`.
    pub fn new(model: &CeinmsModel, trial: &ScheduledTrial, dofs: &[String]) -> Result<Self> {
        let torques = trial.external_torques.as_ref().ok_or_else(|| {
            CeinmsError::mismatch("the trial has no external torques to calibrate against")
        })?;
        if trial.frames() < 2 {
            return Err(CeinmsError::mismatch(
                "a calibration trial needs at least two frames",
            ));
        }
        let mut indices = Vec::with_capacity(dofs.len());
        let mut external = Vec::with_capacity(dofs.len());
        let mut variance = Vec::with_capacity(dofs.len());
        for name in dofs {
            let d = model
                .dofs()
                .iter()
                .position(|k| &k.name == name)
                .ok_or_else(|| CeinmsError::UnknownDof { dof: name.clone() })?;
            let var = ceinms_variance(&torques[d]);
            if var.is_nan() || var <= 0.0 {
                return Err(CeinmsError::ConstantTorque {
                    dof: name.clone(),
                    variance: var,
                });
            }
            indices.push(d);
            external.push(torques[d].clone());
            variance.push(var);
        }
        Ok(TorqueErrorObjective {
            dofs: indices,
            external,
            variance,
        })
    }

    /// The calibrated DOFs, as indices among the model's.
    pub fn dofs(&self) -> &[usize] {
        &self.dofs
    }

    /// The variance of each calibrated DOF's external torque.
    pub fn variances(&self) -> &[f64] {
        &self.variance
    }

    /// `SSE_j / var_j` for each calibrated DOF, from the model's torques (one vector per
    /// model DOF, one value per frame).
    pub fn normalised_errors(&self, torques: &[Vec<f64>]) -> Vec<f64> {
        self.dofs
            .iter()
            .zip(&self.external)
            .zip(&self.variance)
            .map(|((&d, external), var)| {
                let sse = torques[d]
                    .iter()
                    .zip(external)
                    .fold(0.0, |acc, (m, e)| acc + (e - m) * (e - m));
                sse / var
            })
            .collect()
    }

    /// The objective value from the model's torques and the trial's total penalty.
    pub fn evaluate(&self, torques: &[Vec<f64>], total_penalty: f64) -> f64 {
        let frames = self.external.first().map_or(1, Vec::len) as f64;
        self.normalised_errors(torques)
            .iter()
            .map(|e| (e + total_penalty) / frames)
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variance_is_the_sample_variance() {
        let v = [1.0, 2.0, 4.0, 7.0];
        // mean 3.5, squares 6.25 + 2.25 + 0.25 + 12.25 = 21, / 3
        assert!((ceinms_variance(&v) - 7.0).abs() < 1e-15);
    }
}
