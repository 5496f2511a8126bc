//! x–y charts: series of points with optional error bars (± one standard error), each with
//! its [`Look`] (colour, marker, dash pattern: the one style of [`super::style`]); linear or
//! log–log axes; the legend in a column to the right of the plot area, out of the data. A
//! [`Panels`] figure sets charts side by side (small multiples), each with its own legend.

use super::style::{self, Look};
use super::{font, pe, Figure};
use plotters::chart::ChartContext;
use plotters::coord::Shift;
use plotters::prelude::*;

/// One series of a chart.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text (empty: no legend entry).
    pub label: String,
    /// `(x, y, error of y)`; points with a non-finite coordinate are left out.
    pub points: Vec<(f64, f64, Option<f64>)>,
    /// Colour, marker and dash pattern.
    pub look: Look,
    /// Markers at the points (the look's marker).
    pub markers: bool,
    /// Line between the points.
    pub line: bool,
}

impl Series {
    /// A measured series: a solid line, the look's markers at the points, error bars.
    pub fn measured(
        label: impl Into<String>,
        look: impl Into<Look>,
        points: Vec<(f64, f64, Option<f64>)>,
    ) -> Self {
        Self {
            label: label.into(),
            points,
            look: look.into(),
            markers: true,
            line: true,
        }
    }

    /// A curve (a theory, a fit): the theory look of `look` (same colour, dashed, no
    /// markers).
    pub fn curve(label: impl Into<String>, look: impl Into<Look>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points: points.into_iter().map(|(x, y)| (x, y, None)).collect(),
            look: look.into().theory(),
            markers: false,
            line: true,
        }
    }

    /// A solid curve without markers (a theory drawn on its own).
    pub fn solid_curve(
        label: impl Into<String>,
        look: impl Into<Look>,
        points: Vec<(f64, f64)>,
    ) -> Self {
        let mut s = Self::curve(label, look, points);
        s.look.dash = style::Dash::Solid;
        s
    }

    /// The look as drawn (no marker when markers are off).
    pub fn drawn_look(&self) -> Look {
        let mut l = self.look;
        if !self.markers {
            l.marker = None;
        }
        l
    }
}

/// An x–y chart.
#[derive(Debug, Clone)]
pub struct Chart {
    /// Title above the plot.
    pub title: String,
    /// Axis labels, with units.
    pub x_label: String,
    /// Axis labels, with units.
    pub y_label: String,
    /// The series.
    pub series: Vec<Series>,
    /// Log–log axes.
    pub log: bool,
    /// Horizontal line at y = 0.
    pub zero_line: bool,
    /// Size in pixels of the chart without its legend (the legend's column is added on the
    /// right).
    pub size: (u32, u32),
}

/// Legend geometry: a line per entry, the sample's width, the space around.
const LEGEND_LINE: i32 = 21;
const LEGEND_SAMPLE: i32 = 30;
const LEGEND_PAD: i32 = 10;
/// A generous width per legend character at 14 px (DejaVu Sans averages under 7).
const LEGEND_CHAR: u32 = 7;

