//! Properties that hold for any pose: the analytic moment arm is the derivative of the
//! length, and moving the whole leg rigidly changes no length.

use impulso_core::ids::gait2392;
use impulso_osim::Model;
use proptest::prelude::*;

use crate::gait2392_model;

/// The six right-leg DOFs within their gait2392 ranges (degrees → radians).
fn leg_pose() -> impl Strategy<Value = [f64; 6]> {
    (
        -30.0..120.0f64,
        -50.0..30.0f64,
        -40.0..40.0f64,
        -120.0..10.0f64,
        -40.0..30.0f64,
        -20.0..20.0f64,
    )
        .prop_map(|(a, b, c, d, e, f)| [a, b, c, d, e, f].map(f64::to_radians))
}

fn with_leg(model: &Model, leg: &[f64; 6]) -> Vec<f64> {
    let mut q = model.default_coordinates();
    for (dof, value) in gait2392::DOFS.iter().zip(leg) {
        q[model.coordinate_index(dof.0).unwrap()] = *value;
    }
    q
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// r = −∂l/∂q against a central difference (h = 1e-6 rad: truncation ~1e-13 m, round-off
    /// ~1e-10 m), away from the conditional path points' switches.
    #[test]
    fn moment_arms_are_minus_the_length_derivative(leg in leg_pose()) {
        let model = gait2392_model();
        let muscles: Vec<&str> = gait2392::MTUS.iter().map(|m| m.0).collect();
        let dofs: Vec<&str> = gait2392::DOFS.iter().map(|d| d.0).collect();
        let mut eval = model.evaluator(&muscles, &dofs).unwrap();
        let q = with_leg(&model, &leg);
        let frame = eval.evaluate(&q).unwrap();
        let (lengths, arms) = (frame.lengths().to_vec(), frame.moment_arms().to_vec());
        let h = 1e-6;
        for (c, dof) in dofs.iter().enumerate() {
            let slot = model.coordinate_index(dof).unwrap();
            let mut shifted = q.clone();
            shifted[slot] = q[slot] + h;
            let plus = eval.evaluate(&shifted).unwrap().lengths().to_vec();
            shifted[slot] = q[slot] - h;
            let minus = eval.evaluate(&shifted).unwrap().lengths().to_vec();
            for m in 0..muscles.len() {
                let curvature = (plus[m] - 2.0 * lengths[m] + minus[m]).abs();
                if curvature > 1e-9 {
                    continue; // a conditional point switched within ±h
                }
                let numeric = -(plus[m] - minus[m]) / (2.0 * h);
                prop_assert!(
                    (arms[m * dofs.len() + c] - numeric).abs() < 1e-8,
                    "{} about {}: analytic {} numeric {}", muscles[m], dof, arms[m * dofs.len() + c], numeric
                );
            }
        }
    }

    /// The pelvis carries the whole leg: its six coordinates move every path rigidly.
    #[test]
    fn pelvis_motion_changes_no_length(
        leg in leg_pose(),
        pelvis in proptest::array::uniform6(-1.0..1.0f64),
    ) {
        let model = gait2392_model();
        let muscles: Vec<&str> = gait2392::MTUS.iter().map(|m| m.0).collect();
        let pelvis_names = ["pelvis_tilt", "pelvis_list", "pelvis_rotation", "pelvis_tx", "pelvis_ty", "pelvis_tz"];
        let mut eval = model.evaluator(&muscles, &pelvis_names).unwrap();
        let q = with_leg(&model, &leg);
        let still = eval.evaluate(&q).unwrap().lengths().to_vec();
        let mut moved = q.clone();
        for (name, value) in pelvis_names.iter().zip(pelvis) {
            moved[model.coordinate_index(name).unwrap()] += value;
        }
        let frame = eval.evaluate(&moved).unwrap();
        let (lengths, arms) = (frame.lengths().to_vec(), frame.moment_arms().to_vec());
        for m in 0..muscles.len() {
            prop_assert!((lengths[m] - still[m]).abs() < 1e-12);
            for c in 0..pelvis_names.len() {
                prop_assert_eq!(arms[m * pelvis_names.len() + c], 0.0);
                prop_assert!(!eval.spans(m, c));
            }
        }
    }
}
