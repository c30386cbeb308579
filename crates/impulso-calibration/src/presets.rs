//! The ablation's best parameter set (issue 20, `docs/validation.md`) and the edits it is made
//! of, defined once: `impulso calibrate --preset personalised-wide` and `cargo xtask validate`
//! (its second row, the ablation's rows) all take it from here.
//!
//! [`ParameterSet::personalised_wide`] is SPEC §9's set with three changes: a path scale per
//! MTU in `[0.8, 1.2]` with the light penalty weight [`LIGHT_PATH_REGULARISATION`], tendon slack
//! lengths within [`WIDE_TENDON_SLACK_LENGTH`] and optimal fibre lengths within
//! [`WIDE_OPTIMAL_FIBER_LENGTH`] of their initial values, and strength coefficients in
//! [`WIDE_STRENGTH`]. Out of sample it predicted the moments best with the subject's
//! electromechanical delay at [`PERSONALISED_WIDE_DELAY`] (40 ms instead of 10) and one
//! subject per task group (walking, running), i.e. one calibration per task group
//! (`docs/calibration.md`).

use crate::parameters::{ParameterSet, Quantity, Range};

/// The strength bounds of [`ParameterSet::personalised_wide`] (SPEC §9: `[0.5, 2]`).
pub const WIDE_STRENGTH: [f64; 2] = [0.25, 4.0];

/// The tendon slack length of [`ParameterSet::personalised_wide`], as factors of its initial
/// value (SPEC §9: ±5 %).
pub const WIDE_TENDON_SLACK_LENGTH: [f64; 2] = [0.85, 1.15];

/// The optimal fibre length of [`ParameterSet::personalised_wide`], as factors of its initial
/// value (SPEC §9: ±2.5 %).
pub const WIDE_OPTIMAL_FIBER_LENGTH: [f64; 2] = [0.9, 1.1];

/// The path-scale penalty weight of [`ParameterSet::personalised_wide`]: a 10 % scale of one
/// MTU costs 0.01 (the default weight, 10, of [`ParameterSet::personalised`] ten times as
/// much).
pub const LIGHT_PATH_REGULARISATION: f64 = 1.0;

/// The electromechanical delay, s, that goes with [`ParameterSet::personalised_wide`] (the
/// subject's `electromechanical_delay`, not a calibrated quantity; SPEC §9 and CEINMS use
/// 0.01 s). Measured delays between surface EMG and force are some 30–100 ms (Cavanagh & Komi
/// 1979; Corcos et al. 1992); with 40 ms the ablation's row 16 predicted the EMG-driven moments
/// best out of sample (`docs/validation.md`). A whole number of samples at 100 Hz (4), 200 Hz
/// (8), 250 Hz (10), 500 and 1000 Hz, as the model requires.
pub const PERSONALISED_WIDE_DELAY: f64 = 0.04;

impl ParameterSet {
    /// The ablation's best set out of sample (`docs/validation.md`, row 12):
    /// [`ParameterSet::personalised`] with the penalty weight [`LIGHT_PATH_REGULARISATION`]
    /// ([`ParameterSet::with_path_regularisation`]), the wider lengths
    /// ([`ParameterSet::with_wide_lengths`]) and the wider strength
    /// ([`ParameterSet::with_wide_strength`]); the entries, their order and their sharing are
    /// [`ParameterSet::personalised`]'s.
    ///
    /// ```
    /// use impulso_calibration::{ParameterSet, Quantity, Range, WIDE_STRENGTH};
    /// let set = ParameterSet::personalised_wide();
    /// assert_eq!(set.parameters.len(), ParameterSet::personalised().parameters.len());
    /// let strength = set.parameters.iter().find(|p| p.quantity == Quantity::Strength).unwrap();
    /// assert_eq!(strength.range, Range::Absolute(WIDE_STRENGTH));
    /// let k = set.parameters.last().unwrap();
    /// assert_eq!((k.quantity, k.regularisation), (Quantity::PathScale, Some(1.0)));
    /// ```
    pub fn personalised_wide() -> Self {
        Self::personalised()
            .with_path_regularisation(LIGHT_PATH_REGULARISATION)
            .with_wide_lengths()
            .with_wide_strength()
    }

