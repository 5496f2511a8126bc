//! `granlift sweep plan`: the task list of a sweep and its estimated cost.
//!
//! The cost of a task is `N · (thermal_steps + measure_steps)` particle-steps. The time is
//! estimated at the speed measured here and now: for each distinct system size (N, L_X, L_Y)
//! the first task of that size is run `--jobs` times at once from its own initial state, warmed
//! up (so that the shock in front of the obstacle forms) and then timed for a few thousand
//! steps; the estimate assumes that throughput for every task of that size (the cost per
//! particle-step also moves with γ_n, k and φ, by up to ≈ 20 %). `--speed` gives the speed
//! instead of measuring it.

use super::{load_sweep, particle_steps};
use clap::Args;
use granlift_engine::{Config, Simulation};
use granlift_sweep::Task;
use serde_json::json;
use std::path::PathBuf;
use std::process::ExitCode;

/// Flags of `granlift sweep plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// The sweep file (TOML, or JSON by the extension `.json`).
    file: PathBuf,
    /// Print JSON instead of the table.
    #[arg(long)]
    json: bool,
    /// Runs at once to estimate for (as `sweep run --jobs`) [default: the number of cores].
    #[arg(long, value_name = "J", allow_hyphen_values = true)]
    jobs: Option<usize>,
    /// Aggregate speed in ns per particle-step with J runs at once, instead of measuring it.
    #[arg(long, value_name = "NS")]
    speed: Option<f64>,
}

/// The measured speed for one system size.
struct Speed {
    n: u64,
    lx: f64,
    ly: f64,
    tasks: usize,
    /// Aggregate ns per particle-step with `jobs` runs at once.
    ns: f64,
    measured: bool,
}

/// Steps of warm-up and of timing for a system of `n` grains: about 5·10⁷ particle-steps
/// each, between 500 and 5000 steps.
fn calibration_steps(n: u64) -> u64 {
    (5e7 / n.max(1) as f64).clamp(500.0, 5000.0) as u64
}

/// Aggregate ns per particle-step of `jobs` copies of `cfg` run at once (seeds differ).
fn measure(cfg: &Config, jobs: usize) -> anyhow::Result<f64> {
    let steps = calibration_steps(cfg.system.n);
    let mut sims = (0..jobs)
        .map(|j| {
            let mut c = cfg.clone();
            c.system.seed = c.system.seed.wrapping_add(j as u64);
            let mut s = Simulation::new(c)?;
            s.advance(steps, &mut |_| {})?;
            Ok(s)
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let wall = crate::cmd::bench::advance_at_once(&mut sims, steps)?;
    let ps = (cfg.system.n * steps * jobs as u64) as f64;
    Ok(wall * 1e9 / ps)
}

fn speeds(tasks: &[Task], jobs: usize, given: Option<f64>) -> anyhow::Result<Vec<Speed>> {
    let mut out: Vec<Speed> = Vec::new();
    for t in tasks {
        let s = &t.config.engine.system;
        if let Some(sp) = out
            .iter_mut()
            .find(|sp| sp.n == s.n && sp.lx == s.lx && sp.ly == s.ly)
        {
            sp.tasks += 1;
            continue;
        }
        let (ns, measured) = match given {
            Some(ns) => (ns, false),
            None => (measure(&t.config.engine, jobs)?, true),
        };
        out.push(Speed {
            n: s.n,
            lx: s.lx,
            ly: s.ly,
            tasks: 1,
            ns,
            measured,
        });
    }
    Ok(out)
}

fn speed_of<'a>(speeds: &'a [Speed], t: &Task) -> &'a Speed {
    let s = &t.config.engine.system;
    speeds
        .iter()
        .find(|sp| sp.n == s.n && sp.lx == s.lx && sp.ly == s.ly)
        .unwrap_or(&speeds[0])
}

