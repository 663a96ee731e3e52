//! Pictures of a 2-joint map in the style of the paper's Figures 4 and 8: zero-disturbance
//! lines coloured by σmax over a pale tint of the σmax field, paths overlaid with their start
//! I and goal F, a legend and a colour bar with units. Axes are joint angles in degrees
//! (prismatic joints in metres). PNG and SVG from the same drawing code.

use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::{ReverseCoordTranslate, Shift};
use plotters::prelude::*;

use edm_lines::ZeroLine;
use edm_map::Field2;

use crate::colormap::{sigma_color, tint};
use crate::error::RenderError;

/// Registers the embedded DejaVu Sans as plotters' "sans-serif" (no system fontconfig).
pub fn ensure_fonts() -> Result<(), RenderError> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
            .map_err(|_| "DejaVu Sans (regular) was rejected".to_owned())?;
        plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold())
            .map_err(|_| "DejaVu Sans (bold) was rejected".to_owned())?;
        Ok(())
    })
    .clone()
    .map_err(RenderError::Font)
}

/// How an axis is labelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AxisUnit {
    /// Rotational joint: values in rad, drawn in degrees.
    Degrees,
    /// Prismatic joint: metres.
    Metres,
}

impl AxisUnit {
    fn scale(self) -> f64 {
        match self {
            AxisUnit::Degrees => 180.0 / std::f64::consts::PI,
            AxisUnit::Metres => 1.0,
        }
    }
    fn suffix(self) -> &'static str {
        match self {
            AxisUnit::Degrees => "deg",
            AxisUnit::Metres => "m",
        }
    }
}

/// A joint path drawn over the map, in map coordinates (rad or m).
#[derive(Debug, Clone, PartialEq)]
pub struct PathOverlay {
    pub name: String,
    pub points: Vec<[f64; 2]>,
}

/// A labelled point (start I, goal F, …), map coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    pub label: String,
    pub at: [f64; 2],
}

/// Everything one picture shows.
#[derive(Debug, Clone, Copy)]
pub struct MapPicture<'a> {
    pub field: &'a Field2,
    pub lines: &'a [ZeroLine],
    pub paths: &'a [PathOverlay],
    pub markers: &'a [Marker],
    pub title: &'a str,
    pub axis_names: [&'a str; 2],
    pub axis_units: [AxisUnit; 2],
    /// The σmax range the colours span (values outside are clamped); see [`color_scale`].
    pub scale: (f64, f64),
}

/// The colour range of a field: from its 5th percentile to its maximum, so that the hot
/// spots keep their detail even where a few singular points are very cool (the colour bar
/// marks the clamped end).
pub fn color_scale(field: &Field2) -> (f64, f64) {
    let mut v: Vec<f64> = field
        .sigma_max
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .collect();
    if v.is_empty() {
        return (0.0, 1.0);
    }
    v.sort_by(f64::total_cmp);
    let p5 = v[(v.len() - 1) * 5 / 100];
    let hi = v[v.len() - 1];
    if hi > p5 { (p5, hi) } else { (v[0], hi) }
}

/// Colours of overlaid paths, in order (distinct from the σmax scale).
pub const PATH_COLORS: [RGBColor; 6] = [
    RGBColor(0, 90, 255),
    RGBColor(0, 170, 60),
    RGBColor(0, 200, 220),
    RGBColor(120, 120, 120),
    RGBColor(255, 0, 200),
    RGBColor(0, 0, 0),
];

/// Writes the picture as PNG (`size` in pixels).
pub fn write_png(pic: &MapPicture<'_>, path: &Path, size: (u32, u32)) -> Result<(), RenderError> {
    ensure_fonts()?;
    let root = BitMapBackend::new(path, size).into_drawing_area();
    draw(&root, pic, Raster::Pixels)?;
    root.present().map_err(RenderError::plot)
}

/// Writes the picture as SVG (the field tint as at most 96×96 cells, to keep files small).
pub fn write_svg(pic: &MapPicture<'_>, path: &Path, size: (u32, u32)) -> Result<(), RenderError> {
    ensure_fonts()?;
    let root = SVGBackend::new(path, size).into_drawing_area();
    draw(&root, pic, Raster::Cells(96))?;
    root.present().map_err(RenderError::plot)
}

/// Renders the PNG into memory (RGB bytes), e.g. for benchmarks.
pub fn render_rgb(pic: &MapPicture<'_>, size: (u32, u32)) -> Result<Vec<u8>, RenderError> {
    ensure_fonts()?;
    let mut buf = vec![0u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        draw(&root, pic, Raster::Pixels)?;
        root.present().map_err(RenderError::plot)?;
    }
    Ok(buf)
}

#[derive(Debug, Clone, Copy)]
enum Raster {
    Pixels,
    Cells(usize),
}

