//! `granlift plot` and `granlift reproduce`: every kind of plot is written, SVG and PNG; a PNG
//! has the size of its figure and is not blank; no two lines of a chart look alike (read from
//! the SVG: stroke colour, dash lengths, marker shapes; `plot lift` of ten series among them);
//! `reproduce` runs a sweep of the paper's
//! geometry, resumes, merges, draws what its points allow, lists what they do not, and writes
//! `claims.json` with the contract keys.

use std::path::{Path, PathBuf};

mod common;
use common::{bin, ok};

fn scratch(name: &str) -> PathBuf {
    common::scratch("plot-test", name)
}

/// Decodes a PNG: its size and the fraction of its pixels that are not white.
fn png_stats(path: &Path) -> (u32, u32, f64) {
    let mut dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    // Palette images (most charts) as RGB.
    dec.set_transformations(png::Transformations::EXPAND);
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

/// An SVG element: its tag and attributes.
struct El {
    tag: String,
    attrs: Vec<(String, String)>,
}

impl El {
    fn get(&self, k: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(n, _)| n == k)
            .map(|(_, v)| v.as_str())
    }
    fn num(&self, k: &str) -> f64 {
        self.get(k).and_then(|v| v.parse().ok()).unwrap_or(f64::NAN)
    }
    fn points(&self) -> Vec<(f64, f64)> {
        self.get("points")
            .unwrap_or("")
            .split_whitespace()
            .filter_map(|p| {
                let (x, y) = p.split_once(',')?;
                Some((x.parse().ok()?, y.parse().ok()?))
            })
            .collect()
    }
}

/// The elements of an SVG in document order (plotters writes one per tag, attributes quoted).
fn elements(svg: &str) -> Vec<El> {
    svg.split('<')
        .skip(1)
        .filter_map(|t| {
            let t = t.split('>').next()?;
            let mut parts = t.splitn(2, char::is_whitespace);
            let tag = parts.next()?.to_string();
            let rest = parts.next().unwrap_or("");
            let mut attrs = Vec::new();
            for a in rest.split("\" ") {
                if let Some((k, v)) = a.split_once("=\"") {
                    attrs.push((
                        k.trim().to_string(),
                        v.trim_end_matches(['"', '/']).to_string(),
                    ));
                }
            }
            Some(El { tag, attrs })
        })
        .collect()
}

/// A line of a chart as a reader sees it: colour, dash lengths (none for a solid line: the
/// 25th and 75th percentile of its dashes' lengths) and the marker shapes on its vertices.
#[derive(Debug, Clone)]
struct LineLook {
    color: String,
    dash: Option<(f64, f64)>,
    markers: Vec<String>,
}

impl LineLook {
    fn same(&self, o: &LineLook) -> bool {
        self.color == o.color
            && self.markers == o.markers
            && match (self.dash, o.dash) {
                (None, None) => true,
                (Some(a), Some(b)) => (a.0 - b.0).abs() <= 2.5 && (a.1 - b.1).abs() <= 2.5,
                _ => false,
            }
    }
}

/// A marker's shape from its corners: a circle, or the polygon's corner count and which way
/// its corners point.
fn shape(el: &El) -> String {
    if el.tag == "circle" {
        return "circle".into();
    }
    let p = el.points();
    let (x0, x1, y0, y1) = p
        .iter()
        .fold((f64::MAX, f64::MIN, f64::MAX, f64::MIN), |a, q| {
            (a.0.min(q.0), a.1.max(q.0), a.2.min(q.1), a.3.max(q.1))
        });
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    match p.len() {
        3 => {
            let top = p.iter().filter(|q| (q.1 - y0).abs() < 0.5).count();
            if top == 1 {
                "triangle-up"
            } else {
                "triangle-down"
            }
            .into()
        }
        4 if p.iter().any(|q| (q.0 - cx).abs() < 0.6) => "diamond".into(),
        n => format!("polygon-{n}"),
    }
    .replace("polygon-4", "square")
    .to_string()
        + if cx.is_finite() && cy.is_finite() {
            ""
        } else {
            "?"
        }
}

fn centre(el: &El) -> (f64, f64) {
    if el.tag == "circle" {
        return (el.num("cx"), el.num("cy"));
    }
    let p = el.points();
    let (x0, x1, y0, y1) = p
        .iter()
        .fold((f64::MAX, f64::MIN, f64::MAX, f64::MIN), |a, q| {
            (a.0.min(q.0), a.1.max(q.0), a.2.min(q.1), a.3.max(q.1))
        });
    ((x0 + x1) / 2.0, (y0 + y1) / 2.0)
}

