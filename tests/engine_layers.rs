//! The engine's modules are layered (docs/architecture.md): a module refers only to modules of
//! lower layers, so there is no import cycle, and `Simulation`, the driver, has one `impl`
//! block, in the file that defines it.
//!
//! Read from the sources (crates/engine/src/**/*.rs): each file belongs to its top-level
//! module (`stepping/forces/pairs.rs` to `stepping`); its references are the paths
//! `crate::MODULE`, `$crate::MODULE`, `crate::{MODULE…}`, `crate::ITEM` of an item the crate
//! root re-exports from a module (lib.rs's `pub use MODULE::…`), and `super::…` that leaves
//! its top-level module. Comments (doc comments included) and `#[cfg(test)]` modules are not
//! read: a test may reach anywhere, and a doc link is no dependency.

use std::collections::{BTreeMap, BTreeSet};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The layers, lowest first: a module may refer to the modules of lower layers only.
const LAYERS: &[&str] = &[
    "config",     // the typed configuration and its validation
    "state",      // grains, identities, generator, history; the grain's constants
    "scene",      // box and boundaries, obstacle, contact law; placement
    "neighbors",  // Verlet list, cells, slabs
    "measure",    // accumulators and contact records
    "sanity",     // findings about a configuration and a run's diagnostics
    "summary",    // the accumulators reduced
    "stepping",   // one step over explicit parts
    "checkpoint", // the state as bytes and back
    "sim",        // the driver: Simulation, observers, runs
    "collide",    // two-grain collisions run on the driver
];

/// Every file under `dir`, as (path relative to the engine's src/, text).
fn sources(dir: &std::path::Path, base: &std::path::Path, out: &mut Vec<(String, String)>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            sources(&p, base, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            let rel = p
                .strip_prefix(base)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            out.push((rel, std::fs::read_to_string(&p).unwrap()));
        }
    }
}

/// The text without comments (line comments, doc comments) and without the bodies of
/// `#[cfg(test)]` modules.
fn code(text: &str) -> String {
    let mut out = String::new();
    let mut lines = text.lines();
    while let Some(line) = lines.next() {
        let t = line.trim_start();
        if t.starts_with("#[cfg(test)]") {
            // A test-only item: a module (or fn) skipped to its closing brace, a field or
            // a `use` to the end of its line.
            let Some(first) = lines.next() else { break };
            let first = strip_comment(first);
            let mut depth = first.matches('{').count() as i64 - first.matches('}').count() as i64;
            if first.contains('{') {
                while depth > 0 {
                    let Some(l) = lines.next() else { break };
                    let l = strip_comment(l);
                    depth += l.matches('{').count() as i64 - l.matches('}').count() as i64;
                }
            }
            continue;
        }
        out.push_str(strip_comment(line));
        out.push('\n');
    }
    out
}

/// A line without its `//` comment (not looking inside strings: the engine's code has no
/// `//` in a string literal on a line that also refers to a module).
fn strip_comment(line: &str) -> &str {
    match line.find("//") {
        Some(i) => &line[..i],
        None => line,
    }
}

/// The module path of a file: `stepping/forces/pairs.rs` → [stepping, forces, pairs],
/// `stepping/mod.rs` → [stepping], `lib.rs` → [].
fn module_path(rel: &str) -> Vec<String> {
    let mut parts: Vec<String> = rel
        .trim_end_matches(".rs")
        .split('/')
        .map(String::from)
        .collect();
    if parts.last().is_some_and(|p| p == "mod" || p == "lib") {
        parts.pop();
    }
    parts
}

/// The identifier at the start of `s`.
fn ident(s: &str) -> &str {
    let end = s
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(s.len());
    &s[..end]
}

