//! Invariants of the core types.

use impulso_core::events::Stance;
use impulso_core::metrics::{nrmsd, r_squared};
use impulso_core::normalize::time_normalize;
use impulso_core::spline::{CubicSpline, EndCondition};
use impulso_core::{StanceDetector, TimeSeries};
use proptest::prelude::*;

/// Strictly increasing knots with gaps in [0.01, 1].
fn knots() -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
    (4usize..30).prop_flat_map(|n| {
        (
            prop::collection::vec(0.01f64..1.0, n),
            prop::collection::vec(-100.0f64..100.0, n),
        )
            .prop_map(|(gaps, y)| {
                let mut x = Vec::with_capacity(gaps.len());
                let mut acc = 0.0;
                for g in gaps {
                    acc += g;
                    x.push(acc);
                }
                (x, y)
            })
    })
}

fn end_condition() -> impl Strategy<Value = EndCondition> {
    prop_oneof![
        Just(EndCondition::Natural),
        Just(EndCondition::NotAKnot),
        Just(EndCondition::ForsytheMalcolmMoler),
    ]
}

proptest! {
    /// Every spline passes through its knots and is C¹ there.
    #[test]
    fn spline_interpolates_and_is_smooth((x, y) in knots(), end in end_condition()) {
        let s = CubicSpline::new(&x, &y, end).unwrap();
        let scale = y.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for (i, (&xi, &yi)) in x.iter().zip(&y).enumerate() {
            prop_assert!((s.eval(xi) - yi).abs() <= 1e-9 * scale, "knot {i}");
            if i > 0 && i + 1 < x.len() {
                let h = 1e-7 * (x[i + 1] - x[i - 1]);
                let left = s.derivative(xi - h);
                let right = s.derivative(xi + h);
                let slope_scale = scale / (x[1] - x[0]).min(x[i + 1] - x[i]).min(x[i] - x[i - 1]);
                prop_assert!((left - right).abs() <= 1e-4 * slope_scale.max(1.0));
            }
        }
    }

    /// The derivative is the derivative of the value.
    #[test]
    fn spline_derivative_is_consistent((x, y) in knots(), end in end_condition(), f in 0.0f64..1.0) {
        let s = CubicSpline::new(&x, &y, end).unwrap();
        let t = x[0] + f * (x[x.len() - 1] - x[0]);
        let h = 1e-6;
        let numeric = (s.eval(t + h) - s.eval(t - h)) / (2.0 * h);
        let scale = y.iter().fold(1.0f64, |m, v| m.max(v.abs())) / 1e-2;
        prop_assert!((numeric - s.derivative(t)).abs() <= 1e-5 * scale);
    }

    /// Time normalisation keeps the end points and reproduces a straight line exactly.
    #[test]
    fn normalisation_of_a_line(slope in -10.0f64..10.0, start in 0.5f64..2.0, duration in 0.2f64..1.5, n in 2usize..202) {
        let series = TimeSeries::uniform(0.0, 100.0, vec!["x".into()],
            vec![(0..400).map(|i| slope * i as f64 / 100.0).collect()]).unwrap();
        let stance = Stance { start, end: start + duration };
        let cycle = time_normalize(&series, stance, n).unwrap();
        prop_assert_eq!(cycle.len(), n);
        let x = cycle.column("x").unwrap();
        for (i, v) in x.iter().enumerate() {
            let t = start + duration * i as f64 / (n - 1) as f64;
            prop_assert!((v - slope * t).abs() < 1e-9 * slope.abs().max(1.0));
        }
    }

    /// R² is within [0, 1], symmetric, and invariant to affine maps; NRMSD is within [0, 1].
    #[test]
    fn metric_ranges(a in prop::collection::vec(-10.0f64..10.0, 3..50), gain in 0.1f64..10.0, offset in -5.0f64..5.0) {
        let b: Vec<f64> = a.iter().enumerate().map(|(i, v)| v + (i as f64).sin()).collect();
        if let (Ok(r2), Ok(r2b)) = (r_squared(&a, &b), r_squared(&b, &a)) {
            prop_assert!((0.0..=1.0 + 1e-12).contains(&r2));
            prop_assert!((r2 - r2b).abs() < 1e-12);
            let scaled: Vec<f64> = a.iter().map(|v| gain * v + offset).collect();
            prop_assert!((r_squared(&scaled, &b).unwrap() - r2).abs() < 1e-9);
        }
        if let Ok(e) = nrmsd(&a, &b) {
            prop_assert!((0.0..=1.0).contains(&e));
        }
    }

    /// Stances never overlap, are in order and last at least the minimum duration.
    #[test]
    fn stances_are_ordered(force in prop::collection::vec(prop_oneof![0.0f64..5.0, 100.0f64..900.0], 10..600)) {
        let time: Vec<f64> = (0..force.len()).map(|i| i as f64 * 0.01).collect();
        let d = StanceDetector::default();
        let stances = d.detect(&time, &force).unwrap();
        for s in &stances {
            prop_assert!(s.duration() >= d.min_duration);
            prop_assert!(s.start >= time[0] && s.end <= time[time.len() - 1]);
        }
        for w in stances.windows(2) {
            prop_assert!(w[0].end <= w[1].start);
        }
    }
}
