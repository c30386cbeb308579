//! Invariants, for random parameters and excitations: every output finite, activations in
//! [0, 1], moments = Σ r F, stepping = batch, subject files round-trip.

use impulso_core::TimeSeries;
use impulso_model::{
    ActivationParameters, EmgDrive, EmgMapping, Model, ModelOptions, PreparedTrial, Quantity,
    Subject, TendonModel, TrialGeometry,
};
use proptest::prelude::*;

use crate::common::synthetic_subject;

fn subject_strategy() -> impl Strategy<Value = Subject> {
    (
        prop::bool::ANY,
        prop::collection::vec(
            (
                -0.95..-0.05f64,
                -0.95..-0.05f64,
                -2.999..0.0f64,
                0.95..1.05f64,
                0.975..1.025f64,
                0.5..2.0f64,
            ),
            4,
        ),
    )
        .prop_map(|(rigid, params)| {
            let tendon = if rigid {
                TendonModel::Rigid
            } else {
                TendonModel::ElasticEquilibrium
            };
            let mut s = synthetic_subject(tendon);
            s.strength_groups.clear();
            for (m, (c1, c2, a, lts, lopt, strength)) in s.mtus.iter_mut().zip(params) {
                m.activation = ActivationParameters {
                    c1,
                    c2,
                    shape_factor: a,
                };
                m.tendon_slack_length *= lts;
                m.optimal_fiber_length *= lopt;
                m.strength = strength;
            }
            s
        })
}

fn trial(subject: &Subject, excitation: &[f64]) -> PreparedTrial {
    let n = excitation.len();
    let time: Vec<f64> = (0..n).map(|i| i as f64 / 100.0).collect();
    let ankle = time.iter().map(|t| 0.4 * (5.0 * t).sin()).collect();
    let knee = time.iter().map(|t| -0.8 + 0.6 * (4.0 * t).cos()).collect();
    let angles = TimeSeries::new(
        time.clone(),
        vec!["ankle_angle_r".into(), "knee_angle_r".into()],
        vec![ankle, knee],
    )
    .unwrap();
    let geometry = TrialGeometry::from_angles(subject, &angles).unwrap();
    let names: Vec<String> = subject.mtus.iter().map(|m| m.name.clone()).collect();
    let columns = (0..names.len())
        .map(|m| {
            excitation
                .iter()
                .map(|e| (e * (1.0 + 0.2 * m as f64)).min(1.2))
                .collect()
        })
        .collect();
    let emg = TimeSeries::new(time, names.clone(), columns).unwrap();
    let mapping = EmgMapping::by_name(subject, &names).unwrap();
    let mut drive = EmgDrive::new(subject, emg, &mapping).unwrap();
    PreparedTrial::new(subject, geometry, &mut drive).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn outputs_are_finite_and_step_equals_batch(
        subject in subject_strategy(),
        excitation in prop::collection::vec(0.0..1.0f64, 20..60),
    ) {
        let trial = trial(&subject, &excitation);
        let mut model = Model::for_trial(&subject, &trial, ModelOptions::default()).unwrap();
        let out = model.simulate(&trial).unwrap();
        for q in Quantity::ALL {
            for m in 0..subject.mtus.len() {
                prop_assert!(out.mtu(q, m).iter().all(|v| v.is_finite()), "{q:?}");
            }
        }
        for m in 0..subject.mtus.len() {
            prop_assert!(out.mtu(Quantity::Activation, m).iter().all(|a| (0.0..=1.0).contains(a)));
            if subject.tendon == TendonModel::Rigid {
                prop_assert!(out.mtu(Quantity::TendonStrain, m).iter().all(|&s| s == 0.0));
            }
        }
        let pairs = trial.geometry().pairs().to_vec();
        for k in 0..trial.len() {
            for d in 0..subject.dofs.len() {
                let sum: f64 = pairs.iter().enumerate().filter(|(_, p)| p.1 == d)
                    .map(|(p, &(m, _))| trial.geometry().moment_arm(p)[k] * out.mtu(Quantity::Force, m)[k])
                    .sum();
                prop_assert!((sum - out.moment(d)[k]).abs() <= 1e-9 * sum.abs().max(1.0));
            }
        }
        for j in 0..trial.delay().samples() {
            model.preload(&trial.pre_roll_frame(j)).unwrap();
        }
        let n = subject.mtus.len();
        let mut e = vec![0.0; n];
        let angles: Vec<[f64; 2]> = {
            let t: Vec<f64> = trial.time().to_vec();
            t.iter().map(|t| [0.4 * (5.0 * t).sin(), -0.8 + 0.6 * (4.0 * t).cos()]).collect()
        };
        // The model's angle order is the kinematics' (gait2392 order: knee before ankle).
        prop_assert_eq!(model.angle_dofs(), ["knee_angle_r", "ankle_angle_r"]);
        for (k, q) in angles.iter().enumerate() {
            for (m, x) in e.iter_mut().enumerate() {
                *x = trial.excitation(m)[k];
            }
            let frame = model.step(&[q[1], q[0]], &e).unwrap();
            for m in 0..n {
                prop_assert_eq!(frame.forces()[m], out.mtu(Quantity::Force, m)[k]);
            }
            prop_assert_eq!(frame.moments(), [out.moment(0)[k], out.moment(1)[k]]);
        }
    }

    #[test]
    fn subject_files_round_trip(subject in subject_strategy()) {
        let text = subject.to_json().unwrap();
        let back = Subject::from_json(&text).unwrap();
        prop_assert_eq!(&back.mtus, &subject.mtus);
        prop_assert_eq!(back.to_json().unwrap(), text);
    }
}
