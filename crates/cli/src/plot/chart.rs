//! x–y charts: series of points with optional error bars (± one standard error), solid or
//! dashed, with markers or not; linear or log–log axes.

use super::{font, pe, Figure, PALETTE};
use plotters::chart::{ChartContext, SeriesAnno};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One series of a chart.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// `(x, y, error of y)`; points with a non-finite coordinate are left out.
    pub points: Vec<(f64, f64, Option<f64>)>,
    /// Dashed line (e.g. the theory) instead of solid.
    pub dashed: bool,
    /// Markers at the points.
    pub markers: bool,
    /// Line between the points.
    pub line: bool,
    /// Index into the palette.
    pub color: usize,
}

impl Series {
    /// A measured series: markers, error bars, a thin line.
    pub fn measured(
        label: impl Into<String>,
        color: usize,
        points: Vec<(f64, f64, Option<f64>)>,
    ) -> Self {
        Self {
            label: label.into(),
            points,
            dashed: false,
            markers: true,
            line: true,
            color,
        }
    }

    /// A curve: a dashed line without markers.
    pub fn curve(label: impl Into<String>, color: usize, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points: points.into_iter().map(|(x, y)| (x, y, None)).collect(),
            dashed: true,
            markers: false,
            line: true,
            color,
        }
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
    /// Size in pixels.
    pub size: (u32, u32),
}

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
        // Room above the data for the legend, a line per labelled series.
        let entries = self.series.iter().filter(|s| !s.label.is_empty()).count();
        let (ya, yb) = pad(y0, y1, 0.08);
        let top = if entries > 0 {
            0.05 * entries as f64 * (yb - ya)
        } else {
            0.0
        };
        (pad(x0, x1, 0.03), (ya, yb + top))
    }

    /// Draws the series and the legend on a chart of either kind of axes.
    fn series_on<'a, DB: DrawingBackend + 'a, X, Y>(
        &self,
        chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    ) -> anyhow::Result<()>
    where
        X: Ranged<ValueType = f64>,
        Y: Ranged<ValueType = f64>,
    {
        for s in &self.series {
            let color = PALETTE[s.color % PALETTE.len()];
            let pts = self.plotted(s);
            let line: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.1)).collect();
            let style = color.stroke_width(2);
            // One legend entry per series, on whatever it draws first.
            let legend = |anno: &mut SeriesAnno<'_, DB>| {
                if !s.label.is_empty() {
                    let len = if s.dashed { 8 } else { 20 };
                    anno.label(s.label.clone()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + len, y)], color.stroke_width(2))
                    });
                }
            };
            let mut labelled = false;
            if s.line && line.len() > 1 {
                let anno = if s.dashed {
                    pe(chart.draw_series(DashedLineSeries::new(line.clone(), 8, 5, style)))?
                } else {
                    pe(chart.draw_series(LineSeries::new(line.clone(), style)))?
                };
                legend(anno);
                labelled = true;
            }
            if s.markers {
                let anno = pe(chart.draw_series(
                    line.iter()
                        .map(|&(x, y)| Circle::new((x, y), 4, color.filled())),
                ))?;
                if !labelled {
                    legend(anno);
                }
                pe(
                    chart.draw_series(pts.iter().filter(|p| p.3 > p.2).map(|&(x, y, lo, hi)| {
                        ErrorBar::new_vertical(x, lo, y, hi, color.stroke_width(1), 8)
                    })),
                )?;
            }
        }
        if self.series.iter().any(|s| !s.label.is_empty()) {
            pe(chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(180, 180, 180))
                .label_font(font(14))
                .position(SeriesLabelPosition::UpperRight)
                .draw())?;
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
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        let ((x0, x1), (y0, y1)) = self.ranges();
        let mut builder = ChartBuilder::on(root);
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
        if self.log {
            let mut chart =
                pe(builder.build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale()))?;
            mesh!(chart);
            return self.series_on(&mut chart);
        }
        let mut chart = pe(builder.build_cartesian_2d(x0..x1, y0..y1))?;
        mesh!(chart);
        if self.zero_line && y0 < 0.0 && y1 > 0.0 {
            pe(chart.draw_series(LineSeries::new(
                [(x0, 0.0), (x1, 0.0)],
                RGBColor(120, 120, 120).stroke_width(1),
            )))?;
        }
        self.series_on(&mut chart)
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
