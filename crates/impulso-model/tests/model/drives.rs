//! The drives and the trial preparation: EMG sample for sample or resampled, passive MTUs,
//! the delay and the rate, primitives over the stances of walk36.

use impulso_core::{Stance, TimeSeries};
use impulso_model::{
    EmgDrive, EmgMapping, EmgMappingProblem, ExcitationDrive, Model, ModelError, ModelOptions,
    MtuChannels, OutsideStance, PreparedTrial, Quantity, TendonModel, TrialGeometry,
    WeightedChannel, XpStanceDrive,
};
use impulso_primitives::{MtuMapping, Primitive, PrimitiveSet};

use crate::common::{synthetic_subject, walk36};

fn angles(seconds: f64, rate: f64) -> TimeSeries {
    let n = (seconds * rate) as usize;
    let time: Vec<f64> = (0..n).map(|i| 0.5 + i as f64 / rate).collect();
    let ankle = time.iter().map(|t| 0.3 * (2.0 * t).sin()).collect();
    let knee = time.iter().map(|t| -0.6 + 0.5 * (3.0 * t).cos()).collect();
    TimeSeries::new(
        time,
        vec!["ankle_angle_r".into(), "knee_angle_r".into()],
        vec![ankle, knee],
    )
    .unwrap()
}

fn envelope(t: f64) -> f64 {
    0.3 + 0.25 * (4.0 * t).sin()
}

/// The soleus [`envelope`], `n` samples at `rate` Hz from t = 0.
fn soleus_envelope(n: usize, rate: f64) -> TimeSeries {
    let time: Vec<f64> = (0..n).map(|i| i as f64 / rate).collect();
    let e = time.iter().map(|&t| envelope(t)).collect();
    TimeSeries::new(time, vec!["soleus_r".into()], vec![e]).unwrap()
}

/// `emg` driving the MTUs its channels are named after, prepared over `geometry`.
fn prepared_by_name(
    subject: &impulso_model::Subject,
    geometry: TrialGeometry,
    emg: TimeSeries,
) -> PreparedTrial {
    let mapping = EmgMapping::by_name(subject, emg.names()).unwrap();
    let mut drive = EmgDrive::new(subject, emg, &mapping).unwrap();
    PreparedTrial::new(subject, geometry, &mut drive).unwrap()
}

#[test]
fn emg_on_another_grid_is_resampled_and_said_so() {
    let subject = synthetic_subject(TendonModel::Rigid);
    let geometry = TrialGeometry::from_angles(&subject, &angles(2.0, 100.0)).unwrap();
    // 1 kHz envelopes starting before the kinematics, off the frames' grid.
    let time: Vec<f64> = (0..3000).map(|i| 0.0004 + i as f64 / 1000.0).collect();
    let emg = TimeSeries::new(
        time.clone(),
        vec!["soleus_r".into(), "vas_lat_r".into()],
        vec![time.iter().map(|&t| envelope(t)).collect(), vec![0.2; 3000]],
    )
    .unwrap();
    let mapping = EmgMapping::by_name(&subject, emg.names()).unwrap();
    assert_eq!(mapping.mtus.len(), 2);
    let mut drive = EmgDrive::new(&subject, emg, &mapping).unwrap();
    assert!(
        drive.describe().contains("2 of 4 MTUs"),
        "{}",
        drive.describe()
    );
    let trial = PreparedTrial::new(&subject, geometry, &mut drive).unwrap();
    assert!(
        trial.notes().iter().any(|n| n.contains("resampled")),
        "{:?}",
        trial.notes()
    );
    assert_eq!(trial.delay().samples(), 1);
    // The excitation is the envelope at the frame time; the pre-roll reaches 10 ms back.
    for (k, &t) in trial.time().iter().enumerate() {
        assert!(
            (trial.excitation(0)[k] - envelope(t)).abs() < 1e-6,
            "frame {k}"
        );
    }
    assert!((trial.pre_roll(0)[0] - envelope(0.49)).abs() < 1e-6);
    // MTUs without a channel: zero excitation, zero activation, passive force only.
    let model = Model::for_trial(&subject, &trial, ModelOptions::default()).unwrap();
    let out = model.simulate(&trial).unwrap();
    let tib = subject.mtu_index("tib_ant_r").unwrap();
    assert!(trial.excitation(tib).iter().all(|&e| e == 0.0));
    assert!(out.mtu(Quantity::Activation, tib).iter().all(|&a| a == 0.0));
    assert!(
        out.mtu(Quantity::Activation, 0)
            .iter()
            .skip(10)
            .all(|&a| a > 0.01)
    );
    // On the frames' grid, the samples themselves are taken.
    let geometry = TrialGeometry::from_angles(&subject, &angles(2.0, 100.0)).unwrap();
    let emg = soleus_envelope(3000, 1000.0);
    let trial = prepared_by_name(&subject, geometry, emg.clone());
    assert!(
        trial.notes()[0].contains("their samples"),
        "{:?}",
        trial.notes()
    );
    let k = 37;
    let j = emg
        .time()
        .iter()
        .position(|&t| (t - trial.time()[k]).abs() < 1e-9)
        .unwrap();
    assert_eq!(trial.excitation(0)[k], emg.column_at(0)[j]);
}

