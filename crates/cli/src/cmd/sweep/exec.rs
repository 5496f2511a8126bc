//! `granlift sweep run`: runs the tasks of a sweep, `--jobs` at a time, each into
//! `DIR/runs/NAME/` (docs/sweeps.md).
//!
//! Before anything runs, every selected task's state is read: finished tasks are skipped
//! (rerunning resumes an interrupted sweep), and a finished task whose configuration differs
//! from the sweep's is an error that stops the command before it starts. Each task is then
//! claimed when a worker takes it (its partial directory created atomically, so two processes
//! never run the same task), run, and published by renaming the directory. A signal (Ctrl-C,
//! SIGTERM, SIGHUP, SIGUSR1) stops every run after its current step; each stopped task keeps
//! its checkpoint in its partial directory, and the next `sweep run` resumes it from there, as
//! it resumes a task whose process was killed outright (from its last periodic checkpoint). A
//! second Ctrl-C exits at once.
//!
//! Exit status: 0 when every selected task is done (or running in another process), 1 when
//! some failed (their errors are in `DIR/failed/`), 128 + the signal's number when stopped, 2
//! on bad input.

use super::layout::{now_s, Claim, Failure, Layout, Owner, State, TaskRecord};
use super::{load_sweep, particle_steps, select};
use anyhow::bail;
use clap::Args;
use granlift_engine::Simulation;
use granlift_sweep::{Shard, Sweep, Task};
use indicatif::ProgressBar;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Flags of `granlift sweep run`.
#[derive(Debug, Args)]
pub struct ExecArgs {
    /// The sweep file (TOML, or JSON by the extension `.json`).
    file: PathBuf,
    #[command(flatten)]
    opts: ExecOptions,
}

/// How to run the tasks of a sweep (`granlift sweep run`, `granlift reproduce`).
#[derive(Debug, Args, Clone)]
pub struct ExecOptions {
    /// The sweep directory (created if absent; see docs/sweeps.md for its layout).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Runs at once in this process, each on one thread [default: the number of cores].
    #[arg(long, value_name = "J", allow_hyphen_values = true)]
    pub jobs: Option<usize>,
    /// Only the tasks of shard I of N (1 <= I <= N): those whose id modulo N is I - 1.
    #[arg(
        long,
        value_name = "I/N",
        conflicts_with = "task",
        allow_hyphen_values = true
    )]
    pub shard: Option<Shard>,
    /// Only task K (its id in `granlift sweep plan`).
    #[arg(long, value_name = "K", allow_hyphen_values = true)]
    pub task: Option<usize>,
    /// Record this sweep in DIR even if DIR holds another one (tasks already run are kept
    /// where their configurations match; a finished task that differs is still an error).
    #[arg(long)]
    pub update: bool,
    /// Run even the grid points past a hard sanity limit (docs/model.md, "Sanity checks");
    /// their runs are flagged `"valid": false` and counted in the table's `n_invalid`.
    #[arg(long)]
    pub allow_unphysical: bool,
    /// No progress bar and no line per task.
    #[arg(long)]
    pub quiet: bool,
}

/// How one task ended.
enum Outcome {
    Done,
    Failed,
    Interrupted,
    /// Another process took it first.
    Elsewhere,
}

/// Everything a worker needs besides its task.
struct Ctx<'a> {
    layout: &'a Layout,
    owner: Owner,
    stop: &'a crate::interrupt::Stop,
    bar: &'a ProgressBar,
    /// Print a line per task on stderr (the bar is hidden: not a terminal).
    lines: bool,
    quiet: bool,
    finished: AtomicUsize,
    /// Tasks selected, and those of them done before this command: the bar counts done of
    /// selected.
    selected: usize,
    done_before: usize,
    /// Running tasks in their thermalisation and in their measurement, for the bar.
    thermalising: AtomicUsize,
    measuring: AtomicUsize,
}

/// Counts a running task in its phase for the bar, from its start to its end (dropped).
struct Phase<'a> {
    ctx: &'a Ctx<'a>,
    measuring: bool,
}

impl<'a> Phase<'a> {
    fn start(ctx: &'a Ctx<'a>, measuring: bool) -> Self {
        ctx.counter(measuring).fetch_add(1, Ordering::SeqCst);
        ctx.show();
        Self { ctx, measuring }
    }

