//! [`MtuKinematics`]: the splines of all MTUs of one subject, evaluated together.
//!
//! Memory layout, chosen for one frame in about a microsecond:
//!
//! * the coefficients of every MTU in one contiguous `Vec<f64>`, MTU after MTU, each with
//!   axis 0 fastest, so the four coefficients of the innermost contraction are adjacent;
//! * the distinct axes ("slots": a DOF with its bounds and intervals) listed once; at each
//!   frame the basis of each slot is computed once and shared by every MTU spanning that DOF;
//! * per MTU a small record (dimension, slots, strides, offsets) and no pointer chasing.
//! * unsplit 2-D and 3-D MTUs that share all their axes also in groups of four, their
//!   coefficients interleaved (a second copy), evaluated one MTU per SIMD lane.
//!
//! Evaluation writes into a caller-owned [`FrameBuffer`] and allocates nothing.

use rayon::prelude::*;

use impulso_core::ids::{DofSet, Identity, MtuSet, gait2392};

use crate::axis::{Axis, Basis, Clamp};
use crate::error::{KinematicsError, Result, ensure_finite};
use crate::kernel::value_and_gradient;
use crate::piecewise::PiecewiseSpline;
use crate::tensor::{MAX_COEFFICIENTS, MAX_DIMS, lane_strides, strides};

/// One MTU's spline and the DOFs of its axes.
#[derive(Debug, Clone, PartialEq)]
pub struct MtuSpline {
    /// Index into the set's DOFs of each spline axis, in axis order (no DOF twice).
    pub dofs: Vec<usize>,
    /// The spline of the MTU length (metres) over those DOFs (radians), in one piece or
    /// split at break angles ([`crate::piecewise`]).
    pub spline: PiecewiseSpline,
}

/// An MTU's spline with the MTU and its DOFs named (see [`MtuKinematics::from_named`]).
#[derive(Debug, Clone, PartialEq)]
pub struct NamedSpline {
    /// The MTU (e.g. `soleus_r`).
    pub mtu: String,
    /// The DOF of each spline axis, in axis order.
    pub dofs: Vec<String>,
    /// The spline.
    pub spline: PiecewiseSpline,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Slot {
    dof: usize,
    axis: Axis,
}

/// Per MTU: its DOFs, how it is split and where its pieces and moment arms are.
#[derive(Debug, Clone, Copy)]
struct Record {
    dims: usize,
    /// Whether the spline has more than one piece (else the piece is `first_piece`).
    split: bool,
    dofs: [usize; MAX_DIMS],
    counts: [usize; MAX_DIMS],
    /// Range of this axis' break angles in `MtuKinematics::breaks`.
    breaks: [(usize, usize); MAX_DIMS],
    first_piece: usize,
    arm_offset: usize,
}

/// Per piece: the slot of each axis, the coefficient strides and where its coefficients start.
/// Beyond the spline's axes the slot repeats the last axis' and the stride is 0, so every
/// record has four of each.
#[derive(Debug, Clone, Copy)]
struct PieceRecord {
    slots: [usize; MAX_DIMS],
    strides: [u32; MAX_DIMS],
    offset: usize,
}

/// Up to four unsplit MTUs whose splines share all their axes, contracted together with one
/// MTU per lane ([`crate::lanes::four_mtus`]) from their interleaved coefficients.
#[derive(Debug, Clone, Copy)]
struct Group {
    dims: usize,
    /// The MTUs of the lanes; lanes from `count` on repeat the first (computed, not written).
    mtus: [usize; 4],
    count: usize,
    slots: [usize; MAX_DIMS],
    strides: [u32; MAX_DIMS],
    /// Where the interleaved coefficients start in `MtuKinematics::grouped`.
    offset: usize,
}

/// The fewest MTUs of one shape that make a [`Group`] (with fewer, one by one is as fast).
const GROUP_MIN: usize = 3;

/// The most axes of a [`Group`]'s splines. With four, the MTUs in lanes do 788 vector
/// multiply–adds per four MTUs against 192 per MTU one by one: gait2392's group of three 4-D
/// MTUs was slower (callgrind), four would do about as many, and each costs a second copy of
/// 550 kB.
const GROUP_MAX_DIMS: usize = 3;

/// One spline box along one DOF, for the clamp flags: `(dof, lower, upper)`.
type DofBox = (usize, f64, f64);

/// Lengths and moment arms of a set of MTUs as functions of the joint angles, one
/// multidimensional cubic B-spline per MTU over exactly the DOFs it spans.
#[derive(Debug, Clone)]
pub struct MtuKinematics {
    dofs: DofSet,
    mtus: MtuSet,
    splines: Vec<MtuSpline>,
    source: String,
    defaults: Option<Vec<f64>>,
    slots: Vec<Slot>,
    records: Vec<Record>,
    pieces: Vec<PieceRecord>,
    breaks: Vec<f64>,
    coefficients: Vec<f64>,
    pairs: Vec<(usize, usize)>,
    /// The distinct boxes of the splines along each DOF, each at its last occurrence in MTU
    /// order: checking these flags every clamp the MTUs' own boxes would, identically.
    boxes: Vec<DofBox>,
    /// The DOFs of `slots`, each once, in the order they first appear there.
    slot_dofs: Vec<usize>,
    /// MTUs evaluated four at a time on the SIMD lanes, and their interleaved coefficients
    /// (a second copy of theirs).
    groups: Vec<Group>,
    grouped: Vec<f64>,
    /// The MTUs the SIMD lanes evaluate one by one (those in no group).
    singles: Vec<usize>,
}

/// Where one frame's results go; made by [`MtuKinematics::buffer`] and reused frame after
/// frame.
#[derive(Debug, Clone)]
pub struct FrameBuffer {
    bases: Vec<Basis>,
    lengths: Vec<f64>,
    moment_arms: Vec<f64>,
    clamps: Vec<Clamp>,
}

impl FrameBuffer {
    /// MTU lengths (metres), in the order of [`MtuKinematics::mtus`].
    pub fn lengths(&self) -> &[f64] {
        &self.lengths
    }

