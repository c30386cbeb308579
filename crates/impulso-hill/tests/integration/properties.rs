//! Invariants: the CEINMS curves pass through their points, every frame is finite and flagged,
//! the equilibrium balances forces, the Thelen force–velocity relation is monotone.

use impulso_hill::{
    CEINMS_ACTIVE_FORCE_LENGTH, CEINMS_FORCE_VELOCITY, CEINMS_PASSIVE_FORCE_LENGTH,
    CEINMS_TENDON_FORCE_STRAIN, CurveSet, Mtu, MtuOptions, MtuParameters, Status, TendonModel,
    Thelen2003Curves, Thelen2003Parameters, fiber_length_penalty,
};
use proptest::prelude::*;

/// A curve's value at `x`.
type Curve = fn(&CurveSet, f64) -> f64;

#[test]
fn ceinms_curves_reproduce_their_points_at_the_nodes() {
    let c = CurveSet::ceinms_default();
    let sets: [(_, Curve); 4] = [
        (CEINMS_ACTIVE_FORCE_LENGTH, |c, x| {
            c.active_force_length(x).0
        }),
        (CEINMS_PASSIVE_FORCE_LENGTH, |c, x| {
            c.passive_force_length(x).0
        }),
        (CEINMS_FORCE_VELOCITY, |c, x| c.force_velocity(x, 0.5).0),
        (CEINMS_TENDON_FORCE_STRAIN, |c, x| {
            c.tendon_force_strain(x).0
        }),
    ];
    for (points, f) in sets {
        let n = points.x.len();
        for (i, (&x, &y)) in points.x.iter().zip(points.y).enumerate() {
            let v = f(&c, x);
            if i + 1 < n {
                assert_eq!(v, y, "node {i} x = {x}");
            } else {
                assert!(
                    (v - y).abs() <= 1e-12 * y.abs().max(1.0),
                    "last node x = {x}: {v}"
                );
            }
        }
    }
}

fn mtu_strategy() -> impl Strategy<Value = MtuParameters> {
    (
        100.0..4000.0f64,
        0.03..0.3f64,
        0.01..0.45f64,
        0.0..0.45f64,
        0.0..0.5f64,
        0.5..2.0f64,
    )
        .prop_map(|(f, lopt, lts, phi, damping, s)| {
            MtuParameters::new("m", f, lopt, lts, phi)
                .with_damping(damping)
                .with_strength(s)
        })
}

proptest! {
    /// Whatever the inputs, every output is finite and a frame without equilibrium is flagged.
    #[test]
    fn frames_are_finite_and_flagged(
        p in mtu_strategy(),
        stretch in 0.3..2.5f64,
        a in proptest::collection::vec(0.0..=1.0f64, 30),
        wobble in 0.0..0.3f64,
        elastic in any::<bool>(),
    ) {
        let tendon = if elastic { TendonModel::ElasticEquilibrium } else { TendonModel::Rigid };
        let base = p.tendon_slack_length + stretch * p.optimal_fiber_length;
        let mtu = Mtu::new(p.clone(), CurveSet::ceinms_default(), MtuOptions::ceinms(tendon)).unwrap();
        let mut state = mtu.new_state();
        for (i, &ai) in a.iter().enumerate() {
            let lmt = base * (1.0 + wobble * (i as f64 * 0.7).sin());
            let o = mtu.step(&mut state, lmt, ai, 0.01).unwrap();
            for v in [o.fiber_length, o.fiber_velocity, o.force, o.tendon_force, o.tendon_strain,
                      o.residual, o.fiber.pennation_angle, o.penalty()] {
                prop_assert!(v.is_finite(), "{:?}", o);
            }
            // Balanced to 1e-9 N, or to the rounding floor of a very stiff tendon.
            let floor = 1e-9 + 1e-11 * p.strength * p.max_isometric_force;
            match o.status {
                Status::Converged => prop_assert!(o.residual.abs() <= floor, "{:?}", o),
                Status::Rigid => prop_assert!(!elastic),
                Status::NoRoot | Status::IterationLimit => prop_assert!(elastic),
                Status::Prescribed => prop_assert!(false),
            }
        }
    }

    /// Static equilibrium balances tendon and fibre forces.
    #[test]
    fn static_equilibrium_balances(p in mtu_strategy(), stretch in 0.6..1.6f64, a in 0.0..=1.0f64) {
        let lmt = p.tendon_slack_length * 1.01 + stretch * p.optimal_fiber_length;
        let options = MtuOptions::ceinms(TendonModel::ElasticEquilibrium);
        let floor = 1e-9 + 1e-11 * p.strength * p.max_isometric_force;
        let mtu = Mtu::new(p, CurveSet::ceinms_default(), options).unwrap();
        let o = mtu.static_equilibrium(lmt, a).unwrap();
        if o.status == Status::Converged {
            prop_assert!((o.tendon_force - o.fiber.along_tendon).abs() <= floor);
            prop_assert!((o.force - o.tendon_force).abs() == 0.0);
        }
    }

    /// Thelen's force–velocity multiplier never decreases with velocity and is 1 at rest.
    #[test]
    fn thelen_force_velocity_is_monotone(a in 0.0..=1.0f64, v1 in -1.5..1.5f64, v2 in -1.5..1.5f64) {
        let c = Thelen2003Curves::new(Thelen2003Parameters::GAIT2392).unwrap();
        let (lo, hi) = if v1 <= v2 { (v1, v2) } else { (v2, v1) };
        prop_assert!(c.force_velocity(lo, a).0 <= c.force_velocity(hi, a).0);
        prop_assert!(c.force_velocity(lo, a).0 >= 0.0);
        prop_assert_eq!(c.force_velocity(0.0, a).0, 1.0);
    }

    /// The penalty is zero inside [0.5, 1.5] and grows outside.
    #[test]
    fn penalty_shape(x in 0.0..3.0f64) {
        let p = fiber_length_penalty(x);
        prop_assert!(p >= 0.0);
        prop_assert_eq!(p == 0.0, (0.5..=1.5).contains(&x));
    }
}
