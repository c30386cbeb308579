//! The standing guard of docs/reliability.md: every bundled fixture format (`.sto`, `.mot`,
//! CSV, C3D, `.osim`, CEINMS XML, subject JSON; checkpoints in impulso-calibration's tests)
//! damaged by proptest mutations (bits flipped, bytes overwritten, cut short, ranges deleted or
//! spliced, hostile tokens inserted) and read through the same functions the commands use.
//! Each case must end in bounded time, without a panic, either with an error that names the
//! file or with finite data. Seeds are fixed, so CI runs the same cases every time.

use std::path::Path;
use std::sync::Arc;
use std::time::Duration;

use impulso_io::mutation::{apply, mutations, within};
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};

use crate::root;

/// The longest a case may take (a parse of a damaged fixture takes milliseconds).
const CASE_LIMIT: Duration = Duration::from_secs(20);

/// What a check says about a case that broke a promise.
type Verdict = Result<(), String>;

/// Runs `cases` mutations of `fixture`, each written to a file named `name` and given to
/// `check`, which must return within [`CASE_LIMIT`] without panicking.
fn guard(
    fixture: &str,
    name: &str,
    cases: u32,
    check: impl Fn(&Path) -> Verdict + Send + Sync + 'static,
) {
    let original = Arc::new(std::fs::read(root().join(fixture)).unwrap());
    guard_bytes(fixture, original, name, cases, check);
}

fn guard_bytes(
    label: &str,
    original: Arc<Vec<u8>>,
    name: &str,
    cases: u32,
    check: impl Fn(&Path) -> Verdict + Send + Sync + 'static,
) {
    let dir = tempfile::tempdir().unwrap();
    let check = Arc::new(check);
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let rng = TestRng::deterministic_rng(RngAlgorithm::ChaCha);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let case = std::sync::atomic::AtomicUsize::new(0);
    let result = runner.run(&mutations(), |m| {
        let case = case.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        // A case of its own folder: a hung case's thread keeps its file.
        let folder = dir.path().join(format!("case{case}"));
        std::fs::create_dir_all(&folder).unwrap();
        let path = folder.join(name);
        std::fs::write(&path, apply(&original, &m)).unwrap();
        let check = check.clone();
        let verdict =
            within(label, CASE_LIMIT, move || check(&path)).map_err(TestCaseError::fail)?;
        verdict.map_err(TestCaseError::fail)
    });
    if let Err(e) = result {
        panic!("{label}: {e}");
    }
}

/// An error is fine when it names the file; an `Ok` must carry finite data.
fn named(path: &Path, error: impl std::fmt::Display) -> Verdict {
    let message = format!("{error:#}");
    let file = path.file_name().unwrap().to_string_lossy();
    if message.contains(&*file) {
        Ok(())
    } else {
        Err(format!("the error does not name {file}: {message}"))
    }
}

fn finite(what: &str, values: impl IntoIterator<Item = f64>) -> Verdict {
    match values.into_iter().find(|v| !v.is_finite()) {
        Some(v) => Err(format!("{what}: non-finite value {v} without an error")),
        None => Ok(()),
    }
}

fn series_finite(s: &impulso_core::TimeSeries) -> Verdict {
    finite("time", s.time().iter().copied())?;
    for c in s.columns() {
        finite("a column", c.iter().copied())?;
    }
    Ok(())
}

/// The first `lines` lines of a fixture (a smaller file mutates as well and reads faster).
fn head(fixture: &str, lines: usize) -> Arc<Vec<u8>> {
    let text = std::fs::read_to_string(root().join(fixture)).unwrap();
    let kept: Vec<&str> = text.lines().take(lines).collect();
    let mut out = kept.join("\n");
    out.push('\n');
    // Keep the declared row count true for the shortened file.
    let header_end = kept
        .iter()
        .position(|l| l.trim() == "endheader")
        .unwrap_or(0);
    let rows = lines.saturating_sub(header_end + 2);
    let fixed: Vec<String> = out
        .lines()
        .map(|l| {
            if l.starts_with("nRows=") {
                format!("nRows={rows}")
            } else if l.starts_with("datarows") {
                format!("datarows {rows}")
            } else {
                l.to_string()
            }
        })
        .collect();
    Arc::new((fixed.join("\n") + "\n").into_bytes())
}

