//! The curves of OpenSim 4.6's `Millard2012EquilibriumMuscle`: `ActiveForceLengthCurve`,
//! `FiberForceLengthCurve`, `ForceVelocityCurve` and `TendonForceLengthCurve`, quintic Bézier
//! curves built from each muscle's properties as `SmoothSegmentedFunctionFactory` builds them,
//! with the adjustments `Millard2012EquilibriumMuscle::extendFinalizeFromProperties` makes for
//! the damped (`fiber_damping ≥ 0.001`) or the undamped model.

use super::bezier::{BezierCurve, corner, scale_curviness};
use crate::{HillError, Result};

pub use impulso_core::millard::{CurveShape, Millard2012Parameters};

/// The parameters OpenSim actually uses, after `extendFinalizeFromProperties`: with
/// damping (the damped model) the active curve's minimum value and the force–velocity
/// end slopes are set to 0; without, the minimum value is raised to 0.1 and each end
/// slope to half its near slope.
pub(crate) fn in_use(p: &Millard2012Parameters, damped: bool) -> Millard2012Parameters {
    let mut p = *p;
    if damped {
        p.minimum_value = p.minimum_value.min(0.0);
        p.concentric_slope_at_vmax = p.concentric_slope_at_vmax.min(0.0);
        p.eccentric_slope_at_vmax = p.eccentric_slope_at_vmax.min(0.0);
    } else {
        p.minimum_value = p.minimum_value.max(0.1);
        p.concentric_slope_at_vmax = p
            .concentric_slope_at_vmax
            .max(0.5 * p.concentric_slope_near_vmax);
        p.eccentric_slope_at_vmax = p
            .eccentric_slope_at_vmax
            .max(0.5 * p.eccentric_slope_near_vmax);
    }
    p
}

/// OpenSim's smallest damping coefficient of the damped model (`MIN_NONZERO_DAMPING_COEFFICIENT`);
/// below it the muscle is undamped.
pub const MILLARD_MIN_DAMPING: f64 = 0.001;

/// The four Millard2012 curves, built.
#[derive(Debug, Clone, PartialEq)]
pub struct Millard2012Curves {
    parameters: Millard2012Parameters,
    active: BezierCurve,
    passive: BezierCurve,
    velocity: BezierCurve,
    tendon: BezierCurve,
}

fn invalid(curve: &'static str, reason: String) -> HillError {
    HillError::InvalidCurve { curve, reason }
}

fn require(curve: &'static str, ok: bool, reason: impl FnOnce() -> String) -> Result<()> {
    if ok {
        Ok(())
    } else {
        Err(invalid(curve, reason()))
    }
}

impl Millard2012Curves {
    /// Builds the curves from parameters already in use (see
    /// [`Millard2012Parameters::in_use`]), checking them with OpenSim's rules; errors name the
    /// curve and property.
    pub fn new(p: Millard2012Parameters) -> Result<Self> {
        let all = [
            p.min_norm_active_fiber_length,
            p.transition_norm_fiber_length,
            p.max_norm_active_fiber_length,
            p.shallow_ascending_slope,
            p.minimum_value,
            p.concentric_slope_at_vmax,
            p.concentric_slope_near_vmax,
            p.isometric_slope,
            p.eccentric_slope_at_vmax,
            p.eccentric_slope_near_vmax,
            p.max_eccentric_velocity_force_multiplier,
            p.concentric_curviness,
            p.eccentric_curviness,
            p.passive_strain_at_zero_force,
            p.passive_strain_at_one_norm_force,
            p.tendon_strain_at_one_norm_force,
        ];
        require("millard2012", all.iter().all(|v| v.is_finite()), || {
            "every curve property must be finite".into()
        })?;
        Ok(Millard2012Curves {
            parameters: p,
            active: active_force_length(&p)?,
            passive: passive_force_length(&p)?,
            velocity: force_velocity(&p)?,
            tendon: tendon_force_length(&p)?,
        })
    }

    /// The parameters (in use).
    pub fn parameters(&self) -> &Millard2012Parameters {
        &self.parameters
    }