    /// Moment arms `r = −∂l/∂q` (metres per radian), one per (MTU, spanned DOF) pair in the
    /// order of [`MtuKinematics::moment_arm_pairs`].
    pub fn moment_arms(&self) -> &[f64] {
        &self.moment_arms
    }

    /// Per DOF (order of [`MtuKinematics::dofs`]): whether its angle was clamped into the
    /// bounds of some spline at this frame; that spline's length and moment arms are then
    /// those at the bound (so `r = −∂l/∂q` holds inside the bounds only).
    pub fn clamps(&self) -> &[Clamp] {
        &self.clamps
    }

    /// True when some DOF was clamped at this frame.
    pub fn any_clamped(&self) -> bool {
        self.clamps.iter().any(|c| *c != Clamp::Inside)
    }
}

/// [`MtuKinematics::evaluate`]'s contractions with the SIMD kernel, on the CPU's best lanes.
struct Contract<'a> {
    set: &'a MtuKinematics,
    pose: &'a [f64],
    buffer: &'a mut FrameBuffer,
}

impl crate::lanes::WithLanes for Contract<'_> {
    type Output = ();

    #[inline(always)]
    fn with_lanes<L: crate::lanes::Lanes>(self, lanes: L) {
        let Contract { set, pose, buffer } = self;
        set.contract(pose, buffer, Some(lanes));
    }
}

/// How often each DOF was clamped over a batch of frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ClampCount {
    /// Frames with the angle below the spline's lower bound.
    pub below: usize,
    /// Frames with the angle above the spline's upper bound.
    pub above: usize,
}

impl ClampCount {
    /// Frames clamped either way.
    pub fn total(&self) -> usize {
        self.below + self.above
    }
}

/// The results of [`MtuKinematics::evaluate_frames`].
#[derive(Debug, Clone, PartialEq)]
pub struct FramesOutput {
    /// Number of frames.
    pub n_frames: usize,
    /// Lengths, frame-major: `lengths[f * n_mtus + m]`.
    pub lengths: Vec<f64>,
    /// Moment arms, frame-major: `moment_arms[f * n_pairs + p]`, pairs as
    /// [`MtuKinematics::moment_arm_pairs`].
    pub moment_arms: Vec<f64>,
    /// Per DOF, how many frames were clamped.
    pub clamp_counts: Vec<ClampCount>,
}

