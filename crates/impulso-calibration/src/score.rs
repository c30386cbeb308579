//! The two objective functions, on moments already computed: SPEC §9's (Sartori et al. 2013)
//! and CEINMS 0.9's `minimizeTorqueError`.
//!
//! For calibration trial `k` with `n_k` scored frames, calibrated DOF `X`, experimental moment
//! `M̂` and predicted `M`, and `P_k` the sum over the simulated frames and the calibrated MTUs of
//! the per-frame fibre-length penalty (`impulso_hill::fiber_length_penalty`, plus
//! `impulso_hill::NO_ROOT_PENALTY` for a frame without elastic equilibrium):
//!
//! * [`ObjectiveKind::Sartori2013`]: `f = Σ_k [ Σ_X RMSE_kX / SD_kX + w P_k / n_k ]`, with
//!   `SD` the (population) standard deviation of `M̂` on the trial: every DOF weighs the same
//!   whatever its moment's size, as the paper asks, and a prediction equal to the mean of the
//!   experimental moment scores 1 per DOF and trial. The penalty is per simulated frame
//!   (`m_k` of them: the scored ones and any lead-in before them, see
//!   [`TrialScore::with_penalty_frames`]), summed over MTUs, weighted by `w`
//!   ([`ObjectiveSettings::penalty_weight`], 1 by default): `w P_k / m_k`.
//! * [`ObjectiveKind::Ceinms`]: `f = Σ_k [ Σ_X SSE_kX / var_kX + n_X w P_k ] / n_k` exactly as
//!   CEINMS 0.9's `MinTorqueError::calculate` sums it, with `var` the sample variance (n − 1)
//!   and the penalty counted once per calibrated DOF.

use serde::{Deserialize, Serialize};

use crate::error::{CalibrationError, Result};

/// Which objective function.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObjectiveKind {
    /// SPEC §9: Σ over trials and DOFs of RMSE / SD, plus the mean penalty per frame.
    #[default]
    Sartori2013,
    /// CEINMS 0.9 `minimizeTorqueError`: Σ over trials of (Σ_DOF SSE / variance + n_DOF ·
    /// penalty) / frames.
    Ceinms,
}

/// The objective and its penalty weight, unchecked.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ObjectiveSettings {
    /// Which objective.
    pub kind: ObjectiveKind,
    /// `w`, the weight of the fibre-length penalty (finite, ≥ 0; 1 is the paper's and
    /// CEINMS's).
    pub penalty_weight: f64,
}

impl Default for ObjectiveSettings {
    fn default() -> Self {
        ObjectiveSettings {
            kind: ObjectiveKind::Sartori2013,
            penalty_weight: 1.0,
        }
    }
}

impl ObjectiveSettings {
    /// Checks the weight.
    pub fn check(&self) -> Result<()> {
        if !(self.penalty_weight.is_finite() && self.penalty_weight >= 0.0) {
            return Err(CalibrationError::setting(
                "penalty_weight",
                self.penalty_weight,
                "must be finite and >= 0",
            ));
        }
        Ok(())
    }
}

/// The experimental moments of one calibration trial on the calibrated DOFs and what each
/// DOF's error is divided by.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialScore {
    /// `M̂[dof][frame]` over the scored frames.
    experimental: Vec<Vec<f64>>,
    /// Per DOF: `1/SD` (Sartori) or `1/var` (CEINMS).
    inverse_scale: Vec<f64>,
    frames: usize,
    penalty_frames: usize,
    settings: ObjectiveSettings,
}

impl TrialScore {
    /// Prepares the scoring of one trial: `experimental[d]` is DOF `dofs[d]`'s inverse-dynamics
    /// moment over the scored frames. Errors when a DOF's moment is constant (its error could
    /// not be normalised) or when there are fewer than two frames.
    pub fn new(
        trial: &str,
        dofs: &[String],
        experimental: Vec<Vec<f64>>,
        settings: ObjectiveSettings,
    ) -> Result<Self> {
        settings.check()?;
        let frames = experimental.first().map_or(0, Vec::len);
        if frames < 2 {
            return Err(CalibrationError::InvalidTrial {
                trial: trial.into(),
                reason: format!("{frames} scored frames: at least 2 are needed"),
            });
        }
        let mut inverse_scale = Vec::with_capacity(dofs.len());
        for (d, m) in experimental.iter().enumerate() {
            if m.len() != frames || m.iter().any(|v| !v.is_finite()) {
                return Err(CalibrationError::InvalidTrial {
                    trial: trial.into(),
                    reason: format!(
                        "the moment of {} has {} frames (expected {frames}) or a non-finite value",
                        dofs[d],
                        m.len()
                    ),
                });
            }
            let n = frames as f64;
            let mean = m.iter().sum::<f64>() / n;
            let ss: f64 = m.iter().map(|v| (v - mean) * (v - mean)).sum();
            if ss <= 0.0 || !ss.is_finite() {
                return Err(CalibrationError::InvalidTrial {
                    trial: trial.into(),
                    reason: format!(
                        "the inverse-dynamics moment of {} is constant: its error cannot be normalised",
                        dofs[d]
                    ),
                });
            }
            inverse_scale.push(match settings.kind {
                ObjectiveKind::Sartori2013 => 1.0 / (ss / n).sqrt(),
                ObjectiveKind::Ceinms => (n - 1.0) / ss,
            });
        }
        Ok(TrialScore {
            experimental,
            inverse_scale,
            frames,
            penalty_frames: frames,
            settings,
        })
    }

