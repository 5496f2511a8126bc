//! `granlift collide`: the restitution the engine's integrator delivers in a head-on
//! collision, beside the closed forms.

use clap::{Args, ValueEnum};
use granlift_contact::restitution::{gamma_n_for, RestitutionFormula};
use granlift_engine::collide::{head_on, Collision, Target};
use std::process::ExitCode;

/// What the grain hits.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Against {
    /// Another free grain (m_eff = m/2).
    Disk,
    /// The fixed obstacle (m_eff = m).
    Obstacle,
}

/// Flags of `granlift collide`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct CollideArgs {
    /// Normal damping rate γ_n (damping force γ_n m_eff v_n) [default: 10].
    #[arg(long, conflicts_with = "e")]
    gamma_n: Option<f64>,
    /// Target restitution instead of γ_n, converted with the exact formula for this pair.
    #[arg(long)]
    e: Option<f64>,
    /// Spring constant κ.
    #[arg(long, default_value_t = 50_000.0)]
    kappa: f64,
    /// Time step Δt.
    #[arg(long, default_value_t = 0.001)]
    dt: f64,
    /// Approach speed (relative), in d per time unit.
    #[arg(long, default_value_t = 10.0)]
    speed: f64,
    /// What the grain hits.
    #[arg(long, value_enum, default_value_t = Against::Disk)]
    against: Against,
    /// Clip the normal force at zero.
    #[arg(long)]
    clip: bool,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// Runs the subcommand.
pub fn run(args: &CollideArgs) -> anyhow::Result<ExitCode> {
    let target = match args.against {
        Against::Disk => Target::Disk,
        Against::Obstacle => Target::Obstacle,
    };
    let m_eff = if matches!(target, Target::Disk) {
        0.5
    } else {
        1.0
    };
    let gamma_n = match (args.gamma_n, args.e) {
        (Some(g), _) => g,
        (None, Some(e)) => gamma_n_for(e, args.kappa, m_eff, RestitutionFormula::Exact, args.clip)?,
        (None, None) => 10.0,
    };
    let c = Collision {
        kappa: args.kappa,
        gamma_n,
        clip: args.clip,
        dt: args.dt,
        speed: args.speed,
        target,
    };
    let r = head_on(&c)?;
    if args.json {
        let v = serde_json::json!({
            "measured": r.measured, "measured_min": r.measured_min, "measured_max": r.measured_max,
            "exact": r.exact, "approx": r.approx, "m_eff": r.m_eff, "contact_steps": r.contact_steps,
            "gamma_n": gamma_n, "kappa": args.kappa, "dt": args.dt, "speed": args.speed,
            "against": format!("{:?}", args.against).to_lowercase(), "clip": args.clip,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!(
            "head-on collision against {:?} (m_eff = {}), kappa = {}, gamma_n = {}, dt = {}, speed = {}{}",
            args.against, r.m_eff, args.kappa, gamma_n, args.dt, args.speed, if args.clip { ", clipped" } else { "" }
        );
        println!("measured e = {:.6}  (range {:.6} .. {:.6} over contact-start phases, {} steps in contact)", r.measured, r.measured_min, r.measured_max, r.contact_steps);
        println!("exact    e = {:.6}", r.exact);
        println!(
            "approx   e = {:.6}  (Silbert: exp(-gamma_n t_c/2), undamped t_c)",
            r.approx
        );
    }
    Ok(ExitCode::SUCCESS)
}