    /// The same set with the range of every entry of `quantity` replaced by `range`.
    pub fn with_range(mut self, quantity: Quantity, range: Range) -> Self {
        for p in &mut self.parameters {
            if p.quantity == quantity {
                p.range = range;
            }
        }
        self
    }

    /// The same set with the penalty weight `w` on every `path_scale` entry.
    pub fn with_path_regularisation(mut self, w: f64) -> Self {
        for p in &mut self.parameters {
            if p.quantity == Quantity::PathScale {
                p.regularisation = Some(w);
            }
        }
        self
    }

    /// Tendon slack lengths within [`WIDE_TENDON_SLACK_LENGTH`] and optimal fibre lengths
    /// within [`WIDE_OPTIMAL_FIBER_LENGTH`] of their initial values.
    pub fn with_wide_lengths(self) -> Self {
        self.with_range(
            Quantity::TendonSlackLength,
            Range::Relative(WIDE_TENDON_SLACK_LENGTH),
        )
        .with_range(
            Quantity::OptimalFiberLength,
            Range::Relative(WIDE_OPTIMAL_FIBER_LENGTH),
        )
    }

    /// Strength coefficients in [`WIDE_STRENGTH`].
    pub fn with_wide_strength(self) -> Self {
        self.with_range(Quantity::Strength, Range::Absolute(WIDE_STRENGTH))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parameters::{Assignment, PERSONALISED_PATH_SCALE};

    /// Every entry of the wide set, written out: what `docs/calibration.md` lists.
    #[test]
    fn the_wide_set_is_the_documented_one() {
        let set = ParameterSet::personalised_wide();
        let entries: Vec<(Quantity, Assignment, Range, Option<f64>)> = set
            .parameters
            .iter()
            .map(|p| (p.quantity, p.assignment.clone(), p.range, p.regularisation))
            .collect();
        use Assignment::{PerMtu, SubjectGroups};
        use Range::{Absolute, Relative};
        assert_eq!(
            entries,
            vec![
                (Quantity::C1, PerMtu, Absolute([-0.95, -0.05]), None),
                (Quantity::C2, PerMtu, Absolute([-0.95, -0.05]), None),
                (
                    Quantity::ShapeFactor,
                    PerMtu,
                    Absolute([-2.999, -0.001]),
                    None
                ),
                (
                    Quantity::TendonSlackLength,
                    PerMtu,
                    Relative([0.85, 1.15]),
                    None
                ),
                (
                    Quantity::OptimalFiberLength,
                    PerMtu,
                    Relative([0.9, 1.1]),
                    None
                ),
                (
                    Quantity::Strength,
                    SubjectGroups,
                    Absolute([0.25, 4.0]),
                    None
                ),
                (Quantity::PathScale, PerMtu, Absolute([0.8, 1.2]), Some(1.0)),
            ]
        );
        assert_eq!(PERSONALISED_PATH_SCALE, [0.8, 1.2]);
        assert!(set.parameters.iter().all(|p| p.mtus.is_none()));
    }

    /// The edits touch only what they name.
    #[test]
    fn edits_touch_only_their_quantity() {
        let paper = ParameterSet::sartori2013();
        let wide = paper.clone().with_wide_strength();
        for (a, b) in paper.parameters.iter().zip(&wide.parameters) {
            assert_eq!(a == b, a.quantity != Quantity::Strength, "{}", a.quantity);
        }
        // No path scale: the weight has nothing to act on.
        assert_eq!(paper.clone().with_path_regularisation(3.0), paper);
        let lengths = paper.clone().with_wide_lengths();
        let changed: Vec<Quantity> = paper
            .parameters
            .iter()
            .zip(&lengths.parameters)
            .filter(|(a, b)| a != b)
            .map(|(a, _)| a.quantity)
            .collect();
        assert_eq!(
            changed,
            [Quantity::TendonSlackLength, Quantity::OptimalFiberLength]
        );
    }
}
