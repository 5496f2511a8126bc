//! `granlift`: the command-line front end of the granlift workspace.
//!
//! Only this crate prints, parses arguments, exits or knows file layouts; everything it does
//! is a thin layer over the library crates. `main` converts the raw flags into validated
//! library inputs before any work starts (ripgrep's `main → run` pattern).

mod cmd;
mod csv;
mod export;
mod files;
mod interrupt;
mod paper;
mod plot;
mod progress;
mod rundir;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Granular stream of soft frictional disks past a fixed tilted ellipse: lift and drag from
/// discrete-element simulation and from the dilute-stream theory.
///
/// Units (docs/conventions.md): disk diameter d = 1, disk mass m = 1, spring constant κ sets the force
/// scale; the stream moves along +x at speed U; lift is the force on the obstacle along +y,
/// drag along +x; the tilt φ is the angle of the ellipse's major axis from +x, counter-clockwise
/// positive, in radians.
#[derive(Debug, Parser)]
#[command(name = "granlift", version, about, long_about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Dilute-stream theory of the lift and drag (docs/theory.md; the paper's Fig. 2 by default).
    Theory(cmd::theory::TheoryArgs),
    /// Run one simulation (the paper's default case with no config) and write its results.
    Run(cmd::run::RunArgs),
    /// Measure the restitution of a head-on collision with the engine's integrator.
    Collide(cmd::collide::CollideArgs),
    /// Time the engine on the paper's two systems (ns per particle-step).
    Bench(cmd::bench::BenchArgs),
    /// Write a run's initial state as a LAMMPS data file (for side-by-side comparisons).
    LammpsData(cmd::lammps_data::LammpsDataArgs),
    /// Plot a run, a merged grid point or a sweep table (SVG or PNG).
    Plot(cmd::plot::PlotArgs),
    /// Reproduce the paper's study: its sweep, then its figures, report.md and claims.json
    /// (presets quick and full; docs/reproduction.md).
    Reproduce(cmd::reproduce::ReproduceArgs),
    /// Sweep a grid of parameters with ensembles of runs: plan, run (resumable, sharded),
    /// status, merge into one table, SLURM job arrays (docs/sweeps.md).
    Sweep(cmd::sweep::SweepArgs),
}

fn run() -> anyhow::Result<ExitCode> {
    let cli = Cli::parse();
    match cli.command {
        Command::Theory(args) => cmd::theory::run(&args),
        Command::Run(args) => cmd::run::run(&args),
        Command::Collide(args) => cmd::collide::run(&args),
        Command::Bench(args) => cmd::bench::run(&args),
        Command::LammpsData(args) => cmd::lammps_data::run(&args),
        Command::Sweep(args) => cmd::sweep::run(&args),
        Command::Plot(args) => cmd::plot::run(&args),
        Command::Reproduce(args) => cmd::reproduce::run(&args),
    }
}

fn main() -> ExitCode {
    match run() {
        Ok(code) => code,
        Err(err) => {
            eprintln!("granlift: error: {err:#}");
            ExitCode::from(2)
        }
    }
}
