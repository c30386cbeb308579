//! OpenSim 4.6's Thelen2003Muscle (an independent reference): static equilibria of the 34
//! gait2392 MTUs at 18 poses × 8 activations, and the fibre and tendon forces along four
//! dynamic runs.

use std::collections::HashMap;

use impulso_hill::{CurveSet, Mtu, MtuOptions, MtuParameters, Status, Thelen2003Parameters};
use impulso_io::csv::{Table, parse_table, read_table};

use crate::common::fixtures;

/// gait2392's MTUs as OpenSim's Thelen2003Muscle: γ = 0, no damping, strength 1.
fn thelen_mtus() -> HashMap<String, Mtu> {
    let t = read_table(fixtures().join("opensim-reference/muscle_params_gait2392.csv")).unwrap();
    let col = |name: &str| t.column(name).unwrap();
    let names = t.text_column("osim_name").unwrap();
    let teams = t.text_column("team_name").unwrap();
    let (f0, lopt, lts, phi) = (
        col("max_isometric_force_N"),
        col("optimal_fiber_length_m"),
        col("tendon_slack_length_m"),
        col("pennation_angle_at_optimal_rad"),
    );
    let vmax = col("max_contraction_velocity_Lopt_per_s");
    let (e0, em, ka, kp, af, flen, thr, max_pen) = (
        col("thelen_FmaxTendonStrain"),
        col("thelen_FmaxMuscleStrain"),
        col("thelen_KshapeActive"),
        col("thelen_KshapePassive"),
        col("thelen_Af"),
        col("thelen_Flen"),
        col("thelen_fv_linear_extrap_threshold"),
        col("thelen_maximum_pennation_angle_rad"),
    );
    let mut mtus = HashMap::new();
    for i in 0..t.len() {
        let params = MtuParameters::new(names[i], f0[i], lopt[i], lts[i], phi[i])
            .with_max_contraction_velocity(vmax[i])
            .with_optimal_length_change(0.0);
        let curves = CurveSet::thelen2003(Thelen2003Parameters {
            fmax_tendon_strain: e0[i],
            fmax_muscle_strain: em[i],
            kshape_active: ka[i],
            kshape_passive: kp[i],
            af: af[i],
            flen: flen[i],
            fv_linear_extrap_threshold: thr[i],
        })
        .unwrap();
        let mut options = MtuOptions::opensim_thelen2003();
        options.equilibrium.maximum_pennation_angle = max_pen[i];
        let mtu = Mtu::new(params, curves, options).unwrap();
        mtus.insert(teams[i].to_string(), mtu.clone());
        mtus.insert(names[i].to_string(), mtu);
    }
    mtus
}

#[test]
fn static_equilibrium_matches_opensim_thelen2003() {
    let mtus = thelen_mtus();
    let t = read_table(fixtures().join("opensim-reference/equilibrium_thelen2003_gait2392.csv"))
        .unwrap();
    assert_eq!(t.len(), 18 * 8 * 34);
    let teams = t.text_column("team_name").unwrap();
    let col = |name: &str| t.column(name).unwrap();
    let (a, lmt, lm, ft, phi, strain) = (
        col("activation"),
        col("mtu_length_m"),
        col("fiber_length_m"),
        col("tendon_force_N"),
        col("pennation_angle_rad"),
        col("tendon_strain"),
    );
    let mut worst = [0.0_f64; 4];
    let mut at_bound = 0;
    for i in 0..t.len() {
        let mtu = &mtus[teams[i]];
        let out = mtu.static_equilibrium(lmt[i], a[i]).unwrap();
        if out.status == Status::NoRoot {
            at_bound += 1; // OpenSim: "fiber at its minimum length"
        } else {
            assert_eq!(out.status, Status::Converged, "row {i}");
        }
        let row = format!("row {} ({} a = {})", i + 2, teams[i], a[i]);
        let checks = [
            ("fibre length", out.fiber_length, lm[i], 1e-6, 1e-12),
            ("tendon force", out.tendon_force, ft[i], 1e-6, 1e-9),
            ("pennation", out.fiber.pennation_angle, phi[i], 1e-6, 1e-9),
            ("tendon strain", out.tendon_strain, strain[i], 1e-4, 1e-9),
        ];
        for (w, (what, ours, reference, rel, abs)) in worst.iter_mut().zip(checks) {
            let d = (ours - reference).abs();
            assert!(
                d <= rel * reference.abs() + abs,
                "{row}: {what} ours {ours} OpenSim {reference}"
            );
            if reference.abs() > 0.0 {
                *w = w.max(d / reference.abs());
            }
        }
    }
    // Only semimem at knee −90° (MTU shorter than its tendon slack length) has no equilibrium:
    // its fibre sits at the minimum length, as OpenSim leaves it.
    assert_eq!(at_bound, 8);
    println!(
        "Thelen2003 static equilibrium vs OpenSim 4.6 ({} rows): worst relative difference \
         fibre length {:.1e}, tendon force {:.1e}, pennation {:.1e}, tendon strain {:.1e}",
        t.len(),
        worst[0],
        worst[1],
        worst[2],
        worst[3]
    );
}

fn dynamic_run(file: &str) -> (String, Table) {
    let path = fixtures().join("hill").join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    let comment = text.lines().next().unwrap();
    let name = comment
        .split("params of gait2392 ")
        .nth(1)
        .unwrap()
        .split(';')
        .next()
        .unwrap()
        .to_string();
    let body: String = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| format!("{l}\n"))
        .collect();
    (name, parse_table(&body, &path).unwrap())
}

#[test]
fn fiber_and_tendon_forces_match_opensim_dynamic_runs() {
    let mtus = thelen_mtus();
    let mut worst = [0.0_f64; 3];
    for m in ["sol", "vaslat", "tibant", "gasmed"] {
        let (name, t) = dynamic_run(&format!("dynamic_thelen2003_{m}.csv"));
        let mtu = &mtus[&name];
        let col = |c: &str| t.column(c).unwrap();
        let (lmt, a, lm, vm, ft, active, passive) = (
            col("mtu_length_m"),
            col("activation"),
            col("fiber_length_m"),
            col("fiber_velocity_m_per_s"),
            col("tendon_force_N"),
            col("active_fiber_force_N"),
            col("passive_fiber_force_N"),
        );
        let fmax = mtu.parameters().max_isometric_force;
        for i in 0..t.len() {
            let out = mtu.evaluate(lmt[i], lm[i], vm[i], a[i]).unwrap();
            let checks = [
                ("active fibre force", out.fiber.active, active[i]),
                ("passive fibre force", out.fiber.passive, passive[i]),
                ("tendon force", out.tendon_force, ft[i]),
            ];
            for (w, (what, ours, reference)) in worst.iter_mut().zip(checks) {
                let d = (ours - reference).abs();
                assert!(
                    d <= 1e-5 * reference.abs() + 1e-7 * fmax,
                    "{name} t = {}: {what} ours {ours} OpenSim {reference}",
                    t.rows()[i][0]
                );
                if reference.abs() > 1e-3 * fmax {
                    *w = w.max(d / reference.abs());
                }
            }
            // OpenSim integrated an equilibrium model: fibre along tendon = tendon force.
            assert!((out.fiber.along_tendon - ft[i]).abs() <= 1e-5 * ft[i].abs() + 1e-7 * fmax);
        }
    }
    println!(
        "Thelen2003 dynamic runs vs OpenSim 4.6: worst relative difference active {:.1e}, \
         passive {:.1e}, tendon {:.1e}",
        worst[0], worst[1], worst[2]
    );
}