/// The data and theory lines of a chart's SVG (the legend's samples left out; error bars, one
/// I-shaped path each, too), each with its look.
fn chart_lines(svg: &str) -> Vec<LineLook> {
    let els = elements(svg);
    let legends: Vec<(f64, f64, f64, f64)> = els
        .iter()
        .filter(|e| e.tag == "rect" && e.get("stroke") == Some("#B4B4B4"))
        .map(|e| (e.num("x"), e.num("y"), e.num("width"), e.num("height")))
        .collect();
    let in_legend = |p: (f64, f64)| {
        legends
            .iter()
            .any(|r| p.0 >= r.0 && p.0 <= r.0 + r.2 && p.1 >= r.1 && p.1 <= r.1 + r.3)
    };
    let len = |p: &[(f64, f64)]| {
        p.windows(2)
            .map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1))
            .sum::<f64>()
    };
    let ibeam = |p: &[(f64, f64)]| {
        p.len() == 6
            && p[0].1 == p[1].1
            && p[1].1 == p[2].1
            && p[3].1 == p[4].1
            && p[4].1 == p[5].1
            && p[2].0 == p[3].0
    };
    // (colour, points of each piece, dashed), consecutive short pieces of a colour chained.
    type Chain = (String, Vec<Vec<(f64, f64)>>, bool);
    let mut chains: Vec<Chain> = Vec::new();
    for e in els
        .iter()
        .filter(|e| e.tag == "polyline" && e.get("stroke-width") == Some("2"))
    {
        let p = e.points();
        if p.len() < 2 || in_legend(p[0]) || ibeam(&p) {
            continue;
        }
        let c = e.get("stroke").unwrap_or("").to_string();
        let short = len(&p) <= 24.0;
        if short {
            if let Some((cc, pieces, true)) = chains.last_mut() {
                let end = *pieces.last().unwrap().last().unwrap();
                if *cc == c && (end.0 - p[0].0).hypot(end.1 - p[0].1) <= 8.0 {
                    pieces.push(p);
                    continue;
                }
            }
        }
        chains.push((c, vec![p], short));
    }
    let markers: Vec<(String, (f64, f64), String)> = els
        .iter()
        .filter(|e| {
            (e.tag == "circle" || e.tag == "polygon")
                && e.get("fill").is_some_and(|f| f != "none" && f != "#FFFFFF")
        })
        .map(|e| (e.get("fill").unwrap().to_string(), centre(e), shape(e)))
        .filter(|m| !in_legend(m.1))
        .collect();
    chains
        .into_iter()
        .map(|(color, pieces, short)| {
            if short {
                let mut l: Vec<f64> = pieces[..pieces.len().saturating_sub(1).max(1)]
                    .iter()
                    .map(|p| len(p))
                    .collect();
                l.sort_by(f64::total_cmp);
                let q = |f: f64| l[((l.len() - 1) as f64 * f).round() as usize];
                return LineLook {
                    color,
                    dash: Some((q(0.25), q(0.75))),
                    markers: Vec::new(),
                };
            }
            // The shapes of this colour at every vertex (another series' marker may sit on
            // some of them).
            let at = |v: &(f64, f64)| -> Vec<String> {
                let mut m: Vec<String> = markers
                    .iter()
                    .filter(|(c, at, _)| {
                        *c == color && (v.0 - at.0).abs() <= 1.0 && (v.1 - at.1).abs() <= 1.0
                    })
                    .map(|x| x.2.clone())
                    .collect();
                m.sort();
                m.dedup();
                m
            };
            let mut m = at(&pieces[0][0]);
            for v in &pieces[0][1..] {
                let here = at(v);
                m.retain(|x| here.contains(x));
            }
            LineLook {
                color,
                dash: None,
                markers: m,
            }
        })
        .collect()
}

