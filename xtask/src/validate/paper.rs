//! The published figures of Sartori, Gizzi, Lloyd & Farina (2013) that the tables print next to
//! Impulso's (`shared/paper/`: Tables A2, A3, A4 and 2, the Results text).
//!
//! The paper's tasks were fast walking (FW), running (RN), sidestepping and crossover cutting,
//! for two subjects; the fixture's walking and running are compared with FW and RN.

/// R²/NRMSD as printed.
pub type Pair = (f64, f64);

/// Mean ± SD over all DOFs, tasks and subjects: (NRMSD mean, SD, R² mean, SD), XP-driven.
pub const MEANS_XP: (f64, f64, f64, f64) = (0.18, 0.08, 0.73, 0.22);
/// The same, EMG-driven.
pub const MEANS_EMG: (f64, f64, f64, f64) = (0.16, 0.07, 0.78, 0.18);

/// Calibration wall time, s (21 h 24 min).
pub const CALIBRATION_S: f64 = 21.0 * 3600.0 + 24.0 * 60.0;
/// Open-loop time per frame, µs (20.32 ± 0.2 ms).
pub const FRAME_US: f64 = 20_320.0;

/// Table A3 (XP-driven) and A4 (EMG-driven) for FW and RN: DOF → [FW S1, FW S2, RN S1, RN S2].
#[rustfmt::skip]
pub const TABLE_A3: [(&str, [Pair; 4]); 6] = [
    ("HipFE",   [(0.80, 0.15), (0.76, 0.16), (0.75, 0.17), (0.82, 0.17)]),
    ("HipAA",   [(0.30, 0.22), (0.23, 0.26), (0.91, 0.16), (0.09, 0.23)]),
    ("HipROT",  [(0.86, 0.12), (0.74, 0.15), (0.79, 0.18), (0.81, 0.15)]),
    ("KneeFE",  [(0.39, 0.23), (0.62, 0.19), (0.91, 0.18), (0.84, 0.17)]),
    ("AnkleFE", [(0.96, 0.13), (0.72, 0.20), (0.85, 0.16), (0.98, 0.08)]),
    ("AnkleSF", [(0.82, 0.14), (0.80, 0.17), (0.66, 0.25), (0.91, 0.25)]),
];

/// Table A4 (EMG-driven), as [`TABLE_A3`].
#[rustfmt::skip]
pub const TABLE_A4: [(&str, [Pair; 4]); 6] = [
    ("HipFE",   [(0.64, 0.19), (0.73, 0.21), (0.76, 0.18), (0.86, 0.13)]),
    ("HipAA",   [(0.41, 0.23), (0.39, 0.20), (0.87, 0.13), (0.26, 0.19)]),
    ("HipROT",  [(0.90, 0.15), (0.87, 0.14), (0.93, 0.09), (0.88, 0.12)]),
    ("KneeFE",  [(0.64, 0.17), (0.84, 0.18), (0.94, 0.11), (0.93, 0.14)]),
    ("AnkleFE", [(0.89, 0.10), (0.92, 0.11), (0.99, 0.04), (0.94, 0.10)]),
    ("AnkleSF", [(0.91, 0.12), (0.78, 0.18), (0.93, 0.11), (0.68, 0.26)]),
];

/// Table A2, subjects 1 and 2, all tasks: MTU → R²/NRMSD of XP- against EMG-driven
/// activations.
pub const TABLE_A2_ALL: [(&str, Pair); 34] = [
    ("addbrev", (0.72, 0.23)),
    ("addlong", (0.12, 0.46)),
    ("addmag1", (0.42, 0.20)),
    ("addmag2", (0.67, 0.18)),
    ("addmag3", (0.83, 0.12)),
    ("bicfemlh", (0.88, 0.15)),
    ("bicfemsh", (0.03, 0.32)),
    ("gaslat", (0.93, 0.17)),
    ("gasmed", (0.94, 0.17)),
    ("gmax1", (0.99, 0.18)),
    ("gmax2", (0.97, 0.23)),
    ("gmax3", (0.98, 0.14)),
    ("gmed1", (0.98, 0.06)),
    ("gmed2", (0.97, 0.11)),
    ("gmed3", (0.93, 0.22)),
    ("gmin1", (0.84, 0.17)),
    ("gmin2", (0.98, 0.09)),
    ("gmin3", (0.92, 0.14)),
    ("gra", (0.58, 0.44)),
    ("perbrev", (0.94, 0.22)),
    ("perlong", (0.96, 0.13)),
    ("pertert", (0.97, 0.28)),
    ("recfem", (0.88, 0.31)),
    ("sar", (0.93, 0.15)),
    ("semimem", (0.33, 0.31)),
    ("semiten", (0.67, 0.20)),
    ("sol", (0.91, 0.26)),
    ("tfl", (0.98, 0.22)),
    ("tibant", (0.37, 0.22)),
    ("vasint", (0.98, 0.14)),
    ("vaslat", (0.98, 0.09)),
    ("vasmed", (0.98, 0.15)),
    ("iliacus", (f64::NAN, f64::NAN)),
    ("psoas", (f64::NAN, f64::NAN)),
];

/// Table 2: DOF → [upper SD S1, lower SD S1, upper SD S2, lower SD S2], XP-driven against
/// experimental moment SD envelopes over all tasks.
#[rustfmt::skip]
pub const TABLE_2: [(&str, [Pair; 4]); 6] = [
    ("HipFE",   [(0.93, 0.11), (0.88, 0.15), (0.89, 0.13), (0.91, 0.16)]),
    ("HipAA",   [(0.86, 0.24), (0.92, 0.21), (0.63, 0.31), (0.12, 0.21)]),
    ("HipROT",  [(0.93, 0.15), (0.96, 0.12), (0.89, 0.18), (0.75, 0.19)]),
    ("KneeFE",  [(0.98, 0.08), (0.95, 0.13), (0.99, 0.06), (0.76, 0.19)]),
    ("AnkleFE", [(0.96, 0.12), (0.89, 0.19), (0.95, 0.12), (0.96, 0.08)]),
    ("AnkleSF", [(0.95, 0.24), (0.69, 0.31), (0.73, 0.36), (0.13, 0.48)]),
];

/// One cell: "0.80/0.15", or "–" where the paper gives none.
pub fn one(p: Pair) -> String {
    if p.0.is_nan() {
        "–".into()
    } else {
        format!("{:.2}/{:.2}", p.0, p.1)
    }
}

/// "0.80/0.15; 0.76/0.16": two subjects' cells.
pub fn two(a: Pair, b: Pair) -> String {
    format!("{}; {}", one(a), one(b))
}

/// The row of `name` in a table keyed by name.
pub fn row<T: Copy>(table: &[(&str, T)], name: &str) -> Option<T> {
    table.iter().find(|(n, _)| *n == name).map(|(_, v)| *v)
}
