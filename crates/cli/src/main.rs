//! `granlift`: the command-line front end of the granlift workspace.
//!
//! Only this crate prints, parses arguments, exits or knows file layouts; everything it does
//! is a thin layer over the library crates. `main` converts the raw flags into validated
//! library inputs before any work starts (ripgrep's `main → run` pattern).

#[macro_use]
mod out {
    //! Printing that survives closed pipes and vanished terminals (docs/cli.md, "Exit
    //! status"). `println!`/`print!` and `eprintln!` are shadowed crate-wide by the macros
    //! here: a write to standard output that finds the pipe closed (EPIPE: `granlift theory
    //! | head -1`) ends the program quietly as a killed-by-SIGPIPE process does (status 141
    //! in a shell); any other failure writing standard output is an error; a write to
    //! standard error that fails is dropped, so that a run or a sweep whose terminal or log
    //! reader went away goes on, with its exit status unchanged.

    use std::io::Write;

    /// Writes to standard output; on a closed pipe, ends the program as SIGPIPE does.
    pub fn stdout(args: std::fmt::Arguments<'_>, newline: bool) {
        let mut o = std::io::stdout().lock();
        let r = o
            .write_fmt(args)
            .and_then(|()| if newline { o.write_all(b"\n") } else { Ok(()) })
            .and_then(|()| o.flush());
        match r {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => closed_pipe(),
            Err(e) => {
                stderr(format_args!(
                    "granlift: error: cannot write to standard output: {e}"
                ));
                std::process::exit(2);
            }
        }
    }

    /// Ends the program as a process killed by SIGPIPE (the conventional end of a
    /// producer whose reader went away), or with 141 where that cannot be emulated.
    pub fn closed_pipe() -> ! {
        let _ = signal_hook::low_level::emulate_default_handler(signal_hook::consts::SIGPIPE);
        std::process::exit(141)
    }

    /// Writes one line to standard error, dropping it if that fails.
    pub fn stderr(args: std::fmt::Arguments<'_>) {
        let mut e = std::io::stderr().lock();
        let _ = e.write_fmt(args).and_then(|()| e.write_all(b"\n"));
    }

    macro_rules! println {
        () => { $crate::out::stdout(format_args!(""), true) };
        ($($t:tt)*) => { $crate::out::stdout(format_args!($($t)*), true) };
    }
    macro_rules! print {
        ($($t:tt)*) => { $crate::out::stdout(format_args!($($t)*), false) };
    }
    macro_rules! eprintln {
        () => { $crate::out::stderr(format_args!("")) };
        ($($t:tt)*) => { $crate::out::stderr(format_args!($($t)*)) };
    }
}

mod cmd;
mod csv;
mod export;
mod files;
mod html;
mod interrupt;
mod json;
mod paper;
mod plot;
mod progress;
mod rundir;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Granular stream of soft frictional disks past a fixed tilted ellipse: lift and drag from
/// discrete-element simulation and from theory (the dilute stream, and a model of the dense layer).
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
    /// Theory of the lift and drag: the dilute stream (the default: the paper's Fig. 2) or the
    /// layer model (--model layer); docs/theory.md.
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
    // A write past a file size limit (`ulimit -f`) must fail with EFBIG, to be reported and
    // leave a resumable run, not kill the process (SIGXFSZ's default): a handler that only
    // sets a flag stands in for ignoring it.
    let _ = signal_hook::flag::register(
        signal_hook::consts::SIGXFSZ,
        std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false)),
    );
    match run() {
        Ok(code) => code,
        Err(err) => {
            eprintln!("granlift: error: {err:#}");
            ExitCode::from(2)
        }
    }
}