/// The crate root's re-exports: item name → the top-level module it comes from.
fn root_items(lib: &str) -> BTreeMap<String, String> {
    let mut map = BTreeMap::new();
    let lib = code(lib);
    let mut rest = lib.as_str();
    while let Some(i) = rest.find("pub use ") {
        rest = &rest[i + 8..];
        let stmt = &rest[..rest.find(';').unwrap()];
        let module = ident(stmt).to_string();
        let names: Vec<&str> = match stmt.find('{') {
            Some(b) => stmt[b + 1..].trim_end_matches('}').split(',').collect(),
            None => vec![stmt.rsplit("::").next().unwrap()],
        };
        for n in names {
            // `A as B` exports B.
            let n = n.trim();
            let name = n.rsplit(" as ").next().unwrap().trim();
            if !name.is_empty() {
                map.insert(name.to_string(), module.clone());
            }
        }
    }
    map
}

/// The top-level modules that the code of the file at `path` refers to.
fn references(
    path: &[String],
    code: &str,
    modules: &BTreeSet<String>,
    items: &BTreeMap<String, String>,
) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut name = |n: &str| {
        if modules.contains(n) {
            out.insert(n.to_string());
        } else if let Some(m) = items.get(n) {
            out.insert(m.clone());
        }
    };
    for (i, _) in code.match_indices("crate::") {
        // Not `some_crate::` (`$crate::` is the crate).
        let before = code[..i].chars().next_back();
        if before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_') {
            continue;
        }
        let rest = &code[i + 7..];
        if let Some(group) = rest.strip_prefix('{') {
            let group = &group[..group.find('}').unwrap_or(group.len())];
            for seg in group.split(',') {
                name(ident(seg.trim()));
            }
        } else {
            name(ident(rest));
        }
    }
    for (i, _) in code.match_indices("super::") {
        let before = code[..i].chars().next_back();
        if before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_') {
            continue;
        }
        // `super::super::x`: count the steps up.
        let mut up = 1;
        let mut rest = &code[i + 7..];
        while let Some(r) = rest.strip_prefix("super::") {
            up += 1;
            rest = r;
        }
        if up >= path.len() {
            // Out of the top-level module, to the crate root: what follows names a module or
            // a root item.
            if let Some(group) = rest.strip_prefix('{') {
                let group = &group[..group.find('}').unwrap_or(group.len())];
                for seg in group.split(',') {
                    name(ident(seg.trim()));
                }
            } else {
                name(ident(rest));
            }
        }
    }
    out
}

/// The dependency edges between the top-level modules (module → the modules it refers to)
/// and the files other than sim/mod.rs with an inherent `impl Simulation`.
fn analyse(files: &[(String, String)]) -> (BTreeMap<String, BTreeSet<String>>, Vec<String>) {
    let lib = &files.iter().find(|(p, _)| p == "lib.rs").expect("lib.rs").1;
    let items = root_items(lib);
    let modules: BTreeSet<String> = LAYERS.iter().map(|s| s.to_string()).collect();
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut impls = Vec::new();
    for (rel, text) in files {
        let path = module_path(rel);
        let c = code(text);
        let flat: String = c.split_whitespace().collect::<Vec<_>>().join(" ");
        for pat in [
            "impl Simulation",
            "impl crate::Simulation",
            "impl crate::sim::Simulation",
        ] {
            if rel != "sim/mod.rs"
                && (flat.contains(&format!("{pat} {{")) || flat.contains(&format!("{pat}{{")))
            {
                impls.push(rel.clone());
            }
        }
        let Some(top) = path.first() else { continue }; // lib.rs: the root may use anything
        let refs = references(&path, &c, &modules, &items);
        let e = edges.entry(top.clone()).or_default();
        e.extend(refs.into_iter().filter(|m| m != top));
    }
    (edges, impls)
}

