//! Integrity under the faults an operator meets: a run checkpoint with a byte flipped at any
//! of 200 seeded offsets, or at any byte of its header and of what follows the engine's part,
//! is refused naming the file, or resumes to the identical results, never to different ones; a file size limit during the final write (SIGXFSZ not ignored by
//! the caller) leaves a resumable run and says how to resume, and `--resume` ends with the
//! results of the run never stopped, even once its process id is another program's; a symbolic link to an empty directory is written through
//! and the current directory is refused before the first step; `sweep merge --force` never
//! deletes its input, a directory holding other files or `.`, and replaces an earlier table;
//! closed pipes end output quietly (SIGPIPE's status) and a vanished standard error changes
//! neither a run's nor a sweep's exit status; several `sweep run` started together on one
//! directory end with a complete, correct table; a refused `sweep run --update` changes
//! nothing; files written atomically take the user's umask (not tempfile's 0600); a plot
//! of a file the run was told not to write names the `[output]` switch; a full disk (a small
//! tmpfs, in a mount namespace of the test's own) at a periodic checkpoint and at the final
//! write leaves a run that `--resume` finishes identically; a run stopped before its first
//! checkpoint says it must run again; an empty mount point as `--out` of `run` or `sweep
//! merge` is refused before any work; a sweep refuses, and keeps, a task's checkpoint of
//! another configuration or a damaged one; a killed run's checkpoint swapped for another
//! run's is refused; a damaged summary.json is reported by `status`, `run` and `merge`,
//! which go on with the rest.

use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{bin, checkpoint_step, text};

fn scratch(name: &str) -> PathBuf {
    common::scratch("integrity", name)
}

/// A small, short run (150 grains), with frames and a checkpoint every 200 steps.
fn small(measure: u64) -> Vec<String> {
    [
        "--quiet",
        "--set",
        "system.n=150",
        "--set",
        "system.lx=28",
        "--set",
        "system.ly=28",
        "--set",
        "obstacle.a=3",
        "--set",
        "run.thermal_steps=300",
        "--set",
        &format!("run.measure_steps={measure}"),
        "--set",
        "run.block=500",
        "--set",
        "run.checkpoint_every=200",
        "--set",
        "output.frames_every=1000",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

/// Every result file of a run directory (frames included), summary.json without its timings.
fn results(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = common::tree(dir, false);
    for (rel, bytes) in &mut out {
        if rel == "summary.json" {
            let mut s: serde_json::Value = serde_json::from_slice(bytes).unwrap();
            s.as_object_mut().unwrap().remove("perf");
            *bytes = serde_json::to_vec_pretty(&s).unwrap();
        }
    }
    out
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &to.join(e.file_name()));
        } else {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

/// A small xorshift generator: the offsets and flips are the same on every run of the test.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
}

/// Runs `args` under a file size limit of 50 KiB (bash counts 1024-byte blocks), the caller
/// not ignoring SIGXFSZ (granlift must).
fn limited(args: &[String], out: &Path) -> Output {
    Command::new("bash")
        .arg("-c")
        .arg(format!(
            "ulimit -f 50; exec '{}' run {} --out '{}'",
            env!("CARGO_BIN_EXE_granlift"),
            args.join(" "),
            out.display()
        ))
        .output()
        .unwrap()
}

/// The partial directory a failed run left in `dir`.
fn partial_in(dir: &Path) -> PathBuf {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .contains(".partial-")
        })
        .expect("a partial directory")
}

