//! Spatial algebra on 6-vectors for the articulated passes, linear-first (`[v; ω]` twists,
//! `[f; n]` wrenches), all in one frame: the spacecraft frame at the instant of evaluation.

use nalgebra::{Matrix6, Vector3, Vector6};

use crate::spatial::{SpatialInertia, Twist};

#[inline(always)]
pub(crate) fn lin(x: &Vector6<f64>) -> Vector3<f64> {
    Vector3::new(x[0], x[1], x[2])
}

#[inline(always)]
pub(crate) fn ang(x: &Vector6<f64>) -> Vector3<f64> {
    Vector3::new(x[3], x[4], x[5])
}

#[inline(always)]
pub(crate) fn join(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

#[inline(always)]
pub(crate) fn twist6(t: &Twist) -> Vector6<f64> {
    join(&t.v, &t.w)
}

/// Motion cross product `v × m` (twist on twist).
#[inline(always)]
pub(crate) fn cross_motion(v: &Vector6<f64>, m: &Vector6<f64>) -> Vector6<f64> {
    let (vv, vw, mv, mw) = (lin(v), ang(v), lin(m), ang(m));
    join(&(vw.cross(&mv) + vv.cross(&mw)), &vw.cross(&mw))
}

/// Force cross product `v ×* f` (twist on wrench).
#[inline(always)]
pub(crate) fn cross_force(v: &Vector6<f64>, f: &Vector6<f64>) -> Vector6<f64> {
    let (vv, vw, ff, fnn) = (lin(v), ang(v), lin(f), ang(f));
    join(&vw.cross(&ff), &(vw.cross(&fnn) + vv.cross(&ff)))
}

/// A rigid body's momentum `I v` (the inertia about the frame origin).
#[inline(always)]
pub(crate) fn rigid_mul(i: &SpatialInertia, v: &Vector6<f64>) -> Vector6<f64> {
    let (vv, vw) = (lin(v), ang(v));
    let h = &i.first_moment;
    join(
        &(vv * i.mass + vw.cross(h)),
        &(h.cross(&vv) + i.rot_origin * vw),
    )
}

/// The 6×6 matrix of a rigid-body inertia: `[[m 1, −[h]×], [[h]×, J]]`, `h = m c`.
#[inline(always)]
pub(crate) fn rigid_matrix(i: &SpatialInertia) -> Matrix6<f64> {
    let (h, m, j) = (&i.first_moment, i.mass, &i.rot_origin);
    // Column-major: column c is the momentum of a unit twist component c.
    #[rustfmt::skip]
    let columns = [
        m, 0.0, 0.0, 0.0, h.z, -h.y,
        0.0, m, 0.0, -h.z, 0.0, h.x,
        0.0, 0.0, m, h.y, -h.x, 0.0,
        0.0, -h.z, h.y, j[(0, 0)], j[(1, 0)], j[(2, 0)],
        h.z, 0.0, -h.x, j[(0, 1)], j[(1, 1)], j[(2, 1)],
        -h.y, h.x, 0.0, j[(0, 2)], j[(1, 2)], j[(2, 2)],
    ];
    Matrix6::from_column_slice(&columns)
}

/// `a += b`, element by element (inlined; nalgebra's `+=` on 6×6 is an out-of-line call).
#[inline(always)]
pub(crate) fn add_assign6(a: &mut Matrix6<f64>, b: &Matrix6<f64>) {
    for (x, y) in a.as_mut_slice().iter_mut().zip(b.as_slice()) {
        *x += y;
    }
}

/// The sum of two rigid-body inertias in one frame (a composite body).
#[inline(always)]
pub(crate) fn rigid_add(a: &mut SpatialInertia, b: &SpatialInertia) {
    a.mass += b.mass;
    a.first_moment += b.first_moment;
    a.rot_origin += b.rot_origin;
}

/// The Cholesky factor of a symmetric positive definite 6×6 matrix (only its lower triangle
/// is read): `L` with `L Lᵀ = a` and, in place of `L`'s diagonal, the reciprocals of it.
/// `None` unless every pivot is positive and finite.
#[inline(always)]
pub(crate) fn cholesky6(a: &Matrix6<f64>) -> Option<Matrix6<f64>> {
    let mut l = Matrix6::zeros();
    for j in 0..6 {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        if !(d > 0.0 && d.is_finite()) {
            return None;
        }
        let inv = 1.0 / d.sqrt();
        l[(j, j)] = inv;
        for i in j + 1..6 {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s * inv;
        }
    }
    Some(l)
}

/// Solves `a x = b` with the factor of [`cholesky6`].
#[inline(always)]
pub(crate) fn cholesky6_solve(l: &Matrix6<f64>, b: &Vector6<f64>) -> Vector6<f64> {
    let mut y = *b;
    for i in 0..6 {
        for k in 0..i {
            y[i] -= l[(i, k)] * y[k];
        }
        y[i] *= l[(i, i)];
    }
    for i in (0..6).rev() {
        for k in i + 1..6 {
            y[i] -= l[(k, i)] * y[k];
        }
        y[i] *= l[(i, i)];
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves_a_positive_definite_system() {
        let m = Matrix6::from_fn(|r, c| ((r * 7 + c * 3) % 5) as f64 * 0.3 - 0.5);
        let a = m * m.transpose() + Matrix6::identity() * 2.0;
        let b = Vector6::new(1.0, -2.0, 0.5, 3.0, 0.0, -1.0);
        let x = cholesky6_solve(&cholesky6(&a).unwrap(), &b);
        assert!((a * x - b).norm() < 1e-13);
        assert!(cholesky6(&(-a)).is_none());
    }

    #[test]
    fn rigid_products_match_the_matrix_and_the_twist_algebra() {
        use nalgebra::Matrix3;
        let i = SpatialInertia::from_com(
            3.0,
            &Vector3::new(0.2, -0.4, 1.1),
            &Matrix3::new(2.0, 0.1, 0.0, 0.1, 1.5, -0.2, 0.0, -0.2, 1.0),
        );
        let v = Vector6::new(0.3, -1.0, 0.2, 0.7, 0.1, -0.5);
        let t = Twist {
            v: lin(&v),
            w: ang(&v),
        };
        let h = i.momentum(&t);
        assert!((rigid_mul(&i, &v) - join(&h.f, &h.n)).norm() < 1e-14);
        assert!((rigid_matrix(&i) * v - rigid_mul(&i, &v)).norm() < 1e-14);
        let m = Vector6::new(-0.2, 0.4, 1.0, 0.0, 0.3, 0.9);
        let tm = Twist {
            v: lin(&m),
            w: ang(&m),
        };
        assert_eq!(cross_motion(&v, &m), twist6(&t.cross_motion(&tm)));
        let f = t.cross_force(&h);
        assert_eq!(cross_force(&v, &join(&h.f, &h.n)), join(&f.f, &f.n));
    }
}
