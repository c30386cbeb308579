//! Calibration on synthetic data made by the model from known parameters.

use impulso_anneal::{InitialSteps, Status};
use impulso_calibration::{
    Caching, Calibration, CalibrationSettings, Checkpoint, Layout, ModelTrial, ObjectiveSettings,
    Parallelism, ParameterSet, Quantity, QuantityValues, Result, RunControl, TrialModel,
    TrialScore, quantity_values,
};
use impulso_core::metrics::r_squared;
use impulso_model::{Model, ModelOptions, MtuTrace, TendonModel};
use proptest::prelude::*;

use crate::common::{
    TRUTH, calibration_trials, dofs, sartori2013_layout, stopped_at_first_report, subject, trial,
    true_subject,
};

fn settings(budget: u64) -> CalibrationSettings {
    let mut s = CalibrationSettings::recommended();
    s.anneal.max_evaluations = budget;
    s
}

/// From CEINMS's uncalibrated start (C1 = C2 = A = −0.5, strength 1, generic lengths), the
/// default parameter set (SPEC §9, 30 coordinates) finds moments indistinguishable from the
/// truth's, and the parameters the moments determine.
#[test]
fn calibration_recovers_moments_and_parameters() {
    let start = subject(TendonModel::Rigid);
    let truth = true_subject(&start);
    let recorded = trial(&truth);
    let trials = calibration_trials(&start, &recorded, ObjectiveSettings::default());
    let scores: Vec<TrialScore> = trials.iter().map(|(_, s)| s.clone()).collect();
    let layout = sartori2013_layout(&start);
    assert_eq!(layout.len(), 5 * 5 + 5);
    // A slow schedule (Corana's r_T = 0.85, N_S = 20; N_T = 5): the strength–shape-factor
    // valley is long and narrow, and the truth scores 0, so small differences matter here.
    let mut st = settings(250_000);
    st.anneal.temperature_reduction = 0.85;
    st.anneal.initial_temperature = 0.1;
    st.anneal.cycles_per_step_adjustment = 20;
    st.anneal.step_adjustments_per_temperature = 5;
    let mut calibration = Calibration::new(layout.clone(), trials, st).unwrap();
    let before = calibration.evaluate(&layout.start()).unwrap();
    let outcome = calibration.run(&mut RunControl::new()).unwrap();
    println!(
        "objective {before:.4} -> {:.6} in {} evaluations",
        outcome.best_value, outcome.evaluations
    );
    assert!(outcome.best_value < 0.002 * before);

    let moments = calibration.moments(&outcome.best).unwrap();
    for (k, (score, predicted)) in scores.iter().zip(&moments).enumerate() {
        for (d, (p, dof)) in predicted.iter().zip(dofs()).enumerate() {
            let r2 = r_squared(p, score.experimental(d)).unwrap();
            println!("window {k} {dof}: R² {r2:.5}");
            assert!(r2 > 0.99, "window {k} {dof}: R² {r2}");
        }
    }

    let found = layout.calibrated_subject(&outcome.best, &start).unwrap();
    for (m, (f, t)) in found.mtus.iter().zip(&truth.mtus).enumerate() {
        println!(
            "{:<10} strength {:.3} ({:.3})  A {:+.3} ({:+.3})  C1+C2 {:+.3} ({:+.3})  C1·C2 {:.3} ({:.3})  l_ts ×{:.4} (×{:.4})",
            f.name,
            f.strength,
            t.strength,
            f.activation.shape_factor,
            t.activation.shape_factor,
            f.activation.c1 + f.activation.c2,
            t.activation.c1 + t.activation.c2,
            f.activation.c1 * f.activation.c2,
            t.activation.c1 * t.activation.c2,
            f.tendon_slack_length / start.mtus[m].tendon_slack_length,
            TRUTH.slack_factor[m]
        );
        // What the moments determine (tolerances about 5–10 % of each range): the strength
        // (the force scale), the shape factor, and the filter only through its poles' sum
        // (C1 and C2 are interchangeable, and their product is weakly seen).
        assert!(
            (f.strength - t.strength).abs() < 0.12,
            "{} strength",
            f.name
        );
        let a = f.activation.shape_factor - t.activation.shape_factor;
        assert!(a.abs() < 0.5, "{} shape factor off by {a}", f.name);
        let sum = f.activation.c1 + f.activation.c2 - t.activation.c1 - t.activation.c2;
        assert!(sum.abs() < 0.2, "{} C1 + C2 off by {sum}", f.name);
        // The tendon slack length sets the fibre length (l_m ≈ l_mt − l_ts) strongly only when
        // the tendon is longer than the fibre; bifemsh's (0.089 m for a 0.173 m fibre) moves
        // its fibre by 2.6 % over its whole ±5 % range and is not identified.
        if t.tendon_slack_length > t.optimal_fiber_length {
            let slack = f.tendon_slack_length / t.tendon_slack_length;
            assert!(
                (slack - 1.0).abs() < 0.01,
                "{} slack length ×{slack}",
                f.name
            );
        }
    }
}

