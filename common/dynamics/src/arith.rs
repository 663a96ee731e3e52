//! 3-vector and 3×3 arithmetic written with an explicit multiply-add, so the kernel can use
//! fused multiply-adds where the CPU has them and plain ones elsewhere.
//!
//! Rust never contracts `a * b + c` into an FMA on its own, and `f64::mul_add` without
//! hardware FMA is a slow library call. The hot passes are therefore generic over [`Fma`]:
//! the public entry points are compiled twice (multiversion) and pick [`Fused`] in the
//! AVX2 + FMA version and [`Separate`] in the baseline one. Results differ between the two
//! only in the last bits; one process always takes the same path.

use nalgebra::{Matrix3, Vector3};

/// How `a·b + c` is computed.
pub(crate) trait Fma: Copy + 'static {
    fn madd(a: f64, b: f64, c: f64) -> f64;
}

/// One rounding: the FMA instruction (only in code compiled with the `fma` target feature).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fused;

impl Fma for Fused {
    #[inline(always)]
    fn madd(a: f64, b: f64, c: f64) -> f64 {
        a.mul_add(b, c)
    }
}

/// Two roundings: a multiply and an add.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Separate;

impl Fma for Separate {
    #[inline(always)]
    fn madd(a: f64, b: f64, c: f64) -> f64 {
        a * b + c
    }
}

/// `m v`
#[inline(always)]
pub(crate) fn mv<F: Fma>(m: &Matrix3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    let row = |r: usize| F::madd(m[(r, 2)], v.z, F::madd(m[(r, 1)], v.y, m[(r, 0)] * v.x));
    Vector3::new(row(0), row(1), row(2))
}

/// `a b`
#[inline(always)]
pub(crate) fn mm<F: Fma>(a: &Matrix3<f64>, b: &Matrix3<f64>) -> Matrix3<f64> {
    let c0 = mv::<F>(a, &b.column(0).into_owned());
    let c1 = mv::<F>(a, &b.column(1).into_owned());
    let c2 = mv::<F>(a, &b.column(2).into_owned());
    Matrix3::from_columns(&[c0, c1, c2])
}

/// `a × b`
#[inline(always)]
pub(crate) fn cross<F: Fma>(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(
        F::madd(a.y, b.z, -(a.z * b.y)),
        F::madd(a.z, b.x, -(a.x * b.z)),
        F::madd(a.x, b.y, -(a.y * b.x)),
    )
}

/// `a · b`
#[inline(always)]
pub(crate) fn dot<F: Fma>(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    F::madd(a.z, b.z, F::madd(a.y, b.y, a.x * b.x))
}

/// `s x + y`
#[inline(always)]
pub(crate) fn axpy<F: Fma>(s: f64, x: &Vector3<f64>, y: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(
        F::madd(s, x.x, y.x),
        F::madd(s, x.y, y.y),
        F::madd(s, x.z, y.z),
    )
}

/// `a x + b y + z` for matrices
#[inline(always)]
pub(crate) fn lin2<F: Fma>(
    a: f64,
    x: &Matrix3<f64>,
    b: f64,
    y: &Matrix3<f64>,
    z: &Matrix3<f64>,
) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| F::madd(a, x[(r, c)], F::madd(b, y[(r, c)], z[(r, c)])))
}

/// `Σ x_k y_k` over two slices of equal length.
#[inline(always)]
pub(crate) fn dot_slices<F: Fma>(x: &[f64], y: &[f64]) -> f64 {
    x.iter()
        .zip(y)
        .fold(0.0, |acc, (a, b)| F::madd(*a, *b, acc))
}

/// `y ← y − f x` over two slices of equal length.
#[inline(always)]
pub(crate) fn sub_scaled<F: Fma>(y: &mut [f64], f: f64, x: &[f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi = F::madd(-f, *xi, *yi);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_helpers_are_the_plain_operations() {
        let a = Matrix3::new(0.3, -1.2, 2.0, 0.5, 0.7, -0.1, 1.1, 0.2, -0.9);
        let b = Matrix3::new(-0.4, 0.6, 1.3, 2.2, -0.8, 0.05, 0.9, 1.7, -1.1);
        let u = Vector3::new(0.25, -1.5, 0.75);
        let v = Vector3::new(-2.0, 0.5, 1.25);
        for (got, want) in [
            (mv::<Separate>(&a, &u), a * u),
            (mv::<Fused>(&a, &u), a * u),
            (cross::<Separate>(&u, &v), u.cross(&v)),
            (cross::<Fused>(&u, &v), u.cross(&v)),
            (axpy::<Fused>(1.5, &u, &v), u * 1.5 + v),
        ] {
            assert!((got - want).norm() <= 1e-14);
        }
        assert!((mm::<Fused>(&a, &b) - a * b).norm() <= 1e-14);
        assert!(
            (lin2::<Separate>(0.5, &a, -2.0, &b, &a) - (a * 0.5 + b * -2.0 + a)).norm() <= 1e-14
        );
        assert!((dot::<Fused>(&u, &v) - u.dot(&v)).abs() <= 1e-15);
        assert!((dot_slices::<Fused>(u.as_slice(), v.as_slice()) - u.dot(&v)).abs() <= 1e-15);
    }
}
