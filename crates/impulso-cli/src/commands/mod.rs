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

/// A tendon model named on the command line (`rigid`, `elastic`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TendonChoice {
    /// Stiff tendon.
    Rigid,
    /// Elastic tendon, equilibrium solved every frame.
    Elastic,
}

impl From<TendonChoice> for impulso_model::TendonModel {
    fn from(choice: TendonChoice) -> Self {
        match choice {
            TendonChoice::Rigid => impulso_model::TendonModel::Rigid,
            TendonChoice::Elastic => impulso_model::TendonModel::ElasticEquilibrium,
        }
    }
}
