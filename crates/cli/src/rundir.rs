//! The files of one run (docs/outputs.md): `summary.json`, `forces.csv`, `fields.csv` and
//! `fields.vti`, `profiles.csv`, on request the snapshot (`snapshot.csv`, `.vtp`, `.xyz`) and
//! the frames (`frames/`, `frames.pvd`, `frames.xyz`, `obstacle.vtp`); written by
//! `granlift run` and by every task of `granlift sweep run`, into a directory that the caller
//! then renames into place.

use crate::export::{fields_vti, particles_vtp, xyz_frame, FrameWriter};
use crate::files::{write_atomic, write_file_durable};
use anyhow::Context;
use granlift_engine::sanity::{self, Finding, Severity};
use granlift_engine::{Every, Simulation, Summary};
use granlift_runfile::{OutputConfig, RunCheckpoint};
use std::cell::RefCell;
use std::fmt::Write as _;
use std::path::Path;

/// The checkpoint file of a run directory being built.
pub const CHECKPOINT: &str = "checkpoint.bin";

/// The configuration a run directory being built records from its start ([`config_doc`]'s
/// document), so that `--resume` of a run killed before it wrote `summary.json` can still
/// check that the checkpoint it finds is of that run; removed with the checkpoint.
pub const RECORD: &str = ".config.json";

/// Where a resumed run stands: its simulation, its output switches, its frames so far and its
/// wall time.
pub struct Resumed {
    /// The simulation, as checkpointed.
    pub sim: Simulation,
    /// The files it writes.
    pub output: OutputConfig,
    frames: Option<(Vec<(f64, String)>, u64)>,
    wall_seconds: f64,
}

/// Reads `dir/checkpoint.bin`, if there is one. Its envelope is checked first (magic,
/// version, length, CRC-32C over the whole payload): a damaged or foreign file is refused
/// with an error naming it, before anything is decoded; then the engine's part is read, with
/// its own checks (format version, checksum...).
pub fn read_checkpoint(dir: &Path) -> anyhow::Result<Option<Resumed>> {
    let path = dir.join(CHECKPOINT);
    if !path.exists() {
        return Ok(None);
    }
    // A kill -9 during an atomic write (a frame, the checkpoint) leaves its temporary file.
    crate::files::remove_stale_temps(dir)?;
    let bytes = std::fs::read(&path).with_context(|| format!("cannot read {}", path.display()))?;
    let ck = RunCheckpoint::decode(&bytes).map_err(|why| {
        anyhow::anyhow!(
            "{} is damaged ({why}): it cannot be resumed; start the run again, or restore the file from a copy",
            path.display()
        )
    })?;
    let sim = Simulation::from_checkpoint(&ck.engine)
        .with_context(|| format!("in {}", path.display()))?;
    let output = serde_json::from_str(&ck.output)
        .with_context(|| format!("the output switches in {}", path.display()))?;
    Ok(Some(Resumed {
        sim,
        output,
        frames: ck.frames,
        wall_seconds: ck.wall_seconds,
    }))
}

/// A run's configuration as one JSON document, as `summary.json` records it: the engine's
/// resolved configuration with the output switches under `output`. Two runs are of the same
/// configuration when these are equal; `first_difference_in` names where they are not.
pub fn config_doc(
    engine: &granlift_engine::Config,
    output: &OutputConfig,
) -> anyhow::Result<serde_json::Value> {
    let mut v = serde_json::to_value(engine.resolved())?;
    if let Some(c) = v.as_object_mut() {
        c.insert("output".into(), serde_json::to_value(output)?);
    }
    Ok(v)
}

fn write_checkpoint(
    dir: &Path,
    (sim, output): (&Simulation, &OutputConfig),
    frames: Option<&FrameWriter>,
    wall_seconds: f64,
) -> anyhow::Result<()> {
    // The frames the checkpoint counts must be on disk before it is.
    if let Some(f) = frames {
        f.sync()?;
    }
    let ck = RunCheckpoint {
        engine: sim.checkpoint()?,
        frames: frames.map(|f| f.position()),
        wall_seconds,
        output: serde_json::to_string(output).context("encoding the output switches")?,
    };
    let bytes = ck.encode().context("encoding the checkpoint")?;
    write_atomic(&dir.join(CHECKPOINT), &bytes)
}

/// Removes the checkpoint (and the [`RECORD`] of the configuration) of a finished run whose
/// files are all in `dir`, durably.
pub fn remove_checkpoint(dir: &Path) -> anyhow::Result<()> {
    for name in [CHECKPOINT, RECORD] {
        let f = dir.join(name);
        match std::fs::remove_file(&f) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(e).with_context(|| format!("cannot remove {}", f.display())),
        }
    }
    crate::files::sync_dir(dir)
}

/// How often (steps) a run's diagnostics are checked while it goes: cheap (a few
/// comparisons), and often enough to tell within seconds.
pub const SANITY_EVERY: u64 = 10_000;

