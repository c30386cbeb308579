//! # impulso-nmf
//!
//! Muscle synergies by non-negative matrix factorisation (Sartori et al. 2013, Methods;
//! SPEC §4): the envelopes of m muscle groups over n samples (stances time-normalised and
//! concatenated) form V ≥ 0, factorised as
//!
//! ```text
//! V ≈ W·H,   W (m × k) ≥ 0 the weights (synergy vectors),   H (k × n) ≥ 0 the factors,
//! minimising ‖V − W·H‖²_F.
//! ```
//!
//! * [`matrix`]: V, validated (finite, ≥ 0); [`segments`]: V built from whole recordings or
//!   from stances cut out and time-normalised, with the record of where each lies.
//! * [`solver`]: alternating updates — HALS / exact coordinate descent (Cichocki & Phan 2009,
//!   scikit-learn's `solver='cd'`), and Lee & Seung's (2001) multiplicative updates for
//!   reference — streaming V once per iteration with faer products and rayon; stopping on the
//!   relative change of the loss or on scikit-learn's projected-gradient rule.
//! * [`init`]: NNDSVD / NNDSVDa (Boutsidis & Gallopoulos 2008) and seeded random starts;
//!   [`factorise`]: several starts (in parallel), the best kept, identical results for
//!   identical seeds whatever the number of threads.
//! * [`vaf`]: `VAF = 1 − ‖V − W·H‖²_F / ‖V‖²_F` (uncentred, the default) and the centred
//!   variant, the curve k = 1..m, k chosen as the smallest with VAF ≥ 0.80.
//! * [`weights`]: `W̄_j,i = W_j,i / max_j W_j,i`, the peak-scaled weights of Table A1, the
//!   ≥ 0.4 assignment and the modules of Table 1, factor labels by dominant groups.
//! * [`synthetic`]: planted synergies (tests and benchmarks).
//!
//! The factors come out scaled so that each row of H has unit Euclidean norm (MATLAB
//! `nnmf`'s convention; W·H is unchanged). This crate does no file I/O.
//!
//! ## Example
//!
//! ```
//! use impulso_nmf::{NmfSettings, synthetic::planted, weights::{Modules, normalised}};
//!
//! // 8 muscle groups, 20 cycles of 101 samples, 3 planted synergies.
//! let planted = planted(8, 2020, 3, 101, 0.01, 7).unwrap();
//! let nmf = NmfSettings::new(3).check().unwrap();
//! let f = nmf.factorise(&planted.matrix).unwrap();
//! assert!(f.vaf > 0.99, "{}", f.vaf);
//!
//! let modules = Modules::assign(&normalised(&f.weights()), f.groups(), 0.4).unwrap();
//! assert!(modules.modules.len() >= 3);
//! ```

#![deny(missing_docs)]

pub mod error;
pub mod factorise;
pub mod init;
pub mod matrix;
pub mod segments;
pub mod solver;
pub mod synthetic;
pub mod vaf;
pub mod weights;

pub use error::{NmfError, Result};
pub use factorise::{Factorisation, Nmf, NmfSettings};
pub use init::Init;
pub use matrix::EnvelopeMatrix;
pub use solver::{Solver, Stopping};
pub use vaf::{RankChoice, RankSelection, VafPoint, select_rank};
