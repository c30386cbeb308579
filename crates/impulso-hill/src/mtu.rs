//! One musculotendon unit, prepared for fast per-frame evaluation, with its streaming state.

use crate::curves::{Curve, CurveHints};
use crate::geometry::{AngleAnchor, Pennation};
use crate::options::{MtuOptions, NoRootFallback, RootFinder, TendonModel};
use crate::solver::{Bracketed, Residual, Solve, brent, solve, solve_outlined};
use crate::velocity::FiberHistory;
use crate::{CurveSet, HillError, MtuParameters, Result};

mod lanes;

pub use lanes::{LANES, step_lanes};

/// Penalty CEINMS adds to the calibration objective for a frame whose elastic equilibrium has
/// no root (`ElasticTendon_BiSec::tendonPenalty_`).
pub const NO_ROOT_PENALTY: f64 = 100.0;

/// CEINMS's fibre-length penalty (`MTU::getPenalty`): `100 (l̃ − 1)²` when the normalised
/// fibre length `l̃ = l_m / l_opt` is outside `[0.5, 1.5]`, else 0 (SPEC §7, §9).
///
/// ```
/// use impulso_hill::fiber_length_penalty;
/// assert_eq!(fiber_length_penalty(1.2), 0.0);
/// assert!((fiber_length_penalty(1.6) - 36.0).abs() < 1e-12);
/// ```
#[inline]
pub fn fiber_length_penalty(norm_fiber_length: f64) -> f64 {
    let r = (norm_fiber_length - 1.0).abs();
    if r > 0.5 { 100.0 * r * r } else { 0.0 }
}

/// How a frame's fibre length was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Rigid tendon: from geometry alone.
    Rigid,
    /// Elastic tendon: force balance within the tolerance, or the root located to machine
    /// precision when the tolerance is finer than the rounding of a very stiff tendon allows
    /// (the residual says which).
    Converged,
    /// Elastic tendon: a root was bracketed but not located within the iteration limit; the
    /// residual says how far from balance the frame is.
    IterationLimit,
    /// Elastic tendon: no root in the bracket; the fallback of
    /// [`crate::EquilibriumSettings::fallback`] was used.
    NoRoot,
    /// The fibre length and velocity were given ([`Mtu::evaluate`]), not solved for.
    Prescribed,
}

/// The fibre side of the model at one fibre length, velocity and activation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FiberForces {
    /// Normalised fibre velocity actually used (`v / (v_max l_opt)`, clipped when the options
    /// say so).
    pub norm_fiber_velocity: f64,
    /// Pennation angle, rad.
    pub pennation_angle: f64,
    /// `s F_max a f_A(l̃_a) f_V(ṽ)`, N, along the fibre.
    pub active: f64,
    /// `s F_max f_P(l̃)`, N.
    pub passive: f64,
    /// `s F_max δ ṽ`, N.
    pub damping: f64,
    /// `(active + passive + damping) cos φ`, N: the fibre force along the tendon.
    pub along_tendon: f64,
}

/// The fibre force components along the fibre, before projection on the tendon.
#[derive(Debug, Clone, Copy)]
struct FiberParts {
    velocity: f64,
    norm_velocity: f64,
    active: f64,
    passive: f64,
    damping: f64,
    /// `∂(total)/∂v` at fixed length.
    dv: f64,
    /// `∂(total)/∂a` at fixed length and velocity.
    da: f64,
}

impl FiberParts {
    #[inline]
    fn total(&self) -> f64 {
        self.active + self.passive + self.damping
    }

    fn forces(&self, sin: f64, cos: f64, anchor: &mut AngleAnchor) -> FiberForces {
        FiberForces {
            norm_fiber_velocity: self.norm_velocity,
            pennation_angle: anchor.angle(sin, cos),
            active: self.active,
            passive: self.passive,
            damping: self.damping,
            along_tendon: self.total() * cos,
        }
    }
}

/// What stays fixed within a frame: inputs, `1/l_opt(a)` and the velocity line
/// `v = v_slope·l + v_offset`.
#[derive(Debug, Clone, Copy, Default)]
struct Frame {
    mtu_length: f64,
    activation: f64,
    inv_optimal_at: f64,
    v_slope: f64,
    v_offset: f64,
    /// The same line for `v/(l_opt v_max)`.
    vn_slope: f64,
    vn_offset: f64,
}

