//! The paper's subject built from gait2392's `.osim`: 34 MTUs, 6 DOFs, SPEC §9's groups, its
//! kinematics fitted from the exact paths; checked against OpenSim 4.6's lengths and moment
//! arms along walk36 and against CEINMS 0.9's torques computed from them.

use std::sync::OnceLock;

use impulso_core::ids::gait2392;
use impulso_core::{Agreement, TimeSeries};
use impulso_hill::TendonModel;
use impulso_model::{
    CurveChoice, EmgDrive, Model, ModelError, ModelOptions, MtuPart, OsimSubjectOptions,
    PreparedTrial, Subject, TrialGeometry, subject_from_osim,
};

use crate::common::{ceinms, ceinms_mapping, fixtures, read, walk36};

/// The default gait2392 subject with CEINMS's curves, the paper's model (fitted once per test
/// binary).
pub fn subject() -> &'static Subject {
    static SUBJECT: OnceLock<Subject> = OnceLock::new();
    SUBJECT.get_or_init(|| {
        let model = impulso_osim::Model::from_file(
            fixtures().join("models/gait2392_thelen2003muscle.osim"),
        )
        .unwrap();
        let started = std::time::Instant::now();
        let options = OsimSubjectOptions {
            curves: CurveChoice::Ceinms,
            ..OsimSubjectOptions::default()
        };
        let (subject, notes) = subject_from_osim(&model, &options, &|_, _| {}).unwrap();
        println!(
            "gait2392 subject fitted in {:.1} s; {} notes",
            started.elapsed().as_secs_f64(),
            notes.len()
        );
        subject
    })
}

/// walk36's angles at CEINMS's frames (t = 0.01 … 10.00 s).
fn first_ten_seconds() -> TimeSeries {
    walk36().angles.slice_time(0.005, 10.005)
}

#[test]
fn the_default_subject_is_the_papers() {
    let s = subject();
    assert_eq!(s.mtus.len(), 34);
    assert_eq!(s.dofs, gait2392::DOFS.map(|d| d.0));
    assert_eq!(s.moment_arm_pairs().len(), 96);
    assert_eq!(s.strength_groups.len(), 11);
    assert_eq!(s.tendon, TendonModel::ElasticEquilibrium);
    let sol = &s.mtus[s.mtu_index("sol").unwrap()];
    assert_eq!(
        (sol.max_isometric_force, sol.optimal_fiber_length),
        (3549.0, 0.05)
    );
    assert_eq!(sol.dofs, ["ankle_angle_r", "subtalar_angle_r"]);
    let text = s.to_json().unwrap();
    println!(
        "gait2392 subject file: {:.1} MB, {} lines, {} spline coefficients",
        text.len() as f64 / 1e6,
        text.lines().count(),
        s.kinematics.as_ref().unwrap().n_coefficients()
    );
    let back = Subject::from_json(&text).unwrap();
    assert_eq!(back.mtus, s.mtus);
    assert_eq!(back.strength_groups, s.strength_groups);
}

