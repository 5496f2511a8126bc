//! The `granlift` binary: bad configurations give a clear error naming the field, exit status
//! 2, and leave no output directory behind; good ones write every file; `theory --json` and
//! `collide --json` carry their contract fields. (Signals and resuming: tests/resume.rs.)

use std::path::PathBuf;

mod common;
use common::bin;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("granlift-cli-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn bad_configs_name_the_field_and_write_nothing() {
    let cases: &[(&[&str], &str)] = &[
        (&["--set", "system.n=-5"], "system.n"),
        (&["--set", "obstacle.a=60"], "obstacle.a"),
        (&["--set", "obstacle.k=1.5"], "obstacle.k"),
        (&["--set", "run.dt=0"], "run.dt"),
        (&["--set", "run.dt=-0.001"], "run.dt"),
        (&["--set", "system.bogus=3"], "bogus"),
        (&["--set", "system.n=100000"], "system.n"),
        (&["--set", "flow.boundary_x=sideways"], "flow.boundary_x"),
        (&["--set", "system.n=abc"], "system.n"),
        (&["--set", "obstacle.phi=nan"], "obstacle.phi"),
        (&["--set", "run.threads=0"], "run.threads"),
        (&["--set", "contact.gamma_n=1000"], "contact.gamma_n"),
    ];
    for (i, (args, field)) in cases.iter().enumerate() {
        let out = tmp(&format!("bad{i}"));
        let o = bin()
            .arg("run")
            .args(*args)
            .arg("--out")
            .arg(&out)
            .arg("--quiet")
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(field),
            "{args:?}: error does not name `{field}`: {err}"
        );
        assert!(!out.exists(), "{args:?}: output directory was created");
    }
    // Unknown key in a TOML file.
    let cfg = std::env::temp_dir().join(format!("granlift-cli-test-{}.toml", std::process::id()));
    std::fs::write(&cfg, "[obstacle]\na = 10\nkk = 0.5\n").unwrap();
    let out = tmp("badfile");
    let o = bin()
        .args(["run", "--quiet", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(err.contains("kk"), "{err}");
    assert!(!out.exists());
}

#[test]
fn small_run_writes_all_files() {
    let out = tmp("good");
    let o = bin()
        .args([
            "run",
            "--quiet",
            "--set",
            "run.thermal_steps=200",
            "--set",
            "run.measure_steps=2000",
            "--set",
            "output.snapshot=true",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "summary.json",
        "forces.csv",
        "fields.csv",
        "profiles.csv",
        "snapshot.csv",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "lift",
        "drag",
        "lift_normal",
        "lift_tangential",
        "drag_normal",
        "drag_tangential",
        "upstream_area_fraction",
        "restitution",
        "theory",
        "arcs",
        "coulomb_fraction",
        "diagnostics",
        "perf",
        "config",
    ] {
        assert!(s.get(key).is_some(), "summary.json lacks {key}");
    }
    assert!(s["lift"]["mean"].is_f64() && s["lift"]["sem"].is_f64());
    assert!(s["perf"]["ns_per_particle_step"].as_f64().unwrap() > 0.0);
    let _ = std::fs::remove_dir_all(&out);
}

/// The mirror y boundary through the CLI: a short run between mirrors at y = 0 and L_Y
/// measures a force, lets no grain out across y and books no wall overlap, and its
/// summary.json names the boundary.
#[test]
fn reflect_boundary_runs_through_the_cli() {
    let out = tmp("reflect");
    let o = bin()
        .args(["run", "--quiet", "--set", "flow.boundary_y=reflect"])
        .args([
            "--set",
            "run.thermal_steps=200",
            "--set",
            "run.measure_steps=2000",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["config"]["flow"]["boundary_y"], "reflect");
    let d = &s["diagnostics"];
    assert_eq!(d["lateral_exits"], 0);
    assert_eq!(d["max_overlap_wall"], 0.0);
    assert!(d["downstream_exits"].as_u64().unwrap() > 0, "{d}");
    assert!(s["drag"]["mean"].as_f64().unwrap() > 0.0);
    assert_eq!(s["valid"], true, "{}", s["warnings"]);
    let _ = std::fs::remove_dir_all(&out);
}

/// A rectangle obstacle through the CLI: it runs, summary.json says plainly that the theory does
/// not apply, the ellipse's theory is there for the ellipse, and the snapshot's outline is the
/// rectangle's (its points lie on it: corners at distance √(a² + b²) from the centre).
#[test]
fn rectangle_obstacle_runs_without_the_ellipse_s_theory() {
    for shape in ["rectangle", "ellipse"] {
        let out = tmp(shape);
        let o = bin()
            .args(["run", "--quiet", "--set", "run.thermal_steps=200"])
            .args([
                "--set",
                "run.measure_steps=1000",
                "--set",
                "output.snapshot=true",
            ])
            .args(["--set", &format!("obstacle.shape={shape}")])
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        assert!(s["lift"]["mean"].is_f64());
        assert_eq!(s["config"]["obstacle"]["shape"], shape);
        if shape == "rectangle" {
            assert!(s["theory"].is_null());
            assert!(s["theory_note"].as_str().unwrap().contains("ellipse"));
        } else {
            assert!(s["theory"]["lift"].is_f64());
            assert!(s.get("theory_note").is_none());
        }
        // obstacle.vtp: the farthest outline point from the centre (50, 50) is a corner of
        // the default a = 10, k = 0.8 rectangle, or the ellipse's vertex at a.
        let vtp = std::fs::read_to_string(out.join("obstacle.vtp")).unwrap();
        let far = vtp
            .lines()
            .filter_map(|l| {
                let v: Vec<f64> = l.split(' ').filter_map(|t| t.parse().ok()).collect();
                (v.len() == 3).then(|| (v[0] - 50.0).hypot(v[1] - 50.0))
            })
            .fold(0.0, f64::max);
        let want = if shape == "rectangle" {
            10.0f64.hypot(8.0)
        } else {
            10.0
        };
        assert!(
            (far - want).abs() < 0.05,
            "{shape}: farthest outline point {far}"
        );
        let _ = std::fs::remove_dir_all(&out);
    }
}

/// A polygon obstacle through the CLI, from a configuration file with its vertices as TOML
/// arrays: it runs, summary.json has no theory and says why, and keeps the vertices;
/// obstacle.vtp is the polygon (its farthest point is the farthest vertex); `plot snapshot`
/// and `plot field --window obstacle` draw it from the run directory.
#[test]
fn polygon_obstacle_runs_and_plots_from_a_config_file() {
    let out = tmp("polygon");
    std::fs::create_dir_all(&out).unwrap();
    let cfg = out.join("polygon.toml");
    std::fs::write(
        &cfg,
        "[obstacle]\nshape = \"polygon\"\nvertices = [[-8.0, -2.0], [6.0, -3.0], [9.0, 1.0], [-4.0, 3.0]]\nphi = -0.6\n\n[run]\nthermal_steps = 200\nmeasure_steps = 1000\nblock = 500\n\n[output]\nsnapshot = true\n",
    )
    .unwrap();
    let run = out.join("run");
    let o = bin()
        .args(["run", "--quiet", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&run)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    assert!(s["lift"]["mean"].is_f64() && s["arcs"]["AD"]["contacts"].as_u64().unwrap() > 0);
    assert_eq!(s["config"]["obstacle"]["shape"], "polygon");
    assert_eq!(s["config"]["obstacle"]["vertices"][2][0], 9.0);
    assert!(s["theory"].is_null());
    assert!(s["theory_note"].as_str().unwrap().contains("polygon"));
    let vtp = std::fs::read_to_string(run.join("obstacle.vtp")).unwrap();
    let far = vtp
        .lines()
        .filter_map(|l| {
            let v: Vec<f64> = l.split(' ').filter_map(|t| t.parse().ok()).collect();
            (v.len() == 3).then(|| (v[0] - 50.0).hypot(v[1] - 50.0))
        })
        .fold(0.0, f64::max);
    assert!(
        (far - 82.0f64.sqrt()).abs() < 1e-9,
        "farthest outline point {far}"
    );
    for args in [&["snapshot"][..], &["field", "--window", "obstacle"]] {
        let o = bin().arg("plot").args(args).arg(&run).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    for f in [
        "plot-snapshot.svg",
        "plot-snapshot.png",
        "plot-field-density.png",
    ] {
        assert!(std::fs::metadata(run.join(f)).unwrap().len() > 1000, "{f}");
    }
    let svg = std::fs::read_to_string(run.join("plot-snapshot.svg")).unwrap();
    assert!(
        svg.contains("polygon, φ"),
        "the title names the shape, not a and k"
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn theory_and_collide_json_contracts() {
    let o = bin()
        .args([
            "theory",
            "--phi=-0.7853981633974483",
            "--k",
            "0.8",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!((v["lift"].as_f64().unwrap() - 77.886923).abs() < 1e-5);
    for p in ["A", "B", "C", "D"] {
        assert_eq!(v[p].as_array().unwrap().len(), 2);
    }
    let o = bin()
        .args([
            "collide",
            "--gamma-n",
            "100",
            "--against",
            "obstacle",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in ["measured", "exact", "approx"] {
        assert!(v[k].is_f64(), "{k}");
    }
    assert!((v["exact"].as_f64().unwrap() - 0.4864).abs() < 1e-3);
}

/// `theory --model layer --json`: the documented keys in order, the library's force bit for
/// bit, the inputs and constants in use.
#[test]
fn theory_layer_json_contract() {
    let phi = -std::f64::consts::FRAC_PI_4;
    let o = bin()
        .args([
            "theory",
            "--model",
            "layer",
            "--k",
            "0.5",
            "--e-grains",
            "0.7",
            "--mu",
            "0.1",
            "--json",
        ])
        .arg(format!("--phi={phi}"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let keys: Vec<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    assert_eq!(
        keys,
        [
            "model",
            "a",
            "k",
            "phi",
            "e",
            "nu",
            "u",
            "m",
            "d",
            "enlarged",
            "lift",
            "drag",
            "lift_ad",
            "lift_ac",
            "drag_ad",
            "drag_ac",
            "A",
            "B",
            "C",
            "D",
            "points_frame",
            "e_grains",
            "mu",
            "centrifugal",
            "escape",
            "packing",
            "thin",
            "separation_ad",
            "separation_ac"
        ]
    );
    use granlift_theory::{layer_force, Layer, LayerConstants, Obstacle, Stream};
    let layer = Layer {
        e_grains: 0.7,
        mu: 0.1,
        ..Layer::PAPER
    };
    let f = layer_force(
        &Obstacle {
            a: 10.0,
            k: 0.5,
            phi,
        },
        &Stream::PAPER_FIG2,
        &layer,
    )
    .unwrap();
    assert_eq!(v["model"], "layer");
    assert_eq!(v["enlarged"], true);
    assert_eq!(v["lift"].as_f64(), Some(f.lift));
    assert_eq!(v["drag"].as_f64(), Some(f.drag));
    assert_eq!(v["e_grains"].as_f64(), Some(0.7));
    assert_eq!(v["mu"].as_f64(), Some(0.1));
    let c = LayerConstants::FITTED;
    assert_eq!(v["centrifugal"].as_f64(), Some(c.centrifugal));
    assert_eq!(v["escape"].as_f64(), c.escape);
    assert_eq!(v["packing"].as_f64(), c.packing);
    assert_eq!(v["thin"].as_f64(), c.thin);
    assert_eq!(v["separation_ad"].as_f64(), f.separation_ad);
}

/// `contact.law = "hertz_history"` runs through the CLI: a short stream writes its summary
/// with the law named, no closed-form restitution (`null`, not NaN) and hence no theory, and
/// `collide --law hertz_history` measures a restitution between 0 and 1 with no closed form.
#[test]
fn hertz_history_runs_and_collides() {
    let out = tmp("hertz");
    let o = bin()
        .args(["run", "--quiet", "--set", "contact.law=hertz_history"])
        .args([
            "--set",
            "run.thermal_steps=200",
            "--set",
            "run.measure_steps=1000",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(!text.contains("NaN"));
    let s: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(s["config"]["contact"]["law"], "hertz_history");
    assert!(s["lift"]["mean"].is_f64() && s["diagnostics"]["obstacle_contacts"].as_u64() > Some(0));
    for pair in ["grain_grain", "grain_obstacle"] {
        assert!(s["restitution"][pair]["exact"].is_null());
        assert!(s["restitution"][pair]["approx"].is_null());
        assert!(s["restitution"][pair]["m_eff"].is_f64());
    }
    assert!(s["theory"].is_null());
    let _ = std::fs::remove_dir_all(&out);
    let o = bin()
        .args(["collide", "--law", "hertz_history", "--json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let e = v["measured"].as_f64().unwrap();
    assert!(e > 0.9 && e < 1.0, "{e}");
    assert!(v["exact"].is_null() && v["law"] == "hertz_history");
    // No closed form to turn a restitution into γ_n.
    let o = bin()
        .args(["collide", "--law", "hertz_history", "--e", "0.9"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("closed-form"));
}
