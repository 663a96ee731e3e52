//! Spatial algebra on 6-vectors for the articulated passes, linear-first (`[v; ω]` twists,
//! `[f; n]` wrenches), all in one frame: the spacecraft frame at the instant of evaluation.
//! Generic over [`Fma`] like the kernel's 3-vector arithmetic (`crate::arith`): fused
//! multiply-adds in the AVX2 + FMA build, plain ones in the baseline.

use nalgebra::{Matrix6, Vector3, Vector6};

use crate::arith::{Fma, axpy, cross};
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
pub(crate) fn cross_motion<F: Fma>(v: &Vector6<f64>, m: &Vector6<f64>) -> Vector6<f64> {
    let (vv, vw, mv, mw) = (lin(v), ang(v), lin(m), ang(m));
    join(
        &(cross::<F>(&vw, &mv) + cross::<F>(&vv, &mw)),
        &cross::<F>(&vw, &mw),
    )
}

/// Force cross product `v ×* f` (twist on wrench).
#[inline(always)]
pub(crate) fn cross_force<F: Fma>(v: &Vector6<f64>, f: &Vector6<f64>) -> Vector6<f64> {
    let (vv, vw, ff, fnn) = (lin(v), ang(v), lin(f), ang(f));
    join(
        &cross::<F>(&vw, &ff),
        &(cross::<F>(&vw, &fnn) + cross::<F>(&vv, &ff)),
    )
}

/// A rigid body's momentum `I v` (the inertia about the frame origin).
#[inline(always)]
pub(crate) fn rigid_mul<F: Fma>(i: &SpatialInertia, v: &Vector6<f64>) -> Vector6<f64> {
    let (vv, vw) = (lin(v), ang(v));
    let h = &i.first_moment;
    let j = &i.rot_origin;
    let lin = axpy::<F>(i.mass, &vv, &cross::<F>(&vw, h));
    let c = cross::<F>(h, &vv);
    let row = |r: usize| {
        F::madd(
            j[(r, 2)],
            vw.z,
            F::madd(j[(r, 1)], vw.y, F::madd(j[(r, 0)], vw.x, c[r])),
        )
    };
    join(&lin, &Vector3::new(row(0), row(1), row(2)))
}

/// `a · b` of two 6-vectors (two chains of three, for latency).
#[inline(always)]
pub(crate) fn dot6<F: Fma>(a: &Vector6<f64>, b: &Vector6<f64>) -> f64 {
    let x = F::madd(a[2], b[2], F::madd(a[1], b[1], a[0] * b[0]));
    let y = F::madd(a[5], b[5], F::madd(a[4], b[4], a[3] * b[3]));
    x + y
}

/// `s x + y` of 6-vectors.
#[inline(always)]
pub(crate) fn axpy6<F: Fma>(s: f64, x: &Vector6<f64>, y: &Vector6<f64>) -> Vector6<f64> {
    Vector6::from_fn(|r, _| F::madd(s, x[r], y[r]))
}

/// `m v` for a 6×6 matrix (column by column, so the rows run side by side).
#[inline(always)]
pub(crate) fn mul6<F: Fma>(m: &Matrix6<f64>, v: &Vector6<f64>) -> Vector6<f64> {
    let mut out = m.column(0) * v[0];
    for c in 1..6 {
        for r in 0..6 {
            out[r] = F::madd(m[(r, c)], v[c], out[r]);
        }
    }
    out
}

