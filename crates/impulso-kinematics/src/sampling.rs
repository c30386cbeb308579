//! Fitting on a grid from a length sampler.
//!
//! Each MTU gets a grid over exactly the DOFs it spans (the other DOFs held at a reference
//! pose, since the length does not depend on them), on the axes of a [`GridSpec`]: one axis per
//! DOF shared by every MTU, so that at evaluation the basis of a DOF is computed once per frame.
//! MTUs spanning the same DOFs are sampled together, pose by pose, in parallel (rayon); the
//! spline of each MTU then interpolates its samples ([`TensorSpline::interpolate`]).
//!
//! The sampler is anything that gives MTU lengths at a pose ([`LengthSampler`]); this crate
//! knows no model format. [`detect_spans`] finds which DOFs each MTU spans by probing it.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use impulso_core::ids::{DofSet, MtuSet};

use crate::axis::Axis;
use crate::collocation::EndCondition;
use crate::error::{KinematicsError, Result, SamplerError, ensure_finite};
use crate::piecewise::{PiecewiseSpline, SubAxis, split_axis, tile};
use crate::set::{MtuKinematics, MtuSpline};
use crate::tensor::{MAX_DIMS, TensorSpline, context, n_nodes};

/// Gives musculotendon lengths at a pose; called from several threads at once.
pub trait LengthSampler: Sync {
    /// Writes into `lengths[j]` the length (metres) of MTU `mtus[j]` (an index into the MTU
    /// set being fitted) at `pose` (one angle per DOF of the [`GridSpec`], radians).
    fn lengths(
        &self,
        pose: &[f64],
        mtus: &[usize],
        lengths: &mut [f64],
    ) -> Result<(), SamplerError>;
}

impl<F> LengthSampler for F
where
    F: Fn(&[f64], &[usize], &mut [f64]) -> Result<(), SamplerError> + Sync,
{
    fn lengths(
        &self,
        pose: &[f64],
        mtus: &[usize],
        lengths: &mut [f64],
    ) -> Result<(), SamplerError> {
        self(pose, mtus, lengths)
    }
}

/// The DOFs, one axis per DOF, and the pose at which DOFs an MTU does not span are held.
#[derive(Debug, Clone, PartialEq)]
pub struct GridSpec {
    dofs: DofSet,
    axes: Vec<Axis>,
    reference: Vec<f64>,
}

impl GridSpec {
    /// One axis and one reference angle (radians) per DOF.
    pub fn new(dofs: DofSet, axes: Vec<Axis>, reference: Vec<f64>) -> Result<Self> {
        for (what, len) in [
            ("grid axes", axes.len()),
            ("reference pose", reference.len()),
        ] {
            if len != dofs.len() {
                return Err(KinematicsError::LengthMismatch {
                    what: what.into(),
                    expected: dofs.len(),
                    found: len,
                });
            }
        }
        for (i, &q) in reference.iter().enumerate() {
            ensure_finite(q, || format!("reference pose, DOF '{}'", dofs[i].name))?;
        }
        Ok(GridSpec {
            dofs,
            axes,
            reference,
        })
    }

    /// The DOFs.
    pub fn dofs(&self) -> &DofSet {
        &self.dofs
    }

    /// The axis of each DOF.
    pub fn axes(&self) -> &[Axis] {
        &self.axes
    }

    /// The reference pose.
    pub fn reference(&self) -> &[f64] {
        &self.reference
    }

    fn pose_text(&self, pose: &[f64]) -> String {
        self.dofs
            .iter()
            .zip(pose)
            .map(|(d, q)| format!("{}={q:.6}", d.name))
            .collect::<Vec<_>>()
            .join(" ")
    }
}

/// How [`fit_grid`] builds each spline; checked by [`GridOptions::check`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GridOptions {
    /// End conditions of the interpolation (default not-a-knot).
    pub end: EndCondition,
    /// Factor on a DOF's intervals for splines of 1, 2, 3 and 4 DOFs (default `[4, 2, 2, 1]`):
    /// low-dimensional splines are cheap, so they get finer grids. A spline over `D` DOFs has
    /// `Π (refine[D−1]·n_i + 3)` coefficients.
    pub refine: [usize; MAX_DIMS],
}

