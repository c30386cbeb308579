//! One frame of the EMG-assisted objective, minimised by a damped Gauss–Newton method whose
//! steps solve a box-constrained, ℓ1-regularised least-squares model by coordinate descent.
//!
//! Over the free excitations `x ∈ [0, 1]ⁿ` (synthesised and adjusted MTUs):
//!
//! `f(x) = α Σ_d (M⁰_d + Σ_i r_di F_i(x_i) − M^ID_d)² + β (S⁰ + Σ_i x_i²) + γ Σ_{i adjusted} |x_i − ê_i|`
//!
//! where `M⁰` are the moments of the fixed MTUs, `S⁰` the sum of their squared excitations and
//! `F_i` the force of free MTU `i` at excitation `x_i` (through its activation filter and its
//! Hill model, with the state carried from the previous frame). Each `F_i` depends on `x_i`
//! only, so the Jacobian of the moments is `J_di = r_di F_i'(x_i)`. A step linearises the
//! moments, adds a Levenberg–Marquardt term `μ‖y − x‖²` and minimises the convex model over
//! the box exactly, coordinate by coordinate (each coordinate is a one-dimensional quadratic
//! plus `γ|y − ê|`: a soft threshold then a clamp, so the |·| needs no smoothing). A step is
//! taken only if the true objective decreases; otherwise `μ` grows. A descent can stop at an
//! adjusted MTU's EMG where its force is flat (the `γ|·|` kink outweighs the smooth pull), so
//! from its end each free MTU alone is tried at a few excitations and the descent resumes from
//! the lowest if it is lower. The result is therefore never worse than the start, always inside
//! the bounds, and the same for the same inputs.

/// The force of each free MTU as a function of its excitation, for the current frame.
pub trait FrameForces {
    /// Force (N) of free MTU `i` (the solver's numbering) at excitation `e ∈ [0, 1]`.
    fn force(&self, i: usize, e: f64) -> f64;
}

impl<F: Fn(usize, f64) -> f64> FrameForces for F {
    fn force(&self, i: usize, e: f64) -> f64 {
        self(i, e)
    }
}

/// One frame's data, for `n` free MTUs and `d` DOFs.
#[derive(Debug, Clone, Copy)]
pub struct FrameProblem<'a> {
    /// Per DOF, the moment of the fixed MTUs, N·m.
    pub fixed_moments: &'a [f64],
    /// Per DOF, the moment to track (inverse dynamics), N·m.
    pub target_moments: &'a [f64],
    /// The sum of the squared excitations of the fixed MTUs.
    pub fixed_excitation_squares: f64,
    /// Moment arms of the free MTUs, `arms[i * d + j]` about DOF `j`, m.
    pub arms: &'a [f64],
    /// Per free MTU: its EMG when it is adjusted, `None` when synthesised.
    pub tracked: &'a [Option<f64>],
    /// `α`, `β`, `γ`.
    pub weights: super::HybridWeights,
}

/// What a solve reached.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FrameSolution {
    /// The objective at the solution.
    pub objective: f64,
    /// The objective at the start actually used (the better of the warm start and the EMG).
    pub start_objective: f64,
    /// Gauss–Newton steps taken.
    pub iterations: usize,
    /// Force evaluations.
    pub evaluations: usize,
}

/// Step for the one-sided derivative of a force in its excitation.
const DERIVATIVE_STEP: f64 = 1e-7;
/// Gauss–Newton steps at most per frame.
const MAX_ITERATIONS: usize = 60;
/// Coordinate-descent sweeps at most per step. The step need not solve its model exactly (it
/// is kept only if the true objective decreases): more sweeps cost more than the Gauss–Newton
/// steps they save (on CEINMS's synthesised run, 6 sweeps take 0.73 ms a frame, 60 take 1.4 ms,
/// for the same objectives to 1e-4).
const MAX_SWEEPS: usize = 6;
/// Relative decrease below which the solve stops.
const RELATIVE_DECREASE: f64 = 1e-9;
/// Rounds at most of single-MTU escapes from a descent's minimum.
const ESCAPE_ROUNDS: usize = 2;
/// The excitations an escape tries for each free MTU.
const ESCAPE_GRID: [f64; 4] = [0.25, 0.5, 0.75, 1.0];
/// The excitation of the synthesised MTUs the solve restarts from after the warm start.
const RESTART_EXCITATION: f64 = 0.0;

/// The per-frame minimiser; its buffers are sized once, so a solve allocates nothing.
#[derive(Debug, Clone)]
pub struct FrameSolver {
    n: usize,
    dofs: usize,
    force: Vec<f64>,
    slope: Vec<f64>,
    trial: Vec<f64>,
    start: Vec<f64>,
    jacobian: Vec<f64>,
    residual: Vec<f64>,
    model: Vec<f64>,
    trial_force: Vec<f64>,
    best: Vec<f64>,
}

