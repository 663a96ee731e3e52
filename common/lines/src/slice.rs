//! A map's axes: the 2 or 3 joints it spans, their ranges, and where the other joints are held.

use edm_model::Model;

use crate::error::LineError;

/// The joints a map spans (its axes, 2 or 3 of them), the range of each axis (rad for
/// rotational joints, m for prismatic ones) and the full configuration `base_q` that holds
/// every other joint. Map coordinates are the values of the axis joints, in axis order.
#[derive(Debug, Clone, PartialEq)]
pub struct MapSlice {
    joints: Vec<usize>,
    base_q: Vec<f64>,
    ranges: Vec<(f64, f64)>,
}

impl MapSlice {
    /// Checks the joint indices (2 or 3, distinct, in range), `base_q` (one finite value per
    /// joint) and the ranges (`lo < hi`, finite, one per axis).
    pub fn new(
        model: &Model,
        joints: &[usize],
        base_q: Vec<f64>,
        ranges: Vec<(f64, f64)>,
    ) -> Result<MapSlice, LineError> {
        let dof = model.dof();
        if !(2..=3).contains(&joints.len()) || ranges.len() != joints.len() {
            return Err(LineError::BadJointCount(joints.to_vec()));
        }
        for (a, &j) in joints.iter().enumerate() {
            if j >= dof {
                return Err(LineError::JointOutOfRange { index: j, dof });
            }
            if joints[..a].contains(&j) {
                return Err(LineError::DuplicateJoint(j));
            }
        }
        if base_q.len() != dof {
            return Err(LineError::WrongLength {
                expected: dof,
                got: base_q.len(),
            });
        }
        if base_q.iter().any(|v| !v.is_finite()) {
            return Err(LineError::OutsideMap { point: base_q });
        }
        for (axis, &(lo, hi)) in ranges.iter().enumerate() {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(LineError::BadRange { axis, lo, hi });
            }
        }
        Ok(MapSlice {
            joints: joints.to_vec(),
            base_q,
            ranges,
        })
    }

    /// Like [`MapSlice::new`], each axis spanning its joint's position limits, or
    /// `±default_half_range` about zero for a joint without limits.
    pub fn within_limits(
        model: &Model,
        joints: &[usize],
        base_q: Vec<f64>,
        default_half_range: f64,
    ) -> Result<MapSlice, LineError> {
        let ranges = joints
            .iter()
            .map(|&j| {
                model
                    .joints()
                    .get(j)
                    .and_then(|joint| joint.limits.position)
                    .filter(|(lo, hi)| hi > lo)
                    .unwrap_or((-default_half_range, default_half_range))
            })
            .collect();
        MapSlice::new(model, joints, base_q, ranges)
    }

    /// Number of axes (2 or 3).
    pub fn dims(&self) -> usize {
        self.joints.len()
    }
    /// The axis joints, in axis order.
    pub fn joints(&self) -> &[usize] {
        &self.joints
    }
    /// The full configuration holding the joints that are not axes.
    pub fn base_q(&self) -> &[f64] {
        &self.base_q
    }
    /// `(lo, hi)` of each axis (rad or m).
    pub fn ranges(&self) -> &[(f64, f64)] {
        &self.ranges
    }
    /// Names of the axis joints.
    pub fn axis_names(&self, model: &Model) -> Vec<String> {
        self.joints
            .iter()
            .map(|&j| model.joints()[j].name.clone())
            .collect()
    }
    /// Writes the full configuration of map point `coords` into `out` (length `dof`).
    pub fn full_q(&self, coords: &[f64], out: &mut [f64]) {
        out.copy_from_slice(&self.base_q);
        for (&j, &c) in self.joints.iter().zip(coords) {
            out[j] = c;
        }
    }
    /// The map coordinates of a full configuration.
    pub fn coords_of(&self, q: &[f64]) -> Vec<f64> {
        self.joints.iter().map(|&j| q[j]).collect()
    }
    /// True if `coords` lies inside the map (boundary included).
    pub fn contains(&self, coords: &[f64]) -> bool {
        coords
            .iter()
            .zip(&self.ranges)
            .all(|(&c, &(lo, hi))| c >= lo && c <= hi)
    }
    /// The diagonal of the map box (rad or m): the length scale of tolerances.
    pub fn diagonal(&self) -> f64 {
        self.ranges
            .iter()
            .map(|(lo, hi)| (hi - lo) * (hi - lo))
            .sum::<f64>()
            .sqrt()
    }
}