    /// Active force–length multiplier and slope at normalised fibre length `l`.
    #[inline]
    pub fn active_force_length(&self, l: f64) -> (f64, f64) {
        self.active.eval(l)
    }

    /// Passive force–length multiplier and slope at normalised fibre length `l`.
    #[inline]
    pub fn passive_force_length(&self, l: f64) -> (f64, f64) {
        self.passive.eval(l)
    }

    /// Force–velocity multiplier and slope at normalised fibre velocity `v` (negative =
    /// shortening; ±1 = ∓`v_max`).
    #[inline]
    pub fn force_velocity(&self, v: f64) -> (f64, f64) {
        self.velocity.eval(v)
    }

    /// Normalised tendon force and slope at tendon strain `e` (OpenSim's curve takes the
    /// normalised tendon length `1 + e`).
    #[inline]
    pub fn tendon_force_strain(&self, e: f64) -> (f64, f64) {
        self.tendon.eval(1.0 + e)
    }
}

/// `createFiberActiveForceLengthCurve(x0, x1, 1, x3, ylow, dydx, curviness = 1)`.
fn active_force_length(p: &Millard2012Parameters) -> Result<BezierCurve> {
    const CURVE: &str = "millard2012.ActiveForceLengthCurve";
    let (x0, x1, x2, x3) = (
        p.min_norm_active_fiber_length,
        p.transition_norm_fiber_length,
        1.0,
        p.max_norm_active_fiber_length,
    );
    let ylow = p.minimum_value;
    let dydx = p.shallow_ascending_slope;
    let root_eps = f64::EPSILON.sqrt();
    require(
        CURVE,
        x0 >= 0.0 && x1 > x0 + root_eps && x2 > x1 + root_eps && x3 > x2 + root_eps,
        || {
            format!(
                "needs 0 ≤ min_norm_active_fiber_length ({x0}) < transition_norm_fiber_length \
                 ({x1}) < 1 < max_norm_active_fiber_length ({x3})"
            )
        },
    )?;
    require(CURVE, ylow >= 0.0, || {
        format!("minimum_value ({ylow}) must be ≥ 0")
    })?;
    let upper = (1.0 - ylow) / (x2 - x1);
    require(CURVE, dydx >= 0.0 && dydx < upper, || {
        format!("shallow_ascending_slope ({dydx}) must be in [0, {upper})")
    })?;
    let c = scale_curviness(1.0);
    let x_delta = 0.05 * x2;
    let xs = x2 - x_delta;
    let y0 = 0.0;
    let y1 = 1.0 - dydx * (xs - x1);
    let dydx01 = 1.25 * (y1 - y0) / (x1 - x0);
    let x01 = x0 + 0.5 * (x1 - x0);
    let y01 = y0 + 0.5 * (y1 - y0);
    let x1s = x1 + 0.5 * (xs - x1);
    let y1s = y1 + 0.5 * (1.0 - y1);
    let (y2, y3) = (1.0, 0.0);
    let x23 = (x2 + x_delta) + 0.5 * (x3 - (x2 + x_delta));
    let y23 = y2 + 0.5 * (y3 - y2);
    let dydx23 = (y3 - y2) / ((x3 - x_delta) - (x2 + x_delta));
    let segments = vec![
        corner(CURVE, (x0, ylow, 0.0), (x01, y01, dydx01), c)?,
        corner(CURVE, (x01, y01, dydx01), (x1s, y1s, dydx), c)?,
        corner(CURVE, (x1s, y1s, dydx), (x2, y2, 0.0), c)?,
        corner(CURVE, (x2, y2, 0.0), (x23, y23, dydx23), c)?,
        corner(CURVE, (x23, y23, dydx23), (x3, ylow, 0.0), c)?,
    ];
    Ok(BezierCurve::new(segments, 0.0, 0.0))
}

