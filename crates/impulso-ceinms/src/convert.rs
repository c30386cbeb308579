//! CEINMS files as `impulso-model` inputs: the subject ([`to_model_subject`]), the prescribed
//! geometry of a trial ([`CeinmsTrial::geometry`]) and the EMG mapping of an excitation
//! generator ([`ExcitationGenerator::emg_mapping`]) or of CEINMS-RT channels
//! ([`channel_mapping`]). With these the general model runs CEINMS's cases; `impulso ceinms
//! run` goes through [`crate::CeinmsModel`], the same model with the options and the frame
//! schedule that follow CEINMS where a general model need not (`docs/ceinms.md`: the pre-roll,
//! subsampled EMG, the frame times, the logged elastic force).

use impulso_model::{
    ActivationParameters, CurvePoints, Curves, EmgMapping, MtuChannels, MtuParameters, Subject,
    SubjectMtu, TendonModel, TrialGeometry, WeightedChannel, gait2392_strength_groups,
};

use crate::error::{CeinmsError, Result};
use crate::excitation::ExcitationGenerator;
use crate::subject::{CeinmsMtu, CeinmsSubject, CurveName, Dialect};
use crate::trial::CeinmsTrial;

/// An `impulso-model` subject made from a CEINMS file, and what had to be adjusted.
#[derive(Debug, Clone)]
pub struct ModelSubject {
    /// The subject (no kinematics: give the trial's geometry, [`CeinmsTrial::geometry`]).
    pub subject: Subject,
    /// One line per adjustment (a CEINMS-RT shape factor outside Impulso's range, a strength
    /// group left out because its members differ, …); empty when none was needed.
    pub notes: Vec<String>,
}

/// The `impulso-model` subject of a CEINMS subject, with `tendon`.
///
/// * MTUs in the file's order, each spanning the DOFs that list it; CEINMS-RT subjects keep
///   only the MTUs spanning a DOF (as CEINMS-RT builds them), pennation in radians.
/// * `damping` and `percentageChange` from the defaults; the global `emDelay` (0 for CEINMS-RT
///   files, which do not give it: set `electromechanical_delay` yourself).
/// * The curves the file gives, CEINMS's defaults for the others.
/// * Strength groups: SPEC §9's gait2392 groups of the MTUs present, each kept only when its
///   members have the same strength coefficient in the file (a note names the others).
/// * A shape factor above 0 (CEINMS-RT's uncalibrated +0.1; Impulso's range is (−3, 0]) is
///   taken as 0, the linear limit, with a note.
pub fn to_model_subject(subject: &CeinmsSubject, tendon: TendonModel) -> Result<ModelSubject> {
    let subject = match subject.dialect {
        Dialect::Ceinms => subject.clone(),
        Dialect::CeinmsRt => subject.spanning_only(),
    };
    let mut notes = Vec::new();
    let mtus: Vec<SubjectMtu> = subject
        .mtus
        .iter()
        .map(|m| {
            let mut mtu = model_mtu(&subject, m);
            if mtu.activation.shape_factor > 0.0 {
                notes.push(format!(
                    "MTU '{}': shape factor {} is outside (−3, 0]; taken as 0 (linear)",
                    m.name, mtu.activation.shape_factor
                ));
                mtu.activation.shape_factor = 0.0;
            }
            mtu
        })
        .collect();
    let strength = |name: &str| subject.mtu(name).map(|m| m.strength_coefficient);
    let strength_groups = gait2392_strength_groups(|name| subject.mtu(name).is_some())
        .into_iter()
        .filter(|g| {
            let first = strength(&g.mtus[0]);
            let same = g.mtus.iter().all(|m| strength(m) == first);
            if !same {
                notes.push(format!(
                    "strength group '{}' left out: its MTUs have different strength coefficients",
                    g.name
                ));
            }
            same
        })
        .collect();
    let curves = model_curves(&subject);
    let name = match &subject.calibration_info {
        Some(crate::CalibrationInfo::Uncalibrated { subject_id, .. }) => subject_id.clone(),
        _ => String::from("CEINMS subject"),
    };
    let model = Subject {
        name,
        dofs: subject.dofs.iter().map(|d| d.name.clone()).collect(),
        mtus,
        strength_groups,
        electromechanical_delay: subject.em_delay(),
        tendon,
        optimal_fiber_length_change: subject.defaults.percentage_change,
        curves: curves.into(),
        kinematics: None,
        path_scales: Vec::new(),
    };
    model
        .validate()
        .map_err(|e| CeinmsError::mismatch(format!("the converted subject: {e}")))?;
    Ok(ModelSubject {
        subject: model,
        notes,
    })
}