/// One block of frames in [`MtuKinematics::evaluate_frames`]: its index, poses, lengths and
/// moment arms.
type Block<'a> = (usize, ((&'a [f64], &'a mut [f64]), &'a mut [f64]));

/// Frames per parallel task in [`MtuKinematics::evaluate_frames`]: below this, one thread.
const FRAMES_PER_TASK: usize = 256;

impl MtuKinematics {
    /// Builds the set. `splines[m]` belongs to `mtus[m]`; its DOF indices refer to `dofs`.
    /// `source` says where the splines come from (kept in the JSON file).
    pub fn new(
        dofs: DofSet,
        mtus: MtuSet,
        splines: Vec<MtuSpline>,
        source: impl Into<String>,
    ) -> Result<Self> {
        if mtus.is_empty() {
            return Err(KinematicsError::invalid(
                "MTU set",
                "empty",
                "need at least one MTU",
            ));
        }
        if splines.len() != mtus.len() {
            return Err(KinematicsError::LengthMismatch {
                what: "MTU splines".into(),
                expected: mtus.len(),
                found: splines.len(),
            });
        }
        let mut slots: Vec<Slot> = Vec::new();
        let mut records = Vec::with_capacity(splines.len());
        let mut pieces = Vec::new();
        let mut breaks = Vec::new();
        let mut coefficients = Vec::new();
        let mut pairs = Vec::new();
        let mut boxes: Vec<DofBox> = Vec::new();
        for (m, s) in splines.iter().enumerate() {
            let name = &mtus[m].name;
            let dims = s.spline.dims();
            if s.dofs.len() != dims {
                return Err(KinematicsError::LengthMismatch {
                    what: format!("DOFs of MTU '{name}'"),
                    expected: dims,
                    found: s.dofs.len(),
                });
            }
            let mut record = Record {
                dims,
                split: s.spline.pieces().len() > 1,
                dofs: [0; MAX_DIMS],
                counts: [1; MAX_DIMS],
                breaks: [(0, 0); MAX_DIMS],
                first_piece: pieces.len(),
                arm_offset: pairs.len(),
            };
            for (i, &dof) in s.dofs.iter().enumerate() {
                if dof >= dofs.len() || s.dofs[..i].contains(&dof) {
                    return Err(KinematicsError::invalid(
                        format!("DOF index of MTU '{name}'"),
                        dof,
                        format!("must be distinct indices below {}", dofs.len()),
                    ));
                }
                record.dofs[i] = dof;
                let bounds = (dof, s.spline.lower(i), s.spline.upper(i));
                boxes.retain(|b| *b != bounds);
                boxes.push(bounds);
                record.counts[i] = s.spline.counts()[i];
                record.breaks[i] = (breaks.len(), breaks.len() + s.spline.breaks(i).len());
                breaks.extend_from_slice(s.spline.breaks(i));
                pairs.push((m, dof));
            }
            for piece in s.spline.pieces() {
                let mut p = PieceRecord {
                    slots: [0; MAX_DIMS],
                    strides: lane_strides(strides(piece.axes())),
                    offset: coefficients.len(),
                };
                for (i, (&dof, &axis)) in s.dofs.iter().zip(piece.axes()).enumerate() {
                    let slot = Slot { dof, axis };
                    p.slots[i] = match slots.iter().position(|x| *x == slot) {
                        Some(k) => k,
                        None => {
                            slots.push(slot);
                            slots.len() - 1
                        }
                    };
                }
                for i in dims..MAX_DIMS {
                    p.slots[i] = p.slots[dims - 1];
                }
                coefficients.extend_from_slice(piece.coefficients());
                if coefficients.len() > MAX_COEFFICIENTS {
                    return Err(KinematicsError::invalid(
                        "coefficients of the set",
                        format!("{} at MTU '{name}'", coefficients.len()),
                        format!("at most {MAX_COEFFICIENTS}"),
                    ));
                }
                pieces.push(p);
            }
            records.push(record);
        }
        let (groups, grouped, singles) = group(&records, &pieces, &coefficients);
        let mut slot_dofs: Vec<usize> = Vec::new();
        for slot in &slots {
            if !slot_dofs.contains(&slot.dof) {
                slot_dofs.push(slot.dof);
            }
        }
        Ok(MtuKinematics {
            dofs,
            mtus,
            splines,
            source: source.into(),
            defaults: None,
            slots,
            records,
            pieces,
            breaks,
            coefficients,
            pairs,
            boxes,
            slot_dofs,
            groups,
            grouped,
            singles,
        })
    }