/// `createFiberForceVelocityCurve`.
fn force_velocity(p: &Millard2012Parameters) -> Result<BezierCurve> {
    const CURVE: &str = "millard2012.ForceVelocityCurve";
    let fmax_e = p.max_eccentric_velocity_force_multiplier;
    let (dydx_c, dydx_near_c) = (p.concentric_slope_at_vmax, p.concentric_slope_near_vmax);
    let dydx_iso = p.isometric_slope;
    let (dydx_e, dydx_near_e) = (p.eccentric_slope_at_vmax, p.eccentric_slope_near_vmax);
    require(CURVE, fmax_e > 1.0, || {
        format!("max_eccentric_velocity_force_multiplier ({fmax_e}) must be > 1")
    })?;
    require(CURVE, (0.0..1.0).contains(&dydx_c), || {
        format!("concentric_slope_at_vmax ({dydx_c}) must be in [0, 1)")
    })?;
    require(
        CURVE,
        dydx_near_c > dydx_c && dydx_near_c <= 1.0 && dydx_near_c >= f64::EPSILON.sqrt(),
        || {
            format!(
                "concentric_slope_near_vmax ({dydx_near_c}) must be in (concentric_slope_at_vmax, 1]"
            )
        },
    )?;
    require(CURVE, dydx_iso > 1.0, || {
        format!("isometric_slope ({dydx_iso}) must be > 1")
    })?;
    require(CURVE, dydx_e >= 0.0 && dydx_e < fmax_e - 1.0, || {
        format!(
            "eccentric_slope_at_vmax ({dydx_e}) must be in [0, {})",
            fmax_e - 1.0
        )
    })?;
    require(
        CURVE,
        dydx_near_e >= dydx_e && dydx_near_e < fmax_e - 1.0 && dydx_near_e >= f64::EPSILON.sqrt(),
        || {
            format!(
                "eccentric_slope_near_vmax ({dydx_near_e}) must be in [eccentric_slope_at_vmax, {})",
                fmax_e - 1.0
            )
        },
    )?;
    for (name, v) in [
        ("concentric_curviness", p.concentric_curviness),
        ("eccentric_curviness", p.eccentric_curviness),
    ] {
        require(CURVE, (0.0..=1.0).contains(&v), || {
            format!("{name} ({v}) must be in [0, 1]")
        })?;
    }
    let cc = scale_curviness(p.concentric_curviness);
    let ce = scale_curviness(p.eccentric_curviness);
    let (xc, yc) = (-1.0, 0.0);
    let x_near_c = -0.9;
    let y_near_c = yc + 0.5 * dydx_near_c * (x_near_c - xc) + 0.5 * dydx_c * (x_near_c - xc);
    let (x_iso, y_iso) = (0.0, 1.0);
    let (xe, ye) = (1.0, fmax_e);
    let x_near_e = 0.9;
    let y_near_e = ye + 0.5 * dydx_near_e * (x_near_e - xe) + 0.5 * dydx_e * (x_near_e - xe);
    let segments = vec![
        corner(
            CURVE,
            (xc, yc, dydx_c),
            (x_near_c, y_near_c, dydx_near_c),
            cc,
        )?,
        corner(
            CURVE,
            (x_near_c, y_near_c, dydx_near_c),
            (x_iso, y_iso, dydx_iso),
            cc,
        )?,
        corner(
            CURVE,
            (x_iso, y_iso, dydx_iso),
            (x_near_e, y_near_e, dydx_near_e),
            ce,
        )?,
        corner(
            CURVE,
            (x_near_e, y_near_e, dydx_near_e),
            (xe, ye, dydx_e),
            ce,
        )?,
    ];
    Ok(BezierCurve::new(segments, dydx_c, dydx_e))
}

