//! Rigid-body inertia: mass, centre of mass and the rotational inertia about it.

use nalgebra::{Isometry3, Matrix3, SymmetricEigen, Vector3};

use crate::error::Problem;

/// The inertia of a rigid body expressed in some frame F.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidInertia {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in F (m).
    pub com: Vector3<f64>,
    /// Rotational inertia about the centre of mass, in F's axes (kg·m²).
    pub inertia_com: Matrix3<f64>,
}

impl RigidInertia {
    /// No mass, no inertia.
    pub const ZERO: RigidInertia = RigidInertia {
        mass: 0.0,
        com: Vector3::new(0.0, 0.0, 0.0),
        inertia_com: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// Re-expresses this inertia (given in frame C) in frame P, where `c_in_p` places C in P.
    pub fn transformed(&self, c_in_p: &Isometry3<f64>) -> RigidInertia {
        let r = c_in_p.rotation.to_rotation_matrix();
        RigidInertia {
            mass: self.mass,
            com: (c_in_p * nalgebra::Point3::from(self.com)).coords,
            inertia_com: r.matrix() * self.inertia_com * r.matrix().transpose(),
        }
    }

    /// The inertia of the union of two bodies expressed in the same frame.
    pub fn combined(&self, other: &RigidInertia) -> RigidInertia {
        let mass = self.mass + other.mass;
        if mass <= 0.0 {
            return RigidInertia {
                mass: 0.0,
                com: Vector3::zeros(),
                inertia_com: self.inertia_com + other.inertia_com,
            };
        }
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        let inertia_com = self.inertia_about(&com) + other.inertia_about(&com);
        RigidInertia {
            mass,
            com,
            inertia_com,
        }
    }

    /// Rotational inertia about an arbitrary point `p` (parallel-axis theorem), same axes.
    pub fn inertia_about(&self, p: &Vector3<f64>) -> Matrix3<f64> {
        let d = self.com - p;
        self.inertia_com + self.mass * (Matrix3::identity() * d.norm_squared() - d * d.transpose())
    }

    /// Principal moments, ascending (kg·m²).
    pub fn principal_moments(&self) -> [f64; 3] {
        principal_moments(&self.inertia_com)
    }
}

/// Ascending eigenvalues of a symmetric 3×3 matrix. Computed on the matrix scaled by its
/// largest entry (no overflow for entries near f64::MAX) with a capped iteration count; NaN
/// if the matrix is not finite or the iteration does not converge.
pub fn principal_moments(m: &Matrix3<f64>) -> [f64; 3] {
    let scale = m.amax();
    if !scale.is_finite() {
        return [f64::NAN; 3];
    }
    if scale == 0.0 {
        return [0.0; 3];
    }
    let unit = m / scale;
    let sym = (unit + unit.transpose()) * 0.5;
    let Some(eig) = SymmetricEigen::try_new(sym, f64::EPSILON, 1000) else {
        return [f64::NAN; 3];
    };
    let mut v = [
        eig.eigenvalues[0] * scale,
        eig.eigenvalues[1] * scale,
        eig.eigenvalues[2] * scale,
    ];
    v.sort_by(f64::total_cmp);
    v
}

/// Relative tolerance for the symmetry, definiteness and triangle-inequality checks: inertias
/// printed with ~10 significant digits (as real URDFs are) pass, physically wrong ones fail.
pub const INERTIA_CHECK_RELATIVE_TOLERANCE: f64 = 1e-9;

/// A rotational inertia no rigid body can have, by how much (kg·m²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ImpossibleInertia {
    /// The smallest principal moment is negative by `deficit` (beyond round-off).
    NegativeMoment { moments: [f64; 3], deficit: f64 },
    /// `I3 − (I1 + I2) = excess > 0` (beyond round-off).
    TriangleInequality { moments: [f64; 3], excess: f64 },
}

impl ImpossibleInertia {
    /// The principal moments, ascending (kg·m²).
    pub fn moments(&self) -> [f64; 3] {
        match *self {
            ImpossibleInertia::NegativeMoment { moments, .. }
            | ImpossibleInertia::TriangleInequality { moments, .. } => moments,
        }
    }
}

impl std::fmt::Display for ImpossibleInertia {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ImpossibleInertia::NegativeMoment { moments, deficit } => write!(
                f,
                "principal moments {moments:?} kg·m²: the smallest is negative by {deficit:.3e} \
                 kg·m²"
            ),
            ImpossibleInertia::TriangleInequality { moments, excess } => write!(
                f,
                "principal moments {moments:?} kg·m² break the triangle inequality \
                 (I1 + I2 ≥ I3) by {excess:.3e} kg·m² ({:.3e} of I3)",
                excess / moments[2]
            ),
        }
    }
}

