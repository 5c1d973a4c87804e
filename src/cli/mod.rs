//! Subcommands of the `packice` binary.

pub mod bench;
pub mod generate;
pub mod hull;
pub mod run;
pub mod scene;