#[test]
fn a_damaged_checkpoint_is_refused_or_resumes_identically() {
    let d = scratch("flips");
    // A run stopped half-way at a known step: its frames.xyz outgrows the file size limit
    // (12 kB a frame) at the frame of step 4000; its last checkpoint (36 kB) is kept.
    let o = limited(&small(8000), &d.join("run"));
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let partial = partial_in(&d);
    let step = checkpoint_step(&partial).expect("a checkpoint");
    assert!((1000..8300).contains(&step), "checkpoint at step {step}");
    // The stopped run, frozen: each case resumes a copy of it.
    let frozen = d.join("frozen");
    copy_dir(&partial, &frozen);
    std::fs::remove_dir_all(&partial).unwrap();
    let resume = |case: &Path| {
        bin()
            .args(["run", "--quiet", "--allow-unphysical", "--resume"])
            .arg(case)
            .output()
            .unwrap()
    };
    let reference = d.join("reference");
    copy_dir(&frozen, &reference);
    let o = resume(&reference);
    assert!(o.status.success(), "{}", text(&o));
    let want = results(&reference);
    let ck = std::fs::read(frozen.join("checkpoint.bin")).unwrap();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    // 200 seeded offsets over the whole file, then every byte of the envelope's header and
    // every byte after the engine's part (the frames' position, the wall time, the output
    // switches: what the engine's own checksum does not cover).
    let mut flips: Vec<(usize, u8)> = (0..200)
        .map(|_| {
            let at = (rng.next() % ck.len() as u64) as usize;
            (at, (rng.next() % 255 + 1) as u8)
        })
        .collect();
    let (engine, rest) = postcard::take_from_bytes::<Vec<u8>>(&ck[24..]).unwrap();
    assert!(!engine.is_empty());
    let tail = ck.len() - rest.len();
    flips.extend((0..24).chain(tail..ck.len()).map(|at| (at, 1)));
    let mut bad = Vec::new();
    for (k, &(at, flip)) in flips.iter().enumerate() {
        let case = d.join(format!("case{k}"));
        copy_dir(&frozen, &case);
        let mut bytes = ck.clone();
        bytes[at] ^= flip;
        std::fs::write(case.join("checkpoint.bin"), &bytes).unwrap();
        let o = resume(&case);
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        let what = format!("byte {at} of {} ^ {flip:#04x}", ck.len());
        if o.status.success() {
            if results(&case) != want {
                bad.push(format!("{what}: resumed to different results"));
            }
        } else if !err.contains("checkpoint.bin") {
            bad.push(format!("{what}: refused without naming the file: {err}"));
        } else if !case.join("checkpoint.bin").exists() {
            bad.push(format!("{what}: the refused resume moved the checkpoint"));
        }
        let _ = std::fs::remove_dir_all(&case);
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.file_name()
                .unwrap()
                .to_string_lossy()
                .contains(".partial")
            {
                let _ = std::fs::remove_dir_all(&p);
            }
        }
    }
    assert!(
        bad.is_empty(),
        "{} of {} flips were not refused:\n{}",
        bad.len(),
        flips.len(),
        bad.join("\n")
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_checkpoint_of_another_configuration_is_refused() {
    let d = scratch("mismatch");
    // Two runs stopped by a signal publish their partial results and checkpoint; the
    // checkpoint of one put beside the summary of the other is refused.
    let mut stopped = Vec::new();
    for (name, u) in [("a", "10"), ("b", "12")] {
        let out = d.join(name);
        let mut child = bin()
            .arg("run")
            .args(small(400_000))
            .args(["--set", &format!("flow.u={u}")])
            .arg("--out")
            .arg(&out)
            .spawn()
            .unwrap();
        let partial = d.join(format!(".{name}.partial-{}", child.id()));
        while checkpoint_step(&partial).is_none() {
            assert!(child.try_wait().unwrap().is_none());
            std::thread::sleep(Duration::from_millis(1));
        }
        let _ = Command::new("kill")
            .args(["-TERM", &child.id().to_string()])
            .status();
        assert_eq!(child.wait().unwrap().code(), Some(143));
        stopped.push(out);
    }
    std::fs::copy(
        stopped[1].join("checkpoint.bin"),
        stopped[0].join("checkpoint.bin"),
    )
    .unwrap();
    let o = bin()
        .args(["run", "--quiet", "--resume"])
        .arg(&stopped[0])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("checkpoint.bin") && err.contains("flow.u"),
        "{err}"
    );
    assert!(stopped[0].join("summary.json").exists(), "nothing moved");
    // A summary.json of an older granlift, without a key added since (here `run.skin`, at
    // its default), records the same configuration: the run's own checkpoint resumes.
    let summary = stopped[1].join("summary.json");
    let mut doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    let run = doc["config"]["run"].as_object_mut().unwrap();
    assert!(run.remove("skin").is_some());
    std::fs::write(&summary, serde_json::to_string(&doc).unwrap()).unwrap();
    let mut child = bin()
        .args(["run", "--quiet", "--resume"])
        .arg(&stopped[1])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Resuming moves the run into its partial directory: the check passed.
    let partial = d.join(format!(".b.partial-{}", child.id()));
    while !partial.exists() {
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
            panic!("the resume ended ({status}) instead of going on: {err}");
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    let _ = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status();
    assert_eq!(child.wait().unwrap().code(), Some(143));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_file_size_limit_at_the_final_write_leaves_a_resumable_run() {
    let d = scratch("efbig");
    // fields.csv of this run is 58 kB, over the limit; its checkpoint and frames.xyz 36 kB.
    let mut args = small(2000);
    args.extend(["--set".into(), "output.fields_vti=false".into()]);
    let o = limited(&args, &d.join("out"));
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("cannot write") && err.contains("fields.csv") && err.contains("--resume"),
        "{err}"
    );
    // Its process id since taken by another program (`sleep`): the partial directory is not
    // "being run" by it.
    // Given the hidden partial directory itself, the results still go to `out`.
    let mut other = Command::new("sleep").arg("60").spawn().unwrap();
    let hidden = d.join(format!(".out.partial-{}", other.id()));
    std::fs::rename(partial_in(&d), &hidden).unwrap();
    let r = bin()
        .args(["run", "--quiet", "--resume"])
        .arg(&hidden)
        .output()
        .unwrap();
    let _ = other.kill();
    let _ = other.wait();
    assert!(r.status.success(), "{}", text(&r));
    let o = bin()
        .arg("run")
        .args(&args)
        .arg("--out")
        .arg(d.join("whole"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        results(&d.join("out")) == results(&d.join("whole")),
        "resumed results differ"
    );
    assert!(!d.join("out/checkpoint.bin").exists());
    let left: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn output_paths_are_checked_before_the_first_step() {
    let d = scratch("paths");
    // A symbolic link to an empty directory: the results go into that directory.
    std::fs::create_dir(d.join("target")).unwrap();
    std::os::unix::fs::symlink("target", d.join("link")).unwrap();
    let o = bin()
        .arg("run")
        .args(small(1000))
        .arg("--out")
        .arg(d.join("link"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    assert!(d.join("target/summary.json").exists());
    assert!(std::fs::symlink_metadata(d.join("link"))
        .unwrap()
        .file_type()
        .is_symlink());
    // The current directory, empty, and its parent: refused at once, whatever the run's length.
    let here = d.join("here");
    std::fs::create_dir(&here).unwrap();
    for out in [".", ".."] {
        let start = Instant::now();
        let o = bin()
            .arg("run")
            .args(small(1_000_000_000))
            .args(["--out", out])
            .current_dir(&here)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "not refused up front"
        );
        assert_eq!(
            std::fs::read_dir(&here).unwrap().count(),
            0,
            "left something"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// 2 points × 2 members of a tiny system.
const SWEEP: &str = r#"
seeds = 2
[base]
system = { n = 100, lx = 24.0, ly = 24.0, seed = 5 }
obstacle = { a = 3.0 }
run = { thermal_steps = 200, measure_steps = 1200, block = 300, field_every = 20 }
[axes]
"obstacle.phi" = [-0.5, 0.0]
"#;

fn sweep(file: &Path, out: &Path) -> Output {
    bin()
        .args(["sweep", "run", "--quiet", "--jobs", "1"])
        .arg(file)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

fn merge(dir: &Path, out: &Path, force: bool, cwd: &Path) -> Output {
    let mut c = bin();
    c.args(["sweep", "merge"])
        .arg(dir)
        .arg("--out")
        .arg(out)
        .current_dir(cwd);
    if force {
        c.arg("--force");
    }
    c.output().unwrap()
}

fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = walk(dir).into_iter().map(|(n, _)| n).collect();
    v.sort();
    v
}

fn walk(dir: &Path) -> Vec<(String, Vec<u8>)> {
    common::tree(dir, true)
}

#[test]
fn merge_force_deletes_only_an_earlier_table() {
    let d = scratch("force");
    let file = d.join("sweep.toml");
    std::fs::write(&file, SWEEP).unwrap();
    let sw = d.join("sw");
    let o = sweep(&file, &sw);
    assert!(o.status.success(), "{}", text(&o));
    // An absurd shard count is refused, not allocated.
    let o = bin()
        .args(["sweep", "status"])
        .arg(&sw)
        .args(["--shards", "1000000000000"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--shards 1000000000000 is more than"));
    std::fs::write(d.join("notes.txt"), "the user's notes\n").unwrap();
    let before = listing(&d);
    // Its input, a directory holding the input and other files, the current directory.
    for (out, cwd) in [
        (sw.clone(), d.clone()),
        (d.clone(), d.clone()),
        (PathBuf::from("."), d.clone()),
        (PathBuf::from("."), sw.join("runs")),
    ] {
        let o = merge(&sw, &out, true, &cwd);
        assert_eq!(
            o.status.code(),
            Some(2),
            "--out {} in {}: {}",
            out.display(),
            cwd.display(),
            text(&o)
        );
        assert_eq!(
            listing(&d),
            before,
            "--out {} in {} changed files",
            out.display(),
            cwd.display()
        );
    }
    // A directory of other files, and one that holds a table and another file.
    let other = d.join("other");
    std::fs::create_dir(&other).unwrap();
    std::fs::write(other.join("keep.txt"), "keep\n").unwrap();
    let o = merge(&sw, &other, true, &d);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(other.join("keep.txt").exists());
    let table = d.join("table");
    let o = merge(&sw, &table, false, &d);
    assert!(o.status.success(), "{}", text(&o));
    let first = walk(&table);
    // An earlier table is replaced, to the same bits.
    let o = merge(&sw, &table, true, &d);
    assert!(o.status.success(), "{}", text(&o));
    assert!(walk(&table) == first);
    std::fs::write(table.join("mine.txt"), "mine\n").unwrap();
    let o = merge(&sw, &table, true, &d);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("mine.txt"));
    assert!(table.join("mine.txt").exists() && table.join("points.csv").exists());
    let left: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn sweeps_started_together_end_with_the_complete_table() {
    let d = scratch("race");
    let file = d.join("sweep.toml");
    std::fs::write(&file, SWEEP).unwrap();
    let alone = d.join("alone");
    let o = sweep(&file, &alone);
    assert!(o.status.success(), "{}", text(&o));
    let o = merge(&alone, &d.join("alone-table"), false, &d);
    assert!(o.status.success(), "{}", text(&o));
    let want = std::fs::read(d.join("alone-table/points.csv")).unwrap();
    for round in 0..4 {
        let out = d.join(format!("together{round}"));
        let children: Vec<Child> = (0..4)
            .map(|_| {
                bin()
                    .args(["sweep", "run", "--quiet", "--jobs", "2"])
                    .arg(&file)
                    .arg("--out")
                    .arg(&out)
                    .stdout(Stdio::null())
                    .stderr(Stdio::piped())
                    .spawn()
                    .unwrap()
            })
            .collect();
        for c in children {
            let o = c.wait_with_output().unwrap();
            assert!(o.status.success(), "round {round}: {}", text(&o));
        }
        assert!(
            !out.join("failed").exists(),
            "round {round}: false failures"
        );
        let table = d.join(format!("table{round}"));
        let o = merge(&out, &table, false, &d);
        assert!(o.status.success(), "round {round}: {}", text(&o));
        assert!(
            std::fs::read(table.join("points.csv")).unwrap() == want,
            "round {round}: another table"
        );
        let hidden: Vec<String> = std::fs::read_dir(out.join("runs"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with('.'))
            .collect();
        assert!(hidden.is_empty(), "round {round}: left {hidden:?}");
    }
    // A refused `--update` changes nothing on disk: another φ for the points already run.
    let changed = SWEEP
        .replace("[-0.5, 0.0]", "[-0.5, 0.0, 0.5]")
        .replace("measure_steps = 1200", "measure_steps = 1500");
    let file2 = d.join("changed.toml");
    std::fs::write(&file2, changed).unwrap();
    let before = walk(&alone);
    let o = bin()
        .args(["sweep", "run", "--quiet", "--update"])
        .arg(&file2)
        .arg("--out")
        .arg(&alone)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        walk(&alone) == before,
        "the refused --update changed the directory"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn closed_pipes_and_a_vanished_stderr() {
    let d = scratch("pipes");
    // Standard output closed before the first line: no panic, SIGPIPE's end.
    for args in [vec!["theory"], vec!["theory", "--k", "0.2,0.5,0.8"]] {
        let mut c = bin()
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(c.stdout.take());
        let o = c.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(
            o.status.signal() == Some(13) || o.status.code() == Some(141) || o.status.success(),
            "{args:?}: {:?}",
            o.status
        );
    }
    // A run whose standard error has no reader: a warning, then its normal end.
    let mut c = bin()
        .arg("run")
        .args(small(1000))
        .args(["--set", "flow.u=40", "--out"])
        .arg(d.join("run"))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(c.stderr.take());
    let s = c.wait().unwrap();
    assert!(s.code() == Some(0) || s.code() == Some(3), "{s:?}");
    // A sweep telling every task on a standard error without a reader.
    let file = d.join("sweep.toml");
    std::fs::write(&file, SWEEP).unwrap();
    let mut c = bin()
        .args(["sweep", "run", "--jobs", "1"])
        .arg(&file)
        .arg("--out")
        .arg(d.join("sw"))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(c.stderr.take());
    let s = c.wait().unwrap();
    assert_eq!(s.code(), Some(0), "{s:?}");
    assert_eq!(std::fs::read_dir(d.join("sw/runs")).unwrap().count(), 4);
    // SIGHUP once the terminal is gone: 129, with the checkpoint written.
    let mut c = bin()
        .arg("run")
        .args(small(400_000))
        .arg("--out")
        .arg(d.join("hup"))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(c.stderr.take());
    let partial = d.join(format!(".hup.partial-{}", c.id()));
    while checkpoint_step(&partial).is_none() {
        assert!(c.try_wait().unwrap().is_none());
        std::thread::sleep(Duration::from_millis(1));
    }
    let _ = Command::new("kill")
        .args(["-HUP", &c.id().to_string()])
        .status();
    assert_eq!(c.wait().unwrap().code(), Some(129));
    assert!(d.join("hup/checkpoint.bin").exists());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn outputs_take_the_users_umask() {
    use std::os::unix::fs::PermissionsExt;
    let d = scratch("umask");
    for (umask, want) in [("022", 0o644), ("077", 0o600), ("002", 0o664)] {
        let csv = d.join(format!("theory-{umask}.csv"));
        let o = Command::new("sh")
            .arg("-c")
            .arg(format!(
                "umask {umask}; exec '{}' theory --csv '{}'",
                env!("CARGO_BIN_EXE_granlift"),
                csv.display()
            ))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", text(&o));
        let mode = std::fs::metadata(&csv).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, want, "umask {umask}: mode {mode:o}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_plot_of_a_file_switched_off_names_the_switch() {
    let d = scratch("switch");
    let run = d.join("run");
    let o = bin()
        .arg("run")
        .args(small(1000))
        .args([
            "--set",
            "output.forces=false",
            "--set",
            "output.profiles=false",
            "--out",
        ])
        .arg(&run)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    for (kind, key) in [("forces", "output.forces"), ("profiles", "output.profiles")] {
        let o = bin().args(["plot", kind]).arg(&run).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(&format!("{key} = false")), "{kind}: {err}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// Runs `script` with bash in a mount namespace of its own (`unshare -m`), where it may mount
/// a small tmpfs that vanishes with it; `None` (and a line on stderr saying the test could not
/// run) where this machine allows no such namespace (`unshare -m true` fails) or mount (the
/// script exits 77 when its `mount` fails).
fn in_mount_namespace(script: &str, envs: &[(&str, &Path)]) -> Option<Output> {
    let can = Command::new("unshare")
        .args(["-m", "true"])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !can {
        eprintln!("not run: `unshare -m` is not allowed here");
        return None;
    }
    let mut cmd = Command::new("unshare");
    cmd.args(["-m", "bash", "-c", script]);
    for (k, v) in envs {
        cmd.env(k, v);
    }
    cmd.env("BIN", env!("CARGO_BIN_EXE_granlift"));
    let o = cmd.output().unwrap();
    if o.status.code() == Some(77) {
        eprintln!("not run: no tmpfs can be mounted here: {}", text(&o));
        return None;
    }
    Some(o)
}

#[test]
fn a_full_disk_at_a_checkpoint_and_at_the_final_write_leaves_a_resumable_run() {
    let d = scratch("enospc");
    // The run's files, none of them over 60 kB: with room for one checkpoint (36 kB) and the
    // frames but not for a second checkpoint beside it (written aside, then renamed), a
    // periodic checkpoint fails; with room for both but not for the results (fields.csv
    // 58 kB), the final write fails. Each leaves a run that `--resume` finishes, once there is
    // room, with the files of the run never stopped.
    let mut args = small(2000);
    args.extend(["--set".into(), "output.fields_vti=false".into()]);
    let o = bin()
        .arg("run")
        .args(&args)
        .arg("--out")
        .arg(d.join("whole"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    std::fs::create_dir(d.join("disk")).unwrap();
    let script = format!(
        r#"set -u
mount -t tmpfs -o size=100k none "$D/disk" || exit 77
"$BIN" run {args} --out "$D/disk/out" 2> "$D/first.err"; echo $? > "$D/first.rc"
ls -A "$D/disk" > "$D/first.ls"
mount -o remount,size=180k "$D/disk"
"$BIN" run --quiet --resume "$D/disk/out" 2> "$D/second.err"; echo $? > "$D/second.rc"
mount -o remount,size=64m "$D/disk"
"$BIN" run --quiet --resume "$D/disk/out" 2> "$D/third.err"; echo $? > "$D/third.rc"
ls -A "$D/disk" > "$D/third.ls"
cp -a "$D/disk/out" "$D/out"
"#,
        args = args.join(" ")
    );
    let Some(o) = in_mount_namespace(&script, &[("D", &d)]) else {
        return;
    };
    assert!(o.status.success(), "{}", text(&o));
    let read = |f: &str| std::fs::read_to_string(d.join(f)).unwrap();
    // A periodic checkpoint: no room for it, the last one kept.
    assert_eq!(read("first.rc").trim(), "2", "{}", read("first.err"));
    let first = read("first.err");
    assert!(
        first.contains("writing the checkpoint")
            && first.contains("No space left on device")
            && first.contains("nothing is lost")
            && first.contains("--resume"),
        "{first}"
    );
    assert!(
        read("first.ls").contains(".out.partial-"),
        "{}",
        read("first.ls")
    );
    // The final write: no room for fields.csv.
    assert_eq!(read("second.rc").trim(), "2", "{}", read("second.err"));
    let second = read("second.err");
    assert!(
        second.contains("fields.csv")
            && second.contains("No space left on device")
            && second.contains("--resume"),
        "{second}"
    );
    assert_eq!(read("third.rc").trim(), "0", "{}", read("third.err"));
    assert_eq!(
        read("third.ls").trim(),
        "out",
        "left behind: {}",
        read("third.ls")
    );
    assert!(
        results(&d.join("out")) == results(&d.join("whole")),
        "resumed results differ"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_run_stopped_before_its_first_checkpoint_says_it_must_run_again() {
    let d = scratch("nockpt");
    // The first checkpoint (36 kB) is over a 20 KiB file size limit: nothing to resume.
    let o = Command::new("bash")
        .arg("-c")
        .arg(format!(
            "ulimit -f 20; exec '{}' run {} --out '{}'",
            env!("CARGO_BIN_EXE_granlift"),
            small(2000).join(" "),
            d.join("out").display()
        ))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("checkpoint.bin")
            && err.contains("File too large")
            && err.contains("nothing to resume")
            && err.contains("run it again"),
        "{err}"
    );
    assert_eq!(listing(&d), Vec::<String>::new(), "left something");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn an_empty_mount_point_as_out_is_refused_before_any_work() {
    let d = scratch("mountpoint");
    let file = d.join("sweep.toml");
    std::fs::write(&file, SWEEP).unwrap();
    let o = sweep(&file, &d.join("sweep"));
    assert!(o.status.success(), "{}", text(&o));
    for m in ["run", "table"] {
        std::fs::create_dir(d.join(m)).unwrap();
    }
    // `run --out` and `sweep merge --out` an empty mount point: each refused at once, naming
    // a directory inside it to give instead, and nothing written there.
    let script = format!(
        r#"set -u
mount -t tmpfs -o size=1m none "$D/run" || exit 77
mount -t tmpfs -o size=1m none "$D/table" || exit 77
"$BIN" run {args} --out "$D/run" 2> "$D/run.err"; echo $? > "$D/run.rc"
"$BIN" sweep merge "$D/sweep" --out "$D/table" 2> "$D/merge.err"; echo $? > "$D/merge.rc"
ls -A "$D/run" "$D/table" > "$D/after.ls"
"$BIN" sweep merge "$D/sweep" --out "$D/table/t" 2> "$D/inside.err"; echo $? > "$D/inside.rc"
"#,
        args = small(1_000_000_000).join(" ")
    );
    let start = Instant::now();
    let Some(o) = in_mount_namespace(&script, &[("D", &d)]) else {
        return;
    };
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        start.elapsed() < Duration::from_secs(60),
        "not refused up front"
    );
    let read = |f: &str| std::fs::read_to_string(d.join(f)).unwrap();
    assert_eq!(read("run.rc").trim(), "2", "{}", read("run.err"));
    assert!(
        read("run.err").contains("mount point") && read("run.err").contains("/run/run"),
        "{}",
        read("run.err")
    );
    assert_eq!(read("merge.rc").trim(), "2", "{}", read("merge.err"));
    assert!(
        read("merge.err").contains("mount point") && read("merge.err").contains("table/table"),
        "{}",
        read("merge.err")
    );
    let after = read("after.ls");
    assert!(
        after.lines().all(|l| l.is_empty() || l.ends_with(':')),
        "written into a mount point: {after}"
    );
    // A new directory inside it, as the refusal suggests, takes the table.
    assert_eq!(read("inside.rc").trim(), "0", "{}", read("inside.err"));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_sweep_refuses_and_keeps_a_checkpoint_of_another_configuration() {
    let d = scratch("sweepck");
    let file = d.join("sweep.toml");
    std::fs::write(&file, SWEEP).unwrap();
    // Under a 40 KiB file size limit every task's fields.csv (43 kB) fails to write after
    // its checkpoint (27 kB): each partial directory keeps the checkpoint of its task.
    let out = d.join("sweep");
    let o = Command::new("bash")
        .arg("-c")
        .arg(format!(
            "ulimit -f 40; exec '{}' sweep run --quiet --jobs 1 '{}' --out '{}'",
            env!("CARGO_BIN_EXE_granlift"),
            file.display(),
            out.display()
        ))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let checkpoints = |dir: &Path| -> Vec<(String, Vec<u8>)> {
        walk(dir)
            .into_iter()
            .filter(|(n, _)| n.ends_with("checkpoint.bin"))
            .collect()
    };
    let before = checkpoints(&out.join("runs"));
    assert_eq!(before.len(), 4, "{:?}", listing(&out));
    // The sweep changed since (`--update`): the checkpoints are of another configuration.
    // Each task fails naming its checkpoint and the difference; nothing is resumed, nothing
    // restarted, every checkpoint kept as it was.
    let changed = d.join("changed.toml");
    std::fs::write(
        &changed,
        SWEEP.replace(
            "obstacle = { a = 3.0 }",
            "obstacle = { a = 3.0 }\nflow = { f = 0.2 }",
        ),
    )
    .unwrap();
    let o = bin()
        .args(["sweep", "run", "--jobs", "1", "--update"])
        .arg(&changed)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        err.matches("checkpoint of another configuration").count(),
        4,
        "{err}"
    );
    assert!(
        err.contains("checkpoint.bin")
            && err.contains("config.flow.f (0.1 in the checkpoint, 0.2 in the sweep)")
            && err.contains("to run the task afresh"),
        "{err}"
    );
    assert!(
        checkpoints(&out.join("runs")) == before,
        "a checkpoint changed"
    );
    // `status` shows each such task with why its last run failed.
    let o = bin().args(["sweep", "status"]).arg(&out).output().unwrap();
    let status = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        status
            .lines()
            .filter(|l| l.contains("its last recorded failure: ")
                && l.contains("checkpoint of another configuration"))
            .count(),
        4,
        "{status}"
    );
    assert!(
        !walk(&out.join("runs"))
            .iter()
            .any(|(n, _)| n.ends_with("summary.json") && !n.starts_with('.')),
        "a task ran"
    );
    // One checkpoint damaged (a byte flipped mid-file): back to the sweep they were made for,
    // the three others finish their tasks; the damaged one is refused, naming it, and kept.
    let (name, bytes) = &before[0];
    let mut flipped = bytes.clone();
    let mid = flipped.len() / 2;
    flipped[mid] ^= 0x10;
    let damaged = out.join("runs").join(name);
    std::fs::write(&damaged, &flipped).unwrap();
    let o = bin()
        .args(["sweep", "run", "--jobs", "1", "--update"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("is damaged") && err.contains("to run the task afresh"),
        "{err}"
    );
    assert_eq!(
        std::fs::read(&damaged).unwrap(),
        flipped,
        "the damaged checkpoint changed"
    );
    assert_eq!(checkpoints(&out.join("runs")).len(), 1);
    // Its partial directory removed, as the message says, the task runs afresh.
    std::fs::remove_dir_all(damaged.parent().unwrap()).unwrap();
    let o = sweep(&file, &out);
    assert!(o.status.success(), "{}", text(&o));
    assert!(checkpoints(&out.join("runs")).is_empty());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_damaged_summary_is_reported_and_the_rest_goes_on() {
    let d = scratch("summary");
    let file = d.join("sweep.toml");
    std::fs::write(&file, SWEEP).unwrap();
    let out = d.join("sweep");
    let o = sweep(&file, &out);
    assert!(o.status.success(), "{}", text(&o));
    let copy = d.join("copy");
    copy_dir(&out, &copy);
    let task = out.join("runs/phi=0_member=1");
    std::fs::write(task.join("summary.json"), "{\"lift\": 1.").unwrap();
    let before = walk(&out.join("runs"));
    let says = |o: &Output| {
        let err =
            String::from_utf8_lossy(&o.stderr).into_owned() + &String::from_utf8_lossy(&o.stdout);
        assert!(
            err.contains("phi=0_member=1/summary.json is not JSON")
                && err.contains("remove the directory"),
            "{}",
            text(o)
        );
    };
    // `status` counts it, names it, and says what to do.
    let o = bin().args(["sweep", "status"]).arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", text(&o));
    says(&o);
    let head = String::from_utf8_lossy(&o.stdout);
    assert!(head.contains("damaged"), "{head}");
    // `sweep run` runs the others (here none is left), tells it, exits 1, and touches nothing.
    let o = sweep(&file, &out);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    says(&o);
    assert!(walk(&out.join("runs")) == before, "a run directory changed");
    // `merge` stops naming it; `--allow-missing` merges the 3 others.
    let o = merge(&out, &d.join("t1"), false, &d);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    says(&o);
    let o = bin()
        .args(["sweep", "merge", "--allow-missing"])
        .arg(&out)
        .arg("--out")
        .arg(d.join("t2"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    says(&o);
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("from 3 run(s)"),
        "{}",
        text(&o)
    );
    // A good copy of the task in another directory is taken, whatever the order given.
    for dirs in [[&out, &copy], [&copy, &out]] {
        let t = d.join(format!(
            "t-{}",
            dirs[0].file_name().unwrap().to_string_lossy()
        ));
        let o = bin()
            .args(["sweep", "merge"])
            .args(dirs)
            .arg("--out")
            .arg(&t)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", text(&o));
        assert!(
            String::from_utf8_lossy(&o.stderr).contains("from 4 run(s)"),
            "{}",
            text(&o)
        );
    }
    // A summary that is JSON but not a summary (no `config`) is damaged too, not a conflict
    // that stops the sweep.
    std::fs::write(task.join("summary.json"), "{}").unwrap();
    let o = sweep(&file, &out);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("has no `config`: not a granlift summary"),
        "{}",
        text(&o)
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_killed_runs_checkpoint_swapped_for_another_runs_is_refused() {
    let d = scratch("killedswap");
    // Two runs killed outright after their first checkpoint: no summary.json, only the
    // partial directories with the configuration each recorded at its start.
    let mut partials = Vec::new();
    for (name, u) in [("a", "10"), ("b", "12")] {
        let mut child = bin()
            .arg("run")
            .args(small(400_000))
            .args(["--set", &format!("flow.u={u}")])
            .arg("--out")
            .arg(d.join(name))
            .spawn()
            .unwrap();
        let partial = d.join(format!(".{name}.partial-{}", child.id()));
        while checkpoint_step(&partial).is_none() {
            assert!(child.try_wait().unwrap().is_none());
            std::thread::sleep(Duration::from_millis(1));
        }
        child.kill().unwrap();
        child.wait().unwrap();
        partials.push(partial);
    }
    std::fs::copy(
        partials[1].join("checkpoint.bin"),
        partials[0].join("checkpoint.bin"),
    )
    .unwrap();
    let o = bin()
        .args(["run", "--quiet", "--resume"])
        .arg(d.join("a"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("checkpoint.bin")
            && err.contains("config.flow.u (10.0 in .config.json, 12.0 in the checkpoint)"),
        "{err}"
    );
    assert!(partials[0].join("checkpoint.bin").exists(), "nothing moved");
    let _ = std::fs::remove_dir_all(&d);
}
