//! The EMG-assisted (hybrid) mode from the command line: `impulso ceinms run` on a CEINMS
//! `<hybrid>` execution, and `impulso run --hybrid` on an Impulso subject.

use crate::{impulso, root, stderr, stdout};

#[test]
fn ceinms_run_runs_a_hybrid_execution_and_writes_adjusted_emgs() {
    let dir = tempfile::tempdir().unwrap();
    let inputs = root().join("fixtures/ceinms-reference/inputs");
    let out = dir.path().join("out");
    let path = |f: &str| inputs.join(f).to_str().unwrap().to_string();
    let run = impulso(&[
        "ceinms",
        "run",
        "--subject",
        &path("subject_3dof_calibrated_stiff.xml"),
        "--trial",
        &path("trial_3dof.xml"),
        "--excitation-generator",
        &path("excitationGenerator.xml"),
        "--execution",
        &path("exec_hyb_stiff_on.xml"),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    assert!(stdout(&run).contains("wrote 9 files"), "{}", stdout(&run));
    assert!(
        stdout(&run).contains("hybrid: mean objective"),
        "{}",
        stdout(&run)
    );
    let adjusted = impulso_io::read_storage(out.join("AdjustedEmgs.sto"))
        .unwrap()
        .series;
    assert_eq!((adjusted.n_columns(), adjusted.len()), (34, 1000));
    assert!(out.join("Torques.sto").exists());
}

/// The CEINMS-RT subject and its EMG mapping, written into `dir`.
fn subject(dir: &std::path::Path) -> (String, String) {
    let (subject, mapping) = crate::robustness::subject(dir);
    let text = |p: std::path::PathBuf| p.to_str().unwrap().to_string();
    (text(subject), text(mapping))
}

fn run_hybrid(subject: &str, mapping: &str, out: &str, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "run",
        "--subject",
        subject,
        "--trial",
        "fixtures/ceinmsrt-lowerlimb/walk36",
        "--emg",
        "fixtures/ceinmsrt-lowerlimb/walk36/emgFilt.sto",
        "--emg-mapping",
        mapping,
        "-o",
        out,
    ];
    args.extend_from_slice(extra);
    impulso(&args)
}

/// The R² of `dof` (pooled over the stances) in `impulso run`'s table.
fn pooled_r2(stdout: &str, dof: &str) -> f64 {
    let line = stdout
        .lines()
        .find(|l| l.starts_with(&format!("{dof}\t")))
        .unwrap_or_else(|| panic!("no {dof} row in {stdout}"));
    line.split('\t').nth(3).unwrap().parse().unwrap()
}

#[test]
fn run_hybrid_adjusts_the_emg_and_tracks_id_better() {
    let dir = tempfile::tempdir().unwrap();
    let (subject, mapping) = subject(dir.path());
    let out = dir.path().join("out").to_str().unwrap().to_string();
    let open = run_hybrid(&subject, &mapping, &out, &[]);
    assert!(open.status.success(), "{}", stderr(&open));
    let hybrid = run_hybrid(
        &subject,
        &mapping,
        &out,
        &[
            "--hybrid",
            "1,2,10",
            "--adjust",
            "soleus_r,tib_ant_r,med_gas_r,lat_gas_r,vas_lat_r,rect_fem_r",
            "--synthesise",
            "semimem_r",
        ],
    );
    assert!(hybrid.status.success(), "{}", stderr(&hybrid));
    let text = stdout(&hybrid);
    assert!(
        text.contains("hybrid (α = 1, β = 2, γ = 10; 1 MTUs synthesised, 6 adjusted)"),
        "{text}"
    );
    for dof in ["ankle_angle_r", "knee_angle_r", "hip_flexion_r"] {
        let (h, o) = (pooled_r2(&text, dof), pooled_r2(&stdout(&open), dof));
        assert!(h > o, "{dof}: hybrid R² {h} <= open loop {o}");
    }
    let excitations = impulso_io::read_storage(dir.path().join("out/Excitations.sto"))
        .unwrap()
        .series;
    assert!(
        excitations
            .columns()
            .iter()
            .flatten()
            .all(|e| (0.0..=1.0).contains(e))
    );
}

#[test]
fn run_hybrid_names_bad_weights_and_mtus() {
    let dir = tempfile::tempdir().unwrap();
    let (subject, mapping) = subject(dir.path());
    let out = dir.path().join("out").to_str().unwrap().to_string();
    let fails = |extra: &[&str], expected: &[&str]| {
        let run = run_hybrid(&subject, &mapping, &out, extra);
        assert!(!run.status.success(), "{extra:?} succeeded");
        let err = stderr(&run);
        for e in expected {
            assert!(err.contains(e), "{extra:?}: {err}");
        }
    };
    fails(
        &["--hybrid", "1,-2,10", "--adjust", "soleus_r"],
        &["beta", "-2", ">= 0"],
    );
    fails(
        &["--hybrid", "0,0,0", "--adjust", "soleus_r"],
        &["all zero"],
    );
    fails(
        &["--hybrid", "1,2", "--adjust", "soleus_r"],
        &["three weights", "found 2"],
    );
    fails(
        &["--hybrid", "1,2,10", "--adjust", "psoas_r"],
        &["adjusted MTU 'psoas_r'", "no MTU"],
    );
    fails(
        &["--hybrid", "1,2,10", "--synthesise", "glut_max1_r"],
        &["synthesised MTU 'glut_max1_r'", "no MTU"],
    );
    fails(
        &[
            "--hybrid",
            "1,2,10",
            "--adjust",
            "soleus_r,tib_ant_r",
            "--synthesise",
            "tib_ant_r",
        ],
        &["MTU 'tib_ant_r'", "both synthesised and adjusted"],
    );
    fails(
        &["--hybrid", "1,2,10"],
        &["no MTU is synthesised or adjusted"],
    );
    // An adjusted MTU the EMG mapping does not drive: nothing to adjust.
    let text = std::fs::read_to_string(&mapping).unwrap();
    let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
    value["mtus"]
        .as_array_mut()
        .unwrap()
        .retain(|m| m["mtu"] != "soleus_r");
    let partial = dir.path().join("partial.json");
    std::fs::write(&partial, value.to_string()).unwrap();
    let run = run_hybrid(
        &subject,
        partial.to_str().unwrap(),
        &out,
        &["--hybrid", "1,2,10", "--adjust", "soleus_r"],
    );
    let err = stderr(&run);
    assert!(
        !run.status.success()
            && err.contains("adjusted MTU 'soleus_r'")
            && err.contains("synthesise it"),
        "{err}"
    );
    // --synthesise and --adjust without --hybrid are refused by the parser.
    let run = run_hybrid(&subject, &mapping, &out, &["--adjust", "soleus_r"]);
    assert!(
        !run.status.success() && stderr(&run).contains("--hybrid"),
        "{}",
        stderr(&run)
    );
}
