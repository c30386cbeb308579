//! # impulso-ceinms
//!
//! CEINMS compatibility: read the files of CEINMS 0.9 (Pizzolato et al. 2015, J Biomech
//! 48:3929) and CEINMS-RT (Sartori et al. 2024), run them with Impulso, and write what CEINMS
//! writes, under the same names and in the same format, with the same numbers.
//!
//! This is a file-format crate, like `impulso-io`: it reads and writes files. The model it
//! runs is Impulso's (SPEC §6–§7, Sartori, Gizzi, Lloyd & Farina 2013):
//!
//! * excitation `e_m = Σ_k w_mk s_k` of each MTU from the EMG envelopes `s_k` by the
//!   excitation generator's weights ([`ExcitationGenerator`]), clamped to `[0, 1]`;
//! * activation `u(t) = α e(t − d) − β1 u(t−1) − β2 u(t−2)`, `a = (e^{A u} − 1)/(e^A − 1)`
//!   (Lloyd & Besier 2003), with CEINMS's pairing of EMG samples and frames ([`Schedule`]);
//! * Hill-type MTU `F = s F_max [a f_A(l̃_a) f_V(ṽ) + f_P(l̃) + δ ṽ] cos φ` with a stiff or an
//!   equilibrium-elastic tendon, CEINMS's curves (Forsythe–Malcolm–Moler splines through the
//!   subject's points), `l̃_a = l_m / (l_opt (1 + γ(1 − a)))`, `γ = percentageChange`;
//! * joint moments `M_j = Σ_m r_mj F_m` with the moment arms of the trial's files.
//!
//! `docs/ceinms.md` lists every CEINMS convention followed, with the CEINMS code it comes from.
//!
//! ## Files
//!
//! | file | reader | writer |
//! |---|---|---|
//! | subject (CEINMS 0.9 and CEINMS-RT) | [`read_subject`] | [`write_subject`] |
//! | excitation generator | [`read_excitation_generator`] | [`format_excitation_generator`] |
//! | trial (`inputData`) and its `.sto` files | [`read_input_data`], [`CeinmsTrial::load`] | [`format_input_data`] |
//! | execution | [`read_execution`] | [`format_execution`] |
//! | calibration, setup files | [`read_calibration`], [`read_run_setup`], [`read_calibration_setup`] | [`format_calibration`] |
//! | outputs (`Torques.sto`, `Activations.sto`, …) | `impulso_io::read_storage` | [`write_ceinms_output`] |
//!
//! Every reader reports errors with the file, line and column of the element at fault.
//!
//! ## Running and calibrating
//!
//! * [`CeinmsModel`]: CEINMS 0.9's open-loop run, offline or online, exponential
//!   or piecewise activation, on `impulso_model::Model` with CEINMS's options — CEINMS's pairing
//!   of EMG samples and frames ([`Schedule`]), the whole-trial (offline) or 15-frame (online)
//!   spline fibre velocity, the elastic force at that velocity; [`CeinmsRun`] writes CEINMS's
//!   eight output files. It reproduces CEINMS's stiff outputs on walk36, offline and online, to
//!   their print precision. With `<hybrid>` (online, stiff or elastic; [`HybridTrace`]) it chooses the
//!   synthesised and adjusted excitations at every frame by minimising CEINMS's
//!   `MinTorqueTrackEMGs` objective with `impulso_model::FrameSolver`, and also writes
//!   `AdjustedEmgs.sto`.
//! * [`TorqueErrorObjective`]: CEINMS's `minimizeTorqueError`; [`prepare_calibration`] runs a
//!   CEINMS calibration file's step on `impulso-calibration` ([`CeinmsTrialModel`]), and
//!   [`calibrated_subject`] writes the result back into the CEINMS subject.
//! * [`to_model_subject`], [`CeinmsTrial::geometry`], [`ExcitationGenerator::emg_mapping`],
//!   [`channel_mapping`]: the same files as `impulso-model` inputs.
//!
//! ## Example
//!
//! ```
//! use impulso_ceinms::{read_excitation_generator, read_subject, Schedule};
//!
//! let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/ceinms-reference/inputs");
//! let subject = read_subject(format!("{dir}/subject_3dof.xml")).unwrap();
//! assert_eq!(subject.mtus.len(), 34);
//! assert_eq!(subject.dof_names(), ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"]);
//! assert_eq!(subject.em_delay(), 0.01);
//!
//! let generator = read_excitation_generator(format!("{dir}/excitationGenerator.xml")).unwrap();
//! let weights = generator.weights_for(&["vas_int_r"]).unwrap();
//! let vas_med = generator.input_signals.iter().position(|s| s == "vas_med_r").unwrap();
//! assert_eq!(weights[0][vas_med], 0.5);
//!
//! // EMG from t = 0, frames from 0.01 s, delay 10 ms: frame k is driven by EMG sample k.
//! let emg: Vec<f64> = (0..=100).map(|i| i as f64 * 0.01).collect();
//! let frames: Vec<f64> = (1..=100).map(|i| i as f64 * 0.01).collect();
//! let schedule = Schedule::ceinms(&frames, &emg, subject.em_delay(), None);
//! assert_eq!(schedule.frames[41].emg, 41);
//! ```

#![deny(missing_docs)]

mod calibrate;
mod calibration;
mod convert;
mod error;
mod excitation;
mod execution;
mod hybrid;
mod input_data;
mod objective;
mod output;
mod run;
mod schedule;
mod subject;
mod trial;
mod xml;

pub use calibrate::{
    CalibrationSolver, CeinmsTrialModel, PreparedCalibration, calibrated_subject,
    calibration_settings, ceinms_budget, parameter_set, prepare_calibration,
};
pub use calibration::{
    AnnealingSettings, CalibrationSetup, CalibrationStep, CeinmsAssignment, CeinmsCalibration,
    CeinmsObjective, CeinmsParameter, CeinmsRange, ParameterKind, RunSetup, format_calibration,
    parse_calibration, read_calibration, read_calibration_setup, read_run_setup,
};
pub use convert::{ModelSubject, channel_mapping, to_model_subject};
pub use error::{CeinmsError, Result};
pub use excitation::{
    Excitation, ExcitationGenerator, WeightedInput, format_excitation_generator,
    parse_excitation_generator, read_excitation_generator,
};
pub use execution::{
    ActivationModel, CeinmsTendon, DEFAULT_TENDON_TOLERANCE, Execution, HybridSettings, Mode,
    ModelType, format_execution, parse_execution, read_execution,
};
pub use hybrid::HybridTrace;
pub use input_data::{InputData, format_input_data, parse_input_data, read_input_data};
pub use objective::{TorqueErrorObjective, ceinms_variance};
pub use output::{CeinmsOutput, format_ceinms_output, format_cpp_double, write_ceinms_output};
pub use run::{
    CeinmsModel, CeinmsMtuTrace, CeinmsRun, DofMtus, Dynamics, ScheduledTrial, ceinms_equilibrium,
};
pub use schedule::{Schedule, ScheduledFrame, TIME_TOLERANCE};
pub use subject::{
    CalibrationInfo, CeinmsDof, CeinmsMtu, CeinmsSubject, Channel, Curve, CurveName,
    DEFAULT_MAX_CONTRACTION_VELOCITY, Dialect, MtuDefaults, format_subject, parse_subject,
    read_subject, write_subject,
};
pub use trial::CeinmsTrial;
