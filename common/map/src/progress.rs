//! Progress reporting for long computations (a terminal bar in the CLI from
//! `edm-map-render`, nothing in tests).

/// Receives progress of a computation; shared across rayon workers.
pub trait Progress: Sync {
    /// A new stage of `len` units begins.
    fn start(&self, stage: &str, len: u64);
    /// `n` more units are done.
    fn advance(&self, n: u64);
    /// The stage ended.
    fn finish(&self);
}

/// Reports nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn start(&self, _stage: &str, _len: u64) {}
    fn advance(&self, _n: u64) {}
    fn finish(&self) {}
}
