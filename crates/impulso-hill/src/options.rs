//! Model options: the tendon model, how fibre velocity is estimated, and the equilibrium
//! solver's bracket, tolerance and no-root fallback. Presets reproduce CEINMS and OpenSim.

use crate::{HillError, Result};

/// How the tendon is modelled (with the `serde` feature: `"rigid"`, `"elastic_equilibrium"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
pub enum TendonModel {
    /// Inextensible: `l_t = l_ts`, so `l_m = √((l_opt sin φ0)² + (l_mt − l_ts)²)` (CEINMS
    /// `StiffTendon`).
    Rigid,
    /// Elastic, in equilibrium at every frame: `F_t(l_mt − l_m cos φ) = F_m(l_m, v_m) cos φ`
    /// solved for `l_m` by a warm-started, bracketed and safeguarded Newton iteration, with
    /// `v_m` from the fibre length history (CEINMS `ElasticTendon_BiSec`,
    /// "equilibriumElastic", which uses Brent's method on the whole bracket instead).
    ElasticEquilibrium,
}

/// What an elastic MTU does in a frame where the equilibrium has no root in the bracket (the
/// force error has the same sign at both ends). The output is flagged
/// [`crate::Status::NoRoot`]; no NaN is ever produced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoRootFallback {
    /// Use the rigid-tendon fibre length and compute the frame as a rigid tendon would
    /// (CEINMS: `getFibreLengthStiff`, plus a penalty of 100 in calibration).
    RigidTendon,
    /// Put the fibre at the bracket end it is pushed against (the lower end when the fibre
    /// force exceeds the tendon force everywhere, the upper end in the opposite case) and
    /// report the tendon force there (OpenSim `Thelen2003Muscle`: "fiber at its minimum
    /// length").
    NearestBound,
}

/// Which root finder solves the elastic equilibrium.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RootFinder {
    /// Newton from a warm start (one step on the last frame's linearisation), bracketed and
    /// safeguarded by bisection: the force balance to
    /// [`EquilibriumSettings::force_tolerance`] in about three evaluations.
    Newton,
    /// Brent's method on the whole bracket `[lower, upper] l_opt` (not raised to the
    /// maximum-pennation length), stopping when the fibre length is bracketed to `tolerance`
    /// metres: CEINMS 0.9's `wdbSolve`, so a run takes CEINMS's steps, picks CEINMS's root when
    /// there are several, and stops where CEINMS stops (its default tolerance is 1e-6 m). The
    /// residual is then whatever that tolerance leaves.
    Brent {
        /// Half-width of the final bracket, m (> 0).
        tolerance: f64,
    },
    /// OpenSim 4.6's `Millard2012EquilibriumMuscle::estimateMuscleFiberState` (static):
    /// Newton's method on the fibre length from the length that leaves the tendon 1 % longer
    /// than slack, each step halved until the force error shrinks, the fibre held at the
    /// bracket's lower end, stopping once the error is at most `1e-8 F_max` (OpenSim's
    /// tolerance; [`EquilibriumSettings::force_tolerance`] and the upper end are unused), at
    /// most [`EquilibriumSettings::max_iterations`] steps (OpenSim: 200). It stops where OpenSim
    /// stops, so the fibre length and tendon force agree with `equilibrateMuscles` well
    /// inside that tolerance. A frame whose fibre ends at the lower end without equilibrium
    /// is [`crate::Status::NoRoot`] (OpenSim: "at its minimum fiber length").
    OpenSimMillard,
}

/// The elastic-equilibrium solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EquilibriumSettings {
    /// The root finder.
    pub root_finder: RootFinder,
    /// Lower end of the fibre-length bracket, in optimal fibre lengths (CEINMS: 0.2). The
    /// bracket never goes below the length at [`EquilibriumSettings::maximum_pennation_angle`].
    pub lower_fiber_length: f64,
    /// Upper end of the bracket, in optimal fibre lengths (CEINMS: 2).
    pub upper_fiber_length: f64,
    /// The largest pennation angle a fibre may reach, rad, in `(0, π/2]` (CEINMS: π/2;
    /// OpenSim's `maximum_pennation_angle`: acos 0.1). Sets the shortest admissible fibre,
    /// `l_opt sin φ0 / sin φ_max`.
    pub maximum_pennation_angle: f64,
    /// What to do when the bracket holds no root.
    pub fallback: NoRootFallback,
    /// Stop when the force balance residual is at most this, N (> 0; default 1e-10).
    pub force_tolerance: f64,
    /// Iteration limit of the root finder (≥ 1; default 100). Reaching it is not an error:
    /// the last bracketed iterate is returned with its residual.
    pub max_iterations: u32,
}

