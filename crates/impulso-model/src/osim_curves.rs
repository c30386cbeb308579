//! The `.osim` side of a subject's curves (the `osim` feature): each muscle's
//! `Thelen2003Muscle` or `Millard2012EquilibriumMuscle` properties, as `impulso-osim` reads
//! them, into `impulso-hill`'s curve parameters.

use impulso_hill::Thelen2003Parameters;
use impulso_osim::{Millard2012Properties, Thelen2003Properties};

use crate::curves::{MillardMuscle, PerMtu, SubjectCurves};
use crate::error::MtuPart;
use crate::{ModelError, Result};

/// Which curves a subject built from an `.osim` gets ([`crate::subject_from_osim`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CurveChoice {
    /// The muscle class's own curves (the natural default: the model's author chose them):
    /// Thelen2003 for `Thelen2003Muscle`, Millard2012 for `Millard2012EquilibriumMuscle`,
    /// from each muscle's properties. A muscle of another class, or MTUs of two classes, is
    /// an error naming the MTU and class.
    #[default]
    Model,
    /// CEINMS's default point sets (the paper's and CEINMS's curves), for every MTU.
    Ceinms,
    /// OpenSim's Thelen2003 curves: each `Thelen2003Muscle`'s properties, OpenSim's defaults
    /// for muscles of other classes.
    Thelen2003,
    /// OpenSim's Millard2012 curves: each `Millard2012EquilibriumMuscle`'s properties,
    /// OpenSim's defaults for muscles of other classes.
    Millard2012,
}

/// The curves of the subject MTUs `names` of `model` by `choice`.
pub fn curves_from_osim(
    model: &impulso_osim::Model,
    names: &[&str],
    choice: CurveChoice,
) -> Result<SubjectCurves> {
    use impulso_osim::MuscleCurves;
    let empty = || ModelError::OsimModel {
        model: model.name().to_string(),
        reason: "no muscle to take curves from".into(),
    };
    let muscles = names
        .iter()
        .map(|n| Ok((n.to_string(), model.muscle(n)?)))
        .collect::<Result<Vec<_>>>()?;
    let thelen = |m: &impulso_osim::Muscle| match m.curves {
        Some(MuscleCurves::Thelen2003(p)) => p,
        _ => Thelen2003Properties::OPENSIM_DEFAULT,
    };
    let millard = |m: &impulso_osim::Muscle| match m.curves {
        Some(MuscleCurves::Millard2012(p)) => p,
        _ => Millard2012Properties::OPENSIM_DEFAULT,
    };
    let thelen_list = || -> Vec<(String, Thelen2003Parameters)> {
        muscles
            .iter()
            .map(|(n, m)| (n.clone(), thelen2003_parameters(&thelen(m))))
            .collect()
    };
    let millard_list = || -> Vec<(String, MillardMuscle)> {
        muscles
            .iter()
            .map(|(n, m)| (n.clone(), millard_muscle(&millard(m))))
            .collect()
    };
    match choice {
        CurveChoice::Ceinms => Ok(SubjectCurves::default()),
        CurveChoice::Thelen2003 => Ok(SubjectCurves::Thelen2003(
            PerMtu::from_list(&thelen_list()).ok_or_else(empty)?,
        )),
        CurveChoice::Millard2012 => Ok(SubjectCurves::Millard2012(
            PerMtu::from_list(&millard_list()).ok_or_else(empty)?,
        )),
        CurveChoice::Model => {
            let (first_name, first) = muscles.first().ok_or_else(empty)?;
            for (name, m) in &muscles {
                if m.curves.is_none() {
                    return Err(ModelError::mtu(
                        name,
                        MtuPart::Whole,
                        format!(
                            "its class {} has no curve set in Impulso (Thelen2003Muscle and \
                             Millard2012EquilibriumMuscle have): choose the curves with \
                             --curves ceinms|thelen2003|millard2012",
                            m.class
                        ),
                    ));
                }
                if m.class != first.class {
                    return Err(ModelError::mtu(
                        name,
                        MtuPart::Whole,
                        format!(
                            "its class {} differs from {first_name}'s {}: a subject has one curve \
                             set; choose it with --curves ceinms|thelen2003|millard2012",
                            m.class, first.class
                        ),
                    ));
                }
            }
            Ok(match first.curves {
                Some(MuscleCurves::Thelen2003(_)) => {
                    SubjectCurves::Thelen2003(PerMtu::from_list(&thelen_list()).ok_or_else(empty)?)
                }
                _ => SubjectCurves::Millard2012(
                    PerMtu::from_list(&millard_list()).ok_or_else(empty)?,
                ),
            })
        }
    }
}

/// `impulso-hill`'s Thelen2003 constants from OpenSim's properties.
pub fn thelen2003_parameters(p: &Thelen2003Properties) -> Thelen2003Parameters {
    Thelen2003Parameters {
        fmax_tendon_strain: p.FmaxTendonStrain,
        fmax_muscle_strain: p.FmaxMuscleStrain,
        kshape_active: p.KshapeActive,
        kshape_passive: p.KshapePassive,
        af: p.Af,
        flen: p.Flen,
        fv_linear_extrap_threshold: p.fv_linear_extrap_threshold,
    }
}

/// A Millard muscle's curves (`impulso-hill`'s parameters and its `fiber_damping`) from
/// OpenSim's properties.
pub fn millard_muscle(p: &Millard2012Properties) -> MillardMuscle {
    MillardMuscle {
        fiber_damping: p.fiber_damping,
        curves: p.curves,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Subject files written before the curves were `impulso-hill`'s types held
    /// `impulso-osim`'s: the same JSON, field for field.
    #[test]
    fn the_curves_write_as_impulso_osims_properties_did() {
        let mut millard = Millard2012Properties::OPENSIM_DEFAULT;
        millard.fiber_damping = 0.0;
        millard.curves.tendon_strain_at_one_norm_force = 0.06;
        millard.curves.passive_shape = Some(impulso_osim::CurveShape {
            low: 0.2,
            stiffness_at_one_norm_force: 2.9,
            curviness: 0.75,
        });
        for p in [Millard2012Properties::OPENSIM_DEFAULT, millard] {
            let old = serde_json::to_string(&p).unwrap();
            assert_eq!(serde_json::to_string(&millard_muscle(&p)).unwrap(), old);
            assert_eq!(
                serde_json::from_str::<MillardMuscle>(&old).unwrap(),
                millard_muscle(&p)
            );
        }
        let mut thelen = Thelen2003Properties::OPENSIM_DEFAULT;
        thelen.Flen = 1.8;
        for p in [Thelen2003Properties::OPENSIM_DEFAULT, thelen] {
            let old = serde_json::to_string(&p).unwrap();
            assert_eq!(
                serde_json::to_string(&thelen2003_parameters(&p)).unwrap(),
                old
            );
        }
    }
}
