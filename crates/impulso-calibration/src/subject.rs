//! The subject as calibration reads and writes it: the calibratable values of each MTU of an
//! [`impulso_model::Subject`], read through its accessors, and a point of a [`Layout`] written
//! back into a subject.

use impulso_model::{Subject, SubjectMtu};

use crate::error::{CalibrationError, Result};
use crate::layout::{Layout, QuantityValues};
use crate::parameters::Quantity;

/// The values of every [`Quantity`] of MTU `m` of `subject`, indexed by [`Quantity::index`].
///
/// # Panics
/// When `m` is not an MTU index of `subject`.
pub fn quantity_values(subject: &Subject, m: usize) -> QuantityValues {
    let hill = subject.hill_parameters(m);
    let activation = subject.mtus[m].activation_parameters();
    Quantity::ALL.map(|q| match q {
        Quantity::C1 => activation.c1,
        Quantity::C2 => activation.c2,
        Quantity::ShapeFactor => activation.shape_factor,
        Quantity::OptimalFiberLength => hill.optimal_fiber_length,
        Quantity::TendonSlackLength => hill.tendon_slack_length,
        Quantity::Strength => hill.strength,
        Quantity::PathScale => subject.path_scale(m),
    })
}

/// Writes `values` (indexed by [`Quantity::index`]) into `mtu`, the other parameters untouched;
/// the path scale is the subject's ([`Subject::set_path_scales`]), not the MTU's.
pub(crate) fn set_quantity_values(mtu: &mut SubjectMtu, values: &QuantityValues) {
    mtu.activation.c1 = values[Quantity::C1.index()];
    mtu.activation.c2 = values[Quantity::C2.index()];
    mtu.activation.shape_factor = values[Quantity::ShapeFactor.index()];
    mtu.optimal_fiber_length = values[Quantity::OptimalFiberLength.index()];
    mtu.tendon_slack_length = values[Quantity::TendonSlackLength.index()];
    mtu.strength = values[Quantity::Strength.index()];
}

impl Layout {
    /// `subject` with the values of point `x` (the other parameters untouched), validated.
    /// `subject` must be the one the layout was resolved for.
    pub fn calibrated_subject(&self, x: &[f64], subject: &Subject) -> Result<Subject> {
        if subject.mtus.len() != self.mtu_names().len()
            || subject
                .mtus
                .iter()
                .zip(self.mtu_names())
                .any(|(m, n)| &m.name != n)
        {
            return Err(CalibrationError::setting(
                "subject",
                &subject.name,
                "is not the subject the parameter set was resolved for",
            ));
        }
        let mut out = subject.clone();
        let values = self.values(x);
        for (m, v) in out.mtus.iter_mut().zip(&values) {
            set_quantity_values(m, v);
        }
        let scales: Vec<f64> = values
            .iter()
            .map(|v| v[Quantity::PathScale.index()])
            .collect();
        out.set_path_scales(&scales)?;
        out.validate()?;
        Ok(out)
    }

    /// Checks that the parameters at the lower and at the upper corner of the search box (each
    /// parameter grows with its coordinate, so these are its extremes) are plausible
    /// (`impulso_hill::limits`): a run never searches among subjects no human could be.
    pub fn check_plausible(&self, subject: &Subject) -> Result<()> {
        let corners = [
            (
                "lower",
                self.coordinates().iter().map(|c| c.lower).collect(),
            ),
            (
                "upper",
                self.coordinates().iter().map(|c| c.upper).collect(),
            ),
        ];
        for (corner, x) in corners {
            let x: Vec<f64> = x;
            let implausible =
                |reason: String| CalibrationError::ImplausibleBounds { corner, reason };
            let bounded = self
                .calibrated_subject(&x, subject)
                .map_err(|e| implausible(e.to_string()))?;
            for m in 0..bounded.mtus.len() {
                bounded
                    .hill_parameters(m)
                    .check_plausible()
                    .map_err(|e| implausible(e.to_string()))?;
            }
        }
        Ok(())
    }
}
