//! The not-a-knot and natural splines agree with scipy's `CubicSpline` (an independent
//! implementation) on irregular knots, inside and slightly beyond the knots.
//! Reference made by `scripts/core_references.py`.

use impulso_core::spline::{CubicSpline, EndCondition};

fn rows(name: &str) -> Vec<Vec<String>> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/core/");
    let text = std::fs::read_to_string(format!("{path}{name}")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

#[test]
fn matches_scipy_cubic_spline() {
    let knots = rows("spline_knots.csv");
    let x: Vec<f64> = knots.iter().map(|r| r[0].parse().unwrap()).collect();
    let y: Vec<f64> = knots.iter().map(|r| r[1].parse().unwrap()).collect();
    let not_a_knot = CubicSpline::new(&x, &y, EndCondition::NotAKnot).unwrap();
    let natural = CubicSpline::new(&x, &y, EndCondition::Natural).unwrap();
    let mut worst = 0.0f64;
    for r in rows("spline_scipy.csv") {
        let s = match r[0].as_str() {
            "not-a-knot" => &not_a_knot,
            "natural" => &natural,
            other => panic!("unknown kind {other}"),
        };
        let t: f64 = r[1].parse().unwrap();
        let (value, derivative): (f64, f64) = (r[2].parse().unwrap(), r[3].parse().unwrap());
        let (v, d) = s.eval_with_derivative(t);
        let err = ((v - value).abs() / value.abs().max(1.0))
            .max((d - derivative).abs() / derivative.abs().max(1.0));
        worst = worst.max(err);
    }
    assert!(
        worst < 1e-12,
        "worst relative difference from scipy {worst:e}"
    );
}
