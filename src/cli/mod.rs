//! Subcommands of the `packice` binary.

pub mod bench;
pub mod build_id;
pub mod check;
pub mod ensemble;
pub mod flow_lines;
pub mod generate;
pub mod hull;
pub mod run;
pub mod run_folder;
pub mod run_output;
pub mod scene;
pub mod serve;
pub mod setup;
pub mod study;
pub mod study_jobs;
pub mod study_report;
