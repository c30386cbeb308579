//! Every bundled fixture parses, and the real trials have the stances a 60-s treadmill bout
//! should have.

use std::path::{Path, PathBuf};

use impulso_core::StanceDetector;
use impulso_io::{TrialFiles, load_trial, read_series, read_storage};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

fn files_with_extension(dir: &Path, ext: &str, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("the fixtures folder is readable") {
        let path = entry.expect("a readable directory entry").path();
        if path.is_dir() {
            files_with_extension(&path, ext, out);
        } else if path.extension().is_some_and(|e| e == ext) {
            out.push(path);
        }
    }
}

#[test]
fn every_storage_fixture_parses() {
    let mut files = Vec::new();
    for ext in ["sto", "mot"] {
        files_with_extension(&fixtures(), ext, &mut files);
    }
    assert!(
        files.len() >= 20,
        "found only {} storage files",
        files.len()
    );
    for path in files {
        let storage = read_storage(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(!storage.series.is_empty(), "{}", path.display());
    }
}

#[test]
fn every_csv_fixture_parses() {
    let mut files = Vec::new();
    files_with_extension(&fixtures(), "csv", &mut files);
    assert!(files.len() >= 5);
    for path in files {
        let table = impulso_io::csv::read_table(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(!table.is_empty(), "{}", path.display());
    }
}

#[test]
fn real_trials_have_about_fifty_stances() {
    let detector = StanceDetector::default();
    for trial in ["walk36", "walk45", "run81"] {
        let dir = fixtures().join("ceinmsrt-lowerlimb").join(trial);
        let t = load_trial(trial, &TrialFiles::ceinms_rt(&dir), &detector).unwrap();
        let n = t.stances.len();
        let mean = t.stances.iter().map(|s| s.duration()).sum::<f64>() / n as f64;
        println!("{trial}: {n} stances, mean duration {mean:.3} s");
        assert!((40..=90).contains(&n), "{trial}: {n} stances");
        // Walking stance ~0.6–0.8 s, running ~0.25–0.35 s.
        let expected = if trial.starts_with("run") {
            0.2..0.45
        } else {
            0.5..0.9
        };
        assert!(expected.contains(&mean), "{trial}: mean stance {mean} s");
        let angles = &t.angles;
        assert_eq!(angles.n_columns(), 6);
        // Knee angles come in degrees and are converted: knee flexion stays within
        // -130..+10 degrees.
        let knee = angles.column("knee_angle_r").unwrap();
        assert!(
            knee.iter()
                .all(|&q| (-130f64.to_radians()..0.2).contains(&q))
        );
        assert_eq!(t.moments.as_ref().unwrap().n_columns(), 6);
        assert_eq!(t.emg.as_ref().unwrap().n_columns(), 9);
    }
}

#[test]
fn degrees_in_a_radian_file_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ik.mot");
    std::fs::write(
        &path,
        "Coordinates\nversion=1\ninDegrees=no\nendheader\ntime\tknee_angle_r\n0\t-60\n0.01\t-61\n",
    )
    .unwrap();
    let files = TrialFiles {
        angles: path.clone(),
        moments: None,
        emg: None,
        ground_reaction: None,
        dofs: None,
        channels: None,
        vertical_force: "ground_force_vy".into(),
        moment_suffix: "_moment".into(),
    };
    let err = load_trial("t", &files, &StanceDetector::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("look like degrees"), "{err}");
    // The series itself reads fine: the check belongs to loading angles.
    assert_eq!(read_series(&path).unwrap().len(), 2);
}

/// The Rajagopal walking trial (OpenSim's own IK and ID): the patella's coupled
/// `knee_angle_r_beta` has a generalised force (`_force`), not a moment, and is no DOF, so the
/// moments are those of the other angles; a DOF asked for by name must have its moment.
#[test]
fn moments_of_the_angles_inverse_dynamics_has() {
    let dir = fixtures().join("rajagopal-walk");
    let mut files = TrialFiles {
        angles: dir.join("ik_walk.mot"),
        moments: Some(dir.join("id_walk.sto")),
        emg: None,
        ground_reaction: Some(dir.join("grf_walk.mot")),
        dofs: None,
        channels: None,
        vertical_force: "ground_force_r_vy".into(),
        moment_suffix: "_moment".into(),
    };
    let t = load_trial("walk", &files, &StanceDetector::default()).unwrap();
    let moments = t.moments.unwrap();
    assert_eq!(moments.n_columns(), 7);
    assert!(moments.column_index("knee_angle_r").is_some());
    assert!(moments.column_index("knee_angle_r_beta").is_none());
    assert_eq!(t.stances.len(), 2);
    files.dofs = Some(vec!["knee_angle_r".into(), "knee_angle_r_beta".into()]);
    let err = load_trial("walk", &files, &StanceDetector::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("id_walk.sto") && err.contains("knee_angle_r_beta_moment"),
        "{err}"
    );
}

/// The C3D analog reader on a file written by the Python `c3d` package
/// (`scripts/signal_reference.py`): the first 2 s of the synthetic raw EMG.
#[cfg(feature = "c3d")]
#[test]
fn c3d_analog_channels() {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/signal");
    let c3d = impulso_io::c3d::read_c3d_analog(dir.join("raw_emg.c3d")).expect("c3d");
    assert_eq!(
        c3d.labels,
        ["soleus_r", "med_gas_r", "tib_ant_r", "vas_lat_r"]
    );
    assert_eq!(c3d.rate_hz, 2000.0);
    assert_eq!(c3d.series.len(), 4000);
    assert_eq!(c3d.series.sample_rate().map(|r| r.round()), Some(2000.0));
    // The same samples as raw_emg.i16 (1 count = 1 µV), stored as 32-bit floats.
    let bytes = std::fs::read(dir.join("raw_emg.i16")).expect("i16");
    for (c, column) in c3d.series.columns().iter().enumerate() {
        for (i, &v) in column.iter().enumerate() {
            let k = 2 * (c * 16000 + i);
            let volts = f64::from(i16::from_le_bytes([bytes[k], bytes[k + 1]])) * 1e-6;
            assert_eq!(v, f64::from(volts as f32), "channel {c} sample {i}");
        }
    }
    let picked =
        impulso_io::c3d::read_c3d_channels(dir.join("raw_emg.c3d"), &["tib_ant_r", "soleus_r"])
            .expect("channels");
    assert_eq!(picked.labels, ["tib_ant_r", "soleus_r"]);
    assert_eq!(picked.series.column_at(1), c3d.series.column_at(0));
    let err = impulso_io::c3d::read_c3d_channels(dir.join("raw_emg.c3d"), &["biceps"]).unwrap_err();
    assert!(
        err.to_string().contains("no column named 'biceps'"),
        "{err}"
    );
}

/// A C3D file cut anywhere in its data is refused as truncated, never read as a shorter
/// recording (c3dio alone reads 1920 of the 4000 samples of the fixture cut in half).
#[cfg(feature = "c3d")]
#[test]
fn a_c3d_file_cut_short_is_refused_not_read_as_shorter() {
    let bytes = std::fs::read(fixtures().join("signal/raw_emg.c3d")).expect("c3d");
    for keep in [bytes.len() / 2, bytes.len() * 3 / 4, bytes.len() * 9 / 10] {
        let message = match impulso_io::c3d::parse_c3d_analog(&bytes[..keep], Path::new("cut.c3d"))
        {
            Ok(read) => panic!("{keep} bytes read as {} samples", read.series.len()),
            Err(e) => e.to_string(),
        };
        assert!(
            message.starts_with("cut.c3d: ")
                && (message.contains("truncated") || message.contains("too short")),
            "{message}"
        );
        assert!(!message.contains("C3dParseError"), "{message}");
    }
}
