//! Issue 23: what a hostile but realistic user can do to the command, each test named after
//! the behaviour it holds (docs/reliability.md lists them).

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use crate::{impulso, root, stderr, stdout};

const F: &str = "fixtures/ceinmsrt-lowerlimb";

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// Every file under `dir` (sorted names, contents).
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    files.sort();
    files
}

fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// The CEINMS-RT subject of the fixtures with its splines, as `impulso subject from-ceinms`
/// writes it, and its EMG mapping.
pub fn subject(dir: &Path) -> (PathBuf, PathBuf) {
    let subject = dir.join("subject.json");
    let mapping = dir.join("mapping.json");
    let out = impulso(&[
        "subject",
        "from-ceinms",
        "--subject",
        &format!("{F}/subjectCalibrated.xml"),
        "--kinematics",
        &format!("{F}/SplineCoeff"),
        "--emg-mapping",
        p(&mapping),
        "-o",
        p(&subject),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    (subject, mapping)
}

/// `subject` with `edit` applied to its JSON, written as `name`.
fn edited(subject: &Path, name: &str, edit: impl FnOnce(&mut serde_json::Value)) -> PathBuf {
    let mut value: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(subject).unwrap()).unwrap();
    edit(&mut value);
    let path = subject.with_file_name(name);
    std::fs::write(&path, serde_json::to_string(&value).unwrap()).unwrap();
    path
}

fn run_walk36(subject: &Path, mapping: &Path, out: &Path) -> Output {
    impulso(&[
        "run",
        "--subject",
        p(subject),
        "--trial",
        &format!("{F}/walk36"),
        "--emg",
        &format!("{F}/walk36/emgFilt.sto"),
        "--emg-mapping",
        p(mapping),
        "-o",
        p(out),
    ])
}

#[test]
fn envelope_never_overwrites_its_input_and_checks_the_output_extension() {
    let dir = tempfile::tempdir().unwrap();
    let raw = dir.path().join("mine.c3d");
    std::fs::copy(root().join("fixtures/signal/raw_emg.c3d"), &raw).unwrap();
    let before = std::fs::read(&raw).unwrap();
    for output in ["mine.c3d", "envelopes.c3d", "envelopes"] {
        let out = impulso(&["envelope", p(&raw), "-o", p(&dir.path().join(output))]);
        assert!(!out.status.success(), "-o {output}");
        assert!(
            stderr(&out).contains("must end in .sto, .mot or .csv"),
            "{}",
            stderr(&out)
        );
    }
    assert_eq!(std::fs::read(&raw).unwrap(), before);
    // The same file under the right extension: refused as the input itself.
    let sto = dir.path().join("emg.sto");
    std::fs::copy(root().join(F).join("walk36/emgFilt.sto"), &sto).unwrap();
    let out = impulso(&["envelope", p(&sto), "-o", p(&sto)]);
    assert!(
        stderr(&out).contains("is also an input"),
        "{}",
        stderr(&out)
    );
    assert_eq!(names(dir.path()), ["emg.sto", "mine.c3d"]);
}

#[test]
fn a_failed_run_leaves_the_previous_output_folder_whole_and_names_the_mtu() {
    let dir = tempfile::tempdir().unwrap();
    let (subject, mapping) = subject(dir.path());
    let out = dir.path().join("out");
    let first = run_walk36(&subject, &mapping, &out);
    assert!(first.status.success(), "{}", stderr(&first));
    let complete = snapshot(&out);
    assert_eq!(complete.len(), 12, "11 files and the manifest");

    // Spline coefficients of 1e300 for the soleus: lengths of 1e301 m.
    let absurd = edited(&subject, "absurd.json", |s| {
        for m in s["kinematics"]["mtus"].as_array_mut().unwrap() {
            if m["name"] == "soleus_r" {
                for piece in m["spline"]["pieces"].as_array_mut().unwrap() {
                    for c in piece["coefficients"].as_array_mut().unwrap() {
                        *c = serde_json::json!(1e300);
                    }
                }
            }
        }
    });
    let failed = run_walk36(&absurd, &mapping, &out);
    assert!(!failed.status.success());
    let err = stderr(&failed);
    assert!(
        err.contains("soleus_r") && err.contains("mtu_length") && err.contains("plausible"),
        "{err}"
    );
    assert_eq!(snapshot(&out), complete);
    // Nothing left beside it either.
    assert_eq!(
        names(dir.path()),
        ["absurd.json", "mapping.json", "out", "subject.json"]
    );
}

#[test]
fn a_run_into_a_folder_holding_other_files_is_refused_before_the_work() {
    let dir = tempfile::tempdir().unwrap();
    let (subject, mapping) = subject(dir.path());
    // The output folder is the one holding the subject: it would be replaced whole.
    let out = run_walk36(&subject, &mapping, dir.path());
    assert!(!out.status.success());
    assert!(stderr(&out).contains("holds an input"), "{}", stderr(&out));
    let other = dir.path().join("notes");
    std::fs::create_dir(&other).unwrap();
    std::fs::write(other.join("todo.txt"), "mine").unwrap();
    let out = run_walk36(&subject, &mapping, &other);
    assert!(stderr(&out).contains("todo.txt"), "{}", stderr(&out));
    assert_eq!(
        std::fs::read_to_string(other.join("todo.txt")).unwrap(),
        "mine"
    );
}

#[test]
fn mtu_refuses_degrees_the_header_does_not_declare() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join(F).join("walk36/ik.sto")).unwrap();
    let undeclared: String = text
        .lines()
        .filter(|l| !l.starts_with("inDegrees"))
        .map(|l| format!("{l}\n"))
        .collect();
    let motion = dir.path().join("ik.sto");
    std::fs::write(&motion, undeclared).unwrap();
    let output = dir.path().join("mtu");
    let out = impulso(&[
        "mtu",
        "--model",
        "fixtures/models/gait2392_thelen2003muscle.osim",
        "--coordinates",
        p(&motion),
        "-o",
        p(&output),
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("look like degrees"),
        "{}",
        stderr(&out)
    );
    assert!(!output.exists());
}

