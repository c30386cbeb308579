//! MTUs in lanes (`step_lanes`) against the scalar reference (`Mtu::step`, one MTU at a
//! time), over random parameters, curve sets, tendon models, solvers and frames, with the
//! curve sets shared (as a model shares them) or not: every output and state bit-identical
//! except in the groups of four Thelen2003 MTUs, whose exponentials the lanes compute with
//! their own vector `exp` — there every output within 1e-12 relative at every frame.

use impulso_hill::{
    CurveSet, EquilibriumSettings, LANES, Millard2012Parameters, Mtu, MtuOptions, MtuOutput,
    MtuParameters, MtuState, TendonModel, Thelen2003Parameters, step_lanes,
};
use proptest::prelude::*;

/// `ours` within 1e-12 relative of `reference`, relative to `scale` (the quantity's natural
/// size) where the reference is smaller.
fn close(ours: f64, reference: f64, scale: f64) -> bool {
    (ours - reference).abs() <= 1e-12 * reference.abs().max(scale)
}

/// Every field of `ours` within 1e-12 of `reference` ([`close`]; forces on the scale of
/// `F_max`, lengths of `l_opt`), the same status, the iterations within one.
fn outputs_agree(ours: &MtuOutput, reference: &MtuOutput, p: &MtuParameters) -> bool {
    let (force, length) = (p.strength * p.max_isometric_force, p.optimal_fiber_length);
    let fields = [
        (ours.fiber_length, reference.fiber_length, length),
        (ours.norm_fiber_length, reference.norm_fiber_length, 1.0),
        (ours.fiber_velocity, reference.fiber_velocity, length),
        (
            ours.fiber.norm_fiber_velocity,
            reference.fiber.norm_fiber_velocity,
            1.0,
        ),
        (
            ours.fiber.pennation_angle,
            reference.fiber.pennation_angle,
            1.0,
        ),
        (ours.fiber.active, reference.fiber.active, force),
        (ours.fiber.passive, reference.fiber.passive, force),
        (ours.fiber.damping, reference.fiber.damping, force),
        (ours.fiber.along_tendon, reference.fiber.along_tendon, force),
        (ours.tendon_length, reference.tendon_length, length),
        (ours.tendon_strain, reference.tendon_strain, 1.0),
        (ours.tendon_force, reference.tendon_force, force),
        (ours.force, reference.force, force),
        (ours.residual, reference.residual, force),
    ];
    fields.iter().all(|&(a, b, scale)| close(a, b, scale))
        && ours.status == reference.status
        && ours.iterations.abs_diff(reference.iterations) <= 1
}

/// One random MTU: parameters, curves (0 CEINMS splines, 1 Thelen2003, 2 Millard2012) and
/// the starting MTU length as a fraction of its plausible range.
fn mtu() -> impl Strategy<Value = (MtuParameters, usize, f64)> {
    (
        100.0..4000.0f64,
        0.03..0.3f64,
        0.01..0.45f64,
        0.0..0.45f64,
        0.0..0.2f64,
        0.5..2.0f64,
        0..3usize,
        0.0..1.0f64,
    )
        .prop_map(|(f, lopt, lts, phi, damping, s, curves, start)| {
            let p = MtuParameters::new("m", f, lopt, lts, phi)
                .with_damping(damping)
                .with_strength(s);
            (p, curves, start)
        })
}

