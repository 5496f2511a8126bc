//! The one plotting style of every chart (`granlift plot`, `granlift theory --plot` and the
//! figures of `granlift reproduce`): colours, markers, dash patterns, error bars, legend
//! samples.
//!
//! - Colours: Okabe & Ito's colour-blind-safe qualitative palette, less its yellow (too pale on
//!   white): seven colours.
//! - One visual channel per variable: a series' *primary* variable (a, k, …) picks the colour,
//!   its *secondary* variable (e, …) the marker shape of the measured series and the dash
//!   pattern of its theory; measured series are solid lines with filled markers at the measured
//!   points, theory curves are dashed (or dotted, …) lines without markers. When there are more
//!   primary values than colours, the colours repeat with the next marker shapes (and dash
//!   patterns): with `np` primary and `ns` secondary values, every series has a look of its own
//!   (`(colour, marker)` for the measured ones, `(colour, dash)` for their theories, six of
//!   each) as long as `ns · ⌈np / 7⌉ ≤ 6` — e.g. 7 primary values by 6 secondary, 14 by 3, 42
//!   by 1; beyond that, looks repeat (draw small multiples instead).
//! - Error bars (± one standard error) are 2 px wide with 10 px caps, drawn in the series'
//!   colour under its markers, so that they stay visible at print size.
//!
//! Everything is drawn in pixels on a plotters drawing area; dashes are laid out along the
//! path's length (the pattern runs on across the path's vertices), each dash one SVG polyline.

use super::pe;
use plotters::coord::Shift;
use plotters::prelude::*;

/// The colours: Okabe–Ito's blue, vermillion, bluish green, reddish purple, orange, sky blue
/// and black.
pub const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
];

/// A marker shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// A disk.
    Circle,
    /// An axis-aligned square.
    Square,
    /// A triangle pointing up.
    TriangleUp,
    /// A square standing on a corner.
    Diamond,
    /// A triangle pointing down.
    TriangleDown,
    /// A plus sign (a twelve-cornered polygon).
    Plus,
}

/// The marker shapes in the order they are used.
pub const MARKERS: [Marker; 6] = [
    Marker::Circle,
    Marker::TriangleUp,
    Marker::Square,
    Marker::Diamond,
    Marker::TriangleDown,
    Marker::Plus,
];

/// A line's dash pattern: lengths in pixels, on and off alternately, starting with on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dash {
    /// A solid line.
    Solid,
    /// Dashes of 9 px, gaps of 5 px.
    Dashed,
    /// Dots of 2 px, gaps of 4 px.
    Dotted,
    /// Dashes of 18 px, gaps of 5 px.
    Long,
    /// A dash of 9 px and a dot of 2 px, gaps of 4 px.
    Dotdash,
    /// A dash of 9 px and two dots of 2 px, gaps of 3 px.
    Dotdotdash,
    /// A dash of 18 px and one of 6 px, gaps of 4 px.
    Longshort,
}

impl Dash {
    /// The on/off lengths in pixels (empty for a solid line).
    pub fn pattern(self) -> &'static [f64] {
        match self {
            Dash::Solid => &[],
            Dash::Dashed => &[9.0, 5.0],
            Dash::Dotted => &[2.0, 4.0],
            Dash::Long => &[18.0, 5.0],
            Dash::Dotdash => &[9.0, 4.0, 2.0, 4.0],
            Dash::Dotdotdash => &[9.0, 3.0, 2.0, 3.0, 2.0, 3.0],
            Dash::Longshort => &[18.0, 4.0, 6.0, 4.0],
        }
    }
}

/// The theory curves' dash patterns, in the order of the measured series' markers: one per
/// marker, so that a theory's look is unique wherever its measured series' look is.
pub const THEORY_DASHES: [Dash; 6] = [
    Dash::Dashed,
    Dash::Dotted,
    Dash::Long,
    Dash::Dotdash,
    Dash::Dotdotdash,
    Dash::Longshort,
];

