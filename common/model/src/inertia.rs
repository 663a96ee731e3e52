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

/// Ascending eigenvalues of a symmetric 3×3 matrix.
pub fn principal_moments(m: &Matrix3<f64>) -> [f64; 3] {
    let sym = (m + m.transpose()) * 0.5;
    let eig = SymmetricEigen::new(sym);
    let mut v = [eig.eigenvalues[0], eig.eigenvalues[1], eig.eigenvalues[2]];
    v.sort_by(f64::total_cmp);
    v
}

/// Relative tolerance for the symmetry, definiteness and triangle-inequality checks: inertias
/// printed with ~10 significant digits (as real URDFs are) pass, physically wrong ones fail.
pub const INERTIA_CHECK_RELATIVE_TOLERANCE: f64 = 1e-9;

/// Checks that a mass and its rotational inertia describe a rigid body.
///
/// Rules: the mass is finite and not negative; the tensor is finite and symmetric; it is
/// either all zero (a massless dummy link, or a point mass) or positive definite with
/// principal moments obeying the triangle inequality `I1 + I2 ≥ I3`.
pub fn check_rigid_body(mass: f64, inertia: &Matrix3<f64>) -> Result<(), Problem> {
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
        return Ok(());
    }
    let asymmetry = (inertia - inertia.transpose()).amax();
    if asymmetry > INERTIA_CHECK_RELATIVE_TOLERANCE * scale {
        return Err(Problem::NonSymmetricInertia { asymmetry });
    }
    let moments = principal_moments(inertia);
    let tol = INERTIA_CHECK_RELATIVE_TOLERANCE * moments[2].abs().max(scale);
    if moments[0] <= tol {
        return Err(Problem::InertiaNotPositiveDefinite(moments));
    }
    if moments[0] + moments[1] < moments[2] - tol {
        return Err(Problem::InertiaTriangleInequality(moments));
    }
    Ok(())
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

    #[test]
    fn transforming_commutes_with_the_inertia_about_a_point() {
        let r = rod(3.0, 2.0);
        let iso = Isometry3::from_parts(
            Translation3::new(0.5, -0.2, 1.0),
            UnitQuaternion::from_euler_angles(0.3, 0.2, -0.9),
        );
        let t = r.transformed(&iso);
        let rot = iso.rotation.to_rotation_matrix();
        // A point given in P, and the same point in C.
        let p_in_p = Vector3::new(-0.7, 0.4, 2.2);
        let p_in_c = iso
            .inverse_transform_point(&nalgebra::Point3::from(p_in_p))
            .coords;
        let expected = rot.matrix() * r.inertia_about(&p_in_c) * rot.matrix().transpose();
        assert!((t.inertia_about(&p_in_p) - expected).norm() < 1e-12);
        assert!((t.com - (iso * nalgebra::Point3::from(r.com)).coords).norm() < 1e-15);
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
    fn rigid_body_checks_reject_what_no_body_can_be() {
        let good = Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, 2.5));
        assert!(check_rigid_body(1.0, &good).is_ok());
        assert!(check_rigid_body(0.0, &Matrix3::zeros()).is_ok());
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
        let indefinite = Matrix3::from_diagonal(&Vector3::new(-1.0, 2.0, 2.5));
        assert!(matches!(
            check_rigid_body(1.0, &indefinite),
            Err(Problem::InertiaNotPositiveDefinite(_))
        ));
        let triangle = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 3.0));
        assert!(matches!(
            check_rigid_body(1.0, &triangle),
            Err(Problem::InertiaTriangleInequality(_))
        ));
    }
}
