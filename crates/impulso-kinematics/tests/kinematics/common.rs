//! Fixture access and error statistics shared by the test areas.

use std::path::PathBuf;

use impulso_core::ids::gait2392;
use impulso_io::csv::{Table, read_table};
use impulso_kinematics::{MtuKinematics, NamedSpline, parse_ceinms_rt};

/// The repository's `fixtures/` folder.
pub fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

/// A table of `fixtures/opensim-reference/`.
pub fn reference(name: &str) -> Table {
    read_table(fixtures().join("opensim-reference").join(name)).expect("reference table")
}

/// The DOF aliases of the OpenSim reference tables, in gait2392 order.
pub fn dof_aliases() -> Vec<&'static str> {
    gait2392::DOFS.iter().map(|(_, _, alias)| *alias).collect()
}

/// Frame-major poses (radians, the 6 gait2392 DOFs) of a reference table.
pub fn reference_poses(table: &Table) -> Vec<f64> {
    let columns: Vec<Vec<f64>> = dof_aliases()
        .iter()
        .map(|a| table.column(&format!("q_{a}_deg")).expect("angle column"))
        .collect();
    (0..table.len())
        .flat_map(|f| columns.iter().map(move |c| c[f].to_radians()))
        .collect()
}

/// The paper (team) name of a gait2392 MTU, as the reference tables name their columns.
pub fn team_name(osim: &str) -> &'static str {
    gait2392::MTUS
        .iter()
        .find(|(o, _)| *o == osim)
        .expect("a gait2392 MTU")
        .1
}

/// The CEINMS-RT coefficient files of the fixture, as one set.
pub fn ceinms_rt_set() -> MtuKinematics {
    let dir = fixtures().join("ceinmsrt-lowerlimb/SplineCoeff");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("SplineCoeff")
        .map(|e| e.expect("entry").path())
        .collect();
    files.sort();
    let mut splines: Vec<NamedSpline> = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).expect("coefficient file");
        splines.extend(
            parse_ceinms_rt(&text, &f.display().to_string())
                .expect("parses")
                .splines,
        );
    }
    MtuKinematics::from_named(splines, "CEINMS-RT SplineCoeff").expect("set")
}

/// RMS and maximum of |a − b|.
pub fn rms_max(a: &[f64], b: &[f64]) -> (f64, f64) {
    assert_eq!(a.len(), b.len());
    let (mut s, mut m) = (0.0f64, 0.0f64);
    for (x, y) in a.iter().zip(b) {
        let d = (x - y).abs();
        s += d * d;
        m = m.max(d);
    }
    ((s / a.len().max(1) as f64).sqrt(), m)
}