/// Checks that a mass and its rotational inertia can describe a rigid body.
///
/// Errors (no file can mean these): a non-finite or negative mass, a non-finite or
/// non-symmetric tensor. Degenerate tensors (all zero, a point mass; a zero moment, a thin
/// rod; a round-off negative moment) pass silently: what the dynamics needs is checked on the
/// composite bodies ([`crate::build`]). A tensor no rigid body can have (a negative moment or
/// a broken triangle inequality beyond round-off) is returned as `Ok(Some(..))`: real CAD
/// exports contain such values, and Pinocchio loads them, so the caller decides (warn, refuse
/// or [`balanced`]).
pub fn check_rigid_body(
    mass: f64,
    inertia: &Matrix3<f64>,
) -> Result<Option<ImpossibleInertia>, Problem> {
    if !mass.is_finite() {
        return Err(Problem::NonFinite {
            what: "mass".into(),
        });
    }
    if mass < 0.0 {
        return Err(Problem::NegativeMass(mass));
    }
    if inertia.iter().any(|x| !x.is_finite()) {
        return Err(Problem::NonFinite {
            what: "inertia".into(),
        });
    }
    let scale = inertia.amax();
    if scale == 0.0 {
        return Ok(None);
    }
    let asymmetry = (inertia - inertia.transpose()).amax();
    if asymmetry > INERTIA_CHECK_RELATIVE_TOLERANCE * scale {
        return Err(Problem::NonSymmetricInertia { asymmetry });
    }
    let moments = principal_moments(inertia);
    if !moments.iter().all(|m| m.is_finite()) {
        return Err(Problem::NonFinite {
            what: "principal moments of inertia".into(),
        });
    }
    let tol = INERTIA_CHECK_RELATIVE_TOLERANCE * moments[2].abs().max(scale);
    if moments[0] < -tol {
        return Ok(Some(ImpossibleInertia::NegativeMoment {
            moments,
            deficit: -moments[0],
        }));
    }
    let excess = moments[2] - (moments[0] + moments[1]);
    if excess > tol {
        return Ok(Some(ImpossibleInertia::TriangleInequality {
            moments,
            excess,
        }));
    }
    Ok(None)
}

/// MuJoCo's `balanceinertia` repair: all three principal moments set to their mean (the
/// trace is kept), so the tensor becomes `mean · 1` (kg·m²). `None` if the mean is not
/// positive (nothing physical is left to keep).
pub fn balanced(inertia: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    let mean = inertia.trace() / 3.0;
    (mean.is_finite() && mean > 0.0).then(|| Matrix3::identity() * mean)
}

/// True if a rotational inertia is positive definite beyond round-off (relative
/// [`INERTIA_CHECK_RELATIVE_TOLERANCE`] of its largest moment).
pub fn is_definite(inertia: &Matrix3<f64>) -> bool {
    let m = principal_moments(inertia);
    m[2] > 0.0 && m[0] > INERTIA_CHECK_RELATIVE_TOLERANCE * m[2]
}