/// Runs `sim` (new, with its output switches, or `resumed` from a checkpoint) to the end of
/// its configuration or until
/// `stop()`, writing into `dir` as it goes its frames (`output.frames_every`) and its
/// checkpoint (`run.checkpoint_every`), then the checkpoint of the state reached and its
/// files, all durably; the checkpoint stays, for the caller to remove with
/// [`remove_checkpoint`] once the directory is in its place. Every [`SANITY_EVERY`] steps the diagnostics so far are checked
/// (docs/model.md, "Sanity checks") and each finding not seen before, or grown from warning to
/// error, goes to `warn` as it happens, so that a long run does not hide its trouble until the
/// end. Returns the summary and whether the run was stopped early.
pub fn run_into(
    start: Result<(Simulation, OutputConfig), Resumed>,
    dir: &Path,
    progress: &mut dyn FnMut(u64),
    stop: &(dyn Fn() -> bool + Sync),
    warn: &mut dyn FnMut(&Finding),
) -> anyhow::Result<(Summary, bool)> {
    let (mut sim, output, frames_at, wall_before) = match start {
        Ok((sim, output)) => (sim, output, None, 0.0),
        Err(r) => (r.sim, r.output, Some(r.frames), r.wall_seconds),
    };
    let every = output.frames_every;
    let frames = RefCell::new(match (every > 0, frames_at) {
        (false, _) => None,
        (true, Some(Some((entries, xyz_len)))) => {
            Some(FrameWriter::resume(dir, &sim, entries, xyz_len)?)
        }
        (true, _) => Some(FrameWriter::new(dir, &sim)?),
    });
    let error: RefCell<Option<anyhow::Error>> = RefCell::new(None);
    let began = std::time::Instant::now();
    let fail = |e: anyhow::Error| {
        *error.borrow_mut() = Some(e);
        false
    };
    let mut frame = |s: &Simulation| match frames.borrow_mut().as_mut().map(|w| w.write(s)) {
        Some(Err(e)) => fail(e.context("writing a frame")),
        _ => true,
    };
    let mut checkpoint = |s: &Simulation| {
        let wall = wall_before + began.elapsed().as_secs_f64();
        match write_checkpoint(dir, (s, &output), frames.borrow().as_ref(), wall) {
            Ok(()) => true,
            Err(e) => fail(e.context("writing the checkpoint")),
        }
    };
    let ck_every = sim.config().run.checkpoint_every;
    // A resumed run's findings so far were told before it stopped.
    let mut told: Vec<(String, Severity)> =
        sanity::after(sim.config(), &sim.measurements().diagnostics)
            .into_iter()
            .map(|f| (f.code, f.severity))
            .collect();
    let mut watch = |s: &Simulation| {
        for f in sanity::after(s.config(), &s.measurements().diagnostics) {
            let key = (f.code.clone(), f.severity);
            if !told.contains(&key) {
                warn(&f);
                told.push(key);
            }
        }
        true
    };
    let (_, interrupted) = sim.run_with(
        progress,
        stop,
        &mut [
            Every {
                every,
                call: &mut frame,
            },
            Every {
                every: ck_every,
                call: &mut checkpoint,
            },
            Every {
                every: SANITY_EVERY,
                call: &mut watch,
            },
        ],
    )?;
    if let Some(e) = error.borrow_mut().take() {
        return Err(e);
    }
    let wall = wall_before + began.elapsed().as_secs_f64();
    let frames = frames.into_inner();
    // The checkpoint of the state reached is written first, stopped or finished, and kept
    // until every result file is durably in place: a write that fails (a full disk, a file
    // size limit) leaves a run that `--resume` finishes with the same files.
    write_checkpoint(dir, (&sim, &output), frames.as_ref(), wall)
        .context("writing the checkpoint")?;
    if let Some(w) = frames {
        w.finish()?;
    }
    let summary = sim.summary(wall)?;
    for (name, contents) in run_files(&sim, &summary, &output)? {
        write_file_durable(&dir.join(name), contents.as_bytes())?;
    }
    crate::files::sync_dir(dir)?;
    Ok((summary, interrupted))
}

/// The files of a finished (or interrupted) run, as `(name, contents)`, in the order written
/// (the frames aside).
pub fn run_files(
    sim: &Simulation,
    summary: &Summary,
    output: &OutputConfig,
) -> anyhow::Result<Vec<(String, String)>> {
    // summary.json: the summary with the theory beside it (docs/outputs.md); its `config` is
    // the run file's, the engine's configuration with the output switches.
    let (doc, error) = granlift::report::summary_document(summary, output)?;
    if let Some(e) = error {
        eprintln!("granlift: warning: summary.json has no theory block: {e}");
    }
    let mut files = vec![(
        "summary.json".to_string(),
        serde_json::to_string_pretty(&doc)? + "\n",
    )];
    if output.forces {
        files.push(("forces.csv".into(), forces_csv(sim)));
    }
    if output.fields {
        files.push(("fields.csv".into(), fields_csv(sim)));
        if output.fields_vti {
            files.push(("fields.vti".into(), fields_vti(&sim.measurements().fields)));
        }
    }
    if output.profiles {
        files.push(("profiles.csv".into(), profiles_csv(sim)));
    }
    if output.snapshot {
        let p = sim.full_step_state();
        files.push(("snapshot.csv".into(), snapshot_csv(&p)));
        files.push(("snapshot.vtp".into(), particles_vtp(&p)));
        files.push(("snapshot.xyz".into(), xyz_frame(sim, &p)));
        if let Some(e) = sim.obstacle_shape() {
            files.push(("obstacle.vtp".into(), crate::export::outline_vtp(e)));
        }
    }
    Ok(files)
}

/// The engine's summary of a run from its `summary.json` document: its `config` is the run
/// file's (the engine's configuration with the output switches), the summary's the engine's.
pub fn summary_of(mut doc: serde_json::Value) -> anyhow::Result<Summary> {
    if let Some(c) = doc.get_mut("config").and_then(|c| c.as_object_mut()) {
        c.remove("output");
    }
    Ok(serde_json::from_value(doc)?)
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
