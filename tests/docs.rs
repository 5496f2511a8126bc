//! The documentation cannot drift from the code: every key row of the config tables in
//! `crates/engine/src/config.rs` (the engine's sections) and `crates/runfile/src/lib.rs`
//! (`[output]`) appears in docs/config.md with the same text, and the example
//! configuration in docs/config.md parses and validates; the example sweep of docs/sweeps.md
//! is valid and the figures the page gives for it (task count, seed rule) are the code's.

use granlift::runfile::RunFile;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

#[test]
fn config_doc_matches_the_code_and_its_example_parses() {
    let doc = std::fs::read_to_string(format!("{ROOT}/docs/config.md")).unwrap();
    for (file, least) in [
        ("crates/engine/src/config.rs", 20),
        ("crates/runfile/src/lib.rs", 4),
    ] {
        let src = std::fs::read_to_string(format!("{ROOT}/{file}")).unwrap();
        let rows: Vec<&str> = src
            .lines()
            .filter_map(|l| l.strip_prefix("//! | `"))
            .collect();
        assert!(rows.len() >= least, "config table of {file} not found");
        check_rows(&doc, &rows);
    }
    let start = doc.find("```toml\n").expect("example") + 8;
    let end = start + doc[start..].find("```").unwrap();
    let cfg = RunFile::from_toml_str(&doc[start..end]).unwrap();
    cfg.validate().unwrap();
    assert_eq!(cfg.engine.obstacle.a, 20.0);
}

fn check_rows(doc: &str, rows: &[&str]) {
    for row in rows {
        assert!(
            doc.contains(&format!("| `{row}")),
            "docs/config.md lacks or differs in: | `{row}"
        );
    }
}

/// The example sweep of docs/sweeps.md (the paper's a = 10 k-sweep) is a valid sweep with the
/// task count its comment gives, and the documented seed of member 1 is the rule's.
#[test]
fn sweep_doc_example_parses_and_its_figures_hold() {
    let doc = std::fs::read_to_string(format!("{ROOT}/docs/sweeps.md")).unwrap();
    let start = doc.find("```toml\n").expect("example") + 8;
    let end = start + doc[start..].find("```").unwrap();
    let sweep = granlift::sweep::Sweep::parse(&doc[start..end], false).unwrap();
    assert_eq!(sweep.tasks().len(), 1320);
    assert!(doc[start..end].contains("1320 tasks"));
    assert_eq!(sweep.point_count(), 66);
    let seed = granlift::sweep::task::member_seed(1, 1);
    assert!(doc.contains(&format!("Member 1 of base seed 1 has seed {seed}.")));
    assert_eq!(sweep.tasks()[0].seed, seed);
}
