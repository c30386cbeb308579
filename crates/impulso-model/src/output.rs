//! What the model produces: one frame ([`FrameOutput`]), a whole trial ([`TrialOutput`]),
//! one MTU over a trial ([`MtuTrace`]).

use impulso_core::{TimeSeries, Unit};
use impulso_hill::{MtuOutput, Status};

use crate::Result;

/// The per-MTU quantities the model outputs, with their units.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// Neural excitation `e(t)` (before the delay), dimensionless.
    Excitation,
    /// Activation `a(t)`, dimensionless.
    Activation,
    /// MTU length `l_mt`, m.
    MtuLength,
    /// Fibre length `l_m`, m.
    FiberLength,
    /// `l_m / l_opt`.
    NormFiberLength,
    /// Fibre velocity `v_m`, m/s (positive = lengthening).
    FiberVelocity,
    /// `v_m / (v_max l_opt)` as used by the force–velocity curve (clipped to `[−1, 1]`).
    NormFiberVelocity,
    /// Pennation angle `φ`, rad.
    PennationAngle,
    /// Tendon strain `(l_t − l_ts)/l_ts` (0 with a rigid tendon).
    TendonStrain,
    /// MTU force `F_mt`, N.
    Force,
}

impl Quantity {
    /// Every quantity, in output order.
    pub const ALL: [Quantity; 10] = [
        Quantity::Excitation,
        Quantity::Activation,
        Quantity::MtuLength,
        Quantity::FiberLength,
        Quantity::NormFiberLength,
        Quantity::FiberVelocity,
        Quantity::NormFiberVelocity,
        Quantity::PennationAngle,
        Quantity::TendonStrain,
        Quantity::Force,
    ];

    /// The unit of the quantity.
    pub fn unit(self) -> Unit {
        match self {
            Quantity::MtuLength | Quantity::FiberLength => Unit::Metre,
            Quantity::FiberVelocity => Unit::MetrePerSecond,
            Quantity::PennationAngle => Unit::Radian,
            Quantity::Force => Unit::Newton,
            _ => Unit::Dimensionless,
        }
    }

    /// The position of the quantity in [`Quantity::ALL`] (and in the output arrays): the
    /// enum's discriminant, the variants being declared in output order.
    pub(crate) const fn index(self) -> usize {
        self as usize
    }

    /// The value of this quantity in one MTU frame.
    fn of(self, e: f64, a: f64, l_mt: f64, o: &MtuOutput) -> f64 {
        match self {
            Quantity::Excitation => e,
            Quantity::Activation => a,
            Quantity::MtuLength => l_mt,
            Quantity::FiberLength => o.fiber_length,
            Quantity::NormFiberLength => o.norm_fiber_length,
            Quantity::FiberVelocity => o.fiber_velocity,
            Quantity::NormFiberVelocity => o.fiber.norm_fiber_velocity,
            Quantity::PennationAngle => o.fiber.pennation_angle,
            Quantity::TendonStrain => o.tendon_strain,
            Quantity::Force => o.force,
        }
    }
}

/// Adds one frame's calibration penalty of one MTU (`MtuOutput::penalty`, CEINMS
/// `MTU::getPenalty`: the fibre-length penalty, plus `NO_ROOT_PENALTY` when the equilibrium
/// had no root) and counts the frames without root.
fn accumulate(penalty: &mut f64, no_root_frames: &mut usize, o: &MtuOutput) {
    *penalty += o.penalty();
    if o.status == Status::NoRoot {
        *no_root_frames += 1;
    }
}

/// Everything one frame produces, for every MTU (in the subject's order) and DOF. Owned by
/// the `Model` and overwritten at each step.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameOutput {
    pub(crate) values: [Vec<f64>; 10],
    pub(crate) status: Vec<Status>,
    pub(crate) moment_arms: Vec<f64>,
    pub(crate) moments: Vec<f64>,
    pub(crate) clamped: bool,
}

