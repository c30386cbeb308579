//! The curve properties of `Thelen2003Muscle` and `Millard2012EquilibriumMuscle` elements.

use roxmltree::Node;

use crate::curves::{CurveShape, Millard2012Properties, MuscleCurves, Thelen2003Properties};
use crate::error::Result;
use crate::xml::{Source, child};

/// The curve properties of `muscle` when its class is one Impulso computes, else `None`.
pub(super) fn read_curves(
    src: &Source<'_, '_>,
    muscle: Node<'_, '_>,
    class: &str,
    what: &str,
) -> Result<Option<MuscleCurves>> {
    match class {
        "Thelen2003Muscle" => {
            let mut p = Thelen2003Properties::OPENSIM_DEFAULT;
            for (name, value) in p.fields() {
                *value = src.number_child(muscle, name, what, *value)?;
            }
            Ok(Some(MuscleCurves::Thelen2003(p)))
        }
        "Millard2012EquilibriumMuscle" => {
            Ok(Some(MuscleCurves::Millard2012(millard(src, muscle, what)?)))
        }
        _ => Ok(None),
    }
}

fn millard(
    src: &Source<'_, '_>,
    muscle: Node<'_, '_>,
    what: &str,
) -> Result<Millard2012Properties> {
    let mut p = Millard2012Properties::OPENSIM_DEFAULT;
    p.fiber_damping = src.number_child(muscle, "fiber_damping", what, p.fiber_damping)?;
    // Each curve child's numbers (every one takes its default when the child is absent).
    let numbers = |curve: &str, fields: &mut [(&str, &mut f64)]| -> Result<()> {
        let node = child(muscle, curve);
        for (field, value) in fields.iter_mut() {
            if let Some(n) = node {
                **value = src.number_child(n, field, &format!("{what}, {curve}"), **value)?;
            }
        }
        Ok(())
    };
    numbers(
        "ActiveForceLengthCurve",
        &mut [
            (
                "min_norm_active_fiber_length",
                &mut p.curves.min_norm_active_fiber_length,
            ),
            (
                "transition_norm_fiber_length",
                &mut p.curves.transition_norm_fiber_length,
            ),
            (
                "max_norm_active_fiber_length",
                &mut p.curves.max_norm_active_fiber_length,
            ),
            (
                "shallow_ascending_slope",
                &mut p.curves.shallow_ascending_slope,
            ),
            ("minimum_value", &mut p.curves.minimum_value),
        ],
    )?;
    numbers(
        "ForceVelocityCurve",
        &mut [
            (
                "concentric_slope_at_vmax",
                &mut p.curves.concentric_slope_at_vmax,
            ),
            (
                "concentric_slope_near_vmax",
                &mut p.curves.concentric_slope_near_vmax,
            ),
            ("isometric_slope", &mut p.curves.isometric_slope),
            (
                "eccentric_slope_at_vmax",
                &mut p.curves.eccentric_slope_at_vmax,
            ),
            (
                "eccentric_slope_near_vmax",
                &mut p.curves.eccentric_slope_near_vmax,
            ),
            (
                "max_eccentric_velocity_force_multiplier",
                &mut p.curves.max_eccentric_velocity_force_multiplier,
            ),
            ("concentric_curviness", &mut p.curves.concentric_curviness),
            ("eccentric_curviness", &mut p.curves.eccentric_curviness),
        ],
    )?;
    let c = "FiberForceLengthCurve";
    numbers(
        c,
        &mut [
            (
                "strain_at_zero_force",
                &mut p.curves.passive_strain_at_zero_force,
            ),
            (
                "strain_at_one_norm_force",
                &mut p.curves.passive_strain_at_one_norm_force,
            ),
        ],
    )?;
    p.curves.passive_shape = shape(
        src,
        child(muscle, c),
        what,
        c,
        [
            "stiffness_at_low_force",
            "stiffness_at_one_norm_force",
            "curviness",
        ],
    )?;
    let c = "TendonForceLengthCurve";
    numbers(
        c,
        &mut [(
            "strain_at_one_norm_force",
            &mut p.curves.tendon_strain_at_one_norm_force,
        )],
    )?;
    p.curves.tendon_shape = shape(
        src,
        child(muscle, c),
        what,
        c,
        [
            "norm_force_at_toe_end",
            "stiffness_at_one_norm_force",
            "curviness",
        ],
    )?;
    Ok(p)
}

/// The three optional shape properties of a curve: all or none, as OpenSim requires.
fn shape(
    src: &Source<'_, '_>,
    curve: Option<Node<'_, '_>>,
    what: &str,
    name: &str,
    fields: [&str; 3],
) -> Result<Option<CurveShape>> {
    let Some(node) = curve else {
        return Ok(None);
    };
    let given = fields.map(|f| child(node, f).is_some());
    if given.iter().all(|g| !g) {
        return Ok(None);
    }
    if let Some(missing) = fields.iter().zip(given).find(|(_, g)| !g) {
        return Err(src.error(
            node,
            format!(
                "{what}, {name}: '{}' is missing; OpenSim takes {} all together or none",
                missing.0,
                fields.join(", ")
            ),
        ));
    }
    let context = format!("{what}, {name}");
    let v = |f: &str| src.number_child(node, f, &context, 0.0);
    Ok(Some(CurveShape {
        low: v(fields[0])?,
        stiffness_at_one_norm_force: v(fields[1])?,
        curviness: v(fields[2])?,
    }))
}
