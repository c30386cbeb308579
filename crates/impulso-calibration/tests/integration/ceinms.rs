//! CEINMS 0.9's `minimizeTorqueError` on the CEINMS reference case (walk36, first 10 s, 34
//! gait2392 MTUs with generic parameters, 3 DOFs, lengths and moment arms from OpenSim, 9 EMG
//! channels driving 11 MTUs): the objective at the uncalibrated start must be the one CEINMS
//! itself printed (`shared/PEERS.md`: 117.8 stiff, 101.2 equilibrium-elastic).
//!
//! The few CEINMS XML values needed are read here with roxmltree (the `impulso-ceinms` crate
//! has the full readers).

use std::path::PathBuf;
use std::sync::Arc;

use impulso_calibration::{
    Calibration, CalibrationSettings, Layout, ModelTrial, ObjectiveKind, ObjectiveSettings,
    ParameterSet, TrialScore,
};
use impulso_core::TimeSeries;
use impulso_hill::TendonModel;
use impulso_model::{
    ActivationParameters, Curves, EmgDrive, EmgMapping, Model, ModelOptions, MtuChannels,
    MtuParameters, PreparedTrial, Subject, SubjectMtu, TrialGeometry, WeightedChannel,
};

fn path(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/ceinms-reference/inputs")
        .join(file)
}

fn series(file: &str) -> TimeSeries {
    impulso_io::read_series(path(file)).unwrap()
}

fn xml(file: &str) -> String {
    std::fs::read_to_string(path(file)).unwrap()
}

/// The text of `node`'s child `tag`.
fn field<'a>(node: roxmltree::Node<'a, '_>, tag: &str) -> &'a str {
    node.children()
        .find(|n| n.has_tag_name(tag))
        .and_then(|n| n.text())
        .map(str::trim)
        .unwrap_or_else(|| panic!("<{tag}> missing"))
}

fn subject(tendon: TendonModel) -> Subject {
    let text = xml("subject_3dof.xml");
    let doc = roxmltree::Document::parse(&text).unwrap();
    let dofs: Vec<(String, Vec<String>)> = doc
        .descendants()
        .filter(|n| n.has_tag_name("dof"))
        .map(|d| {
            let mtus = field(d, "mtuNameSet")
                .split_whitespace()
                .map(String::from)
                .collect();
            (field(d, "name").to_string(), mtus)
        })
        .collect();
    let number = |n: roxmltree::Node<'_, '_>, tag: &str| field(n, tag).parse::<f64>().unwrap();
    let defaults = doc
        .descendants()
        .find(|n| n.has_tag_name("mtuDefault"))
        .unwrap();
    let mtus = doc
        .descendants()
        .filter(|n| n.has_tag_name("mtu"))
        .map(|m| {
            let name = field(m, "name").to_string();
            SubjectMtu {
                dofs: dofs
                    .iter()
                    .filter(|(_, s)| s.contains(&name))
                    .map(|(d, _)| d.clone())
                    .collect(),
                short_name: String::new(),
                parameters: MtuParameters::new(
                    name,
                    number(m, "maxIsometricForce"),
                    number(m, "optimalFibreLength"),
                    number(m, "tendonSlackLength"),
                    number(m, "pennationAngle"),
                )
                .with_max_contraction_velocity(number(m, "maxContractionVelocity"))
                .with_damping(number(defaults, "damping"))
                .with_strength(number(m, "strengthCoefficient"))
                .with_optimal_length_change(number(defaults, "percentageChange")),
                activation: ActivationParameters {
                    c1: number(m, "c1"),
                    c2: number(m, "c2"),
                    shape_factor: number(m, "shapeFactor"),
                },
            }
        })
        .collect();
    Subject {
        name: "CEINMS reference, walk36".into(),
        dofs: dofs.iter().map(|(d, _)| d.clone()).collect(),
        mtus,
        strength_groups: Vec::new(),
        electromechanical_delay: number(defaults, "emDelay"),
        tendon,
        optimal_fiber_length_change: number(defaults, "percentageChange"),
        curves: Curves::default().into(),
        kinematics: None,
        path_scales: Vec::new(),
    }
}

fn mapping() -> EmgMapping {
    let text = xml("excitationGenerator.xml");
    let doc = roxmltree::Document::parse(&text).unwrap();
    let mtus = doc
        .descendants()
        .filter(|n| n.has_tag_name("excitation"))
        .map(|e| MtuChannels {
            mtu: e.attribute("id").unwrap().into(),
            channels: e
                .children()
                .filter(|i| i.has_tag_name("input"))
                .map(|i| WeightedChannel {
                    channel: i.text().unwrap().trim().into(),
                    weight: i.attribute("weight").unwrap().parse().unwrap(),
                })
                .collect(),
        })
        .filter(|m| !m.channels.is_empty())
        .collect();
    EmgMapping { mtus }
}

/// The CEINMS objective at the uncalibrated subject.
fn objective_at_start(tendon: TendonModel, options: ModelOptions) -> f64 {
    let subject = subject(tendon);
    let dofs = subject.dofs.clone();
    let arms: Vec<(String, TimeSeries)> = dofs
        .iter()
        .map(|d| (d.clone(), series(&format!("ma_{d}.sto"))))
        .collect();
    let geometry = TrialGeometry::prescribed(&subject, &series("lmt.sto"), &arms).unwrap();
    let mut drive = EmgDrive::new(&subject, series("emg.sto"), &mapping()).unwrap();
    let prepared = Arc::new(PreparedTrial::new(&subject, geometry, &mut drive).unwrap());
    let model = Arc::new(Model::for_trial(&subject, &prepared, options).unwrap());
    let frames = prepared.len();
    let trial = ModelTrial::new("walk36", &subject, model, prepared, 0..frames, &dofs).unwrap();
    let id = series("id.sto");
    let experimental = dofs
        .iter()
        .map(|d| id.column(&format!("{d}_moment")).unwrap().to_vec())
        .collect();
    let objective = ObjectiveSettings {
        kind: ObjectiveKind::Ceinms,
        penalty_weight: 1.0,
    };
    let score = TrialScore::new("walk36", &dofs, experimental, objective).unwrap();
    let layout = Layout::resolve(
        &ParameterSet::sartori2013().without(impulso_calibration::Quantity::Strength),
        &subject,
        &dofs,
    )
    .unwrap();
    let mut settings = CalibrationSettings::recommended();
    settings.objective = objective;
    let mut c = Calibration::new(layout.clone(), vec![(trial, score)], settings).unwrap();
    c.evaluate(&layout.start()).unwrap()
}

#[test]
fn ceinms_objective_at_the_start_is_ceinms_own() {
    let stiff = objective_at_start(
        TendonModel::Rigid,
        ModelOptions::ceinms_offline(TendonModel::Rigid),
    );
    let elastic = objective_at_start(
        TendonModel::ElasticEquilibrium,
        ModelOptions::ceinms_offline(TendonModel::ElasticEquilibrium),
    );
    println!(
        "CEINMS objective at the start: stiff {stiff:.4} (CEINMS 117.8), elastic {elastic:.4} (CEINMS 101.2)"
    );
    // PEERS.md prints CEINMS's values to 4 significant digits.
    assert!((stiff - 117.8).abs() < 0.05, "stiff {stiff}");
    assert!((elastic - 101.2).abs() < 0.05, "elastic {elastic}");
}
