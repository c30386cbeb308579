//! The filter's invariants as property tests: unit DC gain, no overshoot, the shape's end
//! points and monotonicity, the linear limit.

use impulso_activation::{
    ActivationFilter, ActivationParameters, ActivationShape, PiecewiseShape, Startup, shape,
};
use proptest::prelude::*;

fn coefficient() -> impl Strategy<Value = f64> {
    -0.95..-0.01f64
}

fn startup() -> impl Strategy<Value = Startup> {
    prop_oneof![
        Just(Startup::Ceinms),
        Just(Startup::Rest),
        Just(Startup::Steady)
    ]
}

proptest! {
    /// α = 1 + β1 + β2: a constant excitation is reproduced exactly in the steady state.
    #[test]
    fn unit_dc_gain(c1 in coefficient(), c2 in coefficient(), e in 0.0..=1.0f64, s in startup()) {
        let mut f = ActivationFilter::new("m", ActivationParameters::new(c1, c2, -1.0), s).unwrap();
        for _ in 0..2000 {
            f.step(e).unwrap();
        }
        prop_assert!((f.neural_activation() - e).abs() < 1e-9);
        prop_assert!((f.activation() - shape(e, -1.0)).abs() < 1e-9);
    }

    /// Real positive poles: no overshoot, the neural activation stays within the range of the
    /// excitation (and of the initial state: 0 at rest, e(0) when steady).
    #[test]
    fn no_overshoot(
        c1 in coefficient(),
        c2 in coefficient(),
        a in -2.99..=0.0f64,
        e in proptest::collection::vec(0.0..=1.0f64, 1..300),
        s in startup(),
    ) {
        let mut f = ActivationFilter::new("m", ActivationParameters::new(c1, c2, a), s).unwrap();
        let hi = e.iter().cloned().fold(0.0, f64::max);
        let lo = match s {
            Startup::Steady => e.iter().cloned().fold(1.0, f64::min),
            _ => 0.0,
        };
        for &x in &e {
            let act = f.step(x).unwrap();
            let u = f.neural_activation();
            prop_assert!(u >= lo - 1e-12 && u <= hi + 1e-12, "u = {} outside [{}, {}]", u, lo, hi);
            prop_assert!((0.0..=1.0 + 1e-15).contains(&act));
        }
    }

    /// a(0) = 0, a(1) = 1 and a increasing in u, for every A in (−3, 0].
    #[test]
    fn shape_end_points_and_monotone(a in -2.999..=0.0f64, u1 in 0.0..=1.0f64, u2 in 0.0..=1.0f64) {
        prop_assert_eq!(shape(0.0, a), 0.0);
        prop_assert!((shape(1.0, a) - 1.0).abs() <= 1e-15);
        let (lo, hi) = if u1 <= u2 { (u1, u2) } else { (u2, u1) };
        prop_assert!(shape(lo, a) <= shape(hi, a));
    }

    /// Near A = 0 the activation tends to u continuously.
    #[test]
    fn shape_tends_to_linear(u in 0.0..=1.0f64, a in -1e-6..=0.0f64) {
        prop_assert!((shape(u, a) - u).abs() <= 1e-6);
    }
}

fn piecewise_factor() -> impl Strategy<Value = f64> {
    1e-3..=0.12f64
}

proptest! {
    /// Piecewise curve: a(0) = 0, a(1) = 1, increasing, continuous at the node, and below the
    /// node above the diagonal's reflection (the log part is concave).
    #[test]
    fn piecewise_end_points_monotone_continuous(
        a in piecewise_factor(),
        u1 in 0.0..=1.0f64,
        u2 in 0.0..=1.0f64,
    ) {
        let s = PiecewiseShape::new("m", a).unwrap();
        prop_assert_eq!(s.eval(0.0), 0.0);
        prop_assert!((s.eval(1.0) - 1.0).abs() < 1e-12);
        let (lo, hi) = if u1 <= u2 { (u1, u2) } else { (u2, u1) };
        prop_assert!(s.eval(lo) <= s.eval(hi) + 1e-15);
        prop_assert!((s.eval(s.x0 * (1.0 - 1e-12)) - s.eval(s.x0)).abs() < 1e-9);
        // The node is (x0, y0) with y0 − 0.3085 = 0.3085 − x0.
        prop_assert!((s.eval(s.x0) - (0.617 - s.x0)).abs() < 1e-12);
    }

    /// The filter with the piecewise curve: unit DC gain and activations in [0, 1].
    #[test]
    fn piecewise_filter_steady_state(
        c1 in coefficient(),
        c2 in coefficient(),
        a in piecewise_factor(),
        e in 0.0..=1.0f64,
        s in startup(),
    ) {
        let p = ActivationParameters::new(c1, c2, a);
        let mut f = ActivationFilter::with_shape("m", p, s, ActivationShape::Piecewise).unwrap();
        for _ in 0..2000 {
            let act = f.step(e).unwrap();
            prop_assert!((0.0..=1.0).contains(&act));
        }
        let curve = PiecewiseShape::new("m", a).unwrap();
        prop_assert!((f.activation() - curve.eval(e).clamp(0.0, 1.0)).abs() < 1e-9);
        prop_assert_eq!(f.shape(), ActivationShape::Piecewise);
    }
}
