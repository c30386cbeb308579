//! The force–length–velocity and tendon curves: CEINMS-style splines through point sets,
//! OpenSim's Thelen2003 closed forms, or OpenSim's Millard2012 quintic Bézier curves.

mod bezier;
mod millard;
mod packed;
mod spline;
mod thelen;

use std::sync::Arc;

pub use millard::{CurveShape, MILLARD_MIN_DAMPING, Millard2012Curves, Millard2012Parameters};
pub use spline::{
    CEINMS_ACTIVE_FORCE_LENGTH, CEINMS_END_CONDITION, CEINMS_FORCE_VELOCITY,
    CEINMS_PASSIVE_FORCE_LENGTH, CEINMS_TENDON_FORCE_STRAIN, PointSet, SplineCurves,
};
pub use thelen::{Thelen2003Curves, Thelen2003Parameters};

/// Which of the four curves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Curve {
    Active,
    Passive,
    Velocity,
    Tendon,
}

/// The spline interval each curve used last, per MTU: consecutive evaluations of one MTU stay
/// in the same intervals, and a hit skips the search.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CurveHints(pub(crate) [u8; 4]);

/// A complete curve set. Each evaluation returns the value and its slope, so the equilibrium
/// solver can take Newton steps. Spline sets are shared (`Arc`): 34 MTUs with the CEINMS
/// defaults hold one copy.
#[derive(Debug, Clone, PartialEq)]
pub enum CurveSet {
    /// Interpolating splines through point sets (CEINMS's curves by default).
    Spline(Arc<SplineCurves>),
    /// Thelen (2003) as OpenSim's `Thelen2003Muscle` computes it; its force–velocity
    /// multiplier depends on activation.
    Thelen2003(Thelen2003Curves),
    /// Millard (2012) as OpenSim's `Millard2012EquilibriumMuscle` builds its curves: quintic
    /// Bézier segments from each muscle's properties (shared behind an `Arc`).
    Millard2012(Arc<Millard2012Curves>),
}

impl CurveSet {
    /// CEINMS's default curves (SPEC §7), built as CEINMS builds them.
    pub fn ceinms_default() -> Self {
        CurveSet::Spline(Arc::new(SplineCurves::ceinms_default()))
    }

    /// Thelen2003 with the given constants (validated).
    pub fn thelen2003(parameters: Thelen2003Parameters) -> crate::Result<Self> {
        Ok(CurveSet::Thelen2003(Thelen2003Curves::new(parameters)?))
    }

    /// Millard2012 with the given properties, adjusted as OpenSim adjusts them for a damped
    /// (`damped`: fibre damping ≥ [`MILLARD_MIN_DAMPING`]) or undamped muscle, then validated.
    pub fn millard2012(parameters: Millard2012Parameters, damped: bool) -> crate::Result<Self> {
        Ok(CurveSet::Millard2012(Arc::new(Millard2012Curves::new(
            millard::in_use(&parameters, damped),
        )?)))
    }

    /// Active force–length multiplier and slope at normalised fibre length `x`.
    #[inline]
    pub fn active_force_length(&self, x: f64) -> (f64, f64) {
        match self {
            CurveSet::Spline(c) => c.active_force_length(x),
            CurveSet::Thelen2003(c) => c.active_force_length(x),
            CurveSet::Millard2012(c) => c.active_force_length(x),
        }
    }

    /// Passive force–length multiplier and slope at normalised fibre length `x`.
    #[inline]
    pub fn passive_force_length(&self, x: f64) -> (f64, f64) {
        match self {
            CurveSet::Spline(c) => c.passive_force_length(x),
            CurveSet::Thelen2003(c) => c.passive_force_length(x),
            CurveSet::Millard2012(c) => c.passive_force_length(x),
        }
    }

    /// Force–velocity multiplier and slope `∂/∂ṽ` at normalised velocity `x` (negative =
    /// shortening) and activation `a` (used by Thelen2003 only).
    #[inline]
    pub fn force_velocity(&self, x: f64, activation: f64) -> (f64, f64) {
        match self {
            CurveSet::Spline(c) => c.force_velocity(x),
            CurveSet::Thelen2003(c) => c.force_velocity(x, activation),
            CurveSet::Millard2012(c) => c.force_velocity(x),
        }
    }

    /// Normalised tendon force and slope at tendon strain `x`.
    #[inline]
    pub fn tendon_force_strain(&self, x: f64) -> (f64, f64) {
        match self {
            CurveSet::Spline(c) => c.tendon_force_strain(x),
            CurveSet::Thelen2003(c) => c.tendon_force_strain(x),
            CurveSet::Millard2012(c) => c.tendon_force_strain(x),
        }
    }

    /// One curve at `x` (and activation `a` for force–velocity), using and updating `hints`.
    #[inline(always)]
    pub(crate) fn eval(&self, curve: Curve, x: f64, a: f64, hints: &mut CurveHints) -> (f64, f64) {
        match self {
            CurveSet::Spline(c) => c.hinted(curve, x, hints),
            CurveSet::Thelen2003(c) => match curve {
                Curve::Active => c.active_force_length(x),
                Curve::Passive => c.passive_force_length(x),
                Curve::Velocity => c.force_velocity(x, a),
                Curve::Tendon => c.tendon_force_strain(x),
            },
            CurveSet::Millard2012(c) => match curve {
                Curve::Active => c.active_force_length(x),
                Curve::Passive => c.passive_force_length(x),
                Curve::Velocity => c.force_velocity(x),
                Curve::Tendon => c.tendon_force_strain(x),
            },
        }
    }
}
