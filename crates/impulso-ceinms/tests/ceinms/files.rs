//! Reading CEINMS's input files, and writing them back.

use impulso_ceinms::*;

use crate::common::{ceinms_rt, inputs};

#[test]
fn subject_3dof_and_6dof() {
    let s3 = read_subject(inputs().join("subject_3dof.xml")).unwrap();
    let s6 = read_subject(inputs().join("subject_6dof.xml")).unwrap();
    assert_eq!(s3.dialect, Dialect::Ceinms);
    assert_eq!(s3.mtus.len(), 34);
    assert_eq!(s3.mtus, s6.mtus);
    assert_eq!(s6.dofs.len(), 6);
    // 96 MTU–DOF pairs in the 6-DOF subject (PEERS.md).
    assert_eq!(s6.dofs.iter().map(|d| d.mtus.len()).sum::<usize>(), 96);
    assert_eq!(s3.defaults.curves.len(), 4);
    assert_eq!(s3.defaults.percentage_change, 0.15);
    assert_eq!(s3.defaults.damping, 0.1);
    let add_long = s3.mtu("add_long_r").unwrap();
    assert_eq!(add_long.pennation_angle, 0.10471976);
    assert_eq!(add_long.max_isometric_force, 627.0);
    assert_eq!(add_long.max_contraction_velocity(), 10.0);
    assert!(matches!(
        &s3.calibration_info,
        Some(CalibrationInfo::Uncalibrated { subject_id, .. }) if subject_id == "gait2392generic"
    ));
}

#[test]
fn subject_round_trip() {
    for name in ["subject_3dof.xml", "subject_6dof.xml"] {
        let s = read_subject(inputs().join(name)).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(name);
        write_subject(&path, &s).unwrap();
        assert_eq!(read_subject(&path).unwrap(), s, "{name}");
    }
}

#[test]
fn calibrated_subject_round_trip() {
    let mut s = read_subject(inputs().join("subject_3dof.xml")).unwrap();
    for (i, m) in s.mtus.iter_mut().enumerate() {
        m.c1 = -0.5 + 0.0123 * i as f64;
        m.strength_coefficient = 1.0 / 3.0 + i as f64;
        m.tendon_slack_length *= 1.0 + 1e-3 * i as f64;
    }
    s.calibration_info = Some(CalibrationInfo::Calibrated {
        start_subject_file: "subject_3dof.xml".into(),
        calibration_sequence: vec!["minimizeTorqueError".into()],
    });
    let text = format_subject(&s);
    assert!(text.contains("<calibrated>") && text.contains("<startSubjectFile>"));
    assert_eq!(parse_subject(&text, "c.xml").unwrap(), s);
}

#[test]
fn ceinms_rt_subjects() {
    for name in [
        "gait2392_simbody_marker_ankle_knee_hip_r.xml",
        "subjectCalibrated.xml",
    ] {
        let s = read_subject(ceinms_rt().join(name)).unwrap();
        assert_eq!(s.dialect, Dialect::CeinmsRt, "{name}");
        assert_eq!(s.mtus.len(), 92, "{name}");
        assert_eq!(
            s.dof_names(),
            ["ankle_angle_r", "knee_angle_r", "hip_flexion_r"]
        );
        assert_eq!(s.channels.len(), 9);
        assert_eq!(s.defaults.em_delay, None);
        assert_eq!(s.defaults.damping, 0.5);
        assert!(s.defaults.curve(CurveName::TendonForceStrain).is_none());
        // Pennation angles are degrees in CEINMS-RT files.
        let glut_med1 = s.mtu("glut_med1_r").unwrap();
        assert!((glut_med1.pennation_angle - 8f64.to_radians()).abs() < 1e-9);
        // CEINMS-RT builds only the MTUs that span a DOF.
        let built = s.spanning_only();
        assert_eq!(built.mtus.len(), 11);
        let again = parse_subject(&format_subject(&s), name).unwrap();
        assert_eq!(again, s, "{name} round trip");
    }
    let uncalibrated =
        read_subject(ceinms_rt().join("gait2392_simbody_marker_ankle_knee_hip_r.xml")).unwrap();
    let calibrated = read_subject(ceinms_rt().join("subjectCalibrated.xml")).unwrap();
    let changed = uncalibrated
        .mtus
        .iter()
        .zip(&calibrated.mtus)
        .filter(|(u, c)| u != c)
        .count();
    assert!(changed > 0, "the calibrated subject differs");
}

#[test]
fn excitation_generator() {
    let g = read_excitation_generator(inputs().join("excitationGenerator.xml")).unwrap();
    assert_eq!(g.input_signals.len(), 9);
    assert_eq!(g.excitations.len(), 34);
    assert_eq!(g.signal_type.as_deref(), Some("EMG"));
    let driven = g
        .excitations
        .iter()
        .filter(|e| !e.inputs.is_empty())
        .count();
    assert_eq!(driven, 11);
    let again = parse_excitation_generator(&format_excitation_generator(&g), "x").unwrap();
    assert_eq!(again, g);
}

#[test]
fn execution_files() {
    let stiff = read_execution(inputs().join("exec_stiff.xml")).unwrap();
    assert_eq!(stiff.tendon, CeinmsTendon::Stiff);
    assert_eq!(stiff.mode, Mode::Offline);
    stiff.check_supported().unwrap();
    let eq = read_execution(inputs().join("exec_eq.xml")).unwrap();
    assert_eq!(
        eq.tendon,
        CeinmsTendon::EquilibriumElastic { tolerance: 1e-6 }
    );
}

