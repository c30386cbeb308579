//! `impulso calibrate --preset personalised-wide` (issue 20): the ablation's best parameter set
//! by name, run as docs/calibration.md says, once per task group.

use std::path::Path;

use crate::{impulso, stderr, stdout};

const F: &str = "fixtures/ceinmsrt-lowerlimb";

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// A 3-MTU ankle subject from gait2392, EMG-driven by the channels of the MTUs' own names.
fn ankle_subject(dir: &Path) -> std::path::PathBuf {
    let subject = dir.join("subject.json");
    let out = impulso(&[
        "subject",
        "new",
        "--model",
        "fixtures/models/gait2392_thelen2003muscle.osim",
        "--dofs",
        "ankle_angle_r",
        "--muscles",
        "soleus_r,tib_ant_r,med_gas_r",
        "-o",
        p(&subject),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    subject
}

/// The bounds of every coordinate of a `--report`, against the preset's set
/// (`ParameterSet::personalised_wide`): relative bounds as factors of the initial value.
fn check_bounds(report: &serde_json::Value) -> Vec<f64> {
    let mut scales = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    for c in report["parameters"].as_array().unwrap() {
        let label = c["label"].as_str().unwrap();
        let quantity = label.split('[').next().unwrap();
        let f = |k: &str| c[k].as_f64().unwrap();
        let (lower, upper, initial) = (f("lower"), f("upper"), f("initial"));
        let expect = match quantity {
            "c1" | "c2" => [-0.95, -0.05],
            "shape_factor" => [-2.999, -0.001],
            "tendon_slack_length" => [0.85 * initial, 1.15 * initial],
            "optimal_fiber_length" => [0.9 * initial, 1.1 * initial],
            "strength" => [0.25, 4.0],
            "path_scale" => {
                scales.push(f("value"));
                [0.8, 1.2]
            }
            other => panic!("unexpected coordinate {other}"),
        };
        assert!(
            (lower - expect[0]).abs() < 1e-9 && (upper - expect[1]).abs() < 1e-9,
            "{label}: [{lower}, {upper}], expected {expect:?}"
        );
        seen.insert(quantity.to_string());
    }
    assert_eq!(seen.len(), 7, "{seen:?}");
    scales
}

/// The preset parses, gives the wide set's bounds, the light geometry penalty (w = 1) and the
/// 40 ms delay, and one calibration per task group (walking, running) writes one subject per
/// group.
#[test]
fn the_wide_preset_calibrates_each_task_group_with_its_bounds() {
    let dir = tempfile::tempdir().unwrap();
    let subject = ankle_subject(dir.path());
    let unknown = impulso(&[
        "calibrate",
        "--subject",
        p(&subject),
        "--trials",
        &format!("{F}/walk36#10"),
        "--emg",
        "--preset",
        "wide",
        "-o",
        p(&dir.path().join("x.json")),
    ]);
    assert!(!unknown.status.success());
    assert!(
        stderr(&unknown).contains("personalised-wide"),
        "{}",
        stderr(&unknown)
    );
    let mut written = Vec::new();
    for (group, trials) in [
        ("walking", &["walk36#10", "walk45#10"][..]),
        ("running", &["run81#30"][..]),
    ] {
        let output = dir.path().join(format!("{group}.json"));
        let report = dir.path().join(format!("{group}.report.json"));
        let trials: Vec<String> = trials.iter().map(|t| format!("{F}/{t}")).collect();
        let mut args = vec!["calibrate", "--subject", p(&subject), "--trials"];
        args.extend(trials.iter().map(String::as_str));
        args.extend([
            "--emg",
            "--preset",
            "personalised-wide",
            "--budget",
            "1500",
            "--seed",
            "3",
            "--quiet",
            "-o",
            p(&output),
            "--report",
            p(&report),
        ]);
        let out = impulso(&args);
        assert!(out.status.success(), "{group}: {}", stderr(&out));
        assert!(
            stdout(&out).contains("geometry penalty"),
            "{}",
            stdout(&out)
        );
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
        assert_eq!(report["trials"].as_array().unwrap().len(), trials.len());
        let scales = check_bounds(&report);
        assert_eq!(scales.len(), 3, "{group}");
        // The penalty is w Σ (k − 1)² with the preset's w = 1 (the personalised preset's 10).
        let penalty: f64 = scales.iter().map(|k| (k - 1.0).powi(2)).sum();
        let reported = report["geometry_penalty"].as_f64().unwrap();
        assert!(
            (reported - penalty).abs() <= 1e-12 * penalty.max(1.0),
            "{group}: {reported} {penalty}"
        );
        let subject: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&output).unwrap()).unwrap();
        // The preset's delay (40 ms; the uncalibrated subject has 10 ms).
        assert_eq!(subject["electromechanical_delay"], 0.04, "{group}");
        written.push(std::fs::read_to_string(&output).unwrap());
    }
    // Two subjects, each calibrated on its own group's stances.
    assert_ne!(written[0], written[1]);
}
