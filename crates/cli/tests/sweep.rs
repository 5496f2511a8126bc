//! `granlift sweep`: a sweep run whole, as three shards into three directories, and killed
//! half-way then resumed, merges to the same `points.csv` bits; the merged statistics are the
//! ensemble statistics of the runs (recomputed here independently from their summaries); a
//! finished task with another configuration, a directory holding another sweep and a bad
//! sweep file are errors; `plan`, `tasks` and `slurm` write what they promise.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::{bin, ok};

fn scratch(name: &str) -> PathBuf {
    common::scratch("sweep-test", name)
}

/// 2 φ × 2 γ_n × 3 members of a small, short system.
const SWEEP: &str = r#"
seeds = 3
[base]
system = { n = 150, lx = 28.0, ly = 28.0, seed = 5 }
obstacle = { a = 3.0 }
run = { thermal_steps = 300, measure_steps = 4800, block = 600, field_every = 20 }
[axes]
"obstacle.phi" = { from = -0.7853981633974483, to = 0.0, steps = 2 }
"contact.gamma_n" = [10, 100]
"#;

fn sweep_file(dir: &Path, text: &str) -> PathBuf {
    let f = dir.join("sweep.toml");
    std::fs::write(&f, text).unwrap();
    f
}

fn sweep_run(file: &Path, out: &Path, extra: &[&str]) -> Output {
    bin()
        .args(["sweep", "run"])
        .arg(file)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

fn merge(dirs: &[&Path], out: &Path) -> Output {
    bin()
        .args(["sweep", "merge"])
        .args(dirs)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

fn finished_runs(dir: &Path) -> usize {
    std::fs::read_dir(dir.join("runs"))
        .map(|d| {
            d.filter_map(Result::ok)
                .filter(|e| !e.file_name().to_string_lossy().starts_with('.'))
                .count()
        })
        .unwrap_or(0)
}

/// Every file of a merged table, as (relative name, bytes), sorted.
fn table_files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    common::tree(dir, false)
}

#[test]
fn whole_sharded_and_resumed_sweeps_merge_to_the_same_bits() {
    let d = scratch("shards");
    let file = sweep_file(&d, SWEEP);
    // Whole, two at a time.
    ok(sweep_run(&file, &d.join("whole"), &["--jobs", "2"]));
    ok(merge(&[&d.join("whole")], &d.join("t-whole")));
    // Three shards into three directories, as on three machines.
    let shards: Vec<PathBuf> = (1..=3).map(|i| d.join(format!("shard{i}"))).collect();
    for (i, s) in shards.iter().enumerate() {
        ok(sweep_run(
            &file,
            s,
            &["--shard", &format!("{}/3", i + 1), "--jobs", "1"],
        ));
        assert_eq!(
            finished_runs(s),
            4,
            "shard {} holds every third task",
            i + 1
        );
    }
    let refs: Vec<&Path> = shards.iter().map(PathBuf::as_path).collect();
    ok(merge(&refs, &d.join("t-shards")));
    // Killed (SIGKILL, nothing saved) once several tasks are done, then resumed.
    let resumed = d.join("resumed");
    let mut child = bin()
        .args(["sweep", "run"])
        .arg(&file)
        .arg("--out")
        .arg(&resumed)
        .args(["--jobs", "1", "--quiet"])
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while finished_runs(&resumed) < 4 {
        assert!(
            start.elapsed().as_secs() < 120,
            "the sweep made no progress"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the sweep ended before it was killed"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before = finished_runs(&resumed);
    assert!(before < 12, "killed too late to test a resume");
    let o = ok(sweep_run(&file, &resumed, &["--jobs", "2"]));
    let log = String::from_utf8_lossy(&o.stderr);
    assert!(
        log.contains(&format!("{before} done already")),
        "the resume must skip the {before} finished tasks: {log}"
    );
    assert_eq!(finished_runs(&resumed), 12);
    ok(merge(&[&resumed], &d.join("t-resumed")));
    let whole = table_files(&d.join("t-whole"));
    assert!(
        whole.len() > 2 * 4,
        "points.csv, points.json and fields and profiles per point"
    );
    assert_eq!(
        whole,
        table_files(&d.join("t-shards")),
        "sharded differs from whole"
    );
    assert_eq!(
        whole,
        table_files(&d.join("t-resumed")),
        "resumed differs from whole"
    );
    // Status sees all of it done, per shard.
    let o = ok(bin()
        .args(["sweep", "status", "--json"])
        .arg(&shards[0])
        .output()
        .unwrap());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["total"]["done"], 4);
    assert_eq!(v["total"]["missing"], 8);
    assert_eq!(v["shards"][0]["shard"], "1/3");
    assert_eq!(v["shards"][0]["done"], 4);
    // A merge of one shard alone lacks tasks: an error unless --allow-missing.
    let o = merge(&[&shards[0]], &d.join("t-one"));
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing"));
    assert!(!d.join("t-one").exists());
    let _ = std::fs::remove_dir_all(&d);
}

/// Parses points.csv into (header, rows of cells).
fn points(dir: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(dir.join("points.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

#[test]
fn merged_statistics_are_the_ensemble_statistics_of_the_runs() {
    let d = scratch("stats");
    let file = sweep_file(&d, SWEEP);
    let out = d.join("sweep");
    ok(sweep_run(&file, &out, &["--jobs", "2", "--quiet"]));
    ok(merge(&[&out], &d.join("table")));
    let (h, rows) = points(&d.join("table"));
    assert_eq!(rows.len(), 4);
    let plan = ok(bin()
        .args(["sweep", "plan", "--json", "--speed", "10"])
        .arg(&file)
        .output()
        .unwrap());
    let plan: serde_json::Value = serde_json::from_slice(&plan.stdout).unwrap();
    for (p, row) in rows.iter().enumerate() {
        // The runs of point p, from their own summaries.
        let runs: Vec<serde_json::Value> = plan["tasks"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|t| t["point"] == p)
            .map(|t| {
                let s = out
                    .join("runs")
                    .join(t["name"].as_str().unwrap())
                    .join("summary.json");
                serde_json::from_str(&std::fs::read_to_string(s).unwrap()).unwrap()
            })
            .collect();
        assert_eq!(runs.len(), 3);
        assert_eq!(row[column(&h, "n_runs")], "3");
        for q in ["lift", "drag", "lift_tangential"] {
            let x: Vec<f64> = runs
                .iter()
                .map(|r| r[q]["mean"].as_f64().unwrap())
                .collect();
            let n = x.len() as f64;
            let mean = x.iter().sum::<f64>() / n;
            let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
            let sem = (var / n).sqrt();
            let within = runs
                .iter()
                .map(|r| r[q]["sem"].as_f64().unwrap())
                .sum::<f64>()
                / n;
            let got = |c: &str| row[column(&h, &format!("{q}_{c}"))].parse::<f64>().unwrap();
            for (c, want) in [("mean", mean), ("sem", sem), ("sem_within", within)] {
                let g = got(c);
                assert!(
                    (g - want).abs() <= 1e-12 * want.abs().max(1e-300),
                    "point {p} {q}_{c}: table {g}, runs {want}"
                );
            }
            assert!(sem > 0.0);
        }
        // ν is the runs' mean; the theory is linear in ν (the runs' theory blocks are at their
        // own ν), and the lift ratio is the mean lift over the theory's lift, where that does
        // not vanish by symmetry (φ = 0).
        let nu: f64 = runs
            .iter()
            .map(|r| r["upstream_area_fraction"].as_f64().unwrap())
            .sum::<f64>()
            / 3.0;
        let got = |c: &str| row[column(&h, c)].parse::<f64>().ok();
        assert!((got("nu").unwrap() - nu).abs() <= 1e-14);
        let at_nu = |q: &str| {
            runs.iter()
                .map(|r| r["theory"][q].as_f64().unwrap() / r["theory"]["nu"].as_f64().unwrap())
                .sum::<f64>()
                / 3.0
                * nu
        };
        let td = got("theory_drag").unwrap();
        assert!(
            (td - at_nu("drag")).abs() <= 1e-9 * td,
            "theory drag {td} vs {}",
            at_nu("drag")
        );
        let phi: f64 = row[column(&h, "obstacle.phi")].parse().unwrap();
        if phi == 0.0 {
            assert_eq!(
                row[column(&h, "lift_ratio")],
                "",
                "no ratio with a vanishing theory"
            );
        } else {
            let tl = got("theory_lift").unwrap();
            assert!(
                (tl - at_nu("lift")).abs() <= 1e-9 * tl.abs(),
                "theory {tl} vs {}",
                at_nu("lift")
            );
            let lift = got("lift_mean").unwrap();
            assert!((got("lift_ratio").unwrap() - lift / tl).abs() <= 1e-12 * (lift / tl).abs());
        }
        // Pooled Coulomb fraction.
        let (s, c) = runs.iter().fold((0.0, 0.0), |(s, c), r| {
            (
                s + r["diagnostics"]["sliding_contacts"].as_f64().unwrap(),
                c + r["diagnostics"]["obstacle_contacts"].as_f64().unwrap(),
            )
        });
        assert_eq!(got("coulomb_fraction").unwrap(), s / c);
    }
    // One member: the point's mean is that run's mean, bit for bit, and it has no spread.
    let one = sweep_file(&d, &SWEEP.replace("seeds = 3", "seeds = [2]"));
    let out1 = d.join("one");
    ok(sweep_run(&one, &out1, &["--quiet"]));
    ok(merge(&[&out1], &d.join("table1")));
    let (h1, rows1) = points(&d.join("table1"));
    for row in &rows1 {
        let name = &row[column(&h1, "point")];
        let s: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(
                out1.join("runs")
                    .join(format!("{name}_member=2"))
                    .join("summary.json"),
            )
            .unwrap(),
        )
        .unwrap();
        let mean: f64 = row[column(&h1, "lift_mean")].parse().unwrap();
        assert_eq!(
            mean.to_bits(),
            s["lift"]["mean"].as_f64().unwrap().to_bits()
        );
        assert_eq!(row[column(&h1, "lift_sem")], "", "no spread from one run");
        // The same run as member 2 of the three-member sweep.
        let three: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(
                out.join("runs")
                    .join(format!("{name}_member=2"))
                    .join("summary.json"),
            )
            .unwrap(),
        )
        .unwrap();
        assert_eq!(s["lift"], three["lift"]);
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn conflicts_other_sweeps_and_bad_files_are_errors() {
    let d = scratch("conflicts");
    let file = sweep_file(&d, &SWEEP.replace("seeds = 3", "seeds = 1"));
    let out = d.join("sweep");
    ok(sweep_run(&file, &out, &["--quiet", "--task", "0"]));
    // A finished task whose configuration differs from the sweep's.
    let runs: Vec<PathBuf> = std::fs::read_dir(out.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(runs.len(), 1);
    let summary = runs[0].join("summary.json");
    let text = std::fs::read_to_string(&summary).unwrap();
    std::fs::write(&summary, text.replace("\"f\": 0.1", "\"f\": 0.2")).unwrap();
    let o = sweep_run(&file, &out, &["--quiet"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("another configuration") && err.contains("config.flow.f"),
        "{err}"
    );
    assert_eq!(finished_runs(&out), 1, "nothing ran");
    // Another sweep in the same directory.
    let other = d.join("other.toml");
    std::fs::write(&other, SWEEP.replace("seeds = 3", "seeds = 2")).unwrap();
    let o = sweep_run(&other, &out, &["--quiet"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("different sweep"));
    // Bad sweep files name the key.
    for (text, key) in [
        ("seeds = 0\n", "seeds"),
        ("[axes]\n\"obstacle.k\" = [0.5, 2.0]\n", "obstacle.k"),
        ("[axes]\n\"system.seed\" = [1, 2]\n", "system.seed"),
        ("[bogus]\n", "bogus"),
    ] {
        let f = d.join("bad.toml");
        std::fs::write(&f, text).unwrap();
        let o = bin()
            .args(["sweep", "plan", "--speed", "1"])
            .arg(&f)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{text}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(key), "{text}: {err}");
    }
    let o = bin()
        .args(["sweep", "run"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .args(["--task", "99"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&d);
}

/// A grid point past a hard sanity limit runs only with --allow-unphysical, and the merged
/// table counts its runs as invalid (and the sound point's as valid).
#[test]
fn unphysical_points_are_refused_or_counted_invalid() {
    let d = scratch("unphysical");
    let file = sweep_file(
        &d,
        "seeds = 2\n[base]\nsystem = { n = 100, lx = 24.0, ly = 24.0 }\nobstacle = { a = 3.0 }\nrun = { thermal_steps = 100, measure_steps = 400, block = 100, field_every = 20 }\n[axes]\n\"flow.u\" = [10.0, 1000.0]\n",
    );
    let out = d.join("sweep");
    let o = sweep_run(&file, &out, &["--quiet"]);
    assert_eq!(o.status.code(), Some(3));
    assert!(!out.exists(), "nothing is written when nothing runs");
    ok(sweep_run(&file, &out, &["--quiet", "--allow-unphysical"]));
    let table = d.join("table");
    ok(merge(&[&out], &table));
    let (h, rows) = points(&table);
    let (u, inv) = (column(&h, "flow.u"), column(&h, "n_invalid"));
    let counts: Vec<(f64, usize)> = rows
        .iter()
        .map(|r| (r[u].parse().unwrap(), r[inv].parse().unwrap()))
        .collect();
    assert_eq!(counts, vec![(10.0, 0), (1000.0, 2)]);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn plan_tasks_and_slurm_scripts() {
    let d = scratch("plan");
    let file = sweep_file(&d, SWEEP);
    let o = ok(bin()
        .args(["sweep", "plan", "--json", "--speed", "10", "--jobs", "2"])
        .arg(&file)
        .output()
        .unwrap());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let tasks = v["tasks"].as_array().unwrap();
    assert_eq!(tasks.len(), 12);
    assert_eq!(v["particle_steps"], 12 * 150 * 5100);
    let hours = v["hours"].as_f64().unwrap();
    assert!((hours - 12.0 * 150.0 * 5100.0 * 10e-9 / 3600.0).abs() < 1e-15);
    assert_eq!(tasks[6]["name"], "phi=0_gamma_n=10_member=2");
    assert_eq!(tasks[6]["params"]["contact.gamma_n"], 10);
    let o = ok(bin()
        .args(["sweep", "tasks", "--shard", "2/5"])
        .arg(&file)
        .output()
        .unwrap());
    assert_eq!(String::from_utf8_lossy(&o.stdout), "1\n6\n11\n");
    // SLURM: one task per element, or shards when the array would be too large.
    for (max, array, select) in [
        ("100", "--array=0-11%4", "--task \"$SLURM_ARRAY_TASK_ID\""),
        (
            "5",
            "--array=0-3%4",
            "--shard \"$((SLURM_ARRAY_TASK_ID + 1))/4\"",
        ),
    ] {
        let out = d.join(format!("slurm{max}"));
        ok(bin()
            .args(["sweep", "slurm"])
            .arg(&file)
            .arg("--out")
            .arg(&out)
            .args([
                "--array-limit",
                "4",
                "--time",
                "00:20:00",
                "--partition",
                "debug",
                "--max-array-size",
                max,
                "--sbatch=--account=lab",
            ])
            .output()
            .unwrap());
        let a = std::fs::read_to_string(out.join("slurm/array.sbatch")).unwrap();
        for want in [
            array,
            "--time=00:20:00",
            "--partition=debug",
            "--account=lab",
            select,
            "sweep run",
            "sweep.json",
        ] {
            assert!(a.contains(want), "array.sbatch lacks {want}:\n{a}");
        }
        let m = std::fs::read_to_string(out.join("slurm/merge.sbatch")).unwrap();
        assert!(m.contains("sweep merge") && m.contains("--force"), "{m}");
        let s = std::fs::read_to_string(out.join("slurm/submit.sh")).unwrap();
        assert!(s.contains("--dependency=afterok:") && s.contains("--kill-on-invalid-dep=yes"));
        assert!(out.join("sweep.json").exists());
    }
    let o = bin()
        .args(["sweep", "slurm"])
        .arg(&file)
        .arg("--out")
        .arg(d.join("s"))
        .args(["--time", "20 min"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&d);
}

/// A sweep over an obstacle the dilute-stream theory was not derived for (a rectangle, a
/// polygon) has no theory and no ratio in its merged table, as its runs' summary.json have none; the same sweep over the
/// ellipse has both. (The merge once evaluated the ellipse's theory for any shape: a rectangle
/// sweep showed theory_lift 36.4 and lift_ratio −0.50.)
#[test]
fn no_theory_beside_shapes_it_was_not_derived_for() {
    let d = scratch("shapes");
    let sweep = |shape: &str| {
        let vertices = if shape == "polygon" {
            ", vertices = [[-3.0, -1.0], [3.0, -1.5], [2.0, 1.5], [-2.5, 1.0]]"
        } else {
            ""
        };
        format!(
            r#"
seeds = 1
[base]
system = {{ n = 120, lx = 24.0, ly = 24.0, seed = 9 }}
obstacle = {{ a = 3.0, k = 0.5, shape = "{shape}"{vertices} }}
run = {{ thermal_steps = 200, measure_steps = 1200, block = 600, field_every = 20 }}
[axes]
"obstacle.phi" = [-0.7853981633974483]
"#
        )
    };
    for (shape, has_theory) in [("rectangle", false), ("polygon", false), ("ellipse", true)] {
        let dir = d.join(shape);
        std::fs::create_dir_all(&dir).unwrap();
        let file = sweep_file(&dir, &sweep(shape));
        ok(sweep_run(&file, &dir.join("sweep"), &["--quiet"]));
        ok(merge(&[&dir.join("sweep")], &dir.join("table")));
        let (h, rows) = points(&dir.join("table"));
        assert_eq!(rows.len(), 1);
        for col in ["theory_lift", "theory_drag", "lift_ratio", "drag_ratio"] {
            let cell = &rows[0][column(&h, col)];
            assert_eq!(
                !cell.is_empty(),
                has_theory,
                "{shape}: column {col} is {cell:?}"
            );
        }
    }
}

/// The sweep docs/sweeps.md offers to try the commands on runs as written: 12 valid runs
/// merged into 3 points, the lift positive at the interior tilt and the theory beside it.
#[test]
fn the_try_preset_runs_and_merges() {
    let d = scratch("try");
    let preset = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../presets/try.toml");
    ok(bin()
        .args(["sweep", "run", "--quiet"])
        .arg(&preset)
        .arg("--out")
        .arg(d.join("try"))
        .output()
        .unwrap());
    ok(bin()
        .args(["sweep", "merge", "--out"])
        .arg(d.join("table"))
        .arg(d.join("try"))
        .output()
        .unwrap());
    let table = std::fs::read_to_string(d.join("table/points.csv")).unwrap();
    let mut rows = table.lines();
    let head: Vec<&str> = rows.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = rows.map(|r| r.split(',').collect()).collect();
    assert_eq!(rows.len(), 3, "{table}");
    for r in &rows {
        assert_eq!(
            (r[col("n_runs")], r[col("n_invalid")]),
            ("4", "0"),
            "{table}"
        );
    }
    let interior = &rows[1];
    let lift: f64 = interior[col("lift_mean")].parse().unwrap();
    let theory: f64 = interior[col("theory_lift")].parse().unwrap();
    assert!(lift > 0.0 && theory > lift, "lift {lift}, theory {theory}");
    let _ = std::fs::remove_dir_all(&d);
}
