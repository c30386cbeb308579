//! Settings of the annealer: [`AnnealParams`] (plain, unchecked) → [`AnnealParams::check`] →
//! [`AnnealSettings`] (validated; the only thing an [`crate::Annealer`] accepts).

use serde::{Deserialize, Serialize};

use crate::bounds::Bounds;
use crate::error::{AnnealError, Result};

/// How the step length `v_i` of every coordinate starts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitialSteps {
    /// The same fraction of every coordinate's range, in (0, 1].
    FractionOfRange(f64),
    /// One step length per coordinate, each positive and finite (Goffe's `VM`).
    PerCoordinate(Vec<f64>),
}

/// The settings of Corana et al. (1987), named as in Goffe, Ferrier & Rogers (1994), unchecked.
///
/// The defaults are Corana's recommendations where he gives one (`N_S = 20`, `r_T = 0.85`,
/// `c = 2`, `N_ε = 4`, `ε = 1e-6`); `N_T = 100` is his `max(100, 5n)` for up to 20
/// coordinates. The initial temperature depends on the scale of the objective and should be
/// set for each problem: Goffe recommends one at which most uphill moves are accepted at
/// first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct AnnealParams {
    /// `T0`, the starting temperature, in units of the objective. Positive, finite.
    pub initial_temperature: f64,
    /// `r_T`, the factor applied to the temperature after each `N_T` step adjustments, in (0, 1).
    pub temperature_reduction: f64,
    /// `N_S`, cycles through all coordinates between two step adjustments, at least 1.
    pub cycles_per_step_adjustment: usize,
    /// `N_T`, step adjustments per temperature, at least 1.
    pub step_adjustments_per_temperature: usize,
    /// `c`, Corana's step-adjustment factor (the same `c_i` for every coordinate), positive.
    pub step_adjustment_factor: f64,
    /// `ε`, the convergence tolerance on the objective, finite and ≥ 0.
    pub tolerance: f64,
    /// `N_ε`, how many final values (one per temperature) must agree within `ε`, at least 1.
    pub tolerance_temperatures: usize,
    /// The evaluation budget (every call of the objective counts, the first one too), ≥ 1.
    pub max_evaluations: u64,
    /// The starting step lengths.
    pub initial_steps: InitialSteps,
}

impl Default for AnnealParams {
    fn default() -> Self {
        AnnealParams {
            initial_temperature: 1.0,
            temperature_reduction: 0.85,
            cycles_per_step_adjustment: 20,
            step_adjustments_per_temperature: 100,
            step_adjustment_factor: 2.0,
            tolerance: 1e-6,
            tolerance_temperatures: 4,
            max_evaluations: 1_000_000,
            initial_steps: InitialSteps::FractionOfRange(0.5),
        }
    }
}

/// Validated annealing settings. Build with [`AnnealParams::check`].
///
/// ```
/// use impulso_anneal::AnnealParams;
/// let settings = AnnealParams { initial_temperature: 5.0, ..Default::default() }.check().unwrap();
/// assert_eq!(settings.params().initial_temperature, 5.0);
/// let err = AnnealParams { temperature_reduction: 1.5, ..Default::default() }.check().unwrap_err();
/// assert!(err.to_string().contains("temperature_reduction"));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "AnnealParams", into = "AnnealParams")]
pub struct AnnealSettings {
    params: AnnealParams,
}

impl TryFrom<AnnealParams> for AnnealSettings {
    type Error = AnnealError;
    fn try_from(params: AnnealParams) -> Result<Self> {
        params.check()
    }
}

impl From<AnnealSettings> for AnnealParams {
    fn from(settings: AnnealSettings) -> Self {
        settings.params
    }
}

fn positive_finite(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(AnnealError::setting(
            name,
            value,
            "must be positive and finite",
        ))
    }
}

fn at_least_one(name: &'static str, value: u64) -> Result<()> {
    if value >= 1 {
        Ok(())
    } else {
        Err(AnnealError::setting(name, value, "must be at least 1"))
    }
}

impl AnnealParams {
    /// Checks every setting; the error names the first one out of range and the valid range.
    pub fn check(self) -> Result<AnnealSettings> {
        positive_finite("initial_temperature", self.initial_temperature)?;
        if !(self.temperature_reduction > 0.0 && self.temperature_reduction < 1.0) {
            return Err(AnnealError::setting(
                "temperature_reduction",
                self.temperature_reduction,
                "must be in (0, 1)",
            ));
        }
        at_least_one(
            "cycles_per_step_adjustment",
            self.cycles_per_step_adjustment as u64,
        )?;
        at_least_one(
            "step_adjustments_per_temperature",
            self.step_adjustments_per_temperature as u64,
        )?;
        positive_finite("step_adjustment_factor", self.step_adjustment_factor)?;
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            return Err(AnnealError::setting(
                "tolerance",
                self.tolerance,
                "must be finite and >= 0",
            ));
        }
        at_least_one("tolerance_temperatures", self.tolerance_temperatures as u64)?;
        at_least_one("max_evaluations", self.max_evaluations)?;
        match &self.initial_steps {
            InitialSteps::FractionOfRange(f) => {
                if !(f.is_finite() && *f > 0.0 && *f <= 1.0) {
                    return Err(AnnealError::setting(
                        "initial_steps",
                        f,
                        "a fraction of the range must be in (0, 1]",
                    ));
                }
            }
            InitialSteps::PerCoordinate(steps) => {
                if let Some(bad) = steps.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
                    return Err(AnnealError::setting(
                        "initial_steps",
                        bad,
                        "every step length must be positive and finite",
                    ));
                }
            }
        }
        Ok(AnnealSettings { params: self })
    }
}

impl AnnealSettings {
    /// The checked values.
    pub fn params(&self) -> &AnnealParams {
        &self.params
    }

    /// The starting step lengths for `bounds`, each at most the coordinate's range (Goffe
    /// caps `VM` at the range in the same way).
    pub fn initial_steps(&self, bounds: &Bounds) -> Result<Vec<f64>> {
        let n = bounds.len();
        let steps: Vec<f64> = match &self.params.initial_steps {
            InitialSteps::FractionOfRange(f) => (0..n).map(|i| f * bounds.range(i)).collect(),
            InitialSteps::PerCoordinate(steps) => {
                if steps.len() != n {
                    return Err(AnnealError::DimensionMismatch {
                        what: "initial step lengths",
                        expected: n,
                        found: steps.len(),
                    });
                }
                steps.clone()
            }
        };
        Ok(steps
            .into_iter()
            .enumerate()
            .map(|(i, s)| s.min(bounds.range(i)))
            .collect())
    }
}
