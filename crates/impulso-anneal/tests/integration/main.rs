//! Integration tests of impulso-anneal: standard test functions with known optima, the
//! objective protocol, checkpoint/resume equivalence, the bounds invariant.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use std::sync::atomic::{AtomicBool, Ordering};

use impulso_anneal::{
    AnnealError, AnnealParams, AnnealSettings, Annealer, Bounds, Control, FnObjective,
    InitialSteps, NelderMeadParams, Objective, Status, nelder_mead,
};
use proptest::prelude::*;

fn rosenbrock(x: &[f64]) -> f64 {
    x.windows(2)
        .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
        .sum()
}

fn rastrigin(x: &[f64]) -> f64 {
    10.0 * x.len() as f64
        + x.iter()
            .map(|v| v * v - 10.0 * (2.0 * std::f64::consts::PI * v).cos())
            .sum::<f64>()
}

/// Judge et al. (1985, p. 956), Goffe et al.'s (1994) test function: global minimum 16.0817307
/// at (0.86479, 1.2357), local minimum 20.9805 at (2.35, −0.319).
fn judge(b: &[f64]) -> f64 {
    const Y: [f64; 20] = [
        4.284, 4.149, 3.877, 0.533, 2.211, 2.389, 2.145, 3.231, 1.998, 1.379, 2.106, 1.428, 1.011,
        2.179, 2.858, 1.388, 1.651, 1.593, 1.046, 2.152,
    ];
    const X2: [f64; 20] = [
        0.286, 0.973, 0.384, 0.276, 0.973, 0.543, 0.957, 0.948, 0.543, 0.797, 0.936, 0.889, 0.006,
        0.828, 0.399, 0.617, 0.939, 0.784, 0.072, 0.889,
    ];
    const X3: [f64; 20] = [
        0.645, 0.585, 0.310, 0.058, 0.455, 0.779, 0.259, 0.202, 0.028, 0.099, 0.142, 0.296, 0.175,
        0.180, 0.842, 0.039, 0.103, 0.620, 0.158, 0.704,
    ];
    (0..20)
        .map(|i| (b[0] + b[1] * X2[i] + b[1] * b[1] * X3[i] - Y[i]).powi(2))
        .sum()
}

fn settings(t0: f64, nt: usize, budget: u64) -> AnnealSettings {
    AnnealParams {
        initial_temperature: t0,
        step_adjustments_per_temperature: nt,
        max_evaluations: budget,
        ..Default::default()
    }
    .check()
    .unwrap()
}

fn cube(n: usize, half: f64) -> Bounds {
    Bounds::new(vec![-half; n], vec![half; n]).unwrap()
}

#[test]
fn judge_global_minimum_from_the_local_one_for_every_seed() {
    let s = settings(5.0, 5, 200_000);
    for seed in 0..8 {
        let mut a = Annealer::new(&s, cube(2, 10.0), &[2.35, -0.319], seed).unwrap();
        let out = a.run(&mut FnObjective(judge), &mut Control::new()).unwrap();
        assert_eq!(out.status, Status::Converged, "seed {seed}");
        assert!(
            (out.best_value - 16.0817307).abs() < 1e-4,
            "seed {seed}: {out:?}"
        );
        assert!((out.best[0] - 0.86479).abs() < 5e-3 && (out.best[1] - 1.2357).abs() < 5e-3);
    }
}

#[test]
fn rosenbrock_minimum_then_polish() {
    let bounds = cube(4, 5.0);
    let s = AnnealParams {
        initial_temperature: 10.0,
        step_adjustments_per_temperature: 10,
        tolerance: 1e-8,
        max_evaluations: 2_000_000,
        ..Default::default()
    }
    .check()
    .unwrap();
    let mut a = Annealer::new(&s, bounds.clone(), &[-1.2, 1.0, -1.2, 1.0], 7).unwrap();
    let out = a
        .run(&mut FnObjective(rosenbrock), &mut Control::new())
        .unwrap();
    assert_eq!(out.status, Status::Converged);
    assert!(out.best_value < 1e-3, "{out:?}");
    let polish = NelderMeadParams::default().check().unwrap();
    let fine = nelder_mead(&mut FnObjective(rosenbrock), &bounds, &out.best, &polish).unwrap();
    assert!(fine.converged);
    assert!(fine.best_value <= out.best_value);
    for v in &fine.best {
        assert!((v - 1.0).abs() < 1e-5, "{fine:?}");
    }
}