impl FrameOutput {
    pub(crate) fn new(n_mtus: usize, n_pairs: usize, n_dofs: usize) -> Self {
        FrameOutput {
            values: std::array::from_fn(|_| vec![0.0; n_mtus]),
            status: vec![Status::Rigid; n_mtus],
            moment_arms: vec![0.0; n_pairs],
            moments: vec![0.0; n_dofs],
            clamped: false,
        }
    }

    /// One quantity for every MTU.
    pub fn get(&self, quantity: Quantity) -> &[f64] {
        &self.values[quantity.index()]
    }

    /// MTU forces `F_mt`, N.
    pub fn forces(&self) -> &[f64] {
        self.get(Quantity::Force)
    }

    /// Activations.
    pub fn activations(&self) -> &[f64] {
        self.get(Quantity::Activation)
    }

    /// Joint moments `M_X = Σ r F_mt`, N·m, one per DOF of the subject.
    pub fn moments(&self) -> &[f64] {
        &self.moments
    }

    /// Moment arms, m, one per (MTU, DOF) pair (`Model::pairs`).
    pub fn moment_arms(&self) -> &[f64] {
        &self.moment_arms
    }

    /// How each MTU's fibre length was found (rigid, converged, no root, …).
    pub fn status(&self) -> &[Status] {
        &self.status
    }

    /// True when some joint angle was outside the kinematics' box and clamped to it.
    pub fn clamped(&self) -> bool {
        self.clamped
    }

    pub(crate) fn set_mtu(&mut self, m: usize, e: f64, a: f64, l_mt: f64, o: &MtuOutput) {
        for (q, column) in Quantity::ALL.iter().zip(self.values.iter_mut()) {
            column[m] = q.of(e, a, l_mt, o);
        }
        self.status[m] = o.status;
    }

    pub(crate) fn mtu_length_mut(&mut self) -> &mut [f64] {
        &mut self.values[Quantity::MtuLength.index()]
    }
}

/// A whole trial's outputs: per quantity, one column per MTU; one moment column per DOF.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialOutput {
    pub(crate) time: Vec<f64>,
    pub(crate) mtu_names: Vec<String>,
    pub(crate) dof_names: Vec<String>,
    /// `[quantity][mtu][frame]`.
    pub(crate) values: [Vec<Vec<f64>>; 10],
    /// `[dof][frame]`.
    pub(crate) moments: Vec<Vec<f64>>,
    pub(crate) penalty: Vec<f64>,
    pub(crate) no_root_frames: Vec<usize>,
    pub(crate) clamped_excitations: Vec<usize>,
}

