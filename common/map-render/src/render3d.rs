//! Views of a 3-joint map's zero-disturbance surface (paper Figures 11, 14, 15): the mesh
//! shaded and coloured by σmax, the point I and overlaid paths, from a few camera angles.
//! Axes in degrees (the joint names are written at the axis ends). PNG only.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use edm_map::SurfaceMesh;

use crate::colormap::sigma_color;
use crate::error::RenderError;
use crate::render::{PATH_COLORS, ensure_fonts};

/// A path over the 3-D map, map coordinates (rad).
#[derive(Debug, Clone, PartialEq)]
pub struct PathOverlay3 {
    pub name: String,
    pub points: Vec<[f64; 3]>,
}

/// A labelled point, map coordinates (rad).
#[derive(Debug, Clone, PartialEq)]
pub struct Marker3 {
    pub label: String,
    pub at: [f64; 3],
}

/// Everything one set of views shows.
#[derive(Debug, Clone, Copy)]
pub struct SurfacePicture<'a> {
    pub mesh: &'a SurfaceMesh,
    pub paths: &'a [PathOverlay3],
    pub markers: &'a [Marker3],
    pub title: &'a str,
    pub axis_names: [&'a str; 3],
    /// σmax colour range.
    pub scale: (f64, f64),
    /// Axis ranges (rad).
    pub ranges: [(f64, f64); 3],
}

/// Camera angles (name, yaw, pitch in rad) of the views written by [`write_views_png`].
pub const VIEWS: [(&str, f64, f64); 3] =
    [("front", 0.6, 0.35), ("side", 2.2, 0.35), ("top", 0.6, 1.2)];

/// Writes `<stem>_<view>.png` for every view in [`VIEWS`] into `dir`; returns the paths.
pub fn write_views_png(
    pic: &SurfacePicture<'_>,
    dir: &Path,
    stem: &str,
    size: (u32, u32),
) -> Result<Vec<PathBuf>, RenderError> {
    ensure_fonts()?;
    let mut out = Vec::new();
    for (name, yaw, pitch) in VIEWS {
        let path = dir.join(format!("{stem}_{name}.png"));
        {
            let root = BitMapBackend::new(&path, size).into_drawing_area();
            draw_view(&root, pic, yaw, pitch, name)?;
            root.present().map_err(RenderError::plot)?;
        }
        out.push(path);
    }
    Ok(out)
}

const DEG: f64 = 180.0 / std::f64::consts::PI;

