//! The weights of the EMG-assisted objective and the roles of the MTUs in it.

use crate::{HybridMtuProblem, ModelError, PreparedTrial, Result};

/// `α`, `β`, `γ` of CEINMS's `MinTorqueTrackEMGs`:
/// `α·Σ_DOF (M − M_ID)² + β·Σ_MTU e² + γ·Σ_adjusted |e − e_EMG|`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HybridWeights {
    /// Weight of the squared moment errors, (N·m)⁻².
    pub alpha: f64,
    /// Weight of the sum of squared excitations (every MTU's, fixed ones included).
    pub beta: f64,
    /// Weight of the distance of each adjusted excitation from its EMG.
    pub gamma: f64,
}

impl HybridWeights {
    /// Validated weights: each finite and `≥ 0`, not all zero; the error names the weight.
    pub fn new(alpha: f64, beta: f64, gamma: f64) -> Result<Self> {
        for (name, w) in [("alpha", alpha), ("beta", beta), ("gamma", gamma)] {
            if !(w.is_finite() && w >= 0.0) {
                return Err(ModelError::HybridWeight {
                    weight: name,
                    value: w,
                });
            }
        }
        if alpha == 0.0 && beta == 0.0 && gamma == 0.0 {
            return Err(ModelError::HybridWeightsAllZero);
        }
        Ok(HybridWeights { alpha, beta, gamma })
    }
}

/// What the EMG-assisted mode does with one MTU's excitation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HybridRole {
    /// Taken from the excitation generator as is (open loop).
    #[default]
    Fixed,
    /// Found by the optimisation alone (CEINMS `synthMTUs`: no EMG tracked).
    Synthesised,
    /// Found by the optimisation, kept close to its EMG (CEINMS `adjustMTUs`).
    Adjusted,
}

/// The role of every MTU of a model, checked against its MTU names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct HybridRoles {
    roles: Vec<HybridRole>,
}

impl HybridRoles {
    /// The roles for a model whose MTUs are `mtu_names`: `synthesised` and `adjusted` name
    /// MTUs of it; an unknown name, a name given twice, or one in both lists is an error naming
    /// it.
    pub fn new(
        mtu_names: &[impl AsRef<str>],
        synthesised: &[impl AsRef<str>],
        adjusted: &[impl AsRef<str>],
    ) -> Result<Self> {
        let mut roles = vec![HybridRole::Fixed; mtu_names.len()];
        for (list, role) in [
            (
                synthesised.iter().map(AsRef::as_ref).collect::<Vec<&str>>(),
                HybridRole::Synthesised,
            ),
            (
                adjusted.iter().map(AsRef::as_ref).collect::<Vec<&str>>(),
                HybridRole::Adjusted,
            ),
        ] {
            let what = match role {
                HybridRole::Synthesised => "synthesised",
                _ => "adjusted",
            };
            for name in list {
                let m = mtu_names
                    .iter()
                    .position(|n| n.as_ref() == name)
                    .ok_or_else(|| ModelError::HybridMtu {
                        mtu: name.to_string(),
                        problem: HybridMtuProblem::Unknown { role: what },
                    })?;
                match roles[m] {
                    HybridRole::Fixed => roles[m] = role,
                    r if r == role => {
                        return Err(ModelError::HybridMtu {
                            mtu: name.to_string(),
                            problem: HybridMtuProblem::ListedTwice { role: what },
                        });
                    }
                    _ => {
                        return Err(ModelError::HybridMtu {
                            mtu: name.to_string(),
                            problem: HybridMtuProblem::BothRoles,
                        });
                    }
                }
            }
        }
        if roles.iter().all(|r| *r == HybridRole::Fixed) {
            return Err(ModelError::HybridNothingToOptimise);
        }
        Ok(HybridRoles { roles })
    }

    /// Fails, naming the MTU, when an adjusted MTU gets no excitation from the drive of
    /// `trial` (no EMG channel or primitive: 0 throughout): there is no EMG to stay close to,
    /// so it should be synthesised instead. `mtu_names` are the subject's MTUs.
    pub fn check_drive(&self, trial: &PreparedTrial, mtu_names: &[impl AsRef<str>]) -> Result<()> {
        for (m, role) in self.roles.iter().enumerate() {
            if *role == HybridRole::Adjusted && trial.excitation(m).iter().all(|e| *e == 0.0) {
                return Err(ModelError::HybridMtu {
                    mtu: mtu_names[m].as_ref().to_string(),
                    problem: HybridMtuProblem::NothingToAdjust {
                        drive: trial.drive().to_string(),
                    },
                });
            }
        }
        Ok(())
    }

    /// The role of each MTU, in the model's order.
    pub fn roles(&self) -> &[HybridRole] {
        &self.roles
    }

    /// The MTUs the optimisation chooses (synthesised and adjusted), in the model's order.
    pub fn free(&self) -> impl Iterator<Item = usize> + '_ {
        self.roles
            .iter()
            .enumerate()
            .filter(|(_, r)| **r != HybridRole::Fixed)
            .map(|(m, _)| m)
    }
}
