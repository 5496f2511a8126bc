//! The CSV files granlift writes and reads back (docs/outputs.md): plain comma-separated
//! numbers under one header line, no quoting, an empty cell for "no data". Written by hand:
//! the format is this small, and a reader that refuses anything else is what the merge wants.

use anyhow::{bail, Context};
use granlift_sweep::ensemble::Table;
use std::path::Path;

/// Reads a numeric CSV file into a table.
pub fn read_table(path: &Path) -> anyhow::Result<Table> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    parse_table(&text).with_context(|| format!("{} is not a granlift table", path.display()))
}

/// Parses a numeric CSV document.
pub fn parse_table(text: &str) -> anyhow::Result<Table> {
    let mut lines = text.lines();
    let header: Vec<String> = match lines.next() {
        Some(h) => h.split(',').map(|c| c.trim().to_string()).collect(),
        None => bail!("empty file"),
    };
    let mut rows = Vec::new();
    for (k, line) in lines.enumerate() {
        if line.is_empty() {
            continue;
        }
        let row = line
            .split(',')
            .map(|c| {
                let c = c.trim();
                if c.is_empty() {
                    Ok(None)
                } else {
                    c.parse::<f64>()
                        .map(Some)
                        .with_context(|| format!("line {}: `{c}` is not a number", k + 2))
                }
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        if row.len() != header.len() {
            bail!(
                "line {}: {} cells under {} columns",
                k + 2,
                row.len(),
                header.len()
            );
        }
        rows.push(row);
    }
    Ok(Table { header, rows })
}

/// One cell: an integer as such, any other number in the shortest exponent form that reads
/// back to the same number, or empty for no data.
pub fn cell(v: Option<f64>) -> String {
    match v {
        None => String::new(),
        Some(x) if x.fract() == 0.0 && x.abs() < 1e15 => format!("{x}"),
        Some(x) => format!("{x:e}"),
    }
}

/// Writes a table.
pub fn write_table(t: &Table) -> String {
    let mut s = t.header.join(",") + "\n";
    for r in &t.rows {
        s += &r.iter().map(|&v| cell(v)).collect::<Vec<_>>().join(",");
        s.push('\n');
    }
    s
}

/// A text cell, quoted when it holds a comma, a quote or a line break (RFC 4180).
pub fn text_cell(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_round_trip_exactly() {
        let t = parse_table("a,b\n1e0,\n-2.5e-3,0.1\n").unwrap();
        assert_eq!(t.rows, [[Some(1.0), None], [Some(-2.5e-3), Some(0.1)]]);
        assert_eq!(parse_table(&write_table(&t)).unwrap(), t);
        let x = 0.1f64 + 0.2;
        assert_eq!(cell(Some(x)).parse::<f64>().unwrap(), x);
        assert!(parse_table("a,b\n1\n").is_err());
        assert!(parse_table("a\nx\n").is_err());
        assert_eq!(text_cell("a,b"), "\"a,b\"");
    }
}