    /// Builds a set from splines named by MTU and DOF names. DOFs and MTUs of gait2392 get
    /// their identities from [`impulso_core::ids::gait2392`] (short names, aliases) and its
    /// order; others follow in the order they appear. Fails on an MTU given twice.
    pub fn from_named(entries: Vec<NamedSpline>, source: impl Into<String>) -> Result<Self> {
        let known_dofs = gait2392::dofs();
        let known_mtus = gait2392::mtus();
        let order = |known: Option<usize>, seen: usize| known.map_or((1, seen), |k| (0, k));
        let mut dof_names: Vec<&str> = Vec::new();
        for e in &entries {
            for d in &e.dofs {
                if !dof_names.contains(&d.as_str()) {
                    dof_names.push(d);
                }
            }
        }
        let mut dof_ids: Vec<(usize, &str)> = dof_names.iter().copied().enumerate().collect();
        dof_ids.sort_by_key(|(seen, name)| order(known_dofs.index_of(name), *seen));
        let dofs = DofSet::new(
            dof_ids
                .iter()
                .map(|(_, name)| {
                    known_dofs
                        .find(name)
                        .cloned()
                        .unwrap_or_else(|| Identity::new(*name))
                })
                .collect(),
        )?;
        let mut entries: Vec<(usize, NamedSpline)> = entries.into_iter().enumerate().collect();
        entries.sort_by_key(|(seen, e)| order(known_mtus.index_of(&e.mtu), *seen));
        let mut identities = Vec::with_capacity(entries.len());
        let mut splines = Vec::with_capacity(entries.len());
        for (_, e) in entries {
            identities.push(
                known_mtus
                    .find(&e.mtu)
                    .cloned()
                    .unwrap_or_else(|| Identity::new(&e.mtu)),
            );
            let dofs = e
                .dofs
                .iter()
                .map(|d| dofs.require(d))
                .collect::<std::result::Result<Vec<_>, _>>()?;
            splines.push(MtuSpline {
                dofs,
                spline: e.spline,
            });
        }
        MtuKinematics::new(dofs, MtuSet::new(identities)?, splines, source)
    }

    /// The DOFs: a pose is one angle per DOF in this order (radians).
    pub fn dofs(&self) -> &DofSet {
        &self.dofs
    }

    /// The MTUs, in output order.
    pub fn mtus(&self) -> &MtuSet {
        &self.mtus
    }

    /// The spline of MTU `m`.
    ///
    /// # Panics
    ///
    /// If `m` is not below `mtus().len()` (`mtus().index_of` finds it by name).
    pub fn spline(&self, m: usize) -> &MtuSpline {
        &self.splines[m]
    }

    /// Where the splines come from.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// Keeps the model's default value of every DOF (radians, or metres for a translation; in
    /// [`MtuKinematics::dofs`] order): [`crate::evaluate_trial`] holds a DOF missing from a
    /// trial there, as `impulso mtu` does. Fails on a wrong count or a value that is not
    /// finite, naming the DOF.
    pub fn with_defaults(mut self, defaults: Vec<f64>) -> Result<Self> {
        if defaults.len() != self.dofs.len() {
            return Err(KinematicsError::LengthMismatch {
                what: "DOF defaults".into(),
                expected: self.dofs.len(),
                found: defaults.len(),
            });
        }
        if let Some(d) = defaults.iter().position(|v| !v.is_finite()) {
            return Err(KinematicsError::NonFinite {
                what: format!("the default of DOF '{}'", self.dofs[d].name),
                value: defaults[d],
            });
        }
        self.defaults = Some(defaults);
        Ok(self)
    }

    /// The model's default value of every DOF, when the set keeps them (a fit from a model;
    /// not a fit from MuscleAnalysis results, CEINMS-RT coefficients, or a file written before
    /// defaults were stored).
    pub fn defaults(&self) -> Option<&[f64]> {
        self.defaults.as_deref()
    }

