//! MTUs in lanes: [`step_lanes`] advances a whole frame of MTUs [`LANES`] at a time, each
//! group's elastic equilibria iterated in lockstep ([`Newton`]: one evaluation per lane per
//! round, every lane stopping on its own) and the evaluations of a round computed together
//! ([`evaluate_lanes`]), so that four independent dependency chains (square root, division,
//! curves, update) fill the core instead of one. Every lane takes exactly the steps of
//! [`Mtu::step`] with the same operations in the same order: the results are bit-identical
//! to the scalar path, which stays the reference.

use super::{
    Caches, Evaluation, FiberInputs, FiberParts, Frame, Mtu, MtuOutput, MtuState, Status, end_step,
};
use crate::SplineCurves;
use crate::curves::{Curve, CurveSet};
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
    // Compiled for the best instruction set of this CPU (pulp: AVX2 where present, baseline
    // otherwise); multiplications and additions stay separate, so the numbers do not depend
    // on it.
    pulp::Arch::new().dispatch(|| {
        for start in (0..n).step_by(LANES) {
            let end = (start + LANES).min(n);
            step_group(
                &mtus[start..end],
                &mut states[start..end],
                &mtu_lengths[start..end],
                &activations[start..end],
                dt,
                &mut out[start..end],
            )?;
        }
        Ok(())
    })
}

/// One group's MTUs, their frames and the spline curves they share, if they do.
struct Group<'a> {
    mtus: &'a [Mtu],
    frames: [Frame; LANES],
    shared: Option<&'a SplineCurves>,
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
    let mut rigid = [false; LANES];
    let mut at = [0.0; LANES];
    for (j, mtu) in mtus.iter().enumerate() {
        let state = &mut states[j];
        let fr = mtu.begin_step(state, mtu_lengths[j], activations[j], dt)?;
        frames[j] = fr;
        match (mtu.options.tendon, mtu.options.equilibrium.root_finder) {
            (TendonModel::Rigid, _) => {
                rigid[j] = true;
                at[j] = mtu.rigid_fiber_length(fr.mtu_length);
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
    let group = Group {
        mtus,
        frames,
        shared: CurveSet::shared_splines(mtus.iter().map(|m| &m.curves)),
    };
    let mut caches = [Caches::default(); LANES];
    for (cache, state) in caches.iter_mut().zip(states.iter()) {
        *cache = state.cache;
    }
    if rigid.iter().any(|&r| r) {
        // The rigid lanes' fibre lengths are in `at`.
        let (parts, _) = fiber_lanes(&group, &at, &rigid, &mut caches);
        for (j, mtu) in mtus.iter().enumerate() {
            if rigid[j] {
                out[j] =
                    mtu.rigid_from_parts(at[j], &parts[j], Status::Rigid, &mut caches[j].angle);
                end_step(&mut states[j], &out[j]);
            }
        }
    }
    while solves.iter().any(Option::is_some) {
        let mut solving = [false; LANES];
        for (s, slot) in solving.iter_mut().zip(&solves) {
            *s = slot.is_some();
        }
        let evaluations = evaluate_lanes(&group, &at, &solving, &mut caches);
        for (j, slot) in solves.iter_mut().enumerate() {
            let Some(solve) = slot.as_mut() else {
                continue;
            };
            match solve.next(evaluations[j]) {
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

/// Curve `curve` of the lanes in `active` at `x`, with their hints in `caches`: all lanes
/// together when they share one spline set (`shared`), otherwise lane by lane. The other lanes
/// give zeros and keep their hints.
#[inline(always)]
fn curve_lanes(
    mtus: &[Mtu],
    frames: &[Frame; LANES],
    shared: Option<&SplineCurves>,
    curve: Curve,
    x: &[f64; LANES],
    active: &[bool; LANES],
    caches: &mut [Caches; LANES],
) -> [(f64, f64); LANES] {
    let k = mtus.len();
    let mut out = [(0.0, 0.0); LANES];
    if let Some(splines) = shared {
        let slot = curve.index();
        let mut hints = [0; LANES];
        for j in 0..k {
            hints[j] = caches[j].hints.0[slot];
        }
        let (value, slope) = splines.hinted_lanes(curve, x, &mut hints);
        for j in 0..k {
            if active[j] {
                out[j] = (value[j], slope[j]);
                caches[j].hints.0[slot] = hints[j];
            }
        }
    } else {
        for j in 0..k {
            if active[j] {
                out[j] =
                    mtus[j]
                        .curves
                        .eval(curve, x[j], frames[j].activation, &mut caches[j].hints);
            }
        }
    }
    out
}

/// The fibre side of the lanes in `active` at fibre lengths `l` ([`Mtu::fiber_side`]),
/// phase by phase: every lane's curve inputs, then each curve for every lane, then every
/// lane's forces. Lanes not in `active` (or beyond the group) hold zeros.
#[inline(always)]
fn fiber_lanes(
    group: &Group<'_>,
    l: &[f64; LANES],
    active: &[bool; LANES],
    caches: &mut [Caches; LANES],
) -> ([FiberParts; LANES], [f64; LANES]) {
    let (mtus, frames) = (group.mtus, &group.frames);
    let k = mtus.len();
    let mut inputs = [FiberInputs::default(); LANES];
    let mut x = [[0.0; LANES]; 3];
    for j in 0..k {
        inputs[j] = mtus[j].fiber_inputs(&frames[j], l[j]);
        x[0][j] = inputs[j].active;
        x[1][j] = inputs[j].passive;
        x[2][j] = inputs[j].velocity.0;
    }
    let curve =
        |c, x, caches: &mut _| curve_lanes(mtus, frames, group.shared, c, x, active, caches);
    let fa = curve(Curve::Active, &x[0], caches);
    let fp = curve(Curve::Passive, &x[1], caches);
    let fv = curve(Curve::Velocity, &x[2], caches);
    let mut parts = [FiberParts::default(); LANES];
    let mut dtotal = [0.0; LANES];
    for j in 0..k {
        (parts[j], dtotal[j]) =
            mtus[j].fiber_parts(&frames[j], l[j], &inputs[j], [fa[j], fp[j], fv[j]]);
    }
    (parts, dtotal)
}

/// [`Mtu::evaluate_at`] for every lane in `active` at its own point `along`, phase by phase
/// (the lanes not in `active` are evaluated too, at their last point, and not used).
#[inline(always)]
fn evaluate_lanes(
    group: &Group<'_>,
    along: &[f64; LANES],
    active: &[bool; LANES],
    caches: &mut [Caches; LANES],
) -> [Evaluation; LANES] {
    let (mtus, frames) = (group.mtus, &group.frames);
    let k = mtus.len();
    let mut strain = [0.0; LANES];
    let mut l = [0.0; LANES];
    for j in 0..k {
        strain[j] = mtus[j].tendon_strain(&frames[j], along[j]).1;
        l[j] = mtus[j].fiber_length_along(along[j]);
    }
    let tendon = curve_lanes(
        mtus,
        frames,
        group.shared,
        Curve::Tendon,
        &strain,
        active,
        caches,
    );
    let (parts, dtotal) = fiber_lanes(group, &l, active, caches);
    let mut evaluations = [Evaluation::default(); LANES];
    for j in 0..k {
        evaluations[j] = mtus[j].evaluation(along[j], l[j], tendon[j], parts[j], dtotal[j]);
    }
    evaluations
}