/// How a series looks: colour, marker (none for a curve) and dash pattern.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Look {
    /// Index into [`PALETTE`] (taken modulo its length).
    pub color: usize,
    /// The marker at each point, if any.
    pub marker: Option<Marker>,
    /// The line's dash pattern.
    pub dash: Dash,
}

impl Look {
    /// A measured series coded by two variables: colour by the primary index `i`, marker by
    /// the secondary index `j` of `ns` secondary values; a solid line.
    pub fn grouped(i: usize, j: usize, ns: usize) -> Self {
        let n = PALETTE.len();
        let second = j + ns.max(1) * (i / n);
        Self {
            color: i % n,
            marker: Some(MARKERS[second % MARKERS.len()]),
            dash: Dash::Solid,
        }
    }

    /// Series `i` of a chart whose series differ in one variable.
    pub fn nth(i: usize) -> Self {
        Self::grouped(i, 0, 1)
    }

    /// The theory curve of this measured series: same colour, no markers, the dash pattern
    /// that goes with its marker.
    pub fn theory(self) -> Self {
        let m = self
            .marker
            .and_then(|m| MARKERS.iter().position(|x| *x == m))
            .unwrap_or(0);
        Self {
            color: self.color,
            marker: None,
            dash: THEORY_DASHES[m % THEORY_DASHES.len()],
        }
    }

    /// The colour.
    pub fn rgb(&self) -> RGBColor {
        PALETTE[self.color % PALETTE.len()]
    }
}

impl From<usize> for Look {
    fn from(i: usize) -> Self {
        Self::nth(i)
    }
}

/// Width of data lines and error bars in pixels.
pub const LINE_WIDTH: u32 = 2;
/// Marker size (half-width) in pixels.
pub const MARKER_SIZE: i32 = 5;
/// Half-width of an error bar's caps in pixels.
pub const CAP: i32 = 5;

/// Draws the path `pts` (pixels of `area`) with the look's colour and dash pattern.
pub fn line<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pts: &[(i32, i32)],
    look: &Look,
) -> anyhow::Result<()> {
    if pts.len() < 2 {
        return Ok(());
    }
    let style = look.rgb().stroke_width(LINE_WIDTH);
    let pattern = look.dash.pattern();
    if pattern.is_empty() {
        return pe(area.draw(&PathElement::new(pts.to_vec(), style)));
    }
    for piece in dashes(pts, pattern) {
        pe(area.draw(&PathElement::new(piece, style)))?;
    }
    Ok(())
}

/// The dashes of a path: the on-pieces of `pattern` laid out along its length, each with the
/// path's vertices that fall inside it.
fn dashes(pts: &[(i32, i32)], pattern: &[f64]) -> Vec<Vec<(i32, i32)>> {
    let f = |p: (i32, i32)| (p.0 as f64, p.1 as f64);
    let r = |p: (f64, f64)| (p.0.round() as i32, p.1.round() as i32);
    let mut out = Vec::new();
    let (mut k, mut left) = (0usize, pattern[0]);
    let mut cur: Vec<(i32, i32)> = vec![pts[0]];
    for w in pts.windows(2) {
        let (mut a, b) = (f(w[0]), f(w[1]));
        let mut d = (b.0 - a.0).hypot(b.1 - a.1);
        while d > 0.0 {
            let on = k % 2 == 0;
            if left >= d {
                left -= d;
                if on {
                    cur.push(r(b));
                }
                break;
            }
            let t = left / d;
            let m = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
            if on {
                cur.push(r(m));
                out.push(std::mem::take(&mut cur));
            } else {
                cur = vec![r(m)];
            }
            d -= left;
            a = m;
            k += 1;
            left = pattern[k % pattern.len()];
        }
    }
    if k % 2 == 0 && cur.len() > 1 {
        out.push(cur);
    }
    out.retain(|p| p.first() != p.last() || p.len() > 2);
    out
}