#[test]
fn rastrigin_global_minimum_among_many_local_ones() {
    // 2 dimensions, about 120 local minima in the box: every seed finds the global one, 0 at
    // the origin.
    let s = settings(20.0, 100, 5_000_000);
    for seed in 0..6 {
        let mut a = Annealer::new(&s, cube(2, 5.12), &[4.5, -3.5], seed).unwrap();
        let out = a
            .run(&mut FnObjective(rastrigin), &mut Control::new())
            .unwrap();
        assert_eq!(out.status, Status::Converged);
        assert!(
            out.best_value < 1e-6 && out.best.iter().all(|v| v.abs() < 1e-4),
            "{out:?}"
        );
    }
    // 5 dimensions, about 160 000 local minima: a single chain may settle one well away
    // (f = 0.995 per coordinate off by one), the best of four independent chains finds it.
    let outcomes: Vec<_> = (0..4)
        .map(|chain| {
            let mut a =
                Annealer::chain(&s, cube(5, 5.12), &[4.5, -3.5, 2.5, -4.5, 3.5], 0, chain).unwrap();
            a.run(&mut FnObjective(rastrigin), &mut Control::new())
                .unwrap()
        })
        .collect();
    let values: Vec<f64> = outcomes.iter().map(|o| o.best_value).collect();
    assert!(values.iter().all(|v| *v < 2.0), "{values:?}");
    assert!(values.iter().any(|v| *v < 1e-6), "{values:?}");
}

#[test]
fn same_seed_same_search_other_seed_other_search() {
    let s = settings(5.0, 5, 5_000);
    let run = |seed: u64, chain: u64| {
        let mut a = Annealer::chain(&s, cube(2, 10.0), &[1.0, 1.0], seed, chain).unwrap();
        a.run(&mut FnObjective(judge), &mut Control::new()).unwrap();
        a
    };
    assert_eq!(run(3, 0), run(3, 0));
    assert_ne!(run(3, 0).best(), run(4, 0).best());
    assert_ne!(run(3, 0).best(), run(3, 1).best());
}

#[test]
fn budget_is_exact() {
    let s = settings(5.0, 100, 1234);
    let mut calls = 0u64;
    let mut a = Annealer::new(&s, cube(3, 1.0), &[0.0; 3], 1).unwrap();
    let out = a
        .run(
            &mut FnObjective(|x: &[f64]| {
                calls += 1;
                x.iter().map(|v| v * v).sum::<f64>()
            }),
            &mut Control::new(),
        )
        .unwrap();
    assert_eq!(out.status, Status::BudgetExhausted);
    assert_eq!(out.evaluations, 1234);
    assert_eq!(calls, 1234);
}

