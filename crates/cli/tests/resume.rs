//! Nothing lost: a run killed outright (SIGKILL) four times, each right after a checkpoint
//! past a fixed step, in thermalisation and in measurement, on one thread and on two, and
//! resumed each time with `granlift run --resume`, ends with the files of the run never interrupted, bit for bit
//! (summary.json but its timings, forces.csv, fields.csv, profiles.csv, the frames); SIGINT,
//! SIGTERM, SIGHUP and SIGUSR1 each stop a run with 128 + their number, write a checkpoint and
//! the partial results, and the resumed run ends the same; a killed sweep task resumes from its
//! checkpoint; two runs started in the same second get different directories; a disk too
//! full for even the checkpoint leaves nothing behind.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{bin, checkpoint_step};

fn scratch(name: &str) -> PathBuf {
    common::scratch("resume", name)
}

/// A run of about half a second: thermalisation to step 3000, measurement to 12000,
/// a checkpoint every 400 steps, a frame every 1500.
fn args(threads: u32) -> Vec<String> {
    let mut a: Vec<String> = [
        "--quiet",
        "--set",
        "run.thermal_steps=3000",
        "--set",
        "run.measure_steps=9000",
        "--set",
        "run.checkpoint_every=400",
        "--set",
        "output.frames_every=1500",
        "--set",
        "output.snapshot=true",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    if threads > 1 {
        a.extend(["--set", "run.reorder=true", "--set"].map(String::from));
        a.push(format!("run.threads={threads}"));
    }
    a
}

/// The files that must come out the same, with summary.json's timings dropped.
fn results(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for f in [
        "forces.csv",
        "fields.csv",
        "profiles.csv",
        "snapshot.csv",
        "frames.xyz",
        "frames.pvd",
    ] {
        out.push((
            f.to_string(),
            std::fs::read(dir.join(f)).unwrap_or_else(|_| panic!("{f}")),
        ));
    }
    let mut s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    s.as_object_mut().unwrap().remove("perf");
    out.push((
        "summary.json".into(),
        serde_json::to_vec_pretty(&s).unwrap(),
    ));
    let mut frames: Vec<String> = std::fs::read_dir(dir.join("frames"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    frames.sort();
    for f in frames {
        out.push((
            f.clone(),
            std::fs::read(dir.join("frames").join(&f)).unwrap(),
        ));
    }
    assert!(
        !dir.join("checkpoint.bin").exists(),
        "a finished run keeps no checkpoint"
    );
    out
}

/// Asserts that two sets of result files are the same, naming those that differ (and, for
/// text, the first line that does).
fn assert_same(want: &[(String, Vec<u8>)], got: &[(String, Vec<u8>)], what: &str) {
    let names = |v: &[(String, Vec<u8>)]| v.iter().map(|f| f.0.clone()).collect::<Vec<_>>();
    let (a, b) = (names(want), names(got));
    assert!(
        a == b,
        "{what}: different files: only in the uninterrupted run {:?}, only in the resumed one {:?}",
        a.iter().filter(|n| !b.contains(n)).collect::<Vec<_>>(),
        b.iter().filter(|n| !a.contains(n)).collect::<Vec<_>>()
    );
    let mut diffs = Vec::new();
    for ((name, a), (_, b)) in want.iter().zip(got) {
        if a != b {
            let (a, b) = (String::from_utf8_lossy(a), String::from_utf8_lossy(b));
            let line = a
                .lines()
                .zip(b.lines())
                .enumerate()
                .find(|(_, (x, y))| x != y)
                .map(|(k, (x, y))| format!("line {}: {x:?} vs {y:?}", k + 1))
                .unwrap_or_else(|| "lengths differ".into());
            diffs.push(format!("{name} ({line})"));
        }
    }
    assert!(diffs.is_empty(), "{what}: differ: {}", diffs.join("; "));
}

fn wait(mut c: Child) -> Option<i32> {
    c.wait().unwrap().code()
}

/// Waits until the run of `child` has checkpointed at step `target` or later in its partial
/// directory `partial` and returns that step; `None` if the run ended first.
fn wait_for_checkpoint(child: &mut Child, partial: &Path, target: u64) -> Option<u64> {
    let start = Instant::now();
    let mut seen = None;
    loop {
        if child.try_wait().unwrap().is_some() {
            return None;
        }
        // Read the checkpoint again only when it was replaced.
        let stamp = std::fs::metadata(partial.join("checkpoint.bin"))
            .and_then(|m| Ok((m.modified()?, m.len())))
            .ok();
        if stamp.is_some() && stamp != seen {
            seen = stamp;
            if let Some(step) = checkpoint_step(partial).filter(|&s| s >= target) {
                return Some(step);
            }
        }
        assert!(
            start.elapsed().as_secs() < 120,
            "no checkpoint at step {target} in {}",
            partial.display()
        );
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// Kills each life of the run (SIGKILL) as soon as it has checkpointed past the next of a
/// fixed list of steps — two in thermalisation (to step 3000), two in measurement — so that
/// every kill lands, each after known progress, whatever the machine's speed.
#[test]
fn killed_runs_resume_to_the_uninterrupted_results() {
    let d = scratch("kill");
    const TARGETS: [u64; 4] = [800, 2000, 4400, 7600];
    for threads in [1, 2] {
        let reference = d.join(format!("ref{threads}"));
        let o = bin()
            .arg("run")
            .args(args(threads))
            .arg("--out")
            .arg(&reference)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let want = results(&reference);
        let dir = d.join(format!("killed{threads}"));
        let mut killed_at = Vec::new();
        for life in 0..=TARGETS.len() {
            let mut cmd = bin();
            cmd.arg("run").stdout(Stdio::null()).stderr(Stdio::null());
            if life == 0 {
                cmd.args(args(threads)).arg("--out").arg(&dir);
            } else {
                cmd.arg("--resume").arg(&dir).arg("--quiet");
            }
            let mut child = cmd.spawn().unwrap();
            let Some(&target) = TARGETS.get(life) else {
                assert_eq!(wait(child), Some(0), "the last run must finish");
                break;
            };
            let partial = d.join(format!(".killed{threads}.partial-{}", child.id()));
            let step = wait_for_checkpoint(&mut child, &partial, target);
            let step = step.unwrap_or_else(|| panic!("life {life} ended before step {target}"));
            child.kill().unwrap();
            child.wait().unwrap();
            killed_at.push(step);
        }
        assert!(
            killed_at.iter().filter(|&&s| s < 3000).count() == 2
                && killed_at.iter().filter(|&&s| s >= 3000).count() == 2,
            "killed after the checkpoints at {killed_at:?}"
        );
        assert_same(
            &want,
            &results(&dir),
            &format!("{threads} thread(s): killed after the checkpoints at {killed_at:?}"),
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// Waits until process `pid` catches signal `sig` (Linux: its bit in `SigCgt`).
fn wait_for_handler(pid: u32, sig: u32) {
    let start = Instant::now();
    loop {
        let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
        let caught = status
            .lines()
            .find_map(|l| l.strip_prefix("SigCgt:"))
            .and_then(|m| u64::from_str_radix(m.trim(), 16).ok())
            .unwrap_or(0);
        if caught & (1 << (sig - 1)) != 0 {
            return;
        }
        assert!(
            start.elapsed().as_secs() < 60,
            "no handler for signal {sig}"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
}

#[test]
fn signals_stop_with_a_checkpoint_and_the_resumed_run_ends_the_same() {
    let d = scratch("signals");
    let reference = d.join("ref");
    assert!(bin()
        .arg("run")
        .args(args(1))
        .arg("--out")
        .arg(&reference)
        .status()
        .unwrap()
        .success());
    let want = results(&reference);
    for (name, sig) in [("INT", 2u32), ("HUP", 1), ("USR1", 10), ("TERM", 15)] {
        let dir = d.join(name);
        let child = bin()
            .arg("run")
            .args(args(1))
            .arg("--out")
            .arg(&dir)
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        wait_for_handler(child.id(), sig);
        // Into the measurement, after a checkpoint or two.
        std::thread::sleep(Duration::from_millis(150));
        assert!(Command::new("kill")
            .arg(format!("-{name}"))
            .arg(child.id().to_string())
            .status()
            .unwrap()
            .success());
        assert_eq!(wait(child), Some(128 + sig as i32), "SIG{name}");
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(s["interrupted"], true, "SIG{name}");
        assert!(
            dir.join("checkpoint.bin").exists(),
            "SIG{name}: no checkpoint"
        );
        let o = bin()
            .args(["run", "--quiet", "--resume"])
            .arg(&dir)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert_same(&want, &results(&dir), &format!("SIG{name}"));
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_killed_sweep_task_resumes_from_its_checkpoint() {
    let d = scratch("sweep");
    let file = d.join("s.toml");
    std::fs::write(
        &file,
        "seeds = 2\n[base]\nrun = { thermal_steps = 3000, measure_steps = 9000, checkpoint_every = 400 }\n[axes]\n\"obstacle.phi\" = [-0.5, 0.0]\n",
    )
    .unwrap();
    let run = |out: &Path| {
        let mut c = bin();
        c.args(["sweep", "run"])
            .arg(&file)
            .arg("--out")
            .arg(out)
            .args(["--jobs", "1", "--quiet"]);
        c
    };
    assert!(run(&d.join("whole")).status().unwrap().success());
    assert!(bin()
        .args(["sweep", "merge"])
        .arg(d.join("whole"))
        .arg("--out")
        .arg(d.join("t1"))
        .status()
        .unwrap()
        .success());
    // Kill the sweep while its second task runs, past that task's first checkpoints.
    let out = d.join("killed");
    let mut child = run(&out).spawn().unwrap();
    let partial = out.join("runs/.phi=0_member=1.partial/checkpoint.bin");
    let start = Instant::now();
    while !partial.exists() {
        assert!(
            start.elapsed().as_secs() < 60,
            "the second task never checkpointed"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    std::thread::sleep(Duration::from_millis(60));
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(partial.exists());
    assert!(run(&out).status().unwrap().success());
    assert!(bin()
        .args(["sweep", "merge"])
        .arg(&out)
        .arg("--out")
        .arg(d.join("t2"))
        .status()
        .unwrap()
        .success());
    let table = |t: &str| std::fs::read(d.join(t).join("points.csv")).unwrap();
    assert_eq!(table("t1"), table("t2"));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn runs_started_together_get_their_own_directories() {
    let d = scratch("names");
    let start = |_: usize| {
        bin()
            .args([
                "run",
                "--quiet",
                "--set",
                "system.n=100",
                "--set",
                "system.lx=30",
                "--set",
                "system.ly=30",
                "--set",
                "obstacle.a=3",
                "--set",
                "run.thermal_steps=10",
                "--set",
                "run.measure_steps=1000",
            ])
            .current_dir(&d)
            .spawn()
            .unwrap()
    };
    let children: Vec<Child> = (0..4).map(start).collect();
    for c in children {
        assert_eq!(wait(c), Some(0));
    }
    let runs = std::fs::read_dir(d.join("runs")).unwrap().count();
    assert_eq!(runs, 4, "four runs, four directories");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_full_disk_leaves_nothing_behind() {
    let d = scratch("full");
    // `ulimit -f` makes every write past 400 blocks fail (EFBIG, SIGXFSZ ignored), as a full
    // disk would: the final checkpoint of the default run, written before its results (about
    // 450 kB), does not fit, so there is nothing to resume and nothing is left
    // (crates/cli/tests/integrity.rs has the limit that the checkpoint fits and fields.csv
    // does not: a resumable run).
    let o = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "trap '' XFSZ; ulimit -f 400; exec '{}' run --quiet --set run.thermal_steps=100 --set run.measure_steps=1000 --set run.checkpoint_every=0 --out '{}'",
            env!("CARGO_BIN_EXE_granlift"),
            d.join("out").display()
        ))
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("cannot write") && err.contains("checkpoint.bin"),
        "names the file: {err}"
    );
    let left: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
    let _ = std::fs::remove_dir_all(&d);
}