impl EquilibriumSettings {
    /// CEINMS 0.9's bracket `[0.2, 2] l_opt`, rigid-tendon fallback; a much tighter tolerance
    /// than CEINMS's 1e-6 m on fibre length.
    pub const CEINMS: EquilibriumSettings = EquilibriumSettings {
        root_finder: RootFinder::Newton,
        lower_fiber_length: 0.2,
        upper_fiber_length: 2.0,
        maximum_pennation_angle: std::f64::consts::FRAC_PI_2,
        fallback: NoRootFallback::RigidTendon,
        force_tolerance: 1e-10,
        max_iterations: 100,
    };

    /// CEINMS 0.9 step for step: Brent's method to 1e-6 m on `[0.2, 2] l_opt`, rigid-tendon
    /// fallback.
    pub const CEINMS_BRENT: EquilibriumSettings = EquilibriumSettings {
        root_finder: RootFinder::Brent { tolerance: 1e-6 },
        ..Self::CEINMS
    };

    /// OpenSim `Thelen2003Muscle`: fibres no shorter than at `acos(0.1)` pennation, the fibre
    /// left at the bound when no equilibrium exists.
    pub fn opensim_thelen2003() -> Self {
        EquilibriumSettings {
            maximum_pennation_angle: 0.1_f64.acos(),
            fallback: NoRootFallback::NearestBound,
            ..Self::CEINMS
        }
    }

    /// OpenSim `Millard2012EquilibriumMuscle`: fibres no shorter than OpenSim's minimum
    /// fibre length, `max(min_norm_active_fiber_length · l_opt, l_opt sin φ0 / sin φ_max)`
    /// with `φ_max = maximum_pennation_angle` (acos 0.1 by default), and the fibre left at that
    /// minimum when no equilibrium exists (OpenSim: "at its minimum fiber length"), solved by
    /// OpenSim's own iteration ([`RootFinder::OpenSimMillard`]). The upper end, 3 `l_opt`, is
    /// only used by the other root finders.
    pub fn opensim_millard2012(min_norm_active_fiber_length: f64) -> Self {
        EquilibriumSettings {
            root_finder: RootFinder::OpenSimMillard,
            max_iterations: 200,
            lower_fiber_length: min_norm_active_fiber_length,
            upper_fiber_length: 3.0,
            maximum_pennation_angle: 0.1_f64.acos(),
            fallback: NoRootFallback::NearestBound,
            ..Self::CEINMS
        }
    }
}

impl Default for EquilibriumSettings {
    fn default() -> Self {
        Self::CEINMS
    }
}

/// Everything about an MTU model that is not a physiological parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MtuOptions {
    /// Rigid or elastic tendon.
    pub tendon: TendonModel,
    /// How many past fibre lengths the streaming velocity estimate uses (1, 2 or 3): the
    /// velocity is the slope, at the current frame, of the polynomial through the current and
    /// that many past lengths. 3 is CEINMS's elastic tendon (a cubic through four points);
    /// fewer are used while the history fills up (none at the first frame: `v = 0`).
    pub velocity_history: usize,
    /// Clip the normalised fibre velocity to `[−1, 1]` before the force–velocity curve and the
    /// damping term (CEINMS, SPEC §7); OpenSim's Thelen2003 does not.
    pub clip_velocity: bool,
    /// The elastic-equilibrium solver (unused with a rigid tendon, except for its
    /// [`EquilibriumSettings::maximum_pennation_angle`], which is always ignored there).
    pub equilibrium: EquilibriumSettings,
}

impl MtuOptions {
    /// CEINMS 0.9 with the given tendon model.
    pub fn ceinms(tendon: TendonModel) -> Self {
        MtuOptions {
            tendon,
            velocity_history: 3,
            clip_velocity: true,
            equilibrium: EquilibriumSettings::CEINMS,
        }
    }

    /// OpenSim 4.6 `Thelen2003Muscle` (elastic tendon, no velocity clipping, fibre held at its
    /// minimum length when no equilibrium exists). Use with [`crate::CurveSet::Thelen2003`],
    /// `γ = 0`, no damping and strength 1 to reproduce OpenSim.
    pub fn opensim_thelen2003() -> Self {
        MtuOptions {
            tendon: TendonModel::ElasticEquilibrium,
            velocity_history: 3,
            clip_velocity: false,
            equilibrium: EquilibriumSettings::opensim_thelen2003(),
        }
    }

