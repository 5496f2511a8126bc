//! `report.html`: the paper's reproduction on one self-contained page (docs/reproduction.md): the
//! run's parameters, the claims table with its verdicts, and every figure embedded as a
//! `data:image/png;base64` URI, so that the one file opens in any browser, copied anywhere.
//!
//! A small script in the page checks, once the page has loaded, that every image decoded
//! (`complete` with a `naturalWidth` above zero) and writes the count into the element
//! `#figures-check` (`data-loaded`, `data-total`), which a headless browser's dump of the DOM
//! shows (tests/report/run.sh).

use std::fmt::Write as _;

/// One row of the claims table.
pub struct Claim {
    /// The key in claims.json.
    pub key: String,
    /// What the paper says.
    pub paper: String,
    /// granlift's value with its error, as report.md prints it.
    pub value: String,
    /// The verdict.
    pub verdict: String,
}

/// A further table of the page.
pub struct Table {
    /// Its heading.
    pub heading: String,
    /// A paragraph above it.
    pub text: String,
    /// The header row.
    pub columns: Vec<String>,
    /// The rows.
    pub rows: Vec<Vec<String>>,
}

/// What goes on the page.
pub struct Page<'a> {
    /// The page's title.
    pub title: &'a str,
    /// A paragraph on what was run.
    pub about: &'a str,
    /// The run's parameters: `(key, value)` as docs/config.md spells the keys.
    pub params: Vec<(String, String)>,
    /// The claims.
    pub claims: Vec<Claim>,
    /// Further tables.
    pub tables: Vec<Table>,
    /// The figures: name and PNG bytes.
    pub figures: Vec<(String, Vec<u8>)>,
    /// Figures not drawn, with the reason.
    pub skipped: Vec<String>,
}

/// Text with `&`, `<`, `>` and `"` escaped.
pub fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            _ => o.push(c),
        }
    }
    o
}

/// Text with its `backticked` spans set as code, escaped.
fn code_spans(s: &str) -> String {
    s.split('`')
        .enumerate()
        .map(|(i, t)| {
            if i % 2 == 1 {
                format!("<code>{}</code>", escape(t))
            } else {
                escape(t)
            }
        })
        .collect()
}

/// Standard base64 (RFC 4648, with padding).
pub fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut o = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for (i, shift) in [18, 12, 6, 0].into_iter().enumerate() {
            if i <= c.len() {
                o.push(A[(n >> shift & 63) as usize] as char);
            } else {
                o.push('=');
            }
        }
    }
    o
}

/// The verdict's class for its colour: agrees, agrees in part (in sign only), differs or
/// neither.
fn class(verdict: &str) -> &'static str {
    if verdict.starts_with("agrees in sign") {
        "partly"
    } else if verdict.starts_with("agrees") {
        "agrees"
    } else if verdict.starts_with("differs") {
        "differs"
    } else {
        "none"
    }
}

const STYLE: &str = "body{font-family:'DejaVu Sans',Verdana,sans-serif;max-width:1400px;margin:2em auto;padding:0 1em;color:#222;line-height:1.4}
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:.3em .6em;text-align:left;vertical-align:top}
th{background:#eee}td.agrees{background:#dff0e0}td.partly{background:#fbf1cc}td.differs{background:#f8dcd6}td.none{background:#f2f2f2}
figure{margin:2em 0}figure img{max-width:100%;height:auto;border:1px solid #ddd}figcaption{font-family:monospace}
#figures-check{color:#555;font-size:.9em}code{font-size:.95em}";

const CHECK: &str = "window.addEventListener('load',function(){var im=document.querySelectorAll('figure img'),n=0;
for(var i=0;i<im.length;i++){if(im[i].complete&&im[i].naturalWidth>0){n++;}}
var p=document.getElementById('figures-check');p.setAttribute('data-loaded',n);p.setAttribute('data-total',im.length);
p.textContent='figures loaded: '+n+' of '+im.length;});";

/// The page as HTML text.
pub fn page(p: &Page) -> String {
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n<style>{STYLE}</style>\n<script>{CHECK}</script>\n</head>\n<body>\n<h1>{}</h1>\n<p>{}</p>\n<p id=\"figures-check\" data-loaded=\"0\" data-total=\"{}\">figures loaded: not checked (scripts off)</p>\n",
        escape(p.title),
        escape(p.title),
        code_spans(p.about),
        p.figures.len()
    );
    let _ = writeln!(h, "<h2>Claims</h2>\n<p>Errors are one standard error, from the spread of the independent runs of each point; how each number is formed is in docs/reproduction.md.</p>");
    let _ = writeln!(
        h,
        "<table>\n<tr><th>claim</th><th>the paper</th><th>granlift</th><th>verdict</th></tr>"
    );
    for c in &p.claims {
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td class=\"{}\">{}</td></tr>",
            escape(&c.key),
            escape(&c.paper),
            escape(&c.value),
            class(&c.verdict),
            escape(&c.verdict)
        );
    }
    let _ = writeln!(h, "</table>");
    for t in &p.tables {
        let _ = writeln!(
            h,
            "<h2>{}</h2>\n<p>{}</p>\n<table>\n<tr>",
            escape(&t.heading),
            escape(&t.text)
        );
        for c in &t.columns {
            let _ = write!(h, "<th>{}</th>", escape(c));
        }
        let _ = writeln!(h, "</tr>");
        for r in &t.rows {
            let _ = write!(h, "<tr>");
            for c in r {
                let _ = write!(h, "<td>{}</td>", escape(c));
            }
            let _ = writeln!(h, "</tr>");
        }
        let _ = writeln!(h, "</table>");
    }
    let _ = writeln!(h, "<h2>Figures</h2>");
    for (name, png) in &p.figures {
        let _ = writeln!(
            h,
            "<figure id=\"{0}\"><img alt=\"{0}\" src=\"data:image/png;base64,{1}\"><figcaption>{0} (beside this page: {0}.svg, {0}.png, {0}.csv)</figcaption></figure>",
            escape(name),
            base64(png)
        );
    }
    for s in &p.skipped {
        let _ = writeln!(h, "<p>skipped: {}</p>", escape(s));
    }
    let _ = writeln!(h, "<h2>Run parameters</h2>\n<p>The configuration every point shares (the keys as docs/config.md spells them; the swept keys are in the table's points.csv).</p>\n<table>\n<tr><th>key</th><th>value</th></tr>");
    for (k, v) in &p.params {
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{}</td></tr>",
            escape(k),
            escape(v)
        );
    }
    let _ = writeln!(h, "</table>\n</body>\n</html>");
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RFC 4648's test vectors.
    #[test]
    fn base64_of_the_rfc_vectors() {
        for (i, o) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(i.as_bytes()), o);
        }
    }

    #[test]
    fn escapes_markup() {
        assert_eq!(
            escape("<L> ~ a & \"b\""),
            "&lt;L&gt; ~ a &amp; &quot;b&quot;"
        );
    }
}
