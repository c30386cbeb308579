//! Geometry personalisation (issue 20): path scales as calibration coordinates, against the
//! model run on the subject whose B-splines were scaled.

use impulso_anneal::Objective;
use impulso_calibration::{
    Caching, Calibration, CalibrationObjective, CalibrationSettings, Layout, ModelTrial,
    ObjectiveSettings, Parallelism, ParameterSet, ParameterSpec, Quantity, Range, TrialScore,
};
use impulso_core::TimeSeries;
use impulso_model::{PreparedTrial, Subject, TendonModel, TrialGeometry};

use crate::common::{calibration_trials, dofs, subject, trial, true_subject};

fn personalised_layout(start: &Subject) -> Layout {
    Layout::resolve(&ParameterSet::personalised(), start, &dofs()).unwrap()
}

fn path_coordinate(layout: &Layout, mtu: &str) -> usize {
    let label = format!("path_scale[{mtu}]");
    layout
        .coordinates()
        .iter()
        .position(|c| c.label == label)
        .unwrap()
}

/// The point of `layout` with soleus's path scaled by 1.15 and the gastrocnemius's by 0.85.
fn scaled_point(layout: &Layout) -> Vec<f64> {
    let mut x = layout.start();
    x[path_coordinate(layout, "soleus_r")] = 1.15;
    x[path_coordinate(layout, "med_gas_r")] = 0.85;
    x
}

fn calibration(layout: &Layout, trials: Vec<(ModelTrial, TrialScore)>) -> Calibration<ModelTrial> {
    Calibration::new(layout.clone(), trials, CalibrationSettings::recommended()).unwrap()
}

/// What the calibration predicts at a path scale (the unscaled geometry, `l_opt / k`,
/// `l_ts / k`, moment arms times `k`) is what the model gives for the subject it writes, whose
/// B-splines are scaled: the length-scale invariance the cache relies on, on elastic tendons.
#[test]
fn moments_at_a_path_scale_are_the_models_on_the_scaled_splines() {
    let start = subject(TendonModel::ElasticEquilibrium);
    let recorded = trial(&true_subject(&start));
    let layout = personalised_layout(&start);
    assert_eq!(layout.len(), 6 * 5 + 5);
    let x = scaled_point(&layout);
    let trials = calibration_trials(&start, &recorded, ObjectiveSettings::default());
    let predicted = calibration(&layout, trials).moments(&x).unwrap();

    let scaled = layout.calibrated_subject(&x, &start).unwrap();
    let listed: Vec<(&str, f64)> = scaled
        .path_scales
        .iter()
        .map(|p| (p.mtu.as_str(), p.scale))
        .collect();
    assert_eq!(listed, [("soleus_r", 1.15), ("med_gas_r", 0.85)]);
    // Through the subject file and back: the same subject, geometry included.
    let reread = Subject::from_json(&scaled.to_json().unwrap()).unwrap();
    assert_eq!(reread.path_scales, scaled.path_scales);
    let sartori = Layout::resolve(&ParameterSet::sartori2013(), &reread, &dofs()).unwrap();
    let trials = calibration_trials(&reread, &recorded, ObjectiveSettings::default());
    let direct = calibration(&sartori, trials)
        .moments(&sartori.start())
        .unwrap();
    let mut worst = 0.0f64;
    for (a, b) in predicted.iter().flatten().zip(direct.iter().flatten()) {
        let scale = b.iter().fold(1.0f64, |s, v| s.max(v.abs()));
        for (p, q) in a.iter().zip(b) {
            worst = worst.max((p - q).abs() / scale);
        }
    }
    println!("largest difference: {worst:.2e} of the largest moment");
    assert!(worst < 1e-9, "{worst}");

    // The geometry itself: lengths and moment arms k times the model's.
    let angles = recorded.angles.slice(0, 50);
    let own = TrialGeometry::from_angles(&start, &angles).unwrap();
    let personal = TrialGeometry::from_angles(&scaled, &angles).unwrap();
    for (p, &(m, _)) in own.pairs().iter().enumerate() {
        let k = scaled.path_scale(m);
        for (a, b) in own.moment_arm(p).iter().zip(personal.moment_arm(p)) {
            assert!((k * a - b).abs() <= 1e-12 * a.abs().max(1e-3), "{a} {b}");
        }
        for (a, b) in own.mtu_length(m).iter().zip(personal.mtu_length(m)) {
            assert!((k * a - b).abs() <= 1e-12 * a.abs(), "{a} {b}");
        }
    }
}