impl Default for GridOptions {
    fn default() -> Self {
        GridOptions {
            end: EndCondition::NotAKnot,
            refine: [4, 2, 2, 1],
        }
    }
}

impl GridOptions {
    /// Checks the refinement factors (1 to 16).
    pub fn check(&self) -> Result<()> {
        for (d, &r) in self.refine.iter().enumerate() {
            if !(1..=16).contains(&r) {
                return Err(KinematicsError::invalid(
                    format!("refinement of {}-DOF splines", d + 1),
                    r,
                    "valid range 1..=16",
                ));
            }
        }
        Ok(())
    }
}

/// Poses sampled per parallel task.
const POSES_PER_TASK: usize = 64;

/// How far inside a piece its nodes on a break are sampled (radians), so that each piece sees
/// the path on its own side of the switch.
const BREAK_OFFSET: f64 = 1e-9;

/// The pieces of the grid of `span` split at `breaks` (`(dof, angle bits)`), each piece one
/// sub-axis per DOF, axis 0 fastest, with the number of pieces per axis.
fn piece_grids(
    spec: &GridSpec,
    span: &[usize],
    breaks: &[(usize, u64)],
    options: &GridOptions,
) -> Result<(Vec<usize>, Vec<Vec<SubAxis>>)> {
    let per_axis = span
        .iter()
        .map(|&d| {
            let cuts: Vec<f64> = breaks
                .iter()
                .filter(|(dof, _)| *dof == d)
                .map(|(_, bits)| f64::from_bits(*bits))
                .collect();
            let axis = spec.axes[d];
            let n = axis.intervals() * options.refine[span.len() - 1];
            let refined = Axis::new(axis.lower(), axis.upper(), n).map_err(|e| {
                context(
                    e,
                    &format!(
                        "DOF '{}' refined ×{}",
                        spec.dofs[d].name,
                        options.refine[span.len() - 1]
                    ),
                )
            })?;
            split_axis(refined, &cuts, options.end.min_intervals())
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(tile(&per_axis))
}

/// Fits one spline per MTU of `mtus`, over the DOFs `spans[m]` (indices into `spec.dofs()`,
/// 1 to 4 each; their order does not matter: axes follow the DOF order), interpolating the
/// lengths `sampler` gives at the grid nodes, as `options` say (end conditions, finer grids for
/// low-dimensional splines).
///
/// `breaks` is empty, or gives per MTU the `(DOF index, angle)` where its path switches
/// (conditional path points): the spline is then split there into pieces
/// ([`crate::piecewise`]), each with intervals in proportion to its width (at least as many as
/// the end conditions need) and sampled on its own side of the break. Breaks outside an axis
/// change nothing and are ignored. `progress(done, total)` is called as poses are sampled.
pub fn fit_grid(
    spec: &GridSpec,
    mtus: MtuSet,
    spans: &[Vec<usize>],
    breaks: &[Vec<(usize, f64)>],
    sampler: &dyn LengthSampler,
    options: &GridOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<MtuKinematics> {
    options.check()?;
    let end = options.end;
    if spans.len() != mtus.len() {
        return Err(KinematicsError::LengthMismatch {
            what: "spans (one per MTU)".into(),
            expected: mtus.len(),
            found: spans.len(),
        });
    }
    if !breaks.is_empty() && breaks.len() != mtus.len() {
        return Err(KinematicsError::LengthMismatch {
            what: "breaks (none, or one list per MTU)".into(),
            expected: mtus.len(),
            found: breaks.len(),
        });
    }
    type Key = (Vec<usize>, Vec<(usize, u64)>);
    let mut groups: BTreeMap<Key, Vec<usize>> = BTreeMap::new();
    for (m, span) in spans.iter().enumerate() {
        let mut span = span.clone();
        span.sort_unstable();
        span.dedup();
        let name = &mtus[m].name;
        if span.is_empty() || span.len() > MAX_DIMS || span.iter().any(|&d| d >= spec.dofs.len()) {
            return Err(KinematicsError::invalid(
                format!("spanned DOFs of MTU '{name}'"),
                format!("{span:?}"),
                format!("need 1 to {MAX_DIMS} DOF indices below {}", spec.dofs.len()),
            ));
        }
        for &d in &span {
            if spec.axes[d].intervals() < end.min_intervals() {
                return Err(KinematicsError::invalid(
                    format!("intervals of DOF '{}'", spec.dofs[d].name),
                    spec.axes[d].intervals(),
                    format!(
                        "{end:?} end conditions need at least {}",
                        end.min_intervals()
                    ),
                ));
            }
        }
        let mut own: Vec<(usize, u64)> = Vec::new();
        for &(d, angle) in breaks.get(m).map(Vec::as_slice).unwrap_or(&[]) {
            ensure_finite(angle, || format!("break angle of MTU '{name}'"))?;
            if !span.contains(&d) {
                return Err(KinematicsError::invalid(
                    format!("break DOF of MTU '{name}'"),
                    d,
                    "a break must be on a DOF the MTU spans",
                ));
            }
            own.push((d, angle.to_bits()));
        }
        own.sort_unstable();
        own.dedup();
        groups.entry((span, own)).or_default().push(m);
    }
    let mut plans = Vec::with_capacity(groups.len());
    for ((span, own), members) in &groups {
        let (counts, pieces) = piece_grids(spec, span, own, options)?;
        plans.push((span, counts, pieces, members));
    }
    let total: usize = plans
        .iter()
        .flat_map(|p| p.2.iter())
        .map(|g| n_nodes(&axes_of(g)))
        .sum();
    let done = AtomicUsize::new(0);
    let report = |n: usize| progress(done.fetch_add(n, Ordering::Relaxed) + n, total);
    let mut splines: Vec<Option<MtuSpline>> = vec![None; mtus.len()];
    for (span, counts, pieces, members) in plans {
        let g = members.len();
        let mut fitted: Vec<Vec<TensorSpline>> = vec![Vec::with_capacity(pieces.len()); g];
        for piece in &pieces {
            let samples = sample_group(spec, span, piece, members, sampler, &report)?;
            let axes = axes_of(piece);
            let n = n_nodes(&axes);
            for (j, &m) in members.iter().enumerate() {
                let values: Vec<f64> = (0..n).map(|node| samples[node * g + j]).collect();
                let spline = TensorSpline::interpolate(axes.clone(), &values, end)
                    .map_err(|e| context(e, &format!("MTU '{}'", mtus[m].name)))?;
                fitted[j].push(spline);
            }
        }
        for (j, &m) in members.iter().enumerate() {
            splines[m] = Some(MtuSpline {
                dofs: span.clone(),
                spline: PiecewiseSpline::new(counts.clone(), std::mem::take(&mut fitted[j]))?,
            });
        }
    }
    let splines = splines
        .into_iter()
        .map(|s| s.expect("every MTU is in exactly one group"))
        .collect();
    let source = format!(
        "grid fit, {end:?} end conditions, refinement {:?} for 1-4 DOFs",
        options.refine
    );
    MtuKinematics::new(spec.dofs.clone(), mtus, splines, source)
}

fn axes_of(piece: &[SubAxis]) -> Vec<Axis> {
    piece.iter().map(|s| s.axis).collect()
}

/// The pose at grid node `flat` (axis 0 fastest) of the DOFs `span` of `piece`.
fn node_pose(spec: &GridSpec, span: &[usize], piece: &[SubAxis], flat: usize, pose: &mut [f64]) {
    pose.copy_from_slice(&spec.reference);
    let mut rest = flat;
    for (&d, sub) in span.iter().zip(piece) {
        let axis = sub.axis;
        let j = rest % axis.n_nodes();
        rest /= axis.n_nodes();
        pose[d] = match j {
            0 if sub.lower_is_break => axis.lower() + BREAK_OFFSET,
            j if j == axis.intervals() && sub.upper_is_break => axis.upper() - BREAK_OFFSET,
            j => axis.node(j),
        };
    }
}

/// Samples the MTUs `members` at every node of `piece`: node-major,
/// `out[node * members.len() + j]`.
fn sample_group(
    spec: &GridSpec,
    span: &[usize],
    piece: &[SubAxis],
    members: &[usize],
    sampler: &dyn LengthSampler,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Vec<f64>> {
    let g = members.len();
    let mut out = vec![0.0; n_nodes(&axes_of(piece)) * g];
    out.par_chunks_mut(POSES_PER_TASK * g)
        .enumerate()
        .try_for_each(|(task, chunk)| {
            let mut pose = vec![0.0; spec.dofs.len()];
            for (k, lengths) in chunk.chunks_exact_mut(g).enumerate() {
                node_pose(spec, span, piece, task * POSES_PER_TASK + k, &mut pose);
                sampler.lengths(&pose, members, lengths).map_err(|source| {
                    KinematicsError::Sampler {
                        pose: spec.pose_text(&pose),
                        source,
                    }
                })?;
                for (j, &l) in lengths.iter().enumerate() {
                    ensure_finite(l, || {
                        format!(
                            "sampled length at pose [{}], MTU index {}",
                            spec.pose_text(&pose),
                            members[j]
                        )
                    })?;
                }
            }
            progress(chunk.len() / g);
            Ok::<(), KinematicsError>(())
        })?;
    Ok(out)
}

/// Which DOFs each of `n_mtus` MTUs spans: DOF `d` when a central difference of the length
/// over ±1 mrad of `d` exceeds `tolerance` (metres per radian) at any of `probes` poses spread
/// over the grid box (a Halton sequence, deterministic). Paths of gait2392 have exactly zero
/// moment arm about DOFs they do not cross, so any small tolerance (1e-6 m/rad) separates them.
pub fn detect_spans(
    spec: &GridSpec,
    n_mtus: usize,
    sampler: &dyn LengthSampler,
    probes: usize,
    tolerance: f64,
) -> Result<Vec<Vec<usize>>> {
    const DELTA: f64 = 1e-3;
    let n_dofs = spec.dofs.len();
    let all: Vec<usize> = (0..n_mtus).collect();
    let found: Vec<Vec<bool>> = (0..probes.max(1))
        .into_par_iter()
        .map(|p| {
            let mut pose: Vec<f64> = (0..n_dofs)
                .map(|d| {
                    let a = spec.axes[d];
                    a.lower()
                        + DELTA
                        + (a.upper() - a.lower() - 2.0 * DELTA)
                            * halton(p + 1, PRIMES[d % PRIMES.len()])
                })
                .collect();
            let (mut up, mut down) = (vec![0.0; n_mtus], vec![0.0; n_mtus]);
            let mut spanned = vec![false; n_mtus * n_dofs];
            for d in 0..n_dofs {
                let q = pose[d];
                for (sign, out) in [(1.0, &mut up), (-1.0, &mut down)] {
                    pose[d] = q + sign * DELTA;
                    sampler.lengths(&pose, &all, out).map_err(|source| {
                        KinematicsError::Sampler {
                            pose: spec.pose_text(&pose),
                            source,
                        }
                    })?;
                }
                pose[d] = q;
                for m in 0..n_mtus {
                    let slope = (up[m] - down[m]) / (2.0 * DELTA);
                    ensure_finite(slope, || {
                        format!(
                            "length change of MTU index {m} about DOF '{}'",
                            spec.dofs[d].name
                        )
                    })?;
                    spanned[m * n_dofs + d] = slope.abs() > tolerance;
                }
            }
            Ok(spanned)
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((0..n_mtus)
        .map(|m| {
            (0..n_dofs)
                .filter(|&d| found.iter().any(|f| f[m * n_dofs + d]))
                .collect()
        })
        .collect())
}

/// Settings of [`detect_kinks`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KinkOptions {
    /// Scan step, radians (default 2e-4).
    pub step: f64,
    /// A change of slope between neighbouring steps above this (m/rad) is a jump or a kink
    /// (default 5e-5: a 0.05 mm moment arm jump).
    pub slope_tolerance: f64,
    /// A change of curvature between neighbouring steps above this (m/rad²) is a corner of the
    /// moment arm (default 0.01; smooth gait2392 paths stay below 1e-4).
    pub curvature_tolerance: f64,
}

impl Default for KinkOptions {
    fn default() -> Self {
        KinkOptions {
            step: 2e-4,
            slope_tolerance: 5e-5,
            curvature_tolerance: 0.01,
        }
    }
}

/// The most breaks [`detect_kinks`] puts on one MTU along one DOF.
pub const MAX_KINKS: usize = 6;

/// Where each MTU's length is not smooth along one of its DOFs: a jump (a conditional path
/// point joining or leaving the path), a kink (a moment arm that jumps) or a corner of the
/// moment arm (a moving point whose function turns sharply, e.g. gait2392's vasti and rectus
/// femoris at knee 0°, where their `SimmSpline`s have three knots within 0.02°). A cubic
/// spline across any of these is off by about the jump, or `h × the kink`, or `h² × the
/// corner`, within an interval of it; split there, it is not.
///
/// Each DOF is scanned alone, the others at the reference pose, in steps of `options.step`:
/// with `s_i` the slope between samples `i` and `i + 1` and `c_i = (s_i − s_{i−1})/step`,
/// sample `i` is flagged when `|s_i − s_{i−1}|` or `|c_i − c_{i−1}|` exceeds its tolerance.
/// Runs of flagged samples become one break at their middle. More than [`MAX_KINKS`] breaks
/// of one MTU along one DOF is not a kink but a length that is rough everywhere (OpenSim's
/// wrapping over several surfaces stops its passes at 0.5 mm and refines tangent points to
/// 0.1°, so those lengths step by tiny amounts): then that DOF gets none. Returns, per MTU,
/// `(DOF index, angle)` breaks for [`fit_grid`]. Costs about `range / step` poses per DOF.
pub fn detect_kinks(
    spec: &GridSpec,
    spans: &[Vec<usize>],
    sampler: &dyn LengthSampler,
    options: &KinkOptions,
) -> Result<Vec<Vec<(usize, f64)>>> {
    let step = options.step;
    for (name, v) in [
        ("kink scan step", step),
        ("kink slope tolerance", options.slope_tolerance),
        ("kink curvature tolerance", options.curvature_tolerance),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(KinematicsError::invalid(name, v, "must be finite and > 0"));
        }
    }
    let mut breaks = vec![Vec::new(); spans.len()];
    for (d, axis) in spec.axes.iter().enumerate() {
        let members: Vec<usize> = (0..spans.len())
            .filter(|&m| spans[m].contains(&d))
            .collect();
        if members.is_empty() {
            continue;
        }
        let n = ((axis.upper() - axis.lower()) / step).floor() as usize + 1;
        let at = |i: usize| axis.lower() + i as f64 * step;
        let g = members.len();
        let mut lengths = vec![0.0; n * g];
        lengths
            .par_chunks_mut(POSES_PER_TASK * g)
            .enumerate()
            .try_for_each(|(task, chunk)| {
                let mut pose = spec.reference.clone();
                for (k, out) in chunk.chunks_exact_mut(g).enumerate() {
                    pose[d] = at(task * POSES_PER_TASK + k);
                    sampler.lengths(&pose, &members, out).map_err(|source| {
                        KinematicsError::Sampler {
                            pose: spec.pose_text(&pose),
                            source,
                        }
                    })?;
                }
                Ok::<(), KinematicsError>(())
            })?;
        for (j, &m) in members.iter().enumerate() {
            let slope = |i: usize| (lengths[(i + 1) * g + j] - lengths[i * g + j]) / step;
            let bend = |i: usize| (slope(i) - slope(i - 1)) / step;
            let flagged: Vec<usize> = (2..n.saturating_sub(1))
                .filter(|&i| {
                    (slope(i) - slope(i - 1)).abs() > options.slope_tolerance
                        || (bend(i) - bend(i - 1)).abs() > options.curvature_tolerance
                })
                .collect();
            let mut run: Vec<usize> = Vec::new();
            let mut found = Vec::new();
            for (k, &i) in flagged.iter().enumerate() {
                run.push(i);
                if flagged.get(k + 1).is_none_or(|&next| next > i + 2) {
                    let middle = run.iter().map(|&r| at(r)).sum::<f64>() / run.len() as f64;
                    found.push((d, middle));
                    run.clear();
                }
            }
            if found.len() <= MAX_KINKS {
                breaks[m].extend(found);
            }
        }
    }
    Ok(breaks)
}

/// `primary` with the breaks of `extra` that are farther than `tolerance` (radians) from every
/// break of `primary` on the same DOF, per MTU.
pub fn merge_breaks(
    primary: &[Vec<(usize, f64)>],
    extra: &[Vec<(usize, f64)>],
    tolerance: f64,
) -> Vec<Vec<(usize, f64)>> {
    primary
        .iter()
        .zip(extra)
        .map(|(p, e)| {
            let mut out = p.clone();
            for &(d, b) in e {
                if !p
                    .iter()
                    .any(|&(pd, pb)| pd == d && (pb - b).abs() <= tolerance)
                {
                    out.push((d, b));
                }
            }
            out
        })
        .collect()
}

const PRIMES: [usize; 8] = [2, 3, 5, 7, 11, 13, 17, 19];

/// The `index`-th element of the van der Corput sequence in base `base`, in (0, 1).
fn halton(mut index: usize, base: usize) -> f64 {
    let (mut f, mut r) = (1.0, 0.0);
    while index > 0 {
        f /= base as f64;
        r += f * (index % base) as f64;
        index /= base;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> GridSpec {
        let dofs = DofSet::from_names(&["a", "b", "c"]).unwrap();
        let axes = vec![
            Axis::new(-1.0, 1.0, 6).unwrap(),
            Axis::new(0.0, 2.0, 5).unwrap(),
            Axis::new(-0.5, 0.5, 4).unwrap(),
        ];
        GridSpec::new(dofs, axes, vec![0.0, 1.0, 0.0]).unwrap()
    }

    /// MTU 0 depends on a and c, MTU 1 on b only.
    fn sampler(pose: &[f64], mtus: &[usize], out: &mut [f64]) -> Result<(), SamplerError> {
        for (o, &m) in out.iter_mut().zip(mtus) {
            *o = match m {
                0 => 0.3 + 0.02 * pose[0].sin() * (1.0 + pose[2]),
                _ => 0.2 - 0.03 * pose[1] + 0.001 * pose[1].powi(3),
            };
        }
        Ok(())
    }

    #[test]
    fn spans_are_detected_and_the_fit_reproduces_the_sampler() {
        let spec = spec();
        let spans = detect_spans(&spec, 2, &sampler, 8, 1e-6).unwrap();
        assert_eq!(spans, vec![vec![0, 2], vec![1]]);
        let mtus = MtuSet::from_names(&["m0", "m1"]).unwrap();
        let calls = AtomicUsize::new(0);
        let kin = fit_grid(
            &spec,
            mtus,
            &spans,
            &[],
            &sampler,
            &GridOptions::default(),
            &|done, total| {
                assert!(done <= total);
                calls.fetch_add(1, Ordering::Relaxed);
            },
        )
        .unwrap();
        assert!(calls.load(Ordering::Relaxed) > 0);
        let mut frame = kin.buffer();
        let pose = [0.37, 1.21, -0.18];
        kin.evaluate(&pose, &mut frame).unwrap();
        let mut exact = [0.0; 2];
        sampler(&pose, &[0, 1], &mut exact).unwrap();
        assert!((frame.lengths()[0] - exact[0]).abs() < 2e-6);
        // MTU 1 is a cubic in b: reproduced exactly.
        assert!((frame.lengths()[1] - exact[1]).abs() < 1e-14);
        let expected = -(-0.03 + 0.003 * pose[1] * pose[1]);
        assert!((frame.moment_arms()[2] - expected).abs() < 1e-13);
    }

    /// A path whose length jumps by 1 mm where b crosses 1.3 (a conditional point): split
    /// there, the spline reproduces both sides; smooth, it rings around the jump.
    #[test]
    fn breaks_reproduce_a_switching_path() {
        let spec = spec();
        let jumpy = |pose: &[f64], _: &[usize], out: &mut [f64]| -> Result<(), SamplerError> {
            out[0] = 0.3 + 0.02 * pose[1].sin() + if pose[1] >= 1.3 { 0.001 } else { 0.0 };
            Ok(())
        };
        let fit = |breaks: &[Vec<(usize, f64)>]| {
            let mtus = MtuSet::from_names(&["m"]).unwrap();
            fit_grid(
                &spec,
                mtus,
                &[vec![1]],
                breaks,
                &jumpy,
                &GridOptions::default(),
                &|_, _| {},
            )
            .unwrap()
        };
        let found = detect_kinks(&spec, &[vec![1]], &jumpy, &KinkOptions::default()).unwrap();
        assert_eq!(found.len(), 1);
        assert_eq!(found[0].len(), 1, "{found:?}");
        assert!((found[0][0].1 - 1.3).abs() < 3e-4, "{found:?}");
        let (smooth, split) = (fit(&[]), fit(&[vec![(1, 1.3)]]));
        assert_eq!(split.spline(0).spline.counts(), &[2]);
        assert_eq!(split.spline(0).spline.breaks(0), &[1.3]);
        let (mut worst_smooth, mut worst_split) = (0.0f64, 0.0f64);
        let (mut fs, mut fp) = (smooth.buffer(), split.buffer());
        let mut exact = [0.0];
        for i in 0..=400 {
            let pose = [0.0, 2.0 * i as f64 / 400.0, 0.0];
            jumpy(&pose, &[0], &mut exact).unwrap();
            smooth.evaluate(&pose, &mut fs).unwrap();
            split.evaluate(&pose, &mut fp).unwrap();
            worst_smooth = worst_smooth.max((fs.lengths()[0] - exact[0]).abs());
            worst_split = worst_split.max((fp.lengths()[0] - exact[0]).abs());
        }
        assert!(worst_smooth > 3e-4, "{worst_smooth:e}");
        assert!(worst_split < 2e-5, "{worst_split:e}");
        let mtus = MtuSet::from_names(&["m"]).unwrap();
        let wrong = fit_grid(
            &spec,
            mtus,
            &[vec![1]],
            &[vec![(0, 0.5)]],
            &jumpy,
            &GridOptions::default(),
            &|_, _| {},
        );
        assert!(wrong.is_err());
    }

    #[test]
    fn sampler_failures_name_the_pose() {
        let spec = spec();
        let failing = |_: &[f64], _: &[usize], _: &mut [f64]| -> Result<(), SamplerError> {
            Err("no path".into())
        };
        let mtus = MtuSet::from_names(&["m0"]).unwrap();
        let err = fit_grid(
            &spec,
            mtus,
            &[vec![0]],
            &[],
            &failing,
            &GridOptions::default(),
            &|_, _| {},
        )
        .unwrap_err();
        assert!(err.to_string().contains("a=-1.000000"), "{err}");
        let bad = [vec![0, 1, 2, 0, 1]];
        let mtus = MtuSet::from_names(&["m0"]).unwrap();
        assert!(
            fit_grid(
                &spec,
                mtus,
                &bad,
                &[],
                &sampler,
                &GridOptions::default(),
                &|_, _| {}
            )
            .is_ok()
        );
        let mtus = MtuSet::from_names(&["m0"]).unwrap();
        assert!(
            fit_grid(
                &spec,
                mtus,
                &[vec![7]],
                &[],
                &sampler,
                &GridOptions::default(),
                &|_, _| {}
            )
            .is_err()
        );
    }
}