#[test]
fn spline_geometry_matches_opensim_along_walk36() {
    let s = subject();
    let geometry = TrialGeometry::from_angles(s, &first_ten_seconds()).unwrap();
    let lengths = read(ceinms("inputs/lmt.sto"));
    assert_eq!(geometry.len(), lengths.len());
    let rms = |a: &[f64], b: &[f64]| {
        (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
    };
    let worst_length = (0..s.mtus.len())
        .map(|m| {
            rms(
                geometry.mtu_length(m),
                lengths.column(&s.mtus[m].name).unwrap(),
            )
        })
        .fold(0.0, f64::max);
    let mut worst_arm: f64 = 0.0;
    for (p, &(m, d)) in geometry.pairs().iter().enumerate() {
        let arms = read(ceinms(&format!("inputs/ma_{}.sto", s.dofs[d])));
        worst_arm = worst_arm.max(rms(
            geometry.moment_arm(p),
            arms.column(&s.mtus[m].name).unwrap(),
        ));
    }
    println!(
        "splines vs OpenSim on walk36: worst RMS length {worst_length:.1e} m, moment arm {worst_arm:.1e} m"
    );
    assert!(worst_length < 1e-4 && worst_arm < 5e-4);
}

#[test]
fn ceinms_torques_are_reproduced_from_the_splines() {
    // CEINMS 0.9's stiff run with OpenSim's geometry, against ours with the fitted splines:
    // the difference is the spline error alone.
    let mut s = subject().clone();
    s.tendon = TendonModel::Rigid;
    s.strength_groups.clear();
    s.dofs = vec![
        "hip_flexion_r".into(),
        "knee_angle_r".into(),
        "ankle_angle_r".into(),
    ];
    // Only the moments about the three DOFs of the CEINMS run (the splines still use all six).
    let kept: Vec<String> = s.dofs.clone();
    s.mtus.retain_mut(|m| {
        m.dofs.retain(|d| kept.contains(d));
        !m.dofs.is_empty()
    });
    s.kinematics = None; // the pruned DOFs are not the splines' any more: prescribe
    let full = subject();
    let spline_geometry = TrialGeometry::from_angles(full, &first_ten_seconds()).unwrap();
    let lengths = TimeSeries::new(
        spline_geometry.time().to_vec(),
        full.mtus.iter().map(|m| m.name.clone()).collect(),
        (0..full.mtus.len())
            .map(|m| spline_geometry.mtu_length(m).to_vec())
            .collect(),
    )
    .unwrap();
    let arms: Vec<(String, TimeSeries)> = kept
        .iter()
        .map(|dof| {
            let d = full.dof_index(dof).unwrap();
            let mut columns = vec![vec![0.0; lengths.len()]; full.mtus.len()];
            for (p, &(m, pd)) in spline_geometry.pairs().iter().enumerate() {
                if pd == d {
                    columns[m] = spline_geometry.moment_arm(p).to_vec();
                }
            }
            (
                dof.clone(),
                TimeSeries::new(lengths.time().to_vec(), lengths.names().to_vec(), columns)
                    .unwrap(),
            )
        })
        .collect();
    // Missing moment arms, or a missing length, are errors naming the MTU and the DOF.
    let e = TrialGeometry::prescribed(&s, &lengths, &arms[1..]).unwrap_err();
    assert!(
        matches!(&e, ModelError::MomentArm { dof, .. } if *dof == kept[0]),
        "{e:?}"
    );
    let first = s.mtus[0].name.clone();
    let others = lengths.select(&lengths.names()[1..]).unwrap();
    let e = TrialGeometry::prescribed(&s, &others, &arms).unwrap_err();
    let kinematics = MtuPart::Kinematics;
    assert!(
        matches!(&e, ModelError::Mtu { mtu, part, .. } if *mtu == first && *part == kinematics),
        "{e:?}"
    );
    let mut shifted = arms.clone();
    let (time, names) = (arms[0].1.time().iter().map(|t| t + 1.0), arms[0].1.names());
    shifted[0].1 =
        TimeSeries::new(time.collect(), names.to_vec(), arms[0].1.columns().to_vec()).unwrap();
    let e = TrialGeometry::prescribed(&s, &lengths, &shifted).unwrap_err();
    assert!(
        matches!(&e, ModelError::Dof { dof, .. } if *dof == kept[0]),
        "{e:?}"
    );
    let geometry = TrialGeometry::prescribed(&s, &lengths, &arms).unwrap();
    let emg = read(ceinms("inputs/emg.sto"));
    let mut drive = EmgDrive::new(&s, emg, &ceinms_mapping()).unwrap();
    let trial = PreparedTrial::new(&s, geometry, &mut drive).unwrap();
    let model =
        Model::for_trial(&s, &trial, ModelOptions::ceinms_offline(TendonModel::Rigid)).unwrap();
    let out = model.simulate(&trial).unwrap();
    let torques = read(ceinms("outputs-stiff/Torques.sto"));
    for (d, dof) in out.dof_names().iter().enumerate() {
        let a = Agreement::between(out.moment(d), torques.column(dof).unwrap()).unwrap();
        println!(
            "{dof}: splines vs CEINMS (OpenSim geometry) R² {:.6}, NRMSD {:.2e}",
            a.r2, a.nrmsd
        );
        assert!(a.r2 > 0.999 && a.nrmsd < 0.01, "{dof}: {a:?}");
    }
}
