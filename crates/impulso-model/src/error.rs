//! The error type of `impulso-model`: every error names what it is about (the subject field,
//! the MTU, the DOF, the frame), and errors of the stages below keep their own description.

use thiserror::Error;

/// Result alias of `impulso-model`.
pub type Result<T, E = ModelError> = std::result::Result<T, E>;

/// What can go wrong building a subject, preparing a trial or running the model.
#[derive(Debug, Error)]
pub enum ModelError {
    /// A top-level field of a subject file that this build does not read (`format`,
    /// `version`) or that does not parse (`kinematics`).
    #[error("subject file, field '{field}': {reason}")]
    SubjectFile {
        /// The field.
        field: &'static str,
        /// What is wrong and what is expected.
        reason: String,
    },

    /// A top-level subject field with an invalid value (`dofs`, `mtus`,
    /// `electromechanical_delay`).
    #[error("subject field '{field}': {reason}")]
    SubjectField {
        /// The field.
        field: &'static str,
        /// What is wrong and what is expected.
        reason: String,
    },

    /// One MTU of a subject (or of the `.osim` it is built from).
    #[error("{}: {reason}", mtu_place(mtu, part))]
    Mtu {
        /// The MTU's name (empty when the name itself is missing).
        mtu: String,
        /// What of the MTU.
        part: MtuPart,
        /// What is wrong and what is expected.
        reason: String,
    },

    /// A DOF of a subject, or the kinematics grid of one.
    #[error("{}DOF '{dof}': {reason}", if *.grid { "kinematics grid of " } else { "" })]
    Dof {
        /// The DOF (OpenSim coordinate name).
        dof: String,
        /// Whether the kinematics grid of the DOF is at fault (its range or intervals).
        grid: bool,
        /// What is wrong and what is expected.
        reason: String,
    },

    /// A strength group of a subject.
    #[error("strength group '{group}': {reason}")]
    StrengthGroup {
        /// The group's name.
        group: String,
        /// What is wrong and what is expected.
        reason: String,
    },

    /// An OpenSim model a subject cannot be built from (as a whole).
    #[error("model '{model}': {reason}")]
    OsimModel {
        /// The model's name.
        model: String,
        /// What is wrong.
        reason: String,
    },

    /// An EMG mapping that does not fit the subject or the EMG channels.
    #[error("EMG mapping{}", emg_mapping_message(mtu, problem))]
    EmgMapping {
        /// The MTU of the mapping's entry.
        mtu: String,
        /// What is wrong with it.
        problem: EmgMappingProblem,
    },

    /// A weight of the EMG-assisted (hybrid) objective that is negative or not finite.
    #[error("hybrid weight {weight}: {value}: must be finite and >= 0")]
    HybridWeight {
        /// `alpha`, `beta` or `gamma`.
        weight: &'static str,
        /// The value given.
        value: f64,
    },

    /// Hybrid weights that are all zero (the objective would be constant).
    #[error("hybrid weights alpha, beta, gamma: all zero: the objective would be constant")]
    HybridWeightsAllZero,

    /// A synthesised or adjusted MTU of the EMG-assisted mode that cannot be one.
    #[error("{}", hybrid_mtu_message(mtu, problem))]
    HybridMtu {
        /// The MTU as named in the list.
        mtu: String,
        /// What is wrong with it.
        problem: HybridMtuProblem,
    },

    /// An EMG-assisted setup with no MTU synthesised or adjusted.
    #[error("hybrid MTUs: no MTU is synthesised or adjusted: nothing to optimise")]
    HybridNothingToOptimise,

    /// A subject file that is not valid JSON or misses a field; `context` says where.
    #[error("{context}: {cause}")]
    Json {
        /// `subject file`, `MTU 'soleus_r'`, `EMG mapping`, …
        context: String,
        /// The JSON error (with its line and column; shown in the message, so not also
        /// chained as a source, which would print the location twice).
        cause: serde_json::Error,
    },

    /// An MTU index beyond the model's MTUs ([`crate::Model::set_mtu_parameters`],
    /// [`crate::Model::simulate_mtu`]).
    #[error("MTU #{index}: the model has {count} MTUs")]
    MtuIndex {
        /// The index given.
        index: usize,
        /// The model's number of MTUs.
        count: usize,
    },

    /// An excitation of an MTU that is not finite or not there.
    #[error("excitation of MTU '{mtu}': {problem}")]
    Excitation {
        /// The MTU.
        mtu: String,
        /// What is wrong, and where.
        problem: ExcitationProblem,
    },

