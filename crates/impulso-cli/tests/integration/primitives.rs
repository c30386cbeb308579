//! `impulso primitives` on a synergy directory with five planted factors, and `show`.

use std::fmt::Write as _;

use impulso_primitives::{MtuMapping, PrimitiveSet};

use super::{impulso, stderr, stdout};

/// A synergy directory (contracts.md) with five channels, one per XP of the paper, and five
/// factors, each a Gaussian at its own phase, over 12 normalised stances.
fn synergy_dir(dir: &std::path::Path) {
    let channels = [
        "semimem_r",
        "rect_fem_r",
        "vas_lat_r",
        "soleus_r",
        "tib_ant_r",
    ];
    let centres = [8.0, 45.0, 20.0, 75.0, 92.0];
    let mut weights = String::from("group,factor1,factor2,factor3,factor4,factor5");
    for j in 1..=5 {
        write!(weights, ",factor{j}_normalised").unwrap();
    }
    weights.push('\n');
    for (i, c) in channels.iter().enumerate() {
        let row: Vec<f64> = (0..5).map(|j| if i == j { 2.0 } else { 0.1 }).collect();
        let norm: Vec<f64> = row.iter().map(|v| v / 2.0).collect();
        let cells: Vec<String> = row.iter().chain(&norm).map(|v| v.to_string()).collect();
        writeln!(weights, "{c},{}", cells.join(",")).unwrap();
    }
    std::fs::write(dir.join("weights.csv"), weights).unwrap();
    let stances = 12;
    let mut sto = format!(
        "activations\nversion=1\nnRows={}\nnColumns=6\ninDegrees=no\nendheader\ntime\tfactor1\tfactor2\tfactor3\tfactor4\tfactor5\n",
        stances * 101
    );
    let mut segments =
        String::from("segment,source,trial,start_s,end_s,first_sample,n_samples,normalised\n");
    for k in 0..stances {
        let start = 1.1 * k as f64;
        writeln!(
            segments,
            "{k},walk.sto,walk,{start},{},{},101,true",
            start + 0.62,
            k * 101
        )
        .unwrap();
        for p in 0..101 {
            let t = p as f64;
            // A little stance-to-stance variation in height.
            let values: Vec<String> = centres
                .iter()
                .map(|b| {
                    let h = 0.2 * (1.0 + 0.05 * ((k + 1) as f64).sin());
                    (h * (-(t - b) * (t - b) / (2.0 * 36.0)).exp() + 0.01).to_string()
                })
                .collect();
            writeln!(sto, "{}\t{}", k * 101 + p, values.join("\t")).unwrap();
        }
    }
    std::fs::write(dir.join("activations.sto"), sto).unwrap();
    std::fs::write(dir.join("segments.csv"), segments).unwrap();
}

#[test]
fn fits_labels_maps_and_shows() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("synergies");
    std::fs::create_dir(&dir).unwrap();
    synergy_dir(&dir);
    let out = tmp.path().join("out/primitives.json");
    let run = impulso(&[
        "primitives",
        dir.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    let report = stdout(&run);
    for line in [
        "XP1 → factor1",
        "XP2 → factor2",
        "XP3 → factor3",
        "XP4 → factor4",
        "XP5 → factor5",
    ] {
        assert!(report.contains(line), "{line} not in\n{report}");
    }
    assert!(report.contains("R² 0.74–0.94"));
    assert!(stderr(&run).contains("fitting factor3"));
    let set: PrimitiveSet = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(set.len(), 5);
    // H was rescaled by the largest weight (2): peaks of 2·0.2 over a baseline of 2·0.01.
    for (p, b) in set.primitives().iter().zip([8.0, 45.0, 20.0, 75.0, 92.0]) {
        assert!((p.b - b).abs() < 0.5 && p.r2 > 0.99, "{p:?}");
        assert!((p.h - 0.4).abs() < 0.02, "{p:?}");
        assert_eq!(p.factor.as_ref().unwrap().n_stances, 12);
    }
    let mapping_path = tmp.path().join("out/primitives_mapping.json");
    let mapping: MtuMapping =
        serde_json::from_str(&std::fs::read_to_string(&mapping_path).unwrap()).unwrap();
    mapping
        .resolve(&impulso_core::ids::gait2392::mtus(), &set)
        .unwrap();
    assert_eq!(
        mapping.module_of("semiten_r").unwrap().primitives,
        vec!["factor1"]
    );

    let svg = tmp.path().join("fig.svg");
    let show = impulso(&[
        "primitives",
        "show",
        out.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert!(show.status.success(), "{}", stderr(&show));
    assert!(
        stdout(&show).contains("factor4    XP4"),
        "{}",
        stdout(&show)
    );
    let figure = std::fs::read_to_string(&svg).unwrap();
    assert!(figure.starts_with("<svg") && figure.contains("factor5 (XP5)"));
}

#[test]
fn errors_name_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let run = impulso(&["primitives", tmp.path().to_str().unwrap(), "-o", "x.json"]);
    assert!(!run.status.success());
    assert!(stderr(&run).contains("weights.csv"), "{}", stderr(&run));
    let missing = impulso(&["primitives"]);
    assert!(!missing.status.success());
}
