//! MTUs in lanes: [`step_lanes`] advances a whole frame of MTUs [`LANES`] at a time, each
//! group's elastic equilibria iterated in lockstep ([`Newton`]: one evaluation per lane per
//! round, every lane stopping on its own) and the evaluations of a round computed together
//! ([`evaluate_lanes`]), so that four independent dependency chains (square root, division,
//! curves, update) fill the core instead of one. Every lane takes exactly the steps of
//! [`Mtu::step`] with the same operations in the same order: the results are bit-identical
//! to the scalar path, which stays the reference. The whole frame is compiled twice and
//! chosen at run time by pulp (AVX2 where the CPU has it, baseline x86-64 or aarch64
//! otherwise; no `unsafe`): about 5 % fewer instructions per elastic frame with AVX2
//! (`docs/performance.md`), the same numbers either way.

use super::{Caches, Evaluation, Frame, Mtu, MtuOutput, MtuState, end_step};
use crate::options::{RootFinder, TendonModel};
use crate::solver::{Newton, Step};
use crate::{HillError, Result};

/// MTUs per group.
pub const LANES: usize = 4;

/// Advances MTU `m` of `mtus` one frame in `states[m]`, at MTU length `mtu_lengths[m]` and
/// activation `activations[m]`, `dt` seconds after the previous frame, into `out[m]`:
/// exactly what `mtus[m].step(&mut states[m], mtu_lengths[m], activations[m], dt)` gives, for
/// every `m`, computed [`LANES`] MTUs at a time. Allocates nothing. On error (the first MTU,
/// in order, with an unusable input) the states are part-way through the frame: reset them
/// before stepping on, as after an error of [`Mtu::step`].
pub fn step_lanes(
    mtus: &[Mtu],
    states: &mut [MtuState],
    mtu_lengths: &[f64],
    activations: &[f64],
    dt: f64,
    out: &mut [MtuOutput],
) -> Result<()> {
    let n = mtus.len();
    for (what, found) in [
        ("MTU states", states.len()),
        ("MTU lengths", mtu_lengths.len()),
        ("activations", activations.len()),
        ("MTU outputs", out.len()),
    ] {
        if found != n {
            return Err(HillError::LengthMismatch {
                what,
                expected: n,
                found,
            });
        }
    }
    pulp::Arch::new().dispatch(Frames {
        mtus,
        states,
        mtu_lengths,
        activations,
        dt,
        out,
    })
}

/// The arguments of [`step_lanes`], checked, as one operation for pulp's dispatch: compiled
/// for the best instruction set of this CPU (AVX2 where present, baseline otherwise);
/// multiplications and additions stay separate, so the numbers do not depend on it.
struct Frames<'a> {
    mtus: &'a [Mtu],
    states: &'a mut [MtuState],
    mtu_lengths: &'a [f64],
    activations: &'a [f64],
    dt: f64,
    out: &'a mut [MtuOutput],
}

impl pulp::WithSimd for Frames<'_> {
    type Output = Result<()>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Result<()> {
        let n = self.mtus.len();
        for start in (0..n).step_by(LANES) {
            let end = (start + LANES).min(n);
            step_group(
                &self.mtus[start..end],
                &mut self.states[start..end],
                &self.mtu_lengths[start..end],
                &self.activations[start..end],
                self.dt,
                &mut self.out[start..end],
            )?;
        }
        Ok(())
    }
}

/// One group of at most [`LANES`] MTUs (all slices of its length).
#[inline(always)]
fn step_group(
    mtus: &[Mtu],
    states: &mut [MtuState],
    mtu_lengths: &[f64],
    activations: &[f64],
    dt: f64,
    out: &mut [MtuOutput],
) -> Result<()> {
    let mut frames = [Frame::default(); LANES];
    let mut solves: [Option<Newton<Evaluation>>; LANES] = [None; LANES];
    let mut at = [0.0; LANES];
    for (j, mtu) in mtus.iter().enumerate() {
        let state = &mut states[j];
        let fr = mtu.begin_step(state, mtu_lengths[j], activations[j], dt)?;
        frames[j] = fr;
        match (mtu.options.tendon, mtu.options.equilibrium.root_finder) {
            (TendonModel::Rigid, _) => {
                out[j] = mtu.rigid_step(&fr, state);
                end_step(state, &out[j]);
            }
            (TendonModel::ElasticEquilibrium, RootFinder::Newton) => {
                let eq = &mtu.options.equilibrium;
                let (lo, hi) = mtu.along_bracket();
                let guess = mtu.guess(state, &fr);
                let (solve, x) =
                    Newton::start(lo, hi, guess, eq.force_tolerance, eq.max_iterations);
                solves[j] = Some(solve);
                at[j] = x;
            }
            (TendonModel::ElasticEquilibrium, _) => {
                // Brent and OpenSim's iteration: one MTU at a time, as the scalar path.
                let guess = mtu.guess(state, &fr);
                let (o, linear) = mtu.equilibrium(&fr, guess, &mut state.cache, true);
                state.linear = linear;
                out[j] = o;
                end_step(state, &out[j]);
            }
        }
    }
    let mut caches = [Caches::default(); LANES];
    for (cache, state) in caches.iter_mut().zip(states.iter()) {
        *cache = state.cache;
    }
    while solves.iter().any(Option::is_some) {
        let evaluations = evaluate_lanes(mtus, &frames, &at, &solves, &mut caches);
        for (j, slot) in solves.iter_mut().enumerate() {
            let (Some(solve), Some(e)) = (slot.as_mut(), evaluations[j]) else {
                continue;
            };
            match solve.next(e) {
                Step::Evaluate(x) => at[j] = x,
                Step::Done(outcome) => {
                    *slot = None;
                    let (o, linear) = mtus[j].newton_result(&frames[j], outcome, &mut caches[j]);
                    let state = &mut states[j];
                    state.linear = linear;
                    out[j] = o;
                    end_step(state, &out[j]);
                }
            }
        }
    }
    for (state, cache) in states.iter_mut().zip(&caches) {
        state.cache = *cache;
    }
    Ok(())
}

/// The evaluations of the lanes still solving, each at its own point.
#[inline(always)]
fn evaluate_lanes(
    mtus: &[Mtu],
    frames: &[Frame; LANES],
    at: &[f64; LANES],
    solves: &[Option<Newton<Evaluation>>; LANES],
    caches: &mut [Caches; LANES],
) -> [Option<Evaluation>; LANES] {
    let mut evaluations = [None; LANES];
    for (j, mtu) in mtus.iter().enumerate() {
        if solves[j].is_some() {
            evaluations[j] = Some(mtu.evaluate_at(&frames[j], at[j], &mut caches[j].hints));
        }
    }
    evaluations
}