fn curves(kind: usize) -> CurveSet {
    match kind {
        0 => CurveSet::ceinms_default(),
        1 => CurveSet::thelen2003(Thelen2003Parameters::GAIT2392).unwrap(),
        _ => CurveSet::millard2012(Millard2012Parameters::OPENSIM_DEFAULT, true).unwrap(),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// A frame stream of several groups of lanes (and a partial one) gives the scalar path's
    /// outputs and states, bit for bit.
    #[test]
    fn lanes_are_the_scalar_path(
        specs in proptest::collection::vec(mtu(), 1..=(2 * LANES + 1)),
        tendon in prop_oneof![Just(TendonModel::Rigid), Just(TendonModel::ElasticEquilibrium)],
        brent in any::<bool>(),
        history in 1..=3usize,
        steps in proptest::collection::vec((-1.0..1.0f64, 0.0..=1.0f64), 1..40),
        jump in 0..40usize,
        uniform in prop_oneof![Just(None), Just(Some(0usize)), Just(Some(1usize))],
    ) {
        let options = MtuOptions {
            tendon,
            velocity_history: history,
            clip_velocity: true,
            equilibrium: if brent {
                EquilibriumSettings::CEINMS_BRENT
            } else {
                EquilibriumSettings::CEINMS
            },
        };
        // One set of each kind, shared as a model shares them (the lanes evaluate a shared
        // spline set for the whole group at once); a third of the cases all on the splines,
        // a third all on Thelen2003 (the lanes' vector exponentials).
        let sets = [curves(0), curves(1), curves(2)];
        let mtus: Vec<Mtu> = specs
            .iter()
            .map(|(p, c, _)| {
                let set = &sets[uniform.unwrap_or(*c)];
                Mtu::new(p.clone(), set.clone(), options).unwrap()
            })
            .collect();
        let n = mtus.len();
        // Lane j's group is exactly the scalar path unless all of it is Thelen2003.
        let thelen_group = |m: usize| {
            let start = m - m % LANES;
            specs[start..(start + LANES).min(n)]
                .iter()
                .all(|s| uniform.unwrap_or(s.1) == 1)
        };
        let mut scalar = vec![MtuState::new(); n];
        let mut lanes = vec![MtuState::new(); n];
        let mut out = vec![mtus[0].step(&mut MtuState::new(), 0.3, 0.0, 0.01).unwrap(); n];
        // Each MTU's length walks within [l_ts + 0.4 l_opt, l_ts + 1.6 l_opt], with one jump.
        let mut phase: Vec<f64> = specs.iter().map(|s| s.2).collect();
        let dt = 0.01;
        for (k, &(dl, a)) in steps.iter().enumerate() {
            let mut lengths = Vec::with_capacity(n);
            for (m, (p, _, _)) in specs.iter().enumerate() {
                let change = if k == jump { 0.5 * dl } else { 0.03 * dl };
                phase[m] = (phase[m] + change).clamp(0.0, 1.0);
                let lopt = p.optimal_fiber_length;
                lengths.push(p.tendon_slack_length + lopt * (0.4 + 1.2 * phase[m]));
            }
            let activations: Vec<f64> =
                (0..n).map(|m| (a + 0.1 * m as f64).fract()).collect();
            step_lanes(&mtus, &mut lanes, &lengths, &activations, dt, &mut out).unwrap();
            for m in 0..n {
                let expected: MtuOutput =
                    mtus[m].step(&mut scalar[m], lengths[m], activations[m], dt).unwrap();
                if thelen_group(m) {
                    prop_assert!(
                        outputs_agree(&out[m], &expected, &specs[m].0),
                        "frame {}, MTU {}: {:?} against {:?}", k, m, out[m], expected
                    );
                } else {
                    prop_assert_eq!(out[m], expected, "frame {}, MTU {}", k, m);
                    prop_assert_eq!(lanes[m], scalar[m], "frame {}, MTU {}", k, m);
                }
            }
        }
    }
}

#[test]
fn lengths_must_agree_and_bad_inputs_name_the_mtu() {
    let mtu = Mtu::new(
        MtuParameters::new("soleus_r", 3000.0, 0.05, 0.25, 0.4),
        CurveSet::ceinms_default(),
        MtuOptions::ceinms(TendonModel::ElasticEquilibrium),
    )
    .unwrap();
    let mtus = vec![mtu; 2];
    let mut states = vec![MtuState::new(); 2];
    let template = mtus[0].step(&mut MtuState::new(), 0.3, 0.1, 0.01).unwrap();
    let mut out = vec![template; 2];
    let e = step_lanes(&mtus, &mut states, &[0.3], &[0.1, 0.1], 0.01, &mut out).unwrap_err();
    assert_eq!(e.to_string(), "MTU lengths: expected 2 values, found 1");
    let e = step_lanes(
        &mtus,
        &mut states,
        &[0.3, -1.0],
        &[0.1, 0.1],
        0.01,
        &mut out,
    )
    .unwrap_err();
    assert!(e.to_string().contains("MTU 'soleus_r'"), "{e}");
    assert!(e.to_string().contains("mtu_length"), "{e}");
}
