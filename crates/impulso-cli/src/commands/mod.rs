//! One module per subcommand: its arguments (clap) and what it runs.

pub mod calibrate;
pub mod ceinms;
pub mod envelope;
pub mod hybrid;
pub mod inspect;
pub mod kinematics;
pub mod mtu;
pub mod muscle_analysis;
pub mod primitives;
pub mod run;
pub mod stances;

pub use stances::{Foot, vertical_force_column};
pub mod subject;
pub mod synergies;
