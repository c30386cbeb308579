//! # impulso-calibration
//!
//! Calibration of the neuromusculoskeletal model (SPEC §9; Sartori, Gizzi, Lloyd & Farina 2013,
//! "Model Calibration component"; Lloyd & Besier 2003; CEINMS 0.9): the subject's parameters
//! that cannot be measured are adjusted by simulated annealing until the joint moments the
//! model predicts match the inverse-dynamics moments of a few calibration trials.
//!
//! ## What is calibrated: [`ParameterSet`] → [`Layout`]
//! A parameter set is data (serde JSON): a list of entries, each a [`Quantity`] (`c1`, `c2`,
//! `shape_factor`, `optimal_fiber_length`, `tendon_slack_length`, `strength`), how it is
//! shared ([`Assignment`]: per MTU, one global value, explicit groups, or the subject's
//! strength groups) and its bounds ([`Range`]: absolute, or relative to the subject's initial
//! value as CEINMS's `relativeToSubjectValue`). [`ParameterSet::sartori2013`] is SPEC §9:
//! per MTU `C1, C2 ∈ [−0.95, −0.05]`, `A ∈ [−2.999, −0.001]`, `l_ts` within ±5 % and `l_opt`
//! within ±2.5 % of their initial values, and strength coefficients in `[0.5, 2]` shared by
//! the subject's strength groups (SPEC §9's eleven for gait2392). [`Layout::resolve`] applies
//! a set to an [`impulso_model::Subject`] and a set of calibrated DOFs: only the
//! MTUs spanning those DOFs are calibrated (CEINMS's rule), so the default set calibrating the
//! ankle alone moves only the ankle's MTUs and groups. The result is the optimiser's
//! coordinates with their bounds and starting point ([`Layout::calibrated_subject`] writes a
//! point back into a subject). [`ParameterSet::personalised`] adds a path scale per MTU
//! (geometry personalisation) and [`ParameterSet::personalised_wide`] is the best set of the
//! ablation in `docs/validation.md` (light path-scale penalty, wider length and strength
//! bounds).
//!
//! ## The objective: [`ObjectiveKind`]
//! For trial `k` (`n_k` scored frames, `m_k` simulated ones), calibrated DOF `X`, and `P_k` the
//! fibre-length penalty (`100 (l̃ − 1)²` per frame where `|l̃ − 1| > 0.5`, plus 100 per frame
//! without elastic equilibrium, as CEINMS adds them) summed over frames and calibrated MTUs:
//!
//! * [`ObjectiveKind::Sartori2013`] (default): `f = Σ_k [ Σ_X RMSE_kX / SD_kX + w P_k / m_k ]`
//!   — every DOF weighs the same (the paper minimises "equally for each DOF").
//! * [`ObjectiveKind::Ceinms`]: `f = Σ_k [ Σ_X SSE_kX / var_kX + n_X w P_k ] / n_k`, CEINMS
//!   0.9's `minimizeTorqueError` term for term.
//!
//! ## Fast evaluation: [`CalibrationObjective`]
//! Each trial keeps every calibrated MTU's force over the scored frames, and the objective is
//! told which coordinate each annealing move changes ([`impulso_anneal::Objective`]): a move of
//! `C1`, `C2`, `A`, `l_opt` or `l_ts` re-simulates the MTUs it sets, on every trial, and
//! nothing else; a strength move re-simulates nothing, because the strength coefficient
//! scales the fibre and the tendon force alike, so it cancels from the elastic equilibrium and
//! the force at strength `s` is exactly `s` times the force at strength 1 (the cache holds
//! unit-strength forces). The moments `M_X = Σ_m s_m r_mX F_m` are then summed afresh in a
//! fixed order, so the value is a function of the point alone: the cached objective gives the
//! uncached one's values bit for bit ([`Caching::Off`] is that baseline), and a resumed run
//! continues exactly. The trials of one evaluation run in parallel ([`Parallelism::Trials`]);
//! nothing is allocated per evaluation by this crate.
//!
//! ## Running: [`Calibration`]
//! Simulated annealing after Corana et al. (1987) / Goffe et al. (1994) (`impulso-anneal`,
//! every setting exposed in [`CalibrationSettings::anneal`]), seeded and reproducible, as one
//! chain or as several independent chains side by side ([`CalibrationSettings::chains`]).
//! [`RunControl`] gives a stop flag (Ctrl-C), a progress callback (best value so far) and a
//! periodic [`Checkpoint`] (serde) from which [`Calibration::resume`] continues exactly. The
//! model is reached through [`TrialModel`]; [`ModelTrial`] implements it on `impulso-model`
//! (a [`impulso_model::PreparedTrial`] and its scored frames). [`CalibrationProblem`] is how
//! callers build one: the subject and its calibrated DOFs, then windows of recorded trials
//! (a stance with a lead-in before it), each simulated at the rate of its own frames, then the
//! [`Calibration`] of a parameter set. This crate does no file I/O: `impulso calibrate` reads
//! and writes the files.
//!
//! ## Example
//! Two ankle MTUs; the "experimental" moment is the model's own with the soleus twice as strong
//! and a more linear shape factor; calibrating strength and shape factor finds them again.
//!
//! ```
//! use impulso_calibration::*;
//! use impulso_core::{TimeSeries, Trial};
//! use impulso_kinematics::{Axis, EndCondition, MtuKinematics, NamedSpline, TensorSpline};
//! use impulso_model::*;
//!
//! let ankle = Axis::new(-0.8, 0.6, 8).unwrap();
//! let spline = |l0: f64, slope: f64| {
//!     let samples: Vec<f64> = ankle.nodes().iter().map(|q| l0 + slope * q).collect();
//!     TensorSpline::interpolate(vec![ankle], &samples, EndCondition::NotAKnot).unwrap().into()
//! };
//! let named = |mtu: &str, spline| NamedSpline { mtu: mtu.into(), dofs: vec!["ankle_angle_r".into()], spline };
//! let mtu = |name: &str, f_max: f64, l_opt: f64, l_ts: f64| {
//!     SubjectMtu::new(name, vec!["ankle_angle_r".into()], f_max, l_opt, l_ts, 0.2)
//! };
//! let subject = Subject {
//!     name: "example".into(),
//!     dofs: vec!["ankle_angle_r".into()],
//!     mtus: vec![mtu("soleus_r", 3549.0, 0.05, 0.25), mtu("tib_ant_r", 905.0, 0.098, 0.223)],
//!     strength_groups: vec![],
//!     electromechanical_delay: 0.01,
//!     tendon: TendonModel::Rigid,
//!     optimal_fiber_length_change: 0.15,
//!     curves: Curves::default().into(),
//!     kinematics: Some(MtuKinematics::from_named(
//!         vec![named("soleus_r", spline(0.31, 0.04)), named("tib_ant_r", spline(0.30, -0.03))],
//!         "example",
//!     ).unwrap()),
//!     path_scales: Vec::new(),
//! };
//! // 2 s at 100 Hz: the ankle swings, both MTUs get bursts of excitation.
//! let time: Vec<f64> = (0..200).map(|i| i as f64 / 100.0).collect();
//! let q = time.iter().map(|t| 0.2 * (3.0 * t).sin()).collect();
//! let burst = |a: f64, b: f64| time.iter().map(|t| if (a..b).contains(t) { 0.6 } else { 0.05 }).collect();
//! let angles = TimeSeries::new(time.clone(), vec!["ankle_angle_r".into()], vec![q]).unwrap();
//! let emg = TimeSeries::new(time.clone(), vec!["soleus_r".into(), "tib_ant_r".into()],
//!     vec![burst(0.5, 1.2), burst(1.3, 1.7)]).unwrap();
//! let mapping = EmgMapping::by_name(&subject, emg.names()).unwrap();
//!
//! // The truth: soleus strength 2, soleus shape factor −1.5.
//! let mut truth = subject.clone();
//! truth.mtus[0].strength = 2.0;
//! truth.mtus[0].activation.shape_factor = -1.5;
//! let geometry = TrialGeometry::from_angles(&truth, &angles).unwrap();
//! let prepared = PreparedTrial::new(&truth, geometry, &mut EmgDrive::new(&truth, emg.clone(), &mapping).unwrap()).unwrap();
//! let moments = Model::new(&truth, 100.0, ModelOptions::default()).unwrap().simulate(&prepared).unwrap().moments_series().unwrap();
//! let mut trial = Trial::new("synthetic", angles);
//! trial.moments = Some(moments);
//!
//! // Calibrate strength and shape factor of the ankle's MTUs on 0.4–1.9 s.
//! let dofs = vec!["ankle_angle_r".to_string()];
//! let set = ParameterSet {
//!     parameters: vec![
//!         ParameterSpec::new(Quantity::Strength, Assignment::PerMtu, Range::Absolute([0.5, 2.5])),
//!         ParameterSpec::new(Quantity::ShapeFactor, Assignment::PerMtu, Range::Absolute([-2.999, -0.001])),
//!     ],
//! };
//! let mut problem = CalibrationProblem::new(&subject, &dofs);
//! let mut drive = EmgDrive::new(&subject, emg, &mapping).unwrap();
//! problem.add_window("synthetic", &trial, Window { start: 0.4, end: 1.9, lead_in: 0.3 }, &mut drive).unwrap();
//! let layout = problem.layout(&set).unwrap();
//! let mut settings = CalibrationSettings::recommended();
//! settings.anneal.max_evaluations = 3000;
//! let mut calibration = problem.calibration(layout.clone(), settings).unwrap();
//! let outcome = calibration.run(&mut RunControl::new()).unwrap();
//! assert!(outcome.best_value < 0.01);
//! let calibrated = layout.calibrated_subject(&outcome.best, &subject).unwrap();
//! assert!((calibrated.mtus[0].strength - 2.0).abs() < 0.05);
//! assert!((calibrated.mtus[0].activation.shape_factor + 1.5).abs() < 0.1);
//! ```
//!
//! ## References
//! * Sartori M, Gizzi L, Lloyd DG, Farina D (2013). A musculoskeletal model of human
//!   locomotion driven by a low dimensional set of impulsive excitation primitives. Front
//!   Comput Neurosci 7:79.
//! * Lloyd DG, Besier TF (2003). An EMG-driven musculoskeletal model to estimate muscle forces
//!   and knee joint moments in vivo. J Biomech 36:765–776.
//! * Pizzolato C et al. (2015). CEINMS: a toolbox to investigate the influence of different
//!   neural control solutions on the prediction of muscle excitation and joint moments during
//!   dynamic motor tasks. J Biomech 48:3929–3936.
//! * Corana A et al. (1987), ACM TOMS 13:262–280; Goffe WL, Ferrier GD, Rogers J (1994),
//!   J Econometrics 60:65–99.

#![deny(missing_docs)]

mod error;
mod layout;
mod model_trial;
mod objective;
mod parameters;
mod presets;
mod problem;
mod run;
mod score;
mod subject;
#[cfg(test)]
mod toy;

pub use error::{CalibrationError, Result};
pub use layout::{Coordinate, CoordinateReport, Layout, QuantityValues};
pub use model_trial::{ModelScratch, ModelTrial};
pub use objective::{Caching, CalibrationObjective, Parallelism, TrialModel};
pub use parameters::{Assignment, MtuGroup, ParameterSet, ParameterSpec, Quantity, Range};
pub use presets::{
    LIGHT_PATH_REGULARISATION, PERSONALISED_WIDE_DELAY, WIDE_OPTIMAL_FIBER_LENGTH, WIDE_STRENGTH,
    WIDE_TENDON_SLACK_LENGTH,
};
pub use problem::{CalibrationProblem, Window};
pub use run::{
    Calibration, CalibrationOutcome, CalibrationSettings, Checkpoint, RunControl, RunProgress,
};
pub use score::{ObjectiveKind, ObjectiveSettings, TrialScore};
pub use subject::quantity_values;