/// Runs the subcommand.
pub fn run(args: &PlanArgs) -> anyhow::Result<ExitCode> {
    let sweep = load_sweep(&args.file)?;
    let jobs = super::jobs(args.jobs)?;
    if let Some(s) = args.speed {
        if !(s.is_finite() && s > 0.0) {
            anyhow::bail!("--speed must be a finite number > 0 (ns per particle-step)");
        }
    }
    let tasks = sweep.tasks();
    if args.speed.is_none() && !args.json {
        eprintln!("measuring the speed of this machine ({jobs} run(s) at once) ...");
    }
    let speeds = speeds(tasks, jobs, args.speed)?;
    let total: u64 = tasks.iter().map(particle_steps).sum();
    // Aggregate ns per particle-step with `jobs` at once: wall = Σ cost · ns.
    let seconds: f64 = tasks
        .iter()
        .map(|t| particle_steps(t) as f64 * speed_of(&speeds, t).ns * 1e-9)
        .sum();
    let hours = seconds / 3600.0;
    if args.json {
        let v = json!({
            "points": sweep.point_count(),
            "grids": sweep.grids().iter().map(|g| json!({
                "name": g.name, "axes": g.axis_keys(), "members": g.members, "points": g.points.len(),
            })).collect::<Vec<_>>(),
            "axes": sweep.axis_keys(),
            "tasks": tasks.iter().map(|t| json!({
                "id": t.id, "name": t.name, "grid": t.grid, "point": t.point, "point_name": t.point_name,
                "member": t.member, "seed": t.seed,
                "params": t.params.iter().cloned().collect::<serde_json::Map<_, _>>(),
                "particle_steps": particle_steps(t),
            })).collect::<Vec<_>>(),
            "particle_steps": total,
            "jobs": jobs,
            "speed": speeds.iter().map(|s| json!({
                "n": s.n, "lx": s.lx, "ly": s.ly, "tasks": s.tasks,
                "ns_per_particle_step": s.ns, "measured": s.measured,
            })).collect::<Vec<_>>(),
            "hours": hours,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(ExitCode::SUCCESS);
    }
    let mut out = format!(
        "sweep {}: {} point(s) in {} grid(s), {} task(s)\n",
        args.file.display(),
        sweep.point_count(),
        sweep.grids().len(),
        tasks.len()
    );
    for g in sweep.grids() {
        let axes: Vec<String> = g
            .axes
            .iter()
            .map(|a| format!("{} ({})", a.keys.join(" + "), a.values.len()))
            .collect();
        out += &format!(
            "  grid {}: {} point(s) x {} member(s); axes {}\n",
            g.name.as_deref().unwrap_or("(the one)"),
            g.points.len(),
            g.members.len(),
            if axes.is_empty() {
                "none".to_string()
            } else {
                axes.join(", ")
            }
        );
    }
    out += &format!(
        "{:>6} {:>7} {:>20} {:>14}  name\n",
        "id", "member", "seed", "particle-steps"
    );
    for t in tasks {
        out += &format!(
            "{:>6} {:>7} {:>20} {:>14.3e}  {}\n",
            t.id,
            t.member,
            t.seed,
            particle_steps(t) as f64,
            t.name
        );
    }
    out += &format!("total: {:.3e} particle-steps\n", total as f64);
    for s in &speeds {
        out += &format!(
            "speed: {:.2} ns per particle-step for N = {}, {} x {} ({} task(s); {})\n",
            s.ns,
            s.n,
            s.lx,
            s.ly,
            s.tasks,
            if s.measured {
                format!("measured here with {jobs} run(s) at once")
            } else {
                "given by --speed".to_string()
            }
        );
    }
    let human = if seconds < 90.0 {
        format!("{seconds:.0} s")
    } else if seconds < 5400.0 {
        format!("{:.0} min", seconds / 60.0)
    } else if seconds < 172_800.0 {
        format!("{hours:.1} h")
    } else {
        format!("{:.1} days", seconds / 86_400.0)
    };
    out += &format!(
        "estimate: {hours:.3} hours ({human}) with {jobs} run(s) at once on this machine, {:.3} CPU-hours\n",
        hours * jobs as f64
    );
    print!("{out}");
    Ok(ExitCode::SUCCESS)
}