/// The elastic tendon's force is exactly proportional to the strength coefficient (it scales
/// fibre and tendon alike and cancels from the equilibrium): the fact that lets a strength
/// move re-simulate nothing.
#[test]
fn elastic_force_is_proportional_to_strength() {
    let start = subject(TendonModel::ElasticEquilibrium);
    let recorded = trial(&true_subject(&start));
    let trials = calibration_trials(&start, &recorded, ObjectiveSettings::default());
    let (t, _) = &trials[0];
    let model = Model::for_trial(&start, t.prepared(), ModelOptions::default()).unwrap();
    let (mut unit, mut strong) = (MtuTrace::default(), MtuTrace::default());
    for m in 0..start.mtus.len() {
        let mut hill = start.hill_parameters(m);
        hill.strength = 1.0;
        let activation = start.mtus[m].activation_parameters();
        model
            .simulate_mtu(t.prepared(), m, &hill, activation, &mut unit)
            .unwrap();
        hill.strength = 1.7;
        model
            .simulate_mtu(t.prepared(), m, &hill, activation, &mut strong)
            .unwrap();
        assert_eq!(unit.penalty, strong.penalty);
        for (k, (a, b)) in unit.force.iter().zip(&strong.force).enumerate() {
            assert!(
                (1.7 * a - b).abs() <= 1e-9 * b.abs().max(1.0),
                "MTU {m} frame {k}: {a} {b}"
            );
        }
        for (a, b) in unit.fiber_length.iter().zip(&strong.fiber_length) {
            assert!((a - b).abs() <= 1e-12, "MTU {m}: fibre lengths differ");
        }
    }
}

/// Caching, parallelism and chains change the speed, never the numbers; a run stopped,
/// saved as JSON and resumed ends exactly where an uninterrupted one does.
#[test]
fn caching_parallelism_and_resume_do_not_change_the_result() {
    let start = subject(TendonModel::ElasticEquilibrium);
    let recorded = trial(&true_subject(&start));
    let trials = calibration_trials(&start, &recorded, ObjectiveSettings::default());
    let layout = sartori2013_layout(&start);
    let run = |s: CalibrationSettings| {
        Calibration::new(layout.clone(), trials.clone(), s)
            .unwrap()
            .run(&mut RunControl::new())
            .unwrap()
    };
    let mut s = settings(400);
    s.chains = 2;
    let reference = run(s.clone());
    assert_eq!(reference.status, Status::BudgetExhausted);
    let mut uncached = s.clone();
    uncached.caching = Caching::Off;
    uncached.parallelism = Parallelism::Serial;
    assert_eq!(run(uncached), reference);

    let mut c = Calibration::new(layout.clone(), trials.clone(), s).unwrap();
    let (part, saved) = stopped_at_first_report(&mut c);
    assert_eq!(part.status, Status::Stopped);
    assert!(part.evaluations < reference.evaluations);
    let checkpoint: Checkpoint = serde_json::from_str(&saved).unwrap();
    let mut resumed = Calibration::resume(layout, trials, checkpoint).unwrap();
    assert_eq!(resumed.run(&mut RunControl::new()).unwrap(), reference);
}