/// `createFiberForceLengthCurve(e0, e1, kLow, kIso, curviness)`.
fn passive_force_length(p: &Millard2012Parameters) -> Result<BezierCurve> {
    const CURVE: &str = "millard2012.FiberForceLengthCurve";
    let (e0, e1) = (
        p.passive_strain_at_zero_force,
        p.passive_strain_at_one_norm_force,
    );
    require(CURVE, e1 > e0, || {
        format!("strain_at_one_norm_force ({e1}) must be > strain_at_zero_force ({e0})")
    })?;
    let shape = p.passive_shape.unwrap_or(CurveShape {
        low: 0.2,
        stiffness_at_one_norm_force: 2.0 / (e1 - e0),
        curviness: 0.75,
    });
    let (k_low, k_iso) = (shape.low, shape.stiffness_at_one_norm_force);
    require(CURVE, k_iso > 1.0 / (e1 - e0), || {
        format!(
            "stiffness_at_one_norm_force ({k_iso}) must be > 1/(strain_at_one_norm_force − \
             strain_at_zero_force) ({})",
            1.0 / (e1 - e0)
        )
    })?;
    require(CURVE, k_low > 0.0 && k_low < 1.0 / (e1 - e0), || {
        format!(
            "stiffness_at_low_force ({k_low}) must be in (0, {})",
            1.0 / (e1 - e0)
        )
    })?;
    require(CURVE, (0.0..=1.0).contains(&shape.curviness), || {
        format!("curviness ({}) must be in [0, 1]", shape.curviness)
    })?;
    let c = scale_curviness(shape.curviness);
    let x_zero = 1.0 + e0;
    let x_iso = 1.0 + e1;
    let delta_x = (0.1 * (1.0 / k_iso)).min(0.1 * (x_iso - x_zero));
    let x_low = x_zero + delta_x;
    let x_foot = x_zero + 0.5 * (x_low - x_zero);
    let y_low = k_low * (x_low - x_foot);
    let segments = vec![
        corner(CURVE, (x_zero, 0.0, 0.0), (x_low, y_low, k_low), c)?,
        corner(CURVE, (x_low, y_low, k_low), (x_iso, 1.0, k_iso), c)?,
    ];
    Ok(BezierCurve::new(segments, 0.0, k_iso))
}

