//! `edm map`: the Enhanced Disturbance Map of 2 or 3 joints, as pictures and data files.

use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::Args;
use edm_lines::{MapSlice, TraceOptions};
use edm_map::{
    FamilyOptions, SurfaceOptions, compute_field2, compute_field3, export, pathfile, trace_family,
    zero_disturbance_surface,
};
use edm_map_render::TerminalProgress;
use edm_map_render::render::{AxisUnit, MapPicture, Marker, PathOverlay, color_scale};
use edm_map_render::render3d::{Marker3, PathOverlay3, SurfacePicture};
use edm_numeric::display::readable;
use serde_json::json;

use crate::values::parse_joint_vector;

#[derive(Debug, Args)]
pub(crate) struct MapArgs {
    /// Model: a .toml or .urdf file, or a built-in name.
    #[arg(long, default_value = edm_model::builtin::DEFAULT_MODEL)]
    model: String,
    /// The map's axes: 2 or 3 joints, by name or 0-based index, comma separated (e.g. 0,1 or
    /// joint1,joint2,joint3).
    #[arg(long)]
    joints: String,
    /// Values of every joint of the model (rad or m, model order) holding the joints that
    /// are not axes; default all zero. Example: --fixed=-0.5,1,0.2
    #[arg(long, allow_hyphen_values = true)]
    fixed: Option<String>,
    /// Half range of every axis about zero, in degrees (default: each joint's limits, else ±180).
    #[arg(long)]
    range: Option<f64>,
    /// Grid nodes per axis of the σmax field (default 256 for 2 joints, 41 for 3).
    #[arg(long)]
    resolution: Option<usize>,
    /// A full configuration (rad or m, model order): the zero-disturbance line (2 joints,
    /// drawn first and marked I) or surface (3 joints, required) through it.
    #[arg(long, allow_hyphen_values = true)]
    through: Option<String>,
    /// Joint-path CSV files (header t,<joint names…>; s, rad) to draw over the map; start
    /// marked I, end F.
    #[arg(long, num_args = 1..)]
    paths: Vec<PathBuf>,
    /// Separation of the zero-disturbance lines as a fraction of the axis range.
    #[arg(long, default_value_t = 1.0 / 28.0)]
    separation: f64,
    /// Output directory (created): map.png/svg, field.csv, lines.csv, map.json (2 joints);
    /// field3.csv, surface.obj/ply, surface_{front,side,top}.png, map.json (3 joints).
    #[arg(long)]
    out: PathBuf,
}

fn parse_joints(model: &edm_model::Model, text: &str) -> anyhow::Result<Vec<usize>> {
    text.split(',')
        .map(str::trim)
        .map(|s| match model.joint_index(s) {
            Some(j) => Ok(j),
            None => s
                .parse::<usize>()
                .ok()
                .filter(|&j| j < model.dof())
                .with_context(|| format!("--joints: '{s}' is neither a joint name nor an index")),
        })
        .collect()
}

/// Most grid nodes per axis: 4096² ≈ 1.7·10⁷ nodes for a 2-joint map, 256³ for 3 joints.
const MAX_RESOLUTION_2: usize = 4096;
const MAX_RESOLUTION_3: usize = 256;

/// Checks the sizes and ranges a user gives before anything is computed or allocated.
fn check_map_args(args: &MapArgs, axes: usize) -> anyhow::Result<()> {
    if let Some(r) = args.resolution {
        let max = if axes == 2 {
            MAX_RESOLUTION_2
        } else {
            MAX_RESOLUTION_3
        };
        if !(2..=max).contains(&r) {
            bail!("--resolution {r}: give 2 to {max} grid nodes per axis for a {axes}-joint map");
        }
    }
    if let Some(deg) = args.range
        && !(deg.is_finite() && deg != 0.0 && deg.abs() <= 1e6)
    {
        bail!(
            "--range {}: give a non-zero half range of at most 1e6 degrees",
            readable(deg)
        );
    }
    if !(args.separation.is_finite() && args.separation > 1e-4 && args.separation <= 1.0) {
        bail!(
            "--separation {}: give a fraction of the axis range in (1e-4, 1]",
            args.separation
        );
    }
    Ok(())
}

