//! One time-series chart, drawn the same way as PNG and SVG (plotters, the embedded DejaVu
//! font of edm-map-render).

use std::path::Path;

use anyhow::{Context, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Colours of the curves, in order (wheels, axes).
pub const CURVES: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
];

/// A curve: name, colour, (t s, value) points.
#[derive(Debug, Clone)]
pub struct Curve {
    pub name: String,
    pub color: RGBColor,
    pub points: Vec<(f64, f64)>,
    /// Drawn as steps (a value holds until the next point), e.g. severities and counters.
    pub steps: bool,
}

/// A horizontal band behind the curves: (from, to, colour, label).
#[derive(Debug, Clone)]
pub struct Band {
    pub from: f64,
    pub to: f64,
    pub color: RGBColor,
    pub label: String,
}

/// What one chart shows.
#[derive(Debug, Clone, Default)]
pub struct Chart {
    pub title: String,
    pub y_label: String,
    pub curves: Vec<Curve>,
    /// Dashed horizontal lines: (label, value), e.g. a limit and its negative.
    pub limits: Vec<(String, f64)>,
    pub bands: Vec<Band>,
}

fn draw_err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("drawing: {e:?}")
}

impl Chart {
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let pts = self.curves.iter().flat_map(|c| c.points.iter());
        let (mut t0, mut t1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(t, y) in pts {
            if t.is_finite() && y.is_finite() {
                t0 = t0.min(t);
                t1 = t1.max(t);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
        for (_, v) in &self.limits {
            y0 = y0.min(*v);
            y1 = y1.max(*v);
        }
        for b in &self.bands {
            y0 = y0.min(b.from);
            y1 = y1.max(b.to);
        }
        if !t0.is_finite() {
            (t0, t1) = (0.0, 1.0);
        }
        if t1 <= t0 {
            t1 = t0 + 1.0;
        }
        if !y0.is_finite() {
            (y0, y1) = (0.0, 1.0);
        }
        let pad = ((y1 - y0) * 0.08)
            .max(y1.abs().max(y0.abs()) * 1e-9)
            .max(1e-12);
        ((t0, t1), (y0 - pad, y1 + pad))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(draw_err)?;
        let ((t0, t1), (y0, y1)) = self.ranges();
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 22).into_font())
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(86)
            .build_cartesian_2d(t0..t1, y0..y1)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc("time since the first message (s)")
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 14))
            .y_label_formatter(&|v| crate::experiments_cmd::plots::sig3(*v))
            .draw()
            .map_err(draw_err)?;
        for b in &self.bands {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(t0, b.from), (t1, b.to)],
                    b.color.mix(0.25).filled(),
                )))
                .map_err(draw_err)?
                .label(b.label.clone())
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 16, y + 5)], b.color.mix(0.25).filled())
                });
        }
        for (label, v) in &self.limits {
            let v = *v;
            let series = chart
                .draw_series(DashedLineSeries::new(
                    [(t0, v), (t1, v)],
                    6,
                    4,
                    BLACK.mix(0.6).stroke_width(1),
                ))
                .map_err(draw_err)?;
            // An unlabelled line (the negative of a limit) gets no legend entry.
            if !label.is_empty() {
                series
                    .label(label.clone())
                    .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], BLACK.mix(0.6)));
            }
        }
        for c in &self.curves {
            let color = c.color;
            let points: Vec<(f64, f64)> = if c.steps {
                let mut out = Vec::with_capacity(c.points.len() * 2);
                for (i, &(t, y)) in c.points.iter().enumerate() {
                    if i > 0 {
                        out.push((t, c.points[i - 1].1));
                    }
                    out.push((t, y));
                }
                out
            } else {
                c.points.clone()
            };
            chart
                .draw_series(LineSeries::new(points, color.stroke_width(2)))
                .map_err(draw_err)?
                .label(c.name.clone())
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 16, y)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(draw_err)?;
        root.present().map_err(draw_err)?;
        Ok(())
    }

    /// Writes `<dir>/<stem>.png` and `<dir>/<stem>.svg`.
    pub fn write(&self, dir: &Path, stem: &str) -> anyhow::Result<()> {
        edm_map_render::render::ensure_fonts()?;
        let size = (1000, 520);
        let png = dir.join(format!("{stem}.png"));
        self.draw(&BitMapBackend::new(&png, size).into_drawing_area())
            .with_context(|| format!("writing {}", png.display()))?;
        let svg = dir.join(format!("{stem}.svg"));
        self.draw(&SVGBackend::new(&svg, size).into_drawing_area())
            .with_context(|| format!("writing {}", svg.display()))?;
        Ok(())
    }
}
