//! The force-curve properties of the muscle classes whose curves Impulso computes, as a
//! `.osim` states them (OpenSim 4.6's defaults for those it leaves out).

use serde::{Deserialize, Serialize};

pub use impulso_core::millard::{CurveShape, Millard2012Parameters};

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

/// The curve properties of a `Millard2012EquilibriumMuscle`: its `ActiveForceLengthCurve`,
/// `ForceVelocityCurve`, `FiberForceLengthCurve` and `TendonForceLengthCurve` children, and its
/// `fiber_damping` (which selects OpenSim's damped or undamped curve adjustments). Written as
/// one object: `fiber_damping`, then the curves' properties.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Millard2012Properties {
    /// `fiber_damping` (default 0.1).
    pub fiber_damping: f64,
    /// The four curves' properties (OpenSim's names; its defaults when a child is absent).
    #[serde(flatten)]
    pub curves: Millard2012Parameters,
}

impl Millard2012Properties {
    /// OpenSim 4.6's defaults (each curve's `constructProperties`).
    pub const OPENSIM_DEFAULT: Millard2012Properties = Millard2012Properties {
        fiber_damping: 0.1,
        curves: Millard2012Parameters::OPENSIM_DEFAULT,
    };
}
