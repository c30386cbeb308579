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
    assert!(stdout(&run).contains("hybrid: mean objective"), "{}", stdout(&run));
    let adjusted = impulso_io::read_storage(out.join("AdjustedEmgs.sto"))
        .unwrap()
        .series;
    assert_eq!((adjusted.n_columns(), adjusted.len()), (34, 1000));
    assert!(out.join("Torques.sto").exists());
}
