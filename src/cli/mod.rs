//! Subcommands of the `packice` binary.

pub mod generate;
pub mod scene;
