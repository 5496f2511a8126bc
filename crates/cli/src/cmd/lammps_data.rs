//! `granlift lammps-data`: the initial state of a run written as a LAMMPS data file, so that
//! LAMMPS can start from exactly the configuration granlift starts from (benches/lammps/).
//!
//! Layout (`atom_style sphere`: id type diameter density x y z): grains are type 1 with
//! diameter 1; the obstacle, which must be a circle (k = 1) since LAMMPS has no ellipse, is one
//! type-2 grain of diameter 2a at the box centre, to be held by `fix freeze`. Densities are
//! written as 1 and must be reset in the input with `set type 1 density/disc $(4.0/PI)` (LAMMPS
//! reads the density column with the sphere volume even in 2D; `benches/lammps/in.granlift`
//! resets it).

use crate::cmd::run::load_config;
use crate::files::write_atomic;
use anyhow::bail;
use clap::Args;
use granlift_engine::Simulation;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

/// Flags of `granlift lammps-data`.
#[derive(Debug, Args)]
pub struct LammpsDataArgs {
    /// Configuration file (TOML or JSON); absent: the defaults.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Override one key (repeatable), as for `granlift run`.
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    set: Vec<String>,
    /// Output data file (an existing one is kept unless --force).
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Replace an existing output file.
    #[arg(long)]
    force: bool,
}

/// Runs the subcommand.
pub fn run(args: &LammpsDataArgs) -> anyhow::Result<ExitCode> {
    let cfg = load_config(args.config.as_deref(), &args.set)?.engine;
    if args.out.is_dir() {
        bail!("{} is a directory; give a file name", args.out.display());
    }
    if args.out.exists() && !args.force {
        bail!("{} exists (--force replaces it)", args.out.display());
    }
    if cfg.obstacle.enabled && cfg.obstacle.k != 1.0 {
        bail!("LAMMPS has no ellipse: set obstacle.k=1 (a circle) or obstacle.enabled=false");
    }
    let sim = Simulation::new(cfg.clone())?;
    // In identity order (the storage order follows the cells under the ballistic scheme and
    // `run.reorder`).
    let p = &sim.full_step_state();
    let n_obs = usize::from(cfg.obstacle.enabled);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "LAMMPS data file written by granlift (seed {}, the units of docs/conventions.md)\n",
        cfg.system.seed
    );
    let _ = writeln!(s, "{} atoms\n2 atom types\n", p.len() + n_obs);
    let _ = writeln!(
        s,
        "0 {} xlo xhi\n0 {} ylo yhi\n-0.5 0.5 zlo zhi\n",
        cfg.system.lx, cfg.system.ly
    );
    s.push_str("Atoms # sphere\n\n");
    for i in 0..p.len() {
        let _ = writeln!(s, "{} 1 1.0 1.0 {:.17e} {:.17e} 0.0", i + 1, p.x[i], p.y[i]);
    }
    if n_obs == 1 {
        let _ = writeln!(
            s,
            "{} 2 {:.17e} 1.0 {:.17e} {:.17e} 0.0",
            p.len() + 1,
            2.0 * cfg.obstacle.a,
            0.5 * cfg.system.lx,
            0.5 * cfg.system.ly
        );
    }
    s.push_str("\nVelocities\n\n");
    for i in 0..p.len() {
        let _ = writeln!(
            s,
            "{} {:.17e} {:.17e} 0.0 0.0 0.0 {:.17e}",
            i + 1,
            p.vx[i],
            p.vy[i],
            p.omega[i]
        );
    }
    if n_obs == 1 {
        let _ = writeln!(s, "{} 0.0 0.0 0.0 0.0 0.0 0.0", p.len() + 1);
    }
    write_atomic(&args.out, s.as_bytes())?;
    Ok(ExitCode::SUCCESS)
}