    /// The penalty is summed over `frames` simulated frames (the scored ones and a lead-in
    /// before them): the per-frame penalty of [`ObjectiveKind::Sartori2013`] divides by them.
    /// By default, the scored frames.
    pub fn with_penalty_frames(mut self, frames: usize) -> Self {
        self.penalty_frames = frames.max(1);
        self
    }

    /// Scored frames.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Number of calibrated DOFs.
    pub fn dofs(&self) -> usize {
        self.experimental.len()
    }

    /// `M̂` of DOF `d` over the scored frames.
    ///
    /// # Panics
    ///
    /// If `d` is not below [`TrialScore::dofs`].
    pub fn experimental(&self, d: usize) -> &[f64] {
        &self.experimental[d]
    }

    /// The error term of DOF `d` given the sum of squared errors of its predicted moment.
    ///
    /// # Panics
    ///
    /// If `d` is not below [`TrialScore::dofs`].
    #[inline]
    pub fn dof_term(&self, d: usize, sse: f64) -> f64 {
        match self.settings.kind {
            ObjectiveKind::Sartori2013 => (sse / self.frames as f64).sqrt() * self.inverse_scale[d],
            ObjectiveKind::Ceinms => sse * self.inverse_scale[d] / self.frames as f64,
        }
    }

    /// The penalty term of the trial given `P`, the penalty summed over frames and MTUs.
    #[inline]
    pub fn penalty_term(&self, penalty: f64) -> f64 {
        let w = self.settings.penalty_weight;
        match self.settings.kind {
            ObjectiveKind::Sartori2013 => w * penalty / self.penalty_frames as f64,
            ObjectiveKind::Ceinms => self.dofs() as f64 * w * penalty / self.frames as f64,
        }
    }

    /// The sum of squared errors of `predicted` against DOF `d`'s moment (over the shorter
    /// of the two).
    ///
    /// # Panics
    ///
    /// If `d` is not below [`TrialScore::dofs`].
    #[inline]
    pub fn sse(&self, d: usize, predicted: &[f64]) -> f64 {
        predicted
            .iter()
            .zip(&self.experimental[d])
            .map(|(p, e)| (p - e) * (p - e))
            .sum()
    }

    /// The trial's whole contribution from its predicted moments (`predicted[d][frame]`) and
    /// penalty sum.
    ///
    /// # Panics
    ///
    /// If `predicted` has fewer rows than [`TrialScore::dofs`].
    pub fn value(&self, predicted: &[Vec<f64>], penalty: f64) -> f64 {
        (0..self.dofs())
            .map(|d| self.dof_term(d, self.sse(d, &predicted[d])))
            .sum::<f64>()
            + self.penalty_term(penalty)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dofs() -> Vec<String> {
        vec!["knee".into(), "ankle".into()]
    }

    #[test]
    fn sartori_terms_are_rmse_over_sd() {
        let exp = vec![vec![0.0, 2.0, 4.0, 6.0], vec![10.0, 10.0, 12.0, 12.0]];
        let s = TrialScore::new("t", &dofs(), exp.clone(), ObjectiveSettings::default()).unwrap();
        // A perfect prediction scores the penalty only.
        assert_eq!(s.value(&exp, 0.0), 0.0);
        assert!((s.value(&exp, 8.0) - 2.0).abs() < 1e-15);
        // The mean scores exactly 1 per DOF.
        let mean = vec![vec![3.0; 4], vec![11.0; 4]];
        assert!((s.value(&mean, 0.0) - 2.0).abs() < 1e-12);
        // Scaling a DOF's moments (and the error with them) changes nothing.
        let exp2 = vec![vec![0.0, 20.0, 40.0, 60.0], exp[1].clone()];
        let s2 = TrialScore::new("t", &dofs(), exp2, ObjectiveSettings::default()).unwrap();
        let pred = vec![vec![1.0, 2.0, 4.0, 6.0], vec![10.0, 10.0, 12.0, 12.0]];
        let pred2 = vec![vec![10.0, 20.0, 40.0, 60.0], pred[1].clone()];
        assert!((s.value(&pred, 0.0) - s2.value(&pred2, 0.0)).abs() < 1e-12);
    }

    #[test]
    fn ceinms_terms_follow_min_torque_error() {
        let exp = vec![vec![0.0, 2.0, 4.0, 6.0], vec![10.0, 10.0, 12.0, 12.0]];
        let settings = ObjectiveSettings {
            kind: ObjectiveKind::Ceinms,
            penalty_weight: 1.0,
        };
        let s = TrialScore::new("t", &dofs(), exp, settings).unwrap();
        let pred = vec![vec![1.0, 2.0, 4.0, 6.0], vec![10.0, 11.0, 12.0, 12.0]];
        // var (n − 1): 20/3 and 4/3; SSE 1 and 1; penalty 2 counted twice; over 4 frames.
        let expected = (1.0 / (20.0 / 3.0) + 1.0 / (4.0 / 3.0) + 2.0 * 2.0) / 4.0;
        assert!((s.value(&pred, 2.0) - expected).abs() < 1e-15);
    }

    #[test]
    fn constant_moments_and_bad_weights_are_refused() {
        let exp = vec![vec![1.0; 5], vec![0.0, 1.0, 0.0, 1.0, 0.0]];
        let err = TrialScore::new("walk", &dofs(), exp, ObjectiveSettings::default()).unwrap_err();
        assert!(err.to_string().contains("knee"), "{err}");
        let settings = ObjectiveSettings {
            penalty_weight: f64::NAN,
            ..Default::default()
        };
        assert!(settings.check().is_err());
    }
}
