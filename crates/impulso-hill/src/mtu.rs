//! One musculotendon unit, prepared for fast per-frame evaluation, with its streaming state.

use crate::geometry::Pennation;
use crate::options::{MtuOptions, NoRootFallback, TendonModel};
use crate::solver::{Solve, solve};
use crate::velocity::FiberHistory;
use crate::{CurveSet, HillError, MtuParameters, Result};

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
    norm_velocity: f64,
    active: f64,
    passive: f64,
    damping: f64,
}

impl FiberParts {
    #[inline]
    fn total(&self) -> f64 {
        self.active + self.passive + self.damping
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

    /// Normalised fibre velocity as CEINMS computes it: `v/l_opt` clipped to `±v_max` (when
    /// clipping is on), divided by `v_max`; and its derivative with respect to `v`.
    #[inline]
    fn norm_velocity(&self, v: f64) -> (f64, f64) {
        let vmax = self.params.max_contraction_velocity;
        let per_optimal = v * self.inv_optimal;
        if self.options.clip_velocity && per_optimal.abs() > vmax {
            (per_optimal.clamp(-vmax, vmax) / vmax, 0.0)
        } else {
            (per_optimal / vmax, self.inv_optimal / vmax)
        }
    }

    /// The fibre side at fibre length `l` (m), velocity `v` (m/s) and activation `a`, and the
    /// slope of the total fibre force along the velocity line `dv/dl = v_slope`.
    #[inline]
    fn fiber_side(&self, l: f64, v: f64, v_slope: f64, a: f64) -> (FiberParts, f64) {
        let p = &self.params;
        let optimal_at = p.optimal_fiber_length * (p.optimal_length_change * (1.0 - a) + 1.0);
        let (fa, dfa) = self.curves.active_force_length(l / optimal_at);
        let (fp, dfp) = self.curves.passive_force_length(l * self.inv_optimal);
        let (vn, dvn_dv) = self.norm_velocity(v);
        let (fv, dfv) = self.curves.force_velocity(vn, a);
        let s = self.force_scale;
        let dvn = dvn_dv * v_slope;
        let dtotal = s
            * (a * (dfa / optimal_at) * fv
                + a * fa * dfv * dvn
                + dfp * self.inv_optimal
                + p.damping * dvn);
        let parts = FiberParts {
            norm_velocity: vn,
            active: s * a * fa * fv,
            passive: s * fp,
            damping: s * p.damping * vn,
        };
        (parts, dtotal)
    }

    /// The fibre forces at a given fibre length (m), velocity (m/s) and activation — the
    /// muscle side alone, with no tendon and no solve.
    pub fn fiber_forces(
        &self,
        fiber_length: f64,
        fiber_velocity: f64,
        activation: f64,
    ) -> FiberForces {
        let pen = self.pennation.at(fiber_length);
        let (parts, _) = self.fiber_side(fiber_length, fiber_velocity, 0.0, activation);
        FiberForces {
            norm_fiber_velocity: parts.norm_velocity,
            pennation_angle: pen.sin.asin(),
            active: parts.active,
            passive: parts.passive,
            damping: parts.damping,
            along_tendon: parts.total() * pen.cos,
        }
    }

    /// Tendon length (m), strain and force (N) when the MTU has length `mtu_length` and the
    /// fibre `fiber_length`.
    pub fn tendon(&self, mtu_length: f64, fiber_length: f64) -> (f64, f64, f64) {
        let pen = self.pennation.at(fiber_length);
        let lt = mtu_length - fiber_length * pen.cos;
        let strain = (lt - self.params.tendon_slack_length) * self.inv_slack;
        (
            lt,
            strain,
            self.force_scale * self.curves.tendon_force_strain(strain).0,
        )
    }

    /// Force balance `F_t − F_m cos φ` and its slope at fibre length `l`, with `v = slope·l +
    /// offset`.
    #[inline]
    fn balance(&self, l: f64, mtu_length: f64, a: f64, slope: f64, offset: f64) -> (f64, f64) {
        let pen = self.pennation.at(l);
        let lt = mtu_length - l * pen.cos;
        let strain = (lt - self.params.tendon_slack_length) * self.inv_slack;
        let (ft, dft) = self.curves.tendon_force_strain(strain);
        let dlt = -(pen.cos + l * pen.dcos);
        let tendon = self.force_scale * ft;
        let dtendon = self.force_scale * dft * self.inv_slack * dlt;
        let (fiber, dtotal) = self.fiber_side(l, slope * l + offset, slope, a);
        let total = fiber.total();
        let along = total * pen.cos;
        let dalong = dtotal * pen.cos + total * pen.dcos;
        (tendon - along, dtendon - dalong)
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

    fn rigid_output(&self, l: f64, v: f64, a: f64, status: Status) -> MtuOutput {
        let fiber = self.fiber_forces(l, v, a);
        MtuOutput {
            fiber_length: l,
            norm_fiber_length: l * self.inv_optimal,
            fiber_velocity: v,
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

    fn elastic_output(
        &self,
        mtu_length: f64,
        l: f64,
        v: f64,
        a: f64,
        iterations: u32,
        status: Status,
    ) -> MtuOutput {
        let fiber = self.fiber_forces(l, v, a);
        let (tendon_length, tendon_strain, tendon_force) = self.tendon(mtu_length, l);
        MtuOutput {
            fiber_length: l,
            norm_fiber_length: l * self.inv_optimal,
            fiber_velocity: v,
            fiber,
            tendon_length,
            tendon_strain,
            tendon_force,
            force: tendon_force,
            residual: tendon_force - fiber.along_tendon,
            iterations,
            status,
        }
    }

    /// Solves the elastic equilibrium with `v = slope·l + offset`, starting from `guess`.
    fn equilibrium(
        &self,
        mtu_length: f64,
        a: f64,
        slope: f64,
        offset: f64,
        guess: f64,
    ) -> (MtuOutput, f64) {
        let eq = &self.options.equilibrium;
        let outcome = solve(
            |l| self.balance(l, mtu_length, a, slope, offset),
            self.lower,
            self.upper,
            guess,
            eq.force_tolerance,
            eq.max_iterations,
        );
        match outcome {
            Solve::Root(r) => {
                let status = if r.converged {
                    Status::Converged
                } else {
                    Status::IterationLimit
                };
                let v = slope * r.x + offset;
                (
                    self.elastic_output(mtu_length, r.x, v, a, r.iterations, status),
                    r.x,
                )
            }
            Solve::NoSignChange { at_lower } => match eq.fallback {
                NoRootFallback::RigidTendon => {
                    let l = self.rigid_fiber_length(mtu_length);
                    (
                        self.rigid_output(l, slope * l + offset, a, Status::NoRoot),
                        l,
                    )
                }
                NoRootFallback::NearestBound => {
                    let l = if at_lower < 0.0 {
                        self.lower
                    } else {
                        self.upper
                    };
                    let v = slope * l + offset;
                    (
                        self.elastic_output(mtu_length, l, v, a, 0, Status::NoRoot),
                        l,
                    )
                }
            },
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
        }
        let (slope, offset) = state
            .history
            .velocity_line(state.time, self.options.velocity_history);
        let (out, l) = match self.options.tendon {
            TendonModel::Rigid => {
                let l = self.rigid_fiber_length(mtu_length);
                (
                    self.rigid_output(l, slope * l + offset, activation, Status::Rigid),
                    l,
                )
            }
            TendonModel::ElasticEquilibrium => {
                let guess = state
                    .history
                    .latest()
                    .unwrap_or_else(|| self.rigid_fiber_length(mtu_length));
                self.equilibrium(mtu_length, activation, slope, offset, guess)
            }
        };
        state.history.push(state.time, l);
        state.frame += 1;
        Ok(out)
    }

    /// Static equilibrium: the frame with zero fibre velocity (OpenSim's
    /// `equilibrateMuscles` with all speeds zero). Rigid tendons give the rigid frame.
    pub fn static_equilibrium(&self, mtu_length: f64, activation: f64) -> Result<MtuOutput> {
        self.check_inputs(0, mtu_length, activation)?;
        let l = self.rigid_fiber_length(mtu_length);
        Ok(match self.options.tendon {
            TendonModel::Rigid => self.rigid_output(l, 0.0, activation, Status::Rigid),
            TendonModel::ElasticEquilibrium => {
                self.equilibrium(mtu_length, activation, 0.0, 0.0, l).0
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
        Ok(match self.options.tendon {
            TendonModel::Rigid => {
                self.rigid_output(fiber_length, fiber_velocity, activation, Status::Prescribed)
            }
            TendonModel::ElasticEquilibrium => self.elastic_output(
                mtu_length,
                fiber_length,
                fiber_velocity,
                activation,
                0,
                Status::Prescribed,
            ),
        })
    }
}
