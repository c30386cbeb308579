//! # impulso-kinematics
//!
//! Musculotendon kinematics in microseconds: the length `l_mt` of every musculotendon unit
//! (MTU) and its moment arms `r = −∂l_mt/∂q` about the DOFs it spans, as multidimensional cubic
//! B-splines of the joint angles (Sartori, Reggiani, van den Bogert & Lloyd 2012, "Estimation of
//! musculotendon kinematics in large musculoskeletal models using multidimensional B-splines",
//! J Biomech 45:595–601; SPEC §8).
//!
//! ## The spline
//! Per MTU, a tensor-product uniform cubic B-spline over the `D ≤ 4` DOFs it spans, with `n_i`
//! intervals on `[lower_i, upper_i]` (step `h_i`) and `n_i + 3` coefficients per DOF:
//!
//! ```text
//! l_mt(q) = Σ_k c_k Π_i B((q_i − lower_i)/h_i − (k_i − 1)),     k_i = 0..n_i + 2,
//! B(t) = 4 − 6t² + 3|t|³ (|t| < 1),  (2 − |t|)³ (1 ≤ |t| < 2),  0 beyond,
//! r_i(q) = −∂l_mt/∂q_i   (analytic: the same sum with B' for DOF i).
//! ```
//!
//! This is CEINMS-RT's basis and coefficient order, so its coefficient files load unchanged
//! ([`ceinms_rt`]). Angles outside `[lower_i, upper_i]` are clamped to the bound and the caller
//! is told ([`FrameBuffer::clamps`], [`ClampCount`]); nothing is clamped silently.
//!
//! ## Fitting
//! * **On a grid** ([`fit_grid`]): a [`LengthSampler`] (for instance the exact `.osim` path
//!   computation of `impulso-osim`, or anything else that gives MTU lengths at a pose) is called
//!   at every node of each MTU's grid, and the spline *interpolates* the samples. The tensor
//!   system is solved dimension by dimension with not-a-knot end conditions (error O(h⁴) up to
//!   the bounds) or CEINMS-RT's, which reproduce its coefficient files to 1e-8 ([`EndCondition`]).
//! * **Conditional path points** make the length jump or kink where a point joins the path;
//!   a smooth spline would ring there. Given the switch angles, a spline is split there into
//!   pieces ([`piecewise`]), each smooth on its side, so the jump is where OpenSim has it.
//! * **From a trial** ([`fit_scattered`]): lengths *and* moment arms at the poses of a trial,
//!   as OpenSim's MuscleAnalysis writes them, fitted by penalised least squares over the box
//!   the trial covers. Sound only near the poses of that trial; see the module for why.
//!
//! ## Evaluation
//! [`MtuKinematics`] holds every MTU of a subject with its coefficients in one contiguous array;
//! [`MtuKinematics::evaluate`] computes all lengths and moment arms of a frame into a
//! caller-owned [`FrameBuffer`] without allocating (the basis of each DOF is computed once per
//! frame and shared by the MTUs that span it), and [`MtuKinematics::evaluate_frames`] a whole
//! trial across threads. With the `serde` feature the splines and the set are serde data
//! (deserialising validates them, so a subject file embeds a set as it is) and sets are saved
//! and loaded as JSON ([`MtuKinematics::to_json`], [`MtuKinematics::from_json`]).
//!
//! This crate does no file I/O and knows no model format: `impulso-model`'s `osim` feature
//! samples `impulso-osim`'s paths for it, and the CLI reads and writes the files.
//!
//! ## Example
//!
//! ```
//! use impulso_kinematics::{Axis, EndCondition, MtuKinematics, NamedSpline, TensorSpline};
//!
//! // A knee extensor whose length falls linearly with knee flexion (2 cm/rad moment arm),
//! // sampled on 8 intervals over the knee's range.
//! let knee = Axis::new(-2.0944, 0.17453, 8).unwrap();
//! let samples: Vec<f64> = knee.nodes().iter().map(|q| 0.25 + 0.02 * q).collect();
//! let spline = TensorSpline::interpolate(vec![knee], &samples, EndCondition::NotAKnot).unwrap();
//! let set = MtuKinematics::from_named(
//!     vec![NamedSpline { mtu: "vas_lat_r".into(), dofs: vec!["knee_angle_r".into()], spline: spline.into() }],
//!     "example",
//! )
//! .unwrap();
//!
//! let mut frame = set.buffer();
//! set.evaluate(&[-1.0], &mut frame).unwrap();
//! assert!((frame.lengths()[0] - 0.23).abs() < 1e-12);
//! assert!((frame.moment_arms()[0] + 0.02).abs() < 1e-12); // r = −∂l/∂q
//! assert!(!frame.any_clamped());
//!
//! set.evaluate(&[0.5], &mut frame).unwrap(); // beyond the knee's upper bound
//! assert!(frame.any_clamped());
//!
//! let again = MtuKinematics::from_json(&set.to_json().unwrap()).unwrap();
//! assert_eq!(again.spline(0), set.spline(0));
//! ```

#![deny(missing_docs)]

pub mod axis;
pub mod ceinms_rt;
pub mod collocation;
pub mod error;
mod kernel;
mod lanes;
pub mod piecewise;
pub mod sampling;
pub mod scattered;
pub mod set;
pub mod tensor;
pub mod trial;

pub use axis::{Axis, Basis, Clamp};
pub use ceinms_rt::{CeinmsRtCoefficients, parse_ceinms_rt};
pub use collocation::EndCondition;
pub use error::{KinematicsError, Result, SamplerError};
pub use piecewise::PiecewiseSpline;
pub use sampling::{
    GridOptions, GridSpec, KinkOptions, LengthSampler, MAX_KINKS, detect_kinks, detect_spans,
    fit_grid, merge_breaks,
};
pub use scattered::{
    FitResidual, ScatteredFit, ScatteredOptions, TrialSamples, detect_breaks, fit_scattered,
};
pub use set::{ClampCount, FrameBuffer, FramesOutput, MtuKinematics, MtuSpline, NamedSpline};
pub use tensor::TensorSpline;
pub use trial::{TrialKinematics, evaluate_trial};
