//! The documentation cannot drift from the code: every key row of the config table in
//! `crates/engine/src/config.rs` appears in docs/config.md with the same text, and the example
//! configuration in docs/config.md parses and validates.

use granlift::engine::Config;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

#[test]
fn config_doc_matches_the_code_and_its_example_parses() {
    let src = std::fs::read_to_string(format!("{ROOT}/crates/engine/src/config.rs")).unwrap();
    let doc = std::fs::read_to_string(format!("{ROOT}/docs/config.md")).unwrap();
    let rows: Vec<&str> = src
        .lines()
        .filter_map(|l| l.strip_prefix("//! | `"))
        .collect();
    assert!(rows.len() > 20, "config table not found");
    for row in rows {
        assert!(
            doc.contains(&format!("| `{row}")),
            "docs/config.md lacks or differs in: | `{row}"
        );
    }
    let start = doc.find("```toml\n").expect("example") + 8;
    let end = start + doc[start..].find("```").unwrap();
    let cfg = Config::from_toml_str(&doc[start..end]).unwrap();
    cfg.validate().unwrap();
    assert_eq!(cfg.obstacle.a, 20.0);
}