/// `createTendonForceLengthCurve(eIso, kIso, fToe, curviness)`, over normalised tendon length.
fn tendon_force_length(p: &Millard2012Parameters) -> Result<BezierCurve> {
    const CURVE: &str = "millard2012.TendonForceLengthCurve";
    let e_iso = p.tendon_strain_at_one_norm_force;
    require(CURVE, e_iso > 0.0, || {
        format!("strain_at_one_norm_force ({e_iso}) must be > 0")
    })?;
    let shape = p.tendon_shape.unwrap_or(CurveShape {
        low: 2.0 / 3.0,
        stiffness_at_one_norm_force: 1.375 / e_iso,
        curviness: 0.5,
    });
    let (f_toe, k_iso) = (shape.low, shape.stiffness_at_one_norm_force);
    require(CURVE, f_toe > 0.0 && f_toe < 1.0, || {
        format!("norm_force_at_toe_end ({f_toe}) must be in (0, 1)")
    })?;
    require(CURVE, k_iso > 1.0 / e_iso, || {
        format!(
            "stiffness_at_one_norm_force ({k_iso}) must be > 1/strain_at_one_norm_force ({})",
            1.0 / e_iso
        )
    })?;
    require(CURVE, (0.0..=1.0).contains(&shape.curviness), || {
        format!("curviness ({}) must be in [0, 1]", shape.curviness)
    })?;
    let c = scale_curviness(shape.curviness);
    let (x0, y0) = (1.0, 0.0);
    let x_iso = 1.0 + e_iso;
    let y_iso = 1.0;
    let y_toe = f_toe;
    let x_toe = (y_toe - 1.0) / k_iso + x_iso;
    let x_foot = 1.0 + (x_toe - 1.0) / 10.0;
    let y_foot = 0.0;
    let y_toe_mid = y_toe * 0.5;
    let x_toe_mid = (y_toe_mid - y_iso) / k_iso + x_iso;
    let dydx_toe_mid = (y_toe_mid - y_foot) / (x_toe_mid - x_foot);
    let x_toe_ctrl = x_foot + 0.5 * (x_toe_mid - x_foot);
    let y_toe_ctrl = y_foot + dydx_toe_mid * (x_toe_ctrl - x_foot);
    let segments = vec![
        corner(
            CURVE,
            (x0, y0, 0.0),
            (x_toe_ctrl, y_toe_ctrl, dydx_toe_mid),
            c,
        )?,
        corner(
            CURVE,
            (x_toe_ctrl, y_toe_ctrl, dydx_toe_mid),
            (x_toe, y_toe, k_iso),
            c,
        )?,
    ];
    Ok(BezierCurve::new(segments, 0.0, k_iso))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curves() -> Millard2012Curves {
        Millard2012Curves::new(in_use(&Millard2012Parameters::OPENSIM_DEFAULT, true)).unwrap()
    }

    #[test]
    fn the_curves_hit_their_defining_points() {
        let c = curves();
        // Active: 1 at the optimal length, with zero slope; the minimum value (0, damped)
        // below the shortest and above the longest active length.
        let (f, s) = c.active_force_length(1.0);
        assert!((f - 1.0).abs() < 1e-12 && s.abs() < 1e-9);
        assert_eq!(c.active_force_length(0.3), (0.0, 0.0));
        assert_eq!(c.active_force_length(2.0), (0.0, 0.0));
        // Passive: 0 at and below the strain at zero force, 1 at the strain at one.
        assert_eq!(c.passive_force_length(0.9), (0.0, 0.0));
        assert!((c.passive_force_length(1.7).0 - 1.0).abs() < 1e-12);
        // Force–velocity: 1 isometric, 0 at −v_max, the eccentric maximum at +v_max.
        assert!((c.force_velocity(0.0).0 - 1.0).abs() < 1e-12);
        assert!(c.force_velocity(-1.0).0.abs() < 1e-12);
        assert!((c.force_velocity(1.0).0 - 1.4).abs() < 1e-12);
        // Tendon: slack below 0 strain, 1 at the strain at one normalised force.
        assert_eq!(c.tendon_force_strain(-0.01), (0.0, 0.0));
        assert!((c.tendon_force_strain(0.049).0 - 1.0).abs() < 1e-9);
    }

    #[test]
    fn slopes_match_finite_differences() {
        let c = curves();
        let h = 1e-7;
        type F = fn(&Millard2012Curves, f64) -> (f64, f64);
        let cases: [(F, &[f64]); 4] = [
            (
                Millard2012Curves::active_force_length,
                &[0.5, 0.7, 0.9, 1.2, 1.6],
            ),
            (Millard2012Curves::passive_force_length, &[1.01, 1.2, 1.5]),
            (Millard2012Curves::force_velocity, &[-0.95, -0.5, 0.3, 0.95]),
            (Millard2012Curves::tendon_force_strain, &[0.005, 0.02, 0.04]),
        ];
        for (f, xs) in cases {
            for &x in xs {
                let fd = (f(&c, x + h).0 - f(&c, x - h).0) / (2.0 * h);
                let s = f(&c, x).1;
                assert!((s - fd).abs() < 1e-5 * (1.0 + fd.abs()), "{x}: {s} vs {fd}");
            }
        }
    }

    #[test]
    fn the_undamped_model_raises_the_minimum_and_the_end_slopes() {
        let p = in_use(&Millard2012Parameters::OPENSIM_DEFAULT, false);
        assert_eq!(p.minimum_value, 0.1);
        assert_eq!(p.concentric_slope_at_vmax, 0.125);
        let c = Millard2012Curves::new(p).unwrap();
        assert!((c.active_force_length(0.2).0 - 0.1).abs() < 1e-12);
        assert_eq!(c.force_velocity(-1.5).1, 0.125);
    }

    #[test]
    fn bad_properties_are_named() {
        let mut p = Millard2012Parameters::OPENSIM_DEFAULT;
        p.transition_norm_fiber_length = 1.2;
        let e = Millard2012Curves::new(p).unwrap_err().to_string();
        assert!(e.contains("ActiveForceLengthCurve"), "{e}");
        let mut p = Millard2012Parameters::OPENSIM_DEFAULT;
        p.max_eccentric_velocity_force_multiplier = 0.9;
        let e = Millard2012Curves::new(p).unwrap_err().to_string();
        assert!(e.contains("max_eccentric_velocity_force_multiplier"), "{e}");
        let mut p = Millard2012Parameters::OPENSIM_DEFAULT;
        p.tendon_strain_at_one_norm_force = f64::NAN;
        assert!(Millard2012Curves::new(p).is_err());
    }
}
