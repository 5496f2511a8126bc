//! Spatial plots in the box's coordinates (unit d, x along the stream, y across it), with
//! square bins kept square: a field over its bins with a colour bar and optional velocity
//! arrows, or the grains of a snapshot; both with the obstacle's outline and, where given,
//! its points A, B, C, D.

use super::{font, pe, Figure};
use plotters::coord::Shift;
use plotters::prelude::*;

/// What is drawn on the map.
#[derive(Debug, Clone)]
pub enum Layer {
    /// Bins of `w × h` from the origin, `nx` per row, value per bin (`None`: no data, grey).
    Field {
        /// Bins along x.
        nx: usize,
        /// Bin width and height.
        w: f64,
        /// Bin height.
        h: f64,
        /// Values, row-major with y outer.
        values: Vec<Option<f64>>,
        /// Colour-bar label, with units.
        label: String,
        /// Arrows `(x, y, vx, vy)` drawn over the field.
        arrows: Vec<(f64, f64, f64, f64)>,
    },
    /// Grains `(x, y, speed)` of radius d/2, coloured by speed.
    Grains(Vec<(f64, f64, f64)>),
}

/// A spatial plot.
#[derive(Debug, Clone)]
pub struct Map {
    /// Title.
    pub title: String,
    /// The window `(x0, x1, y0, y1)` shown.
    pub window: (f64, f64, f64, f64),
    /// The layer.
    pub layer: Layer,
    /// The obstacle's outline (closed), if any.
    pub outline: Vec<(f64, f64)>,
    /// Labelled points (A, B, C, D).
    pub points: Vec<(String, f64, f64)>,
    /// Width of the plot area in pixels (the height follows from the window's aspect).
    pub width: u32,
}

const LEFT: u32 = 70;
const BOTTOM: u32 = 50;
const TOP: u32 = 46;
const RIGHT: u32 = 130;

impl Map {
    fn plot_height(&self) -> u32 {
        let (x0, x1, y0, y1) = self.window;
        ((self.width as f64) * (y1 - y0) / (x1 - x0))
            .round()
            .max(50.0) as u32
    }

    /// The colour range of the layer's values: all of a field's; for grains the 1st to 99th
    /// percentile of the speeds, so that a few fast grains do not wash out the rest.
    fn range(&self) -> (f64, f64) {
        let (lo, hi) = match &self.layer {
            Layer::Field { values, .. } => {
                let v = values.iter().flatten().copied();
                (
                    v.clone().fold(f64::INFINITY, f64::min),
                    v.fold(f64::NEG_INFINITY, f64::max),
                )
            }
            Layer::Grains(g) => {
                let mut v: Vec<f64> = g.iter().map(|p| p.2).filter(|x| x.is_finite()).collect();
                v.sort_by(f64::total_cmp);
                if v.is_empty() {
                    (f64::NAN, f64::NAN)
                } else {
                    let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
                    (at(0.01), at(0.99))
                }
            }
        };
        if !(lo.is_finite() && hi.is_finite()) {
            (0.0, 1.0)
        } else if hi > lo {
            (lo, hi)
        } else {
            (lo - 0.5, lo + 0.5)
        }
    }
}

fn color(v: f64, (lo, hi): (f64, f64)) -> RGBColor {
    let t = ((v - lo) / (hi - lo)).clamp(0.0, 1.0) as f32;
    ViridisRGB.get_color(t)
}

