//! One module per subcommand: its arguments (clap) and what it runs.

pub mod inspect;
pub mod mtu;
pub mod stances;
