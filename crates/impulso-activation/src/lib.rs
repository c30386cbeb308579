//! # impulso-activation
//!
//! Excitation → activation, the first stage of the Hill-type model (Lloyd & Besier 2003;
//! Sartori et al. 2012, 2013; SPEC §6). For every MTU:
//!
//! 1. **Electromechanical delay** `d` (10 ms by default, global): the filter is fed
//!    `e(t − d)`. [`ElectromechanicalDelay`] is a whole number of samples at the model's rate
//!    (anything else is rejected, never rounded); [`ActivationSet::activate`] applies it as a
//!    shift of the time axis (`a` at `t + d` from `e` at `t`, as CEINMS does), and
//!    [`DelayLine`] buffers it for streaming use.
//! 2. **Critically damped second-order recursive filter** (Lloyd & Besier 2003, Eq. 1):
//!
//!    `u(t) = α·e(t − d) − β1·u(t − 1) − β2·u(t − 2)`,
//!    `β1 = C1 + C2`, `β2 = C1·C2`, `α = 1 + β1 + β2` (unit DC gain).
//!
//!    With `C1, C2 ∈ (−1, 0)` the poles `−C1`, `−C2` are real and in `(0, 1)`: the response
//!    is stable, does not oscillate, and stays within the range of its input (`C1 = C2` is the
//!    critically damped case). How `u(−1)`, `u(−2)` are chosen is a [`Startup`] rule; the
//!    default reproduces CEINMS 0.9.
//! 3. **Shape non-linearity** (Eq. 2): `a = (e^{A·u} − 1)/(e^{A} − 1)`, `A ∈ (−3, 0]`;
//!    `A → 0` is linear and handled without division by zero ([`shape`]). Or Manal &
//!    Buchanan's (2003) piecewise curve, logarithmic below a node and linear above it,
//!    `A ∈ (0, 0.12]`, as CEINMS 0.9 builds it ([`PiecewiseShape`],
//!    [`ActivationShape::Piecewise`], [`ActivationFilter::with_shape`]).
//!
//! Parameters are per MTU ([`ActivationParameters`]) and validated when a filter is built,
//! with errors naming the MTU and the field. The filter runs at the model's sample rate (the
//! rate of the excitations, which must equal that of the MTU lengths; resample with
//! `impulso_core::TimeSeries::resample_uniform` when they differ). Streaming
//! ([`ActivationFilter::step`], [`ActivationSet::step`]) allocates nothing.
//! The CEINMS conventions are written down in `docs/hill.md`.
//!
//! ## Example
//!
//! ```
//! use impulso_activation::{ActivationParameters, ActivationSet, ElectromechanicalDelay, Startup};
//! use impulso_core::TimeSeries;
//!
//! // A 100 Hz step of excitation for two MTUs.
//! let e: Vec<f64> = (0..100).map(|i| if i < 20 { 0.0 } else { 0.6 }).collect();
//! let excitations = TimeSeries::uniform(
//!     0.0, 100.0, vec!["soleus_r".into(), "tib_ant_r".into()], vec![e.clone(), e],
//! ).unwrap();
//! let mut model = ActivationSet::new(
//!     [
//!         ("soleus_r", ActivationParameters::CEINMS_DEFAULT),
//!         ("tib_ant_r", ActivationParameters::new(-0.3, -0.3, -1.0)),
//!     ],
//!     Startup::Rest,
//! ).unwrap();
//! let delay = ElectromechanicalDelay::from_seconds(0.01, 100.0).unwrap();
//! let activations = model.activate(&excitations, delay).unwrap();
//! let a = activations.column("soleus_r").unwrap();
//! assert!((activations.time()[0] - 0.01).abs() < 1e-12); // shifted by d
//! assert_eq!(a[10], 0.0); // at rest before the step
//! // Unit DC gain: u settles at 0.6, and A = −0.5 lifts the activation above it.
//! let expected = ((-0.5_f64 * 0.6).exp() - 1.0) / ((-0.5_f64).exp() - 1.0);
//! assert!((a[99] - expected).abs() < 1e-9);
//! ```

#![deny(missing_docs)]

mod delay;
mod error;
mod filter;
mod params;
mod piecewise;
#[cfg(feature = "serde")]
mod serde_impl;
mod set;
mod shape;

pub use delay::{DelayLine, ElectromechanicalDelay};
pub use error::{ActivationError, Result};
pub use filter::{ActivationFilter, ActivationShape, Startup};
pub use params::{ActivationParameters, FILTER_COEFFICIENT_RANGE, SHAPE_FACTOR_RANGE};
pub use piecewise::{PIECEWISE_SHAPE_FACTOR_RANGE, PiecewiseShape};
pub use set::ActivationSet;
pub use shape::{TAYLOR_THRESHOLD, shape};
