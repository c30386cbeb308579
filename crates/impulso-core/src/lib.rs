//! # impulso-core
//!
//! The types every Impulso stage shares, so that no crate redefines them:
//!
//! * [`ids`]: identities of degrees of freedom and musculotendon units (OpenSim names, the
//!   paper's short names, aliases), with [`ids::gait2392`] as the ready-made 6-DOF, 34-MTU set of
//!   Sartori et al. (2013);
//! * [`series`]: [`TimeSeries`], a time axis with named, finite columns and units;
//! * [`trial`]: [`Trial`], angles + EMG + moments + ground reactions + stances;
//! * [`events`]: stance phases from the vertical ground reaction force;
//! * [`normalize`]: time normalisation of a stance onto 0–100 %;
//! * [`spline`]: one-dimensional cubic splines (natural, not-a-knot, Forsythe–Malcolm–Moler);
//! * [`metrics`]: R² and NRMSD exactly as the paper validates with them;
//! * [`error`]: the shared [`Error`] type.
//!
//! Conventions (SPEC §2): SI units, angles in radians, time in seconds, gait2392 coordinate
//! signs (knee angle negative in flexion), moment arm `r = −∂l/∂q`.
//!
//! This crate does no file I/O; `impulso-io` reads and writes OpenSim storage files.
//!
//! ## Example
//!
//! ```
//! use impulso_core::{TimeSeries, events::StanceDetector, metrics::Agreement};
//! use impulso_core::ids::gait2392;
//!
//! let mtus = gait2392::mtus();
//! assert_eq!(mtus.require("gasmed").unwrap(), mtus.require("med_gas_r").unwrap());
//!
//! // A vertical ground reaction force with two complete contacts.
//! let force: Vec<f64> = (0..400)
//!     .map(|i| if (50..120).contains(&(i % 150)) { 650.0 } else { 0.0 })
//!     .collect();
//! let grf = TimeSeries::uniform(0.0, 100.0, vec!["ground_force_vy".into()], vec![force]).unwrap();
//! let stances = StanceDetector::default()
//!     .detect(grf.time(), grf.column("ground_force_vy").unwrap())
//!     .unwrap();
//! assert_eq!(stances.len(), 2);
//!
//! let fit = Agreement::between(&[1.0, 2.0, 2.9], &[1.0, 2.1, 3.0]).unwrap();
//! assert!(fit.acceptable());
//! ```

#![deny(missing_docs)]

pub mod error;
pub mod events;
pub mod ids;
pub mod metrics;
pub mod millard;
pub mod normalize;
pub mod segment;
pub mod series;
pub mod spline;
pub mod trial;

pub use error::{Error, Result};
pub use events::{Stance, StanceDetector};
pub use ids::{DofSet, Identity, MtuSet};
pub use metrics::Agreement;
pub use segment::Segment;
pub use series::{TimeSeries, Unit};
pub use trial::Trial;