/// Everything computed at one trial fibre length that the solver and the output need (at
/// most 128 bytes, which the compiler copies inline; `sin φ`, `l_t` and the strain are
/// recomputed, identically, for the output).
#[derive(Debug, Clone, Copy)]
struct Evaluation {
    /// The solver's unknown: the fibre length along the tendon, `l cos φ`.
    along: f64,
    l: f64,
    residual: f64,
    slope: f64,
    cos: f64,
    tendon_force: f64,
    /// `∂F_t/∂along`.
    dtendon: f64,
    fiber: FiberParts,
}

impl Residual for Evaluation {
    fn x(&self) -> f64 {
        self.along
    }
    fn value(&self) -> f64 {
        self.residual
    }
    fn slope(&self) -> f64 {
        self.slope
    }
}

/// Everything one frame of one MTU produces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MtuOutput {
    /// `l_m`, m.
    pub fiber_length: f64,
    /// `l_m / l_opt`.
    pub norm_fiber_length: f64,
    /// `v_m`, m/s (positive = lengthening).
    pub fiber_velocity: f64,
    /// The fibre forces, pennation and normalised velocity.
    pub fiber: FiberForces,
    /// `l_t`, m (`l_ts` with a rigid tendon).
    pub tendon_length: f64,
    /// `(l_t − l_ts) / l_ts` (0 with a rigid tendon).
    pub tendon_strain: f64,
    /// Tendon force, N: `s F_max f_T(ε)` with an elastic tendon, the fibre force along the
    /// tendon with a rigid one.
    pub tendon_force: f64,
    /// The MTU force `F_mt` that acts on the skeleton, N: the tendon force.
    pub force: f64,
    /// Force balance residual `F_t − F_m cos φ`, N (0 with a rigid tendon).
    pub residual: f64,
    /// Root-finder iterations (0 with a rigid tendon).
    pub iterations: u32,
    /// How the fibre length was found.
    pub status: Status,
}

impl MtuOutput {
    /// This frame's calibration penalty: [`fiber_length_penalty`] plus [`NO_ROOT_PENALTY`]
    /// when the equilibrium had no root (as CEINMS adds them).
    pub fn penalty(&self) -> f64 {
        let no_root = if self.status == Status::NoRoot {
            NO_ROOT_PENALTY
        } else {
            0.0
        };
        fiber_length_penalty(self.norm_fiber_length) + no_root
    }
}

/// One MTU's streaming state: the fibre-length history the velocity estimate needs, the
/// clock, and the frame count. Small and `Copy`; [`Mtu::step`] updates it in place.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MtuState {
    history: FiberHistory,
    time: f64,
    frame: usize,
    tendon_length: Option<f64>,
    tendon_length_before: Option<f64>,
    linear: Option<Linearisation>,
    cache: Caches,
}

/// What one MTU's evaluations remember from frame to frame to go faster; no effect on
/// results beyond rounding.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Caches {
    hints: CurveHints,
    angle: AngleAnchor,
}

/// The last frame's solution and its sensitivities: a first-order predictor of the next.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Linearisation {
    mtu_length: f64,
    activation: f64,
    along: f64,
    fiber_length: f64,
    velocity: f64,
    /// `∂F_t/∂along` (the tendon's stiffness, negated).
    dtendon: f64,
    /// `∂(F_m cos φ)/∂v`, `∂(F_m cos φ)/∂a`.
    dforce_dv: f64,
    dforce_da: f64,
    /// `1/(∂(F_t − F_m cos φ)/∂along)`, ready before the next frame needs it.
    inv_slope: f64,
}

impl MtuState {
    /// A state before the first frame.
    pub fn new() -> Self {
        Self::default()
    }

    /// Back to before the first frame.
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// Frames processed.
    pub fn frames(&self) -> usize {
        self.frame
    }

    /// Time of the last frame, s (the first frame is at 0).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The fibre-length history.
    pub fn history(&self) -> &FiberHistory {
        &self.history
    }
}

/// A musculotendon unit: validated parameters, its curves, its options and the constants
/// derived from them, ready for [`Mtu::step`].
///
/// The model (SPEC §7; Lloyd & Besier 2003; CEINMS 0.9):
/// `F_m = s F_max [a f_A(l̃_a) f_V(ṽ) + f_P(l̃) + δ ṽ]`, `F_mt = F_m cos φ`, with
/// `l̃_a = l_m / (l_opt (1 + γ (1 − a)))`, `l̃ = l_m / l_opt`, `ṽ = v_m / (v_max l_opt)`,
/// `sin φ = l_opt sin φ0 / l_m`; an elastic tendon carries `F_t = s F_max f_T(ε)`,
/// `ε = (l_mt − l_m cos φ − l_ts)/l_ts`.
#[derive(Debug, Clone, PartialEq)]
pub struct Mtu {
    params: MtuParameters,
    curves: CurveSet,
    options: MtuOptions,
    pennation: Pennation,
    force_scale: f64,
    inv_optimal: f64,
    inv_slack: f64,
    /// `1/(l_opt v_max)`: no division on the solver's path.
    velocity_scale: f64,
    lower: f64,
    upper: f64,
}