/// At the model's own geometry the penalty is 0 and the objective is SPEC §9's, bit for bit;
/// away from it the penalty is `w Σ (k − 1)²`, part of the value.
#[test]
fn the_penalty_is_zero_at_the_models_geometry_and_part_of_the_objective() {
    let start = subject(TendonModel::Rigid);
    let recorded = trial(&true_subject(&start));
    let layout = personalised_layout(&start);
    let paper = Layout::resolve(&ParameterSet::sartori2013(), &start, &dofs()).unwrap();
    let trials = || calibration_trials(&start, &recorded, ObjectiveSettings::default());
    assert_eq!(
        layout.geometry_penalty(&layout.values(&layout.start())),
        0.0
    );
    let with = calibration(&layout, trials())
        .evaluate(&layout.start())
        .unwrap();
    let without = calibration(&paper, trials())
        .evaluate(&paper.start())
        .unwrap();
    assert_eq!(with.to_bits(), without.to_bits());

    let x = scaled_point(&layout);
    let penalty = layout.geometry_penalty(&layout.values(&x));
    assert!((penalty - 10.0 * (0.15f64.powi(2) + 0.15f64.powi(2))).abs() < 1e-12);
    // The same moments without the penalty: switch it off.
    let mut set = ParameterSet::personalised();
    set.parameters.last_mut().unwrap().regularisation = Some(0.0);
    let unpenalised = Layout::resolve(&set, &start, &dofs()).unwrap();
    let a = calibration(&layout, trials()).evaluate(&x).unwrap();
    let b = calibration(&unpenalised, trials()).evaluate(&x).unwrap();
    assert!((a - b - penalty).abs() < 1e-12 * a, "{a} {b} {penalty}");
}

/// A path-scale move re-simulates its MTU only (on every trial), a strength move nothing, and
/// along such moves the cached objective equals a fresh evaluation bit for bit.
#[test]
fn a_path_scale_move_simulates_its_mtu_only_and_the_cache_stays_exact() {
    let start = subject(TendonModel::ElasticEquilibrium);
    let recorded = trial(&true_subject(&start));
    let layout = personalised_layout(&start);
    let objective = |caching| {
        let trials = calibration_trials(&start, &recorded, ObjectiveSettings::default());
        CalibrationObjective::new(layout.clone(), trials, caching, Parallelism::Serial).unwrap()
    };
    let (mut cached, mut fresh) = (objective(Caching::PerMtu), objective(Caching::Off));
    let mut x = layout.start();
    cached.evaluate(&x, None);
    cached.accepted(&x, None);
    let strength = layout
        .coordinates()
        .iter()
        .position(|c| c.quantity == Quantity::Strength)
        .unwrap();
    let moves = [
        (path_coordinate(&layout, "soleus_r"), 1.12),
        (strength, 1.4),
        (path_coordinate(&layout, "med_gas_r"), 0.9),
        (path_coordinate(&layout, "soleus_r"), 0.95),
    ];
    for (i, v) in moves {
        let before = cached.simulations();
        x[i] = v;
        let a = cached.evaluate(&x, Some(i));
        let expected = if i == strength { 0 } else { 3 };
        assert_eq!(cached.simulations() - before, expected, "move of {i}");
        assert_eq!(a.to_bits(), fresh.evaluate(&x, Some(i)).to_bits());
        cached.accepted(&x, Some(i));
    }
}

