//! Two-joint maps for the experiments, drawn by edm-map in the style of the paper's
//! Figures 4/7c/8 (lines coloured by σmax over a pale tint, paths overlaid in
//! `edm_map_render::render::PATH_COLORS` order).

use std::path::Path;

use edm_lines::{MapSlice, TraceOptions, ZeroLine};
use edm_map::{FamilyOptions, Field2, NoProgress, compute_field2, trace_family};
use edm_map_render::render::{AxisUnit, MapPicture, Marker, PathOverlay, color_scale, write_png};
use edm_model::Model;

/// The σmax field and the zero-disturbance lines of a two-joint model over its limits.
#[derive(Debug)]
pub struct Map {
    pub field: Field2,
    pub lines: Vec<ZeroLine>,
}

impl Map {
    pub fn new(model: &Model) -> anyhow::Result<Map> {
        let slice = MapSlice::within_limits(model, &[0, 1], vec![0.0; 2], std::f64::consts::PI)?;
        let field = compute_field2(model, &slice, 256, 256, &NoProgress)?;
        let lines = trace_family(
            model,
            &slice,
            FamilyOptions::default(),
            TraceOptions::for_slice(&slice),
            None,
            &NoProgress,
        )?;
        Ok(Map { field, lines })
    }

    /// Writes the map with `paths` (name, joint points in rad) and labelled `markers` (rad).
    pub fn write(
        &self,
        path: &Path,
        title: &str,
        paths: &[(&str, Vec<[f64; 2]>)],
        markers: &[(&str, [f64; 2])],
    ) -> anyhow::Result<()> {
        let overlays: Vec<PathOverlay> = paths
            .iter()
            .map(|(name, points)| PathOverlay {
                name: (*name).to_owned(),
                points: points.clone(),
            })
            .collect();
        let markers: Vec<Marker> = markers
            .iter()
            .map(|(label, at)| Marker {
                label: (*label).to_owned(),
                at: *at,
            })
            .collect();
        let pic = MapPicture {
            field: &self.field,
            lines: &self.lines,
            paths: &overlays,
            markers: &markers,
            title,
            axis_names: ["joint1", "joint2"],
            axis_units: [AxisUnit::Degrees; 2],
            scale: color_scale(&self.field),
        };
        write_png(&pic, path, (900, 740))?;
        Ok(())
    }
}

/// The joint samples of a trajectory as map points (every `step`-th sample and the last).
pub fn points(q: &[Vec<f64>], step: usize) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = q
        .iter()
        .step_by(step.max(1))
        .map(|v| [v[0], v[1]])
        .collect();
    if let Some(last) = q.last() {
        out.push([last[0], last[1]]);
    }
    out
}