/// Checks that no two lines of the chart `path` (an SVG) look alike and that it has `n` of
/// them (so that the reading found every line, and merged none).
fn distinct_lines(path: &Path, n: usize) {
    let svg = std::fs::read_to_string(path).unwrap();
    let lines = chart_lines(&svg);
    for (i, a) in lines.iter().enumerate() {
        for b in &lines[..i] {
            assert!(
                !a.same(b),
                "{}: two lines look alike: {a:?} and {b:?}",
                path.display()
            );
        }
    }
    assert_eq!(lines.len(), n, "{}: {lines:#?}", path.display());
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
    // A window beside the box: refused, not an empty map.
    // A sliver of a window: refused, not an image of millions of pixels (or a panic).
    for window in ["1,1.01,0,28", "27.9999,28.0001,0,1", "0,28,3,3.001"] {
        let o = bin()
            .args(["plot", "field", "--window", window, "--out"])
            .arg(d.join("sliver.png"))
            .arg(&run)
            .output()
            .unwrap();
        assert_eq!(
            o.status.code(),
            Some(2),
            "{window}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("closer to square"), "{err}");
    }
    for (what, window) in [("field", "-50,-10,0,5"), ("snapshot", "0,5,1000,1100")] {
        let o = bin()
            .args(["plot", what, "--window", window, "--out"])
            .arg(d.join("empty.png"))
            .arg(&run)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{what} {window}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("lies outside the box"), "{err}");
        assert!(!d.join("empty.png").exists());
    }
    // The theory's plot is drawn by the same code.
    let t = d.join("theory.png");
    ok(bin().args(["theory", "--plot"]).arg(&t).output().unwrap());
    assert!(png_stats(&t).2 > 0.02);
    let _ = std::fs::remove_dir_all(&d);
}

/// Ten series, five k by two γ_n, with their theories: twenty lines, none alike (colour for
/// k, marker and dash pattern for e).
#[test]
fn plot_lift_of_ten_series_draws_twenty_distinct_lines() {
    let d = scratch("ten");
    let file = d.join("ten.toml");
    std::fs::write(
        &file,
        r#"
seeds = 2
[base]
system = { n = 200, lx = 40.0, ly = 20.0, seed = 1 }
obstacle = { a = 3.0, k = 0.8 }
run = { thermal_steps = 200, measure_steps = 600, block = 200 }
[[grid]]
name = "ten"
[grid.axes]
"obstacle.k" = [1.0, 0.8, 0.6, 0.4, 0.2]
"contact.gamma_n" = [10, 100]
"obstacle.phi" = { from = -1.5707963267948966, to = 0.0, steps = 3 }
"#,
    )
    .unwrap();
    let (sw, tb) = (d.join("sweep"), d.join("table"));
    ok(bin()
        .args(["sweep", "run", "--quiet"])
        .arg(&file)
        .arg("--out")
        .arg(&sw)
        .output()
        .unwrap());
    ok(bin()
        .args(["sweep", "merge"])
        .arg(&sw)
        .arg("--out")
        .arg(&tb)
        .output()
        .unwrap());
    ok(bin().args(["plot", "lift"]).arg(&tb).output().unwrap());
    check_pair(&tb.join("plot-lift"));
    distinct_lines(&tb.join("plot-lift.svg"), 20);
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
        "lift_ratio_a",
        "lift_phi_scaled",
    ] {
        check_pair(&out.join(f));
        assert!(out.join(format!("{f}.csv")).exists(), "{f}.csv");
    }
    // No two lines of a chart alike: two k by two e and their theories; the theory's three
    // k; three φ; two k by two e; two e.
    for (f, n) in [
        ("lift_k", 8),
        ("lift_theo_k", 3),
        ("coll_ang_prof_k0.8", 3),
        ("vx_ratio_k", 4),
        ("lift_phi", 2),
    ] {
        distinct_lines(&out.join(format!("{f}.svg")), n);
    }
    // report.html: one page, every drawn figure embedded as a PNG data URI.
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let drawn = said
        .split("wrote ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|n| n.parse::<usize>().ok())
        .unwrap();
    assert_eq!(
        html.matches("<img alt=").count(),
        drawn,
        "report.html embeds every figure"
    );
    assert_eq!(
        html.matches("src=\"data:image/png;base64,iVBORw0KGgo")
            .count(),
        drawn
    );
    assert!(html.contains("<td class=\"agrees\">") || html.contains("<td class=\"differs\">"));
    assert!(
        !html.contains("src=\"http") && !html.contains("src=\"/"),
        "self-contained"
    );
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
    // The model's inputs, as the fit example (crates/theory/examples/layer_fit.rs) reads them:
    // the paper's restitutions from the contact law, the wall friction of the standard set.
    let head: Vec<&str> = layer.lines().next().unwrap().split(',').collect();
    let row: Vec<&str> = layer.lines().nth(1).unwrap().split(',').collect();
    let at = |name: &str| -> f64 {
        row[head
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("{name}"))]
        .parse()
        .unwrap()
    };
    assert_eq!(at("u"), 10.0);
    assert!(
        (at("e") - 0.932).abs() < 1e-3 || (at("e") - 0.486).abs() < 1e-3,
        "{}",
        at("e")
    );
    assert!(at("e_grains") > at("e"));
    assert!((at("mu_wall") - 0.1 * (1.0f64 / 50000.0).sqrt()).abs() < 1e-12);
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
