//! Fixture readers shared by the tests. The CEINMS subject files are read here for the few
//! values the tests need (the `impulso-ceinms` crate has the real reader).

#![allow(dead_code)]

use std::path::PathBuf;

use impulso_core::TimeSeries;
use impulso_model::{
    ActivationParameters, Curves, MtuParameters, Subject, SubjectMtu, TendonModel,
};

pub fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

pub fn read(path: PathBuf) -> TimeSeries {
    impulso_io::read_series(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

pub fn ceinms(path: &str) -> PathBuf {
    fixtures().join("ceinms-reference").join(path)
}

fn numbers(text: &str) -> Vec<f64> {
    text.split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect()
}

fn child<'a>(node: roxmltree::Node<'a, '_>, tag: &str) -> Option<&'a str> {
    node.children()
        .find(|n| n.has_tag_name(tag))
        .and_then(|n| n.text())
        .map(str::trim)
}

fn value(node: roxmltree::Node<'_, '_>, tag: &str) -> f64 {
    child(node, tag)
        .unwrap_or_else(|| panic!("no <{tag}>"))
        .parse()
        .unwrap()
}

/// CEINMS 0.9's `subject_3dof.xml` as a subject without kinematics (CEINMS reads lengths and
/// moment arms from files).
pub fn ceinms_subject(tendon: TendonModel) -> Subject {
    let text = std::fs::read_to_string(ceinms("inputs/subject_3dof.xml")).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let default = doc
        .descendants()
        .find(|n| n.has_tag_name("mtuDefault"))
        .unwrap();
    let damping = value(default, "damping");
    let mut curves = Curves::default();
    for c in default.children().filter(|n| n.has_tag_name("curve")) {
        let points = impulso_model::CurvePoints {
            x: numbers(child(c, "xPoints").unwrap()),
            y: numbers(child(c, "yPoints").unwrap()),
        };
        match child(c, "name").unwrap() {
            "activeForceLength" => curves.active_force_length = points,
            "passiveForceLength" => curves.passive_force_length = points,
            "forceVelocity" => curves.force_velocity = points,
            "tendonForceStrain" => curves.tendon_force_strain = points,
            other => panic!("unknown curve {other}"),
        }
    }
    let dofs: Vec<(String, Vec<String>)> = doc
        .descendants()
        .filter(|n| n.has_tag_name("dof"))
        .map(|d| {
            (
                child(d, "name").unwrap().to_string(),
                child(d, "mtuNameSet")
                    .unwrap()
                    .split_whitespace()
                    .map(String::from)
                    .collect(),
            )
        })
        .collect();
    let mtus = doc
        .descendants()
        .filter(|n| n.has_tag_name("mtu"))
        .map(|m| {
            let name = child(m, "name").unwrap().to_string();
            SubjectMtu {
                dofs: dofs
                    .iter()
                    .filter(|(_, set)| set.contains(&name))
                    .map(|(d, _)| d.clone())
                    .collect(),
                short_name: String::new(),
                parameters: MtuParameters::new(
                    name,
                    value(m, "maxIsometricForce"),
                    value(m, "optimalFibreLength"),
                    value(m, "tendonSlackLength"),
                    value(m, "pennationAngle"),
                )
                .with_max_contraction_velocity(value(m, "maxContractionVelocity"))
                .with_damping(damping)
                .with_strength(value(m, "strengthCoefficient"))
                .with_optimal_length_change(value(default, "percentageChange")),
                activation: ActivationParameters {
                    c1: value(m, "c1"),
                    c2: value(m, "c2"),
                    shape_factor: value(m, "shapeFactor"),
                },
            }
        })
        .collect();
    Subject {
        name: "gait2392generic".into(),
        dofs: dofs.iter().map(|(d, _)| d.clone()).collect(),
        mtus,
        strength_groups: Vec::new(),
        electromechanical_delay: value(default, "emDelay"),
        tendon,
        optimal_fiber_length_change: value(default, "percentageChange"),
        curves: curves.into(),
        kinematics: None,
        path_scales: Vec::new(),
    }
}

/// CEINMS 0.9's `excitationGenerator.xml` as an EMG mapping.
pub fn ceinms_mapping() -> impulso_model::EmgMapping {
    let text = std::fs::read_to_string(ceinms("inputs/excitationGenerator.xml")).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    impulso_model::EmgMapping {
        mtus: doc
            .descendants()
            .filter(|n| n.has_tag_name("excitation"))
            .filter_map(|e| {
                let channels: Vec<impulso_model::WeightedChannel> = e
                    .children()
                    .filter(|n| n.has_tag_name("input"))
                    .map(|i| impulso_model::WeightedChannel {
                        channel: i.text().unwrap().trim().to_string(),
                        weight: i.attribute("weight").unwrap().parse().unwrap(),
                    })
                    .collect();
                (!channels.is_empty()).then(|| impulso_model::MtuChannels {
                    mtu: e.attribute("id").unwrap().to_string(),
                    channels,
                })
            })
            .collect(),
    }
}

/// CEINMS's prescribed geometry of walk36 (first 10 s) for `subject`.
pub fn ceinms_geometry(subject: &Subject) -> impulso_model::TrialGeometry {
    let lengths = read(ceinms("inputs/lmt.sto"));
    let arms: Vec<(String, TimeSeries)> = subject
        .dofs
        .iter()
        .map(|d| (d.clone(), read(ceinms(&format!("inputs/ma_{d}.sto")))))
        .collect();
    impulso_model::TrialGeometry::prescribed(subject, &lengths, &arms).unwrap()
}

/// The largest relative difference where `|reference| > floor`, asserting every value within
/// `rel·|ref| + abs`.
pub fn compare(what: &str, ours: &[f64], reference: &[f64], rel: f64, abs: f64, floor: f64) -> f64 {
    assert_eq!(ours.len(), reference.len(), "{what}");
    let mut worst: f64 = 0.0;
    for (i, (o, r)) in ours.iter().zip(reference).enumerate() {
        assert!(
            (o - r).abs() <= rel * r.abs() + abs,
            "{what} frame {i}: ours {o}, reference {r}"
        );
        if r.abs() > floor {
            worst = worst.max((o - r).abs() / r.abs());
        }
    }
    worst
}

/// A small subject with analytic kinematics: soleus and tibialis anterior (ankle), medial
/// gastrocnemius (ankle and knee), vastus lateralis (knee), gait2392's parameters.
pub fn synthetic_subject(tendon: TendonModel) -> Subject {
    use impulso_kinematics::{Axis, EndCondition, MtuKinematics, NamedSpline, TensorSpline};
    let ankle = Axis::new(-1.0, 0.8, 8).unwrap();
    let knee = Axis::new(-2.1, 0.2, 10).unwrap();
    let one = |l0: f64, slope: f64, axis: Axis| {
        let v: Vec<f64> = axis.nodes().iter().map(|q| l0 + slope * q).collect();
        TensorSpline::interpolate(vec![axis], &v, EndCondition::NotAKnot)
            .unwrap()
            .into()
    };
    let mut gas = Vec::new();
    for qk in knee.nodes() {
        for qa in ankle.nodes() {
            gas.push(0.45 + 0.045 * qa + 0.02 * qk + 0.003 * (qa * qk).sin());
        }
    }
    let gas = TensorSpline::interpolate(vec![ankle, knee], &gas, EndCondition::NotAKnot).unwrap();
    let named = |mtu: &str, dofs: &[&str], spline| NamedSpline {
        mtu: mtu.into(),
        dofs: dofs.iter().map(|d| d.to_string()).collect(),
        spline,
    };
    let kinematics = MtuKinematics::from_named(
        vec![
            named("soleus_r", &["ankle_angle_r"], one(0.31, 0.04, ankle)),
            named("tib_ant_r", &["ankle_angle_r"], one(0.30, -0.03, ankle)),
            named("med_gas_r", &["ankle_angle_r", "knee_angle_r"], gas.into()),
            named("vas_lat_r", &["knee_angle_r"], one(0.25, -0.04, knee)),
        ],
        "synthetic",
    )
    .unwrap();
    let mtu = |name: &str, short: &str, dofs: &[&str], p: [f64; 4]| SubjectMtu {
        short_name: short.into(),
        ..SubjectMtu::new(
            name,
            dofs.iter().map(|d| d.to_string()).collect(),
            p[0],
            p[1],
            p[2],
            p[3],
        )
    };
    Subject {
        name: "synthetic".into(),
        dofs: vec!["knee_angle_r".into(), "ankle_angle_r".into()],
        mtus: vec![
            mtu(
                "soleus_r",
                "sol",
                &["ankle_angle_r"],
                [3549.0, 0.05, 0.25, 0.4363],
            ),
            mtu(
                "tib_ant_r",
                "tibant",
                &["ankle_angle_r"],
                [905.0, 0.098, 0.223, 0.0873],
            ),
            mtu(
                "med_gas_r",
                "gasmed",
                &["knee_angle_r", "ankle_angle_r"],
                [1113.0, 0.06, 0.39, 0.2967],
            ),
            mtu(
                "vas_lat_r",
                "vaslat",
                &["knee_angle_r"],
                [1871.0, 0.084, 0.157, 0.0524],
            ),
        ],
        strength_groups: impulso_model::gait2392_strength_groups(|n| {
            ["soleus_r", "tib_ant_r", "med_gas_r", "vas_lat_r"].contains(&n)
        }),
        electromechanical_delay: 0.01,
        tendon,
        optimal_fiber_length_change: 0.15,
        curves: Curves::default().into(),
        kinematics: Some(kinematics),
        path_scales: Vec::new(),
    }
}

/// walk36's joint angles (radians), its EMG and its stances.
pub fn walk36() -> impulso_core::Trial {
    let files = impulso_io::TrialFiles::ceinms_rt(fixtures().join("ceinmsrt-lowerlimb/walk36"));
    impulso_io::load_trial("walk36", &files, &impulso_core::StanceDetector::default()).unwrap()
}
