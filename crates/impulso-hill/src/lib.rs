//! # impulso-hill
//!
//! Hill-type musculotendon dynamics (SPEC §7; Lloyd & Besier 2003; Sartori et al. 2012, 2013;
//! CEINMS 0.9, Pizzolato et al. 2015): from MTU length `l_mt` and activation `a`, the fibre
//! length and velocity, pennation, tendon strain and the MTU force `F_mt`.
//!
//! ## The model
//!
//! `F_mt = F_t = s F_max [a f_A(l̃_a) f_V(ṽ) + f_P(l̃) + δ ṽ] cos φ`
//!
//! * `s`: strength coefficient (it also scales the tendon force); `δ`: damping (0 is the
//!   paper's Eq. 4; CEINMS uses 0.1–0.5).
//! * activation-dependent optimal fibre length `l_opt(a) = l_opt (1 + γ (1 − a))`, `γ = 0.15`
//!   (Lloyd & Besier 2003); `l̃_a = l_m / l_opt(a)` feeds `f_A` only, `l̃ = l_m / l_opt` feeds
//!   `f_P`, and `ṽ = v_m / (v_max l_opt)` is clipped to `[−1, 1]`.
//! * pennation at constant thickness: `sin φ = l_opt sin φ0 / l_m` ([`Pennation`]).
//! * curves ([`CurveSet`]): cubic splines through CEINMS's default points (or any point sets,
//!   [`SplineCurves`]), or Thelen (2003) exactly as OpenSim 4.6's `Thelen2003Muscle` computes
//!   it ([`Thelen2003Curves`]), or Millard (2012) as OpenSim 4.6's
//!   `Millard2012EquilibriumMuscle` builds its quintic Bézier curves ([`Millard2012Curves`]).
//! * tendon ([`TendonModel`]): **rigid** (`l_t = l_ts`) or **elastic equilibrium**:
//!   `s F_max f_T((l_mt − l_m cos φ − l_ts)/l_ts) = F_m(l_m, v_m) cos φ` solved for `l_m` in
//!   `[0.2, 2] l_opt` at every frame, with `v_m` from the fibre-length history
//!   ([`FiberHistory`]): Newton from a predictor (one step on the last frame's linearisation),
//!   bracketed as soon as the iterates straddle the root, and safeguarded by bisection on the
//!   whole bracket when a step misbehaves — about three evaluations per frame, force balance
//!   to 1e-10 N. When the bracket holds no root the frame is flagged [`Status::NoRoot`] and a
//!   documented fallback is used ([`NoRootFallback`]); no NaN is ever produced.
//! * calibration penalty: [`fiber_length_penalty`] (normalised fibre length outside
//!   `[0.5, 1.5]`), plus [`NO_ROOT_PENALTY`] per frame without equilibrium.
//!
//! Where the paper is silent, the conventions are CEINMS 0.9's (its curves are
//! Forsythe–Malcolm–Moler splines, its offline stiff-tendon velocity is the derivative of a
//! spline through the whole trial, …): `docs/hill.md` lists them with the code they come from.
//!
//! ## Using it
//!
//! [`MtuParameters`] (plain data) + [`CurveSet`] + [`MtuOptions`] are validated into an
//! [`Mtu`] (errors name the MTU and the field). Each MTU has a small `Copy` [`MtuState`];
//! [`Mtu::step`]`(state, l_mt, a, dt)` advances one frame and allocates nothing, so a model of
//! 34 MTUs keeps a `Vec<Mtu>` and a `Vec<MtuState>` and steps them in a loop.
//! [`simulate_trial`] runs a whole trial; [`Mtu::static_equilibrium`] solves the zero-velocity
//! equilibrium. This crate does no file I/O.
//!
//! ## Example
//!
//! ```
//! use impulso_hill::{CurveSet, Mtu, MtuOptions, MtuParameters, Status, TendonModel};
//!
//! // gait2392's soleus with CEINMS's default curves and an elastic tendon.
//! let params = MtuParameters::new("soleus_r", 3549.0, 0.05, 0.25, 0.43633231).with_damping(0.1);
//! let options = MtuOptions::ceinms(TendonModel::ElasticEquilibrium);
//! let soleus = Mtu::new(params, CurveSet::ceinms_default(), options).unwrap();
//! let mut state = soleus.new_state();
//! for i in 0..100 {
//!     let t = i as f64 * 0.01;
//!     let l_mt = 0.30 + 0.01 * (2.0 * std::f64::consts::PI * t).sin();
//!     let out = soleus.step(&mut state, l_mt, 0.3, 0.01).unwrap();
//!     assert_eq!(out.status, Status::Converged);
//!     assert!(out.residual.abs() < 1e-9); // F_t = F_m cos φ
//!     assert!(out.force > 0.0 && out.norm_fiber_length > 0.5);
//! }
//! ```

#![deny(missing_docs)]

mod curves;
mod error;
mod geometry;
pub mod limits;
mod mtu;
mod online;
mod options;
mod params;
#[cfg(feature = "serde")]
mod serde_impl;
mod simd;
mod solver;
mod trial;
mod velocity;

pub use curves::{
    CEINMS_ACTIVE_FORCE_LENGTH, CEINMS_END_CONDITION, CEINMS_FORCE_VELOCITY,
    CEINMS_PASSIVE_FORCE_LENGTH, CEINMS_TENDON_FORCE_STRAIN, CurveHints, CurveSet, CurveShape,
    MILLARD_MIN_DAMPING, Millard2012Curves, Millard2012Parameters, PointSet, SplineCurves,
    Thelen2003Curves, Thelen2003Parameters,
};
pub use error::{HillError, Result};
pub use geometry::{Pennation, PennationState};
pub use mtu::{
    FiberForces, LANES, Mtu, MtuOutput, MtuState, NO_ROOT_PENALTY, Status, fiber_length_penalty,
    step_lanes,
};
pub use online::{ONLINE_WINDOW, OnlineWindow, last_knot_slope, online_spline_velocity};
pub use options::{EquilibriumSettings, MtuOptions, NoRootFallback, RootFinder, TendonModel};
pub use params::MtuParameters;
pub use trial::{VelocityEstimate, rigid_frame, simulate_trial, with_online_velocity};
pub use velocity::{FiberHistory, HISTORY_CAPACITY, trial_spline_velocity};
