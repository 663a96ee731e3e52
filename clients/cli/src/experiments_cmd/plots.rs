//! The experiments' own pictures (the maps come from edm-map): grouped bars (Fig. 9), time
//! series (Fig. 16) and planar arm drawings in inertial space (Figs. 7a/b, 13), all PNG via
//! plotters with the embedded DejaVu font.

use std::path::Path;

use anyhow::{Context, anyhow};
use plotters::prelude::*;

/// Colours shared by the pictures (paths in the maps use `edm_map_render::render::PATH_COLORS`):
/// the fuel parts, and a second curve.
pub const SECOND_CURVE: RGBColor = RGBColor(0, 150, 50);
pub const ROTATIONAL: RGBColor = RGBColor(205, 30, 30);
pub const TRANSLATIONAL: RGBColor = RGBColor(90, 90, 90);

fn plot_err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("drawing: {e:?}")
}

/// A number with three significant digits, plain when it is readable so, else scientific.
pub fn sig3(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".to_owned()
    } else if (0.01..1000.0).contains(&a) {
        let decimals = (2 - a.log10().floor() as i32).max(0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{v:.2e}")
    }
}

/// One group of bars per category (path), one bar per series; under each group its name
/// and a note (e.g. the path's θ).
pub fn grouped_bars(
    path: &Path,
    title: &str,
    y_label: &str,
    categories: &[String],
    series: &[(&str, RGBColor, Vec<f64>)],
    group_notes: &[String],
) -> anyhow::Result<()> {
    edm_map_render::render::ensure_fonts()?;
    let root = BitMapBackend::new(path, (900, 580)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_err)?;
    let top = series
        .iter()
        .flat_map(|s| s.2.iter().copied())
        .fold(0.0, f64::max)
        .max(1e-300)
        * 1.3;
    let groups = categories.len();
    let per = series.len().max(1);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22).into_font())
        .margin(14)
        .x_label_area_size(62)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..groups as f64, 0.0..top)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_desc(y_label)
        .y_label_formatter(&|v| sig3(*v))
        .label_style(("sans-serif", 15))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(plot_err)?;
    let width = 0.7 / per as f64;
    for (si, (name, color, values)) in series.iter().enumerate() {
        let c = *color;
        chart
            .draw_series(values.iter().enumerate().map(|(g, &v)| {
                let x0 = g as f64 + 0.15 + si as f64 * width;
                Rectangle::new([(x0, 0.0), (x0 + width * 0.92, v)], c.filled())
            }))
            .map_err(plot_err)?
            .label(*name)
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], c.filled()));
        chart
            .draw_series(values.iter().enumerate().map(|(g, &v)| {
                let x = g as f64 + 0.15 + si as f64 * width;
                Text::new(
                    sig3(v),
                    (x + width * 0.1, v + top * 0.045),
                    ("sans-serif", 14).into_font(),
                )
            }))
            .map_err(plot_err)?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(plot_err)?;
    // Group names and notes under the axis, in pixels.
    for (g, cat) in categories.iter().enumerate() {
        let (px, py) = chart.backend_coord(&(g as f64 + 0.5, 0.0));
        let note = group_notes.get(g).map(String::as_str).unwrap_or("");
        let centred = |text: &str, dy: i32, size: u32| {
            let w = (text.chars().count() as i32 * size as i32) / 2;
            Text::new(
                text.to_owned(),
                (px - w / 2, py + dy),
                ("sans-serif", size).into_font(),
            )
        };
        root.draw(&centred(cat, 10, 17)).map_err(plot_err)?;
        root.draw(&centred(note, 32, 15)).map_err(plot_err)?;
    }
    root.present()
        .map_err(plot_err)
        .with_context(|| format!("writing {}", path.display()))
}

/// Curves `y(t)` on common axes.
pub fn time_series(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    lines: &[(&str, RGBColor, &[f64], &[f64])],
) -> anyhow::Result<()> {
    edm_map_render::render::ensure_fonts()?;
    let root = BitMapBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_err)?;
    let x_max = lines
        .iter()
        .flat_map(|l| l.2.iter().copied())
        .fold(0.0, f64::max);
    let y_max = lines
        .iter()
        .flat_map(|l| l.3.iter().copied())
        .fold(0.0, f64::max)
        .max(1e-300)
        * 1.1;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22).into_font())
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(90)
        .build_cartesian_2d(0.0..x_max, 0.0..y_max)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .y_label_formatter(&|v| sig3(*v))
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(plot_err)?;
    for (name, color, t, y) in lines {
        let c = *color;
        chart
            .draw_series(LineSeries::new(
                t.iter().copied().zip(y.iter().copied()),
                c.stroke_width(3),
            ))
            .map_err(plot_err)?
            .label(*name)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(3)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(plot_err)?;
    root.present()
        .map_err(plot_err)
        .with_context(|| format!("writing {}", path.display()))
}

