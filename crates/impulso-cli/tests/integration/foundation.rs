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

#[test]
fn stances_find_the_vertical_force_of_either_foot_and_say_which() {
    let grf = "fixtures/rajagopal-walk/grf_walk_vy.mot";
    // The right foot strikes at 0.27 s and 1.41 s (rajagopal-walk's README), the left once
    // between.
    for (foot, column, count) in [("r", "ground_force_r_vy", 2), ("l", "ground_force_l_vy", 1)] {
        let out = impulso(&["stances", grf, "--foot", foot]);
        assert!(out.status.success(), "{}", stderr(&out));
        assert!(
            stderr(&out).contains(&format!("column '{column}'")),
            "{}",
            stderr(&out)
        );
        assert!(
            stdout(&out).starts_with(&format!("# {count} stances")),
            "{}",
            stdout(&out)
        );
    }
    let out = impulso(&["stances", grf]);
    assert!(stdout(&out).contains("0\t0.2673\t"), "{}", stdout(&out));
}
