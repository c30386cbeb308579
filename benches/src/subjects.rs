//! The subjects and inputs the model and scaling benchmarks run: gait2392's 34 right-leg MTUs
//! (the paper's model), all 92 gait2392 muscles (both legs and the trunk, 17 DOFs), and larger
//! synthetic subjects made by replicating the 34 MTUs; joint angles of walk36 and smooth
//! deterministic excitations.

use impulso_core::ids::{Identity, MtuSet};
use impulso_core::{StanceDetector, Trial};
use impulso_kinematics::MtuKinematics;
use impulso_model::{
    EmgMapping, MtuChannels, OsimSubjectOptions, Subject, TendonModel, WeightedChannel,
    subject_from_osim,
};

use crate::fixtures;

/// The generic gait2392 model of the fixtures (92 muscles, 23 coordinates, no wrapping).
pub fn gait2392() -> impulso_osim::Model {
    impulso_osim::Model::from_file(fixtures().join("models/gait2392_thelen2003muscle.osim"))
        .expect("fixture")
}

/// The paper's subject from gait2392 ([`OsimSubjectOptions::default`]: 34 right-leg MTUs,
/// 6 DOFs, kinematics fitted from the exact paths), with the given tendon.
pub fn gait2392_34(model: &impulso_osim::Model, tendon: TendonModel) -> Subject {
    let options = OsimSubjectOptions {
        tendon,
        ..OsimSubjectOptions::default()
    };
    subject_from_osim(model, &options, &|_, _| {})
        .expect("gait2392 subject")
        .0
}

/// `subject` with another tendon model (the kinematics fit is the slow part of building one).
pub fn with_tendon(subject: &Subject, tendon: TendonModel) -> Subject {
    let mut out = subject.clone();
    out.tendon = tendon;
    out
}

/// Every muscle of gait2392 (92: both legs and the trunk) about every coordinate they span
/// (17 DOFs: both legs' hips, knees, ankles, subtalar and toe joints, the lumbar joint).
pub fn gait2392_92(model: &impulso_osim::Model, tendon: TendonModel) -> Subject {
    let muscles: Vec<String> = model.muscles().iter().map(|m| m.name.clone()).collect();
    let mut spanned = vec![false; model.coordinates().len()];
    for m in &muscles {
        for c in model.spanned_coordinates(m).expect("muscle of the model") {
            spanned[c] = true;
        }
    }
    let dofs = model
        .coordinates()
        .iter()
        .zip(&spanned)
        .filter(|(_, s)| **s)
        .map(|(c, _)| c.name.clone())
        .collect();
    let options = OsimSubjectOptions {
        dofs,
        muscles,
        tendon,
        strength_groups: Some(Vec::new()),
        ..OsimSubjectOptions::default()
    };
    subject_from_osim(model, &options, &|_, _| {})
        .expect("92-muscle gait2392 subject")
        .0
}

/// A synthetic subject of `n` MTUs: `subject`'s MTUs repeated in order (copies renamed
/// `<name>#<copy>`) with their parameters and kinematics splines, about the same DOFs. The
/// work per MTU is that of the original; only the count grows. No strength groups.
pub fn replicated(subject: &Subject, n: usize) -> Subject {
    let kinematics = subject
        .kinematics
        .as_ref()
        .expect("a subject with kinematics");
    let base = subject.mtus.len();
    let name = |i: usize| match i / base {
        0 => subject.mtus[i % base].name.clone(),
        copy => format!("{}#{copy}", subject.mtus[i % base].name),
    };
    let mut out = subject.clone();
    out.name = format!("{} x{n}", subject.name);
    out.strength_groups = Vec::new();
    out.mtus = (0..n)
        .map(|i| {
            let mut mtu = subject.mtus[i % base].clone();
            mtu.name = name(i);
            mtu.short_name = String::new();
            mtu
        })
        .collect();
    let source = kinematics.mtus();
    let spline_of = |i: usize| {
        let original = &subject.mtus[i % base].name;
        let k = source
            .index_of(original)
            .expect("every MTU of the subject has a spline");
        kinematics.spline(k).clone()
    };
    out.kinematics = Some(
        MtuKinematics::new(
            kinematics.dofs().clone(),
            MtuSet::new((0..n).map(|i| Identity::new(name(i))).collect()).expect("distinct names"),
            (0..n).map(spline_of).collect(),
            format!("{} replicated to {n} MTUs", kinematics.source()),
        )
        .expect("replicated splines"),
    );
    out.validate().expect("a valid replicated subject");
    out
}

/// The 9 EMG channels → 11 MTUs of the CEINMS-RT subject file: each MTU from the channel of
/// its name, the short head of biceps femoris from the long head's, the vastus intermedius
/// from the mean of the medial and lateral vasti; the other MTUs passive.
pub fn ceinms_rt_mapping(subject: &Subject, channels: &[String]) -> EmgMapping {
    let mut mapping = EmgMapping::by_name(subject, channels).expect("mapping");
    let entry = |mtu: &str, from: &[&str]| MtuChannels {
        mtu: mtu.into(),
        channels: from
            .iter()
            .map(|c| WeightedChannel {
                channel: (*c).into(),
                weight: 1.0 / from.len() as f64,
            })
            .collect(),
    };
    mapping.mtus.push(entry("bifemsh_r", &["bifemlh_r"]));
    mapping
        .mtus
        .push(entry("vas_int_r", &["vas_med_r", "vas_lat_r"]));
    mapping
}

/// The walk36 trial of the CEINMS-RT data (61 s at 100 Hz: angles, EMG, moments, stances).
pub fn walk36() -> Trial {
    let files = impulso_io::TrialFiles::ceinms_rt(fixtures().join("ceinmsrt-lowerlimb/walk36"));
    impulso_io::load_trial("walk36", &files, &StanceDetector::default()).expect("fixture")
}

/// `frames` poses (radians) for the DOFs `dofs`, frame after frame: the right leg's angles
/// from walk36; a left-leg DOF takes its right-leg twin half a stride (55 frames) later; any
/// other DOF (lumbar, toes) stays at 0.
pub fn poses(trial: &Trial, dofs: &[String], frames: usize) -> Vec<Vec<f64>> {
    const HALF_STRIDE: usize = 55;
    let angles = &trial.angles;
    let columns: Vec<Option<(&[f64], usize)>> = dofs
        .iter()
        .map(|d| {
            if let Ok(c) = angles.column(d) {
                Some((c, 0))
            } else {
                let twin = d.strip_suffix("_l").map(|stem| format!("{stem}_r"))?;
                angles.column(&twin).ok().map(|c| (c, HALF_STRIDE))
            }
        })
        .collect();
    assert!(
        angles.len() > frames + HALF_STRIDE,
        "walk36 has enough frames"
    );
    (0..frames)
        .map(|k| {
            columns
                .iter()
                .map(|c| c.map_or(0.0, |(values, shift)| values[k + shift]))
                .collect()
        })
        .collect()
}

/// `frames` excitation vectors for `mtus` MTUs at 100 Hz: smooth bursts between 0.05 and 0.6
/// at the stride frequency (0.9 Hz), each MTU with its own phase. Deterministic.
pub fn excitations(mtus: usize, frames: usize) -> Vec<Vec<f64>> {
    (0..frames)
        .map(|k| {
            (0..mtus)
                .map(|m| {
                    let phase = 2.0 * std::f64::consts::PI * (0.009 * k as f64 + m as f64 / 7.3);
                    0.05 + 0.55 * (0.5 + 0.5 * phase.sin()).powi(3)
                })
                .collect()
        })
        .collect()
}