fn draw_view<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    pic: &SurfacePicture<'_>,
    yaw: f64,
    pitch: f64,
    view: &str,
) -> Result<(), RenderError> {
    root.fill(&WHITE).map_err(RenderError::plot)?;
    let r = pic.ranges;
    let d = |i: usize| (r[i].0 * DEG)..(r[i].1 * DEG);
    let mut chart = ChartBuilder::on(root)
        .caption(format!("{} ({view} view)", pic.title), ("sans-serif", 22))
        .margin(16)
        .build_cartesian_3d(d(0), d(1), d(2))
        .map_err(RenderError::plot)?;
    chart.with_projection(|mut p| {
        p.yaw = yaw;
        p.pitch = pitch;
        p.scale = 0.82;
        p.into_matrix()
    });
    chart
        .configure_axes()
        .label_style(("sans-serif", 13))
        .x_formatter(&|v| format!("{v:.0}"))
        .y_formatter(&|v| format!("{v:.0}"))
        .z_formatter(&|v| format!("{v:.0}"))
        .max_light_lines(3)
        .draw()
        .map_err(RenderError::plot)?;

    let mesh = pic.mesh;
    let v = |i: u32| {
        let p = mesh.vertices[i as usize];
        (p[0] * DEG, p[1] * DEG, p[2] * DEG)
    };
    // Painter's algorithm: far triangles first.
    let spec = chart.as_coord_spec().clone();
    let mut order: Vec<(i32, usize)> = mesh
        .triangles
        .iter()
        .enumerate()
        .map(|(k, t)| {
            let c = [v(t[0]), v(t[1]), v(t[2])];
            let (x, y, z) = (
                (c[0].0 + c[1].0 + c[2].0) / 3.0,
                (c[0].1 + c[1].1 + c[2].1) / 3.0,
                (c[0].2 + c[1].2 + c[2].2) / 3.0,
            );
            (spec.projected_depth(&x, &y, &z), k)
        })
        .collect();
    order.sort_by_key(|&(depth, _)| std::cmp::Reverse(depth));
    // Light from the viewer's upper left, in degree coordinates (normalised per axis).
    let span = [r[0].1 - r[0].0, r[1].1 - r[1].0, r[2].1 - r[2].0].map(|s| s * DEG);
    let light = normalize([-0.4, 0.5, 0.77]);
    let (lo, hi) = pic.scale;
    let tris = order.into_iter().map(|(_, k)| {
        let t = mesh.triangles[k];
        let (a, b, c) = (v(t[0]), v(t[1]), v(t[2]));
        let e1 = [
            (b.0 - a.0) / span[0],
            (b.1 - a.1) / span[1],
            (b.2 - a.2) / span[2],
        ];
        let e2 = [
            (c.0 - a.0) / span[0],
            (c.1 - a.1) / span[1],
            (c.2 - a.2) / span[2],
        ];
        let n = normalize(cross(e1, e2));
        let shade = 0.55 + 0.45 * dot(n, light).abs();
        let s = (mesh.sigma_max[t[0] as usize]
            + mesh.sigma_max[t[1] as usize]
            + mesh.sigma_max[t[2] as usize])
            / 3.0;
        let col = sigma_color(s, lo, hi);
        let m = |x: u8| (x as f64 * shade).round() as u8;
        Polygon::new(
            vec![a, b, c],
            RGBColor(m(col.0), m(col.1), m(col.2)).filled(),
        )
    });
    chart.draw_series(tris).map_err(RenderError::plot)?;

    for (k, path) in pic.paths.iter().enumerate() {
        let color = PATH_COLORS[k % PATH_COLORS.len()];
        let style = ShapeStyle {
            color: color.to_rgba(),
            filled: false,
            stroke_width: 3,
        };
        let pts: Vec<(f64, f64, f64)> = path
            .points
            .iter()
            .map(|p| (p[0] * DEG, p[1] * DEG, p[2] * DEG))
            .collect();
        chart
            .draw_series(std::iter::once(PathElement::new(pts, style)))
            .map_err(RenderError::plot)?
            .label(path.name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], style));
    }
    let font = ("sans-serif", 22).into_font().style(FontStyle::Bold);
    for m in pic.markers {
        let at = (m.at[0] * DEG, m.at[1] * DEG, m.at[2] * DEG);
        let e = EmptyElement::at(at)
            + Circle::new((0, 0), 6, BLACK.filled())
            + Text::new(m.label.clone(), (8, -22), font.clone().color(&BLACK));
        chart
            .draw_series(std::iter::once(e))
            .map_err(RenderError::plot)?;
    }
    // Axis names at the far end of each axis.
    let label = ("sans-serif", 16).into_font().color(&BLACK);
    let (x1, y0, z0) = (r[0].1 * DEG, r[1].0 * DEG, r[2].0 * DEG);
    let names = [
        (format!("{} (deg)", pic.axis_names[0]), (x1, y0, z0)),
        (
            format!("{} (deg)", pic.axis_names[1]),
            (r[0].0 * DEG, r[1].1 * DEG, z0),
        ),
        (
            format!("{} (deg)", pic.axis_names[2]),
            (r[0].0 * DEG, y0, r[2].1 * DEG),
        ),
    ];
    chart
        .draw_series(
            names
                .into_iter()
                .map(|(s, p)| Text::new(s, p, label.clone())),
        )
        .map_err(RenderError::plot)?;
    if !pic.paths.is_empty() {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 15))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(RenderError::plot)?;
    }
    // σmax scale note (the colours are those of the 2-D maps' colour bar).
    root.draw(&Text::new(
        format!(
            "colour: σmax of Z2 over the three joints, {lo:.3} (orange) … {hi:.3} (dark red) rad/rad"
        ),
        (16, root.dim_in_pixel().1 as i32 - 26),
        ("sans-serif", 15).into_font(),
    ))
    .map_err(RenderError::plot)?;
    Ok(())
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn normalize(a: [f64; 3]) -> [f64; 3] {
    let n = dot(a, a).sqrt();
    if n > 0.0 {
        [a[0] / n, a[1] / n, a[2] / n]
    } else {
        a
    }
}
