//! Trials as a lab has them (the scaled Rajagopal walking trial, `fixtures/rajagopal-walk/`):
//! a manifest naming OpenSim's own files, the same fields on the command line, the
//! ExternalLoads file saying which force is the right foot's; a subject whose coupled
//! coordinate (the patella's `knee_angle_r_beta`) is no DOF calibrates on the DOFs the ID has;
//! bad manifests are errors naming the file and field.

use std::path::{Path, PathBuf};

use crate::{impulso, root, stderr, stdout};

const WALK: &str = "fixtures/rajagopal-walk";
const MODEL: &str = "fixtures/osim/wrap/subject_scaled_walk.osim";

/// A manifest in `dir` with these fields (paths relative to the repository root, made
/// absolute).
fn manifest(dir: &Path, name: &str, fields: &[(&str, &str)]) -> PathBuf {
    let body: Vec<String> = fields
        .iter()
        .map(|(k, v)| {
            let value = if ["foot", "vertical_force", "name"].contains(k) || v.starts_with('[') {
                if v.starts_with('[') {
                    v.to_string()
                } else {
                    format!("\"{v}\"")
                }
            } else {
                format!("\"{}\"", root().join(v).display())
            };
            format!("\"{k}\": {value}")
        })
        .collect();
    let path = dir.join(name);
    std::fs::write(&path, format!("{{{}}}", body.join(", "))).unwrap();
    path
}

/// A manifest's fields, (name, value).
type Fields = Vec<(&'static str, &'static str)>;

fn walk_fields() -> Fields {
    vec![
        ("ik", "fixtures/rajagopal-walk/ik_walk.mot"),
        ("id", "fixtures/rajagopal-walk/id_walk.sto"),
        ("emg", "fixtures/rajagopal-walk/emg_walk_envelopes.csv"),
        ("grf", "fixtures/rajagopal-walk/grf_walk.mot"),
        ("external_loads", "fixtures/rajagopal-walk/grf_walk.xml"),
        ("model", MODEL),
    ]
}

/// The walk's envelopes cut after their first 99 samples (0.98 s): EMG short of the trial.
fn short_envelopes(dir: &Path) -> PathBuf {
    let csv = std::fs::read_to_string(root().join(WALK).join("emg_walk_envelopes.csv")).unwrap();
    let path = dir.join("short.csv");
    std::fs::write(
        &path,
        csv.lines().take(100).collect::<Vec<_>>().join("\n") + "\n",
    )
    .unwrap();
    path
}

/// The walk's manifest with field `key` replaced by the absolute path `value`.
fn walk_with(dir: &Path, name: &str, key: &str, value: &Path) -> PathBuf {
    let mut f = walk_fields();
    f.retain(|(k, _)| *k != key);
    let path = manifest(dir, name, &f);
    let mut text = std::fs::read_to_string(&path).unwrap();
    text.insert_str(1, &format!("\"{key}\": \"{}\", ", value.display()));
    std::fs::write(&path, text).unwrap();
    path
}

/// `impulso subject new` on the scaled model with these DOFs (and muscles, if any).
fn subject_new(path: &Path, dofs: &str, muscles: Option<&str>) -> std::process::Output {
    let mut args = vec!["subject", "new", "--model", MODEL, "--dofs", dofs];
    if let Some(m) = muscles {
        args.extend(["--muscles", m]);
    }
    args.extend(["-o", path.to_str().unwrap()]);
    impulso(&args)
}

