//! A whole trial of one MTU at once.

use crate::online::{OnlineWindow, online_spline_velocity};
use crate::velocity::trial_spline_velocity;
use crate::{HillError, Mtu, MtuOutput, Result, TendonModel};

/// How fibre velocity is estimated over a trial.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VelocityEstimate {
    /// Frame by frame from the past fibre lengths, exactly as [`Mtu::step`] does (causal; the
    /// only choice with an elastic tendon, whose velocity is part of the equilibrium).
    History,
    /// From the Forsythe–Malcolm–Moler spline through the whole trial's fibre lengths
    /// (CEINMS 0.9 offline with a stiff tendon). Rigid tendon only.
    TrialSpline,
    /// From the Forsythe–Malcolm–Moler spline through the last 15 fibre lengths, its slope at
    /// the newest (CEINMS 0.9 online, [`crate::OnlineWindow`]). Causal; in
    /// [`simulate_trial`] rigid tendon only (an elastic frame: [`with_online_velocity`]).
    OnlineSpline,
}

/// Runs `mtu` over a trial: `time` (s, strictly increasing), MTU lengths (m) and activations,
/// one per frame, from a fresh state. Errors name the MTU and the frame.
pub fn simulate_trial(
    mtu: &Mtu,
    time: &[f64],
    mtu_length: &[f64],
    activation: &[f64],
    velocity: VelocityEstimate,
) -> Result<Vec<MtuOutput>> {
    for (what, found) in [
        ("MTU lengths", mtu_length.len()),
        ("activations", activation.len()),
    ] {
        if found != time.len() {
            return Err(HillError::LengthMismatch {
                what,
                expected: time.len(),
                found,
            });
        }
    }
    for (frame, t) in time.iter().enumerate() {
        if !t.is_finite() || (frame > 0 && *t <= time[frame - 1]) {
            return Err(HillError::InvalidInput {
                mtu: mtu.name().to_string(),
                input: "time",
                value: *t,
                frame,
                reason: "must be finite and strictly increasing",
            });
        }
    }
    match velocity {
        VelocityEstimate::History => {
            let mut state = mtu.new_state();
            let mut out = Vec::with_capacity(time.len());
            for i in 0..time.len() {
                let dt = if i == 0 { 0.0 } else { time[i] - time[i - 1] };
                out.push(mtu.step(&mut state, mtu_length[i], activation[i], dt)?);
            }
            Ok(out)
        }
        VelocityEstimate::TrialSpline | VelocityEstimate::OnlineSpline => {
            if mtu.options().tendon != TendonModel::Rigid {
                return Err(HillError::InvalidOption {
                    option: "velocity",
                    value: format!("{velocity:?}"),
                    reason: "a spline velocity needs a rigid tendon: an elastic tendon's \
                             velocity is part of each frame's equilibrium",
                });
            }
            let lengths: Vec<f64> = mtu_length
                .iter()
                .map(|&l| mtu.rigid_fiber_length(l))
                .collect();
            let velocities = if velocity == VelocityEstimate::TrialSpline {
                trial_spline_velocity(time, &lengths)?
            } else {
                let mut v = Vec::with_capacity(lengths.len());
                online_spline_velocity(time, &lengths, &mut v);
                v
            };
            lengths
                .iter()
                .zip(&velocities)
                .zip(mtu_length.iter().zip(activation))
                .enumerate()
                .map(|(frame, ((&l, &v), (&lmt, &a)))| rigid_frame(mtu, frame, lmt, l, v, a))
                .collect()
        }
    }
}

/// Frame `frame` of a rigid-tendon MTU at a known fibre length and velocity (a spline's):
/// [`Mtu::evaluate`] with the status [`crate::Status::Rigid`] and errors naming the frame.
pub fn rigid_frame(
    mtu: &Mtu,
    frame: usize,
    mtu_length: f64,
    fiber_length: f64,
    fiber_velocity: f64,
    activation: f64,
) -> Result<MtuOutput> {
    mtu.evaluate(mtu_length, fiber_length, fiber_velocity, activation)
        .map(|mut o| {
            o.status = crate::Status::Rigid;
            o
        })
        .map_err(|e| match e {
            HillError::InvalidInput {
                mtu,
                input,
                value,
                reason,
                ..
            } => HillError::InvalidInput {
                mtu,
                input,
                value,
                frame,
                reason,
            },
            other => other,
        })
}

/// An equilibrium-elastic frame `o` (from [`Mtu::step`], whose solve takes its velocity from
/// the fibre-length history) as CEINMS 0.9 logs it online: `o`'s fibre length is pushed into
/// `window` at abscissa `at`, the fibre velocity is the window's slope times `scale` (1 when
/// `at` is the time in s; the rate when it is the frame number), and the force is the fibre's
/// along the tendon at that velocity (CEINMS's `updateMuscleForce`); the tendon force stays
/// the equilibrium's.
pub fn with_online_velocity(
    mtu: &Mtu,
    window: &mut OnlineWindow,
    at: f64,
    scale: f64,
    activation: f64,
    mut o: MtuOutput,
) -> MtuOutput {
    let v = window.push(at, o.fiber_length) * scale;
    o.fiber_velocity = v;
    o.fiber = mtu.fiber_forces(o.fiber_length, v, activation);
    o.force = o.fiber.along_tendon;
    o
}
