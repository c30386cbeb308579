//! CEINMS files converted for `impulso-model`: the general model, run on them, computes what
//! `CeinmsModel` computes (and so what CEINMS computes) for the stiff tendon; and a CEINMS-RT
//! subject, converted, follows inverse dynamics on real gait.

use impulso_ceinms::*;
use impulso_model::{
    EmgDrive, Model, ModelOptions, PreparedTrial, Quantity, TendonModel, TrialGeometry,
    moment_agreement,
};

use crate::common::{ceinms_rt, inputs};
use crate::reproduce::run;

#[test]
fn impulso_model_on_converted_files_matches_the_ceinms_run() {
    let ceinms = run("subject_3dof.xml", "trial_3dof.xml", "exec_stiff.xml");
    let subject = read_subject(inputs().join("subject_3dof.xml")).unwrap();
    let generator = read_excitation_generator(inputs().join("excitationGenerator.xml")).unwrap();
    let trial =
        CeinmsTrial::load_file(inputs().join("trial_3dof.xml"), &subject, &generator).unwrap();
    let converted = to_model_subject(&subject, TendonModel::Rigid).unwrap();
    assert!(converted.notes.is_empty(), "{:?}", converted.notes);
    let s = &converted.subject;
    assert_eq!(s.strength_groups.len(), 11);
    let geometry = trial.geometry(s).unwrap();
    let mut drive =
        EmgDrive::new(s, trial.input_signals.clone(), &generator.emg_mapping()).unwrap();
    let prepared = PreparedTrial::new(s, geometry, &mut drive).unwrap();
    let model = Model::for_trial(
        s,
        &prepared,
        ModelOptions::ceinms_offline(impulso_hill::TendonModel::Rigid),
    )
    .unwrap();
    let out = model.simulate(&prepared).unwrap();
    let close = |what: &str, a: &[f64], b: &[f64]| {
        assert_eq!(a.len(), b.len());
        for (k, (x, y)) in a.iter().zip(b).enumerate() {
            assert!(
                (x - y).abs() <= 1e-10 * y.abs().max(1.0),
                "{what} frame {k}: {x} vs {y}"
            );
        }
    };
    for (m, name) in ceinms.mtu_names.iter().enumerate() {
        let t = &ceinms.traces[m];
        close(
            &format!("activation {name}"),
            out.mtu(Quantity::Activation, m),
            &t.activation,
        );
        close(
            &format!("fibre length {name}"),
            out.mtu(Quantity::FiberLength, m),
            &t.fiber_length,
        );
        close(
            &format!("force {name}"),
            out.mtu(Quantity::Force, m),
            &t.force,
        );
    }
    for d in 0..ceinms.dof_names.len() {
        close(
            &format!("torque {}", ceinms.dof_names[d]),
            out.moment(d),
            &ceinms.torques[d],
        );
    }
}

#[test]
fn ceinms_rt_subjects_convert() {
    let s = read_subject(ceinms_rt().join("subjectCalibrated.xml")).unwrap();
    let converted = to_model_subject(&s, TendonModel::Rigid).unwrap();
    assert_eq!(converted.subject.mtus.len(), 11);
    assert_eq!(converted.subject.electromechanical_delay, 0.0);
    let soleus = converted
        .subject
        .mtus
        .iter()
        .find(|m| m.name == "soleus_r")
        .unwrap();
    assert_eq!(soleus.dofs, ["ankle_angle_r"]);
    assert_eq!(soleus.damping, 0.5);
    // Shape factors above 0 are noted and taken as linear.
    assert!(
        converted.notes.iter().any(|n| n.contains("shape factor")),
        "{:?}",
        converted.notes
    );
    let mapping = channel_mapping(&s.spanning_only());
    let vas_int = mapping.mtus.iter().find(|m| m.mtu == "vas_int_r").unwrap();
    assert_eq!(vas_int.channels.len(), 2);
    assert!(vas_int.channels.iter().all(|c| c.weight == 0.5));
    assert_eq!(mapping.mtus.len(), 11);
}

/// The delay CEINMS-RT calibrated subject 06 with (`<EMD>0.1</EMD>` in `CeinmsCalibration.xml` of
/// github.com/CEINMS-RT/LowerLimbModel, not among the fixtures; subject files do not carry it).
/// With the paper's 10 ms the ankle R² is 0.47 instead of 0.65: the moments lag these envelopes.
const CEINMS_RT_EMD: f64 = 0.1;

