//! Excitation drives: where each MTU's neural excitation `e(t)` comes from. Everything after
//! the excitation (activation, Hill model, moments) is shared by all drives.
//!
//! * [`EmgDrive`]: EMG envelopes mapped onto MTUs by weights given as data ([`EmgMapping`],
//!   what CEINMS's excitation generator is); MTUs without a channel get zero excitation and
//!   contribute passive force only.
//! * [`XpStanceDrive`]: excitation primitives (`impulso-primitives`) stretched to each stance
//!   of the trial, mapped onto MTUs by modules ([`impulso_primitives::MtuMapping`]).
//!
//! A drive is anything that gives every MTU's excitation at any instant of the trial
//! ([`ExcitationDrive`]); a third one (e.g. a hybrid taking EMG where there is some and
//! primitives elsewhere) only implements that one method.

mod emg;
mod xp;

pub use emg::{EmgDrive, EmgMapping, MtuChannels, ResolvedEmgMapping, WeightedChannel};
pub use xp::{OutsideStance, XpStanceDrive};

use crate::Result;

/// A source of MTU excitations along a trial.
///
/// `excitations` is called once per trial with the instants the model needs (the frame
/// times, and the `d` instants before the first frame that the electromechanical delay
/// reaches back to); it writes `out[m][k]` = excitation of the subject's MTU `m` at
/// `times[k]`, normally in `[0, 1]` (the activation clamps and counts values outside).
///
/// ```
/// use impulso_model::{ExcitationDrive, Result};
///
/// /// Every MTU at a constant level: the smallest possible drive.
/// struct Constant { level: f64, n_mtus: usize }
///
/// impl ExcitationDrive for Constant {
///     fn describe(&self) -> String { format!("constant {}", self.level) }
///     fn n_mtus(&self) -> usize { self.n_mtus }
///     fn excitations(&mut self, times: &[f64], out: &mut [Vec<f64>]) -> Result<()> {
///         for column in out.iter_mut() {
///             column.clear();
///             column.resize(times.len(), self.level);
///         }
///         Ok(())
///     }
/// }
/// let mut drive = Constant { level: 0.2, n_mtus: 2 };
/// let mut out = vec![Vec::new(); 2];
/// drive.excitations(&[0.0, 0.01], &mut out).unwrap();
/// assert_eq!(out[1], [0.2, 0.2]);
/// ```
pub trait ExcitationDrive {
    /// A one-line description for reports (`EMG-driven: 9 channels → 11 of 34 MTUs`).
    fn describe(&self) -> String;

    /// Number of MTUs it drives (the subject's).
    fn n_mtus(&self) -> usize;

    /// Writes the excitation of every MTU at every instant of `times` (strictly increasing,
    /// s) into `out[m]`, resized to `times.len()`.
    fn excitations(&mut self, times: &[f64], out: &mut [Vec<f64>]) -> Result<()>;

    /// What the drive did to its inputs that a user should know (resampling, held values).
    fn notes(&self) -> Vec<String> {
        Vec::new()
    }
}