/// The violations of the layer table and a cycle, if any, as messages.
fn violations(edges: &BTreeMap<String, BTreeSet<String>>) -> Vec<String> {
    let layer = |m: &str| LAYERS.iter().position(|l| *l == m);
    let mut bad = Vec::new();
    for (from, tos) in edges {
        let Some(lf) = layer(from) else {
            bad.push(format!("module `{from}` is not in the layer table"));
            continue;
        };
        for to in tos {
            if layer(to).is_some_and(|lt| lt >= lf) {
                bad.push(format!(
                    "`{from}` refers to `{to}`, which is not in a lower layer"
                ));
            }
        }
    }
    // A cycle, found by depth-first search (the layers exclude one; this names it).
    fn visit(
        m: &str,
        edges: &BTreeMap<String, BTreeSet<String>>,
        stack: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(i) = stack.iter().position(|s| s == m) {
            let mut c = stack[i..].to_vec();
            c.push(m.to_string());
            return Some(c);
        }
        if done.contains(m) {
            return None;
        }
        stack.push(m.to_string());
        for to in edges.get(m).into_iter().flatten() {
            if let Some(c) = visit(to, edges, stack, done) {
                return Some(c);
            }
        }
        stack.pop();
        done.insert(m.to_string());
        None
    }
    let mut done = BTreeSet::new();
    for m in edges.keys() {
        if let Some(c) = visit(m, edges, &mut Vec::new(), &mut done) {
            bad.push(format!("import cycle: {}", c.join(" → ")));
            break;
        }
    }
    bad
}

fn engine_sources() -> Vec<(String, String)> {
    let base = std::path::PathBuf::from(format!("{ROOT}/crates/engine/src"));
    let mut files = Vec::new();
    sources(&base, &base, &mut files);
    files
}

/// The engine's modules follow the layer table, with no cycle, and only sim/mod.rs has an
/// `impl Simulation`. (`cargo test --test integration engine_layers -- --nocapture` prints
/// the edges.)
#[test]
fn engine_modules_are_layered() {
    let files = engine_sources();
    assert!(files.len() > 30, "read {} files", files.len());
    let (edges, impls) = analyse(&files);
    for (from, tos) in &edges {
        println!(
            "{from} → {}",
            tos.iter().cloned().collect::<Vec<_>>().join(", ")
        );
    }
    // The analysis sees the edges it must: the driver uses the step, the step the state.
    assert!(edges["sim"].contains("stepping") && edges["stepping"].contains("state"));
    let bad = violations(&edges);
    assert!(bad.is_empty(), "{}", bad.join("\n"));
    assert!(
        impls.is_empty(),
        "`impl Simulation` outside sim/mod.rs: {impls:?}"
    );
}

/// The check fails where it should: a driver import in the neighbour list (directly, through
/// a root re-export, in a group, or by `super::` out of its module), a cycle, and an
/// `impl Simulation` elsewhere are each caught; a test module's or a comment's are not.
#[test]
fn the_layer_check_catches_what_it_guards() {
    let lib = engine_sources()
        .into_iter()
        .find(|(p, _)| p == "lib.rs")
        .unwrap();
    let with = |rel: &str, text: &str| {
        let files = vec![lib.clone(), (rel.to_string(), text.to_string())];
        let (edges, impls) = analyse(&files);
        (violations(&edges), impls)
    };
    for bad in [
        "use crate::sim::Simulation;\n",
        "fn f(_: &crate::Simulation) {}\n",
        "use crate::{config::Config, sim};\n",
        "use super::super::sim::Simulation;\n",
    ] {
        let (v, _) = with("neighbors/cells.rs", bad);
        assert!(!v.is_empty(), "not caught: {bad}");
    }
    for fine in [
        "use crate::state::grain::RADIUS;\n",
        "/// [`crate::Simulation`]\nfn f() {}\n",
        "// crate::sim\n",
        "#[cfg(test)]\nmod tests {\n    use crate::Simulation;\n}\n",
    ] {
        let (v, _) = with("neighbors/cells.rs", fine);
        assert!(v.is_empty(), "wrongly caught: {fine}: {v:?}");
    }
    let mut cycle = BTreeMap::new();
    cycle.insert("measure".to_string(), BTreeSet::from(["sim".to_string()]));
    cycle.insert("sim".to_string(), BTreeSet::from(["measure".to_string()]));
    assert!(violations(&cycle).iter().any(|v| v.contains("cycle")));
    let (_, impls) = with(
        "stepping/mod.rs",
        "impl Simulation {\n    fn f(&self) {}\n}\n",
    );
    assert_eq!(impls, ["stepping/mod.rs"]);
}