    /// The (MTU index, DOF index) of each moment arm, MTU after MTU, DOFs in axis order.
    pub fn moment_arm_pairs(&self) -> &[(usize, usize)] {
        &self.pairs
    }

    /// Total number of spline coefficients (8 bytes each).
    pub fn n_coefficients(&self) -> usize {
        self.coefficients.len()
    }

    /// The DOFs some spline depends on (a pose must give them finite values).
    pub fn used_dofs(&self) -> Vec<usize> {
        let mut used: Vec<usize> = self.slots.iter().map(|s| s.dof).collect();
        used.sort_unstable();
        used.dedup();
        used
    }

    /// A buffer for [`MtuKinematics::evaluate`].
    pub fn buffer(&self) -> FrameBuffer {
        FrameBuffer {
            bases: self
                .slots
                .iter()
                .map(|s| s.axis.basis(s.axis.lower()))
                .collect(),
            lengths: vec![0.0; self.mtus.len()],
            moment_arms: vec![0.0; self.pairs.len()],
            clamps: vec![Clamp::Inside; self.dofs.len()],
        }
    }

    /// Lengths and moment arms of every MTU at `pose` (one angle per DOF, radians), into
    /// `buffer`. Angles outside a spline's bounds are clamped and flagged in
    /// [`FrameBuffer::clamps`]. Fails on a pose of the wrong length, a non-finite angle of a
    /// used DOF, or a buffer made by another set; allocates nothing. The tensor products run
    /// on SIMD lanes (AVX2 where the CPU has it); [`MtuKinematics::evaluate_scalar`] is the reference.
    pub fn evaluate(&self, pose: &[f64], buffer: &mut FrameBuffer) -> Result<()> {
        self.check(pose, buffer)?;
        crate::lanes::run(Contract {
            set: self,
            pose,
            buffer,
        });
        Ok(())
    }

    /// [`MtuKinematics::evaluate`] with the scalar kernel, one multiply–add at a time: the
    /// reference the SIMD lanes are tested against (equal within 1e-12 of the terms' scale).
    pub fn evaluate_scalar(&self, pose: &[f64], buffer: &mut FrameBuffer) -> Result<()> {
        self.check(pose, buffer)?;
        self.contract::<crate::lanes::Portable>(pose, buffer, None);
        Ok(())
    }

    /// Checks `pose` (the angles the slots need finite) and `buffer`.
    fn check(&self, pose: &[f64], buffer: &mut FrameBuffer) -> Result<()> {
        if pose.len() != self.dofs.len() {
            return Err(KinematicsError::LengthMismatch {
                what: "pose".into(),
                expected: self.dofs.len(),
                found: pose.len(),
            });
        }
        if buffer.bases.len() != self.slots.len()
            || buffer.lengths.len() != self.mtus.len()
            || buffer.moment_arms.len() != self.pairs.len()
            || buffer.clamps.len() != self.dofs.len()
        {
            return Err(KinematicsError::invalid(
                "frame buffer",
                "of another kinematics set",
                "make it with this set's buffer()",
            ));
        }
        // The DOFs of the slots in the order they first appear: the first non-finite one is
        // that of the first slot whose angle is not finite.
        for &dof in &self.slot_dofs {
            ensure_finite(pose[dof], || format!("pose, DOF '{}'", self.dofs[dof].name))?;
        }
        Ok(())
    }