/// `m ← m − α u uᵀ` (a symmetric rank-one update, the whole matrix).
#[inline(always)]
pub(crate) fn sub_outer6<F: Fma>(m: &mut Matrix6<f64>, alpha: f64, u: &Vector6<f64>) {
    for c in 0..6 {
        let s = -alpha * u[c];
        for r in 0..6 {
            m[(r, c)] = F::madd(s, u[r], m[(r, c)]);
        }
    }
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
pub(crate) fn cholesky6<F: Fma>(a: &Matrix6<f64>) -> Option<Matrix6<f64>> {
    let mut l = Matrix6::<f64>::zeros();
    for j in 0..6 {
        let mut d = a[(j, j)];
        for k in 0..j {
            d = F::madd(-l[(j, k)], l[(j, k)], d);
        }
        if !(d > 0.0 && d.is_finite()) {
            return None;
        }
        let inv = 1.0 / d.sqrt();
        l[(j, j)] = inv;
        for i in j + 1..6 {
            let mut s = a[(i, j)];
            for k in 0..j {
                s = F::madd(-l[(i, k)], l[(j, k)], s);
            }
            l[(i, j)] = s * inv;
        }
    }
    Some(l)
}

/// Solves `a x = b` with the factor of [`cholesky6`].
#[inline(always)]
pub(crate) fn cholesky6_solve<F: Fma>(l: &Matrix6<f64>, b: &Vector6<f64>) -> Vector6<f64> {
    let mut y = *b;
    for i in 0..6 {
        for k in 0..i {
            y[i] = F::madd(-l[(i, k)], y[k], y[i]);
        }
        y[i] *= l[(i, i)];
    }
    for i in (0..6).rev() {
        for k in i + 1..6 {
            y[i] = F::madd(-l[(k, i)], y[k], y[i]);
        }
        y[i] *= l[(i, i)];
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arith::{Fused, Separate};

    #[test]
    fn cholesky_solves_a_positive_definite_system() {
        let m = Matrix6::from_fn(|r, c| ((r * 7 + c * 3) % 5) as f64 * 0.3 - 0.5);
        let a = m * m.transpose() + Matrix6::identity() * 2.0;
        let b = Vector6::new(1.0, -2.0, 0.5, 3.0, 0.0, -1.0);
        let x = cholesky6_solve::<Fused>(&cholesky6::<Fused>(&a).unwrap(), &b);
        assert!((a * x - b).norm() < 1e-13);
        assert!(cholesky6::<Separate>(&(-a)).is_none());
        let y = cholesky6_solve::<Separate>(&cholesky6::<Separate>(&a).unwrap(), &b);
        assert!((a * y - b).norm() < 1e-13);
    }

    fn close(a: &Vector6<f64>, b: &Vector6<f64>) -> bool {
        (a - b).norm() <= 1e-14 * (1.0 + b.norm())
    }

    /// Each product, fused and not, against nalgebra's matrices and the 3-vector twist
    /// algebra of `crate::spatial` (exactly, where the operations are the same).
    fn products_match<F: Fma>() {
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
        assert!((rigid_mul::<F>(&i, &v) - join(&h.f, &h.n)).norm() < 1e-14);
        assert!((rigid_matrix(&i) * v - rigid_mul::<F>(&i, &v)).norm() < 1e-14);
        let m = Vector6::new(-0.2, 0.4, 1.0, 0.0, 0.3, 0.9);
        let tm = Twist {
            v: lin(&m),
            w: ang(&m),
        };
        assert!(close(
            &cross_motion::<F>(&v, &m),
            &twist6(&t.cross_motion(&tm))
        ));
        let f = t.cross_force(&h);
        assert!(close(
            &cross_force::<F>(&v, &join(&h.f, &h.n)),
            &join(&f.f, &f.n)
        ));
        assert!((dot6::<F>(&v, &m) - v.dot(&m)).abs() < 1e-15);
        assert!(close(&axpy6::<F>(-0.7, &v, &m), &(v * -0.7 + m)));
        let general = Matrix6::from_fn(|r, c| ((r * 5 + c * 11) % 7) as f64 * 0.25 - 0.8);
        assert!(close(&mul6::<F>(&general, &v), &(general * v)));
        let mut updated = general;
        sub_outer6::<F>(&mut updated, 0.3, &m);
        let expected = general - m * m.transpose() * 0.3;
        assert!((updated - expected).norm() < 1e-14);
    }

    #[test]
    fn rigid_products_match_the_matrix_and_the_twist_algebra() {
        products_match::<Separate>();
        products_match::<Fused>();
        // Without fusing, the cross products are nalgebra's bit for bit.
        let (v, m) = (
            Vector6::new(0.3, -1.0, 0.2, 0.7, 0.1, -0.5),
            Vector6::new(-0.2, 0.4, 1.0, 0.0, 0.3, 0.9),
        );
        let (t, tm) = (
            Twist {
                v: lin(&v),
                w: ang(&v),
            },
            Twist {
                v: lin(&m),
                w: ang(&m),
            },
        );
        assert_eq!(
            cross_motion::<Separate>(&v, &m),
            twist6(&t.cross_motion(&tm))
        );
        let i = SpatialInertia::from_com(
            3.0,
            &Vector3::new(0.2, -0.4, 1.1),
            &nalgebra::Matrix3::new(2.0, 0.1, 0.0, 0.1, 1.5, -0.2, 0.0, -0.2, 1.0),
        );
        let h = i.momentum(&t);
        let f = t.cross_force(&h);
        assert_eq!(
            cross_force::<Separate>(&v, &join(&h.f, &h.n)),
            join(&f.f, &f.n)
        );
    }
}