    /// OpenSim 4.6 `Millard2012EquilibriumMuscle` with a compliant tendon (no velocity
    /// clipping, the fibre held at OpenSim's minimum fibre length when no equilibrium exists;
    /// [`EquilibriumSettings::opensim_millard2012`]). Use with [`crate::CurveSet::Millard2012`],
    /// `γ = 0`, the muscle's `fiber_damping` and strength 1 to reproduce OpenSim.
    pub fn opensim_millard2012(min_norm_active_fiber_length: f64) -> Self {
        MtuOptions {
            tendon: TendonModel::ElasticEquilibrium,
            velocity_history: 3,
            clip_velocity: false,
            equilibrium: EquilibriumSettings::opensim_millard2012(min_norm_active_fiber_length),
        }
    }

    /// Checks the ranges; the error names the option.
    pub fn validate(&self) -> Result<()> {
        let invalid = |option: &'static str, value: String, reason: &'static str| {
            Err(HillError::InvalidOption {
                option,
                value,
                reason,
            })
        };
        if !(1..=3).contains(&self.velocity_history) {
            return invalid(
                "velocity_history",
                self.velocity_history.to_string(),
                "must be 1, 2 or 3",
            );
        }
        let e = &self.equilibrium;
        if !(e.lower_fiber_length.is_finite() && e.lower_fiber_length > 0.0) {
            return invalid(
                "equilibrium.lower_fiber_length",
                e.lower_fiber_length.to_string(),
                "must be > 0 optimal fibre lengths",
            );
        }
        if !(e.upper_fiber_length.is_finite() && e.upper_fiber_length > e.lower_fiber_length) {
            return invalid(
                "equilibrium.upper_fiber_length",
                e.upper_fiber_length.to_string(),
                "must be finite and above lower_fiber_length",
            );
        }
        if !(e.maximum_pennation_angle > 0.0
            && e.maximum_pennation_angle <= std::f64::consts::FRAC_PI_2)
        {
            return invalid(
                "equilibrium.maximum_pennation_angle",
                e.maximum_pennation_angle.to_string(),
                "must be in (0, pi/2] rad",
            );
        }
        if !(e.force_tolerance.is_finite() && e.force_tolerance > 0.0) {
            return invalid(
                "equilibrium.force_tolerance",
                e.force_tolerance.to_string(),
                "must be > 0 N",
            );
        }
        if let RootFinder::Brent { tolerance } = e.root_finder
            && !(tolerance.is_finite() && tolerance > 0.0)
        {
            return invalid(
                "equilibrium.root_finder.tolerance",
                tolerance.to_string(),
                "must be > 0 m",
            );
        }
        if e.max_iterations == 0 {
            return invalid(
                "equilibrium.max_iterations",
                "0".into(),
                "must be at least 1",
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_valid_and_bad_values_named() {
        assert!(MtuOptions::ceinms(TendonModel::Rigid).validate().is_ok());
        assert!(MtuOptions::opensim_thelen2003().validate().is_ok());
        let mut o = MtuOptions::ceinms(TendonModel::ElasticEquilibrium);
        o.velocity_history = 4;
        assert!(
            o.validate()
                .unwrap_err()
                .to_string()
                .contains("velocity_history")
        );
        let mut o = MtuOptions::ceinms(TendonModel::ElasticEquilibrium);
        o.equilibrium.upper_fiber_length = 0.1;
        assert!(
            o.validate()
                .unwrap_err()
                .to_string()
                .contains("upper_fiber_length")
        );
        let mut o = MtuOptions::ceinms(TendonModel::ElasticEquilibrium);
        o.equilibrium.maximum_pennation_angle = 2.0;
        assert!(o.validate().is_err());
        let mut o = MtuOptions::ceinms(TendonModel::ElasticEquilibrium);
        o.equilibrium.force_tolerance = 0.0;
        assert!(o.validate().is_err());
        o.equilibrium.force_tolerance = 1e-9;
        o.equilibrium.max_iterations = 0;
        assert!(o.validate().is_err());
        o.equilibrium = EquilibriumSettings::CEINMS_BRENT;
        assert!(o.validate().is_ok());
        o.equilibrium.root_finder = RootFinder::Brent { tolerance: 0.0 };
        assert!(o.validate().unwrap_err().to_string().contains("tolerance"));
    }
}