/// MTU `m` of `subject` as an `impulso-model` MTU: the DOFs that list it, its parameters, the
/// defaults' damping, its activation parameters as the file gives them.
pub(crate) fn model_mtu(subject: &CeinmsSubject, m: &CeinmsMtu) -> SubjectMtu {
    SubjectMtu {
        parameters: MtuParameters::new(
            m.name.clone(),
            m.max_isometric_force,
            m.optimal_fibre_length,
            m.tendon_slack_length,
            m.pennation_angle,
        )
        .with_max_contraction_velocity(m.max_contraction_velocity())
        .with_damping(subject.defaults.damping)
        .with_strength(m.strength_coefficient)
        .with_optimal_length_change(subject.defaults.percentage_change),
        short_name: String::new(),
        dofs: subject
            .dofs
            .iter()
            .filter(|d| d.mtus.contains(&m.name))
            .map(|d| d.name.clone())
            .collect(),
        activation: ActivationParameters {
            c1: m.c1,
            c2: m.c2,
            shape_factor: m.shape_factor,
        },
    }
}

/// The curve points of `subject`: its own where it gives them, CEINMS's defaults otherwise.
pub(crate) fn model_curves(subject: &CeinmsSubject) -> Curves {
    let curve = |name: CurveName, default: CurvePoints| -> CurvePoints {
        subject
            .defaults
            .curve(name)
            .map_or(default, |c| CurvePoints {
                x: c.x.clone(),
                y: c.y.clone(),
            })
    };
    let d = Curves::default();
    Curves {
        active_force_length: curve(CurveName::ActiveForceLength, d.active_force_length),
        passive_force_length: curve(CurveName::PassiveForceLength, d.passive_force_length),
        force_velocity: curve(CurveName::ForceVelocity, d.force_velocity),
        tendon_force_strain: curve(CurveName::TendonForceStrain, d.tendon_force_strain),
    }
}

/// The EMG mapping of CEINMS-RT `<Channels>`: an MTU on `k` channels takes their mean
/// (weight `1/k` each), as CEINMS-RT's `musclesNamesOnChannel` combines them; MTUs on no
/// channel are passive.
pub fn channel_mapping(subject: &CeinmsSubject) -> EmgMapping {
    let mtus = subject
        .mtus
        .iter()
        .filter_map(|m| {
            let on: Vec<&str> = subject
                .channels
                .iter()
                .filter(|c| c.mtus.contains(&m.name))
                .map(|c| c.name.as_str())
                .collect();
            (!on.is_empty()).then(|| MtuChannels {
                mtu: m.name.clone(),
                channels: on
                    .iter()
                    .map(|c| WeightedChannel {
                        channel: c.to_string(),
                        weight: 1.0 / on.len() as f64,
                    })
                    .collect(),
            })
        })
        .collect();
    EmgMapping { mtus }
}

impl ExcitationGenerator {
    /// The generator as an `impulso-model` EMG mapping (excitations with no input are left
    /// out: passive MTUs).
    pub fn emg_mapping(&self) -> EmgMapping {
        EmgMapping {
            mtus: self
                .excitations
                .iter()
                .filter(|e| !e.inputs.is_empty())
                .map(|e| MtuChannels {
                    mtu: e.mtu.clone(),
                    channels: e
                        .inputs
                        .iter()
                        .map(|i| WeightedChannel {
                            channel: i.signal.clone(),
                            weight: i.weight,
                        })
                        .collect(),
                })
                .collect(),
        }
    }
}

impl CeinmsTrial {
    /// The trial's lengths and moment arms as the prescribed geometry of `subject` (made by
    /// [`to_model_subject`] from the same CEINMS subject).
    pub fn geometry(&self, subject: &Subject) -> Result<TrialGeometry> {
        let arms: Vec<(String, impulso_core::TimeSeries)> = subject
            .dofs
            .iter()
            .zip(&self.moment_arms)
            .map(|(d, a)| (d.clone(), a.clone()))
            .collect();
        TrialGeometry::prescribed(subject, &self.mtu_lengths, &arms)
            .map_err(|e| CeinmsError::mismatch(format!("the trial's geometry: {e}")))
    }
}
