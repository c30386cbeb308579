//! Muscle curve properties: the Millard2012 properties of the scaled Rajagopal subject against
//! the values OpenSim 4.6 reports for them (`fixtures/hill/millard2012_params_*.csv`, written
//! by OpenSim), the Thelen2003 ones of gait2392, defaults, and the all-or-none rule.

use impulso_io::csv::read_table;
use impulso_osim::{Millard2012Properties, Model, MuscleCurves, Thelen2003Properties};

use crate::{fixtures, gait2392_model};

fn scaled_subject() -> Model {
    let path = fixtures().join("osim/wrap/subject_scaled_walk.osim");
    Model::parse(&std::fs::read_to_string(&path).unwrap(), &path).unwrap()
}

#[test]
fn millard_properties_are_those_opensim_reads() {
    let model = scaled_subject();
    let t = read_table(fixtures().join("hill/millard2012_params_subject_scaled_walk.csv")).unwrap();
    let names = t.text_column("name").unwrap();
    assert_eq!(names.len(), 40);
    for (i, name) in names.iter().enumerate() {
        let m = model.muscle(name).unwrap();
        let Some(MuscleCurves::Millard2012(muscle)) = m.curves else {
            panic!("{name}: no Millard2012 properties");
        };
        let p = muscle.curves;
        let c = |f: &str| t.column(f).unwrap()[i];
        // The properties OpenSim does not adjust on finalising (this model is damped, and its
        // minimum value and end slopes are already 0, so these are all of them).
        let pairs = [
            (muscle.fiber_damping, c("fiber_damping")),
            (
                p.min_norm_active_fiber_length,
                c("min_norm_active_fiber_length"),
            ),
            (
                p.transition_norm_fiber_length,
                c("transition_norm_fiber_length"),
            ),
            (
                p.max_norm_active_fiber_length,
                c("max_norm_active_fiber_length"),
            ),
            (p.shallow_ascending_slope, c("shallow_ascending_slope")),
            (p.minimum_value, c("minimum_value")),
            (p.concentric_slope_at_vmax, c("concentric_slope_at_vmax")),
            (
                p.concentric_slope_near_vmax,
                c("concentric_slope_near_vmax"),
            ),
            (p.isometric_slope, c("isometric_slope")),
            (p.eccentric_slope_at_vmax, c("eccentric_slope_at_vmax")),
            (p.eccentric_slope_near_vmax, c("eccentric_slope_near_vmax")),
            (
                p.max_eccentric_velocity_force_multiplier,
                c("max_eccentric_velocity_force_multiplier"),
            ),
            (p.concentric_curviness, c("concentric_curviness")),
            (p.eccentric_curviness, c("eccentric_curviness")),
            (
                p.passive_strain_at_zero_force,
                c("passive_strain_at_zero_force"),
            ),
            (
                p.passive_strain_at_one_norm_force,
                c("passive_strain_at_one_norm_force"),
            ),
            (
                p.tendon_strain_at_one_norm_force,
                c("tendon_strain_at_one_norm_force"),
            ),
        ];
        for (k, (ours, opensim)) in pairs.iter().enumerate() {
            assert!(
                (ours - opensim).abs() < 1e-12,
                "{name} property #{k}: {ours} vs {opensim}"
            );
        }
        // The file states no optional shape: OpenSim's fitted curves.
        assert_eq!((p.passive_shape, p.tendon_shape), (None, None));
        assert_eq!(
            m.ignore_tendon_compliance,
            c("ignore_tendon_compliance") == 1.0,
            "{name}"
        );
    }
}

#[test]
fn thelen_properties_of_gait2392() {
    let model = gait2392_model();
    let m = model.muscle("soleus_r").unwrap();
    let Some(MuscleCurves::Thelen2003(p)) = m.curves else {
        panic!("no Thelen2003 properties");
    };
    // gait2392_thelen2003muscle.osim's values (the Thelen2003 hill tests use them too).
    assert_eq!(
        p,
        Thelen2003Properties {
            FmaxTendonStrain: 0.033,
            FmaxMuscleStrain: 0.6,
            KshapeActive: 0.5,
            KshapePassive: 4.0,
            Af: 0.3,
            Flen: 1.8,
            fv_linear_extrap_threshold: 0.95,
        }
    );
}

fn one_muscle(body: &str) -> std::result::Result<Model, impulso_osim::OsimError> {
    let text = format!(
        r#"<OpenSimDocument Version="40000"><Model name="m"><Ground name="ground"/>
      <BodySet name="bodyset"><objects><Body name="rod"/></objects></BodySet>
      <JointSet name="jointset"><objects><PinJoint name="pin">
        <socket_parent_frame>/ground</socket_parent_frame><socket_child_frame>/bodyset/rod</socket_child_frame>
        <coordinates><Coordinate name="angle"><range>-2 2</range></Coordinate></coordinates>
      </PinJoint></objects></JointSet>
      <ForceSet name="forceset"><objects>
        <Millard2012EquilibriumMuscle name="mus"><GeometryPath name="path"><PathPointSet><objects>
          <PathPoint name="a"><socket_parent_frame>/ground</socket_parent_frame><location>1 0 0</location></PathPoint>
          <PathPoint name="c"><socket_parent_frame>/bodyset/rod</socket_parent_frame><location>0 1 0</location></PathPoint>
        </objects></PathPointSet></GeometryPath>{body}
        </Millard2012EquilibriumMuscle></objects></ForceSet></Model></OpenSimDocument>"#
    );
    Model::parse(&text, "one_muscle.osim")
}

#[test]
fn absent_properties_take_opensim_defaults_and_shapes_are_all_or_none() {
    let m = one_muscle("").unwrap();
    assert_eq!(
        m.muscle("mus").unwrap().curves,
        Some(MuscleCurves::Millard2012(
            Millard2012Properties::OPENSIM_DEFAULT
        ))
    );
    let m = one_muscle(
        "<TendonForceLengthCurve><strain_at_one_norm_force>0.06</strain_at_one_norm_force>\
         <stiffness_at_one_norm_force>30</stiffness_at_one_norm_force>\
         <norm_force_at_toe_end>0.5</norm_force_at_toe_end><curviness>0.4</curviness>\
         </TendonForceLengthCurve>",
    )
    .unwrap();
    let Some(MuscleCurves::Millard2012(muscle)) = m.muscle("mus").unwrap().curves else {
        panic!()
    };
    let p = muscle.curves;
    assert_eq!(p.tendon_strain_at_one_norm_force, 0.06);
    let s = p.tendon_shape.unwrap();
    assert_eq!(
        (s.low, s.stiffness_at_one_norm_force, s.curviness),
        (0.5, 30.0, 0.4)
    );
    let e = one_muscle("<FiberForceLengthCurve><curviness>0.4</curviness></FiberForceLengthCurve>")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("mus")
            && e.contains("FiberForceLengthCurve")
            && e.contains("stiffness_at_low_force"),
        "{e}"
    );
}
