//! The `packice` command line. Each subcommand lives in `src/cli/`; this file only parses the
//! arguments and reports errors.

use clap::{Parser, Subcommand};

mod cli;

/// packice: ship resistance in pack ice, DEM ice field with an embedded or OpenFOAM flow.
#[derive(Parser)]
#[command(version, about, long_about = None, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Generate a pack-ice field (paper §3.2) and write floes.csv, generation.json, a PNG top
    /// view and a VTK file; print the Tab. 3-style count table.
    Generate(cli::generate::Args),
    /// List the built-in scenes, or print one as TOML for editing.
    #[command(subcommand)]
    Scene(cli::scene::Command),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Generate(args) => cli::generate::run(args),
        Command::Scene(cmd) => cli::scene::run(cmd),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
