//! Smoke check on real data (issue 8, item 5): CEINMS-RT's calibrated subject 06 (rigid tendon,
//! its 11 EMG-driven MTUs, ankle/knee/hip flexion), kinematics from CEINMS-RT's B-spline
//! coefficients, EMG-driven over the stances of walk36, against inverse dynamics.
//!
//! The values the test needs are read from `subjectCalibrated.xml` here (the `impulso-ceinms`
//! crate has the real reader). Two CEINMS-RT conventions differ from Impulso's and are
//! converted: pennation angles are in degrees in CEINMS-RT files; seven uncalibrated MTUs have
//! a shape factor of +0.1, outside the model's range (−3, 0], and are taken as 0 (linear: at
//! u = 0.5 the activation differs by 2.5 %). CEINMS-RT also floors the MTU force at 0; Impulso
//! does not.

use impulso_kinematics::{MtuKinematics, parse_ceinms_rt};
use impulso_model::{
    Activation, Curves, EmgDrive, EmgMapping, Model, ModelOptions, MtuChannels, PreparedTrial,
    Subject, SubjectMtu, Tendon, TrialGeometry, WeightedChannel, moment_agreement,
};

use crate::common::{fixtures, walk36};

/// The electromechanical delay CEINMS-RT calibrated this subject with (`<EMD>0.1</EMD>` in
/// `Calibration.xml` of github.com/CEINMS-RT/LowerLimbModel, not among the fixtures). With the
/// paper's 10 ms the ankle R² is 0.47 instead of 0.65: the moments lag these envelopes.
const CEINMS_RT_EMD: f64 = 0.1;

fn text(node: roxmltree::Node<'_, '_>, tag: &str) -> String {
    node.children()
        .find(|n| n.has_tag_name(tag))
        .and_then(|n| n.text())
        .unwrap_or_else(|| panic!("no <{tag}>"))
        .trim()
        .to_string()
}

/// The subject and its EMG mapping (CEINMS-RT `Channels`: an MTU on k channels takes their
/// mean, as in the CEINMS reference run: vas_int = (vas_med + vas_lat)/2).
fn ceinms_rt_subject() -> (Subject, EmgMapping) {
    let dir = fixtures().join("ceinmsrt-lowerlimb");
    let xml = std::fs::read_to_string(dir.join("subjectCalibrated.xml")).unwrap();
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let number = |n, tag| text(n, tag).parse::<f64>().unwrap();
    let default = doc
        .descendants()
        .find(|n| n.has_tag_name("muscleDefault"))
        .unwrap();
    let sequence = |n| -> Vec<String> {
        text(n, "muscleSequence")
            .split_whitespace()
            .map(String::from)
            .collect()
    };
    let dofs: Vec<(String, Vec<String>)> = doc
        .descendants()
        .filter(|n| n.has_tag_name("DoF"))
        .map(|d| (text(d, "name"), sequence(d)))
        .collect();
    let channels: Vec<(String, Vec<String>)> = doc
        .descendants()
        .filter(|n| n.has_tag_name("Channel"))
        .map(|c| (text(c, "name"), sequence(c)))
        .collect();
    let used = |name: &str| dofs.iter().any(|(_, m)| m.iter().any(|x| x == name));
    let mtus: Vec<SubjectMtu> = doc
        .descendants()
        .filter(|n| n.has_tag_name("muscle") && used(&text(*n, "name")))
        .map(|m| {
            let name = text(m, "name");
            SubjectMtu {
                dofs: dofs
                    .iter()
                    .filter(|(_, set)| set.contains(&name))
                    .map(|(d, _)| d.clone())
                    .collect(),
                short_name: String::new(),
                max_isometric_force: number(m, "maxIsometricForce"),
                optimal_fiber_length: number(m, "optimalFiberLength"),
                tendon_slack_length: number(m, "tendonSlackLength"),
                pennation_angle_at_optimal: number(m, "pennationAngle").to_radians(),
                max_contraction_velocity: 10.0,
                damping: number(default, "damping"),
                strength: number(m, "strengthCoefficient"),
                activation: Activation {
                    c1: number(m, "C1"),
                    c2: number(m, "C2"),
                    shape_factor: number(m, "shapeFactor").min(0.0),
                },
                name,
            }
        })
        .collect();
    assert_eq!(mtus.len(), 11);
    let mut files: Vec<_> = std::fs::read_dir(dir.join("SplineCoeff"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    let splines = files
        .iter()
        .flat_map(|f| {
            parse_ceinms_rt(
                &std::fs::read_to_string(f).unwrap(),
                &f.display().to_string(),
            )
            .unwrap()
            .splines
        })
        .collect();
    let kinematics = MtuKinematics::from_named(splines, "CEINMS-RT SplineCoeff").unwrap();
    let mapping = EmgMapping {
        mtus: mtus
            .iter()
            .map(|m| {
                let on: Vec<&String> = channels
                    .iter()
                    .filter(|(_, set)| set.contains(&m.name))
                    .map(|(c, _)| c)
                    .collect();
                MtuChannels {
                    mtu: m.name.clone(),
                    channels: on
                        .iter()
                        .map(|c| WeightedChannel {
                            channel: c.to_string(),
                            weight: 1.0 / on.len() as f64,
                        })
                        .collect(),
                }
            })
            .collect(),
    };
    // The force–length–velocity points of the file (CEINMS's defaults); no tendon curve
    // (rigid tendon).
    let curves = Curves::default();
    let subject = Subject {
        name: "CEINMS-RT LowerLimbModel, subject 06, calibrated".into(),
        dofs: dofs.iter().map(|(d, _)| d.clone()).collect(),
        mtus,
        strength_groups: Vec::new(),
        electromechanical_delay: CEINMS_RT_EMD,
        tendon: Tendon::Rigid,
        optimal_fiber_length_change: number(default, "percentageChange"),
        curves,
        kinematics: Some(kinematics),
    };
    subject.validate().unwrap();
    (subject, mapping)
}

#[test]
fn emg_driven_moments_follow_inverse_dynamics_over_walk36_stances() {
    let (subject, mapping) = ceinms_rt_subject();
    let trial = walk36();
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
