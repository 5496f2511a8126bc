//! `granlift bench`: end-to-end speed of the engine on the paper's two systems.
//!
//! Small: N = 2500, L = 100, a = 10. Large: N = 10000, L = 200, a = 40. Both k = 0.8,
//! φ = −π/4, reinsertion in x, periodic y, for γ_n = 10 and 100. Each run is warmed up for
//! `--warmup` steps (default 10⁴, so the shock has formed) and then timed over `--steps`.
//! With `--threads T > 1`, T independent runs (seeds 1..T) go at once, one per thread, and the
//! aggregate throughput is reported: the speed of an ensemble on T cores.

use clap::{Args, ValueEnum};
use granlift_engine::{Config, Simulation};
use serde::Serialize;
use std::process::ExitCode;
use std::time::Instant;

/// Which system to time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Case {
    /// N = 2500, L = 100, a = 10.
    Small,
    /// N = 10000, L = 200, a = 40.
    Large,
    /// Both.
    Both,
}

/// Flags of `granlift bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Which system.
    #[arg(long, value_enum, default_value_t = Case::Both)]
    case: Case,
    /// Warm-up steps before timing.
    #[arg(long, default_value_t = 10_000)]
    warmup: u64,
    /// Timed steps.
    #[arg(long, default_value_t = 10_000)]
    steps: u64,
    /// Independent runs at once, one per thread (ensemble throughput).
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Override one config key of every case (repeatable), e.g. `--set run.skin=0.5`.
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    set: Vec<String>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Serialize)]
struct Row {
    case: &'static str,
    gamma_n: f64,
    n: u64,
    threads: usize,
    steps: u64,
    wall_seconds: f64,
    ns_per_particle_step: f64,
    steps_per_rebuild: f64,
    /// Under `run.ballistic`: the mean fraction of grains stepped per timed step (0 without).
    active_fraction: f64,
    /// Under `run.ballistic`: the mean fraction of grains ballistic but materialised each step.
    watched_fraction: f64,
    /// Under `run.ballistic`: ballistic grains woken (touched) per timed step.
    wakes_per_step: f64,
}

/// The configuration of a bench case.
pub fn case_config(large: bool, gamma_n: f64, seed: u64) -> Config {
    let mut c = Config::paper_system(large);
    c.contact.gamma_n = Some(gamma_n);
    c.system.seed = seed;
    c
}

fn time_case(large: bool, gamma_n: f64, args: &BenchArgs) -> anyhow::Result<Row> {
    let threads = args.threads.max(1);
    let mut sims = Vec::with_capacity(threads);
    for t in 0..threads {
        let mut doc = serde_json::to_value(case_config(large, gamma_n, 1 + t as u64))?;
        for a in &args.set {
            granlift_runfile::apply_override(&mut doc, a)?;
        }
        let mut sim = Simulation::new(granlift_runfile::RunFile::from_value(doc)?.engine)?;
        sim.advance(args.warmup, &mut |_| {})?;
        sims.push(sim);
    }
    let rebuilds0 = sims[0].neighbor_rebuilds();
    let b0 = sims[0].ballistic_stats();
    let wall = advance_at_once(&mut sims, args.steps)?;
    let n = sims[0].particles().len() as u64;
    let ps = (n * args.steps * threads as u64) as f64;
    // The timed steps' share of the ballistic counters (means over all steps so far).
    let b1 = sims[0].ballistic_stats();
    let timed = |f: fn(&granlift_engine::BallisticStats) -> f64| {
        let k = (b1.steps - b0.steps).max(1) as f64;
        (f(&b1) * b1.steps as f64 - f(&b0) * b0.steps as f64) / k
    };
    Ok(Row {
        case: if large { "large" } else { "small" },
        // The γ_n the runs used, after any --set.
        gamma_n: sims[0].law().params().normal.gamma_n(),
        n,
        threads,
        steps: args.steps,
        wall_seconds: wall,
        ns_per_particle_step: wall * 1e9 / ps,
        steps_per_rebuild: args.steps as f64
            / (sims[0].neighbor_rebuilds() - rebuilds0).max(1) as f64,
        active_fraction: timed(|b| b.active_fraction),
        watched_fraction: timed(|b| b.watched_fraction),
        wakes_per_step: timed(|b| b.wakes_per_step),
    })
}

/// Advances every simulation by `steps` steps, each on its own thread, all at once; returns
/// the wall time in seconds.
pub fn advance_at_once(sims: &mut [Simulation], steps: u64) -> anyhow::Result<f64> {
    let start = Instant::now();
    std::thread::scope(|s| -> anyhow::Result<()> {
        let handles: Vec<_> = sims
            .iter_mut()
            .map(|sim| s.spawn(move || sim.advance(steps, &mut |_| {})))
            .collect();
        for h in handles {
            h.join()
                .map_err(|_| anyhow::anyhow!("a simulation thread panicked"))??;
        }
        Ok(())
    })?;
    Ok(start.elapsed().as_secs_f64())
}

/// Runs the subcommand.
pub fn run(args: &BenchArgs) -> anyhow::Result<ExitCode> {
    if args.steps == 0 {
        anyhow::bail!("--steps must be >= 1");
    }
    let cases: &[bool] = match args.case {
        Case::Small => &[false],
        Case::Large => &[true],
        Case::Both => &[false, true],
    };
    let mut rows = Vec::new();
    for &large in cases {
        for gamma_n in [10.0, 100.0] {
            rows.push(time_case(large, gamma_n, args)?);
        }
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        println!(
            "{:<6} {:>8} {:>6} {:>8} {:>8} {:>10} {:>14} {:>14} {:>7} {:>8}",
            "case",
            "gamma_n",
            "N",
            "threads",
            "steps",
            "wall [s]",
            "ns/part-step",
            "steps/rebuild",
            "active",
            "watched"
        );
        for r in &rows {
            println!(
                "{:<6} {:>8} {:>6} {:>8} {:>8} {:>10.3} {:>14.2} {:>14.1} {:>7.3} {:>8.3}",
                r.case,
                r.gamma_n,
                r.n,
                r.threads,
                r.steps,
                r.wall_seconds,
                r.ns_per_particle_step,
                r.steps_per_rebuild,
                r.active_fraction,
                r.watched_fraction
            );
        }
        if args.threads > 1 {
            println!(
                "(aggregate over {} independent runs, one per thread)",
                args.threads
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
