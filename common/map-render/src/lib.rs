//! Pictures of Enhanced Disturbance Maps computed by `edm-map`, and the terminal progress
//! bar of its long computations. Kept apart from the maths so that the planner links neither
//! plotters nor fonts.
//!
//! - [`render`], [`render3d`]: pictures (PNG and SVG) in the style of the paper's Figures 4/8
//!   and the surface views of Figures 11/14/15, with embedded DejaVu fonts;
//! - [`colormap`]: the sequential σmax colour scale;
//! - [`progress`]: [`TerminalProgress`], an `indicatif` bar on stderr.
//!
//! Units: map coordinates are joint values (rad or m); pictures label angles in degrees.

pub mod colormap;
pub mod error;
pub mod progress;
pub mod render;
pub mod render3d;

pub use error::RenderError;
pub use progress::TerminalProgress;
