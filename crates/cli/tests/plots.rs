//! `granlift plot` and `granlift reproduce`: every kind of plot is written, SVG and PNG; a PNG
//! has the size of its figure and is not blank; `reproduce` runs a sweep of the paper's
//! geometry, resumes, merges, draws what its points allow, lists what they do not, and writes
//! `claims.json` with the contract keys.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_granlift"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("granlift-plot-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn ok(o: Output) -> Output {
    assert!(
        o.status.success(),
        "exit {:?}\nstdout: {}\nstderr: {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// Decodes a PNG: its size and the fraction of its pixels that are not white.
fn png_stats(path: &Path) -> (u32, u32, f64) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).unwrap();
    let ch = info.color_type.samples();
    let px = &buf[..info.buffer_size()];
    let inked = px
        .chunks(ch)
        .filter(|p| p[..3].iter().any(|&c| c < 250))
        .count();
    (
        info.width,
        info.height,
        inked as f64 / (px.len() / ch) as f64,
    )
}

/// An SVG file: non-empty, an `<svg` of the given size.
fn svg_size(path: &Path) -> (u32, u32) {
    let s = std::fs::read_to_string(path).unwrap();
    assert!(s.contains("<svg") && s.len() > 1000, "{}", path.display());
    let attr = |name: &str| -> u32 {
        let i = s.find(&format!("{name}=\"")).unwrap() + name.len() + 2;
        s[i..].split('"').next().unwrap().parse().unwrap()
    };
    (attr("width"), attr("height"))
}

fn check_pair(stem: &Path) {
    let (w, h, inked) = png_stats(&PathBuf::from(format!("{}.png", stem.display())));
    assert!(inked > 0.02, "{}: PNG is blank ({inked})", stem.display());
    assert_eq!(
        (w, h),
        svg_size(&PathBuf::from(format!("{}.svg", stem.display()))),
        "{}: PNG and SVG sizes differ",
        stem.display()
    );
}

#[test]
fn every_plot_of_a_run_is_drawn_and_not_blank() {
    let d = scratch("run");
    let run = d.join("run");
    ok(bin()
        .args(["run", "--quiet", "--out"])
        .arg(&run)
        .args([
            "--set",
            "system.n=400",
            "--set",
            "system.lx=40",
            "--set",
            "system.ly=40",
            "--set",
            "obstacle.a=5",
            "--set",
            "run.thermal_steps=500",
            "--set",
            "run.measure_steps=3000",
            "--set",
            "run.block=500",
            "--set",
            "output.snapshot=true",
        ])
        .output()
        .unwrap());
    for args in [
        &["field"][..],
        &[
            "field",
            "--quantity",
            "speed",
            "--arrows",
            "--window",
            "obstacle",
        ],
        &["snapshot"],
        &["profiles"],
        &["profiles", "--quantity", "vx"],
        &["forces"],
    ] {
        ok(bin().arg("plot").args(args).arg(&run).output().unwrap());
    }
    for stem in [
        "plot-field-density",
        "plot-field-speed",
        "plot-snapshot",
        "plot-profiles-contacts",
        "plot-profiles-vx",
        "plot-forces",
    ] {
        check_pair(&run.join(stem));
    }
    // The map keeps square bins square: a 40 × 40 box gives a plot area as high as wide.
    let (w, h, _) = png_stats(&run.join("plot-field-density.png"));
    assert_eq!(w - 70 - 130, h - 46 - 50, "plot area not square: {w} x {h}");
    // An existing file is kept unless --force; --out picks the format by its extension.
    let o = bin().args(["plot", "forces"]).arg(&run).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
    ok(bin()
        .args(["plot", "forces", "--force"])
        .arg(&run)
        .output()
        .unwrap());
    let one = d.join("one.png");
    ok(bin()
        .args(["plot", "snapshot", "--out"])
        .arg(&one)
        .arg(&run)
        .output()
        .unwrap());
    assert!(png_stats(&one).2 > 0.02);
    let o = bin()
        .args(["plot", "snapshot", "--out"])
        .arg(d.join("x.gif"))
        .arg(&run)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let o = bin()
        .args(["plot", "field", "--window", "5,1,0,2"])
        .arg(&run)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    // The theory's plot is drawn by the same code.
    let t = d.join("theory.png");
    ok(bin().args(["theory", "--plot"]).arg(&t).output().unwrap());
    assert!(png_stats(&t).2 > 0.02);
    let _ = std::fs::remove_dir_all(&d);
}