impl Mtu {
    /// Validates the parameters and options (errors name the MTU, the field or the option)
    /// and prepares the constants.
    pub fn new(params: MtuParameters, curves: CurveSet, options: MtuOptions) -> Result<Self> {
        params.validate()?;
        options.validate()?;
        let pennation = Pennation::new(
            params.optimal_fiber_length,
            params.pennation_angle_at_optimal,
        );
        let eq = &options.equilibrium;
        let lower = (eq.lower_fiber_length * params.optimal_fiber_length)
            .max(pennation.shortest_fiber(eq.maximum_pennation_angle));
        let upper = eq.upper_fiber_length * params.optimal_fiber_length;
        if lower >= upper {
            return Err(HillError::InvalidOption {
                option: "equilibrium.upper_fiber_length",
                value: eq.upper_fiber_length.to_string(),
                reason: "must exceed the shortest fibre the maximum pennation angle allows",
            });
        }
        Ok(Mtu {
            force_scale: params.strength * params.max_isometric_force,
            inv_optimal: 1.0 / params.optimal_fiber_length,
            inv_slack: 1.0 / params.tendon_slack_length,
            velocity_scale: 1.0 / (params.optimal_fiber_length * params.max_contraction_velocity),
            params,
            curves,
            options,
            pennation,
            lower,
            upper,
        })
    }

    /// The parameters.
    pub fn parameters(&self) -> &MtuParameters {
        &self.params
    }

    /// The MTU's name.
    pub fn name(&self) -> &str {
        &self.params.name
    }

    /// The curves.
    pub fn curves(&self) -> &CurveSet {
        &self.curves
    }

    /// The options.
    pub fn options(&self) -> &MtuOptions {
        &self.options
    }

    /// Replaces the parameters (validated; e.g. a calibration move), keeping curves and
    /// options. On error nothing changes.
    pub fn set_parameters(&mut self, params: MtuParameters) -> Result<()> {
        *self = Mtu::new(params, self.curves.clone(), self.options)?;
        Ok(())
    }

    /// The fibre-length bracket of the equilibrium solver, m.
    pub fn bracket(&self) -> (f64, f64) {
        (self.lower, self.upper)
    }

    /// The pennation geometry.
    pub fn pennation(&self) -> Pennation {
        self.pennation
    }

    /// A fresh streaming state.
    pub fn new_state(&self) -> MtuState {
        MtuState::new()
    }

    /// Fibre length with a rigid tendon, m.
    #[inline]
    pub fn rigid_fiber_length(&self, mtu_length: f64) -> f64 {
        self.pennation
            .rigid_fiber_length(mtu_length, self.params.tendon_slack_length)
    }

    /// The per-frame constants of an evaluation.
    #[inline]
    fn frame(&self, mtu_length: f64, activation: f64, v_slope: f64, v_offset: f64) -> Frame {
        let p = &self.params;
        let optimal_at =
            p.optimal_fiber_length * (p.optimal_length_change * (1.0 - activation) + 1.0);
        Frame {
            mtu_length,
            activation,
            inv_optimal_at: 1.0 / optimal_at,
            v_slope,
            v_offset,
            vn_slope: v_slope * self.velocity_scale,
            vn_offset: v_offset * self.velocity_scale,
        }
    }

    /// Normalised fibre velocity as CEINMS computes it (`v/l_opt` clipped to `±v_max` when
    /// clipping is on, divided by `v_max`) at fibre length `l` on the frame's velocity line,
    /// and its derivative with respect to `v`. `v/(l_opt v_max)` is one multiply-add in `l`
    /// (`vn_slope`, `vn_offset`), off the velocity's own path.
    #[inline]
    fn norm_velocity(&self, fr: &Frame, l: f64) -> (f64, f64) {
        let vn = fr.vn_slope * l + fr.vn_offset;
        if self.options.clip_velocity && vn.abs() > 1.0 {
            (vn.clamp(-1.0, 1.0), 0.0)
        } else {
            (vn, self.velocity_scale)
        }
    }

