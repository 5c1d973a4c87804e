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
    /// Sail the scene's ship through its ice field at each speed and print the ice,
    /// open-water and total resistance; writes summary.json, time series, force histories,
    /// VTK frames and top views, with checkpoints (Ctrl-C stops, --resume continues).
    Run(cli::run::Args),
    /// The coupled mode: listen for OpenFOAM's function object (foam_case/Allrun starts
    /// both), sail the scene's ship at one speed with the CFD's hull force and sampled flow,
    /// and write the run folder of `packice run` plus the CFD forces and the flow recording
    /// (for `flow.model = "recorded"`). The scene's `[flow]` settings are used if its model is
    /// `openfoam`, the coupled defaults otherwise.
    Serve(cli::serve::Args),
    /// Combine finished runs of one scene on different fields (`run --seed K`): the ice
    /// resistance per speed with the 95 % interval of the spread between fields.
    Ensemble(cli::ensemble::Args),
    /// Error against run time: run the scene with one setting (the DEM step, the floe model,
    /// the sphere spacing, the field length, the flow) at several values on the same fields,
    /// and write each value's error against the finest with its interval, and its wall time.
    Study(cli::study::Args),
    /// A short stress of a scene before a long run: the ship sails from the ice edge at the
    /// fastest speed; checks the field, the step and its limit, overlaps, NaN/Inf, runaway
    /// floes, the energy balance and conservation, and prints pass or fail.
    Check(cli::check::Args),
    /// The recorded CFD flow against the double-body flow on lines round the hull (its side
    /// 2 to 20 cm off it, ahead of the stem, across the bow wave) at the floes' depth: a CSV
    /// and a table of their differences.
    FlowLines(cli::flow_lines::Args),
    /// Build (parametric) or check (STL) the scene's hull and write it as STL.
    Hull(cli::hull::HullArgs),
    /// Print the hull's hydrostatics at a draft and trim, and its floating equilibrium.
    Hydrostatics(cli::hull::HydrostaticsArgs),
    /// Print the hull's calm-water resistance at the scene's speeds (ITTC-1957 and
    /// Holtrop-Mennen 1982, model scale).
    OpenWater(cli::hull::OpenWaterArgs),
    /// Run the peer DEM benchmark on a LAMMPS/LIGGGHTS granular data file and print
    /// particle-steps per second, contacts and per-stage timings.
    Bench(cli::bench::Args),
    /// List the built-in scenes, or print one as TOML for editing.
    #[command(subcommand)]
    Scene(cli::scene::Command),
}

fn main() -> std::process::ExitCode {
    // NOTE: like other Unix tools, end quietly when the reader of our output goes away
    // (`packice ... | head`) instead of panicking on the broken pipe.
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of SIGPIPE before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Generate(args) => cli::generate::run(args),
        Command::Run(args) => cli::run::run(args),
        Command::Ensemble(args) => cli::ensemble::run(args),
        Command::Serve(args) => cli::serve::run(args),
        Command::Study(args) => cli::study::run(args),
        Command::Check(args) => cli::check::run(args),
        Command::FlowLines(args) => cli::flow_lines::run(args),
        Command::Hull(args) => cli::hull::run_hull(args),
        Command::Hydrostatics(args) => cli::hull::run_hydrostatics(args),
        Command::OpenWater(args) => cli::hull::run_open_water(args),
        Command::Bench(args) => cli::bench::run(args),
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
