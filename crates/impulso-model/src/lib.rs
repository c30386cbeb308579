//! # impulso-model
//!
//! The neuromusculoskeletal model of Sartori, Gizzi, Lloyd & Farina (2013), Figure 1 A–D
//! assembled: joint angles and excitations in, MTU forces and joint moments out, open loop,
//! frame by frame (for real-time controllers) or over whole trials.
//!
//! ```text
//! joint angles q ──kinematics (B-splines)──▶ l_mt, r            (impulso-kinematics, SPEC §8)
//! drive (EMG or XPs) ──▶ e(t) ──delay d──▶ filter + shape ──▶ a (impulso-activation, §6)
//! l_mt, a ──Hill-type MTU (rigid or elastic tendon)──▶ F_mt      (impulso-hill, §7)
//! M_X = Σ_i r_X,i · F_mt,i                                        (r = −∂l_mt/∂q)
//! ```
//!
//! Where the paper is silent the conventions are CEINMS 0.9's (`docs/hill.md`): with a
//! rigid tendon and [`ModelOptions::ceinms_offline`] the assembled model reproduces CEINMS's
//! stiff-tendon torques on walk36 to its print precision (tests).
//!
//! ## The subject
//! A [`Subject`] is plain data with public fields, saved as JSON a person can read and edit
//! ([`Subject::to_json`], [`Subject::from_json`]): its name; its DOFs (the moments computed,
//! in order); its MTUs ([`SubjectMtu`]: `impulso-hill`'s [`MtuParameters`] and
//! `impulso-activation`'s [`ActivationParameters`], with the short name and the DOFs it spans),
//! each written with its OpenSim and short names, the DOFs it spans and its parameters by name
//! (`max_isometric_force` N, `optimal_fiber_length` m,
//! `tendon_slack_length` m, `pennation_angle_at_optimal` rad, `max_contraction_velocity`
//! l_opt/s, `damping`, `strength`, `activation: {c1, c2, shape_factor}`); its strength groups
//! (SPEC §9's eleven for gait2392, [`GAIT2392_STRENGTH_GROUPS`]); the global
//! `electromechanical_delay` (s), `tendon` (`"rigid"` / `"elastic_equilibrium"`),
//! `optimal_fiber_length_change` (γ = 0.15), the `curves` (CEINMS's default points unless
//! given) and, inline, its `kinematics` (the spline coefficients are the only long arrays).
//! [`Subject::validate`] (run on load and by [`Model::new`]) rejects unknown DOFs, unknown
//! fields, missing parameters, values out of range, bad groups and kinematics that do not
//! fit, naming the MTU, the DOF and the field. [`Subject::new`] and [`SubjectMtu::new`] fill
//! the defaults for a subject built in code (CEINMS subject files, tests).
//!
//! With the `osim` feature (off by default: without it this crate compiles no XML parser),
//! `subject_from_osim` builds one from an OpenSim model (`impulso-osim`): parameters from the
//! muscles, DOFs from their paths, kinematics fitted on a grid from the exact path lengths
//! (split at conditional path points and kinks; `OsimGrid::fit`, which `impulso kinematics fit
//! --model` uses too). `OsimSubjectOptions::default` gives the paper's 34-MTU, 6-DOF gait2392
//! subject, and `curves_from_osim` turns the muscles' curve properties into `impulso-hill`'s.
//!
//! ## Geometry, drives, prepared trials
//! * [`TrialGeometry`]: `l_mt` per MTU and `r` per (MTU, DOF) pair at every frame — from the
//!   subject's B-splines at the joint angles ([`TrialGeometry::from_angles`]) or prescribed
//!   by the caller ([`TrialGeometry::prescribed`]: CEINMS `lmt.sto` + `ma_<dof>.sto`,
//!   OpenSim MuscleAnalysis).
//! * [`ExcitationDrive`]: the excitation of every MTU at any instant. [`EmgDrive`] maps
//!   envelope channels onto MTUs by an [`EmgMapping`] (weights as data; MTUs without a channel
//!   get zero excitation, passive force only). [`XpStanceDrive`] stretches a primitive set to
//!   each stance and maps it by modules (`impulso-primitives`); outside stances the
//!   excitation is held or zero ([`OutsideStance`], default held: the swing before a stance
//!   carries that stance's 0 % value, after the last stance its 100 % value).
//! * [`PreparedTrial`]: geometry and excitations computed once. **Rates:** the model runs at
//!   the rate of the trial's kinematics (uniform; 100 Hz in the fixtures). EMG at another rate
//!   (or on another time grid) is resampled at the model's instants by a not-a-knot cubic
//!   spline, EMG on the same grid is taken sample for sample, and the notes say which. The
//!   electromechanical delay must be a whole number `D` of samples at the model's rate (an
//!   error says so: resample the kinematics). Frame `k`'s activation filter is fed
//!   `e(t_k − d)`; for the first `D` frames that is the drive's excitation before the first
//!   frame (the *pre-roll*). [`PreparedTrial::slice`] cuts frames out (e.g. the stances a
//!   calibration uses) keeping each frame's delayed input.
//!
//! ## Running
//! [`Model::new`]`(subject, rate, options)` prepares the MTUs, filters, delay lines and
//! kinematics. Then:
//! * [`Model::step`]`(angles, excitations)` / [`Model::step_prescribed`]`(l_mt, r,
//!   excitations)` — one frame, no allocation, outputs in [`FrameOutput`];
//! * [`Model::simulate`]`(trial)` — a whole [`PreparedTrial`] into a [`TrialOutput`] (per MTU:
//!   excitation, activation, fibre length and velocity, normalised too, pennation, tendon
//!   strain, force; per DOF the moment), MTUs on several threads; identical numbers to
//!   stepping after [`Model::preload`]ing the pre-roll;
//! * [`Model::simulate_mtu`]`(trial, m, hill, activation, trace)` — one MTU with given
//!   parameters into a reusable [`MtuTrace`] (force, fibre length, activation, and the
//!   fibre-length penalty summed over the trial), for calibrations that cache each MTU's
//!   moment contribution `r · F` (moment arms: [`TrialGeometry::moment_arm`]).
//!
//! [`moment_agreement`] compares predicted and inverse-dynamics moments over stances as the
//! paper does (R², NRMSD). This crate does no file I/O: the `impulso run` and
//! `impulso subject` commands read and write the files. `docs/model.md` has the file format,
//! the verification against CEINMS 0.9 and OpenSim 4.6, and the timings.
//!
//! ## Example
//!
//! ```
//! use impulso_core::TimeSeries;
//! use impulso_kinematics::{Axis, EndCondition, MtuKinematics, NamedSpline, TensorSpline};
//! use impulso_model::{
//!     Curves, EmgDrive, EmgMapping, Model, ModelOptions, PreparedTrial, Subject, SubjectMtu,
//!     TendonModel, TrialGeometry,
//! };
//!
//! // Two ankle MTUs whose lengths are linear in the ankle angle (moment arms ∓4 and 3 cm).
//! let ankle = Axis::new(-0.8, 0.6, 8).unwrap();
//! let spline = |l0: f64, slope: f64| {
//!     let samples: Vec<f64> = ankle.nodes().iter().map(|q| l0 + slope * q).collect();
//!     TensorSpline::interpolate(vec![ankle], &samples, EndCondition::NotAKnot).unwrap().into()
//! };
//! let named = |mtu: &str, spline| NamedSpline { mtu: mtu.into(), dofs: vec!["ankle_angle_r".into()], spline };
//! let kinematics = MtuKinematics::from_named(
//!     vec![named("soleus_r", spline(0.31, 0.04)), named("tib_ant_r", spline(0.30, -0.03))],
//!     "example",
//! ).unwrap();
//! let mtu = |name: &str, f_max: f64, l_opt: f64, l_ts: f64, pennation: f64| {
//!     SubjectMtu::new(name, vec!["ankle_angle_r".into()], f_max, l_opt, l_ts, pennation)
//! }; // v_max 10 l_opt/s, damping 0.1, strength 1, CEINMS's uncalibrated activation
//! let subject = Subject {
//!     name: "example".into(),
//!     dofs: vec!["ankle_angle_r".into()],
//!     mtus: vec![mtu("soleus_r", 3549.0, 0.05, 0.25, 0.436), mtu("tib_ant_r", 905.0, 0.098, 0.223, 0.087)],
//!     strength_groups: vec![],
//!     electromechanical_delay: 0.01,
//!     tendon: TendonModel::ElasticEquilibrium,
//!     optimal_fiber_length_change: 0.15,
//!     curves: Curves::default().into(),
//!     kinematics: Some(kinematics),
//!     path_scales: Vec::new(),
//! };
//! let subject = Subject::from_json(&subject.to_json().unwrap()).unwrap(); // validated
//!
//! // 2 s at 100 Hz: the ankle swings, the soleus EMG bursts from 0.5 to 1.2 s.
//! let time: Vec<f64> = (0..200).map(|i| i as f64 / 100.0).collect();
//! let q: Vec<f64> = time.iter().map(|t| 0.2 * (3.0 * t).sin()).collect();
//! let angles = TimeSeries::new(time.clone(), vec!["ankle_angle_r".into()], vec![q.clone()]).unwrap();
//! let burst = time.iter().map(|t| if (0.5..1.2).contains(t) { 0.6 } else { 0.05 }).collect();
//! let emg = TimeSeries::new(time.clone(), vec!["soleus_r".into()], vec![burst]).unwrap();
//!
//! let geometry = TrialGeometry::from_angles(&subject, &angles).unwrap();
//! let mapping = EmgMapping::by_name(&subject, emg.names()).unwrap(); // tib_ant_r: passive
//! let mut drive = EmgDrive::new(&subject, emg, &mapping).unwrap();
//! let trial = PreparedTrial::new(&subject, geometry, &mut drive).unwrap();
//! let mut model = Model::for_trial(&subject, &trial, ModelOptions::default()).unwrap();
//!
//! let out = model.simulate(&trial).unwrap();
//! assert!(out.moment(0)[100] < -50.0); // the soleus plantar-flexes (N·m)
//!
//! // Frame by frame, as a controller would: the same numbers, bit for bit.
//! for j in 0..trial.delay().samples() {
//!     model.preload(&trial.pre_roll_frame(j)).unwrap();
//! }
//! for k in 0..trial.len() {
//!     let e = [trial.excitation(0)[k], trial.excitation(1)[k]];
//!     let frame = model.step(&[q[k]], &e).unwrap();
//!     assert_eq!(frame.moments()[0], out.moment(0)[k]);
//! }
//! ```