    /// The fibre side at fibre length `l`: the force components along the fibre and the slope
    /// of their sum along the frame's velocity line.
    #[inline(always)]
    fn fiber_side(&self, fr: &Frame, l: f64, hints: &mut CurveHints) -> (FiberParts, f64) {
        let c = &self.curves;
        let a = fr.activation;
        let active = c.eval(Curve::Active, l * fr.inv_optimal_at, a, hints);
        let passive = c.eval(Curve::Passive, l * self.inv_optimal, a, hints);
        self.fiber_side_with(fr, l, active, passive, hints)
    }

    /// [`Mtu::fiber_side`] with the force–length curves' values and slopes given (`active` at
    /// `l/l_opt(a)`, `passive` at `l/l_opt`: the lanes compute them four MTUs at a time).
    #[inline(always)]
    fn fiber_side_with(
        &self,
        fr: &Frame,
        l: f64,
        (fa, dfa): (f64, f64),
        (fp, dfp): (f64, f64),
        hints: &mut CurveHints,
    ) -> (FiberParts, f64) {
        let p = &self.params;
        let a = fr.activation;
        let v = fr.v_slope * l + fr.v_offset;
        let c = &self.curves;
        let (vn, dvn_dv) = self.norm_velocity(fr, l);
        let (fv, dfv) = c.eval(Curve::Velocity, vn, a, hints);
        let s = self.force_scale;
        let dvn = dvn_dv * fr.v_slope;
        let dtotal = s
            * (a * dfa * fr.inv_optimal_at * fv
                + a * fa * dfv * dvn
                + dfp * self.inv_optimal
                + p.damping * dvn);
        let x = l * fr.inv_optimal_at;
        let dx_da = x * p.optimal_length_change * p.optimal_fiber_length * fr.inv_optimal_at;
        let parts = FiberParts {
            velocity: v,
            norm_velocity: vn,
            active: s * a * fa * fv,
            passive: s * fp,
            damping: s * p.damping * vn,
            dv: s * (a * fa * dfv + p.damping) * dvn_dv,
            da: s * fv * (fa + a * dfa * dx_da),
        };
        (parts, dtotal)
    }

    /// Tendon length and strain when the fibre spans `along` along the tendon.
    #[inline(always)]
    fn tendon_strain(&self, fr: &Frame, along: f64) -> (f64, f64) {
        let tendon_length = fr.mtu_length - along;
        let strain = (tendon_length - self.params.tendon_slack_length) * self.inv_slack;
        (tendon_length, strain)
    }

    /// The whole MTU when the fibre spans `along = l cos φ` along the tendon: tendon, fibre,
    /// and the force balance with its slope `∂/∂along`. Solving for `along` rather than `l`
    /// takes the square root off the tendon's path: `l_t = l_mt − along` directly, and
    /// `l = √(along² + h²)`, `∂l/∂along = cos φ`, `∂cos φ/∂along = h²/l³`.
    #[inline(always)]
    fn evaluate_at(&self, fr: &Frame, along: f64, hints: &mut CurveHints) -> Evaluation {
        let (_, strain) = self.tendon_strain(fr, along);
        let c = &self.curves;
        let tendon = c.eval(Curve::Tendon, strain, fr.activation, hints);
        let l = self.fiber_length_along(along);
        let a = fr.activation;
        let active = c.eval(Curve::Active, l * fr.inv_optimal_at, a, hints);
        let passive = c.eval(Curve::Passive, l * self.inv_optimal, a, hints);
        self.evaluation(fr, along, l, tendon, active, passive, hints)
    }

    /// The fibre length `l = √(along² + h²)` when it spans `along` along the tendon.
    #[inline(always)]
    fn fiber_length_along(&self, along: f64) -> f64 {
        let h = self.pennation.height();
        if h > 0.0 {
            (along * along + h * h).sqrt()
        } else {
            along
        }
    }