#[test]
fn trial_files_resolve_and_load() {
    let subject = read_subject(inputs().join("subject_6dof.xml")).unwrap();
    let generator = read_excitation_generator(inputs().join("excitationGenerator.xml")).unwrap();
    let input = read_input_data(inputs().join("trial_6dof.xml")).unwrap();
    assert_eq!(input.muscle_tendon_length_file, inputs().join("lmt.sto"));
    let trial = CeinmsTrial::load(&input, &subject, &generator).unwrap();
    assert_eq!(trial.mtu_lengths.len(), 1000);
    assert_eq!(trial.mtu_lengths.names()[0], "add_brev_r");
    assert_eq!(trial.moment_arms.len(), 6);
    assert_eq!(trial.moment_arms[3].n_columns(), 13); // knee: 13 MTUs
    assert_eq!(trial.input_signals.len(), 1001);
    let torques = trial.external_torques.as_ref().unwrap();
    assert_eq!(torques.names()[0], "hip_flexion_r");
    assert!((torques.column_at(0)[0] - 21.37908177).abs() < 1e-12);
    // vas_int = (vas_med + vas_lat) / 2.
    let vas_int = trial.excitations.column("vas_int_r").unwrap();
    let med = trial.input_signals.column("vas_med_r").unwrap();
    let lat = trial.input_signals.column("vas_lat_r").unwrap();
    assert!((0..1001).all(|i| vas_int[i] == 0.5 * med[i] + 0.5 * lat[i]));
    assert!(
        trial
            .excitations
            .column("psoas_r")
            .unwrap()
            .iter()
            .all(|e| *e == 0.0)
    );
}

#[test]
fn a_missing_column_is_named() {
    let mut subject = read_subject(inputs().join("subject_3dof.xml")).unwrap();
    subject.mtus[0].name = "add_brevis_r".into();
    subject.dofs[0].mtus[0] = "add_brevis_r".into();
    let generator = read_excitation_generator(inputs().join("excitationGenerator.xml")).unwrap();
    let err = CeinmsTrial::load_file(inputs().join("trial_3dof.xml"), &subject, &generator)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("lmt.sto") && err.contains("'add_brevis_r'"),
        "{err}"
    );
}

#[test]
fn shared_case_calibration_files() {
    let dir = crate::common::fixtures().join("ceinms");
    for tendon in ["stiff", "eq"] {
        let setup =
            read_calibration_setup(dir.join(format!("ceinmsCalibrationSetup_{tendon}.xml")))
                .unwrap();
        let c = read_calibration(&setup.calibration).unwrap();
        assert_eq!(
            (
                c.annealing.ns,
                c.annealing.nt,
                c.annealing.t,
                c.annealing.rt
            ),
            (10, 2, 20.0, 0.1)
        );
        let subject = read_subject(&setup.subject).unwrap();
        assert_eq!(c.steps[0].parameters.len(), 5);
        // 4 × 34 single parameters and 11 strength groups: 147.
        let count: usize = c.steps[0]
            .parameters
            .iter()
            .map(|p| match &p.assignment {
                CeinmsAssignment::Groups(g) => g.len(),
                _ => subject.mtus.len(),
            })
            .sum();
        assert_eq!(count, 147);
        assert!(c.trials[0].exists(), "{}", c.trials[0].display());
        let run = read_run_setup(dir.join(format!("ceinmsSetup_{tendon}.xml"))).unwrap();
        assert!(run.input_data.exists() && run.execution.exists());
    }
}

#[test]
fn moment_arms_on_other_rows_and_unsupported_runs_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    for f in [
        "lmt.sto",
        "emg.sto",
        "id.sto",
        "ma_hip_flexion_r.sto",
        "ma_ankle_angle_r.sto",
    ] {
        std::fs::copy(inputs().join(f), dir.path().join(f)).unwrap();
    }
    // The knee's moment arms lose their last row.
    let knee = std::fs::read_to_string(inputs().join("ma_knee_angle_r.sto")).unwrap();
    let short: Vec<&str> = knee.lines().collect();
    std::fs::write(
        dir.path().join("ma_knee_angle_r.sto"),
        short[..short.len() - 1]
            .join("\n")
            .replace("nRows=1000", "nRows=999"),
    )
    .unwrap();
    std::fs::copy(
        inputs().join("trial_3dof.xml"),
        dir.path().join("trial.xml"),
    )
    .unwrap();
    let subject = read_subject(inputs().join("subject_3dof.xml")).unwrap();
    let generator = read_excitation_generator(inputs().join("excitationGenerator.xml")).unwrap();
    let err = CeinmsTrial::load_file(dir.path().join("trial.xml"), &subject, &generator)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("ma_knee_angle_r.sto") && err.contains("999 rows"),
        "{err}"
    );

    let mut hybrid = read_execution(inputs().join("exec_hyb_stiff_on.xml")).unwrap();
    hybrid.mode = Mode::Offline;
    let err = CeinmsModel::new(&subject, &hybrid).unwrap_err().to_string();
    assert!(
        err.contains("<hybrid> with <offline/> is not supported"),
        "{err}"
    );
}