    /// A moment arm that is not finite, given to [`crate::Model::step_prescribed`].
    #[error("moment arm of MTU '{mtu}' about '{dof}': non-finite at frame {frame}")]
    NonFiniteMomentArm {
        /// The MTU.
        mtu: String,
        /// The DOF.
        dof: String,
        /// The model's frame.
        frame: usize,
    },

    /// The moment arms of one MTU about one DOF (given geometry).
    #[error("MTU '{mtu}', moment arm about '{dof}': {reason}")]
    MomentArm {
        /// The MTU.
        mtu: String,
        /// The DOF.
        dof: String,
        /// What is wrong and what is expected.
        reason: String,
    },

    /// Inputs that do not fit the model or the trial (lengths, columns, rates).
    #[error("{what}: {reason}")]
    Input {
        /// Which input.
        what: String,
        /// Why it does not fit.
        reason: String,
    },

    /// A slice of the wrong length.
    #[error("{what}: expected {expected} values, found {found}")]
    LengthMismatch {
        /// What was being compared.
        what: String,
        /// The length required.
        expected: usize,
        /// The length found.
        found: usize,
    },

    /// From `impulso-core` (time series, stances, metrics).
    #[error(transparent)]
    Core(#[from] impulso_core::Error),

    /// From `impulso-activation` (activation parameters, delay, excitations).
    #[error(transparent)]
    Activation(#[from] impulso_activation::ActivationError),

    /// From `impulso-hill` (MTU parameters, curves, frames).
    #[error(transparent)]
    Hill(#[from] impulso_hill::HillError),

    /// From `impulso-kinematics` (splines, poses).
    #[error(transparent)]
    Kinematics(#[from] impulso_kinematics::KinematicsError),

    /// From `impulso-primitives` (primitive sets, XP mappings, stance phases).
    #[error(transparent)]
    Primitives(#[from] impulso_primitives::PrimitivesError),

    /// From `impulso-osim` (the `.osim` model and its paths; the `osim` feature).
    #[cfg(feature = "osim")]
    #[error(transparent)]
    Osim(#[from] impulso_osim::OsimError),
}

/// The part of an MTU a [`ModelError::Mtu`] is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MtuPart {
    /// The MTU as a whole (its muscle class, its place in a list).
    Whole,
    /// One field of the MTU in the subject file (`name`, `dofs`).
    Field(&'static str),
    /// Its kinematics (its spline, the DOFs the spline depends on).
    Kinematics,
    /// Its force curves (the subject's `curves` field).
    Curves,
    /// The `.osim` muscle it is built from.
    Muscle,
}

/// `MTU 'soleus_r', field 'dofs'`, `MTU 'soleus_r', kinematics`, `muscle 'soleus_r'`, …
fn mtu_place(mtu: &str, part: &MtuPart) -> String {
    if mtu.is_empty() {
        return "an MTU".into();
    }
    match part {
        MtuPart::Whole => format!("MTU '{mtu}'"),
        MtuPart::Field(field) => format!("MTU '{mtu}', field '{field}'"),
        MtuPart::Kinematics => format!("MTU '{mtu}', kinematics"),
        MtuPart::Curves => format!("MTU '{mtu}', subject field 'curves'"),
        MtuPart::Muscle => format!("muscle '{mtu}'"),
    }
}
/// What is wrong with an MTU's excitation ([`ModelError::Excitation`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ExcitationProblem {
    /// Not finite (`value`) at `at`.
    NonFinite {
        /// The value found.
        value: f64,
        /// Where.
        at: SamplePlace,
    },
    /// The excitations have no sample `sample` (they have `len`).
    Missing {
        /// The sample asked for.
        sample: usize,
        /// The samples there are.
        len: usize,
    },
}

/// Where in a trial a value was found: a model frame, an instant or a sample of the input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SamplePlace {
    /// The model's frame.
    Frame(usize),
    /// An instant, s.
    Time(f64),
    /// A sample (row) of the input.
    Sample(usize),
}

impl std::fmt::Display for ExcitationProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ExcitationProblem::NonFinite { value, at } => match at {
                SamplePlace::Frame(k) => write!(f, "non-finite ({value}) at frame {k}"),
                SamplePlace::Time(t) => write!(f, "non-finite ({value}) at t = {t} s"),
                SamplePlace::Sample(r) => write!(f, "non-finite ({value}) at sample {r}"),
            },
            ExcitationProblem::Missing { sample, len } => {
                write!(f, "no sample {sample} (it has {len})")
            }
        }
    }
}

/// What is wrong with one entry of an EMG mapping ([`ModelError::EmgMapping`]).
#[derive(Debug, Clone, PartialEq)]
pub enum EmgMappingProblem {
    /// The subject has no MTU of that name.
    UnknownMtu,
    /// The MTU has two entries.
    ListedTwice,
    /// The EMG has no channel of that name.
    UnknownChannel {
        /// The channel named in the mapping.
        channel: String,
        /// The EMG's channels, comma separated.
        channels: String,
    },
    /// A channel weight that is negative or not finite.
    Weight {
        /// The channel.
        channel: String,
        /// The weight given.
        weight: f64,
    },
}

/// What is wrong with one MTU of an EMG-assisted setup ([`ModelError::HybridMtu`]).
#[derive(Debug, Clone, PartialEq)]
pub enum HybridMtuProblem {
    /// The model has no MTU of that name; `role` is `synthesised` or `adjusted`.
    Unknown {
        /// The list it was named in.
        role: &'static str,
    },
    /// Named twice in the same list.
    ListedTwice {
        /// The list it was named in.
        role: &'static str,
    },
    /// Named in both lists.
    BothRoles,
    /// An adjusted MTU that the excitation generator gives nothing (0 throughout).
    NothingToAdjust {
        /// The trial's drive (`EMG`, `primitives`, …).
        drive: String,
    },
}

/// The part of [`ModelError::EmgMapping`]'s message after `EMG mapping`.
fn emg_mapping_message(mtu: &str, problem: &EmgMappingProblem) -> String {
    match problem {
        EmgMappingProblem::UnknownMtu => format!(": unknown MTU '{mtu}' (not in the subject)"),
        EmgMappingProblem::ListedTwice => format!(": MTU '{mtu}' is listed twice"),
        EmgMappingProblem::UnknownChannel { channel, channels } => {
            format!(", MTU '{mtu}': unknown channel '{channel}' (channels: {channels})")
        }
        EmgMappingProblem::Weight { channel, weight } => {
            format!(", MTU '{mtu}': weight {weight} of channel '{channel}' must be finite and >= 0")
        }
    }
}

/// [`ModelError::HybridMtu`]'s message.
fn hybrid_mtu_message(mtu: &str, problem: &HybridMtuProblem) -> String {
    match problem {
        HybridMtuProblem::Unknown { role } => {
            format!("{role} MTU '{mtu}': the model has no MTU of that name")
        }
        HybridMtuProblem::ListedTwice { role } => format!("{role} MTU '{mtu}': listed twice"),
        HybridMtuProblem::BothRoles => {
            format!("MTU '{mtu}': is both synthesised and adjusted: list it once")
        }
        HybridMtuProblem::NothingToAdjust { drive } => format!(
            "adjusted MTU '{mtu}': the excitation generator gives it nothing to adjust \
             ({drive}: 0 throughout); synthesise it instead"
        ),
    }
}

impl ModelError {
    /// A [`ModelError::Mtu`] error.
    pub fn mtu(mtu: impl Into<String>, part: MtuPart, reason: impl Into<String>) -> Self {
        ModelError::Mtu {
            mtu: mtu.into(),
            part,
            reason: reason.into(),
        }
    }

    /// A [`ModelError::SubjectField`] error.
    pub fn subject_field(field: &'static str, reason: impl Into<String>) -> Self {
        ModelError::SubjectField {
            field,
            reason: reason.into(),
        }
    }

    /// A [`ModelError::StrengthGroup`] error.
    pub fn strength_group(group: impl Into<String>, reason: impl Into<String>) -> Self {
        ModelError::StrengthGroup {
            group: group.into(),
            reason: reason.into(),
        }
    }

    /// An [`ModelError::Input`] error.
    pub fn input(what: impl Into<String>, reason: impl Into<String>) -> Self {
        ModelError::Input {
            what: what.into(),
            reason: reason.into(),
        }
    }

    /// A [`ModelError::Json`] error.
    pub fn json(context: impl Into<String>, source: serde_json::Error) -> Self {
        ModelError::Json {
            context: context.into(),
            cause: source,
        }
    }
}

/// Checks that `found` equals `expected`, naming `what`.
pub(crate) fn check_len(what: &str, expected: usize, found: usize) -> Result<()> {
    if expected == found {
        Ok(())
    } else {
        Err(ModelError::LengthMismatch {
            what: what.into(),
            expected,
            found,
        })
    }
}