    /// The basis of every slot at `pose`, then every MTU's length and moment arms from them,
    /// contracted on `lanes`, or by the scalar kernel without them.
    #[inline(always)]
    fn contract<L: crate::lanes::Lanes>(
        &self,
        pose: &[f64],
        buffer: &mut FrameBuffer,
        lanes: Option<L>,
    ) {
        let FrameBuffer {
            bases,
            lengths,
            moment_arms,
            clamps,
        } = buffer;
        clamps.fill(Clamp::Inside);
        for &(dof, lower, upper) in &self.boxes {
            let q = pose[dof];
            if q < lower {
                clamps[dof] = Clamp::Below;
            } else if q > upper {
                clamps[dof] = Clamp::Above;
            }
        }
        for slot_basis in bases.iter_mut().zip(&self.slots) {
            let (basis, slot) = slot_basis;
            *basis = slot.axis.basis(pose[slot.dof]);
        }
        let Some(l) = lanes else {
            for m in 0..self.records.len() {
                self.one::<L>(m, pose, bases, lengths, moment_arms, None);
            }
            return;
        };
        for g in &self.groups {
            let b = g.slots.map(|slot| &bases[slot]);
            let c = &self.grouped[g.offset + 4 * cell_offset(&b, &g.strides)..];
            let out = crate::lanes::four_mtus(l, g.dims, c, &g.strides, &b);
            for (lane, &m) in g.mtus[..g.count].iter().enumerate() {
                lengths[m] = out[0][lane];
                let at = self.records[m].arm_offset;
                let arms = &mut moment_arms[at..at + g.dims];
                for (arm, d) in arms.iter_mut().zip(&out[1..]) {
                    *arm = -d[lane];
                }
            }
        }
        for &m in &self.singles {
            self.one(m, pose, bases, lengths, moment_arms, Some(l));
        }
    }

    /// MTU `m`'s length and moment arms, on `lanes` or by the scalar kernel.
    #[inline(always)]
    fn one<L: crate::lanes::Lanes>(
        &self,
        m: usize,
        pose: &[f64],
        bases: &[Basis],
        lengths: &mut [f64],
        moment_arms: &mut [f64],
        lanes: Option<L>,
    ) {
        let record = &self.records[m];
        let d = record.dims;
        let piece = if record.split {
            &self.pieces[record.first_piece + self.piece_of(record, pose)]
        } else {
            &self.pieces[record.first_piece]
        };
        let b = piece.slots.map(|slot| &bases[slot]);
        let base = piece.offset + cell_offset(&b, &piece.strides);
        let arms = &mut moment_arms[record.arm_offset..record.arm_offset + d];
        lengths[m] = match lanes {
            Some(l) => {
                let c = &self.coefficients[base..];
                crate::lanes::value_and_gradient(l, d, c, &piece.strides, &b, arms, true)
            }
            None => {
                let mut gradient = [0.0; MAX_DIMS];
                let strides = piece.strides.map(|s| s as usize);
                let c = &self.coefficients;
                let v = value_and_gradient(d, c, base, &strides, &b, &mut gradient);
                for (r, g) in arms.iter_mut().zip(&gradient) {
                    *r = -g;
                }
                v
            }
        };
    }

    /// The piece of a split spline that contains `pose` (its flat index among the record's).
    fn piece_of(&self, record: &Record, pose: &[f64]) -> usize {
        let (mut flat, mut stride) = (0, 1);
        for i in 0..record.dims {
            if record.counts[i] > 1 {
                let q = pose[record.dofs[i]];
                let (a, b) = record.breaks[i];
                flat += stride * self.breaks[a..b].iter().filter(|&&x| q >= x).count();
                stride *= record.counts[i];
            }
        }
        flat
    }