#![deny(missing_docs)]

mod curves;
mod drive;
mod error;
mod geometry;
mod groups;
mod hybrid;
mod json;
mod lanes;
mod model;
#[cfg(feature = "osim")]
mod osim;
#[cfg(feature = "osim")]
mod osim_curves;
mod output;
mod prepared;
mod subject;
mod validation;

pub use curves::{CurvePoints, Curves, MillardMuscle, PerMtu, SubjectCurves};
pub use drive::{
    EmgDrive, EmgMapping, ExcitationDrive, MtuChannels, OutsideStance, ResolvedEmgMapping,
    WeightedChannel, XpStanceDrive,
};
pub use error::{
    EmgMappingProblem, ExcitationProblem, HybridMtuProblem, ModelError, MtuPart, Result,
    SamplePlace,
};
pub use geometry::{PATH_SCALE_RANGE, PathScale, TrialGeometry, scale_paths};
pub use groups::{
    GAIT2392_STRENGTH_GROUPS, RAJAGOPAL_STRENGTH_GROUPS, StrengthGroup, default_strength_groups,
    gait2392_strength_groups, rajagopal_strength_groups,
};
pub use hybrid::{
    FrameForces, FrameProblem, FrameSolution, FrameSolver, HybridOptions, HybridOutput, HybridRole,
    HybridRoles, HybridRun, HybridStart, HybridWeights, hybrid_objective,
};
pub use model::{Model, ModelOptions, TimeBase};
#[cfg(feature = "osim")]
pub use osim::{
    FitMuscle, FitMuscles, GAIT_BOX_DEGREES, GridAxis, Notes, OsimGrid, OsimLengthSampler,
    OsimSubjectOptions, SplineSplits, fit_muscles, gait_box, split_notes, subject_from_osim,
};
#[cfg(feature = "osim")]
pub use osim_curves::{CurveChoice, curves_from_osim, millard_muscle, thelen2003_parameters};
pub use output::{FrameOutput, MtuTrace, Quantity, TrialColumns, TrialOutput};
pub use prepared::{ExcitationSchedule, PreparedTrial};
pub use subject::{SUBJECT_FORMAT, SUBJECT_VERSION, Subject, SubjectMtu};
pub use validation::{DofAgreement, moment_agreement};
/// The stage types a subject embeds, re-exported so that a subject can be built in code with
/// this crate alone.
pub use {
    impulso_activation::ActivationParameters,
    impulso_hill::{MtuParameters, TendonModel},
};
