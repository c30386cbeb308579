//! One module per subcommand: its arguments (clap) and what it runs.

pub mod envelope;
pub mod inspect;
pub mod kinematics;
pub mod mtu;
pub mod muscle_analysis;
pub mod primitives;
pub mod stances;
pub mod synergies;