impl Chart {
    /// A linear chart of the usual size.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            log: false,
            zero_line: false,
            size: (960, 640),
        }
    }

    /// The legend's entries.
    fn entries(&self) -> Vec<&Series> {
        self.series.iter().filter(|s| !s.label.is_empty()).collect()
    }

    /// Entries per legend column at the chart's height.
    fn per_column(&self) -> usize {
        ((self.size.1 as i32 - 80) / LEGEND_LINE).max(1) as usize
    }

    /// The legend column's width in pixels (0 without entries).
    pub fn legend_width(&self) -> u32 {
        let e = self.entries();
        if e.is_empty() {
            return 0;
        }
        let chars = e.iter().map(|s| s.label.chars().count()).max().unwrap_or(0) as u32;
        let cols = e.len().div_ceil(self.per_column()) as u32;
        cols * (chars * LEGEND_CHAR + (LEGEND_SAMPLE + 3 * LEGEND_PAD) as u32) + LEGEND_PAD as u32
    }

    /// The plotted points of a series: `(x, y, y_lo, y_hi)`, finite ones only (and positive
    /// ones on log axes, where an error bar reaching below zero is cut at y/1000).
    fn plotted(&self, s: &Series) -> Vec<(f64, f64, f64, f64)> {
        s.points
            .iter()
            .filter(|(x, y, _)| {
                x.is_finite() && y.is_finite() && (!self.log || (*x > 0.0 && *y > 0.0))
            })
            .map(|&(x, y, e)| {
                let e = e.filter(|e| e.is_finite() && *e >= 0.0).unwrap_or(0.0);
                let lo = if self.log {
                    (y - e).max(y * 1e-3)
                } else {
                    y - e
                };
                (x, y, lo, y + e)
            })
            .collect()
    }

    /// The ranges that hold every point and error bar, with a margin (multiplicative on log
    /// axes).
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for s in &self.series {
            for (x, _, lo, hi) in self.plotted(s) {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(lo);
                y1 = y1.max(hi);
            }
        }
        if self.zero_line && !self.log {
            y0 = y0.min(0.0);
            y1 = y1.max(0.0);
        }
        if x0 > x1 {
            return if self.log {
                ((1.0, 10.0), (1.0, 10.0))
            } else {
                ((0.0, 1.0), (0.0, 1.0))
            };
        }
        if self.log {
            return ((x0 / 1.1, x1 * 1.1), (y0 / 1.25, y1 * 1.25));
        }
        let pad = |a: f64, b: f64, f: f64| {
            let w = if b > a { b - a } else { a.abs().max(1.0) };
            (a - f * w, b + f * w)
        };
        (pad(x0, x1, 0.03), pad(y0, y1, 0.06))
    }

    /// Draws the series on a chart of either kind of axes, in pixels: lines first, then the
    /// error bars, then the markers on top.
    fn series_on<'a, DB: DrawingBackend + 'a, X, Y>(
        &self,
        chart: &ChartContext<'a, DB, Cartesian2d<X, Y>>,
    ) -> anyhow::Result<()>
    where
        X: Ranged<ValueType = f64>,
        Y: Ranged<ValueType = f64>,
    {
        let area = chart.plotting_area().strip_coord_spec();
        let base = area.get_base_pixel();
        let px = |x: f64, y: f64| {
            let (a, b) = chart.backend_coord(&(x, y));
            (a - base.0, b - base.1)
        };
        type Drawn = (Look, Vec<(f64, f64, f64, f64)>);
        let drawn: Vec<Drawn> = self
            .series
            .iter()
            .map(|s| (s.drawn_look(), self.plotted(s)))
            .collect();
        for (s, (look, pts)) in self.series.iter().zip(&drawn) {
            if s.line {
                let line: Vec<(i32, i32)> = pts.iter().map(|p| px(p.0, p.1)).collect();
                style::line(&area, &line, look)?;
            }
        }
        for (look, pts) in &drawn {
            for &(x, _, lo, hi) in pts.iter().filter(|p| p.3 > p.2) {
                let (xp, lp) = px(x, lo);
                let (_, hp) = px(x, hi);
                style::error_bar(&area, xp, lp, hp, look)?;
            }
        }
        for (look, pts) in &drawn {
            for &(x, y, _, _) in pts {
                style::marker(&area, px(x, y), look)?;
            }
        }
        Ok(())
    }

    /// Draws the legend's entries in columns on `area` (the column right of the plot).
    fn legend<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        top: i32,
    ) -> anyhow::Result<()> {
        let e = self.entries();
        if e.is_empty() {
            return Ok(());
        }
        let per = self.per_column();
        let cols = e.len().div_ceil(per);
        let col_w = (self.legend_width() as i32 - LEGEND_PAD) / cols as i32;
        let rows = e.len().min(per) as i32;
        let (w, _) = area.dim_in_pixel();
        pe(area.draw(&Rectangle::new(
            [
                (0, top),
                (w as i32 - LEGEND_PAD, top + rows * LEGEND_LINE + LEGEND_PAD),
            ],
            RGBColor(180, 180, 180).stroke_width(1),
        )))?;
        for (n, s) in e.iter().enumerate() {
            let (c, r) = ((n / per) as i32, (n % per) as i32);
            let x = LEGEND_PAD + c * col_w;
            let y = top + LEGEND_PAD / 2 + LEGEND_LINE / 2 + r * LEGEND_LINE;
            style::sample(area, (x, y), &s.drawn_look(), s.line)?;
            pe(area.draw(&Text::new(
                s.label.clone(),
                (x + LEGEND_SAMPLE + LEGEND_PAD, y - 8),
                font(14),
            )))?;
        }
        Ok(())
    }
}

/// Charts side by side (small multiples): a title over a grid of panels, each a [`Chart`] with
/// its own axes and legend, all of the same size.
#[derive(Debug, Clone)]
pub struct Panels {
    /// Title above the panels.
    pub title: String,
    /// The panels, row by row.
    pub charts: Vec<Chart>,
    /// Panels per row.
    pub cols: usize,
}

impl Figure for Panels {
    fn size(&self) -> (u32, u32) {
        let cols = self.cols.clamp(1, self.charts.len().max(1));
        let rows = self.charts.len().div_ceil(cols).max(1);
        let (w, h) = self
            .charts
            .iter()
            .map(|c| c.size())
            .fold((0, 0), |a, b| (a.0.max(b.0), a.1.max(b.1)));
        (w * cols as u32, h * rows as u32 + 40)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        let cols = self.cols.clamp(1, self.charts.len().max(1));
        let rows = self.charts.len().div_ceil(cols).max(1);
        let inner = pe(root.titled(&self.title, font(22)))?;
        for (c, area) in self.charts.iter().zip(inner.split_evenly((rows, cols))) {
            c.draw(&area)?;
        }
        Ok(())
    }
}