#[test]
fn settings_are_validated_with_the_field_named() {
    let cases: Vec<(AnnealParams, &str)> = vec![
        (
            AnnealParams {
                initial_temperature: 0.0,
                ..Default::default()
            },
            "initial_temperature",
        ),
        (
            AnnealParams {
                initial_temperature: f64::NAN,
                ..Default::default()
            },
            "initial_temperature",
        ),
        (
            AnnealParams {
                temperature_reduction: 1.0,
                ..Default::default()
            },
            "temperature_reduction",
        ),
        (
            AnnealParams {
                cycles_per_step_adjustment: 0,
                ..Default::default()
            },
            "cycles_per_step_adjustment",
        ),
        (
            AnnealParams {
                step_adjustments_per_temperature: 0,
                ..Default::default()
            },
            "step_adjustments_per_temperature",
        ),
        (
            AnnealParams {
                tolerance: -1.0,
                ..Default::default()
            },
            "tolerance",
        ),
        (
            AnnealParams {
                tolerance_temperatures: 0,
                ..Default::default()
            },
            "tolerance_temperatures",
        ),
        (
            AnnealParams {
                max_evaluations: 0,
                ..Default::default()
            },
            "max_evaluations",
        ),
        (
            AnnealParams {
                step_adjustment_factor: 0.0,
                ..Default::default()
            },
            "step_adjustment_factor",
        ),
        (
            AnnealParams {
                initial_steps: InitialSteps::FractionOfRange(1.5),
                ..Default::default()
            },
            "initial_steps",
        ),
        (
            AnnealParams {
                initial_steps: InitialSteps::PerCoordinate(vec![1.0, -1.0]),
                ..Default::default()
            },
            "initial_steps",
        ),
    ];
    for (params, field) in cases {
        let err = params.check().unwrap_err();
        assert!(
            matches!(err, AnnealError::InvalidSetting { name, .. } if name == field),
            "{err}"
        );
    }
    // Settings read from JSON are validated too.
    let bad = r#"{"initial_temperature": -2.0}"#;
    assert!(serde_json::from_str::<AnnealSettings>(bad).is_err());
    let good: AnnealSettings = serde_json::from_str(r#"{"initial_temperature": 2.0}"#).unwrap();
    assert_eq!(good.params().temperature_reduction, 0.85);
    // Start and steps are checked against the bounds.
    let s = settings(1.0, 5, 100);
    assert!(matches!(
        Annealer::new(&s, cube(2, 1.0), &[0.0, 2.0], 0),
        Err(AnnealError::StartOutOfBounds { coordinate: 1, .. })
    ));
    let per = AnnealParams {
        initial_steps: InitialSteps::PerCoordinate(vec![0.1; 3]),
        ..Default::default()
    }
    .check()
    .unwrap();
    assert!(matches!(
        Annealer::new(&per, cube(2, 1.0), &[0.0, 0.0], 0),
        Err(AnnealError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        Bounds::new(vec![0.0, 1.0], vec![1.0, 1.0]),
        Err(AnnealError::InvalidBounds { coordinate: 1, .. })
    ));
}

/// An objective that checks the protocol: single-coordinate moves differ from the current
/// point only where announced, and it records every point evaluated.
struct Tracking<F> {
    f: F,
    bounds: Bounds,
    reference: Option<Vec<f64>>,
    last: Vec<f64>,
    log: Vec<Vec<f64>>,
    stop_after: Option<(u64, &'static AtomicBool)>,
}

impl<F: FnMut(&[f64]) -> f64> Tracking<F> {
    fn new(f: F, bounds: Bounds) -> Self {
        Tracking {
            f,
            bounds,
            reference: None,
            last: Vec::new(),
            log: Vec::new(),
            stop_after: None,
        }
    }
}

impl<F: FnMut(&[f64]) -> f64> Objective for Tracking<F> {
    fn evaluate(&mut self, x: &[f64], changed: Option<usize>) -> f64 {
        assert!(
            self.bounds.contains(x),
            "evaluated outside the bounds: {x:?}"
        );
        if let (Some(i), Some(reference)) = (changed, &self.reference) {
            for (j, (a, b)) in x.iter().zip(reference).enumerate() {
                assert!(
                    j == i || a.to_bits() == b.to_bits(),
                    "coordinate {j} moved, {i} announced"
                );
            }
        }
        if changed.is_some() {
            assert!(
                self.reference.is_some(),
                "a single-coordinate move before any reference"
            );
        }
        self.last = x.to_vec();
        self.log.push(x.to_vec());
        if let Some((k, flag)) = self.stop_after
            && self.log.len() as u64 >= k
        {
            flag.store(true, Ordering::Relaxed);
        }
        (self.f)(x)
    }
    fn accepted(&mut self, x: &[f64], _changed: Option<usize>) {
        assert_eq!(
            x,
            self.last.as_slice(),
            "accepted a point that was not the last evaluated"
        );
        self.reference = Some(x.to_vec());
    }
    fn restarted(&mut self, x: &[f64]) {
        self.reference = Some(x.to_vec());
    }
}

fn small_settings(budget: u64) -> AnnealSettings {
    AnnealParams {
        initial_temperature: 5.0,
        cycles_per_step_adjustment: 4,
        step_adjustments_per_temperature: 3,
        tolerance: 1e-7,
        max_evaluations: budget,
        ..Default::default()
    }
    .check()
    .unwrap()
}

#[test]
fn resume_from_a_checkpoint_continues_bit_for_bit() {
    let bounds = cube(2, 10.0);
    let s = small_settings(3_000);
    let mut whole = Tracking::new(judge, bounds.clone());
    let mut a = Annealer::new(&s, bounds.clone(), &[2.35, -0.319], 11).unwrap();
    let reference = a.run(&mut whole, &mut Control::new()).unwrap();
    let total = whole.log.len() as u64;
    assert_eq!(total, reference.evaluations);
    // Stop after k evaluations (before the first, at a temperature boundary, anywhere), save
    // as JSON, load, go on: the same points are evaluated and the same result returned.
    let per_temperature = 4 * 3 * 2;
    for k in [
        0,
        1,
        2,
        5,
        1 + per_temperature,
        2 + per_temperature,
        777,
        total - 1,
    ] {
        static FLAG: AtomicBool = AtomicBool::new(false);
        FLAG.store(k == 0, Ordering::Relaxed);
        let mut first = Tracking::new(judge, bounds.clone());
        first.stop_after = Some((k, &FLAG));
        let mut b = Annealer::new(&s, bounds.clone(), &[2.35, -0.319], 11).unwrap();
        let paused = b
            .run(&mut first, &mut Control::new().with_stop(&FLAG))
            .unwrap();
        assert_eq!(paused.status, Status::Stopped, "k = {k}");
        assert_eq!(paused.evaluations, k);
        let saved = serde_json::to_string(&b).unwrap();
        let mut resumed: Annealer = serde_json::from_str(&saved).unwrap();
        assert_eq!(resumed, b, "the JSON round trip is exact");
        FLAG.store(false, Ordering::Relaxed);
        let mut second = Tracking::new(judge, bounds.clone());
        let out = resumed.run(&mut second, &mut Control::new()).unwrap();
        let mut log = first.log;
        log.extend(second.log);
        assert_eq!(log.len(), whole.log.len(), "k = {k}");
        for (p, q) in log.iter().zip(&whole.log) {
            assert!(
                p.iter().zip(q).all(|(a, b)| a.to_bits() == b.to_bits()),
                "k = {k}"
            );
        }
        assert_eq!(out, reference, "k = {k}");
    }
}

#[test]
fn progress_is_reported_and_the_flag_stops_from_the_callback() {
    let stop = AtomicBool::new(false);
    let mut reports = Vec::new();
    let mut callback = |p: &impulso_anneal::Progress<'_>| {
        reports.push((p.evaluations, p.temperature, p.best_value));
        if p.temperatures_done == 3 {
            stop.store(true, Ordering::Relaxed);
        }
    };
    let s = small_settings(100_000);
    let mut a = Annealer::new(&s, cube(2, 10.0), &[2.35, -0.319], 5).unwrap();
    let mut control = Control::new()
        .with_stop(&stop)
        .with_progress(&mut callback, 10);
    let out = a.run(&mut FnObjective(judge), &mut control).unwrap();
    assert_eq!(out.status, Status::Stopped);
    assert_eq!(out.temperatures, 3);
    assert_eq!(out.evaluations, 1 + 3 * 24);
    assert!(
        reports
            .windows(2)
            .all(|w| w[0].0 <= w[1].0 && w[1].2 <= w[0].2)
    );
    assert!(reports.iter().any(|r| r.0 == 10));
    // Temperatures fall by r_T at each temperature end.
    assert!((a.temperature() - 5.0 * 0.85f64.powi(3)).abs() < 1e-12);
}

#[test]
fn polish_stays_in_the_box() {
    let bounds = Bounds::new(vec![0.0, 0.0], vec![1.0, 1.0]).unwrap();
    let polish = NelderMeadParams::default().check().unwrap();
    let mut f = Tracking::new(
        |x: &[f64]| (x[0] - 3.0).powi(2) + (x[1] - 0.25).powi(2),
        bounds.clone(),
    );
    let out = nelder_mead(&mut f, &bounds, &[0.5, 0.5], &polish).unwrap();
    assert!(
        (out.best[0] - 1.0).abs() < 1e-9 && (out.best[1] - 0.25).abs() < 1e-6,
        "{out:?}"
    );
    assert!(
        NelderMeadParams {
            initial_simplex: 0.0,
            ..Default::default()
        }
        .check()
        .is_err()
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Whatever the box, start, steps and seed, and wherever the run is paused and resumed,
    /// no point outside the bounds is ever evaluated, and the protocol holds.
    #[test]
    fn never_evaluates_outside_the_bounds(
        seed in any::<u64>(),
        boxes in prop::collection::vec((-1e3f64..1e3, 1e-6f64..1e3, 0.0f64..=1.0), 1..5),
        step in 1e-3f64..=1.0,
        pause in 0u64..400,
    ) {
        let lower: Vec<f64> = boxes.iter().map(|b| b.0).collect();
        let upper: Vec<f64> = boxes.iter().map(|b| b.0 + b.1).collect();
        let start: Vec<f64> = boxes.iter().map(|b| (b.0 + b.2 * b.1).min(b.0 + b.1)).collect();
        let bounds = Bounds::new(lower, upper).unwrap();
        let s = AnnealParams {
            initial_temperature: 1.0,
            cycles_per_step_adjustment: 3,
            step_adjustments_per_temperature: 2,
            max_evaluations: 600,
            initial_steps: InitialSteps::FractionOfRange(step),
            ..Default::default()
        }.check().unwrap();
        let f = |x: &[f64]| x.iter().map(|v| (v * 0.01).sin()).sum::<f64>();
        let mut objective = Tracking::new(f, bounds.clone());
        let mut a = Annealer::new(&s, bounds.clone(), &start, seed).unwrap();
        for _ in 0..pause {
            a.step(&mut objective).unwrap();
        }
        let mut resumed: Annealer = serde_json::from_str(&serde_json::to_string(&a).unwrap()).unwrap();
        let out = resumed.run(&mut objective, &mut Control::new()).unwrap();
        prop_assert!(bounds.contains(&out.best));
        prop_assert!(objective.log.iter().all(|x| bounds.contains(x)));
        let polish = NelderMeadParams { max_evaluations: 200, ..Default::default() }.check().unwrap();
        let mut plain = Tracking::new(f, bounds.clone());
        nelder_mead(&mut plain, &bounds, &out.best, &polish).unwrap();
        prop_assert!(plain.log.iter().all(|x| bounds.contains(x)));
    }
}