    /// Evaluates many frames: `poses` is frame-major (`poses[f * n_dofs + i]`). Frames are
    /// split across threads (rayon) in blocks of 256; results are identical to evaluating
    /// frame by frame.
    pub fn evaluate_frames(&self, poses: &[f64]) -> Result<FramesOutput> {
        let n_dofs = self.dofs.len();
        if n_dofs == 0 || !poses.len().is_multiple_of(n_dofs) {
            return Err(KinematicsError::LengthMismatch {
                what: "poses (frames × DOFs)".into(),
                expected: n_dofs * (poses.len() / n_dofs.max(1)).max(1),
                found: poses.len(),
            });
        }
        let n_frames = poses.len() / n_dofs;
        let (n_mtus, n_pairs) = (self.mtus.len(), self.pairs.len());
        let mut lengths = vec![0.0; n_frames * n_mtus];
        let mut moment_arms = vec![0.0; n_frames * n_pairs];
        let task = |(block, ((poses, lengths), arms)): Block<'_>| {
            let mut buffer = self.buffer();
            let mut counts = vec![ClampCount::default(); n_dofs];
            for (f, pose) in poses.chunks_exact(n_dofs).enumerate() {
                self.evaluate(pose, &mut buffer)
                    .map_err(|e| at_frame(e, block * FRAMES_PER_TASK + f))?;
                lengths[f * n_mtus..(f + 1) * n_mtus].copy_from_slice(&buffer.lengths);
                arms[f * n_pairs..(f + 1) * n_pairs].copy_from_slice(&buffer.moment_arms);
                for (count, clamp) in counts.iter_mut().zip(&buffer.clamps) {
                    match clamp {
                        Clamp::Inside => {}
                        Clamp::Below => count.below += 1,
                        Clamp::Above => count.above += 1,
                    }
                }
            }
            Ok(counts)
        };
        let (pose_block, length_block, arm_block) = (
            FRAMES_PER_TASK * n_dofs,
            FRAMES_PER_TASK * n_mtus.max(1),
            FRAMES_PER_TASK * n_pairs.max(1),
        );
        let counts: Vec<Result<Vec<ClampCount>>> = if n_frames > FRAMES_PER_TASK {
            poses
                .par_chunks(pose_block)
                .zip(lengths.par_chunks_mut(length_block))
                .zip(moment_arms.par_chunks_mut(arm_block))
                .enumerate()
                .map(task)
                .collect()
        } else {
            poses
                .chunks(pose_block)
                .zip(lengths.chunks_mut(length_block))
                .zip(moment_arms.chunks_mut(arm_block))
                .enumerate()
                .map(task)
                .collect()
        };
        let mut clamp_counts = vec![ClampCount::default(); n_dofs];
        for block in counts {
            for (total, c) in clamp_counts.iter_mut().zip(block?) {
                total.below += c.below;
                total.above += c.above;
            }
        }
        Ok(FramesOutput {
            n_frames,
            lengths,
            moment_arms,
            clamp_counts,
        })
    }

    /// The set as JSON text (see [`MtuKinematics::from_json`]). Numbers are written so that
    /// they read back exactly. With the `serde` feature.
    #[cfg(feature = "serde")]
    pub fn to_json(&self) -> Result<String> {
        Ok(serde_json::to_string(&self.file())?)
    }

    /// Reads a set written by [`MtuKinematics::to_json`], validating every spline. With the
    /// `serde` feature.
    #[cfg(feature = "serde")]
    pub fn from_json(text: &str) -> Result<Self> {
        MtuKinematics::from_file(serde_json::from_str(text)?)
    }

    /// The set as its file writes it.
    #[cfg(feature = "serde")]
    fn file(&self) -> KinematicsFile {
        KinematicsFile {
            format: FORMAT.into(),
            version: VERSION,
            source: self.source.clone(),
            dofs: self.dofs.clone(),
            defaults: self.defaults.clone(),
            mtus: self
                .splines
                .iter()
                .zip(self.mtus.iter())
                .map(|(s, id)| MtuEntry {
                    identity: id.clone(),
                    dofs: s.dofs.iter().map(|&d| self.dofs[d].name.clone()).collect(),
                    spline: s.spline.clone(),
                })
                .collect(),
        }
    }

    /// The set a file gives, validated.
    #[cfg(feature = "serde")]
    fn from_file(file: KinematicsFile) -> Result<Self> {
        if file.format != FORMAT || file.version != VERSION {
            return Err(KinematicsError::invalid(
                "kinematics file format",
                format!("{} version {}", file.format, file.version),
                format!("this build reads '{FORMAT}' version {VERSION}"),
            ));
        }
        let mut identities = Vec::with_capacity(file.mtus.len());
        let mut splines = Vec::with_capacity(file.mtus.len());
        for entry in file.mtus {
            let dofs = entry
                .dofs
                .iter()
                .map(|d| file.dofs.require(d))
                .collect::<std::result::Result<Vec<_>, _>>()?;
            identities.push(entry.identity);
            splines.push(MtuSpline {
                dofs,
                spline: entry.spline,
            });
        }
        let set = MtuKinematics::new(file.dofs, MtuSet::new(identities)?, splines, file.source)?;
        match file.defaults {
            Some(defaults) => set.with_defaults(defaults),
            None => Ok(set),
        }
    }
}

