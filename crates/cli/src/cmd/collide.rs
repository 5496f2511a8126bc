//! `granlift collide`: the restitution the engine's integrator delivers in a head-on
//! collision, beside the closed forms.

use clap::builder::PossibleValuesParser;
use clap::{Args, ValueEnum};
use granlift_contact::LawKind;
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
    /// Normal damping rate γ_n, in the law's convention as LAMMPS' (γ_n m_eff v_n for the
    /// linear laws) [default: 10].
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
    /// The contact law (`contact.law`; a history law with κ_t = 2κ/7).
    #[arg(long, default_value = "hooke", value_parser = PossibleValuesParser::new(LawKind::ALL.map(LawKind::name)))]
    law: String,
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
    let law = LawKind::from_name(&args.law)
        .ok_or_else(|| anyhow::anyhow!("unknown contact law `{}`", args.law))?;
    let gamma_n = match (args.gamma_n, args.e) {
        (Some(g), _) => g,
        (None, Some(e)) => law
            .gamma_n_for(e, args.kappa, m_eff, args.clip)?
            .ok_or_else(|| {
                anyhow::anyhow!(
                    "--e: the {} law has no closed-form restitution to convert it with; give --gamma-n",
                    law.name()
                )
            })?,
        (None, None) => 10.0,
    };
    let c = Collision {
        kappa: args.kappa,
        gamma_n,
        clip: args.clip,
        dt: args.dt,
        speed: args.speed,
        target,
        law,
    };
    let r = head_on(&c)?;
    if args.json {
        let v = serde_json::json!({
            "measured": r.measured, "measured_min": r.measured_min, "measured_max": r.measured_max,
            "exact": r.exact, "approx": r.approx, "m_eff": r.m_eff, "contact_steps": r.contact_steps,
            "gamma_n": gamma_n, "kappa": args.kappa, "dt": args.dt, "speed": args.speed,
            "against": format!("{:?}", args.against).to_lowercase(), "clip": args.clip,
            "law": law.name(),
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!(
            "head-on collision against {:?} (m_eff = {}), {} law, kappa = {}, gamma_n = {} (damping {}), dt = {}, speed = {}{}",
            args.against, r.m_eff, law.name(), args.kappa, gamma_n, law.damping(), args.dt, args.speed, if args.clip { ", clipped" } else { "" }
        );
        println!("measured e = {:.6}  (range {:.6} .. {:.6} over contact-start phases, {} steps in contact)", r.measured, r.measured_min, r.measured_max, r.contact_steps);
        match (r.exact, r.approx) {
            (Some(exact), Some(approx)) => {
                println!("exact    e = {exact:.6}");
                println!("approx   e = {approx:.6}  (Silbert: exp(-gamma_n t_c/2), undamped t_c)");
            }
            _ => println!("no closed-form restitution for the {} law", law.name()),
        }
    }
    Ok(ExitCode::SUCCESS)
}