impl FrameSolver {
    /// A solver for `free` free MTUs and `dofs` DOFs.
    pub fn new(free: usize, dofs: usize) -> Self {
        FrameSolver {
            n: free,
            dofs,
            force: vec![0.0; free],
            slope: vec![0.0; free],
            trial: vec![0.0; free],
            start: vec![0.0; free],
            jacobian: vec![0.0; free * dofs],
            residual: vec![0.0; dofs],
            model: vec![0.0; dofs],
            trial_force: vec![0.0; free],
            best: vec![0.0; free],
        }
    }

    /// Number of free MTUs.
    pub fn free(&self) -> usize {
        self.n
    }

    /// Number of DOFs.
    pub fn dofs(&self) -> usize {
        self.dofs
    }

    /// The objective at `x` (forces written into `force`).
    fn evaluate(
        problem: &FrameProblem<'_>,
        forces: &impl FrameForces,
        x: &[f64],
        force: &mut [f64],
        residual: &mut [f64],
    ) -> f64 {
        for (i, (f, &e)) in force.iter_mut().zip(x).enumerate() {
            *f = forces.force(i, e);
        }
        Self::objective_with_forces(problem, x, force, residual)
    }

    /// The objective at `x` whose free MTUs exert `force` (residuals written into `residual`).
    fn objective_with_forces(
        problem: &FrameProblem<'_>,
        x: &[f64],
        force: &[f64],
        residual: &mut [f64],
    ) -> f64 {
        let d = residual.len();
        for (j, r) in residual.iter_mut().enumerate() {
            let moment = problem.arms[j..]
                .iter()
                .step_by(d)
                .zip(force.iter())
                .fold(problem.fixed_moments[j], |m, (a, f)| m + a * f);
            *r = moment - problem.target_moments[j];
        }
        objective_from(problem, x, residual)
    }

    /// Minimises the frame's objective over `x ∈ [0, 1]ⁿ` starting from `x` (the warm start,
    /// e.g. the previous frame's solution; values outside the box are clamped) or from the
    /// EMG of the adjusted MTUs if that is better; `x` receives the solution.
    ///
    /// # Panics
    /// If the slices of `problem` or `x` do not have the sizes the solver was built for.
    pub fn solve(
        &mut self,
        problem: &FrameProblem<'_>,
        forces: &impl FrameForces,
        x: &mut [f64],
    ) -> FrameSolution {
        let (n, d) = (self.n, self.dofs);
        assert!(
            x.len() == n
                && problem.tracked.len() == n
                && problem.arms.len() == n * d
                && problem.fixed_moments.len() == d
                && problem.target_moments.len() == d,
            "hybrid frame problem sized for {n} MTUs and {d} DOFs"
        );
        for e in x.iter_mut() {
            *e = if e.is_finite() {
                e.clamp(0.0, 1.0)
            } else {
                0.0
            };
        }
        let mut evaluations = 0;
        let mut f = Self::evaluate(problem, forces, x, &mut self.force, &mut self.residual);
        evaluations += n;
        // The other start: adjusted MTUs at their EMG (CEINMS's start).
        self.start.copy_from_slice(x);
        let mut differs = false;
        for (s, t) in self.start.iter_mut().zip(problem.tracked) {
            if let Some(t) = t {
                let t = t.clamp(0.0, 1.0);
                differs |= *s != t;
                *s = t;
            }
        }
        if differs {
            let g = Self::evaluate(
                problem,
                forces,
                &self.start,
                &mut self.trial_force,
                &mut self.model,
            );
            evaluations += n;
            if g < f {
                f = g;
                x.copy_from_slice(&self.start);
                self.force.copy_from_slice(&self.trial_force);
                self.residual.copy_from_slice(&self.model);
            }
        }
        let start_objective = f;
        let mut iterations = self.descend(problem, forces, x, &mut f, &mut evaluations);
        // The objective is not convex (each force is a non-linear function of its excitation
        // through the activation curve), so a descent can stop in a local minimum: descend
        // again from the synthesised MTUs at rest (the adjusted ones at their EMG) and keep the
        // lower (on CEINMS's synthesised run this removes every frame where the warm start alone
        // ended above CEINMS's annealing). Without synthesised MTUs that is the EMG start.
        self.best.copy_from_slice(x);
        let mut best = f;
        let synthesised = problem.tracked.iter().any(Option::is_none);
        if synthesised {
            for (e, t) in x.iter_mut().zip(problem.tracked) {
                *e = t.map_or(RESTART_EXCITATION, |t| t.clamp(0.0, 1.0));
            }
            let mut g = Self::evaluate(problem, forces, x, &mut self.force, &mut self.residual);
            evaluations += n;
            iterations += self.descend(problem, forces, x, &mut g, &mut evaluations);
            if g < best {
                best = g;
                self.best.copy_from_slice(x);
            } else {
                // The forces and residuals at hand are the second descent's.
                x.copy_from_slice(&self.best);
                Self::evaluate(problem, forces, x, &mut self.force, &mut self.residual);
                evaluations += n;
            }
        }
        let mut f = best;
        // A descent cannot leave a minimum of the |·| term at an MTU's EMG when the force is
        // flat there (the activation curve): try each free MTU alone at a few excitations and
        // descend again from the best that is lower (CEINMS's annealing finds such minima).
        for _ in 0..ESCAPE_ROUNDS {
            // (MTU, excitation, objective, force) of the best single-MTU move.
            let mut found: Option<(usize, f64, f64, f64)> = None;
            for i in 0..n {
                let xi = x[i];
                for &y in &ESCAPE_GRID {
                    if (y - xi).abs() < 0.05 {
                        continue;
                    }
                    let fy = forces.force(i, y);
                    evaluations += 1;
                    let change = fy - self.force[i];
                    for (m, (r, a)) in self
                        .model
                        .iter_mut()
                        .zip(self.residual.iter().zip(&problem.arms[i * d..(i + 1) * d]))
                    {
                        *m = r + a * change;
                    }
                    x[i] = y;
                    let g = objective_from(problem, x, &self.model);
                    x[i] = xi;
                    if g < found.map_or(f, |(_, _, v, _)| v) {
                        found = Some((i, y, g, fy));
                    }
                }
            }
            let Some((i, y, mut g, fy)) = found else {
                break;
            };
            if f - g <= RELATIVE_DECREASE * f.abs().max(1e-300) {
                break;
            }
            let change = fy - self.force[i];
            for (r, a) in self
                .residual
                .iter_mut()
                .zip(&problem.arms[i * d..(i + 1) * d])
            {
                *r += a * change;
            }
            x[i] = y;
            self.force[i] = fy;
            iterations += self.descend(problem, forces, x, &mut g, &mut evaluations);
            f = g;
        }
        FrameSolution {
            objective: f,
            start_objective,
            iterations,
            evaluations,
        }
    }