#[test]
fn damaged_storage_files_give_located_errors_or_finite_data() {
    for (fixture, name) in [
        ("fixtures/ceinmsrt-lowerlimb/walk36/ik.sto", "ik.sto"),
        ("fixtures/ceinmsrt-lowerlimb/walk36/XLD.mot", "XLD.mot"),
        ("fixtures/ceinms-reference/inputs/emg.sto", "emg.sto"),
    ] {
        let bytes = head(fixture, 60);
        let parsed = impulso_io::storage::parse_storage(
            std::str::from_utf8(&bytes).unwrap(),
            Path::new(name),
        );
        assert!(parsed.is_ok(), "{fixture}: the shortened fixture reads");
        guard_bytes(
            fixture,
            bytes,
            name,
            256,
            |path| match impulso_io::read_storage(path) {
                Ok(s) => series_finite(&s.series),
                Err(e) => named(path, e),
            },
        );
    }
}

#[test]
fn damaged_csv_files_give_located_errors_or_finite_data() {
    guard(
        "fixtures/osim/legacy_opensim3_opensim46.csv",
        "reference.csv",
        256,
        |path| match impulso_io::csv::read_table(path) {
            Ok(table) => {
                for h in table.headers() {
                    match table.column(h) {
                        Ok(c) => finite(h, c)?,
                        Err(e) => named(path, e)?,
                    }
                }
                Ok(())
            }
            Err(e) => named(path, e),
        },
    );
    guard(
        "fixtures/nmf/fixture_matrix.csv",
        "matrix.csv",
        128,
        |path| match impulso_io::csv::read_csv_series(path) {
            Ok(s) => series_finite(&s),
            Err(e) => named(path, e),
        },
    );
}

#[test]
fn damaged_c3d_files_give_errors_or_finite_samples() {
    guard("fixtures/signal/raw_emg.c3d", "raw.c3d", 256, |path| {
        match impulso_io::c3d::read_c3d_analog(path) {
            Ok(a) => {
                finite("rate", [a.rate_hz])?;
                series_finite(&a.series)
            }
            Err(e) => named(path, e),
        }
    });
}

fn read_osim(path: &Path) -> Result<impulso_osim::Model, String> {
    let text = impulso_io::read_text(path).map_err(|e| e.to_string())?;
    impulso_osim::Model::parse(&text, path).map_err(|e| e.to_string())
}

#[test]
fn damaged_osim_models_give_located_errors_or_finite_geometry() {
    for (fixture, cases) in [
        ("fixtures/osim/legacy_opensim3.osim", 256),
        ("fixtures/osim/joints_and_functions.osim", 128),
    ] {
        guard(fixture, "model.osim", cases, |path| match read_osim(path) {
            Ok(model) => {
                for m in model.muscles() {
                    let p = &m.parameters;
                    finite(
                        &m.name,
                        [
                            p.max_isometric_force(),
                            p.optimal_fiber_length(),
                            p.tendon_slack_length(),
                            p.pennation_angle_at_optimal(),
                        ],
                    )?;
                }
                let muscles = model.muscle_names();
                let coordinates: Vec<&str> = model
                    .coordinates()
                    .iter()
                    .map(|c| c.name.as_str())
                    .collect();
                if let Ok(mut evaluator) = model.evaluator(&muscles, &coordinates)
                    && let Ok(frame) = evaluator.evaluate(&model.default_coordinates())
                {
                    finite("lengths", frame.lengths().iter().copied())?;
                    finite("moment arms", frame.moment_arms().iter().copied())?;
                }
                Ok(())
            }
            Err(e) => named(path, e),
        });
    }
}

#[test]
fn damaged_ceinms_xml_gives_located_errors_or_a_usable_model() {
    let inputs = "fixtures/ceinms-reference/inputs";
    guard(
        &format!("{inputs}/subject_3dof.xml"),
        "subject.xml",
        256,
        |path| match impulso_ceinms::read_subject(path) {
            Ok(s) => {
                if let Err(e) = impulso_ceinms::CeinmsModel::with_tendon(
                    &s,
                    impulso_ceinms::CeinmsTendon::Stiff,
                ) {
                    // Not a file error: it must at least name what is wrong.
                    if e.to_string().is_empty() {
                        return Err("an empty error".into());
                    }
                }
                Ok(())
            }
            Err(e) => named(path, e),
        },
    );
    guard(
        &format!("{inputs}/excitationGenerator.xml"),
        "excitation.xml",
        128,
        |path| match impulso_ceinms::read_excitation_generator(path) {
            Ok(_) => Ok(()),
            Err(e) => named(path, e),
        },
    );
    guard(&format!("{inputs}/exec_eq.xml"), "exec.xml", 96, |path| {
        match impulso_ceinms::read_execution(path) {
            Ok(_) => Ok(()),
            Err(e) => named(path, e),
        }
    });
    guard(
        &format!("{inputs}/trial_3dof.xml"),
        "trial.xml",
        96,
        |path| match impulso_ceinms::read_input_data(path) {
            Ok(_) => Ok(()),
            Err(e) => named(path, e),
        },
    );
    guard(
        "fixtures/ceinms/calibration_eq.xml",
        "calibration.xml",
        96,
        |path| match impulso_ceinms::read_calibration(path) {
            Ok(_) => Ok(()),
            Err(e) => named(path, e),
        },
    );
}