/// The corners of a marker of half-width `s` around the origin (none for a circle).
fn corners(m: Marker, s: i32) -> Vec<(i32, i32)> {
    let t = s / 3 + 1;
    match m {
        Marker::Circle => Vec::new(),
        Marker::Square => vec![
            (-s + 1, -s + 1),
            (s - 1, -s + 1),
            (s - 1, s - 1),
            (-s + 1, s - 1),
        ],
        Marker::TriangleUp => vec![(0, -s - 1), (s + 1, s), (-s - 1, s)],
        Marker::TriangleDown => vec![(0, s + 1), (s + 1, -s), (-s - 1, -s)],
        Marker::Diamond => vec![(0, -s - 1), (s + 1, 0), (0, s + 1), (-s - 1, 0)],
        Marker::Plus => vec![
            (-t, -s),
            (t, -s),
            (t, -t),
            (s, -t),
            (s, t),
            (t, t),
            (t, s),
            (-t, s),
            (-t, t),
            (-s, t),
            (-s, -t),
            (-t, -t),
        ],
    }
}

/// Draws the look's marker, filled, at `at` (pixels of `area`).
pub fn marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    at: (i32, i32),
    look: &Look,
) -> anyhow::Result<()> {
    let Some(m) = look.marker else {
        return Ok(());
    };
    let fill = look.rgb().filled();
    if m == Marker::Circle {
        return pe(area.draw(&Circle::new(at, MARKER_SIZE, fill)));
    }
    let pts: Vec<(i32, i32)> = corners(m, MARKER_SIZE)
        .into_iter()
        .map(|(x, y)| (at.0 + x, at.1 + y))
        .collect();
    pe(area.draw(&Polygon::new(pts, fill)))
}

/// Draws an error bar from `lo` to `hi` (pixel rows) at column `x`, with caps, as one path.
pub fn error_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    x: i32,
    lo: i32,
    hi: i32,
    look: &Look,
) -> anyhow::Result<()> {
    let path = vec![
        (x - CAP, hi),
        (x + CAP, hi),
        (x, hi),
        (x, lo),
        (x - CAP, lo),
        (x + CAP, lo),
    ];
    pe(area.draw(&PathElement::new(path, look.rgb().stroke_width(LINE_WIDTH))))
}

/// Draws a legend sample 30 px wide starting at `at`: the line in its pattern, with the
/// marker in the middle.
pub fn sample<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    at: (i32, i32),
    look: &Look,
    with_line: bool,
) -> anyhow::Result<()> {
    if with_line {
        line(area, &[at, (at.0 + 30, at.1)], look)?;
    }
    marker(area, (at.0 + 15, at.1), look)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every series of an `np` × `ns` chart has a look of its own, measured and theory, for
    /// every `np`, `ns` with `ns · ⌈np / 7⌉ ≤ 6` (the guarantee of the module doc); one past
    /// it (8 × 4) a look repeats, as the doc says.
    #[test]
    fn looks_do_not_repeat_within_the_documented_capacity() {
        let distinct = |np: usize, ns: usize| {
            let m: Vec<Look> = (0..np * ns)
                .map(|n| Look::grouped(n / ns, n % ns, ns))
                .collect();
            let t: Vec<Look> = m.iter().map(|l| l.theory()).collect();
            let unique = |v: &[Look]| v.iter().enumerate().all(|(i, a)| !v[..i].contains(a));
            unique(&m) && unique(&t)
        };
        for ns in 1..=6 {
            for np in 1..=42usize {
                if ns * np.div_ceil(PALETTE.len()) <= MARKERS.len() {
                    assert!(distinct(np, ns), "{np} x {ns}");
                }
            }
        }
        assert!(!distinct(8, 4));
    }

    /// Dashes follow the pattern along the path, across its vertices.
    #[test]
    fn dashes_follow_the_pattern() {
        let d = dashes(&[(0, 0), (10, 0), (30, 0)], &[9.0, 5.0]);
        assert_eq!(d[0], vec![(0, 0), (9, 0)]);
        assert_eq!(d[1], vec![(14, 0), (23, 0)]);
        assert_eq!(d[2], vec![(28, 0), (30, 0)]);
        let d = dashes(&[(0, 0), (5, 0), (5, 10)], &[9.0, 5.0]);
        assert_eq!(d[0], vec![(0, 0), (5, 0), (5, 4)]);
    }
}