/// `impulso calibrate` of `subject` on stance 10 of walk36, EMG-driven, then `extra`.
fn calibrate_args(subject: &Path, mapping: &Path, output: &Path, extra: &[&str]) -> Vec<String> {
    let mut args: Vec<String> = [
        "calibrate",
        "--subject",
        p(subject),
        "--trials",
        &format!("{F}/walk36#10"),
        "--emg",
        "--emg-mapping",
        p(mapping),
        "--quiet",
        "-o",
        p(output),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    args.extend(extra.iter().map(|s| s.to_string()));
    args
}

/// A child process killed when dropped (a failed assertion must not leave it running).
struct Running(Option<std::process::Child>);

impl Running {
    fn id(&self) -> u32 {
        self.0.as_ref().map_or(0, std::process::Child::id)
    }

    /// Waits for it to end by itself.
    fn wait_with_output(mut self) -> Output {
        self.0.take().unwrap().wait_with_output().unwrap()
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        if let Some(child) = &mut self.0 {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

/// Starts a calibration that runs until it is stopped (an endless budget, uncached).
fn endless_calibration(subject: &Path, mapping: &Path, output: &Path) -> Running {
    let child = Command::new(env!("CARGO_BIN_EXE_impulso"))
        .args(calibrate_args(
            subject,
            mapping,
            output,
            &[
                "--budget",
                "1000000000",
                "--no-cache",
                "--serial",
                "--checkpoint-every",
                "0.05",
            ],
        ))
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    Running(Some(child))
}

/// Waits until `path` exists (at most a minute).
fn wait_for(path: &Path, what: &str) {
    let deadline = Instant::now() + Duration::from_secs(60);
    while !path.exists() {
        assert!(Instant::now() < deadline, "{what}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn impulso_with(args: &[String]) -> Output {
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    impulso(&args)
}

#[test]
fn a_second_calibration_on_the_same_output_is_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let (subject, mapping) = subject(dir.path());
    let output = dir.path().join("calibrated.json");
    // Another process holds the output (as a running `impulso calibrate` does).
    let holder = endless_calibration(&subject, &mapping, &output);
    wait_for(
        &dir.path().join(".calibrated.json.lock"),
        "the first run never took its lock",
    );
    let second = impulso_with(&calibrate_args(
        &subject,
        &mapping,
        &output,
        &["--budget", "100"],
    ));
    let holder_pid = holder.id();
    drop(holder);
    assert!(!second.status.success());
    let err = stderr(&second);
    assert!(
        err.contains("another impulso process") && err.contains(&holder_pid.to_string()),
        "{err}"
    );
    assert!(!stdout(&second).contains("Calibrating"), "no work was done");
}

#[test]
fn ctrl_c_stops_a_calibration_with_exit_status_130_and_a_checkpoint() {
    let dir = tempfile::tempdir().unwrap();
    let (subject, mapping) = subject(dir.path());
    let output = dir.path().join("calibrated.json");
    let run = endless_calibration(&subject, &mapping, &output);
    // The first checkpoint is written once the annealing runs, the Ctrl-C handler installed.
    let checkpoint = dir.path().join("calibrated.json.checkpoint.json");
    wait_for(&checkpoint, "the run never wrote a checkpoint");
    let sent = Command::new("kill")
        .args(["-INT", &run.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let out = run.wait_with_output();
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    assert!(stdout(&out).contains("--resume"), "{}", stdout(&out));
    assert!(output.exists());
    assert!(checkpoint.exists());
}

#[test]
fn devices_and_fifos_are_refused_as_inputs_without_reading() {
    let out = impulso(&["inspect", "/dev/zero"]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("not a regular file"),
        "{}",
        stderr(&out)
    );
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("emg.sto");
    make_fifo(&fifo);
    let mut child = Command::new(env!("CARGO_BIN_EXE_impulso"))
        .args(["inspect", p(&fifo)])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(20);
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("reading a FIFO hangs");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    assert!(!status.success());
    // A CEINMS trial naming a device: refused, not read for ever.
    let inputs = root().join("fixtures/ceinms-reference/inputs");
    let trial = dir.path().join("trial.xml");
    let text = trial_with_absolute_paths().replace(p(&inputs.join("emg.sto")), "/dev/zero");
    std::fs::write(&trial, text).unwrap();
    let out = ceinms_run(
        &inputs.join("subject_3dof.xml"),
        &trial,
        &dir.path().join("out"),
    );
    assert!(
        stderr(&out).contains("/dev/zero") && stderr(&out).contains("not a regular file"),
        "{}",
        stderr(&out)
    );
}

/// A FIFO at `path` (`mkfifo`).
fn make_fifo(path: &Path) {
    let made = Command::new("mkfifo").arg(path).status().unwrap();
    assert!(made.success());
}

fn ceinms_run(subject: &Path, trial: &Path, output: &Path) -> Output {
    let inputs = root().join("fixtures/ceinms-reference/inputs");
    impulso(&[
        "ceinms",
        "run",
        "--subject",
        p(subject),
        "--trial",
        p(trial),
        "--excitation-generator",
        p(&inputs.join("excitationGenerator.xml")),
        "--execution",
        p(&inputs.join("exec_stiff.xml")),
        "-o",
        p(output),
    ])
}

#[test]
fn absurd_parameters_are_refused_naming_the_mtu_and_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let (subject, mapping) = subject(dir.path());
    let out = dir.path().join("out");
    let huge = edited(&subject, "huge.json", |s| {
        s["mtus"][9]["max_isometric_force"] = serde_json::json!(1e307);
    });
    let negated = edited(&subject, "negated.json", |s| {
        for y in s["curves"]["active_force_length"]["y"]
            .as_array_mut()
            .unwrap()
        {
            *y = serde_json::json!(-y.as_f64().unwrap());
        }
    });
    let run = run_walk36(&huge, &mapping, &out);
    let err = stderr(&run);
    assert!(
        err.contains("MTU 'soleus_r': max_isometric_force = 1e307 is outside the plausible range"),
        "{err}"
    );
    let run = run_walk36(&negated, &mapping, &out);
    let err = stderr(&run);
    assert!(
        err.contains("activeForceLength") && err.contains("never negative"),
        "{err}"
    );
    // calibrate refuses them too, and so does a parameter set whose bounds reach them.
    let output = dir.path().join("calibrated.json");
    let calibrate = |subject: &Path, extra: &[&str]| {
        let mut args = vec!["--budget", "100"];
        args.extend_from_slice(extra);
        impulso_with(&calibrate_args(subject, &mapping, &output, &args))
    };
    let err = stderr(&calibrate(&huge, &[]));
    assert!(err.contains("max_isometric_force = 1e307"), "{err}");
    let wide = dir.path().join("wide.json");
    std::fs::write(
        &wide,
        r#"{"parameters": [{"quantity": "tendon_slack_length", "assignment": "per_mtu",
            "range": {"relative": [0.5, 10.0]}}]}"#,
    )
    .unwrap();
    let err = stderr(&calibrate(&subject, &["--parameters", p(&wide)]));
    assert!(
        err.contains("upper bounds") && err.contains("tendon_slack_length"),
        "{err}"
    );
    assert!(!dir.path().join("calibrated.json").exists());
    // A CEINMS subject with an absurd force, run as CEINMS would.
    let inputs = root().join("fixtures/ceinms-reference/inputs");
    let ceinms = dir.path().join("subject.xml");
    std::fs::write(
        &ceinms,
        std::fs::read_to_string(inputs.join("subject_3dof.xml"))
            .unwrap()
            .replacen(
                "<maxIsometricForce>429</maxIsometricForce>",
                "<maxIsometricForce>1e300</maxIsometricForce>",
                1,
            ),
    )
    .unwrap();
    let run = ceinms_run(&ceinms, &inputs.join("trial_3dof.xml"), &out);
    assert!(
        stderr(&run).contains("add_brev_r") && stderr(&run).contains("max_isometric_force"),
        "{}",
        stderr(&run)
    );
    // A CEINMS trial whose lengths file holds a 128 km muscle.
    let lmt = dir.path().join("lmt.sto");
    std::fs::write(
        &lmt,
        std::fs::read_to_string(inputs.join("lmt.sto"))
            .unwrap()
            .replacen("\t0.12849656\t", "\t128496.56\t", 1),
    )
    .unwrap();
    let trial = dir.path().join("trial.xml");
    std::fs::write(
        &trial,
        trial_with_absolute_paths().replace(p(&inputs.join("lmt.sto")), p(&lmt)),
    )
    .unwrap();
    let run = ceinms_run(&inputs.join("subject_3dof.xml"), &trial, &out);
    let err = stderr(&run);
    assert!(
        err.contains("lmt.sto")
            && err.contains("add_brev_r")
            && err.contains("mtu_length = 128496.56"),
        "{err}"
    );
    assert!(!out.exists());
}

/// The fixture's CEINMS trial (inputData) with the paths of its files made absolute.
fn trial_with_absolute_paths() -> String {
    let inputs = root().join("fixtures/ceinms-reference/inputs");
    std::fs::read_to_string(inputs.join("trial_3dof.xml"))
        .unwrap()
        .replace(">emg.sto", &format!(">{}", p(&inputs.join("emg.sto"))))
        .replace(">lmt.sto", &format!(">{}", p(&inputs.join("lmt.sto"))))
        .replace(">ma_", &format!(">{}/ma_", p(&inputs)))
        .replace(">id.sto", &format!(">{}", p(&inputs.join("id.sto"))))
}

#[test]
fn bad_output_paths_are_refused_before_the_work() {
    let dir = tempfile::tempdir().unwrap();
    let (subject, mapping) = subject(dir.path());
    let folder = dir.path().join("calibrated");
    std::fs::create_dir(&folder).unwrap();
    let out = impulso_with(&calibrate_args(&subject, &mapping, &folder, &[]));
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("must end in .json"),
        "{}",
        stderr(&out)
    );
    assert!(!stdout(&out).contains("Calibrating"));
    let folder_json = dir.path().join("calibrated.json");
    std::fs::create_dir(&folder_json).unwrap();
    let out = impulso_with(&calibrate_args(&subject, &mapping, &folder_json, &[]));
    assert!(stderr(&out).contains("is a folder"), "{}", stderr(&out));
    assert!(!stdout(&out).contains("Calibrating"));
    let afile = dir.path().join("afile");
    std::fs::write(&afile, "x").unwrap();
    let out = impulso(&[
        "synergies",
        "fixtures/ceinmsrt-lowerlimb/walk36/emgFilt.sto",
        "-k",
        "3",
        "-o",
        p(&afile),
    ]);
    assert!(stderr(&out).contains("is not a folder"), "{}", stderr(&out));
    assert!(!stderr(&out).contains("VAF"), "no factorisation was run");
}

#[test]
fn duplicate_muscle_names_are_refused_where_they_are_defined() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join("fixtures/osim/legacy_opensim3.osim")).unwrap();
    let model = dir.path().join("dup.osim");
    std::fs::write(&model, text.replace("name=\"ham\"", "name=\"quad\"")).unwrap();
    for args in [
        vec!["mtu", "params", "--model", p(&model)],
        vec![
            "subject",
            "new",
            "--model",
            p(&model),
            "-o",
            "/tmp/never.json",
        ],
    ] {
        let out = impulso(&args);
        assert!(!out.status.success());
        assert!(
            stderr(&out).contains("muscle 'quad' is defined twice"),
            "{}",
            stderr(&out)
        );
    }
    let ceinms = dir.path().join("subject.xml");
    let text = std::fs::read_to_string(root().join(F).join("subjectCalibrated.xml")).unwrap();
    std::fs::write(
        &ceinms,
        text.replacen("<name>bifemlh_r</name>", "<name>semimem_r</name>", 1),
    )
    .unwrap();
    let out = impulso(&[
        "subject",
        "from-ceinms",
        "--subject",
        p(&ceinms),
        "-o",
        p(&dir.path().join("s.json")),
    ]);
    assert!(
        stderr(&out).contains("MTU 'semimem_r' is defined twice"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn temporary_files_left_by_a_killed_write_are_removed_by_the_next() {
    let dir = tempfile::tempdir().unwrap();
    let stale = dir.path().join(".subject.json.4000000.tmp");
    std::fs::write(&stale, vec![b'{'; 1 << 20]).unwrap();
    let (subject, _) = subject(dir.path());
    assert!(subject.exists());
    assert!(!stale.exists());
}

#[test]
fn json_with_a_bom_is_read_and_errors_give_their_location_once() {
    let dir = tempfile::tempdir().unwrap();
    let (subject, _) = subject(dir.path());
    let bom = dir.path().join("bom.json");
    let mut bytes = "\u{feff}".as_bytes().to_vec();
    bytes.extend(std::fs::read(&subject).unwrap());
    std::fs::write(&bom, bytes).unwrap();
    let out = impulso(&["subject", "check", p(&bom)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let broken = dir.path().join("broken.json");
    std::fs::write(&broken, "{\"name\": ").unwrap();
    let out = impulso(&["subject", "check", p(&broken)]);
    let err = stderr(&out);
    assert_eq!(err.matches("line 1 column").count(), 1, "{err}");
}

#[test]
fn inspect_prints_huge_values_in_short_form() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("huge.sto");
    std::fs::write(&file, "x\nendheader\ntime\ta\n0\t1e300\n0.01\t-2.5\n").unwrap();
    let out = impulso(&["inspect", p(&file)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.contains("1e300") && text.len() < 600, "{text}");
}

#[test]
fn inputs_over_the_size_limit_are_refused_unless_it_is_raised() {
    let ik = "fixtures/ceinmsrt-lowerlimb/walk36/ik.sto";
    let out = impulso(&["--max-input-mb", "0", "inspect", ik]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("over the input size limit")
            && stderr(&out).contains("--max-input-mb"),
        "{}",
        stderr(&out)
    );
    let out = Command::new(env!("CARGO_BIN_EXE_impulso"))
        .args(["inspect", ik])
        .env("IMPULSO_MAX_INPUT_MB", "0")
        .current_dir(root())
        .output()
        .unwrap();
    assert!(
        stderr(&out).contains("over the input size limit"),
        "{}",
        stderr(&out)
    );
    let out = impulso(&["--max-input-mb", "1", "inspect", ik]);
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn a_fifo_or_a_folder_is_refused_as_an_output_file() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("envelopes.sto");
    make_fifo(&fifo);
    let raw = root().join("fixtures/signal/raw_emg.c3d");
    let out = impulso(&["envelope", p(&raw), "-o", p(&fifo)]);
    assert!(
        stderr(&out).contains("not a regular file"),
        "{}",
        stderr(&out)
    );
    let folder = dir.path().join("envelopes.csv");
    std::fs::create_dir(&folder).unwrap();
    let out = impulso(&["envelope", p(&raw), "-o", p(&folder)]);
    assert!(stderr(&out).contains("is a folder"), "{}", stderr(&out));
}
