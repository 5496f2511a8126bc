//! The files of one run (docs/outputs.md): `summary.json`, `forces.csv`, `fields.csv` and
//! `fields.vti`, `profiles.csv`, on request the snapshot (`snapshot.csv`, `.vtp`, `.xyz`) and
//! the frames (`frames/`, `frames.pvd`, `frames.xyz`, `obstacle.vtp`); written by
//! `granlift run` and by every task of `granlift sweep run`, into a directory that the caller
//! then renames into place.

use crate::export::{fields_vti, particles_vtp, xyz_frame, FrameWriter};
use crate::files::write_file_durable;
use granlift_engine::{Simulation, Summary};
use std::fmt::Write as _;
use std::path::Path;

/// Runs `sim` to the end of its configuration (or until `stop()`), writing its frames into
/// `dir` as it goes (`output.frames_every`), then its files. Returns the summary and whether
/// the run was stopped early.
pub fn run_into(
    sim: &mut Simulation,
    dir: &Path,
    progress: &mut dyn FnMut(u64),
    stop: &dyn Fn() -> bool,
) -> anyhow::Result<(Summary, bool)> {
    let every = sim.config().output.frames_every;
    let mut frames = if every > 0 {
        Some(FrameWriter::new(dir, sim)?)
    } else {
        None
    };
    let mut frame_error = None;
    let (wall, interrupted) = sim.run_with_frames(progress, stop, every, &mut |s| match frames
        .as_mut()
        .map(|w| w.write(s))
    {
        Some(Err(e)) => {
            frame_error = Some(e);
            false
        }
        _ => true,
    })?;
    if let Some(e) = frame_error {
        return Err(e.context("writing a frame"));
    }
    if let Some(w) = frames {
        w.finish()?;
    }
    let summary = sim.summary(wall)?;
    for (name, contents) in run_files(sim, &summary)? {
        write_file_durable(&dir.join(name), contents.as_bytes())?;
    }
    Ok((summary, interrupted))
}

/// The files of a finished (or interrupted) run, as `(name, contents)`, in the order written
/// (the frames aside).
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
        if cfg.output.fields_vti {
            files.push(("fields.vti".into(), fields_vti(&sim.measurements().fields)));
        }
    }
    if cfg.output.profiles {
        files.push(("profiles.csv".into(), profiles_csv(sim)));
    }
    if cfg.output.snapshot {
        let p = sim.full_step_state();
        files.push(("snapshot.csv".into(), snapshot_csv(&p)));
        files.push(("snapshot.vtp".into(), particles_vtp(&p)));
        files.push(("snapshot.xyz".into(), xyz_frame(sim, &p)));
        if let Some(e) = sim.obstacle() {
            files.push(("obstacle.vtp".into(), crate::export::outline_vtp(e)));
        }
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

/// A number, or an empty cell where there is no data.
fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x:e}"))
}

/// One row per bin; densities are empty when no sample was taken, mean velocities where no
/// grain was seen.
fn fields_csv(sim: &Simulation) -> String {
    let f = &sim.measurements().fields;
    let mut s = String::from("ix,iy,x,y,number_density,area_fraction,mean_vx,mean_vy\n");
    let area = f.wx * f.wy;
    for iy in 0..f.ny {
        for ix in 0..f.nx {
            let b = iy * f.nx + ix;
            let n = f.count[b];
            let rho = (f.samples > 0).then(|| n / f.samples as f64 / area);
            let mean = |v: f64| (n > 0.0).then(|| v / n);
            let _ = writeln!(
                s,
                "{ix},{iy},{},{},{},{},{},{}",
                (ix as f64 + 0.5) * f.wx,
                (iy as f64 + 0.5) * f.wy,
                opt(rho),
                opt(rho.map(|r| r * std::f64::consts::PI * 0.25)),
                opt(mean(f.sum_vx[b])),
                opt(mean(f.sum_vy[b]))
            );
        }
    }
    s
}

/// One row per α bin; per-step rates are empty when no step was measured, means where the bin
/// saw no contact.
fn profiles_csv(sim: &Simulation) -> String {
    let m = sim.measurements();
    let p = &m.profiles;
    let per_step = |v: f64| (m.steps > 0).then(|| v / m.steps as f64);
    let mut s = String::from("bin,alpha_lo,alpha_hi,contacts,contacts_per_step,mean_vx,mean_vy,mean_fn,mean_ft,fx_per_step,fy_per_step\n");
    for b in 0..p.bins {
        let n = p.count[b] as f64;
        let mean = |v: f64| (n > 0.0).then(|| v / n);
        let _ = writeln!(
            s,
            "{b},{},{},{},{},{},{},{},{},{},{}",
            p.edge(b),
            p.edge(b + 1),
            p.count[b],
            opt(per_step(n)),
            opt(mean(p.sum_vx[b])),
            opt(mean(p.sum_vy[b])),
            opt(mean(p.sum_fn[b])),
            opt(mean(p.sum_ft[b])),
            opt(per_step(p.sum_fx[b])),
            opt(per_step(p.sum_fy[b]))
        );
    }
    s
}

/// The grains (identity order, full-step velocities: the engine stores the leapfrog's
/// half-step ones between steps).
fn snapshot_csv(p: &granlift_engine::Particles) -> String {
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
