//! MTUs in lanes: [`step_lanes`] advances a whole frame of MTUs [`LANES`] at a time, each
//! group's elastic equilibria iterated in lockstep ([`Newton`]: one evaluation per lane per
//! round, every lane stopping on its own) and the evaluations of a round computed together
//! ([`evaluate_lanes`]), so that four independent dependency chains (square root, division,
//! curves, update) fill the core instead of one. Every lane takes the steps of [`Mtu::step`]
//! with the same operations in the same order, with one exception: in a group whose four
//! MTUs all have Thelen2003 curves, the curves' exponentials (active and passive
//! force–length, the tendon's toe) are computed four at a time by [`crate::simd::exp`]
//! (within 1e-15 relative of libm's `exp`), so such groups agree with the scalar path, which
//! stays the reference, to about 1e-15 relative instead of bit for bit; every other group is
//! bit-identical. The whole frame is compiled twice and chosen at run time by pulp (AVX2
//! where the CPU has it, baseline x86-64 or aarch64 otherwise; no `unsafe`), the same numbers
//! either way (`docs/hill.md`).

use super::{Caches, Evaluation, Frame, Mtu, MtuOutput, MtuState, Status, end_step};
use crate::options::{RootFinder, TendonModel};
use crate::simd::{self, Lanes, WithLanes};
use crate::solver::{Newton, Step};
use crate::{CurveSet, HillError, Result, Thelen2003Curves};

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
    simd::run(Frames {
        mtus,
        states,
        mtu_lengths,
        activations,
        dt,
        out,
    })
}

/// The arguments of [`step_lanes`], checked, as one operation for [`simd::run`]: compiled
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

