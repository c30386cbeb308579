//! OpenSim 4.6's Millard2012EquilibriumMuscle (an independent reference): static equilibria of
//! the 40 right-leg muscles of the scaled Rajagopal walking subject at 18 poses × 8
//! activations (`scripts/millard_equilibrium_reference.py`).

use std::collections::HashMap;

use impulso_hill::{
    CurveSet, CurveShape, MILLARD_MIN_DAMPING, Millard2012Parameters, Mtu, MtuOptions,
    MtuParameters, Status, TendonModel,
};
use impulso_io::csv::{Table, read_table};

use crate::common::fixtures;

/// A fixture table (its `#` comment line is skipped).
fn table(file: &str) -> Table {
    read_table(fixtures().join("hill").join(file)).unwrap()
}

/// The muscles as OpenSim holds them: γ = 0, strength 1, the file's damping, a rigid tendon
/// where the file ignores tendon compliance.
fn millard_mtus() -> HashMap<String, Mtu> {
    let t = table("millard2012_params_subject_scaled_walk.csv");
    let names = t.text_column("name").unwrap();
    let col = |name: &str| t.column(name).unwrap();
    let mut mtus = HashMap::new();
    for (i, name) in names.iter().enumerate() {
        let c = |name: &str| col(name)[i];
        let params = MtuParameters::new(
            *name,
            c("max_isometric_force"),
            c("optimal_fiber_length"),
            c("tendon_slack_length"),
            c("pennation_angle_at_optimal"),
        )
        .with_max_contraction_velocity(c("max_contraction_velocity"))
        .with_damping(c("fiber_damping"))
        .with_optimal_length_change(0.0);
        let curves = Millard2012Parameters {
            min_norm_active_fiber_length: c("min_norm_active_fiber_length"),
            transition_norm_fiber_length: c("transition_norm_fiber_length"),
            max_norm_active_fiber_length: c("max_norm_active_fiber_length"),
            shallow_ascending_slope: c("shallow_ascending_slope"),
            minimum_value: c("minimum_value"),
            concentric_slope_at_vmax: c("concentric_slope_at_vmax"),
            concentric_slope_near_vmax: c("concentric_slope_near_vmax"),
            isometric_slope: c("isometric_slope"),
            eccentric_slope_at_vmax: c("eccentric_slope_at_vmax"),
            eccentric_slope_near_vmax: c("eccentric_slope_near_vmax"),
            max_eccentric_velocity_force_multiplier: c("max_eccentric_velocity_force_multiplier"),
            concentric_curviness: c("concentric_curviness"),
            eccentric_curviness: c("eccentric_curviness"),
            passive_strain_at_zero_force: c("passive_strain_at_zero_force"),
            passive_strain_at_one_norm_force: c("passive_strain_at_one_norm_force"),
            passive_shape: Some(CurveShape {
                low: c("passive_stiffness_at_low_force"),
                stiffness_at_one_norm_force: c("passive_stiffness_at_one_norm_force"),
                curviness: c("passive_curviness"),
            }),
            tendon_strain_at_one_norm_force: c("tendon_strain_at_one_norm_force"),
            tendon_shape: Some(CurveShape {
                low: c("tendon_norm_force_at_toe_end"),
                stiffness_at_one_norm_force: c("tendon_stiffness_at_one_norm_force"),
                curviness: c("tendon_curviness"),
            }),
        };
        let damped = c("fiber_damping") >= MILLARD_MIN_DAMPING;
        let mut options = MtuOptions::opensim_millard2012(curves.min_norm_active_fiber_length);
        options.equilibrium.maximum_pennation_angle = c("maximum_pennation_angle");
        if c("ignore_tendon_compliance") == 1.0 {
            options.tendon = TendonModel::Rigid;
        }
        let mtu = Mtu::new(
            params,
            CurveSet::millard2012(curves, damped).unwrap(),
            options,
        )
        .unwrap();
        mtus.insert(name.to_string(), mtu);
    }
    mtus
}

#[test]
fn static_equilibrium_matches_opensim_millard2012() {
    let mtus = millard_mtus();
    assert_eq!(mtus.len(), 40);
    let t = table("millard2012_equilibrium_subject_scaled_walk.csv");
    assert_eq!(t.len(), 18 * 8 * 40);
    let names = t.text_column("name").unwrap();
    let col = |name: &str| t.column(name).unwrap();
    let (pose, a, lmt, lm, phi, ft) = (
        col("pose"),
        col("activation"),
        col("mtu_length_m"),
        col("fiber_length_m"),
        col("pennation_angle_rad"),
        col("tendon_force_N"),
    );
    // (relative difference, row) of the worst fibre length, tendon force, pennation.
    let mut worst = [(0.0_f64, 0_usize); 3];
    let mut at_bound = 0;
    for i in 0..t.len() {
        let mtu = &mtus[names[i]];
        let out = mtu.static_equilibrium(lmt[i], a[i]).unwrap();
        if out.status == Status::NoRoot {
            at_bound += 1;
        }
        let row = format!("row {} ({} pose {} a = {})", i + 3, names[i], pose[i], a[i]);
        let checks = [
            ("fibre length", out.fiber_length, lm[i]),
            ("tendon force", out.tendon_force, ft[i]),
            ("pennation", out.fiber.pennation_angle, phi[i]),
        ];
        for (w, (what, ours, reference)) in worst.iter_mut().zip(checks) {
            let d = (ours - reference).abs();
            // 1e-6 relative; a tendon force of zero (a slack tendon) is matched to 1e-9 N.
            assert!(
                d <= 1e-6 * reference.abs() + 1e-9,
                "{row}: {what} ours {ours} OpenSim {reference} ({:?})",
                out.status
            );
            if reference.abs() > 0.0 && d / reference.abs() > w.0 {
                *w = (d / reference.abs(), i);
            }
        }
    }
    let at = |(r, i): (f64, usize)| format!("{r:.1e} ({} pose {} a = {})", names[i], pose[i], a[i]);
    println!(
        "Millard2012 static equilibrium vs OpenSim 4.6 ({} rows, {at_bound} at the minimum \
         fibre length): worst relative difference fibre length {}, tendon force {}, \
         pennation {}",
        t.len(),
        at(worst[0]),
        at(worst[1]),
        at(worst[2])
    );
}
