//! CEINMS 0.9's outputs in the execution modes beyond the stiff offline run: the elastic tendon
//! (offline and online) and piecewise activation within its range (offline and online, stiff
//! and elastic), each reproduced at every frame to the precision CEINMS printed.
//!
//! The references were made by CEINMS 0.9 (@ 2eef5de, the build that reproduces
//! `outputs-stiff/` byte for byte) on the same trial: see `fixtures/ceinms-reference/README.md`.

use crate::common::outputs_mode;
use crate::reproduce::{PRINTED, compare, read_output, run};

/// Runs `subject` with `execution` and checks every printed file against `outputs-modes/<mode>/`.
fn reproduces(mode: &str, subject: &str, execution: &str) {
    let run = run(subject, "trial_3dof.xml", execution);
    let dir = outputs_mode(mode);
    for file in PRINTED {
        let ours = run.output(file).unwrap();
        let (rel, abs) = compare(file, &ours, &read_output(&dir, file), 1e-4, 1e-5);
        println!(
            "{mode:<18} {file:<18} worst relative {rel:.2e} (|ref| > 1e-3), worst absolute {abs:.2e}"
        );
    }
}

#[test]
fn elastic_tendon_offline_reproduces_every_ceinms_output() {
    reproduces("exp_eq_off", "subject_3dof.xml", "exec_eq.xml");
}

#[test]
fn elastic_tendon_online_reproduces_every_ceinms_output() {
    reproduces("exp_eq_on", "subject_3dof.xml", "exec_exp_eq_on.xml");
}

#[test]
fn piecewise_activation_offline_reproduces_every_ceinms_output() {
    reproduces(
        "pw_stiff_off_a010",
        "subject_3dof_A010.xml",
        "exec_pw_stiff_off.xml",
    );
}

#[test]
fn piecewise_activation_with_elastic_tendon_reproduces_every_ceinms_output() {
    reproduces(
        "pw_eq_off_a010",
        "subject_3dof_A010.xml",
        "exec_pw_eq_off.xml",
    );
}

#[test]
fn piecewise_activation_online_reproduces_every_ceinms_output() {
    reproduces(
        "pw_stiff_on_a010",
        "subject_3dof_A010.xml",
        "exec_pw_stiff_on.xml",
    );
}

#[test]
fn piecewise_activation_online_with_elastic_tendon_reproduces_every_ceinms_output() {
    reproduces(
        "pw_eq_on_a010",
        "subject_3dof_A010.xml",
        "exec_pw_eq_on.xml",
    );
}