    /// [`Mtu::evaluate_at`] with the fibre length `l` ([`Mtu::fiber_length_along`]) and the
    /// tendon and force–length curves' values and slopes given (the tendon's at the strain of
    /// [`Mtu::tendon_strain`]).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn evaluation(
        &self,
        fr: &Frame,
        along: f64,
        l: f64,
        (ft, dft): (f64, f64),
        active: (f64, f64),
        passive: (f64, f64),
        hints: &mut CurveHints,
    ) -> Evaluation {
        let h = self.pennation.height();
        let tendon_force = self.force_scale * ft;
        let dtendon = -self.force_scale * dft * self.inv_slack;
        let (fiber, dtotal) = self.fiber_side_with(fr, l, active, passive, hints);
        let inv_l = 1.0 / l;
        let (cos, dcos) = if h > 0.0 {
            (along * inv_l, h * h * inv_l * inv_l * inv_l)
        } else {
            (1.0, 0.0)
        };
        let total = fiber.total();
        let dalong = dtotal * cos * cos + total * dcos;
        Evaluation {
            along,
            l,
            residual: tendon_force - total * cos,
            slope: dtendon - dalong,
            cos,
            tendon_force,
            dtendon,
            fiber,
        }
    }

    /// The fibre forces at a given fibre length (m), velocity (m/s) and activation — the
    /// muscle side alone, with no tendon and no solve.
    pub fn fiber_forces(
        &self,
        fiber_length: f64,
        fiber_velocity: f64,
        activation: f64,
    ) -> FiberForces {
        let fr = self.frame(0.0, activation, 0.0, fiber_velocity);
        let (parts, _) = self.fiber_side(&fr, fiber_length, &mut CurveHints::default());
        let pen = self.pennation.at(fiber_length);
        parts.forces(pen.sin, pen.cos, &mut AngleAnchor::default())
    }

    /// Tendon length (m), strain and force (N) when the MTU has length `mtu_length` and the
    /// fibre `fiber_length`.
    pub fn tendon(&self, mtu_length: f64, fiber_length: f64) -> (f64, f64, f64) {
        let lt = mtu_length - self.pennation.at(fiber_length).along;
        let strain = (lt - self.params.tendon_slack_length) * self.inv_slack;
        (
            lt,
            strain,
            self.force_scale * self.curves.tendon_force_strain(strain).0,
        )
    }

    fn check_inputs(&self, frame: usize, mtu_length: f64, activation: f64) -> Result<()> {
        let invalid = |input, value, reason| HillError::InvalidInput {
            mtu: self.params.name.clone(),
            input,
            value,
            frame,
            reason,
        };
        if !(mtu_length.is_finite() && mtu_length > 0.0) {
            return Err(invalid(
                "mtu_length",
                mtu_length,
                "must be finite and > 0 m",
            ));
        }
        if !(activation.is_finite() && (0.0..=1.0).contains(&activation)) {
            return Err(invalid("activation", activation, "must be in [0, 1]"));
        }
        Ok(())
    }

    /// The rigid-tendon frame at fibre length `l`.
    fn rigid_output(&self, fr: &Frame, l: f64, status: Status, cache: &mut Caches) -> MtuOutput {
        let (parts, _) = self.fiber_side(fr, l, &mut cache.hints);
        self.rigid_output_of(l, parts, status, cache)
    }

    /// [`Mtu::rigid_output`] from the fibre side at `l`.
    #[inline(always)]
    fn rigid_output_of(
        &self,
        l: f64,
        parts: FiberParts,
        status: Status,
        cache: &mut Caches,
    ) -> MtuOutput {
        let pen = self.pennation.at(l);
        let fiber = parts.forces(pen.sin, pen.cos, &mut cache.angle);
        MtuOutput {
            fiber_length: l,
            norm_fiber_length: l * self.inv_optimal,
            fiber_velocity: parts.velocity,
            fiber,
            tendon_length: self.params.tendon_slack_length,
            tendon_strain: 0.0,
            tendon_force: fiber.along_tendon,
            force: fiber.along_tendon,
            residual: 0.0,
            iterations: 0,
            status,
        }
    }

    /// The elastic-tendon frame from an evaluation.
    #[inline(always)]
    fn elastic_output(
        &self,
        fr: &Frame,
        e: &Evaluation,
        iterations: u32,
        status: Status,
        angle: &mut AngleAnchor,
    ) -> MtuOutput {
        let (tendon_length, strain) = self.tendon_strain(fr, e.along);
        let h = self.pennation.height();
        let sin = if h > 0.0 { h * (1.0 / e.l) } else { 0.0 };
        MtuOutput {
            fiber_length: e.l,
            norm_fiber_length: e.l * self.inv_optimal,
            fiber_velocity: e.fiber.velocity,
            fiber: e.fiber.forces(sin, e.cos, angle),
            tendon_length,
            tendon_strain: strain,
            tendon_force: e.tendon_force,
            force: e.tendon_force,
            residual: e.residual,
            iterations,
            status,
        }
    }

    /// Solves the elastic equilibrium of frame `fr` with the configured root finder; `guess`
    /// (a fibre length along the tendon) is Newton's starting point. Also returns the
    /// linearisation that warm-starts the next frame (Newton only). `streaming`: the solve is
    /// inlined (a [`Mtu::step`]), otherwise called ([`solve_outlined`]).
    #[inline(always)]
    fn equilibrium(
        &self,
        fr: &Frame,
        guess: f64,
        cache: &mut Caches,
        streaming: bool,
    ) -> (MtuOutput, Option<Linearisation>) {
        match self.options.equilibrium.root_finder {
            RootFinder::Newton => self.newton(fr, guess, cache, streaming),
            RootFinder::Brent { tolerance } => (self.brent(fr, tolerance, cache), None),
            RootFinder::OpenSimMillard => (self.opensim_millard(fr, cache), None),
        }
    }

    /// OpenSim 4.6's static `estimateMuscleFiberState` ([`RootFinder::OpenSimMillard`]), on
    /// the fibre length; OpenSim's force error is `F_m cos φ − F_t`, the negative of
    /// [`Evaluation::residual`].
    fn opensim_millard(&self, fr: &Frame, cache: &mut Caches) -> MtuOutput {
        // SimTK's SignificantReal (ε^(7/8)) and SqrtEps.
        const SIGNIFICANT: f64 = 1.818_989_403_545_856e-14;
        let sqrt_eps = f64::EPSILON.sqrt();
        let eq = &self.options.equilibrium;
        let tol = (1e-8 * self.force_scale).max(10.0 * SIGNIFICANT);
        let h_par = self.pennation.height();
        let lmin = self.lower;
        let along_of = |l: f64| self.pennation.at(l).along;
        let mut eval = |l: f64| self.evaluate_at(fr, along_of(l), &mut cache.hints);
        // d(error)/d(fibre length): the residual's slope is per unit along the tendon, and
        // d along / d l = 1 / cos φ.
        let slope = |e: &Evaluation| {
            if e.cos > 0.0 {
                -e.slope / e.cos
            } else {
                f64::NAN
            }
        };
        let start_along = fr.mtu_length - 1.01 * self.params.tendon_slack_length;
        let mut lce = if start_along >= along_of(lmin) {
            (h_par * h_par + start_along * start_along).sqrt()
        } else {
            lmin
        }
        .max(lmin);
        let mut e = eval(lce);
        let mut ferr = -e.residual;
        let mut dferr = slope(&e);
        let (mut ferr_prev, mut lce_prev) = (ferr, lce);
        let mut iterations = 0;
        'newton: while ferr.abs() > tol && iterations < eq.max_iterations {
            let mut h = 1.0;
            while ferr.abs() >= ferr_prev.abs() {
                let delta = -h * ferr_prev / dferr;
                if !delta.is_finite() {
                    break 'newton;
                }
                if delta.abs() > SIGNIFICANT {
                    lce = lce_prev + delta;
                } else {
                    lce = lce_prev - delta.signum() * sqrt_eps;
                    h = 0.0;
                }
                lce = lce.max(lmin);
                e = eval(lce);
                ferr = -e.residual;
                if h <= sqrt_eps {
                    break;
                }
                h *= 0.5;
            }
            ferr_prev = ferr;
            lce_prev = lce;
            dferr = slope(&e);
            iterations += 1;
        }
        let status = if ferr.abs() < tol {
            Status::Converged
        } else if lce <= lmin {
            e = eval(lmin);
            Status::NoRoot
        } else {
            Status::IterationLimit
        };
        self.elastic_output(fr, &e, iterations, status, &mut cache.angle)
    }

    #[inline(always)]
    fn newton(
        &self,
        fr: &Frame,
        guess: f64,
        cache: &mut Caches,
        streaming: bool,
    ) -> (MtuOutput, Option<Linearisation>) {
        let eq = &self.options.equilibrium;
        let (lo, hi) = self.along_bracket();
        let f = |u| self.evaluate_at(fr, u, &mut cache.hints);
        let (tol, max_iter) = (eq.force_tolerance, eq.max_iterations);
        let outcome = if streaming {
            solve(f, lo, hi, guess, tol, max_iter)
        } else {
            solve_outlined(f, lo, hi, guess, tol, max_iter)
        };
        self.newton_result(fr, outcome, cache)
    }

    /// Newton's bracket on the fibre length along the tendon.
    #[inline(always)]
    fn along_bracket(&self) -> (f64, f64) {
        let along = |l: f64| self.pennation.at(l).along;
        (along(self.lower), along(self.upper))
    }

    /// The frame and the next frame's linearisation from a Newton solve's outcome.
    #[inline(always)]
    fn newton_result(
        &self,
        fr: &Frame,
        outcome: Solve<Evaluation>,
        cache: &mut Caches,
    ) -> (MtuOutput, Option<Linearisation>) {
        match outcome {
            Solve::Root {
                best,
                iterations,
                converged,
            } => {
                let status = if converged {
                    Status::Converged
                } else {
                    Status::IterationLimit
                };
                let cos = best.cos;
                let linear = Linearisation {
                    mtu_length: fr.mtu_length,
                    activation: fr.activation,
                    along: best.along,
                    fiber_length: best.l,
                    velocity: best.fiber.velocity,
                    dtendon: best.dtendon,
                    dforce_dv: best.fiber.dv * cos,
                    dforce_da: best.fiber.da * cos,
                    inv_slope: 1.0 / best.slope,
                };
                (
                    self.elastic_output(fr, &best, iterations, status, &mut cache.angle),
                    Some(linear),
                )
            }
            Solve::NoSignChange { lower, upper } => (self.no_root(fr, &lower, &upper, cache), None),
        }
    }

    /// CEINMS's Brent iteration on the fibre length itself, over exactly
    /// `[lower_fiber_length, upper_fiber_length] l_opt`. Below `h` the fibre is at π/2 pennation
    /// (CEINMS's `PennationAngle::compute`): it adds nothing along the tendon, the tendon takes
    /// the whole MTU length — exactly what the evaluation at `along = 0` gives.
    fn brent(&self, fr: &Frame, tolerance: f64, cache: &mut Caches) -> MtuOutput {
        let eq = &self.options.equilibrium;
        let lopt = self.params.optimal_fiber_length;
        let (lo, hi) = (eq.lower_fiber_length * lopt, eq.upper_fiber_length * lopt);
        let along = |l: f64| self.pennation.at(l).along;
        let outcome = brent(
            |l| self.evaluate_at(fr, along(l), &mut cache.hints).residual,
            lo,
            hi,
            tolerance,
            eq.max_iterations,
        );
        match outcome {
            Bracketed::Root { x, iterations } => {
                let e = self.evaluate_at(fr, along(x), &mut cache.hints);
                self.elastic_output(fr, &e, iterations, Status::Converged, &mut cache.angle)
            }
            Bracketed::IterationLimit { x } => {
                let e = self.evaluate_at(fr, along(x), &mut cache.hints);
                self.elastic_output(
                    fr,
                    &e,
                    eq.max_iterations,
                    Status::IterationLimit,
                    &mut cache.angle,
                )
            }
            Bracketed::NoSignChange => {
                let lower = self.evaluate_at(fr, along(lo), &mut cache.hints);
                let upper = self.evaluate_at(fr, along(hi), &mut cache.hints);
                self.no_root(fr, &lower, &upper, cache)
            }
        }
    }

    /// The frame when the bracket holds no root, by the configured fallback.
    fn no_root(
        &self,
        fr: &Frame,
        lower: &Evaluation,
        upper: &Evaluation,
        cache: &mut Caches,
    ) -> MtuOutput {
        match self.options.equilibrium.fallback {
            NoRootFallback::RigidTendon => {
                let l = self.rigid_fiber_length(fr.mtu_length);
                self.rigid_output(fr, l, Status::NoRoot, cache)
            }
            NoRootFallback::NearestBound => {
                // Negative error: the fibre force wins everywhere, the fibre is pushed to its
                // shortest; positive: the tendon wins, to its longest.
                let end = if lower.residual < 0.0 { lower } else { upper };
                self.elastic_output(fr, end, 0, Status::NoRoot, &mut cache.angle)
            }
        }
    }

    /// Advances one frame: MTU length `mtu_length` (m), activation `activation` (in `[0, 1]`),
    /// `dt` seconds after the previous frame (ignored at the first frame). Allocates nothing.
    ///
    /// The fibre velocity is the slope at this frame of the polynomial through this frame's
    /// fibre length and the last [`MtuOptions::velocity_history`] ones (0 at the first
    /// frame). With an elastic tendon that velocity depends on the unknown fibre length and is
    /// part of the equilibrium being solved, as in CEINMS.
    pub fn step(
        &self,
        state: &mut MtuState,
        mtu_length: f64,
        activation: f64,
        dt: f64,
    ) -> Result<MtuOutput> {
        let fr = self.begin_step(state, mtu_length, activation, dt)?;
        let out = match self.options.tendon {
            TendonModel::Rigid => self.rigid_step(&fr, state),
            TendonModel::ElasticEquilibrium => {
                let guess = self.guess(state, &fr);
                let (out, linear) = self.equilibrium(&fr, guess, &mut state.cache, true);
                state.linear = linear;
                out
            }
        };
        end_step(state, &out);
        Ok(out)
    }

    /// The start of [`Mtu::step`]: the inputs checked, the clock and the history advanced,
    /// the frame's constants.
    #[inline(always)]
    fn begin_step(
        &self,
        state: &mut MtuState,
        mtu_length: f64,
        activation: f64,
        dt: f64,
    ) -> Result<Frame> {
        self.check_inputs(state.frame, mtu_length, activation)?;
        if state.frame > 0 {
            if !(dt.is_finite() && dt > 0.0) {
                return Err(HillError::InvalidInput {
                    mtu: self.params.name.clone(),
                    input: "dt",
                    value: dt,
                    frame: state.frame,
                    reason: "must be finite and > 0 s",
                });
            }
            state.time += dt;
            state.history.advance(dt);
        }
        let (slope, offset) = state.history.velocity_line(self.options.velocity_history);
        Ok(self.frame(mtu_length, activation, slope, offset))
    }

    /// The rigid-tendon frame of [`Mtu::step`].
    #[inline(always)]
    fn rigid_step(&self, fr: &Frame, state: &mut MtuState) -> MtuOutput {
        let l = self.rigid_fiber_length(fr.mtu_length);
        self.rigid_output(fr, l, Status::Rigid, &mut state.cache)
    }

    /// Newton's starting point (along the tendon) for the elastic frame `fr` of a stream.
    #[inline(always)]
    fn guess(&self, state: &MtuState, fr: &Frame) -> f64 {
        let (mtu_length, activation) = (fr.mtu_length, fr.activation);
        match state.linear {
            // Warm start: one Newton step on the last frame's linearisation, for the
            // changes of MTU length, activation and velocity history.
            Some(p) if p.inv_slope.is_finite() && p.inv_slope != 0.0 => {
                let frozen_velocity = fr.v_slope * p.fiber_length + fr.v_offset;
                let predicted = -p.dtendon * (mtu_length - p.mtu_length)
                    - p.dforce_dv * (frozen_velocity - p.velocity)
                    - p.dforce_da * (activation - p.activation);
                p.along - predicted * p.inv_slope
            }
            // Otherwise the tendon length extrapolated from the last two frames, the
            // fibre taking the rest of the MTU length.
            _ => {
                let tendon = match (state.tendon_length, state.tendon_length_before) {
                    (Some(last), Some(before)) => 2.0 * last - before,
                    (Some(last), None) => last,
                    _ => self.params.tendon_slack_length,
                };
                mtu_length - tendon
            }
        }
    }

    /// Static equilibrium: the frame with zero fibre velocity (OpenSim's
    /// `equilibrateMuscles` with all speeds zero). Rigid tendons give the rigid frame.
    pub fn static_equilibrium(&self, mtu_length: f64, activation: f64) -> Result<MtuOutput> {
        self.check_inputs(0, mtu_length, activation)?;
        let fr = self.frame(mtu_length, activation, 0.0, 0.0);
        let l = self.rigid_fiber_length(mtu_length);
        let cache = &mut Caches::default();
        Ok(match self.options.tendon {
            TendonModel::Rigid => self.rigid_output(&fr, l, Status::Rigid, cache),
            TendonModel::ElasticEquilibrium => {
                let rigid_along = mtu_length - self.params.tendon_slack_length;
                self.equilibrium(&fr, rigid_along, cache, false).0
            }
        })
    }

    /// The frame at a known fibre length and velocity (e.g. CEINMS's offline velocity): the
    /// fibre side from `fiber_length`, `fiber_velocity`, `activation`; the tendon from the
    /// geometry (rigid: `l_ts`).
    pub fn evaluate(
        &self,
        mtu_length: f64,
        fiber_length: f64,
        fiber_velocity: f64,
        activation: f64,
    ) -> Result<MtuOutput> {
        self.check_inputs(0, mtu_length, activation)?;
        let fr = self.frame(mtu_length, activation, 0.0, fiber_velocity);
        let cache = &mut Caches::default();
        Ok(match self.options.tendon {
            TendonModel::Rigid => self.rigid_output(&fr, fiber_length, Status::Prescribed, cache),
            TendonModel::ElasticEquilibrium => self.elastic_output(
                &fr,
                &self.evaluate_at(&fr, self.pennation.at(fiber_length).along, &mut cache.hints),
                0,
                Status::Prescribed,
                &mut cache.angle,
            ),
        })
    }
}

/// The end of [`Mtu::step`]: the frame's fibre and tendon lengths remembered, the frame
/// counted.
#[inline(always)]
fn end_step(state: &mut MtuState, out: &MtuOutput) {
    state.history.push(out.fiber_length);
    state.tendon_length_before = state.tendon_length;
    state.tendon_length = Some(out.tendon_length);
    state.frame += 1;
}