impl TrialOutput {
    /// Frame times, s.
    pub fn time(&self) -> &[f64] {
        &self.time
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// True with no frame.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// The MTU names, in output order.
    pub fn mtu_names(&self) -> &[String] {
        &self.mtu_names
    }

    /// The DOF names, in output order.
    pub fn dof_names(&self) -> &[String] {
        &self.dof_names
    }

    /// One quantity of MTU `m` along the trial.
    ///
    /// # Panics
    /// If `m` is not below the number of MTUs.
    pub fn mtu(&self, quantity: Quantity, m: usize) -> &[f64] {
        &self.values[quantity.index()][m]
    }

    /// The moment about DOF `d` along the trial, N·m.
    ///
    /// # Panics
    /// If `d` is not below the number of DOFs.
    pub fn moment(&self, d: usize) -> &[f64] {
        &self.moments[d]
    }

    /// One quantity for every MTU as a series (columns named by MTU, with the unit).
    pub fn series(&self, quantity: Quantity) -> Result<TimeSeries> {
        Ok(TimeSeries::with_all(
            self.time.clone(),
            self.mtu_names.clone(),
            vec![quantity.unit(); self.mtu_names.len()],
            self.values[quantity.index()].clone(),
        )?)
    }

    /// The joint moments as a series (columns named by DOF, N·m).
    pub fn moments_series(&self) -> Result<TimeSeries> {
        Ok(TimeSeries::with_all(
            self.time.clone(),
            self.dof_names.clone(),
            vec![Unit::NewtonMetre; self.dof_names.len()],
            self.moments.clone(),
        )?)
    }

    /// MTU `m`'s calibration penalty summed over the frames:
    /// [`impulso_hill::fiber_length_penalty`] plus [`impulso_hill::NO_ROOT_PENALTY`] per frame
    /// without equilibrium (as CEINMS sums them).
    ///
    /// # Panics
    /// If `m` is not below the number of MTUs.
    pub fn penalty(&self, m: usize) -> f64 {
        self.penalty[m]
    }

    /// Frames where MTU `m`'s elastic equilibrium had no root (the documented fallback
    /// was used).
    ///
    /// # Panics
    /// If `m` is not below the number of MTUs.
    pub fn no_root_frames(&self, m: usize) -> usize {
        self.no_root_frames[m]
    }

    /// Filter inputs of MTU `m` outside `[0, 1]` that the activation clamped.
    ///
    /// # Panics
    /// If `m` is not below the number of MTUs.
    pub fn clamped_excitations(&self, m: usize) -> usize {
        self.clamped_excitations[m]
    }
}

/// A whole trial's outputs taken apart by [`TrialOutput::into_columns`]: the output's own
/// buffers, moved out, not copied (bindings hand them to another owner, e.g. numpy).
#[derive(Debug, Clone, PartialEq)]
pub struct TrialColumns {
    /// Frame times, s.
    pub time: Vec<f64>,
    /// The MTU names, in column order.
    pub mtu_names: Vec<String>,
    /// The DOF names, in column order.
    pub dof_names: Vec<String>,
    /// `[quantity][mtu][frame]`, the quantities in [`Quantity::ALL`] order
    /// ([`TrialColumns::quantity`] picks one).
    pub quantities: [Vec<Vec<f64>>; 10],
    /// `[dof][frame]`, N·m.
    pub moments: Vec<Vec<f64>>,
}

impl TrialColumns {
    /// One quantity's columns, one per MTU (`[mtu][frame]`).
    pub fn quantity(&self, quantity: Quantity) -> &[Vec<f64>] {
        &self.quantities[quantity.index()]
    }

    /// Moves one quantity's columns out (`[mtu][frame]`), leaving none in their place.
    pub fn take(&mut self, quantity: Quantity) -> Vec<Vec<f64>> {
        std::mem::take(&mut self.quantities[quantity.index()])
    }
}

impl TrialOutput {
    /// The output's columns, moved out without a copy (the penalties and counts, needed by
    /// calibration only, are dropped).
    pub fn into_columns(self) -> TrialColumns {
        TrialColumns {
            time: self.time,
            mtu_names: self.mtu_names,
            dof_names: self.dof_names,
            quantities: self.values,
            moments: self.moments,
        }
    }
}

/// One MTU simulated over a trial, into buffers the caller keeps and reuses (calibration
/// re-simulates only the MTUs a move changes): its force and fibre-length traces, and their
/// penalty.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MtuTrace {
    /// Activation at each frame.
    pub activation: Vec<f64>,
    /// `F_mt` at each frame, N.
    pub force: Vec<f64>,
    /// `l_m` at each frame, m.
    pub fiber_length: Vec<f64>,
    /// `l_m / l_opt` at each frame.
    pub norm_fiber_length: Vec<f64>,
    /// The penalty summed over the frames ([`TrialOutput::penalty`]).
    pub penalty: f64,
    /// Frames without equilibrium.
    pub no_root_frames: usize,
}

impl MtuTrace {
    /// Empty buffers for `n_frames` frames.
    pub fn with_frames(n_frames: usize) -> Self {
        MtuTrace {
            activation: Vec::with_capacity(n_frames),
            force: Vec::with_capacity(n_frames),
            fiber_length: Vec::with_capacity(n_frames),
            norm_fiber_length: Vec::with_capacity(n_frames),
            penalty: 0.0,
            no_root_frames: 0,
        }
    }