/// A small subject (two ankle MTUs, no kinematics) as the JSON `impulso` writes.
fn small_subject() -> Vec<u8> {
    use impulso_model::{Subject, SubjectMtu};
    let dofs = vec!["ankle_angle_r".to_string()];
    let subject = Subject::new(
        "mutated",
        dofs.clone(),
        vec![
            SubjectMtu::new("soleus_r", dofs.clone(), 3549.0, 0.05, 0.25, 0.4363),
            SubjectMtu::new("tib_ant_r", dofs, 905.0, 0.098, 0.223, 0.0873),
        ],
    );
    subject.to_json().unwrap().into_bytes()
}

/// Reads a subject as the commands do and runs it open loop over 40 frames of prescribed
/// geometry with a constant excitation: every output is finite or the run is an error.
fn simulate_subject(path: &Path) -> Verdict {
    use impulso_core::TimeSeries;
    use impulso_model::{
        EmgDrive, EmgMapping, Model, ModelOptions, PreparedTrial, Quantity, Subject, TrialGeometry,
    };
    let text = match impulso_io::read_text(path) {
        Ok(t) => t,
        Err(e) => return named(path, e),
    };
    let Ok(subject) = Subject::from_json(&text) else {
        return Ok(());
    };
    let n = 40;
    let time: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
    let names: Vec<String> = subject.mtus.iter().map(|m| m.name.clone()).collect();
    let lengths: Vec<Vec<f64>> = subject
        .mtus
        .iter()
        .map(|m| vec![m.tendon_slack_length + m.optimal_fiber_length; n])
        .collect();
    let arms: Vec<(String, TimeSeries)> = subject
        .dofs
        .iter()
        .map(|d| {
            let series = TimeSeries::new(
                time.clone(),
                names.clone(),
                vec![vec![0.04; n]; names.len()],
            );
            (d.clone(), series)
        })
        .filter_map(|(d, s)| s.ok().map(|s| (d, s)))
        .collect();
    let run = || -> Result<Vec<TimeSeries>, String> {
        let e = |e: &dyn std::fmt::Display| e.to_string();
        let lengths = TimeSeries::new(time.clone(), names.clone(), lengths).map_err(|x| e(&x))?;
        let envelopes =
            TimeSeries::new(time.clone(), names.clone(), vec![vec![0.5; n]; names.len()])
                .map_err(|x| e(&x))?;
        let geometry = TrialGeometry::prescribed(&subject, &lengths, &arms).map_err(|x| e(&x))?;
        let mapping = EmgMapping::by_name(&subject, &names).map_err(|x| e(&x))?;
        let mut drive = EmgDrive::new(&subject, envelopes, &mapping).map_err(|x| e(&x))?;
        let prepared = PreparedTrial::new(&subject, geometry, &mut drive).map_err(|x| e(&x))?;
        let model =
            Model::for_trial(&subject, &prepared, ModelOptions::default()).map_err(|x| e(&x))?;
        let out = model.simulate(&prepared).map_err(|x| e(&x))?;
        let mut all = Vec::new();
        for q in [Quantity::Force, Quantity::Activation, Quantity::FiberLength] {
            all.push(out.series(q).map_err(|x| e(&x))?);
        }
        all.push(out.moments_series().map_err(|x| e(&x))?);
        Ok(all)
    };
    match run() {
        Ok(outputs) => outputs.iter().try_for_each(series_finite),
        // Refusing the damaged subject somewhere is fine; silently wrong numbers are not.
        Err(_) => Ok(()),
    }
}

#[test]
fn damaged_subject_files_are_refused_or_simulate_to_finite_outputs() {
    let original = Arc::new(small_subject());
    let dir = tempfile::tempdir().unwrap();
    let intact = dir.path().join("subject.json");
    std::fs::write(&intact, original.as_slice()).unwrap();
    simulate_subject(&intact).unwrap();
    guard_bytes(
        "subject JSON",
        original,
        "subject.json",
        384,
        simulate_subject,
    );
}