/// `--through` must lie in the map's range on every mapped joint; the error names the joint
/// by name and model index and gives the violated range.
fn check_through(
    model: &edm_model::Model,
    joints: &[usize],
    ranges: &[(f64, f64)],
    q: &[f64],
) -> anyhow::Result<()> {
    for (&j, &(lo, hi)) in joints.iter().zip(ranges) {
        if !(lo..=hi).contains(&q[j]) {
            let joint = &model.joints()[j];
            let unit = if joint.kind.is_rotational() {
                "rad"
            } else {
                "m"
            };
            bail!(
                "--through: joint {} '{}' (model order) is {} {unit}, outside the map's range \
                 [{lo}, {hi}] {unit} for it (widen --range or move the point)",
                j + 1,
                joint.name,
                q[j]
            );
        }
    }
    Ok(())
}

pub(crate) fn run(args: MapArgs) -> anyhow::Result<()> {
    let model = crate::load_model(&args.model)?;
    let n = model.dof();
    let names: Vec<&str> = model.joint_names().collect();
    let joints = parse_joints(&model, &args.joints)?;
    if !(2..=3).contains(&joints.len()) {
        bail!("--joints: give 2 or 3 joints, got {}", joints.len());
    }
    if let Some((k, &j)) = joints
        .iter()
        .enumerate()
        .find(|(k, j)| joints[..*k].contains(j))
    {
        bail!(
            "--joints: joint '{}' is given twice (axis {} repeats an earlier axis)",
            names[j],
            k + 1
        );
    }
    check_map_args(&args, joints.len())?;
    let base = match &args.fixed {
        Some(t) => parse_joint_vector("--fixed", t, n, &names)?,
        None => vec![0.0; n],
    };
    let through = args
        .through
        .as_deref()
        .map(|t| parse_joint_vector("--through", t, n, &names))
        .transpose()?;
    let slice = match args.range {
        Some(deg) => {
            let h = deg.abs().to_radians();
            MapSlice::new(&model, &joints, base.clone(), vec![(-h, h); joints.len()])?
        }
        None => MapSlice::within_limits(&model, &joints, base.clone(), std::f64::consts::PI)?,
    };
    // Every check before anything is written: a failing map leaves no partial output.
    if joints.len() == 3 && through.is_none() {
        bail!("--through is required for a 3-joint map (the point the surface passes through)");
    }
    if let Some(q) = &through {
        check_through(&model, &joints, slice.ranges(), q)?;
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let axis: Vec<String> = slice.axis_names(&model);
    let units: Vec<AxisUnit> = joints
        .iter()
        .map(|&j| {
            if model.joints()[j].kind.is_rotational() {
                AxisUnit::Degrees
            } else {
                AxisUnit::Metres
            }
        })
        .collect();
    let files: Vec<pathfile::PathFile> = args
        .paths
        .iter()
        .map(|p| pathfile::read_path_csv(p, &model))
        .collect::<Result<_, _>>()?;
    let progress = TerminalProgress::stderr();
    let out = |f: &str| args.out.join(f);

    if joints.len() == 2 {
        let res = args.resolution.unwrap_or(256);
        let field = compute_field2(&model, &slice, res, res, &progress)?;
        let seed = through.as_ref().map(|q| [q[joints[0]], q[joints[1]]]);
        let family = FamilyOptions {
            separation: args.separation,
            ..FamilyOptions::default()
        };
        let lines = trace_family(
            &model,
            &slice,
            family,
            TraceOptions::for_slice(&slice),
            seed,
            &progress,
        )?;
        let mut overlays = Vec::new();
        let mut markers = Vec::new();
        for f in &files {
            let c = f.coords(&slice, &model)?;
            let points: Vec<[f64; 2]> = c.iter().map(|v| [v[0], v[1]]).collect();
            if let (Some(a), Some(b)) = (points.first(), points.last())
                && markers.is_empty()
            {
                {
                    markers.push(Marker {
                        label: "I".into(),
                        at: *a,
                    });
                    markers.push(Marker {
                        label: "F".into(),
                        at: *b,
                    });
                }
            }
            overlays.push(PathOverlay {
                name: f.name.clone(),
                points,
            });
        }
        if let (Some(s), true) = (seed, markers.is_empty()) {
            markers.push(Marker {
                label: "I".into(),
                at: s,
            });
        }
        let title = format!("Enhanced Disturbance Map — {}", model.name());
        let pic = MapPicture {
            field: &field,
            lines: &lines,
            paths: &overlays,
            markers: &markers,
            title: &title,
            axis_names: [&axis[0], &axis[1]],
            axis_units: [units[0], units[1]],
            scale: color_scale(&field),
        };
        edm_map_render::render::write_png(&pic, &out("map.png"), (1100, 900))?;
        edm_map_render::render::write_svg(&pic, &out("map.svg"), (1100, 900))?;
        export::write_field2_csv(&field, [&axis[0], &axis[1]], &out("field.csv"))?;
        export::write_lines_csv(&lines, [&axis[0], &axis[1]], &out("lines.csv"))?;
        let (lo, hi) = field.sigma_range();
        export::write_json(
            &json!({
                "model": model.name(),
                "axes": axis, "ranges_rad": slice.ranges(), "base_q_rad": base,
                "resolution": res,
                "sigma_max_range": [lo, hi], "colour_scale": pic.scale,
                "units": {"sigma": "rad of spacecraft rotation per rad of joint motion", "coordinates": "rad (m for prismatic joints)"},
                "through_rad": seed,
                "lines": lines.iter().enumerate().map(|(k, l)| json!({"points": l.points.len(), "length": l.length(), "closed": l.closed, "stops": l.stops, "through": seed.is_some() && k == 0})).collect::<Vec<_>>(),
                "files": ["map.png", "map.svg", "field.csv", "lines.csv"],
            }),
            &out("map.json"),
        )?;
        println!(
            "{} lines, σmax {lo:.4}…{hi:.4} rad/rad; wrote {}",
            lines.len(),
            args.out.display()
        );
    } else {
        let res = args.resolution.unwrap_or(41);
        let field = compute_field3(&model, &slice, [res; 3], &progress)?;
        let names3 = [axis[0].as_str(), axis[1].as_str(), axis[2].as_str()];
        let q = through.context("--through is required for a 3-joint map")?;
        let c = [q[joints[0]], q[joints[1]], q[joints[2]]];
        let opts = SurfaceOptions {
            half_counts: [60, 60],
            ..SurfaceOptions::default()
        };
        let mesh = zero_disturbance_surface(&model, &slice, c, opts, &progress)?;
        export::write_field3_csv(&field, names3, &out("field3.csv"))?;
        export::write_obj(&mesh, names3, &out("surface.obj"))?;
        export::write_ply(&mesh, names3, &out("surface.ply"))?;
        let overlays: Vec<PathOverlay3> = files
            .iter()
            .map(|f| {
                Ok(PathOverlay3 {
                    name: f.name.clone(),
                    points: f
                        .coords(&slice, &model)?
                        .iter()
                        .map(|v| [v[0], v[1], v[2]])
                        .collect(),
                })
            })
            .collect::<anyhow::Result<_>>()?;
        let markers = vec![Marker3 {
            label: "I".into(),
            at: c,
        }];
        let title = format!("Zero-disturbance surface — {}", model.name());
        let r = slice.ranges();
        let pic = SurfacePicture {
            mesh: &mesh,
            paths: &overlays,
            markers: &markers,
            title: &title,
            axis_names: names3,
            scale: field.sigma_max_range(),
            ranges: [r[0], r[1], r[2]],
        };
        let views =
            edm_map_render::render3d::write_views_png(&pic, &args.out, "surface", (1000, 900))?;
        export::write_json(
            &json!({
                "model": model.name(), "axes": axis, "ranges_rad": slice.ranges(), "base_q_rad": base,
                "resolution": res, "sigma_max_range": field.sigma_max_range(),
                "surface": {"through_rad": c, "vertices": mesh.vertices.len(), "triangles": mesh.triangles.len(),
                    "spacing_rad": mesh.spacing, "spine_vector": mesh.spine_vector, "rib_vector": mesh.rib_vector,
                    "construction": "spine along P(q)u1/|P(q)u1| from the point, ribs along P(q)u2/|P(q)u2| (u1, u2 a basis of Ker(Z2) at the point)"},
                "views": views.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
            }),
            &out("map.json"),
        )?;
        println!(
            "surface: {} vertices, {} triangles; wrote {}",
            mesh.vertices.len(),
            mesh.triangles.len(),
            args.out.display()
        );
    }
    Ok(())
}