/// A [`TrialModel`] that checks every parameter it is asked to simulate with lies within the
/// layout's bounds (and that what is not calibrated keeps its initial value).
#[derive(Clone)]
struct Checked {
    inner: ModelTrial,
    /// `[mtu][quantity]`: `(lower, upper)`.
    bounds: Vec<[(f64, f64); Quantity::COUNT]>,
}

fn checked(layout: &Layout, trials: Vec<(ModelTrial, TrialScore)>) -> Vec<(Checked, TrialScore)> {
    let mut bounds: Vec<[(f64, f64); Quantity::COUNT]> = layout
        .initial_values()
        .iter()
        .map(|v| std::array::from_fn(|q| (v[q], v[q])))
        .collect();
    for (i, c) in layout.coordinates().iter().enumerate() {
        for &m in &c.members {
            bounds[m][c.quantity.index()] = (
                layout.member_value(i, c.lower, m),
                layout.member_value(i, c.upper, m),
            );
        }
    }
    trials
        .into_iter()
        .map(|(inner, s)| {
            (
                Checked {
                    inner,
                    bounds: bounds.clone(),
                },
                s,
            )
        })
        .collect()
}

impl TrialModel for Checked {
    type Scratch = <ModelTrial as TrialModel>::Scratch;
    fn new_scratch(&self) -> Self::Scratch {
        self.inner.new_scratch()
    }
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn scored_frames(&self) -> usize {
        self.inner.scored_frames()
    }
    fn moment_arm(&self, mtu: usize, dof: usize) -> Option<&[f64]> {
        self.inner.moment_arm(mtu, dof)
    }
    fn simulate(
        &self,
        mtu: usize,
        values: &QuantityValues,
        force: &mut [f64],
        scratch: &mut Self::Scratch,
    ) -> Result<f64> {
        for q in Quantity::ALL {
            let (lo, hi) = self.bounds[mtu][q.index()];
            let v = values[q.index()];
            assert!(
                lo <= v && v <= hi,
                "{q} of MTU {mtu} = {v} outside [{lo}, {hi}]"
            );
        }
        self.inner.simulate(mtu, values, force, scratch)
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(10))]
    /// Whatever the seed, temperature, step lengths and number of chains, every parameter the
    /// model is asked to simulate with, and every parameter of the calibrated subject, lies
    /// within its bounds.
    #[test]
    fn every_parameter_stays_inside_its_bounds(
        seed in any::<u64>(),
        t0 in 0.001f64..100.0,
        step in 0.05f64..1.0,
        cycles in 1usize..4,
        chains in 1usize..3,
        only_ankle in any::<bool>(),
    ) {
        let start = subject(TendonModel::Rigid);
        let recorded = trial(&true_subject(&start));
        let dofs = if only_ankle { vec!["ankle_angle_r".to_string()] } else { dofs() };
        let layout = Layout::resolve(
            &ParameterSet::sartori2013(),
            &start,
            &dofs,
        )
        .unwrap();
        let trials = crate::common::calibration_trials_on(&start, &recorded, &dofs);
        let mut s = settings(300);
        s.seed = seed;
        s.chains = chains;
        s.anneal.initial_temperature = t0;
        s.anneal.cycles_per_step_adjustment = cycles;
        s.anneal.step_adjustments_per_temperature = 1;
        s.anneal.initial_steps = InitialSteps::FractionOfRange(step);
        let mut c = Calibration::new(layout.clone(), checked(&layout, trials), s).unwrap();
        let out = c.run(&mut RunControl::new()).unwrap();
        prop_assert!(layout.bounds().unwrap().contains(&out.best));
        let calibrated = layout.calibrated_subject(&out.best, &start).unwrap();
        for (i, co) in layout.coordinates().iter().enumerate() {
            for &m in &co.members {
                let v = quantity_values(&calibrated, m)[co.quantity.index()];
                let (lo, hi) = (layout.member_value(i, co.lower, m), layout.member_value(i, co.upper, m));
                prop_assert!(lo <= v && v <= hi, "{}: {v} outside [{lo}, {hi}]", co.label);
            }
        }
    }
}
