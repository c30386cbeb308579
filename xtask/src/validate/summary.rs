//! `target/validation/summary.json`: the machine-readable summary, in exactly the schema of
//! issue 12.

use std::collections::BTreeMap;

use anyhow::Result;
use impulso_core::Agreement;
use serde::{Deserialize, Serialize};

use super::Mode;
use super::data::StanceCounts;
use super::report::Report;
use super::synergies::Synergies;

/// `nmf`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NmfSummary {
    /// k chosen at VAF ≥ 0.8.
    pub k: usize,
    /// Its VAF.
    pub vaf: f64,
    /// VAF for k = 1..m.
    pub vaf_curve: Vec<f64>,
}

/// One entry of `primitives`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PrimitiveSummary {
    /// Peak height.
    pub h: f64,
    /// Centre, % of stance.
    pub b: f64,
    /// Width, % of stance.
    pub c: f64,
    /// Vertical shift.
    pub s: f64,
    /// R² against the averaged factor.
    pub r2: f64,
    /// NRMSD against the averaged factor.
    pub nrmsd: f64,
}

/// `calibration_seconds`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct CalibrationSeconds {
    /// XP-driven model.
    pub xp: f64,
    /// EMG-driven model.
    pub emg: f64,
}

/// task → name → agreement.
pub type ByTask = BTreeMap<String, BTreeMap<String, Agreement>>;

/// The summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// "quick" or "full".
    pub mode: String,
    /// Test 1's factorisation.
    pub nmf: NmfSummary,
    /// Test 1's primitives.
    pub primitives: Vec<PrimitiveSummary>,
    /// Test 3: `xp` | `emg` → task → DOF → agreement with inverse dynamics.
    pub moments: BTreeMap<String, ByTask>,
    /// Test 2: task → MTU → agreement of XP- with EMG-driven activations.
    pub activations: ByTask,
    /// Test 5: calibration wall time.
    pub calibration_seconds: CalibrationSeconds,
    /// Test 5: open-loop time per frame, µs.
    pub frame_us: f64,
    /// `calibration` | `validation` → task → stances.
    pub stances: StanceCounts,
    /// The scaled Rajagopal subject (issue 17), when `--dataset all` ran it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rajagopal_walk: Option<RajagopalSummary>,
}

/// One EMG channel of `rajagopal_walk.envelopes`: Impulso's envelope against the shipped one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EnvelopeSummary {
    /// Pearson's r.
    pub r: f64,
    /// R² (r squared).
    pub r2: f64,
    /// NRMSD (of the shipped range; counts the different normalisation).
    pub nrmsd: f64,
    /// The shipped envelope's peak over the trial (ours is 1).
    pub shipped_peak: f64,
}

/// Mean R² and NRMSD over hip, knee and ankle flexion and both folds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlexionMean {
    /// Mean R².
    pub r2: f64,
    /// Mean NRMSD.
    pub nrmsd: f64,
}

/// `rajagopal_walk`: the scaled subject's two-fold validation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RajagopalSummary {
    /// "quick" or "full".
    pub mode: String,
    /// channel → envelope agreement.
    pub envelopes: BTreeMap<String, EnvelopeSummary>,
    /// Out of sample: `emg` | `xp` → fold (`calibrate 0 → validate 1`, …) → DOF → agreement with
    /// inverse dynamics on the validation stance.
    pub moments: BTreeMap<String, ByTask>,
    /// Test 2: validation stance (`validate 1`, `validate 0`, `both`) → MTU → XP- against
    /// EMG-driven activation.
    #[serde(default)]
    pub activations: ByTask,
    /// `emg` | `xp` → the mean over hip, knee and ankle flexion and both folds.
    pub flexion_mean: BTreeMap<String, FlexionMean>,
    /// `emg` | `xp` and fold → calibration wall time, s.
    pub calibration_seconds: BTreeMap<String, f64>,
}

impl Summary {
    /// The summary of Test 1 and the split; the model tests fill in the rest.
    pub fn new(mode: Mode, synergies: &Synergies, stances: StanceCounts) -> Self {
        Summary {
            mode: mode.name().to_string(),
            nmf: NmfSummary {
                k: synergies.k,
                vaf: synergies.vaf,
                vaf_curve: synergies.curve.iter().map(|p| p.vaf).collect(),
            },
            primitives: synergies
                .primitives
                .primitives()
                .iter()
                .map(|p| PrimitiveSummary {
                    h: p.h,
                    b: p.b,
                    c: p.c,
                    s: p.s,
                    r2: p.r2,
                    nrmsd: p.nrmsd,
                })
                .collect(),
            moments: BTreeMap::new(),
            activations: BTreeMap::new(),
            calibration_seconds: CalibrationSeconds::default(),
            frame_us: 0.0,
            stances,
            rajagopal_walk: None,
        }
    }

    /// Writes `summary.json`.
    pub fn write(&self, report: &mut Report) -> Result<()> {
        report.write("summary.json", &serde_json::to_string_pretty(self)?)
    }
}
