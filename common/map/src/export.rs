//! Map data as files: CSV grids and lines, JSON, OBJ and PLY meshes. Joint values in rad
//! (m for prismatic joints), σ in rad of spacecraft rotation per rad of joint motion.

use std::io::Write;
use std::path::Path;

use serde::Serialize;

use crate::error::MapError;
use crate::field::{Field2, Field3};
use crate::surface::SurfaceMesh;
use edm_lines::ZeroLine;

fn writer(path: &Path) -> Result<csv::Writer<std::fs::File>, MapError> {
    csv::Writer::from_path(path).map_err(|e| MapError::csv(path, e))
}

/// `ix,iy,<joint>,<joint>,sigma_max,sigma_min,null_<joint>,null_<joint>` per grid node.
pub fn write_field2_csv(field: &Field2, names: [&str; 2], path: &Path) -> Result<(), MapError> {
    let mut w = writer(path)?;
    let err = |e| MapError::csv(path, e);
    w.write_record([
        "ix".to_owned(),
        "iy".to_owned(),
        names[0].to_owned(),
        names[1].to_owned(),
        "sigma_max".to_owned(),
        "sigma_min".to_owned(),
        format!("null_{}", names[0]),
        format!("null_{}", names[1]),
    ])
    .map_err(err)?;
    let nx = field.nx();
    for (k, s) in field.sigma_max.iter().enumerate() {
        let (ix, iy) = (k % nx, k / nx);
        let d = field.null_dir[k];
        w.write_record([
            ix.to_string(),
            iy.to_string(),
            field.x[ix].to_string(),
            field.y[iy].to_string(),
            s.to_string(),
            field.sigma_min[k].to_string(),
            d[0].to_string(),
            d[1].to_string(),
        ])
        .map_err(err)?;
    }
    w.flush().map_err(|e| MapError::io(path, e))
}

/// `line,point,<joint>,<joint>,arc,sigma_max` per traced point.
pub fn write_lines_csv(lines: &[ZeroLine], names: [&str; 2], path: &Path) -> Result<(), MapError> {
    let mut w = writer(path)?;
    let err = |e| MapError::csv(path, e);
    w.write_record(["line", "point", names[0], names[1], "arc", "sigma_max"])
        .map_err(err)?;
    for (l, line) in lines.iter().enumerate() {
        for (k, p) in line.points.iter().enumerate() {
            w.write_record([
                l.to_string(),
                k.to_string(),
                p[0].to_string(),
                p[1].to_string(),
                line.arc[k].to_string(),
                line.sigma_max[k].to_string(),
            ])
            .map_err(err)?;
        }
    }
    w.flush().map_err(|e| MapError::io(path, e))
}

/// `ix,iy,iz,<joint>×3,sigma_1,sigma_2,sigma_3,rank` per grid node.
pub fn write_field3_csv(field: &Field3, names: [&str; 3], path: &Path) -> Result<(), MapError> {
    let mut w = writer(path)?;
    let err = |e| MapError::csv(path, e);
    w.write_record([
        "ix", "iy", "iz", names[0], names[1], names[2], "sigma_1", "sigma_2", "sigma_3", "rank",
    ])
    .map_err(err)?;
    let (nx, ny) = (field.x.len(), field.y.len());
    for (k, s) in field.sigma.iter().enumerate() {
        let (ix, iy, iz) = (k % nx, (k / nx) % ny, k / (nx * ny));
        w.write_record([
            ix.to_string(),
            iy.to_string(),
            iz.to_string(),
            field.x[ix].to_string(),
            field.y[iy].to_string(),
            field.z[iz].to_string(),
            s[0].to_string(),
            s[1].to_string(),
            s[2].to_string(),
            field.rank[k].to_string(),
        ])
        .map_err(err)?;
    }
    w.flush().map_err(|e| MapError::io(path, e))
}

/// Any serialisable value as pretty JSON.
pub fn write_json<T: Serialize + ?Sized>(value: &T, path: &Path) -> Result<(), MapError> {
    let file = std::fs::File::create(path).map_err(|e| MapError::io(path, e))?;
    serde_json::to_writer_pretty(std::io::BufWriter::new(file), value).map_err(|source| {
        MapError::Json {
            path: path.display().to_string(),
            source,
        }
    })
}

fn create(path: &Path) -> Result<std::io::BufWriter<std::fs::File>, MapError> {
    Ok(std::io::BufWriter::new(
        std::fs::File::create(path).map_err(|e| MapError::io(path, e))?,
    ))
}

/// Wavefront OBJ: `v` lines in joint coordinates (rad), `f` lines (1-based).
pub fn write_obj(mesh: &SurfaceMesh, names: [&str; 3], path: &Path) -> Result<(), MapError> {
    let mut w = create(path)?;
    let io = |e| MapError::io(path, e);
    writeln!(
        w,
        "# zero-disturbance surface; x, y, z = {}, {}, {} (rad)",
        names[0], names[1], names[2]
    )
    .map_err(io)?;
    for v in &mesh.vertices {
        writeln!(w, "v {} {} {}", v[0], v[1], v[2]).map_err(io)?;
    }
    for t in &mesh.triangles {
        writeln!(w, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1).map_err(io)?;
    }
    w.flush().map_err(io)
}

/// ASCII PLY with a per-vertex `sigma_max` property.
pub fn write_ply(mesh: &SurfaceMesh, names: [&str; 3], path: &Path) -> Result<(), MapError> {
    let mut w = create(path)?;
    let io = |e| MapError::io(path, e);
    write!(
        w,
        "ply\nformat ascii 1.0\ncomment zero-disturbance surface; x, y, z = {}, {}, {} (rad); \
         sigma_max in rad/rad\nelement vertex {}\nproperty double x\nproperty double y\n\
         property double z\nproperty double sigma_max\nelement face {}\n\
         property list uchar uint vertex_indices\nend_header\n",
        names[0],
        names[1],
        names[2],
        mesh.vertices.len(),
        mesh.triangles.len()
    )
    .map_err(io)?;
    for (v, s) in mesh.vertices.iter().zip(&mesh.sigma_max) {
        writeln!(w, "{} {} {} {}", v[0], v[1], v[2], s).map_err(io)?;
    }
    for t in &mesh.triangles {
        writeln!(w, "3 {} {} {}", t[0], t[1], t[2]).map_err(io)?;
    }
    w.flush().map_err(io)
}