/// Smoke check on real data (issue 8, item 5): CEINMS-RT's calibrated subject 06 (rigid
/// tendon, its 11 EMG-driven MTUs, ankle/knee/hip flexion), kinematics from CEINMS-RT's
/// B-spline coefficients, EMG-driven by the general model over the stances of walk36, against
/// inverse dynamics.
#[test]
fn ceinms_rt_subject_follows_inverse_dynamics_over_walk36_stances() {
    let file = read_subject(ceinms_rt().join("subjectCalibrated.xml")).unwrap();
    let mut subject = to_model_subject(&file, TendonModel::Rigid).unwrap().subject;
    subject.electromechanical_delay = CEINMS_RT_EMD;
    let mut coefficient_files: Vec<_> = std::fs::read_dir(ceinms_rt().join("SplineCoeff"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    coefficient_files.sort();
    let splines = coefficient_files
        .iter()
        .flat_map(|f| {
            impulso_kinematics::parse_ceinms_rt(
                &std::fs::read_to_string(f).unwrap(),
                &f.display().to_string(),
            )
            .unwrap()
            .splines
        })
        .collect();
    subject.kinematics = Some(
        impulso_kinematics::MtuKinematics::from_named(splines, "CEINMS-RT SplineCoeff").unwrap(),
    );
    subject.validate().unwrap();
    let mapping = channel_mapping(&file.spanning_only());

    let files = impulso_io::TrialFiles::ceinms_rt(ceinms_rt().join("walk36"));
    let trial =
        impulso_io::load_trial("walk36", &files, &impulso_core::StanceDetector::default()).unwrap();
    let geometry = TrialGeometry::from_angles(&subject, &trial.angles).unwrap();
    for (dof, count) in geometry.clamp_counts() {
        assert_eq!(count.total(), 0, "{dof} clamped");
    }
    let mut drive = EmgDrive::new(&subject, trial.emg.clone().unwrap(), &mapping).unwrap();
    let prepared = PreparedTrial::new(&subject, geometry, &mut drive).unwrap();
    assert_eq!(prepared.delay().samples(), 10);
    let model = Model::for_trial(&subject, &prepared, ModelOptions::default()).unwrap();
    let out = model.simulate(&prepared).unwrap();
    let agreement = moment_agreement(
        &out.moments_series().unwrap(),
        trial.moments.as_ref().unwrap(),
        &subject.dofs,
        &trial.stances,
    )
    .unwrap();
    println!(
        "CEINMS-RT calibrated subject 06, EMG-driven, walk36: {} stances, {} frames",
        agreement[0].per_stance.len(),
        out.len()
    );
    println!(
        "{:<14} {:>15} {:>15} {:>10} {:>13}",
        "DOF", "R² (stances)", "NRMSD (stances)", "R² pooled", "NRMSD pooled"
    );
    let sd = |x: Vec<f64>| impulso_core::metrics::mean_sd(&x).unwrap().1;
    for a in &agreement {
        println!(
            "{:<14} {:>8.3} ± {:.3} {:>8.3} ± {:.3} {:>10.3} {:>13.3}",
            a.dof,
            a.mean.r2,
            sd(a.per_stance.iter().map(|x| x.r2).collect()),
            a.mean.nrmsd,
            sd(a.per_stance.iter().map(|x| x.nrmsd).collect()),
            a.pooled.r2,
            a.pooled.nrmsd
        );
    }
    let dof = |name: &str| agreement.iter().find(|a| a.dof == name).unwrap();
    // The ankle is what CEINMS-RT calibrated this subject on; the knee MTUs are uncalibrated,
    // and the hip flexion moment has no hip flexor in this 11-MTU model (reported only).
    let (ankle, knee) = (dof("ankle_angle_r"), dof("knee_angle_r"));
    assert!(
        ankle.mean.r2 > 0.6 && ankle.mean.nrmsd < 0.25,
        "{:?}",
        ankle.mean
    );
    assert!(
        knee.mean.r2 > 0.5 && knee.mean.nrmsd < 0.25,
        "{:?}",
        knee.mean
    );
}