/// A tick label: at most three decimals, the exponent form for very large or small values,
/// and 0 for a value that is zero up to rounding (`span`: the axis length).
fn tick(v: f64, span: f64) -> String {
    let a = v.abs();
    if a <= 1e-9 * span.abs() {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else {
        format!("{}", (v * 1000.0).round() / 1000.0)
    }
}

impl Figure for Chart {
    fn size(&self) -> (u32, u32) {
        (self.size.0 + self.legend_width(), self.size.1)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        let ((x0, x1), (y0, y1)) = self.ranges();
        let (w, _) = root.dim_in_pixel();
        let lw = self.legend_width().min(w / 2);
        let (plot, legend) = root.split_horizontally(w - lw);
        let mut builder = ChartBuilder::on(&plot);
        builder
            .caption(&self.title, font(20))
            .margin(14)
            .x_label_area_size(52)
            .y_label_area_size(78);
        let (xs, ys) = (x1 - x0, y1 - y0);
        let xf = move |v: &f64| tick(*v, xs);
        let yf = move |v: &f64| tick(*v, ys);
        // The same mesh on either kind of axes (their chart types differ).
        macro_rules! mesh {
            ($chart:expr) => {
                pe($chart
                    .configure_mesh()
                    .x_desc(&self.x_label)
                    .y_desc(&self.y_label)
                    .axis_desc_style(font(18))
                    .label_style(font(15))
                    .x_label_formatter(&xf)
                    .y_label_formatter(&yf)
                    .light_line_style(RGBColor(235, 235, 235))
                    .draw())?
            };
        }
        // The legend's top at the plot area's.
        macro_rules! top {
            ($chart:expr) => {
                $chart.plotting_area().get_base_pixel().1 - root.get_base_pixel().1
            };
        }
        if self.log {
            let mut chart =
                pe(builder.build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale()))?;
            mesh!(chart);
            self.series_on(&chart)?;
            return self.legend(&legend, top!(chart));
        }
        let mut chart = pe(builder.build_cartesian_2d(x0..x1, y0..y1))?;
        mesh!(chart);
        if self.zero_line && y0 < 0.0 && y1 > 0.0 {
            pe(chart.draw_series(LineSeries::new(
                [(x0, 0.0), (x1, 0.0)],
                RGBColor(120, 120, 120).stroke_width(1),
            )))?;
        }
        self.series_on(&chart)?;
        self.legend(&legend, top!(chart))
    }
}

/// A straight-line fit `y = c + β x` by weighted least squares (weights `1/σ²`): returns
/// `(β, error of β, c, χ²)`. The error is the formal one, scaled by √(χ²/(n − 2)) when that
/// exceeds 1 (the points scatter more than their errors say).
pub fn weighted_line_fit(points: &[(f64, f64, f64)]) -> Option<(f64, f64, f64, f64)> {
    let pts: Vec<&(f64, f64, f64)> = points
        .iter()
        .filter(|(x, y, s)| x.is_finite() && y.is_finite() && s.is_finite() && *s > 0.0)
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let w: Vec<f64> = pts.iter().map(|p| 1.0 / (p.2 * p.2)).collect();
    let sw: f64 = w.iter().sum();
    let xm = pts.iter().zip(&w).map(|(p, w)| w * p.0).sum::<f64>() / sw;
    let ym = pts.iter().zip(&w).map(|(p, w)| w * p.1).sum::<f64>() / sw;
    let sxx: f64 = pts
        .iter()
        .zip(&w)
        .map(|(p, w)| w * (p.0 - xm).powi(2))
        .sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = pts
        .iter()
        .zip(&w)
        .map(|(p, w)| w * (p.0 - xm) * (p.1 - ym))
        .sum();
    let beta = sxy / sxx;
    let c = ym - beta * xm;
    let chi2: f64 = pts
        .iter()
        .zip(&w)
        .map(|(p, w)| w * (p.1 - c - beta * p.0).powi(2))
        .sum();
    let scale = if pts.len() > 2 {
        (chi2 / (pts.len() - 2) as f64).sqrt().max(1.0)
    } else {
        1.0
    };
    Some((beta, scale / sxx.sqrt(), c, chi2))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points on a line with equal errors: the fit returns the line; the error of the slope is
    /// σ/√(Σ(x − x̄)²) when the points scatter as their errors say (here, not at all: the
    /// formal error).
    #[test]
    fn weighted_fit_recovers_a_line_and_its_error() {
        let pts: Vec<(f64, f64, f64)> = (0..5)
            .map(|i| (i as f64, 2.0 + 0.5 * i as f64, 0.1))
            .collect();
        let (b, e, c, chi2) = weighted_line_fit(&pts).unwrap();
        assert!((b - 0.5).abs() < 1e-12 && (c - 2.0).abs() < 1e-12 && chi2 < 1e-20);
        assert!((e - 0.1 / 10f64.sqrt()).abs() < 1e-12);
        // A point with a huge error does not pull the line.
        let mut p2 = pts.clone();
        p2.push((10.0, 100.0, 1e6));
        assert!((weighted_line_fit(&p2).unwrap().0 - 0.5).abs() < 1e-6);
        assert!(weighted_line_fit(&pts[..1]).is_none());
    }
}