/// With the `serde` feature a set reads and writes as [`MtuKinematics::to_json`] writes it,
/// and reading validates it as [`MtuKinematics::from_json`] does.
#[cfg(feature = "serde")]
impl serde::Serialize for MtuKinematics {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        serde::Serialize::serialize(&self.file(), s)
    }
}

#[cfg(feature = "serde")]
impl<'de> serde::Deserialize<'de> for MtuKinematics {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let file = <KinematicsFile as serde::Deserialize>::deserialize(d)?;
        MtuKinematics::from_file(file).map_err(serde::de::Error::custom)
    }
}

/// The groups of [`Group`]: unsplit MTUs of two or three axes with the same slots, four at a
/// time in MTU order (a last group of at least [`GROUP_MIN`]); their interleaved coefficients;
/// and the MTUs left one by one.
fn group(
    records: &[Record],
    pieces: &[PieceRecord],
    coefficients: &[f64],
) -> (Vec<Group>, Vec<f64>, Vec<usize>) {
    let mut shapes: Vec<(usize, [usize; MAX_DIMS], Vec<usize>)> = Vec::new();
    let mut singles = Vec::new();
    for (m, r) in records.iter().enumerate() {
        if r.split || !(2..=GROUP_MAX_DIMS).contains(&r.dims) {
            singles.push(m);
            continue;
        }
        let slots = pieces[r.first_piece].slots;
        match shapes
            .iter_mut()
            .find(|(d, s, _)| *d == r.dims && *s == slots)
        {
            Some((_, _, members)) => members.push(m),
            None => shapes.push((r.dims, slots, vec![m])),
        }
    }
    let (mut groups, mut grouped) = (Vec::new(), Vec::new());
    for (dims, slots, members) in shapes {
        for chunk in members.chunks(4) {
            if chunk.len() < GROUP_MIN {
                singles.extend_from_slice(chunk);
                continue;
            }
            let mut mtus = [chunk[0]; 4];
            mtus[..chunk.len()].copy_from_slice(chunk);
            let piece = |lane: usize| &pieces[records[mtus[lane]].first_piece];
            let n = pieces
                .get(records[mtus[0]].first_piece + 1)
                .map_or(coefficients.len(), |next| next.offset)
                - piece(0).offset;
            let offset = grouped.len();
            for k in 0..n {
                for lane in 0..4 {
                    grouped.push(coefficients[piece(lane).offset + k]);
                }
            }
            groups.push(Group {
                dims,
                mtus,
                count: chunk.len(),
                slots,
                strides: piece(0).strides,
                offset,
            });
        }
    }
    singles.sort_unstable();
    (groups, grouped, singles)
}

fn at_frame(error: KinematicsError, frame: usize) -> KinematicsError {
    match error {
        KinematicsError::NonFinite { what, value } => KinematicsError::NonFinite {
            what: format!("{what} at frame {frame}"),
            value,
        },
        other => other,
    }
}

#[cfg(feature = "serde")]
const FORMAT: &str = "impulso-kinematics";
#[cfg(feature = "serde")]
const VERSION: u32 = 1;

#[cfg(feature = "serde")]
#[derive(serde::Serialize, serde::Deserialize)]
struct KinematicsFile {
    format: String,
    version: u32,
    source: String,
    dofs: DofSet,
    /// The DOFs' model defaults (absent in files written before they were stored, and in
    /// sets not fitted from a model: such files read as before).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    defaults: Option<Vec<f64>>,
    mtus: Vec<MtuEntry>,
}

#[cfg(feature = "serde")]
#[derive(serde::Serialize, serde::Deserialize)]
struct MtuEntry {
    #[serde(flatten)]
    identity: Identity,
    dofs: Vec<String>,
    spline: PiecewiseSpline,
}

/// The offset of the cell the bases `b` start in, in coefficients of a spline with `strides`.
/// `first < 2³²` (at most `MAX_INTERVALS` cells): the offsets cannot overflow.
#[inline(always)]
fn cell_offset(b: &[&Basis; MAX_DIMS], strides: &[u32; MAX_DIMS]) -> usize {
    b.iter()
        .zip(strides)
        .map(|(x, &s)| (x.first as u32 as usize) * s as usize)
        .sum()
}