#[test]
fn mapping_errors_name_the_mtu_and_the_channel() {
    let subject = synthetic_subject(TendonModel::Rigid);
    let channels = ["soleus_r", "tib_ant_r"];
    let entry = |mtu: &str, channel: &str, weight: f64| MtuChannels {
        mtu: mtu.into(),
        channels: vec![WeightedChannel {
            channel: channel.into(),
            weight,
        }],
    };
    let check = |mapping: EmgMapping, needles: &[&str]| {
        let msg = mapping
            .resolve(&subject, &channels)
            .unwrap_err()
            .to_string();
        for n in needles {
            assert!(msg.contains(n), "'{n}' not in {msg}");
        }
    };
    check(
        EmgMapping {
            mtus: vec![entry("vas_int_r", "soleus_r", 1.0)],
        },
        &["unknown MTU 'vas_int_r'"],
    );
    check(
        EmgMapping {
            mtus: vec![entry("soleus_r", "sol", 1.0)],
        },
        &[
            "MTU 'soleus_r'",
            "unknown channel 'sol'",
            "soleus_r, tib_ant_r",
        ],
    );
    check(
        EmgMapping {
            mtus: vec![
                entry("sol", "soleus_r", 1.0),
                entry("soleus_r", "soleus_r", 1.0),
            ],
        },
        &["'soleus_r' is listed twice"],
    );
    check(
        EmgMapping {
            mtus: vec![entry("sol", "soleus_r", -1.0)],
        },
        &["weight -1"],
    );
    let err = EmgMapping {
        mtus: vec![entry("soleus_r", "sol", 1.0)],
    }
    .resolve(&subject, &channels)
    .unwrap_err();
    assert!(
        matches!(&err, ModelError::EmgMapping { mtu, problem: EmgMappingProblem::UnknownChannel { channel, .. } } if mtu == "soleus_r" && channel == "sol"),
        "{err:?}"
    );
    let resolved = EmgMapping {
        mtus: vec![entry("gasmed", "tib_ant_r", 0.5)],
    }
    .resolve(&subject, &channels)
    .unwrap();
    let mut out = [9.0; 4];
    resolved.apply(&[0.2, 0.8], &mut out).unwrap();
    assert_eq!(out, [0.0, 0.0, 0.4, 0.0]);
    assert!(resolved.apply(&[0.2], &mut out).is_err());
}