    /// The task's thermalisation is over.
    fn measure(&mut self) {
        if !self.measuring {
            self.ctx.counter(true).fetch_add(1, Ordering::SeqCst);
            self.ctx.counter(false).fetch_sub(1, Ordering::SeqCst);
            self.measuring = true;
            self.ctx.show();
        }
    }
}

impl Drop for Phase<'_> {
    fn drop(&mut self) {
        self.ctx
            .counter(self.measuring)
            .fetch_sub(1, Ordering::SeqCst);
        self.ctx.show();
    }
}

impl<'a> Ctx<'a> {
    fn counter(&self, measuring: bool) -> &AtomicUsize {
        if measuring {
            &self.measuring
        } else {
            &self.thermalising
        }
    }

    /// The bar's message: tasks done of those selected, and the running ones by phase.
    fn show(&self) {
        let done = self.done_before + self.finished.load(Ordering::SeqCst);
        let (t, m) = (
            self.thermalising.load(Ordering::SeqCst),
            self.measuring.load(Ordering::SeqCst),
        );
        self.bar.set_message(format!(
            "{done}/{} tasks done, {} running ({t} thermalising, {m} measuring)",
            self.selected,
            t + m
        ));
    }

    fn say(&self, msg: String) {
        if self.quiet {
            return;
        }
        if self.lines {
            eprintln!("{msg}");
        } else {
            self.bar.println(msg);
        }
    }

    fn fail(&self, task: &Task, error: String) -> Outcome {
        self.say(format!("task {} {}: FAILED: {error}", task.id, task.name));
        let f = Failure {
            id: task.id,
            name: task.name.clone(),
            error,
            host: self.owner.host.clone(),
            shard: self.owner.shard.clone(),
            time: now_s(),
        };
        if let Err(e) = self.layout.record_failure(&f) {
            self.say(format!(
                "task {}: cannot record the failure: {e:#}",
                task.id
            ));
        }
        Outcome::Failed
    }

