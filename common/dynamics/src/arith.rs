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

/// `(sin x, cos x)`, inlined: Cody–Waite reduction by π/2 and the fdlibm/musl minimax
/// kernels on [−π/4, π/4], for |x| < 1e5 (rad); anything else (large or not finite) goes
/// to the C library.
///
/// Hand-written because the per-cycle evaluation needs one sine and cosine per revolute
/// joint and the library call was 15 % of it (≈20 ns each, not inlined, not overlapped):
/// inlined, the joints' evaluations are independent and the CPU runs them side by side.
/// Accurate to ~1 ulp of 1 in absolute terms (the test compares it with the library over
/// the whole range); the argument's reduction is exact to that level for |x| < 2²⁰·π/2.
#[inline(always)]
#[allow(clippy::excessive_precision)] // fdlibm's constants verbatim, to be compared with it
pub(crate) fn sin_cos<F: Fma>(x: f64) -> (f64, f64) {
    // fdlibm: π/2 split as a 33-bit head (its products with |n| < 2²⁰ are exact) and a tail.
    const PIO2_HEAD: f64 = 1.570_796_326_734_125_614_17e+00;
    const PIO2_TAIL: f64 = 6.077_100_506_506_192_249_32e-11;
    // Adding and subtracting 1.5·2⁵² rounds to the nearest integer without a libm call.
    const TO_INT: f64 = 1.5 / f64::EPSILON;
    const S: [f64; 6] = [
        -1.666_666_666_666_663_243_48e-01,
        8.333_333_333_322_489_461_24e-03,
        -1.984_126_982_985_794_931_34e-04,
        2.755_731_370_707_006_767_89e-06,
        -2.505_076_025_340_686_341_95e-08,
        1.589_690_995_211_550_102_21e-10,
    ];
    const C: [f64; 6] = [
        4.166_666_666_666_660_190_37e-02,
        -1.388_888_888_887_410_957_49e-03,
        2.480_158_728_947_672_941_78e-05,
        -2.755_731_435_139_066_330_35e-07,
        2.087_572_321_298_174_827_90e-09,
        -1.135_964_755_778_819_482_65e-11,
    ];
    if x.is_nan() || x.abs() >= 1e5 {
        return x.sin_cos();
    }
    let quadrants = F::madd(x, core::f64::consts::FRAC_2_PI, TO_INT) - TO_INT;
    let y = F::madd(-quadrants, PIO2_TAIL, F::madd(-quadrants, PIO2_HEAD, x));
    let z = y * y;
    let w = z * z;
    let sin_r = F::madd(z, F::madd(z, F::madd(z, S[5], S[4]), S[3]), S[2]);
    let sin_y = F::madd(z * y, F::madd(z, sin_r, S[1]) * z + S[0], y);
    let cos_r = F::madd(
        w * w,
        F::madd(z, C[5], C[4]),
        z * F::madd(z, F::madd(z, C[3], C[2]), C[1]),
    );
    let cos_r = cos_r + C[0];
    let half_z = 0.5 * z;
    let one_minus = 1.0 - half_z;
    let cos_y = one_minus + (((1.0 - one_minus) - half_z) + z * z * cos_r);
    let n = quadrants as i64;
    let (s, c) = if n & 1 == 0 {
        (sin_y, cos_y)
    } else {
        (cos_y, -sin_y)
    };
    if n & 2 == 0 { (s, c) } else { (-s, -c) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inlined_sine_and_cosine_agree_with_the_c_library() {
        let mut worst = [0.0f64; 2];
        let mut check = |x: f64| {
            let want = x.sin_cos();
            for (got, k) in [(sin_cos::<Separate>(x), 0), (sin_cos::<Fused>(x), 1)] {
                let err = (got.0 - want.0).abs().max((got.1 - want.1).abs());
                assert!(err <= 2.0 * f64::EPSILON, "x = {x:e}: {got:?} vs {want:?}");
                worst[k] = worst[k].max(err);
            }
        };
        // dense over a few turns, the multiples of π/4 and their neighbours, the range ends
        for i in -400_000..=400_000 {
            check(i as f64 * 5e-5);
        }
        for k in -64..=64 {
            let x = k as f64 * core::f64::consts::FRAC_PI_4;
            for d in [-1e-9, -1e-15, 0.0, 1e-15, 1e-9] {
                check(x + d);
                check(f64::from_bits(x.to_bits() + 1) + d);
            }
        }
        let mut u = 0x2545_f491_4f6c_dd1d_u64;
        for _ in 0..200_000 {
            u ^= u << 13;
            u ^= u >> 7;
            u ^= u << 17;
            check((u >> 11) as f64 / (1u64 << 53) as f64 * 2e5 - 1e5);
        }
        for x in [0.0, -0.0, 1e-300, 99_999.9, 1e5, -1e5, 1e12, f64::MAX] {
            check(x);
        }
        assert!(sin_cos::<Fused>(f64::NAN).0.is_nan());
        assert!(sin_cos::<Fused>(f64::INFINITY).1.is_nan());
        eprintln!(
            "largest difference from the C library: {:e}, {:e} (fused)",
            worst[0], worst[1]
        );
    }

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