#[test]
fn the_delay_must_be_whole_samples_at_the_kinematics_rate() {
    let mut subject = synthetic_subject(TendonModel::Rigid);
    let emg = TimeSeries::new(
        vec![0.0, 10.0],
        vec!["soleus_r".into()],
        vec![vec![0.1, 0.1]],
    )
    .unwrap();
    let mapping = EmgMapping::by_name(&subject, emg.names()).unwrap();
    subject.electromechanical_delay = 0.015;
    let geometry = TrialGeometry::from_angles(&subject, &angles(1.0, 100.0)).unwrap();
    let mut drive = EmgDrive::new(&subject, emg.clone(), &mapping).unwrap();
    let msg = PreparedTrial::new(&subject, geometry, &mut drive)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("1.5 samples") && msg.contains("resample"),
        "{msg}"
    );
    // At 200 Hz it is 3 samples.
    let geometry = TrialGeometry::from_angles(&subject, &angles(1.0, 200.0)).unwrap();
    let trial = PreparedTrial::new(&subject, geometry, &mut drive).unwrap();
    assert_eq!(trial.delay().samples(), 3);
    assert_eq!(trial.pre_roll(0).len(), 3);
    // Frames that are not uniform are refused.
    let mut a = angles(1.0, 100.0);
    let mut time = a.time().to_vec();
    time[50] += 0.003;
    a = TimeSeries::new(time, a.names().to_vec(), a.columns().to_vec()).unwrap();
    let geometry = TrialGeometry::from_angles(&subject, &a).unwrap();
    let msg = PreparedTrial::new(&subject, geometry, &mut drive)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("not uniformly sampled"), "{msg}");
    assert!(Model::new(&subject, 100.0, ModelOptions::default()).is_err());
}

fn primitives() -> PrimitiveSet {
    PrimitiveSet::new(
        (1..=5)
            .map(|k| {
                Primitive::gaussian(format!("XP{k}"), 0.6, 5.0 + 20.0 * (k - 1) as f64, 9.0, 0.0)
            })
            .collect(),
    )
    .unwrap()
}

#[test]
fn primitives_are_stretched_to_each_stance_of_walk36() {
    let trial = walk36();
    assert!(trial.stances.len() > 40, "{}", trial.stances.len());
    let subject = synthetic_subject(TendonModel::ElasticEquilibrium);
    let geometry = TrialGeometry::from_angles(&subject, &trial.angles).unwrap();
    let table1 = MtuMapping::sartori2013();
    let run = |outside| {
        let mut drive = XpStanceDrive::new(
            &subject,
            primitives(),
            &table1,
            trial.stances.clone(),
            outside,
        )
        .unwrap();
        assert!(drive.describe().contains("stances"));
        let prepared = PreparedTrial::new(&subject, geometry.clone(), &mut drive).unwrap();
        let model = Model::for_trial(&subject, &prepared, ModelOptions::default()).unwrap();
        (model.simulate(&prepared).unwrap(), prepared)
    };
    let (held, prepared) = run(OutsideStance::Hold);
    let (zero, _) = run(OutsideStance::Zero);
    let sol = subject.mtu_index("soleus_r").unwrap(); // XP4: peak at 65 % of stance
    let time = prepared.time();
    for s in &trial.stances[..5] {
        let at = |percent: f64| {
            let t = s.start + percent / 100.0 * s.duration();
            time.partition_point(|&x| x < t)
        };
        // Inside stance both rules give the primitive at the stance phase.
        let k = at(65.0);
        let phase = 100.0 * (time[k] - s.start) / s.duration();
        let expected = 0.6 * (-(phase - 65.0).powi(2) / (2.0 * 81.0)).exp();
        assert!((prepared.excitation(sol)[k] - expected).abs() < 1e-9);
        assert_eq!(
            held.mtu(Quantity::Excitation, sol)[k],
            zero.mtu(Quantity::Excitation, sol)[k]
        );
        // Just before foot strike: held = this stance's 0 % value, zero = 0.
        let before = at(0.0) - 1;
        let start_value = 0.6 * (-(65.0_f64).powi(2) / 162.0).exp();
        assert!((held.mtu(Quantity::Excitation, sol)[before] - start_value).abs() < 1e-12);
        assert_eq!(zero.mtu(Quantity::Excitation, sol)[before], 0.0);
        // XP1 (semimem-like, 5 %) drives nothing here; tib_ant takes XP5 (85 %).
        let tib = subject.mtu_index("tib_ant_r").unwrap();
        let k = at(85.0);
        assert!(held.mtu(Quantity::Excitation, tib)[k] > 0.55);
    }
    // Outside stance the excitation is never zero when held (Gaussians are positive).
    let swing: Vec<usize> = (0..time.len())
        .filter(|&k| {
            !trial
                .stances
                .iter()
                .any(|s| time[k] >= s.start && time[k] <= s.end)
        })
        .collect();
    assert!(
        swing
            .iter()
            .all(|&k| held.mtu(Quantity::Excitation, sol)[k] > 0.0)
    );
    assert!(
        swing
            .iter()
            .all(|&k| zero.mtu(Quantity::Excitation, sol)[k] == 0.0)
    );
}

