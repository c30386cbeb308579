//! The XP→MTU mapping as data: Table 1 reproduced from the paper's own weights, JSON round
//! trips, the 34-MTU evaluator.

use impulso_core::ids::gait2392;
use impulso_primitives::{
    Anatomy, MODULE_CUTOFF, MtuMapping, Origin, Primitive, PrimitiveSet, StancePhase, Weights,
    XpDrive, label_factors,
};

/// The normalised weights the paper reports (Results, first test) for its 16 muscle groups:
/// the values it gives, and 0.1 for "the remaining muscle groups" (reported 1e-5 to 0.33).
fn paper_weights() -> Weights {
    let rest = 0.1;
    let rows: Vec<(&str, [f64; 5])> = vec![
        ("medham", [1.0, rest, rest, rest, rest]),
        ("latham", [0.64, rest, rest, rest, rest]),
        ("recfem", [rest, 1.0, rest, rest, rest]),
        ("sar", [rest, 1.0, rest, rest, rest]),
        ("gmax", [rest, rest, 1.0, rest, rest]),
        ("gmed", [rest, rest, 1.0, rest, rest]),
        ("vaslat", [rest, rest, 1.0, rest, rest]),
        ("vasmed", [rest, rest, 1.0, rest, rest]),
        ("gaslat", [rest, rest, rest, 1.0, rest]),
        ("gasmed", [rest, rest, rest, 1.0, rest]),
        ("per", [rest, rest, rest, 1.0, rest]),
        ("sol", [rest, rest, rest, 1.0, rest]),
        ("tibant", [rest, rest, rest, rest, 1.0]),
        ("add", [0.77, rest, rest, rest, 1.0]),
        ("gra", [1.0, rest, rest, rest, 1.0]),
        ("tfl", [rest, 1.0, 0.92, 0.55, rest]),
    ];
    Weights::new(
        rows.iter().map(|r| r.0.to_string()).collect(),
        (1..=5).map(|j| format!("factor{j}")).collect(),
        rows.iter().map(|r| r.1.to_vec()).collect(),
    )
    .unwrap()
}

#[test]
fn the_papers_weights_give_the_papers_table1() {
    let mtus = gait2392::mtus();
    let anatomy = Anatomy::sartori2013();
    let weights = paper_weights();
    let labelling = label_factors(&weights, &anatomy, &mtus);
    // Factor j stands for XPj.
    for (j, m) in labelling.xps.iter().enumerate() {
        assert_eq!(m.factor, Some(j), "{m:?}");
    }
    let derived =
        MtuMapping::from_weights(&weights, &labelling, &anatomy, &mtus, MODULE_CUTOFF).unwrap();
    assert!(derived.ignored_channels.is_empty());
    let table1 = MtuMapping::sartori2013();
    assert_eq!(derived.mapping.modules.len(), table1.modules.len());
    for (ours, paper) in derived.mapping.modules.iter().zip(&table1.modules) {
        let renamed: Vec<String> = ours
            .primitives
            .iter()
            .map(|p| p.replace("factor", "XP"))
            .collect();
        assert_eq!(renamed, paper.primitives);
        let mut a: Vec<&str> = ours.mtus.iter().map(|m| m.mtu.as_str()).collect();
        let mut b: Vec<&str> = paper.mtus.iter().map(|m| m.mtu.as_str()).collect();
        a.sort_unstable();
        b.sort_unstable();
        assert_eq!(a, b, "{}", paper.name);
    }
    // The paper's MTUs without EMG came through anatomy; the others through their EMG.
    for (mtu, expected) in [
        ("glut_min1_r", "anatomy"),
        ("iliacus_r", "anatomy"),
        ("vas_int_r", "anatomy"),
        ("semiten_r", "emg"),
    ] {
        let module = derived.mapping.module_of(mtu).unwrap();
        let origin = &module.mtus.iter().find(|m| m.mtu == mtu).unwrap().origin;
        let kind = match origin {
            Origin::Emg { .. } => "emg",
            Origin::Anatomy { .. } => "anatomy",
            Origin::Table1 => "table1",
        };
        assert_eq!(kind, expected, "{mtu}");
    }
}

