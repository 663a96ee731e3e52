//! Errors of the map library.

use edm_dynamics::KernelError;
use edm_lines::LineError;

/// Everything that can go wrong while computing, tracing or writing a map.
#[derive(Debug, thiserror::Error)]
pub enum MapError {
    #[error("the dynamics kernel failed")]
    Kernel(#[from] KernelError),
    #[error("a map spans 2 or 3 distinct joints, got {0:?}")]
    BadJointCount(Vec<usize>),
    /// A slice could not be set up or a line not traced.
    #[error(transparent)]
    Lines(#[from] LineError),
    #[error("grid resolution must be at least 2 per axis, got {0}")]
    BadResolution(usize),
    #[error("the point {point:?} lies outside the map")]
    OutsideMap { point: Vec<f64> },
    #[error("Z2 restricted to the map's joints vanishes at {point:?}: no direction is defined")]
    Degenerate { point: Vec<f64> },
    #[error(
        "the zero-disturbance set through {point:?} is not a surface: Z2 restricted to the map's \
         joints has rank {rank} (a surface needs rank ≤ 1 of 3)"
    )]
    NotASurface { point: Vec<f64>, rank: usize },
    #[error("I/O error on {path}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("CSV error on {path}")]
    Csv {
        path: String,
        #[source]
        source: csv::Error,
    },
    #[error("JSON error on {path}")]
    Json {
        path: String,
        #[source]
        source: serde_json::Error,
    },
    #[error("path file {path}: {message}")]
    PathFile { path: String, message: String },
}

impl MapError {
    pub(crate) fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        MapError::Io {
            path: path.display().to_string(),
            source,
        }
    }
    pub(crate) fn csv(path: &std::path::Path, source: csv::Error) -> Self {
        MapError::Csv {
            path: path.display().to_string(),
            source,
        }
    }
}
