//! The properties of OpenSim's `Millard2012EquilibriumMuscle` curves, as plain data: what
//! `impulso-osim` reads from an `.osim` and `impulso-hill` builds the curves from (one
//! definition for both; `impulso_hill::Millard2012Curves` checks and evaluates them).

/// The fitted shape of a passive or tendon curve, when the `.osim` gives all three optional
/// properties (OpenSim requires all or none).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct CurveShape {
    /// `stiffness_at_low_force` (passive) or `norm_force_at_toe_end` (tendon).
    pub low: f64,
    /// `stiffness_at_one_norm_force`.
    pub stiffness_at_one_norm_force: f64,
    /// `curviness`, in `[0, 1]`.
    pub curviness: f64,
}

/// The properties of the four curves of a `Millard2012EquilibriumMuscle` (OpenSim's names),
/// as the `.osim` gives them (serialised under those names, the two shapes left out when
/// `None`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Millard2012Parameters {
    /// `ActiveForceLengthCurve/min_norm_active_fiber_length`.
    pub min_norm_active_fiber_length: f64,
    /// `ActiveForceLengthCurve/transition_norm_fiber_length`.
    pub transition_norm_fiber_length: f64,
    /// `ActiveForceLengthCurve/max_norm_active_fiber_length`.
    pub max_norm_active_fiber_length: f64,
    /// `ActiveForceLengthCurve/shallow_ascending_slope`.
    pub shallow_ascending_slope: f64,
    /// `ActiveForceLengthCurve/minimum_value`.
    pub minimum_value: f64,
    /// `ForceVelocityCurve/concentric_slope_at_vmax`.
    pub concentric_slope_at_vmax: f64,
    /// `ForceVelocityCurve/concentric_slope_near_vmax`.
    pub concentric_slope_near_vmax: f64,
    /// `ForceVelocityCurve/isometric_slope`.
    pub isometric_slope: f64,
    /// `ForceVelocityCurve/eccentric_slope_at_vmax`.
    pub eccentric_slope_at_vmax: f64,
    /// `ForceVelocityCurve/eccentric_slope_near_vmax`.
    pub eccentric_slope_near_vmax: f64,
    /// `ForceVelocityCurve/max_eccentric_velocity_force_multiplier`.
    pub max_eccentric_velocity_force_multiplier: f64,
    /// `ForceVelocityCurve/concentric_curviness`.
    pub concentric_curviness: f64,
    /// `ForceVelocityCurve/eccentric_curviness`.
    pub eccentric_curviness: f64,
    /// `FiberForceLengthCurve/strain_at_zero_force`.
    pub passive_strain_at_zero_force: f64,
    /// `FiberForceLengthCurve/strain_at_one_norm_force`.
    pub passive_strain_at_one_norm_force: f64,
    /// `FiberForceLengthCurve`'s `stiffness_at_low_force`, `stiffness_at_one_norm_force` and
    /// `curviness`; `None`: OpenSim's fitted curve (0.2, 2/(e1 − e0), 0.75).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub passive_shape: Option<CurveShape>,
    /// `TendonForceLengthCurve/strain_at_one_norm_force`.
    pub tendon_strain_at_one_norm_force: f64,
    /// `TendonForceLengthCurve`'s `norm_force_at_toe_end`, `stiffness_at_one_norm_force` and
    /// `curviness`; `None`: OpenSim's fitted curve (2/3, 1.375/e0, 0.5).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub tendon_shape: Option<CurveShape>,
}

impl Millard2012Parameters {
    /// OpenSim 4.6's defaults for a new `Millard2012EquilibriumMuscle` (each curve's
    /// `constructProperties`).
    pub const OPENSIM_DEFAULT: Millard2012Parameters = Millard2012Parameters {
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