#[test]
fn mappings_round_trip_through_json_and_bad_ones_are_refused() {
    let mtus = gait2392::mtus();
    let anatomy = Anatomy::sartori2013();
    let weights = paper_weights();
    let derived = MtuMapping::from_weights(
        &weights,
        &label_factors(&weights, &anatomy, &mtus),
        &anatomy,
        &mtus,
        0.4,
    )
    .unwrap()
    .mapping;
    for mapping in [MtuMapping::sartori2013(), derived] {
        let json = serde_json::to_string_pretty(&mapping).unwrap();
        let back: MtuMapping = serde_json::from_str(&json).unwrap();
        assert_eq!(back, mapping);
    }
    let json = serde_json::to_value(MtuMapping::sartori2013()).unwrap();
    let mut twice = json.clone();
    let extra = twice["modules"][0]["mtus"][0].clone();
    twice["modules"][1]["mtus"]
        .as_array_mut()
        .unwrap()
        .push(extra);
    let err = serde_json::from_value::<MtuMapping>(twice)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("module 1") && err.contains("module 2"),
        "{err}"
    );
    let mut empty = json;
    empty["modules"][4]["primitives"] = serde_json::json!([]);
    assert!(serde_json::from_value::<MtuMapping>(empty).is_err());
    assert!(
        MtuMapping::from_weights(
            &weights,
            &label_factors(&weights, &anatomy, &mtus),
            &anatomy,
            &mtus,
            0.0
        )
        .is_err()
    );
}

#[test]
fn thirty_four_mtus_from_five_primitives() {
    let mtus = gait2392::mtus();
    let set = PrimitiveSet::new(
        (1..=5)
            .map(|k| {
                Primitive::gaussian(
                    format!("XP{k}"),
                    0.2 * k as f64,
                    20.0 * k as f64 - 10.0,
                    6.0,
                    0.0,
                )
            })
            .collect(),
    )
    .unwrap();
    let mut drive = XpDrive::new(set.clone(), &MtuMapping::sartori2013(), &mtus).unwrap();
    let mut e = vec![f64::NAN; 34];
    let duration = 0.64;
    let phase = 0.37;
    drive
        .excitations_at(phase * duration, duration, &mut e)
        .unwrap();
    let mut xp = [0.0; 5];
    set.evaluate(StancePhase::from_percent(100.0 * phase).unwrap(), &mut xp);
    let of = |name: &str| e[mtus.require(name).unwrap()];
    assert!((of("semimem") - xp[0]).abs() < 1e-12);
    assert!((of("psoas") - xp[1]).abs() < 1e-12);
    assert!((of("gmin2") - xp[2]).abs() < 1e-12);
    assert!((of("pertert") - xp[3]).abs() < 1e-12);
    assert!((of("tibant") - xp[4]).abs() < 1e-12);
    assert!((of("addmag2") - (xp[0] + xp[4]) / 2.0).abs() < 1e-12);
    assert!((of("tfl") - (xp[1] + xp[2] + xp[3]) / 3.0).abs() < 1e-12);
    assert!(e.iter().all(|v| (0.0..=1.0).contains(v)));
    assert!(drive.excitations_at(0.7, duration, &mut e).is_err());
    assert!(drive.excitations_at(0.1, duration, &mut e[..10]).is_err());
}

/// The serde feature checks what it reads as the constructors do: a set with a name twice, a
/// fit with a negative width.
#[test]
fn primitive_sets_and_fit_settings_are_checked_when_read() {
    let set = impulso_primitives::PrimitiveSet::new(vec![
        impulso_primitives::Primitive::gaussian("XP1", 0.5, 10.0, 8.0, 0.0),
        impulso_primitives::Primitive::gaussian("XP2", 0.7, 45.0, 9.0, 0.0),
    ])
    .unwrap();
    let mut json = serde_json::to_value(&set).unwrap();
    assert_eq!(
        serde_json::from_value::<impulso_primitives::PrimitiveSet>(json.clone()).unwrap(),
        set
    );
    json["primitives"][1]["name"] = "XP1".into();
    let err = serde_json::from_value::<impulso_primitives::PrimitiveSet>(json)
        .unwrap_err()
        .to_string();
    assert!(err.contains("unique"), "{err}");
    let mut fit = serde_json::to_value(impulso_primitives::FitSettings::default()).unwrap();
    fit["min_width"] = (-1.0).into();
    let err = serde_json::from_value::<impulso_primitives::FitSettings>(fit)
        .unwrap_err()
        .to_string();
    assert!(err.contains("min_width"), "{err}");
}
