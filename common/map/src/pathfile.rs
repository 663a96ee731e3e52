//! Joint-path CSV files: a header `t,<joint names…>` (s, then rad or m), one row per sample.

use std::path::Path;

use edm_model::Model;

use crate::error::MapError;
use edm_lines::MapSlice;

/// A path read from a CSV file: sample times (s) and, per sample, the values of the columns
/// (in `columns` order, model joint indices).
#[derive(Debug, Clone, PartialEq)]
pub struct PathFile {
    /// The file's stem, used as the path's name in legends.
    pub name: String,
    pub t: Vec<f64>,
    /// Model joint index of each value column.
    pub columns: Vec<usize>,
    pub values: Vec<Vec<f64>>,
}

impl PathFile {
    /// The path's points in the map coordinates of `slice` (every axis joint must be a column).
    pub fn coords(&self, slice: &MapSlice, model: &Model) -> Result<Vec<Vec<f64>>, MapError> {
        let idx: Vec<usize> = slice
            .joints()
            .iter()
            .map(|j| {
                self.columns
                    .iter()
                    .position(|c| c == j)
                    .ok_or_else(|| MapError::PathFile {
                        path: self.name.clone(),
                        message: format!("has no column for joint '{}'", model.joints()[*j].name),
                    })
            })
            .collect::<Result<_, _>>()?;
        Ok(self
            .values
            .iter()
            .map(|row| idx.iter().map(|&i| row[i]).collect())
            .collect())
    }
}

/// Reads a path file; columns after `t` must be joint names of `model`.
pub fn read_path_csv(path: &Path, model: &Model) -> Result<PathFile, MapError> {
    let bad = |message: String| MapError::PathFile {
        path: path.display().to_string(),
        message,
    };
    let mut r = csv::Reader::from_path(path).map_err(|e| MapError::csv(path, e))?;
    let header = r.headers().map_err(|e| MapError::csv(path, e))?.clone();
    if header.get(0).map(str::trim) != Some("t") {
        return Err(bad("the first column must be 't' (s)".to_owned()));
    }
    let columns: Vec<usize> = header
        .iter()
        .skip(1)
        .map(|name| {
            model
                .joint_index(name.trim())
                .ok_or_else(|| bad(format!("'{}' is not a joint of the model", name.trim())))
        })
        .collect::<Result<_, _>>()?;
    let mut t = Vec::new();
    let mut values = Vec::new();
    for (row, rec) in r.records().enumerate() {
        let rec = rec.map_err(|e| MapError::csv(path, e))?;
        let nums: Vec<f64> = rec
            .iter()
            .map(|s| s.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| bad(format!("row {}: {e}", row + 1)))?;
        if nums.len() != columns.len() + 1 || nums.iter().any(|v| !v.is_finite()) {
            return Err(bad(format!(
                "row {}: expected {} finite numbers",
                row + 1,
                columns.len() + 1
            )));
        }
        t.push(nums[0]);
        values.push(nums[1..].to_vec());
    }
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string());
    Ok(PathFile {
        name,
        t,
        columns,
        values,
    })
}

/// Writes `t,<joint names…>` and one row per sample.
pub fn write_path_csv(
    path: &Path,
    joint_names: &[&str],
    t: &[f64],
    q: &[Vec<f64>],
) -> Result<(), MapError> {
    let mut w = csv::Writer::from_path(path).map_err(|e| MapError::csv(path, e))?;
    let mut header = vec!["t"];
    header.extend_from_slice(joint_names);
    w.write_record(&header)
        .map_err(|e| MapError::csv(path, e))?;
    for (ti, qi) in t.iter().zip(q) {
        let mut rec = vec![ti.to_string()];
        rec.extend(qi.iter().map(|v| v.to_string()));
        w.write_record(&rec).map_err(|e| MapError::csv(path, e))?;
    }
    w.flush().map_err(|e| MapError::io(path, e))
}
