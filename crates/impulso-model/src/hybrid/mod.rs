//! The EMG-assisted ("hybrid") mode of CEINMS (Sartori et al. 2014; CEINMS 0.9
//! `MinTorqueTrackEMGs`): at each frame, the excitations of some MTUs are synthesised and those
//! of others adjusted so that the moments track the inverse-dynamics moments while the
//! excitations stay small and close to the EMG. [`FrameSolver`] minimises one frame's
//! objective; [`HybridRoles`] and [`HybridWeights`] say what is optimised and how.

mod model;
mod solver;
mod weights;

pub use model::{HybridOptions, HybridOutput, HybridRun, HybridStart};
pub use solver::{FrameForces, FrameProblem, FrameSolution, FrameSolver, hybrid_objective};
pub use weights::{HybridRole, HybridRoles, HybridWeights};