    pub(crate) fn clear(&mut self) {
        self.activation.clear();
        self.force.clear();
        self.fiber_length.clear();
        self.norm_fiber_length.clear();
        self.penalty = 0.0;
        self.no_root_frames = 0;
    }

    pub(crate) fn push(&mut self, a: f64, o: &MtuOutput) {
        self.activation.push(a);
        self.force.push(o.force);
        self.fiber_length.push(o.fiber_length);
        self.norm_fiber_length.push(o.norm_fiber_length);
        accumulate(&mut self.penalty, &mut self.no_root_frames, o);
    }
}

/// One MTU's columns of a [`TrialOutput`], filled frame by frame.
#[derive(Debug, Clone, Default)]
pub(crate) struct MtuColumns {
    pub values: [Vec<f64>; 10],
    pub penalty: f64,
    pub no_root_frames: usize,
    pub clamped_excitations: usize,
}

impl MtuColumns {
    pub fn with_frames(n: usize) -> Self {
        MtuColumns {
            values: std::array::from_fn(|_| Vec::with_capacity(n)),
            ..MtuColumns::default()
        }
    }

    pub fn push(&mut self, e: f64, a: f64, l_mt: f64, o: &MtuOutput) {
        for (q, column) in Quantity::ALL.iter().zip(self.values.iter_mut()) {
            column.push(q.of(e, a, l_mt, o));
        }
        accumulate(&mut self.penalty, &mut self.no_root_frames, o);
    }
}

#[cfg(test)]
mod tests {
    use super::{Quantity, TrialOutput};

    /// A two-frame output of two MTUs and one DOF whose every value is distinct.
    fn output() -> TrialOutput {
        let column = |q: usize, m: usize| vec![(10 * q + m) as f64, (10 * q + m) as f64 + 0.5];
        TrialOutput {
            time: vec![0.0, 0.01],
            mtu_names: vec!["soleus_r".into(), "tib_ant_r".into()],
            dof_names: vec!["ankle_angle_r".into()],
            values: std::array::from_fn(|q| (0..2).map(|m| column(q, m)).collect()),
            moments: vec![vec![-3.0, 4.0]],
            penalty: vec![0.0; 2],
            no_root_frames: vec![0; 2],
            clamped_excitations: vec![0; 2],
        }
    }

    #[test]
    fn into_columns_moves_the_buffers_out_unchanged() {
        let out = output();
        let time = out.time().as_ptr();
        let force = out.mtu(Quantity::Force, 1).as_ptr();
        let moment = out.moment(0).as_ptr();
        let expected = out.clone();
        let columns = out.into_columns();
        // The same allocations: moved, not copied.
        assert_eq!(columns.time.as_ptr(), time);
        assert_eq!(columns.quantity(Quantity::Force)[1].as_ptr(), force);
        assert_eq!(columns.moments[0].as_ptr(), moment);
        // And the same values, in the accessors' order.
        assert_eq!(columns.time, expected.time());
        assert_eq!(columns.mtu_names, expected.mtu_names());
        assert_eq!(columns.dof_names, expected.dof_names());
        for q in Quantity::ALL {
            for m in 0..2 {
                assert_eq!(columns.quantity(q)[m], expected.mtu(q, m), "{q:?}, MTU {m}");
            }
        }
        assert_eq!(columns.moments[0], expected.moment(0));
        let mut columns = columns;
        let forces = columns.take(Quantity::Force);
        assert_eq!(forces[1].as_ptr(), force);
        assert!(columns.quantity(Quantity::Force).is_empty());
    }

    #[test]
    fn a_quantity_indexes_its_place_in_all() {
        for (i, q) in Quantity::ALL.into_iter().enumerate() {
            assert_eq!(q.index(), i, "{q:?}");
        }
    }
}