/// A small subject of the scaled model: three knee/ankle muscles, two DOFs.
fn subject(dir: &Path) -> PathBuf {
    let path = dir.join("subject.json");
    let out = subject_new(
        &path,
        "knee_angle_r,ankle_angle_r",
        Some("vaslat_r,gasmed_r,soleus_r"),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    path
}

#[test]
fn a_manifest_and_explicit_files_calibrate_the_scaled_subject_on_its_id_dofs() {
    let dir = tempfile::tempdir().unwrap();
    let subject = subject(dir.path());
    let walk = manifest(dir.path(), "walk.json", &walk_fields());
    let calibrated = dir.path().join("cal.json");
    let run = |trial: &str| {
        impulso(&[
            "calibrate",
            "--subject",
            subject.to_str().unwrap(),
            "--trials",
            trial,
            "--budget",
            "60",
            "--emg",
            "-o",
            calibrated.to_str().unwrap(),
        ])
    };
    // Stance 0 of the right foot, found from the ExternalLoads' calcn_r force.
    let out = run(&format!("{}#0", walk.display()));
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(
        text.contains("DOFs knee_angle_r, ankle_angle_r") && text.contains("76 scored frames"),
        "{text}"
    );
    // The same trial as explicit files, the right foot's column named.
    let root = root();
    let explicit = format!(
        "ik={},id={},emg={},grf={},vertical_force=ground_force_r_vy,window=0.3:1.0",
        root.join(WALK).join("ik_walk.mot").display(),
        root.join(WALK).join("id_walk.sto").display(),
        root.join(WALK).join("emg_walk_envelopes.csv").display(),
        root.join(WALK).join("grf_walk.mot").display()
    );
    let out = run(&explicit);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(
        text.contains("DOFs knee_angle_r, ankle_angle_r") && text.contains("71 scored frames"),
        "{text}"
    );
    // The coupled coordinate is refused as a DOF, pointing at the one it follows.
    let out = subject_new(&dir.path().join("x.json"), "knee_angle_r_beta", None);
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(
        err.contains("knee_angle_r_beta") && err.contains("give 'knee_angle_r'"),
        "{err}"
    );
}

/// Runs `calibrate` on the trial argument `trial` and returns its error text.
fn calibrate_error(subject: &Path, dir: &Path, trial: &str) -> String {
    let out = impulso(&[
        "calibrate",
        "--subject",
        subject.to_str().unwrap(),
        "--trials",
        trial,
        "--budget",
        "10",
        "--emg",
        "-o",
        dir.join("cal.json").to_str().unwrap(),
    ]);
    assert!(!out.status.success(), "{trial}: should fail");
    stderr(&out)
}

#[test]
fn bad_manifests_name_the_file_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let subject = subject(dir.path());
    let with = |name: &str, change: &dyn Fn(&mut Fields)| {
        let mut f = walk_fields();
        change(&mut f);
        manifest(dir.path(), name, &f)
    };
    // A missing file.
    let m = with("missing.json", &|f| {
        f[1] = ("id", "fixtures/rajagopal-walk/nowhere.sto")
    });
    let e = calibrate_error(&subject, dir.path(), m.to_str().unwrap());
    assert!(
        e.contains("missing.json") && e.contains("field 'id'") && e.contains("nowhere.sto"),
        "{e}"
    );
    // A missing column.
    let m = with("column.json", &|f| {
        f.push(("vertical_force", "ground_force_vy"))
    });
    let e = calibrate_error(&subject, dir.path(), m.to_str().unwrap());
    assert!(
        e.contains("column.json")
            && e.contains("field 'vertical_force'")
            && e.contains("grf_walk.mot has no column 'ground_force_vy'"),
        "{e}"
    );
    // An ExternalLoads applied to a body the model lacks.
    let xml = std::fs::read_to_string(root().join(WALK).join("grf_walk.xml"))
        .unwrap()
        .replace(
            "<applied_to_body>calcn_r</applied_to_body>",
            "<applied_to_body>foot_r</applied_to_body>",
        );
    let bad_xml = dir.path().join("grf_bad.xml");
    std::fs::write(&bad_xml, xml).unwrap();
    let m = walk_with(dir.path(), "body.json", "external_loads", &bad_xml);
    let e = calibrate_error(&subject, dir.path(), m.to_str().unwrap());
    assert!(
        e.contains("grf_bad.xml")
            && e.contains("applied_to_body")
            && e.contains("no body 'foot_r'"),
        "{e}"
    );
    // EMG that stops before the trial ends.
    let m = walk_with(dir.path(), "emg.json", "emg", &short_envelopes(dir.path()));
    let e = calibrate_error(&subject, dir.path(), m.to_str().unwrap());
    assert!(
        e.contains("short.csv") && e.contains("field 'time'") && e.contains("covers"),
        "{e}"
    );
    // An unknown field of a manifest, and an unknown key on the command line.
    let m = dir.path().join("typo.json");
    std::fs::write(&m, r#"{"ik": "a.mot", "grff": "b.mot"}"#).unwrap();
    let e = calibrate_error(&subject, dir.path(), m.to_str().unwrap());
    assert!(e.contains("typo.json") && e.contains("grff"), "{e}");
    let e = calibrate_error(&subject, dir.path(), "ik=a.mot,grff=b.mot");
    assert!(e.contains("unknown key 'grff'"), "{e}");
}

#[test]
fn run_takes_a_manifest_and_refuses_emg_that_does_not_cover_the_trial() {
    let dir = tempfile::tempdir().unwrap();
    let subject = subject(dir.path());
    let walk = manifest(dir.path(), "walk.json", &walk_fields());
    // `impulso run` on `trial`, EMG-driven from `emg` (`None`: `--emg` alone, the trial's own).
    let run_on = |trial: &Path, emg: Option<&Path>, out: &str| {
        let out = dir.path().join(out);
        let mut args = vec![
            "run",
            "--subject",
            subject.to_str().unwrap(),
            "--trial",
            trial.to_str().unwrap(),
            "--emg",
        ];
        args.extend(emg.map(|e| e.to_str().unwrap()));
        args.extend(["-o", out.to_str().unwrap()]);
        impulso(&args)
    };
    let run = |emg: &Path, out: &str| run_on(&walk, Some(emg), out);
    let out = run(&root().join(WALK).join("emg_walk_envelopes.csv"), "out");
    assert!(out.status.success(), "{}", stderr(&out));
    // The stances come from the right foot's force of the ExternalLoads.
    assert!(stdout(&out).contains("over 2 stances"), "{}", stdout(&out));
    let out = run(&short_envelopes(dir.path()), "out2");
    assert!(!out.status.success());
    let e = stderr(&out);
    assert!(e.contains("short.csv") && e.contains("field 'time'"), "{e}");
    // `--emg` alone takes the manifest's own envelopes: the same moments as naming the file.
    let own = |trial: &Path, out: &str| run_on(trial, None, out);
    let out = own(&walk, "own");
    assert!(out.status.success(), "{}", stderr(&out));
    let torques = |out: &str| std::fs::read(dir.path().join(out).join("Torques.sto")).unwrap();
    assert_eq!(torques("own"), torques("out"));
    // A manifest that names no envelopes: `--emg` alone is an error naming the trial.
    let fields: Fields = walk_fields()
        .into_iter()
        .filter(|(k, _)| *k != "emg")
        .collect();
    let no_emg = manifest(dir.path(), "no_emg.json", &fields);
    let out = own(&no_emg, "none");
    assert!(!out.status.success());
    let e = stderr(&out);
    assert!(
        e.contains("no_emg.json") && e.contains("names no EMG"),
        "{e}"
    );
}
