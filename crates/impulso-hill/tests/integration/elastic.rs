//! The elastic-equilibrium tendon on real data: force balance at every frame, flags instead of
//! NaN, and agreement with the rigid tendon when the tendon is very stiff.

use std::sync::Arc;

use impulso_core::spline::EndCondition;
use impulso_hill::{
    CEINMS_ACTIVE_FORCE_LENGTH, CEINMS_FORCE_VELOCITY, CEINMS_PASSIVE_FORCE_LENGTH,
    CEINMS_TENDON_FORCE_STRAIN, CurveSet, EquilibriumSettings, Mtu, MtuOptions, MtuOutput,
    PointSet, SplineCurves, Status, TendonModel, VelocityEstimate, simulate_trial,
};

use crate::common::{activations, ceinms, read, simulate_subject, subject};

fn run_all(curves: &CurveSet, tendon: TendonModel) -> Vec<(String, Vec<MtuOutput>)> {
    let lmt = read(ceinms("inputs/lmt.sto"));
    let a = activations(&subject(), lmt.time());
    simulate_subject(curves, tendon, &a, VelocityEstimate::History)
}

#[test]
fn force_balance_at_every_frame_of_a_real_trial() {
    let curves = CurveSet::Spline(Arc::new(subject().curves));
    let mut frames = 0;
    let mut no_root = Vec::new();
    let mut worst: f64 = 0.0;
    for (name, out) in run_all(&curves, TendonModel::ElasticEquilibrium) {
        for (i, o) in out.iter().enumerate() {
            for v in [
                o.fiber_length,
                o.fiber_velocity,
                o.force,
                o.tendon_strain,
                o.residual,
            ] {
                assert!(v.is_finite(), "{name} frame {i}: {o:?}");
            }
            match o.status {
                Status::Converged => {
                    assert!(
                        o.residual.abs() < 1e-9,
                        "{name} frame {i}: residual {}",
                        o.residual
                    );
                    worst = worst.max(o.residual.abs());
                }
                Status::NoRoot => no_root.push((name.clone(), i)),
                other => panic!("{name} frame {i}: {other:?} (residual {})", o.residual),
            }
            frames += 1;
        }
    }
    assert_eq!(frames, 34_000);
    println!(
        "elastic walk36: {frames} MTU-frames, worst |F_t − F_m cos φ| = {worst:.1e} N, \
         {} frames without equilibrium",
        no_root.len()
    );
    assert!(no_root.len() < 100, "{no_root:?}");
}

/// CEINMS's curves with the tendon strain axis compressed by `scale`: the same forces at
/// `scale` times the strain, a tendon `1/scale` times stiffer.
fn stiff_tendon(scale: f64) -> CurveSet {
    let x: Vec<f64> = CEINMS_TENDON_FORCE_STRAIN
        .x
        .iter()
        .map(|x| x * scale)
        .collect();
    let tendon = PointSet {
        x: &x,
        y: CEINMS_TENDON_FORCE_STRAIN.y,
    };
    CurveSet::Spline(Arc::new(
        SplineCurves::from_points(
            CEINMS_ACTIVE_FORCE_LENGTH,
            CEINMS_PASSIVE_FORCE_LENGTH,
            CEINMS_FORCE_VELOCITY,
            tendon,
            EndCondition::ForsytheMalcolmMoler,
        )
        .unwrap(),
    ))
}