    fn run_task(&self, task: &Task) -> Outcome {
        let mut claim: Claim = match self.layout.claim(task, &self.owner) {
            Ok(Some(c)) => c,
            Ok(None) => return Outcome::Elsewhere,
            Err(e) => return self.fail(task, format!("{e:#}")),
        };
        // A task taken over from a process that was stopped or killed resumes from its
        // checkpoint.
        let dir = claim.dir().to_path_buf();
        // A checkpoint that is damaged, or of another configuration than the sweep gives the
        // task (a sweep file changed since, a directory copied in), is refused and kept, as
        // `granlift run --resume` refuses it: the task fails, naming the file, until the user
        // removes the partial directory.
        let start = match crate::rundir::read_checkpoint(&dir) {
            Ok(Some(r))
                if r.sim.config() == &task.config.engine && r.output == task.config.output =>
            {
                Err(r)
            }
            Ok(Some(r)) => {
                let docs = crate::rundir::config_doc(r.sim.config(), &r.output).and_then(|a| {
                    Ok((
                        a,
                        crate::rundir::config_doc(&task.config.engine, &task.config.output)?,
                    ))
                });
                let d = docs.ok().and_then(|(have, want)| {
                    super::layout::first_difference_in(
                        &have,
                        &want,
                        "config",
                        ("in the checkpoint", "in the sweep"),
                    )
                });
                return self.fail(
                    task,
                    format!(
                        "{} is the checkpoint of another configuration than this sweep gives the task ({}); nothing was resumed: remove {} to run the task afresh, or run the sweep into another --out",
                        dir.join(crate::rundir::CHECKPOINT).display(),
                        d.unwrap_or_else(|| "they differ".into()),
                        dir.display()
                    ),
                );
            }
            Ok(None) => match Simulation::new(task.config.engine.clone()) {
                Ok(s) => Ok((s, task.config.output.clone())),
                Err(e) => {
                    claim.abandon();
                    return self.fail(task, format!("{:#}", anyhow::Error::from(e)));
                }
            },
            Err(e) => {
                return self.fail(
                    task,
                    format!(
                        "{e:#} (in a sweep: remove {} to run the task afresh)",
                        dir.display()
                    ),
                );
            }
        };
        let n = task.config.engine.system.n;
        let thermal = task.config.engine.run.thermal_steps;
        let mut at = match &start {
            Ok(_) => 0,
            Err(r) => r.sim.steps(),
        };
        let mut phase = Phase::start(self, at >= thermal);
        let result = crate::rundir::run_into(
            start,
            &dir,
            &mut |k| {
                self.bar.inc(k * n);
                at += k;
                if at >= thermal {
                    phase.measure();
                }
                claim.heartbeat();
            },
            &|| self.stop.requested(),
            &mut |f| {
                self.say(format!(
                    "task {} {}: {} ({}): {}",
                    task.id,
                    task.name,
                    match f.severity {
                        granlift_engine::sanity::Severity::Warning => "warning",
                        granlift_engine::sanity::Severity::Error => "unphysical",
                    },
                    f.code,
                    f.message
                ))
            },
        );
        let summary = match result {
            // Stopped: the partial directory keeps the checkpoint; the next `sweep run` takes
            // the task over and resumes it.
            Ok((_, true)) => return Outcome::Interrupted,
            Ok((s, false)) => s,
            Err(e) => {
                // A task that could not write keeps its checkpoint, for the next `sweep run`
                // to finish; one whose physics failed (it would fail again) leaves nothing.
                let physics = e.chain().any(|c| c.is::<granlift_engine::EngineError>());
                if physics || !dir.join(crate::rundir::CHECKPOINT).exists() {
                    claim.abandon();
                    return self.fail(task, format!("{e:#}"));
                }
                return self.fail(
                    task,
                    format!(
                        "{e:#}; its checkpoint is kept in {}: once the cause is fixed, the same `granlift sweep run` finishes it",
                        dir.display()
                    ),
                );
            }
        };
        let wall = summary.perf.wall_seconds;
        let published = (|| -> anyhow::Result<granlift_engine::Summary> {
            let record = TaskRecord {
                id: task.id,
                name: task.name.clone(),
                grid: task.grid.clone(),
                point: task.point,
                point_name: task.point_name.clone(),
                member: task.member,
                seed: task.seed,
                params: task.params.iter().cloned().collect(),
                host: self.owner.host.clone(),
                shard: self.owner.shard.clone(),
                finished: now_s(),
            };
            let files = [(
                "task.json".to_string(),
                serde_json::to_string_pretty(&record)? + "\n",
            )];
            claim.publish(&files, &self.layout.run_dir(&task.name))?;
            Ok(summary)
        })();
        match published {
            Ok(s) => {
                self.layout.clear_failure(&task.name);
                self.finished.fetch_add(1, Ordering::SeqCst);
                self.show();
                let mean = |e: &granlift_engine::Estimate| {
                    e.mean.map_or("n/a".to_string(), |m| format!("{m:.3}"))
                };
                self.say(format!(
                    "task {} {}: done in {:.1} s, lift = {}, drag = {}{}",
                    task.id,
                    task.name,
                    wall,
                    mean(&s.lift),
                    mean(&s.drag),
                    if s.valid {
                        String::new()
                    } else {
                        let codes: Vec<&str> = s
                            .warnings
                            .iter()
                            .filter(|w| w.severity == granlift_engine::sanity::Severity::Error)
                            .map(|w| w.code.as_str())
                            .collect();
                        format!(
                            "; NOT VALID, past a hard sanity limit ({})",
                            codes.join(", ")
                        )
                    }
                ));
                Outcome::Done
            }
            Err(e) => self.fail(
                task,
                format!(
                    "{e:#}; its results and checkpoint are kept in {}: once the cause is fixed, the same `granlift sweep run` finishes it",
                    self.layout.partial(&task.name).display()
                ),
            ),
        }
    }
}

/// Runs the subcommand.
pub fn run(args: &ExecArgs) -> anyhow::Result<ExitCode> {
    execute(&load_sweep(&args.file)?, &args.opts)
}