#[test]
fn xp_drive_needs_stances_and_every_mtu_in_a_module() {
    let subject = synthetic_subject(TendonModel::Rigid);
    let table1 = MtuMapping::sartori2013();
    let err = XpStanceDrive::new(&subject, primitives(), &table1, vec![], OutsideStance::Hold)
        .unwrap_err();
    assert!(err.to_string().contains("no stance"), "{err}");
    let mut partial = table1.clone();
    partial.modules.retain(|m| m.primitives != ["XP5"]);
    let stances = vec![Stance {
        start: 1.0,
        end: 1.6,
    }];
    let err = XpStanceDrive::new(
        &subject,
        primitives(),
        &partial,
        stances,
        OutsideStance::Hold,
    )
    .unwrap_err();
    assert!(err.to_string().contains("tib_ant_r"), "{err}");
}

#[test]
fn a_slice_keeps_the_delayed_inputs_of_its_frames() {
    let mut subject = synthetic_subject(TendonModel::Rigid);
    subject.electromechanical_delay = 0.03;
    let geometry = TrialGeometry::from_angles(&subject, &angles(2.0, 100.0)).unwrap();
    let trial = prepared_by_name(&subject, geometry, soleus_envelope(400, 100.0));
    let whole: Vec<f64> = trial.filter_input(0).collect();
    for start in [0, 1, 2, 50] {
        let part = trial.slice(start, 120).unwrap();
        assert_eq!(part.len(), 120 - start);
        let inputs: Vec<f64> = part.filter_input(0).collect();
        assert_eq!(inputs, whole[start..120]);
    }
    assert!(trial.slice(10, 10).is_err() && trial.slice(0, 1000).is_err());
}

#[test]
fn full_excitation_never_takes_the_activation_past_one() {
    // Fed 1, the recursion of the activation filter rounds to 1 + 1 ulp (found by proptest):
    // the activation it returns stays in [0, 1], so the MTU's range check never trips.
    let mut subject = synthetic_subject(TendonModel::ElasticEquilibrium);
    let gas = subject.mtu_index("med_gas_r").unwrap();
    subject.mtus[gas].activation = impulso_model::ActivationParameters {
        c1: -0.21629717353334985,
        c2: -0.139971372456678,
        shape_factor: 0.0,
    };
    let time: Vec<f64> = (0..20).map(|i| i as f64 / 100.0).collect();
    let e: Vec<f64> = (0..20).map(|i| if i < 2 { 1.0 } else { 0.0 }).collect();
    let emg = TimeSeries::new(time.clone(), vec!["med_gas_r".into()], vec![e]).unwrap();
    let angles = TimeSeries::new(
        time,
        vec!["ankle_angle_r".into(), "knee_angle_r".into()],
        vec![vec![0.1; 20], vec![-0.5; 20]],
    )
    .unwrap();
    let geometry = TrialGeometry::from_angles(&subject, &angles).unwrap();
    let trial = prepared_by_name(&subject, geometry, emg);
    let model = Model::for_trial(&subject, &trial, ModelOptions::default()).unwrap();
    let out = model.simulate(&trial).unwrap();
    assert!(
        out.mtu(Quantity::Activation, gas)
            .iter()
            .all(|a| (0.0..=1.0).contains(a))
    );
    assert_eq!(out.mtu(Quantity::Activation, gas)[2], 1.0);
}