impl WithLanes for Frames<'_> {
    type Output = Result<()>;

    #[inline(always)]
    fn with_lanes<L: Lanes>(self, lanes: L) -> Result<()> {
        let n = self.mtus.len();
        for start in (0..n).step_by(LANES) {
            let end = (start + LANES).min(n);
            step_group(
                lanes,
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
fn step_group<L: Lanes>(
    lanes: L,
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
    let thelen = thelen_curves(mtus);
    // The rigid lanes' fibre lengths, when the group's curves are computed in lanes.
    let mut rigid: [Option<f64>; LANES] = [None; LANES];
    for (j, mtu) in mtus.iter().enumerate() {
        let state = &mut states[j];
        let fr = mtu.begin_step(state, mtu_lengths[j], activations[j], dt)?;
        frames[j] = fr;
        match (mtu.options.tendon, mtu.options.equilibrium.root_finder) {
            (TendonModel::Rigid, _) if thelen.is_some() => {
                rigid[j] = Some(mtu.rigid_fiber_length(fr.mtu_length));
            }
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
    if let Some(curves) = &thelen
        && rigid.iter().any(Option::is_some)
    {
        rigid_lanes(lanes, curves, mtus, &frames, &rigid, states, out);
    }
    if solves.iter().all(Option::is_none) {
        return Ok(());
    }
    let mut caches = [Caches::default(); LANES];
    for (cache, state) in caches.iter_mut().zip(states.iter()) {
        *cache = state.cache;
    }
    while solves.iter().any(Option::is_some) {
        let evaluations = match &thelen {
            Some(curves) => evaluate_thelen_lanes(lanes, curves, mtus, &frames, &at, &solves),
            None => evaluate_lanes(mtus, &frames, &at, &solves, &mut caches),
        };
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

/// The group's Thelen2003 curve sets, when every MTU of the group has one (the last ones
/// repeated into the lanes of a partial group).
#[inline(always)]
fn thelen_curves(mtus: &[Mtu]) -> Option<[&Thelen2003Curves; LANES]> {
    let CurveSet::Thelen2003(first) = &mtus.first()?.curves else {
        return None;
    };
    let mut curves = [first; LANES];
    for (slot, mtu) in curves.iter_mut().zip(mtus) {
        let CurveSet::Thelen2003(c) = &mtu.curves else {
            return None;
        };
        *slot = c;
    }
    Some(curves)
}

/// `e^x` in each lane.
#[inline(always)]
fn exp4<L: Lanes>(lanes: L, x: [f64; LANES]) -> [f64; LANES] {
    lanes.store(simd::exp(lanes, lanes.load(x)))
}

/// The rigid lanes of a Thelen2003 group (`rigid[j]`: lane `j`'s fibre length), their
/// force–length exponentials four at a time: [`Mtu::rigid_step`]'s frames, into `out`.
#[inline(always)]
fn rigid_lanes<L: Lanes>(
    lanes: L,
    curves: &[&Thelen2003Curves; LANES],
    mtus: &[Mtu],
    frames: &[Frame; LANES],
    rigid: &[Option<f64>; LANES],
    states: &mut [MtuState],
    out: &mut [MtuOutput],
) {
    let (mut xa, mut xp) = ([0.0; LANES], [0.0; LANES]);
    let (mut ea, mut ep) = ([0.0; LANES], [0.0; LANES]);
    for (j, mtu) in mtus.iter().enumerate() {
        if let Some(l) = rigid[j] {
            xa[j] = l * frames[j].inv_optimal_at;
            xp[j] = l * mtu.inv_optimal;
            ea[j] = curves[j].active_exponent(xa[j]);
            ep[j] = curves[j].passive_exponent(xp[j]);
        }
    }
    let (ea, ep) = (exp4(lanes, ea), exp4(lanes, ep));
    for (j, mtu) in mtus.iter().enumerate() {
        let Some(l) = rigid[j] else { continue };
        let active = curves[j].active_from(xa[j], ea[j]);
        let passive = curves[j].passive_from(xp[j], ep[j]);
        let state = &mut states[j];
        let (parts, _) =
            mtu.fiber_side_with(&frames[j], l, active, passive, &mut state.cache.hints);
        out[j] = mtu.rigid_output_of(l, parts, Status::Rigid, &mut state.cache);
        end_step(state, &out[j]);
    }
}

/// [`evaluate_lanes`] for a Thelen2003 group: the tendon and force–length exponentials of the
/// lanes still solving four at a time (Thelen's curves keep no hints).
#[inline(always)]
fn evaluate_thelen_lanes<L: Lanes>(
    lanes: L,
    curves: &[&Thelen2003Curves; LANES],
    mtus: &[Mtu],
    frames: &[Frame; LANES],
    at: &[f64; LANES],
    solves: &[Option<Newton<Evaluation>>; LANES],
) -> [Option<Evaluation>; LANES] {
    let (mut strain, mut l, mut xa, mut xp) =
        ([0.0; LANES], [0.0; LANES], [0.0; LANES], [0.0; LANES]);
    let (mut et, mut ea, mut ep) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
    for (j, mtu) in mtus.iter().enumerate() {
        if solves[j].is_some() {
            strain[j] = mtu.tendon_strain(&frames[j], at[j]).1;
            l[j] = mtu.fiber_length_along(at[j]);
            xa[j] = l[j] * frames[j].inv_optimal_at;
            xp[j] = l[j] * mtu.inv_optimal;
            et[j] = curves[j].tendon_exponent(strain[j]);
            ea[j] = curves[j].active_exponent(xa[j]);
            ep[j] = curves[j].passive_exponent(xp[j]);
        }
    }
    let (et, ea, ep) = (exp4(lanes, et), exp4(lanes, ea), exp4(lanes, ep));
    let mut evaluations = [None; LANES];
    for (j, mtu) in mtus.iter().enumerate() {
        if solves[j].is_some() {
            let c = curves[j];
            evaluations[j] = Some(mtu.evaluation(
                &frames[j],
                at[j],
                l[j],
                c.tendon_from(strain[j], et[j]),
                c.active_from(xa[j], ea[j]),
                c.passive_from(xp[j], ep[j]),
                &mut Default::default(),
            ));
        }
    }
    evaluations
}
