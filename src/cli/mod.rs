//! Subcommands of the `packice` binary.

pub mod generate;
pub mod hull;
pub mod scene;