/// Runs the selected tasks of `sweep` that are not done yet (see the module doc).
pub fn execute(sweep: &Sweep, args: &ExecOptions) -> anyhow::Result<ExitCode> {
    let jobs = super::jobs(args.jobs)?;
    let selected = select(sweep, args.shard, args.task)?;
    // The sanity checks that need only the configuration, once per grid point (the members
    // of a point differ only in their seed): warnings are printed, errors stop the sweep
    // before anything runs, as they stop `granlift run`.
    let mut unphysical = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    for t in &selected {
        if !seen.insert(t.point_name.clone()) {
            continue;
        }
        for f in granlift_engine::sanity::before(&t.config.engine) {
            let error = f.severity == granlift_engine::sanity::Severity::Error;
            if error {
                unphysical.push(t.point_name.clone());
            }
            if !args.quiet || error {
                eprintln!(
                    "granlift sweep: {} at point {}: {} ({})",
                    if error { "error" } else { "warning" },
                    t.point_name,
                    f.message,
                    f.code
                );
            }
        }
    }
    if !unphysical.is_empty() && !args.allow_unphysical {
        unphysical.dedup();
        eprintln!(
            "granlift sweep: error: {} grid point(s) past a hard sanity limit (docs/model.md, \"Sanity checks\"): {}; nothing was run (--allow-unphysical runs them anyway)",
            unphysical.len(),
            unphysical.join(", ")
        );
        return Ok(ExitCode::from(3));
    }
    let layout = Layout::new(&args.out);
    // The sweep is recorded only once nothing refuses it: a refused command changes nothing.
    let record = layout.check_record(sweep, args.update)?;
    let (mut todo, mut conflicts, mut done, mut elsewhere) = (Vec::new(), Vec::new(), 0, 0);
    let mut damaged = Vec::new();
    for t in selected {
        match layout.state(t)? {
            State::Done => done += 1,
            // Neither rerun (its directory is the user's to remove) nor a reason to stop the
            // others: told, and the exit status says so.
            State::Damaged(why) => damaged.push(format!("task {} {}: {why}", t.id, t.name)),
            State::Conflict(d) => conflicts.push(format!("task {} {}: {d}", t.id, t.name)),
            State::Running(..) => elsewhere += 1,
            State::Stale(..) | State::Failed(_) | State::Missing => todo.push(t),
        }
    }
    if !conflicts.is_empty() {
        let n = conflicts.len();
        conflicts.truncate(10);
        bail!(
            "{n} finished task(s) in {} were run with another configuration than this sweep gives them (remove those run directories, or use another --out):\n  {}",
            args.out.display(),
            conflicts.join("\n  ")
        );
    }
    if record {
        layout.record(sweep)?;
    }
    let stop = crate::interrupt::stop_signals();
    let total: u64 = todo.iter().map(|t| particle_steps(t)).sum();
    let bar = crate::progress::bar(
        total,
        "{elapsed_precise} [{bar:30}] {msg}, {eta} left",
        args.quiet,
    );
    if !args.quiet {
        eprintln!(
            "granlift sweep: {} task(s) selected: {done} done already, {elsewhere} running elsewhere, {} damaged, {} to run, {jobs} at a time",
            done + elsewhere + damaged.len() + todo.len(),
            damaged.len(),
            todo.len()
        );
    }
    for d in &damaged {
        eprintln!("granlift sweep: damaged, not run: {d}");
    }
    let ctx = Ctx {
        layout: &layout,
        owner: Owner::me(args.shard.map(|s| s.to_string())),
        stop: &stop,
        bar: &bar,
        lines: !crate::progress::shown(args.quiet),
        quiet: args.quiet,
        finished: AtomicUsize::new(0),
        selected: done + elsewhere + todo.len(),
        done_before: done,
        thermalising: AtomicUsize::new(0),
        measuring: AtomicUsize::new(0),
    };
    ctx.show();
    let next = AtomicUsize::new(0);
    let outcomes = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..jobs.min(todo.len()) {
            s.spawn(|| loop {
                if stop.requested() {
                    break;
                }
                let i = next.fetch_add(1, Ordering::SeqCst);
                let Some(task) = todo.get(i) else { break };
                let o = ctx.run_task(task);
                outcomes.lock().unwrap_or_else(|e| e.into_inner()).push(o);
            });
        }
    });
    bar.finish_and_clear();
    let outcomes = outcomes.into_inner().unwrap_or_else(|e| e.into_inner());
    let count = |f: fn(&Outcome) -> bool| outcomes.iter().filter(|o| f(o)).count();
    let (ran, failed, taken) = (
        count(|o| matches!(o, Outcome::Done)),
        count(|o| matches!(o, Outcome::Failed)),
        count(|o| matches!(o, Outcome::Elsewhere)),
    );
    let interrupted = stop.requested();
    let not_started = todo.len() - outcomes.len();
    if !args.quiet {
        let stopped = count(|o| matches!(o, Outcome::Interrupted)) + not_started;
        eprintln!(
            "granlift sweep: {ran} run now, {failed} failed, {taken} taken by another process, {stopped} interrupted or not started; {}",
            if interrupted {
                "rerun the same command to resume".to_string()
            } else {
                format!("results in {}", args.out.display())
            }
        );
    }
    Ok(if interrupted {
        ExitCode::from(stop.exit_code().unwrap_or(130))
    } else if failed > 0 || !damaged.is_empty() {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}
