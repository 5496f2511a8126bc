//! The files of one run (docs/outputs.md): `summary.json`, `forces.csv`, `fields.csv`,
//! `profiles.csv` and, on request, `snapshot.csv`; written by `granlift run` and by every task
//! of `granlift sweep run`.

use granlift_engine::{Simulation, Summary};
use std::fmt::Write as _;

/// The files of a finished (or interrupted) run, as `(name, contents)`, in the order written.
pub fn run_files(sim: &Simulation, summary: &Summary) -> anyhow::Result<Vec<(String, String)>> {
    let cfg = sim.config();
    let mut files = vec![(
        "summary.json".to_string(),
        serde_json::to_string_pretty(summary)? + "\n",
    )];
    if cfg.output.forces {
        files.push(("forces.csv".into(), forces_csv(sim)));
    }
    if cfg.output.fields {
        files.push(("fields.csv".into(), fields_csv(sim)));
    }
    if cfg.output.profiles {
        files.push(("profiles.csv".into(), profiles_csv(sim)));
    }
    if cfg.output.snapshot {
        files.push(("snapshot.csv".into(), snapshot_csv(sim)));
    }
    Ok(files)
}

fn forces_csv(sim: &Simulation) -> String {
    let f = &sim.measurements().forces;
    let mut s =
        String::from("step,lift,drag,lift_normal,lift_tangential,drag_normal,drag_tangential\n");
    for (b, step) in f.blocks.iter().zip(&f.end_steps) {
        let _ = writeln!(
            s,
            "{step},{:e},{:e},{:e},{:e},{:e},{:e}",
            b[1], b[0], b[3], b[5], b[2], b[4]
        );
    }
    s
}

fn fields_csv(sim: &Simulation) -> String {
    let f = &sim.measurements().fields;
    let mut s = String::from("ix,iy,x,y,number_density,area_fraction,mean_vx,mean_vy\n");
    let samples = f.samples.max(1) as f64;
    let area = f.wx * f.wy;
    for iy in 0..f.ny {
        for ix in 0..f.nx {
            let b = iy * f.nx + ix;
            let n = f.count[b];
            let rho = n / samples / area;
            let (vx, vy) = if n > 0.0 {
                (f.sum_vx[b] / n, f.sum_vy[b] / n)
            } else {
                (0.0, 0.0)
            };
            let _ = writeln!(
                s,
                "{ix},{iy},{},{},{rho:e},{:e},{vx:e},{vy:e}",
                (ix as f64 + 0.5) * f.wx,
                (iy as f64 + 0.5) * f.wy,
                rho * std::f64::consts::PI * 0.25
            );
        }
    }
    s
}

fn profiles_csv(sim: &Simulation) -> String {
    let m = sim.measurements();
    let p = &m.profiles;
    let steps = m.steps.max(1) as f64;
    let mut s = String::from("bin,alpha_lo,alpha_hi,contacts,contacts_per_step,mean_vx,mean_vy,mean_fn,mean_ft,fx_per_step,fy_per_step\n");
    for b in 0..p.bins {
        let n = p.count[b] as f64;
        let mean = |v: f64| if n > 0.0 { v / n } else { 0.0 };
        let _ = writeln!(
            s,
            "{b},{},{},{},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
            p.edge(b),
            p.edge(b + 1),
            p.count[b],
            n / steps,
            mean(p.sum_vx[b]),
            mean(p.sum_vy[b]),
            mean(p.sum_fn[b]),
            mean(p.sum_ft[b]),
            p.sum_fx[b] / steps,
            p.sum_fy[b] / steps
        );
    }
    s
}

fn snapshot_csv(sim: &Simulation) -> String {
    // Full-step velocities: the engine stores the leapfrog's half-step ones between steps.
    let p = &sim.full_step_state();
    let mut s = String::from("x,y,vx,vy,omega\n");
    for i in 0..p.len() {
        let _ = writeln!(
            s,
            "{},{},{},{},{}",
            p.x[i], p.y[i], p.vx[i], p.vy[i], p.omega[i]
        );
    }
    s
}
