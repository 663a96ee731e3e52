//! Errors of drawing a map.

/// Why a picture could not be drawn or written.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error("drawing failed: {0}")]
    Plot(String),
    #[error("font registration failed: {0}")]
    Font(String),
}

impl RenderError {
    /// A plotters drawing error (its `Debug` text: plotters' errors carry the backend's).
    pub(crate) fn plot<E: std::fmt::Debug>(e: E) -> Self {
        RenderError::Plot(format!("{e:?}"))
    }
}
