//! The force-curve properties of the muscle classes whose curves Impulso computes, as a
//! `.osim` states them (OpenSim 4.6's defaults for those it leaves out).

use serde::{Deserialize, Serialize};

/// A muscle's curve properties, by class.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MuscleCurves {
    /// `Thelen2003Muscle`.
    Thelen2003(Thelen2003Properties),
    /// `Millard2012EquilibriumMuscle`.
    Millard2012(Millard2012Properties),
}

/// The curve properties of a `Thelen2003Muscle` (OpenSim's property names).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
pub struct Thelen2003Properties {
    /// `FmaxTendonStrain` (default 0.04).
    pub FmaxTendonStrain: f64,
    /// `FmaxMuscleStrain` (default 0.6).
    pub FmaxMuscleStrain: f64,
    /// `KshapeActive` (default 0.45).
    pub KshapeActive: f64,
    /// `KshapePassive` (default 5).
    pub KshapePassive: f64,
    /// `Af` (default 0.25).
    pub Af: f64,
    /// `Flen` (default 1.4).
    pub Flen: f64,
    /// `fv_linear_extrap_threshold` (default 0.95).
    pub fv_linear_extrap_threshold: f64,
}

impl Thelen2003Properties {
    /// OpenSim 4.6's defaults.
    pub const OPENSIM_DEFAULT: Thelen2003Properties = Thelen2003Properties {
        FmaxTendonStrain: 0.04,
        FmaxMuscleStrain: 0.6,
        KshapeActive: 0.45,
        KshapePassive: 5.0,
        Af: 0.25,
        Flen: 1.4,
        fv_linear_extrap_threshold: 0.95,
    };

    /// (property, default) in declaration order.
    pub(crate) fn fields(&mut self) -> [(&'static str, &mut f64); 7] {
        [
            ("FmaxTendonStrain", &mut self.FmaxTendonStrain),
            ("FmaxMuscleStrain", &mut self.FmaxMuscleStrain),
            ("KshapeActive", &mut self.KshapeActive),
            ("KshapePassive", &mut self.KshapePassive),
            ("Af", &mut self.Af),
            ("Flen", &mut self.Flen),
            (
                "fv_linear_extrap_threshold",
                &mut self.fv_linear_extrap_threshold,
            ),
        ]
    }
}

/// The optional shape of a `FiberForceLengthCurve` or `TendonForceLengthCurve`: OpenSim takes
/// all three properties or none (then its fitted curve).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurveShape {
    /// `stiffness_at_low_force` (passive) or `norm_force_at_toe_end` (tendon).
    pub low: f64,
    /// `stiffness_at_one_norm_force`.
    pub stiffness_at_one_norm_force: f64,
    /// `curviness`.
    pub curviness: f64,
}

/// The curve properties of a `Millard2012EquilibriumMuscle`: its `ActiveForceLengthCurve`,
/// `ForceVelocityCurve`, `FiberForceLengthCurve` and `TendonForceLengthCurve` children, and its
/// `fiber_damping` (which selects OpenSim's damped or undamped curve adjustments).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Millard2012Properties {
    /// `fiber_damping` (default 0.1).
    pub fiber_damping: f64,
    /// `ActiveForceLengthCurve/min_norm_active_fiber_length` (default 0.4441).
    pub min_norm_active_fiber_length: f64,
    /// `ActiveForceLengthCurve/transition_norm_fiber_length` (default 0.73).
    pub transition_norm_fiber_length: f64,
    /// `ActiveForceLengthCurve/max_norm_active_fiber_length` (default 1.8123).
    pub max_norm_active_fiber_length: f64,
    /// `ActiveForceLengthCurve/shallow_ascending_slope` (default 0.8616).
    pub shallow_ascending_slope: f64,
    /// `ActiveForceLengthCurve/minimum_value` (default 0.1).
    pub minimum_value: f64,
    /// `ForceVelocityCurve/concentric_slope_at_vmax` (default 0).
    pub concentric_slope_at_vmax: f64,
    /// `ForceVelocityCurve/concentric_slope_near_vmax` (default 0.25).
    pub concentric_slope_near_vmax: f64,
    /// `ForceVelocityCurve/isometric_slope` (default 5).
    pub isometric_slope: f64,
    /// `ForceVelocityCurve/eccentric_slope_at_vmax` (default 0).
    pub eccentric_slope_at_vmax: f64,
    /// `ForceVelocityCurve/eccentric_slope_near_vmax` (default 0.15).
    pub eccentric_slope_near_vmax: f64,
    /// `ForceVelocityCurve/max_eccentric_velocity_force_multiplier` (default 1.4).
    pub max_eccentric_velocity_force_multiplier: f64,
    /// `ForceVelocityCurve/concentric_curviness` (default 0.6).
    pub concentric_curviness: f64,
    /// `ForceVelocityCurve/eccentric_curviness` (default 0.9).
    pub eccentric_curviness: f64,
    /// `FiberForceLengthCurve/strain_at_zero_force` (default 0).
    pub passive_strain_at_zero_force: f64,
    /// `FiberForceLengthCurve/strain_at_one_norm_force` (default 0.7).
    pub passive_strain_at_one_norm_force: f64,
    /// `FiberForceLengthCurve`'s `stiffness_at_low_force`, `stiffness_at_one_norm_force`,
    /// `curviness` (default: none, OpenSim's fitted curve).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub passive_shape: Option<CurveShape>,
    /// `TendonForceLengthCurve/strain_at_one_norm_force` (default 0.049).
    pub tendon_strain_at_one_norm_force: f64,
    /// `TendonForceLengthCurve`'s `norm_force_at_toe_end`, `stiffness_at_one_norm_force`,
    /// `curviness` (default: none, OpenSim's fitted curve).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tendon_shape: Option<CurveShape>,
}

impl Millard2012Properties {
    /// OpenSim 4.6's defaults (each curve's `constructProperties`).
    pub const OPENSIM_DEFAULT: Millard2012Properties = Millard2012Properties {
        fiber_damping: 0.1,
        min_norm_active_fiber_length: 0.47 - 0.0259,
        transition_norm_fiber_length: 0.73,
        max_norm_active_fiber_length: 1.8123,
        shallow_ascending_slope: 0.8616,
        minimum_value: 0.1,
        concentric_slope_at_vmax: 0.0,
        concentric_slope_near_vmax: 0.25,
        isometric_slope: 5.0,
        eccentric_slope_at_vmax: 0.0,
        eccentric_slope_near_vmax: 0.15,
        max_eccentric_velocity_force_multiplier: 1.4,
        concentric_curviness: 0.6,
        eccentric_curviness: 0.9,
        passive_strain_at_zero_force: 0.0,
        passive_strain_at_one_norm_force: 0.7,
        passive_shape: None,
        tendon_strain_at_one_norm_force: 0.049,
        tendon_shape: None,
    };
}