/// How pale the σmax tint behind the lines is (0 = full colour, 1 = white).
const TINT: f64 = 0.80;

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    pic: &MapPicture<'_>,
    raster: Raster,
) -> Result<(), RenderError> {
    root.fill(&WHITE).map_err(RenderError::plot)?;
    let (w, _h) = root.dim_in_pixel();
    let bar_width = (w as f64 * 0.16).round() as u32;
    let (main, bar) = root.split_horizontally(w - bar_width);
    let field = pic.field;
    let (lo, hi) = pic.scale;
    let sx = pic.axis_units[0].scale();
    let sy = pic.axis_units[1].scale();
    let xr = (field.x[0] * sx)..(field.x[field.nx() - 1] * sx);
    let yr = (field.y[0] * sy)..(field.y[field.ny() - 1] * sy);

    let mut chart = ChartBuilder::on(&main)
        .caption(pic.title, ("sans-serif", 22).into_font())
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(xr.clone(), yr.clone())
        .map_err(RenderError::plot)?;

    // The pale σmax tint.
    match raster {
        Raster::Pixels => {
            let area = chart.plotting_area();
            let (px, py) = area.get_pixel_range();
            let spec = area.as_coord_spec().clone();
            for y in py.clone() {
                for x in px.clone() {
                    if let Some((vx, vy)) = spec.reverse_translate((x, y)) {
                        let s = field.sigma_at([vx / sx, vy / sy]);
                        let c = tint(sigma_color(s, lo, hi), TINT);
                        root.draw_pixel((x, y), &c).map_err(RenderError::plot)?;
                    }
                }
            }
        }
        Raster::Cells(n) => {
            let n = n.max(2);
            let (x0, x1) = (xr.start, xr.end);
            let (y0, y1) = (yr.start, yr.end);
            let cells = (0..n)
                .flat_map(|j| (0..n).map(move |i| (i, j)))
                .map(|(i, j)| {
                    let ax = x0 + (x1 - x0) * i as f64 / n as f64;
                    let bx = x0 + (x1 - x0) * (i + 1) as f64 / n as f64;
                    let ay = y0 + (y1 - y0) * j as f64 / n as f64;
                    let by = y0 + (y1 - y0) * (j + 1) as f64 / n as f64;
                    let s = field.sigma_at([0.5 * (ax + bx) / sx, 0.5 * (ay + by) / sy]);
                    Rectangle::new(
                        [(ax, ay), (bx, by)],
                        tint(sigma_color(s, lo, hi), TINT).filled(),
                    )
                });
            chart.draw_series(cells).map_err(RenderError::plot)?;
        }
    }

    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(format!(
            "{} ({})",
            pic.axis_names[0],
            pic.axis_units[0].suffix()
        ))
        .y_desc(format!(
            "{} ({})",
            pic.axis_names[1],
            pic.axis_units[1].suffix()
        ))
        .axis_desc_style(("sans-serif", 18))
        .label_style(("sans-serif", 14))
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0}"))
        .draw()
        .map_err(RenderError::plot)?;

    // Zero-disturbance lines, each segment coloured by σmax.
    let line_style = |s: f64| ShapeStyle {
        color: sigma_color(s, lo, hi).to_rgba(),
        filled: false,
        stroke_width: 2,
    };
    for line in pic.lines {
        let segs = line
            .points
            .windows(2)
            .zip(line.sigma_max.windows(2))
            .map(|(p, s)| {
                PathElement::new(
                    vec![(p[0][0] * sx, p[0][1] * sy), (p[1][0] * sx, p[1][1] * sy)],
                    line_style(0.5 * (s[0] + s[1])),
                )
            });
        chart.draw_series(segs).map_err(RenderError::plot)?;
    }
    // A legend entry for the lines (an empty series carrying the label).
    chart
        .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
        .map_err(RenderError::plot)?
        .label("zero-disturbance lines (colour: σmax)")
        .legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 22, y)], line_style(0.5 * (lo + hi)))
        });

    for (k, path) in pic.paths.iter().enumerate() {
        let color = PATH_COLORS[k % PATH_COLORS.len()];
        let style = ShapeStyle {
            color: color.to_rgba(),
            filled: false,
            stroke_width: 4,
        };
        let pts: Vec<(f64, f64)> = path.points.iter().map(|p| (p[0] * sx, p[1] * sy)).collect();
        chart
            .draw_series(std::iter::once(PathElement::new(pts, style)))
            .map_err(RenderError::plot)?
            .label(path.name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], style));
    }

    let marker_font = ("sans-serif", 22).into_font().style(FontStyle::Bold);
    for m in pic.markers {
        let at = (m.at[0] * sx, m.at[1] * sy);
        let elem = EmptyElement::at(at)
            + Circle::new((0, 0), 7, BLACK.filled())
            + Circle::new((0, 0), 7, ShapeStyle::from(WHITE).stroke_width(2))
            + Text::new(
                m.label.clone(),
                (10, -24),
                marker_font.clone().color(&BLACK),
            );
        chart
            .draw_series(std::iter::once(elem))
            .map_err(RenderError::plot)?;
    }

    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.88))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(RenderError::plot)?;

    draw_colour_bar(&bar, lo, hi)
}

/// The σmax colour bar with its units.
fn draw_colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    lo: f64,
    hi: f64,
) -> Result<(), RenderError> {
    let (lo_v, hi_v) = if hi > lo {
        (lo, hi)
    } else {
        (lo - 0.5, lo + 0.5)
    };
    let mut bar = ChartBuilder::on(area)
        .margin_top(48)
        .margin_bottom(60)
        .margin_right(8)
        .y_label_area_size(90)
        .build_cartesian_2d(0.0..1.0, lo_v..hi_v)
        .map_err(RenderError::plot)?;
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc("σmax (rad of spacecraft rotation / rad of joint motion)")
        .axis_desc_style(("sans-serif", 16))
        .label_style(("sans-serif", 14))
        .y_label_formatter(&|v| {
            if *v <= lo + 1e-12 * (hi - lo).abs() {
                format!("≤{v:.3}")
            } else {
                format!("{v:.3}")
            }
        })
        .draw()
        .map_err(RenderError::plot)?;
    let n = 160;
    bar.draw_series((0..n).map(|k| {
        let a = lo_v + (hi_v - lo_v) * k as f64 / n as f64;
        let b = lo_v + (hi_v - lo_v) * (k + 1) as f64 / n as f64;
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            sigma_color(0.5 * (a + b), lo, hi).filled(),
        )
    }))
    .map_err(RenderError::plot)?;
    Ok(())
}