/// The paper's a = 10 geometry, two k, both γ_n, three φ, two members, very short runs; a
/// friction grid at k = 0.8.
const MICRO: &str = r#"
seeds = 2
[base]
system = { n = 2500, lx = 100.0, ly = 100.0, seed = 3 }
obstacle = { a = 10.0, k = 0.8 }
run = { thermal_steps = 200, measure_steps = 800, block = 200, field_every = 20 }
[first_member]
output = { snapshot = true }
[[grid]]
name = "k"
[grid.axes]
"obstacle.k" = [0.8, 0.2]
"contact.gamma_n" = [10, 100]
"obstacle.phi" = { from = -1.5707963267948966, to = 0.0, steps = 3 }
[[grid]]
name = "friction"
base = { contact = { gamma_t = 5000.0, mu = 0.1 } }
[grid.axes]
"contact.gamma_n" = [10, 100]
"obstacle.phi" = { from = -1.5707963267948966, to = 0.0, steps = 3 }
"#;

#[test]
fn reproduce_draws_what_its_points_allow_and_resumes() {
    let d = scratch("reproduce");
    let file = d.join("micro.toml");
    std::fs::write(&file, MICRO).unwrap();
    let out = d.join("out");
    let o = ok(bin()
        .args(["reproduce", "--quiet", "--jobs", "2", "--sweep"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap());
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(said.contains("ratio_a10"), "{said}");
    for f in [
        "lift_theo_k",
        "lift_k",
        "vel_fields_e0952",
        "vel_fields_e0608",
        "rho_f",
        "configs_k0.8",
        "configs_k0.2",
        "coll_ang_prof_k0.8",
        "coll_ang_prof_k0.2",
        "vx_ratio_k",
        "vy_ratio_k",
    ] {
        check_pair(&out.join(f));
        assert!(out.join(format!("{f}.csv")).exists(), "{f}.csv");
    }
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("skipped: config_4_6"),
        "a = 40 is not in this sweep"
    );
    let claims: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("claims.json")).unwrap()).unwrap();
    for k in [
        "ratio_a10",
        "ratio_a40",
        "beta",
        "beta_e0608",
        "friction_lift_change",
        "friction_coulomb_fraction_contacts",
        "friction_coulomb_fraction_steps",
    ] {
        assert!(
            claims[k].get("value").is_some() && claims[k].get("sem").is_some(),
            "{k}"
        );
    }
    // Three φ: one interior point, at k = 0.8 and e = 0.952, and a ratio with an error.
    assert!(claims["ratio_a10"]["value"].as_f64().unwrap() > 0.0);
    assert!(claims["ratio_a10"]["sem"].as_f64().is_some());
    assert!(claims["ratio_a40"]["value"].is_null());
    // The layer model beside the dilute theory (docs/theory.md).
    for f in ["lift_layer_k", "lift_layer_k_e0608"] {
        check_pair(&out.join(f));
    }
    let layer = std::fs::read_to_string(out.join("layer.csv")).unwrap();
    assert_eq!(layer.lines().count(), 1 + 2 * 2 * 3 + 2 * 3, "{layer}");
    assert!(claims["layer_ratio_a10"]["value"].as_f64().unwrap() > 0.0);
    assert!(claims["layer_ratio_a40"]["value"].is_null());
    assert!(claims["friction_coulomb_fraction_contacts_noguard"]["value"].is_null());
    let f = claims["friction_coulomb_fraction_contacts"]["value"]
        .as_f64()
        .unwrap();
    let s = claims["friction_coulomb_fraction_steps"]["value"]
        .as_f64()
        .unwrap();
    assert!(
        (0.0..=1.0).contains(&f) && (0.0..=1.0).contains(&s),
        "{f} {s}"
    );
    // The shared points ran once: 2 k x 2 gamma x 3 phi + 2 gamma x 3 phi, 2 members.
    let runs = std::fs::read_dir(out.join("sweep/runs")).unwrap().count();
    assert_eq!(runs, 2 * (12 + 6));
    // Run again: nothing left to run, the figures drawn again.
    let o = ok(bin()
        .args(["reproduce", "--sweep"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap());
    assert!(String::from_utf8_lossy(&o.stderr).contains("36 done already"));
    let _ = std::fs::remove_dir_all(&d);
}
