//! The Enhanced Disturbance Map (Torres & Dubowsky): where in joint space arm motion disturbs
//! the spacecraft attitude, and along which directions it does not.
//!
//! Map slices, the local `Z2` analysis and single zero-disturbance lines are in `edm-lines`
//! (shared with the planner).
//! - [`field`]: σmax (and the zero-disturbance direction) on 2-D and 3-D grids, in parallel.
//! - [`family`]: evenly spaced families of zero-disturbance lines.
//! - [`surface`]: the zero-disturbance surface of a 3-joint map through a point, as a mesh.
//! - [`export`]: CSV/JSON data and OBJ/PLY meshes; [`pathfile`]: joint-path CSV files;
//! - [`progress`]: the progress-report trait of the long computations.
//!
//! Pictures and the terminal progress bar are in `edm-map-render`, so that users of the
//! maths (the planner) do not link plotters and fonts.
//!
//! Units: map coordinates are joint values (rad for rotational joints, m for prismatic);
//! σ values are rad of spacecraft rotation per rad (or m) of joint motion; directions are in
//! map coordinates. Pictures label angles in degrees.

pub mod error;
pub mod export;
pub mod family;
pub mod field;
pub mod pathfile;
pub mod progress;
pub mod surface;

pub use error::MapError;
pub use family::{FamilyOptions, trace_family};
pub use field::{Field2, Field3, compute_field2, compute_field3};
pub use progress::{NoProgress, Progress};
pub use surface::{SurfaceMesh, SurfaceOptions, zero_disturbance_surface};
