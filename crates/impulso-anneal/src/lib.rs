//! # impulso-anneal
//!
//! Global minimisation over a box by simulated annealing, exactly as Corana, Marchesi, Martini
//! & Ridella (1987) designed it for continuous variables and Goffe, Ferrier & Rogers (1994)
//! coded it (SIMANN), which is what Sartori et al. (2013) used both to fit their excitation
//! primitives and to calibrate their model; plus a bounded Nelder–Mead polish
//! ([`nelder_mead`]).
//!
//! ## The algorithm
//! From the current point `x` (value `f`), at temperature `T`, each coordinate `i` in turn is
//! moved, `x_i' = x_i + r·v_i` with `r` uniform in `[−1, 1]` and `v_i` its step length; a move
//! outside `[l_i, u_i]` is replaced by a uniform draw over `[l_i, u_i]`. The move is accepted
//! if `f' ≤ f`, otherwise with the Metropolis probability `exp(−(f' − f)/T)`. After `N_S`
//! cycles through all coordinates, each step length is adjusted by Corana's rule, with `a_i`
//! the fraction of the `N_S` moves of coordinate `i` that were accepted:
//!
//! ```text
//! v_i ← v_i·(1 + c·(a_i − 0.6)/0.4)      if a_i > 0.6
//! v_i ← v_i / (1 + c·(0.4 − a_i)/0.4)    if a_i < 0.4        (c = 2; v_i ≤ u_i − l_i)
//! ```
//!
//! After `N_T` adjustments the temperature ends: its final `f` is recorded, and the search
//! stops when the last `N_ε` such values differ by at most `ε` from each other and from the
//! best value; otherwise `T ← r_T·T` and the search restarts from the best point. It also
//! stops when the evaluation budget is spent. Everything is as in SIMANN but for two details:
//! SIMANN discards the evaluation that exhausts the budget, this crate uses it; and SIMANN
//! maximises, this crate minimises.
//!
//! ## What it adds
//! * Validated settings ([`AnnealParams::check`] → [`AnnealSettings`]) and bounds ([`Bounds`]).
//! * Determinism: a seeded ChaCha8 generator; [`Annealer::chain`] gives independent,
//!   reproducible chains (one ChaCha stream each) for parallel runs.
//! * Checkpoints: [`Annealer`] is the whole state (generator included), serde-serialisable
//!   between any two evaluations; a resumed search continues bit for bit.
//! * An [`Objective`] told which coordinate each move changed, and when the current point
//!   changes, so that a costly objective can recompute only what a move touches.
//! * Progress reports and a stop flag through [`Control`]; the loop allocates nothing per
//!   evaluation and never evaluates outside the bounds.
//!
//! ## Example
//! Goffe et al.'s test case, the function of Judge et al. (1985, p. 956): a least-squares fit
//! with a local minimum of 20.9805 at (2.35, −0.319) and the global one, 16.0817, at
//! (0.8648, 1.2357). Started at the local one, the annealer finds the global.
//!
//! ```
//! use impulso_anneal::{AnnealParams, Annealer, Bounds, Control, FnObjective, Status};
//! const Y: [f64; 20] = [4.284, 4.149, 3.877, 0.533, 2.211, 2.389, 2.145, 3.231, 1.998, 1.379,
//!     2.106, 1.428, 1.011, 2.179, 2.858, 1.388, 1.651, 1.593, 1.046, 2.152];
//! const X2: [f64; 20] = [0.286, 0.973, 0.384, 0.276, 0.973, 0.543, 0.957, 0.948, 0.543, 0.797,
//!     0.936, 0.889, 0.006, 0.828, 0.399, 0.617, 0.939, 0.784, 0.072, 0.889];
//! const X3: [f64; 20] = [0.645, 0.585, 0.310, 0.058, 0.455, 0.779, 0.259, 0.202, 0.028, 0.099,
//!     0.142, 0.296, 0.175, 0.180, 0.842, 0.039, 0.103, 0.620, 0.158, 0.704];
//! let mut judge = FnObjective(|b: &[f64]| {
//!     (0..20).map(|i| (b[0] + b[1] * X2[i] + b[1] * b[1] * X3[i] - Y[i]).powi(2)).sum::<f64>()
//! });
//! let settings = AnnealParams {
//!     initial_temperature: 5.0,
//!     step_adjustments_per_temperature: 5,
//!     ..Default::default()
//! }
//! .check()
//! .unwrap();
//! let bounds = Bounds::new(vec![-10.0; 2], vec![10.0; 2]).unwrap();
//! let mut annealer = Annealer::new(&settings, bounds, &[2.35, -0.319], 42).unwrap();
//! let outcome = annealer.run(&mut judge, &mut Control::new()).unwrap();
//! assert_eq!(outcome.status, Status::Converged);
//! assert!((outcome.best_value - 16.0817).abs() < 1e-3);
//! assert!((outcome.best[0] - 0.8648).abs() < 1e-2 && (outcome.best[1] - 1.2357).abs() < 1e-2);
//! ```
//!
//! ## References
//! * Corana A, Marchesi M, Martini C, Ridella S (1987). Minimizing multimodal functions of
//!   continuous variables with the "simulated annealing" algorithm. ACM Trans Math Softw
//!   13(3):262–280.
//! * Goffe WL, Ferrier GD, Rogers J (1994). Global optimization of statistical functions with
//!   simulated annealing. J Econometrics 60:65–99.
//! * Nelder JA, Mead R (1965). A simplex method for function minimization. Comput J 7:308–313;
//!   Lagarias JC et al. (1998). SIAM J Optim 9(1):112–147.

#![deny(missing_docs)]

mod annealer;
mod bounds;
mod error;
mod objective;
mod polish;
mod settings;

pub use annealer::{Annealer, Control, MoveCounts, Outcome, Progress, Status, StepEvent};
pub use bounds::Bounds;
pub use error::{AnnealError, Result};
pub use objective::{FnObjective, Objective};
pub use polish::{NelderMeadParams, NelderMeadSettings, PolishOutcome, nelder_mead};
pub use settings::{AnnealParams, AnnealSettings, InitialSteps};
