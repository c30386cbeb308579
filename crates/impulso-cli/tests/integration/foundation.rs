//! `impulso inspect` and `impulso stances`.

use crate::{impulso, stderr, stdout};

#[test]
fn stances_of_the_walking_fixture() {
    let out = impulso(&["stances", "fixtures/ceinmsrt-lowerlimb/walk36/XLD.mot"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.starts_with("# 49 stances"), "{text}");
    assert_eq!(text.lines().count(), 2 + 49);
}

#[test]
fn inspect_reports_degrees_and_rate() {
    let out = impulso(&["inspect", "fixtures/ceinmsrt-lowerlimb/walk36/ik.sto"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(
        text.contains("degrees (converted to radians on use)"),
        "{text}"
    );
    assert!(text.contains("100.000000 Hz"), "{text}");
    assert!(text.contains("knee_angle_r"), "{text}");
}

#[test]
fn errors_name_the_file_and_exit_non_zero() {
    let out = impulso(&["inspect", "no/such/file.sto"]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("no/such/file.sto"),
        "{}",
        stderr(&out)
    );
    let out = impulso(&[
        "stances",
        "fixtures/ceinmsrt-lowerlimb/walk36/XLD.mot",
        "--column",
        "vertical",
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("no column named 'vertical'"),
        "{}",
        stderr(&out)
    );
    let out = impulso(&[
        "stances",
        "fixtures/ceinmsrt-lowerlimb/walk36/XLD.mot",
        "--hysteresis",
        "50",
    ]);
    assert!(stderr(&out).contains("hysteresis"), "{}", stderr(&out));
}