/// The soleus, vastus lateralis and medial gastrocnemius of the CEINMS subject, moving
/// through their working range in tension (activation 0.2–0.8) for 2 s at 100 Hz: as the
/// tendon stiffens, the elastic MTU converges to the rigid one, in fibre length and force.
#[test]
fn rigid_and_elastic_agree_when_the_tendon_is_very_stiff() {
    let s = subject();
    let time: Vec<f64> = (0..200).map(|i| i as f64 * 0.01).collect();
    let mut previous = (f64::INFINITY, f64::INFINITY);
    for scale in [1e-1, 1e-2, 1e-3, 1e-4] {
        let (mut worst_length, mut worst_force) = (0.0_f64, 0.0_f64);
        for name in ["soleus_r", "vas_lat_r", "med_gas_r"] {
            let (p, _) = s.mtus.iter().find(|(p, _)| p.name == name).unwrap();
            let (lopt, lts) = (p.optimal_fiber_length, p.tendon_slack_length);
            let lmt: Vec<f64> = time
                .iter()
                .map(|t| lts + lopt * (0.95 + 0.15 * (2.0 * std::f64::consts::PI * t).sin()))
                .collect();
            let a: Vec<f64> = time.iter().map(|t| 0.5 + 0.3 * (5.0 * t).sin()).collect();
            let run = |curves: CurveSet, tendon| {
                let mtu = Mtu::new(p.clone(), curves, MtuOptions::ceinms(tendon)).unwrap();
                simulate_trial(&mtu, &time, &lmt, &a, VelocityEstimate::History).unwrap()
            };
            let rigid = run(CurveSet::ceinms_default(), TendonModel::Rigid);
            let elastic = run(stiff_tendon(scale), TendonModel::ElasticEquilibrium);
            for (r, e) in rigid.iter().zip(&elastic) {
                assert!(r.force > 0.0, "{name}: the test wants the MTU in tension");
                assert_eq!(e.status, Status::Converged);
                worst_length =
                    worst_length.max((e.fiber_length - r.fiber_length).abs() / r.fiber_length);
                worst_force = worst_force.max((e.force - r.force).abs() / r.force);
            }
        }
        println!(
            "tendon {:.0e} times stiffer: fibre length within {worst_length:.1e}, force within \
             {worst_force:.1e} of the rigid tendon",
            1.0 / scale
        );
        assert!(worst_length < previous.0 / 5.0 && worst_force < previous.1 / 5.0);
        previous = (worst_length, worst_force);
    }
    assert!(previous.0 < 1e-4 && previous.1 < 1e-3, "{previous:?}");
}

/// CEINMS's own root finder (Brent to 1e-6 m on the whole bracket) and the default Newton
/// iteration are independent solvers of the same equilibrium: on walk36 they agree to Brent's
/// tolerance wherever the MTU is taut (force above 1 % of F_max). Where it is slack, CEINMS's
/// curves wiggle around zero force (negative passive and tendon values), the equilibrium has
/// several nearly force-free roots, and the two may pick different ones.
#[test]
fn brent_as_ceinms_and_newton_agree() {
    let s = subject();
    let lmt = read(ceinms("inputs/lmt.sto"));
    let a = activations(&s, lmt.time());
    let curves = CurveSet::Spline(Arc::new(s.curves.clone()));
    let mut worst: f64 = 0.0;
    let mut compared = 0;
    let mut brent_residual: f64 = 0.0;
    for (p, _) in &s.mtus {
        let run = |equilibrium| {
            let mut options = MtuOptions::ceinms(TendonModel::ElasticEquilibrium);
            options.equilibrium = equilibrium;
            let mtu = Mtu::new(p.clone(), curves.clone(), options).unwrap();
            simulate_trial(
                &mtu,
                lmt.time(),
                lmt.column(&p.name).unwrap(),
                a.column(&p.name).unwrap(),
                VelocityEstimate::History,
            )
            .unwrap()
        };
        let newton = run(EquilibriumSettings::CEINMS);
        let brent = run(EquilibriumSettings::CEINMS_BRENT);
        for (i, (n, b)) in newton.iter().zip(&brent).enumerate() {
            assert_eq!(b.status, Status::Converged, "{} frame {i}", p.name);
            let d = (n.fiber_length - b.fiber_length).abs();
            if n.force.min(b.force) > 0.01 * p.max_isometric_force {
                worst = worst.max(d);
                compared += 1;
            }
            brent_residual = brent_residual.max(b.residual.abs() / p.max_isometric_force);
        }
    }
    println!(
        "Brent (1e-6 m) vs Newton on walk36: fibre lengths within {worst:.1e} m at the \
         {compared} taut MTU-frames; Brent's residual up to {brent_residual:.1e} F_max"
    );
    assert!(compared > 5000);
    assert!(worst < 1e-6, "{worst}");
}