/// True if the inertia is positive definite (as opposed to all zero).
pub fn is_positive_definite(inertia: &Matrix3<f64>) -> bool {
    inertia.amax() > 0.0 && principal_moments(inertia)[0] > 0.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    fn rod(mass: f64, length: f64) -> RigidInertia {
        let i = mass * length * length / 12.0;
        RigidInertia {
            mass,
            com: Vector3::new(length / 2.0, 0.0, 0.0),
            inertia_com: Matrix3::from_diagonal(&Vector3::new(1e-6, i, i)),
        }
    }

    #[test]
    fn combining_two_point_masses_gives_the_dumbbell_inertia() {
        let a = RigidInertia {
            mass: 2.0,
            com: Vector3::new(-1.0, 0.0, 0.0),
            inertia_com: Matrix3::zeros(),
        };
        let b = RigidInertia {
            mass: 2.0,
            com: Vector3::new(1.0, 0.0, 0.0),
            ..a
        };
        let ab = a.combined(&b);
        assert_eq!(ab.mass, 4.0);
        assert!(ab.com.norm() < 1e-15);
        // 2 kg at 1 m on each side: 4 kg·m² about y and z, 0 about x.
        let expected = Matrix3::from_diagonal(&Vector3::new(0.0, 4.0, 4.0));
        assert!((ab.inertia_com - expected).norm() < 1e-14);
    }

    /// Point masses `(m, r)`: inertia about `p` summed point by point,
    /// `Σ m (|r − p|² 1 − (r − p)(r − p)ᵀ)` — the definition, no parallel-axis theorem.
    fn points_about(points: &[(f64, Vector3<f64>)], p: &Vector3<f64>) -> Matrix3<f64> {
        points.iter().fold(Matrix3::zeros(), |acc, (m, r)| {
            let d = r - p;
            acc + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * *m
        })
    }

    /// The same points as a `RigidInertia` (mass, centre of mass, inertia about it).
    fn cloud(points: &[(f64, Vector3<f64>)]) -> RigidInertia {
        let mass: f64 = points.iter().map(|(m, _)| m).sum();
        let com = points.iter().map(|(m, r)| r * *m).sum::<Vector3<f64>>() / mass;
        RigidInertia {
            mass,
            com,
            inertia_com: points_about(points, &com),
        }
    }

    /// Moving a body (`transformed`) and taking its inertia about a point (`inertia_about`,
    /// the parallel-axis theorem) agree with the point-by-point definition applied to the
    /// moved points; `combined` with the union of two point sets. Tolerance: round-off.
    #[test]
    fn transforming_and_combining_match_the_point_by_point_definition() {
        let a = [
            (1.5, Vector3::new(0.3, -0.2, 0.1)),
            (0.7, Vector3::new(-0.4, 0.5, 0.9)),
            (2.0, Vector3::new(0.1, 0.8, -0.6)),
            (0.4, Vector3::new(1.2, 0.0, 0.3)),
        ];
        let b = [
            (0.9, Vector3::new(-1.0, -0.3, 0.2)),
            (1.1, Vector3::new(0.6, 0.6, 0.6)),
        ];
        let iso = Isometry3::from_parts(
            Translation3::new(0.5, -0.2, 1.0),
            UnitQuaternion::from_euler_angles(0.3, 0.2, -0.9),
        );
        let moved: Vec<(f64, Vector3<f64>)> = a
            .iter()
            .map(|(m, r)| (*m, (iso * nalgebra::Point3::from(*r)).coords))
            .collect();
        let p = Vector3::new(-0.7, 0.4, 2.2);
        let t = cloud(&a).transformed(&iso);
        assert!((t.inertia_about(&p) - points_about(&moved, &p)).norm() < 1e-12);
        assert!((t.com - cloud(&moved).com).norm() < 1e-14);
        let union: Vec<(f64, Vector3<f64>)> = a.iter().chain(&b).copied().collect();
        let ab = cloud(&a).combined(&cloud(&b));
        let reference = cloud(&union);
        assert!((ab.mass - reference.mass).abs() < 1e-14);
        assert!((ab.com - reference.com).norm() < 1e-14);
        assert!((ab.inertia_com - reference.inertia_com).norm() < 1e-12);
    }

    #[test]
    fn splitting_a_body_and_combining_the_halves_gives_it_back() {
        let whole = rod(2.0, 3.0);
        // Two 1 kg rods of 1.5 m, end to end, are the 2 kg rod of 3 m (about y and z).
        let left = rod(1.0, 1.5);
        let right = RigidInertia {
            com: left.com + Vector3::new(1.5, 0.0, 0.0),
            ..left
        };
        let both = left.combined(&right);
        assert!((both.com - whole.com).norm() < 1e-15);
        assert!((both.inertia_com[(1, 1)] - whole.inertia_com[(1, 1)]).abs() < 1e-12);
        assert!((both.inertia_com[(2, 2)] - whole.inertia_com[(2, 2)]).abs() < 1e-12);
    }

    #[test]
    fn rigid_body_checks_reject_what_no_file_can_mean_and_flag_the_impossible() {
        let good = Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, 2.5));
        assert_eq!(check_rigid_body(1.0, &good), Ok(None));
        assert_eq!(check_rigid_body(0.0, &Matrix3::zeros()), Ok(None));
        assert!(matches!(
            check_rigid_body(-1.0, &good),
            Err(Problem::NegativeMass(_))
        ));
        let mut asym = good;
        asym[(0, 1)] = 0.1;
        assert!(matches!(
            check_rigid_body(1.0, &asym),
            Err(Problem::NonSymmetricInertia { .. })
        ));
        // Degenerate but possible: a thin rod, a round-off negative moment.
        let rod = Matrix3::from_diagonal(&Vector3::new(0.0, 1.2e-4, 1.2e-4));
        assert_eq!(check_rigid_body(0.1, &rod), Ok(None));
        let roundoff = Matrix3::from_diagonal(&Vector3::new(-2.2e-22, 3e-6, 3e-6));
        assert_eq!(check_rigid_body(0.1, &roundoff), Ok(None));
        // Impossible, with the amount.
        let indefinite = Matrix3::from_diagonal(&Vector3::new(-1.0, 2.0, 2.5));
        assert_eq!(
            check_rigid_body(1.0, &indefinite),
            Ok(Some(ImpossibleInertia::NegativeMoment {
                moments: [-1.0, 2.0, 2.5],
                deficit: 1.0
            }))
        );
        let triangle = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 3.0));
        assert_eq!(
            check_rigid_body(1.0, &triangle),
            Ok(Some(ImpossibleInertia::TriangleInequality {
                moments: [1.0, 1.0, 3.0],
                excess: 1.0
            }))
        );
    }

    #[test]
    fn balancing_keeps_the_trace_and_makes_the_inertia_possible() {
        let r = nalgebra::Rotation3::from_euler_angles(0.3, -0.2, 1.0);
        let triangle = r.matrix()
            * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 3.0))
            * r.matrix().transpose();
        let b = balanced(&triangle).unwrap();
        assert!((b.trace() - 5.0).abs() < 1e-12);
        assert_eq!(check_rigid_body(1.0, &b), Ok(None));
        assert!(balanced(&Matrix3::from_diagonal(&Vector3::new(-1.0, 0.5, 0.5))).is_none());
    }
}
