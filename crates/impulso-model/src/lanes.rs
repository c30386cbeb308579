//! The model frame with its MTUs in lanes: [`Model::step`] and [`Model::step_prescribed`]
//! run the frame's MTUs through `impulso_hill::step_lanes` (four at a time, elastic
//! equilibria in lockstep) instead of one by one: bit-identical numbers, except in groups of
//! four Thelen2003 MTUs, whose exponentials the lanes compute with their own vector `exp`
//! (within 1e-12 relative of the scalar path; `docs/hill.md`). Used with the
//! fibre-length-history velocity (the online spline keeps the scalar path).

use impulso_hill::{MtuOutput, Status, VelocityEstimate, step_lanes};

use crate::model::{Model, finite_excitation};
use crate::{Quantity, Result};

/// The buffers of one lane frame, allocated once.
#[derive(Debug, Clone)]
pub(crate) struct FrameLanes {
    activations: Vec<f64>,
    outputs: Vec<MtuOutput>,
}

impl FrameLanes {
    /// The lane path for `n` MTUs when the options allow it (the history velocity).
    pub(crate) fn new(velocity: VelocityEstimate, n: usize) -> Option<Self> {
        (velocity == VelocityEstimate::History).then(|| FrameLanes {
            activations: vec![0.0; n],
            outputs: vec![REST; n],
        })
    }
}

/// A placeholder output, overwritten before it is read.
const REST: MtuOutput = MtuOutput {
    fiber_length: 0.0,
    norm_fiber_length: 0.0,
    fiber_velocity: 0.0,
    fiber: impulso_hill::FiberForces {
        norm_fiber_velocity: 0.0,
        pennation_angle: 0.0,
        active: 0.0,
        passive: 0.0,
        damping: 0.0,
        along_tendon: 0.0,
    },
    tendon_length: 0.0,
    tendon_strain: 0.0,
    tendon_force: 0.0,
    force: 0.0,
    residual: 0.0,
    iterations: 0,
    status: Status::Rigid,
};

/// The activations, the MTUs in lanes and the moments of the frame whose geometry is in
/// `model.out` (the excitations' count already checked).
pub(crate) fn advance(
    model: &mut Model,
    lanes: &mut FrameLanes,
    excitations: &[f64],
) -> Result<()> {
    for (m, &e) in excitations.iter().enumerate() {
        finite_excitation(&model.mtu_names[m], e, model.frames)?;
        let delayed = model.delay_lines[m].push(e);
        lanes.activations[m] = model.filters[m].step(delayed)?;
    }
    step_lanes(
        &model.mtus,
        &mut model.states,
        model.out.get(Quantity::MtuLength),
        &lanes.activations,
        model.dt,
        &mut lanes.outputs,
    )?;
    for (m, (o, &e)) in lanes.outputs.iter().zip(excitations).enumerate() {
        let l_mt = model.out.get(Quantity::MtuLength)[m];
        model.out.set_mtu(m, e, lanes.activations[m], l_mt, o);
    }
    model.finish_frame();
    Ok(())
}