    /// Damped Gauss–Newton steps from `x` (whose forces and residuals are in `self.force`
    /// and `self.residual`, objective `f`) until no step decreases the objective; returns the
    /// steps taken.
    fn descend(
        &mut self,
        problem: &FrameProblem<'_>,
        forces: &impl FrameForces,
        x: &mut [f64],
        f: &mut f64,
        evaluations: &mut usize,
    ) -> usize {
        let (n, d) = (self.n, self.dofs);
        let w = problem.weights;
        let mut mu = 0.0;
        let mut iterations = 0;
        while iterations < MAX_ITERATIONS {
            // Jacobian of the moments by one-sided differences, inward at the bounds. A
            // synthesised MTU at rest gets its column only when a step may move it
            // (`model_step`): most of them stay at rest, and the slope costs a force evaluation.
            for (i, &xi) in x.iter().enumerate() {
                if problem.tracked[i].is_none() && xi == 0.0 {
                    self.slope[i] = f64::NAN;
                    self.jacobian[i * d..(i + 1) * d].fill(0.0);
                } else {
                    self.set_slope(problem, forces, i, xi);
                    *evaluations += 1;
                }
            }
            if mu == 0.0 {
                let scale = self.jacobian.iter().map(|v| v * v).sum::<f64>() / n.max(1) as f64;
                mu = 1e-6 * (w.alpha * scale + w.beta).max(f64::MIN_POSITIVE);
            }
            let mut improved = false;
            for _ in 0..12 {
                self.model_step(problem, forces, x, mu, evaluations);
                // Only the MTUs the step moved need their force again.
                for (i, ((f, &y), (&xi, &fx))) in self
                    .trial_force
                    .iter_mut()
                    .zip(&self.trial)
                    .zip(x.iter().zip(&self.force))
                    .enumerate()
                {
                    *f = if y == xi {
                        fx
                    } else {
                        *evaluations += 1;
                        forces.force(i, y)
                    };
                }
                let g = Self::objective_with_forces(
                    problem,
                    &self.trial,
                    &self.trial_force,
                    &mut self.model,
                );
                if g < *f {
                    let decrease = *f - g;
                    x.copy_from_slice(&self.trial);
                    self.force.copy_from_slice(&self.trial_force);
                    self.residual.copy_from_slice(&self.model);
                    *f = g;
                    mu /= 4.0;
                    improved = decrease > RELATIVE_DECREASE * f.abs().max(1e-300);
                    break;
                }
                mu *= 8.0;
            }
            iterations += 1;
            if !improved {
                break;
            }
        }
        iterations
    }