impl Figure for Map {
    fn size(&self) -> (u32, u32) {
        (LEFT + self.width + RIGHT, TOP + self.plot_height() + BOTTOM)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        let (x0, x1, y0, y1) = self.window;
        let (main, bar) = root.split_horizontally(LEFT + self.width + 20);
        let mut chart = pe(ChartBuilder::on(&main)
            .caption(&self.title, font(17))
            .margin_top(8)
            .margin_right(20)
            .x_label_area_size(BOTTOM)
            .y_label_area_size(LEFT)
            .build_cartesian_2d(x0..x1, y0..y1))?;
        pe(chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x [d] (stream along +x)")
            .y_desc("y [d]")
            .axis_desc_style(font(16))
            .label_style(font(14))
            .draw())?;
        let range = self.range();
        let inside = |x: f64, y: f64| x >= x0 && x <= x1 && y >= y0 && y <= y1;
        let label = match &self.layer {
            Layer::Field {
                nx,
                w,
                h,
                values,
                label,
                arrows,
            } => {
                let rects = values.iter().enumerate().filter_map(|(b, v)| {
                    let (ix, iy) = (b % nx, b / nx);
                    let (bx0, by0) = (ix as f64 * w, iy as f64 * h);
                    let (bx1, by1) = (bx0 + w, by0 + h);
                    if bx1 < x0 || bx0 > x1 || by1 < y0 || by0 > y1 {
                        return None;
                    }
                    let c = v.map_or(RGBColor(210, 210, 210), |v| color(v, range));
                    Some(Rectangle::new(
                        [(bx0.max(x0), by0.max(y0)), (bx1.min(x1), by1.min(y1))],
                        c.filled(),
                    ))
                });
                pe(chart.draw_series(rects))?;
                // Arrows scaled so that the longest is 1.8 bins of the arrow grid.
                let vmax = arrows.iter().map(|a| a.2.hypot(a.3)).fold(0.0f64, f64::max);
                if vmax > 0.0 {
                    let step = arrows
                        .windows(2)
                        .map(|p| (p[1].0 - p[0].0).abs())
                        .filter(|d| *d > 0.0)
                        .fold(f64::INFINITY, f64::min);
                    let step = if step.is_finite() {
                        step
                    } else {
                        (x1 - x0) / 30.0
                    };
                    let s = 0.9 * step / vmax;
                    let mut lines = Vec::new();
                    for &(x, y, vx, vy) in arrows.iter().filter(|a| inside(a.0, a.1)) {
                        let (ex, ey) = (x + s * vx, y + s * vy);
                        let (hx, hy) = (-0.3 * s * vx, -0.3 * s * vy);
                        let (c, sn) = (0.4f64.cos(), 0.4f64.sin());
                        lines.push(vec![(x, y), (ex, ey)]);
                        lines.push(vec![
                            (ex, ey),
                            (ex + c * hx - sn * hy, ey + sn * hx + c * hy),
                        ]);
                        lines.push(vec![
                            (ex, ey),
                            (ex + c * hx + sn * hy, ey - sn * hx + c * hy),
                        ]);
                    }
                    pe(chart.draw_series(
                        lines
                            .into_iter()
                            .map(|l| PathElement::new(l, WHITE.stroke_width(1))),
                    ))?;
                }
                label.clone()
            }
            Layer::Grains(g) => {
                // Radius d/2 in pixels.
                let r = (0.5 * self.width as f64 / (x1 - x0)).max(1.0) as i32;
                pe(chart.draw_series(
                    g.iter()
                        .filter(|p| inside(p.0, p.1))
                        .map(|&(x, y, v)| Circle::new((x, y), r, color(v, range).filled())),
                ))?;
                "[d per time unit]".to_string()
            }
        };
        if self.outline.len() > 1 {
            let mut o = self.outline.clone();
            o.push(o[0]);
            pe(chart.draw_series(LineSeries::new(o, BLACK.stroke_width(2))))?;
        }
        for (name, x, y) in &self.points {
            // The label beside its point, offset in pixels.
            let mark = EmptyElement::at((*x, *y))
                + Circle::new((0, 0), 5, RED.filled())
                + Text::new(name.clone(), (7, -20), font(18).color(&RED));
            pe(chart.draw_series([mark]))?;
        }
        // The colour bar, drawn in pixels: a strip of 100 shades and six labelled ticks.
        let (lo, hi) = range;
        let (bw, bh) = bar.dim_in_pixel();
        let (top, bottom) = (TOP as i32 + 8, bh as i32 - BOTTOM as i32);
        let (left, right) = (8i32, 28i32.min(bw as i32));
        let n = 100;
        for k in 0..n {
            let y_hi = bottom - (bottom - top) * (k + 1) / n;
            let y_lo = bottom - (bottom - top) * k / n;
            let v = lo + (hi - lo) * (k as f64 + 0.5) / n as f64;
            pe(bar.draw(&Rectangle::new(
                [(left, y_hi), (right, y_lo)],
                color(v, range).filled(),
            )))?;
        }
        pe(bar.draw(&Rectangle::new(
            [(left, top), (right, bottom)],
            BLACK.stroke_width(1),
        )))?;
        for k in 0..=5 {
            let y = bottom - (bottom - top) * k / 5;
            let v = lo + (hi - lo) * k as f64 / 5.0;
            pe(bar.draw(&PathElement::new(
                vec![(right, y), (right + 5, y)],
                BLACK.stroke_width(1),
            )))?;
            pe(bar.draw(&Text::new(
                format!("{:.3}", v),
                (right + 8, y - 7),
                font(13),
            )))?;
        }
        pe(bar.draw(&Text::new(label, (left, top - 30), font(13))))?;
        Ok(())
    }
}
