//! Save, restore, continue: a run checkpointed half way and restored gives the same bits as
//! the run never saved (docs/outputs.md, "Checkpoints, signals and resume"; `granlift run
//! --resume` does this with files).
//!
//! `cargo run --release --example save_restore` (seconds).

use granlift::engine::{Config, Simulation};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut cfg = Config::default();
    cfg.system.n = 600;
    cfg.system.lx = 50.0;
    cfg.system.ly = 50.0;
    cfg.obstacle.a = 5.0;
    cfg.run.thermal_steps = 1_000;
    cfg.run.measure_steps = 4_000;
    cfg.run.block = 500;

    // The whole run, never saved.
    let mut whole = Simulation::new(cfg.clone())?;
    whole.run(&mut |_| {})?;

    // The same run, stopped after 3000 steps (in the measurement), saved, restored, finished.
    let mut first = Simulation::new(cfg)?;
    use std::sync::atomic::{AtomicU64, Ordering::Relaxed};
    let taken = AtomicU64::new(0);
    first.run_until(
        &mut |k| {
            taken.fetch_add(k, Relaxed);
        },
        &|| taken.load(Relaxed) >= 3_000,
    )?;
    let bytes = first.checkpoint()?;
    drop(first);
    let mut second = Simulation::from_checkpoint(&bytes)?;
    println!(
        "saved at step {} ({} bytes), restored, continuing",
        second.steps(),
        bytes.len()
    );
    second.run(&mut |_| {})?;

    let (a, b) = (whole.summary(0.0)?, second.summary(0.0)?);
    let lift = |s: &granlift::engine::Summary| s.lift.mean.map(f64::to_bits);
    println!(
        "lift: whole run {:?}, restored run {:?}",
        a.lift.mean, b.lift.mean
    );
    let same = lift(&a) == lift(&b)
        && whole.particles().x == second.particles().x
        && whole.particles().vx == second.particles().vx;
    if !same {
        return Err("the restored run differs from the whole run".into());
    }
    println!("bit-identical: yes");
    Ok(())
}