#[test]
fn personalisation_errors_name_what_is_wrong() {
    let start = subject(TendonModel::Rigid);
    let with = |range: Range, regularisation: Option<f64>| {
        let mut spec = ParameterSpec::new(
            Quantity::PathScale,
            impulso_calibration::Assignment::PerMtu,
            range,
        );
        spec.regularisation = regularisation;
        Layout::resolve(
            &ParameterSet {
                parameters: vec![spec],
            },
            &start,
            &dofs(),
        )
        .map(|_| ())
        .unwrap_err()
        .to_string()
    };
    let e = with(Range::Absolute([1.05, 1.2]), None);
    assert!(e.contains("excludes the model's own geometry"), "{e}");
    let e = with(Range::Relative([0.9, 1.1]), None);
    assert!(e.contains("absolute range holding 1"), "{e}");
    let e = with(Range::Absolute([0.2, 1.2]), None);
    assert!(e.contains("must lie inside"), "{e}");
    let e = with(Range::Absolute([0.9, 1.1]), Some(-1.0));
    assert!(e.contains("regularisation -1"), "{e}");
    let mut c1 = ParameterSet::sartori2013();
    c1.parameters[0].regularisation = Some(1.0);
    let e = Layout::resolve(&c1, &start, &dofs())
        .unwrap_err()
        .to_string();
    assert!(e.contains("path_scale entries only"), "{e}");

    // Without kinematics (prescribed geometry) a path scale cannot act.
    let mut prescribed = start.clone();
    prescribed.kinematics = None;
    let e = Layout::resolve(&ParameterSet::personalised(), &prescribed, &dofs())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("MTU 'soleus_r'") && e.contains("no kinematics"),
        "{e}"
    );
    let e = prescribed
        .set_path_scales(&[1.1, 1.0, 1.0, 1.0, 1.0])
        .unwrap_err();
    assert!(e.to_string().contains("soleus_r"), "{e}");

    // A subject with kinematics, a trial with prescribed lengths and moment arms.
    let recorded = trial(&true_subject(&start));
    let angles = recorded.angles.slice(0, 120);
    let own = TrialGeometry::from_angles(&start, &angles).unwrap();
    let names: Vec<String> = start.mtus.iter().map(|m| m.name.clone()).collect();
    let time = own.time().to_vec();
    let lengths = TimeSeries::new(
        time.clone(),
        names.clone(),
        (0..names.len())
            .map(|m| own.mtu_length(m).to_vec())
            .collect(),
    )
    .unwrap();
    let arms: Vec<(String, TimeSeries)> = (0..start.dofs.len())
        .map(|d| {
            let columns = (0..names.len())
                .map(|m| {
                    own.pairs()
                        .iter()
                        .position(|&p| p == (m, d))
                        .map_or(vec![0.0; time.len()], |p| own.moment_arm(p).to_vec())
                })
                .collect();
            let series = TimeSeries::new(time.clone(), names.clone(), columns).unwrap();
            (start.dofs[d].clone(), series)
        })
        .collect();
    let geometry = TrialGeometry::prescribed(&start, &lengths, &arms).unwrap();
    assert!(!geometry.from_subject_splines() && own.from_subject_splines());
    let emg = recorded.emg.clone().unwrap();
    let mapping = impulso_model::EmgMapping::by_name(&start, emg.names()).unwrap();
    let mut drive = impulso_model::EmgDrive::new(&start, emg, &mapping).unwrap();
    let prepared = std::sync::Arc::new(PreparedTrial::new(&start, geometry, &mut drive).unwrap());
    let model = std::sync::Arc::new(
        impulso_model::Model::for_trial(&start, &prepared, Default::default()).unwrap(),
    );
    let scored = 30..120;
    let trial = ModelTrial::new(
        "prescribed",
        &start,
        model,
        prepared,
        scored.clone(),
        &dofs(),
    )
    .unwrap();
    let moments = recorded.moments.clone().unwrap();
    let experimental: Vec<Vec<f64>> = dofs()
        .iter()
        .map(|d| moments.column(d).unwrap()[scored.clone()].to_vec())
        .collect();
    let score = TrialScore::new(
        "prescribed",
        &dofs(),
        experimental,
        ObjectiveSettings::default(),
    )
    .unwrap();
    let layout = personalised_layout(&start);
    let e = CalibrationObjective::new(
        layout,
        vec![(trial, score)],
        Caching::PerMtu,
        Parallelism::Serial,
    )
    .map(|_| ())
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("MTU 'soleus_r'") && e.contains("'prescribed' is prescribed"),
        "{e}"
    );

    // The model refuses prescribed geometry for a personalised subject, and bad path scales.
    let mut scaled = start.clone();
    scaled.set_path_scales(&[1.1, 1.0, 1.0, 1.0, 1.0]).unwrap();
    let e = TrialGeometry::prescribed(&scaled, &lengths, &arms)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("MTU 'soleus_r'") && e.contains("personalised"),
        "{e}"
    );
    let e = scaled
        .set_path_scales(&[2.5, 1.0, 1.0, 1.0, 1.0])
        .unwrap_err()
        .to_string();
    assert!(e.contains("path scale 2.5 must be in [0.5, 2]"), "{e}");
    let json = scaled
        .to_json()
        .unwrap()
        .replace("\"mtu\": \"soleus_r\"", "\"mtu\": \"nobody\"");
    let e = Subject::from_json(&json).unwrap_err().to_string();
    assert!(e.contains("path_scales") && e.contains("'nobody'"), "{e}");
}