/// A drawing of the system in the inertial plane.
#[derive(Debug, Clone)]
pub struct ArmPanel {
    pub title: String,
    /// The spacecraft outline at each drawn instant (closed polygons, m), faded with the arm.
    pub spacecraft: Vec<Vec<[f64; 2]>>,
    /// Arm polylines (joint 1 … end effector, m), drawn from pale (first) to solid (last).
    pub arms: Vec<Vec<[f64; 2]>>,
    pub arm_color: RGBColor,
    /// The end effector's trace (m).
    pub trace: Vec<[f64; 2]>,
    /// Labelled points (m).
    pub markers: Vec<(String, [f64; 2])>,
}

/// Panels side by side with equal, shared axes (m).
pub fn arm_panels(path: &Path, title: &str, panels: &[ArmPanel]) -> anyhow::Result<()> {
    edm_map_render::render::ensure_fonts()?;
    let (w, h) = (560 * panels.len().max(1) as u32, 600);
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_err)?;
    let root = root
        .titled(title, ("sans-serif", 22).into_font())
        .map_err(plot_err)?;
    // Shared square bounds.
    let pts = panels.iter().flat_map(|p| {
        p.spacecraft
            .iter()
            .flatten()
            .chain(p.arms.iter().flatten())
            .chain(p.trace.iter())
            .chain(p.markers.iter().map(|m| &m.1))
            .copied()
            .collect::<Vec<_>>()
    });
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in pts {
        for i in 0..2 {
            lo[i] = lo[i].min(p[i]);
            hi[i] = hi[i].max(p[i]);
        }
    }
    let span = (hi[0] - lo[0]).max(hi[1] - lo[1]) * 1.12 + 1e-9;
    let c = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
    let (xr, yr) = (
        (c[0] - span / 2.0)..(c[0] + span / 2.0),
        (c[1] - span / 2.0)..(c[1] + span / 2.0),
    );
    let areas = root.split_evenly((1, panels.len().max(1)));
    for (panel, area) in panels.iter().zip(areas.iter()) {
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 18).into_font())
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(xr.clone(), yr.clone())
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc("x (m, inertial)")
            .y_desc("y (m, inertial)")
            .label_style(("sans-serif", 13))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(plot_err)?;
        let count = panel.arms.len().max(panel.spacecraft.len()).max(1);
        let fade = |k: usize| {
            if count == 1 {
                1.0
            } else {
                0.2 + 0.8 * k as f64 / (count - 1) as f64
            }
        };
        for (k, sc) in panel.spacecraft.iter().enumerate() {
            let mut ring = sc.clone();
            if let Some(first) = sc.first() {
                ring.push(*first);
            }
            chart
                .draw_series([Polygon::new(
                    ring.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>(),
                    RGBColor(150, 150, 150).mix(0.15 * fade(k)),
                )])
                .map_err(plot_err)?;
            chart
                .draw_series([PathElement::new(
                    ring.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>(),
                    BLACK.mix(fade(k)).stroke_width(2),
                )])
                .map_err(plot_err)?;
        }
        for (k, arm) in panel.arms.iter().enumerate() {
            let style = panel.arm_color.mix(fade(k)).stroke_width(3);
            chart
                .draw_series([PathElement::new(
                    arm.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>(),
                    style,
                )])
                .map_err(plot_err)?;
            chart
                .draw_series(
                    arm.iter()
                        .map(|p| Circle::new((p[0], p[1]), 3, BLACK.mix(fade(k)).filled())),
                )
                .map_err(plot_err)?;
        }
        if panel.trace.len() > 1 {
            chart
                .draw_series([PathElement::new(
                    panel.trace.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>(),
                    RGBColor(255, 140, 0).stroke_width(2),
                )])
                .map_err(plot_err)?
                .label("end-effector path")
                .legend(|(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], RGBColor(255, 140, 0).stroke_width(2))
                });
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .background_style(WHITE.mix(0.9))
                .border_style(BLACK)
                .label_font(("sans-serif", 13))
                .draw()
                .map_err(plot_err)?;
        }
        for (label, at) in &panel.markers {
            chart
                .draw_series([
                    Circle::new((at[0], at[1]), 6, BLACK.filled()),
                    Circle::new((at[0], at[1]), 4, WHITE.filled()),
                ])
                .map_err(plot_err)?;
            chart
                .draw_series([Text::new(
                    label.clone(),
                    (at[0] + span * 0.015, at[1] + span * 0.035),
                    ("sans-serif", 20).into_font(),
                )])
                .map_err(plot_err)?;
        }
    }
    root.present()
        .map_err(plot_err)
        .with_context(|| format!("writing {}", path.display()))
}
