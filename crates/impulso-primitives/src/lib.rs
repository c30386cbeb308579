//! # impulso-primitives
//!
//! The excitation primitives (XPs) of Sartori, Gizzi, Lloyd & Farina (2013) and their mapping
//! onto musculotendon units (SPEC §5):
//!
//! 1. [`Factorisation::stance_curves`] cuts the NMF factor time courses `H` back into stances
//!    (the segment table of the synergy stage), time-normalises each onto 0–100 % of stance
//!    (cubic spline, `impulso_core::normalize`) and [`StanceCurves::average`] averages them
//!    (mean and SD curves);
//! 2. [`fit_factor`] fits the paper's Eq. 1 to each averaged factor,
//!
//!    ```text
//!    g(t) = h·exp(−(t − b)²/(2c²)) − s,     t in % of stance,
//!    ```
//!
//!    by minimum RMSE with simulated annealing (Goffe et al. 1994, as the paper; the
//!    `impulso-anneal` crate) and a Nelder–Mead polish, within bounds that keep one impulse
//!    inside the stance (`0 ≤ b ≤ 100`, `1 ≤ c ≤ 25`), and reports R² and NRMSD
//!    (`impulso_core::metrics`; the paper found R² 0.74–0.94, NRMSD 0.0003–0.25). A factor that
//!    one Gaussian does not describe (below the paper's bars R² ≥ 0.7, NRMSD ≤ 0.3) is
//!    reported as such, with the two-Gaussian fit that does and its quality;
//! 3. [`Primitive`] and [`PrimitiveSet`] evaluate `clamp(g, 0, 1)` at any instant of a stance
//!    of any duration (only time-scaled, as the paper) and are saved as JSON (the `serde`
//!    feature: the sets, fits, segments and mappings are serde data, checked on reading by
//!    their constructors);
//! 4. [`MtuMapping`] is the XP→MTU mapping as data: modules whose MTUs take the average of
//!    the same primitives. [`MtuMapping::sartori2013`] is Table 1 for the 34 gait2392 MTUs;
//!    [`MtuMapping::from_weights`] derives one from NMF weights (`W̄ = W / max over factors`,
//!    a group takes every factor with `W̄ ≥ 0.4`), MTUs without EMG taking the factors of
//!    their anatomical module ([`Anatomy`]); [`label_factors`] says which factor stands for
//!    each of the paper's five XPs by dominant muscles. [`XpDrive`] evaluates the 34 MTU
//!    excitations of a frame without allocating.
//!
//! This crate does no file I/O: the `impulso primitives` command reads the synergy directory
//! and writes `primitives.json` and the mapping.
//!
//! ## Example
//!
//! ```
//! use impulso_core::ids::gait2392;
//! use impulso_primitives::{FitSettings, Gaussian, MtuMapping, Primitive, PrimitiveSet, XpDrive, fit_factor};
//!
//! // An averaged factor: one burst at 70 % of stance (a calf factor).
//! let percent: Vec<f64> = (0..=100).map(f64::from).collect();
//! let calf = Gaussian { h: 0.7, b: 70.0, c: 9.0, s: 0.0 };
//! let curve: Vec<f64> = percent.iter().map(|&t| calf.value(t)).collect();
//! let fit = fit_factor("factor4", &percent, &curve, &FitSettings::default()).unwrap();
//! assert!(fit.single_impulse && fit.single.quality.r2 > 0.999);
//!
//! // Five XPs driving the 34 MTUs through Table 1, in a stance of 0.62 s.
//! let mut xps: Vec<Primitive> = (1..=5)
//!     .map(|k| Primitive::gaussian(format!("XP{k}"), 0.5, 15.0 * k as f64, 10.0, 0.0))
//!     .collect();
//! xps[3] = Primitive::from_fit(&fit, None, &percent, false);
//! xps[3].labels = vec!["XP4".into()];
//! let mtus = gait2392::mtus();
//! let mut drive = XpDrive::new(PrimitiveSet::new(xps).unwrap(), &MtuMapping::sartori2013(), &mtus).unwrap();
//! let mut excitation = vec![0.0; mtus.len()];
//! drive.excitations_at(0.7 * 0.62, 0.62, &mut excitation).unwrap();
//! assert!((excitation[mtus.require("sol").unwrap()] - 0.7).abs() < 1e-3);
//! ```

#![deny(missing_docs)]

mod anatomy;
mod error;
mod fit;
mod gaussian;
mod mapping;
mod primitive;
mod segments;
mod weights;

pub use anatomy::{Anatomy, ChannelTarget, Companion, MuscleGroup};
pub use error::{PrimitivesError, Result};
pub use fit::{
    FactorFit, FitParams, FitQuality, FitSettings, GaussianFit, TwoGaussianFit, fit_factor,
    fit_gaussian, fit_two_gaussians,
};
pub use gaussian::{Gaussian, Impulse, TwoGaussians};
pub use mapping::{Derivation, Member, Module, MtuMapping, Origin, ResolvedMapping, XpDrive};
pub use primitive::{
    FactorSummary, FitSummary, NotSingleImpulse, Primitive, PrimitiveSet, StancePhase,
};
pub use segments::{
    Averaging, FactorCurve, FactorCurves, Factorisation, Segment, SourceCurve, StanceCurves,
    StancePiece,
};
pub use weights::{FactorLabel, Labelling, MODULE_CUTOFF, Weights, XpMatch, label_factors};