    /// The slope of free MTU `i`'s force at `xi` by a one-sided difference (inward at the
    /// upper bound), and its Jacobian column.
    fn set_slope(
        &mut self,
        problem: &FrameProblem<'_>,
        forces: &impl FrameForces,
        i: usize,
        xi: f64,
    ) {
        let d = self.dofs;
        let h = if xi + DERIVATIVE_STEP <= 1.0 {
            DERIVATIVE_STEP
        } else {
            -DERIVATIVE_STEP
        };
        let slope = (forces.force(i, xi + h) - self.force[i]) / h;
        self.slope[i] = slope;
        let arms = &problem.arms[i * d..(i + 1) * d];
        for (jac, arm) in self.jacobian[i * d..(i + 1) * d].iter_mut().zip(arms) {
            *jac = arm * slope;
        }
    }

    /// Minimises the convex model `α‖r + J(y − x)‖² + β‖y‖² + γ Σ|y_i − ê_i| + μ‖y − x‖²`
    /// over the box by cyclic coordinate descent, into `self.trial`.
    fn model_step(
        &mut self,
        problem: &FrameProblem<'_>,
        forces: &impl FrameForces,
        x: &[f64],
        mu: f64,
        evaluations: &mut usize,
    ) {
        let d = self.dofs;
        let w = problem.weights;
        self.trial.copy_from_slice(x);
        // The linearised residual at y (= r while y = x).
        self.model.copy_from_slice(&self.residual);
        for _ in 0..MAX_SWEEPS {
            let mut largest = 0.0f64;
            for (i, &xi) in x.iter().enumerate() {
                if self.slope[i].is_nan() {
                    // A synthesised MTU at rest (x = y = 0, no |·| term): the force grows with
                    // the excitation, so the model's minimum in this coordinate is 0 whatever
                    // the slope when the moment errors do not ask for its moments.
                    let pull: f64 = problem.arms[i * d..(i + 1) * d]
                        .iter()
                        .zip(&self.model)
                        .map(|(a, m)| a * m)
                        .sum();
                    if pull >= 0.0 {
                        continue;
                    }
                    self.set_slope(problem, forces, i, xi);
                    *evaluations += 1;
                }
                let col = &self.jacobian[i * d..(i + 1) * d];
                let yi = self.trial[i];
                // Residual without coordinate i's step.
                let mut jj = 0.0;
                let mut jw = 0.0;
                for (c, m) in col.iter().zip(&self.model) {
                    jj += c * c;
                    jw += c * (m - c * (yi - xi));
                }
                // Smooth part: A y² + 2 B y + const.
                let a = w.alpha * jj + w.beta + mu;
                let b = w.alpha * (jw - jj * xi) - mu * xi;
                let free_min = -b / a;
                let y = match problem.tracked[i] {
                    Some(t) if w.gamma > 0.0 => {
                        let k = w.gamma / (2.0 * a);
                        if free_min > t + k {
                            free_min - k
                        } else if free_min < t - k {
                            free_min + k
                        } else {
                            t
                        }
                    }
                    _ => free_min,
                };
                let y = y.clamp(0.0, 1.0);
                let change = y - yi;
                if change != 0.0 {
                    for (m, c) in self.model.iter_mut().zip(col) {
                        *m += c * change;
                    }
                    self.trial[i] = y;
                    largest = largest.max(change.abs());
                }
            }
            if largest < 1e-10 {
                break;
            }
        }
    }
}

/// The objective from the residuals of the moments and the free excitations.
fn objective_from(problem: &FrameProblem<'_>, x: &[f64], residual: &[f64]) -> f64 {
    let w = problem.weights;
    let moments: f64 = residual.iter().map(|r| r * r).sum();
    let squares: f64 = problem.fixed_excitation_squares + x.iter().map(|e| e * e).sum::<f64>();
    let tracking: f64 = x
        .iter()
        .zip(problem.tracked)
        .filter_map(|(e, t)| t.map(|t| (e - t).abs()))
        .sum();
    w.alpha * moments + w.beta * squares + w.gamma * tracking
}

/// CEINMS's `MinTorqueTrackEMGs` value from its parts: moment errors `M − M_ID` per DOF,
/// every MTU's excitation, and the (EMG, adjusted) pairs of the adjusted MTUs.
pub fn hybrid_objective(
    weights: super::HybridWeights,
    moment_errors: impl IntoIterator<Item = f64>,
    excitations: impl IntoIterator<Item = f64>,
    adjusted: impl IntoIterator<Item = (f64, f64)>,
) -> f64 {
    let moments: f64 = moment_errors.into_iter().map(|r| r * r).sum();
    let squares: f64 = excitations.into_iter().map(|e| e * e).sum();
    let tracking: f64 = adjusted.into_iter().map(|(e, t)| (e - t).abs()).sum();
    weights.alpha * moments + weights.beta * squares + weights.gamma * tracking
}
