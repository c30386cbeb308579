//! CEINMS 0.9 open loop on walk36 with a stiff tendon: our rigid-tendon MTUs, with CEINMS's
//! curves and parameters, reproduce its fibre lengths, velocities, pennation angles and
//! forces.

use std::sync::Arc;

use impulso_core::TimeSeries;
use impulso_core::spline::EndCondition;
use impulso_hill::{
    CEINMS_ACTIVE_FORCE_LENGTH, CEINMS_FORCE_VELOCITY, CEINMS_PASSIVE_FORCE_LENGTH,
    CEINMS_TENDON_FORCE_STRAIN, CurveSet, Mtu, MtuOptions, MtuOutput, SplineCurves, TendonModel,
    VelocityEstimate, simulate_trial,
};

use crate::common::{activations, ceinms, read, simulate_subject, subject};

/// The largest relative difference over the values not near zero, asserting every value
/// within `rel·|ref| + abs`.
fn compare(what: &str, name: &str, ours: &[f64], reference: &[f64], rel: f64, abs: f64) -> f64 {
    assert_eq!(ours.len(), reference.len());
    let mut worst: f64 = 0.0;
    for (i, (o, r)) in ours.iter().zip(reference).enumerate() {
        assert!(o.is_finite(), "{what} {name} frame {i}: {o}");
        assert!(
            (o - r).abs() <= rel * r.abs() + abs,
            "{what} {name} frame {i}: ours {o}, CEINMS {r}"
        );
        if r.abs() > 1e-3 {
            worst = worst.max((o - r).abs() / r.abs());
        }
    }
    worst
}

fn run(curves: SplineCurves, activation: &TimeSeries) -> Vec<(String, Vec<MtuOutput>)> {
    simulate_subject(
        &CurveSet::Spline(Arc::new(curves)),
        TendonModel::Rigid,
        activation,
        VelocityEstimate::TrialSpline,
    )
}

#[test]
fn subject_curves_are_the_ceinms_defaults() {
    let s = subject();
    for (name, x, y) in &s.curve_points {
        let ours = match name.as_str() {
            "activeForceLength" => CEINMS_ACTIVE_FORCE_LENGTH,
            "passiveForceLength" => CEINMS_PASSIVE_FORCE_LENGTH,
            "forceVelocity" => CEINMS_FORCE_VELOCITY,
            "tendonForceStrain" => CEINMS_TENDON_FORCE_STRAIN,
            other => panic!("unknown curve {other}"),
        };
        assert_eq!((ours.x, ours.y), (x.as_slice(), y.as_slice()), "{name}");
    }
}

#[test]
fn rigid_tendon_reproduces_ceinms_stiff_outputs() {
    let s = subject();
    let lmt = read(ceinms("inputs/lmt.sto"));
    assert_eq!((lmt.len(), s.mtus.len()), (1000, 34));
    let ours_activation = activations(&s, lmt.time());
    let reference = |file: &str| read(ceinms(&format!("outputs-stiff/{file}.sto")));
    let lengths = reference("FiberLenghts");
    let norm = reference("NormFiberLengths");
    let velocities = reference("FiberVelocities");
    let pennation = reference("PennationAngles");
    let forces = reference("MuscleForces");
    let printed_activation = reference("Activations");
    let (rel, abs) = (1e-4, 1e-5);
    let mut worst = [0.0_f64; 5];
    for (name, out) in run(s.curves.clone(), &ours_activation) {
        let col = |f: fn(&MtuOutput) -> f64| out.iter().map(f).collect::<Vec<f64>>();
        let checks = [
            ("fibre length", col(|o| o.fiber_length), &lengths),
            (
                "normalised fibre length",
                col(|o| o.norm_fiber_length),
                &norm,
            ),
            ("fibre velocity", col(|o| o.fiber_velocity), &velocities),
            ("pennation", col(|o| o.fiber.pennation_angle), &pennation),
            ("force", col(|o| o.force), &forces),
        ];
        for (w, (what, ours, r)) in worst.iter_mut().zip(checks) {
            *w = w.max(compare(
                what,
                &name,
                &ours,
                r.column(&name).unwrap(),
                rel,
                abs,
            ));
        }
    }
    println!(
        "rigid vs CEINMS, worst relative difference (|ref| > 1e-3): fibre length {:.1e}, \
         normalised {:.1e}, velocity {:.1e}, pennation {:.1e}, force {:.1e}",
        worst[0], worst[1], worst[2], worst[3], worst[4]
    );

    // With the activations CEINMS printed (6 significant digits) the forces agree within the
    // printing error those activations carry into the active force.
    for (name, out) in run(s.curves.clone(), &printed_activation) {
        let r = forces.column(&name).unwrap();
        for (i, o) in out.iter().enumerate() {
            let bound = rel * r[i].abs() + 5e-6 * o.fiber.active.abs() + abs;
            assert!(
                (o.force - r[i]).abs() <= bound,
                "{name} frame {i}: {} vs {}",
                o.force,
                r[i]
            );
        }
    }
}

#[test]
fn natural_splines_or_backward_velocities_do_not_reproduce_ceinms() {
    // The conventions matter: SPEC's "natural" splines miss CEINMS's forces by far more than
    // its print precision, and so does a causal velocity estimate instead of the trial spline.
    let s = subject();
    let lmt = read(ceinms("inputs/lmt.sto"));
    let a = activations(&s, lmt.time());
    let forces = read(ceinms("outputs-stiff/MuscleForces.sto"));
    let natural = SplineCurves::from_points(
        CEINMS_ACTIVE_FORCE_LENGTH,
        CEINMS_PASSIVE_FORCE_LENGTH,
        CEINMS_FORCE_VELOCITY,
        CEINMS_TENDON_FORCE_STRAIN,
        EndCondition::Natural,
    )
    .unwrap();
    let worst = run(natural, &a)
        .iter()
        .flat_map(|(name, out)| {
            let r = forces.column(name).unwrap().to_vec();
            out.iter()
                .zip(r)
                .map(|(o, r)| (o.force - r).abs())
                .collect::<Vec<_>>()
        })
        .fold(0.0, f64::max);
    // 100 times the absolute tolerance of the reproduction test.
    println!("natural splines instead of CEINMS's: forces off by up to {worst:.1e} N");
    assert!(worst > 1e-3, "natural splines: {worst} N");

    let velocities = read(ceinms("outputs-stiff/FiberVelocities.sto"));
    let (p, _) = &s.mtus[0];
    let curves = CurveSet::Spline(Arc::new(s.curves.clone()));
    let mtu = Mtu::new(p.clone(), curves, MtuOptions::ceinms(TendonModel::Rigid)).unwrap();
    let out = simulate_trial(
        &mtu,
        lmt.time(),
        lmt.column(&p.name).unwrap(),
        a.column(&p.name).unwrap(),
        VelocityEstimate::History,
    )
    .unwrap();
    let r = velocities.column(&p.name).unwrap();
    let worst = out
        .iter()
        .zip(r)
        .map(|(o, r)| (o.fiber_velocity - r).abs())
        .fold(0.0, f64::max);
    assert!(worst > 1e-3, "backward velocity: {worst}");
}
