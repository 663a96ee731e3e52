//! Minimal spatial algebra, linear-first: twists `[v; ω]` (v the velocity of the frame
//! origin) and wrenches/momenta `[f; n]` (n the moment about the frame origin).

use nalgebra::{Matrix3, Vector3};

/// A twist: linear velocity of the frame origin (m/s) and angular velocity (rad/s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Twist {
    pub v: Vector3<f64>,
    pub w: Vector3<f64>,
}

/// A wrench or momentum: force (N) or linear momentum, and moment about the frame origin.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wrench {
    pub f: Vector3<f64>,
    pub n: Vector3<f64>,
}

impl Twist {
    pub const ZERO: Twist = Twist {
        v: Vector3::new(0.0, 0.0, 0.0),
        w: Vector3::new(0.0, 0.0, 0.0),
    };
    /// Motion cross product `self × m`.
    #[inline]
    pub fn cross_motion(&self, m: &Twist) -> Twist {
        Twist {
            v: self.w.cross(&m.v) + self.v.cross(&m.w),
            w: self.w.cross(&m.w),
        }
    }
    /// Force cross product `self ×* f`.
    #[inline]
    pub fn cross_force(&self, f: &Wrench) -> Wrench {
        Wrench {
            f: self.w.cross(&f.f),
            n: self.w.cross(&f.n) + self.v.cross(&f.f),
        }
    }
    /// Power pairing `twist · wrench`.
    #[inline]
    pub fn dot(&self, f: &Wrench) -> f64 {
        self.v.dot(&f.f) + self.w.dot(&f.n)
    }
    #[inline]
    pub fn scaled(&self, s: f64) -> Twist {
        Twist {
            v: self.v * s,
            w: self.w * s,
        }
    }
}

impl std::ops::Add for Twist {
    type Output = Twist;
    fn add(self, o: Twist) -> Twist {
        Twist {
            v: self.v + o.v,
            w: self.w + o.w,
        }
    }
}

impl std::ops::AddAssign for Wrench {
    fn add_assign(&mut self, o: Wrench) {
        self.f += o.f;
        self.n += o.n;
    }
}

/// The pose of a child frame C in a parent frame P: `x_P = rot · x_C + pos`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// C's axes in P's axes.
    pub rot: Matrix3<f64>,
    /// C's origin in P (m).
    pub pos: Vector3<f64>,
}

impl Placement {
    pub const IDENTITY: Placement = Placement {
        rot: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        pos: Vector3::new(0.0, 0.0, 0.0),
    };
    /// A twist given in P, expressed in C.
    #[inline]
    pub fn twist_to_child(&self, t: &Twist) -> Twist {
        Twist {
            v: self.rot.tr_mul(&(t.v + t.w.cross(&self.pos))),
            w: self.rot.tr_mul(&t.w),
        }
    }
    /// A wrench given in C, expressed in P.
    #[inline]
    pub fn wrench_to_parent(&self, f: &Wrench) -> Wrench {
        let f_p = self.rot * f.f;
        Wrench {
            f: f_p,
            n: self.rot * f.n + self.pos.cross(&f_p),
        }
    }
}

/// A rigid body's spatial inertia in its own frame, kept as mass, first moment and the
/// rotational inertia about the frame origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialInertia {
    /// kg
    pub mass: f64,
    /// mass × centre of mass (kg·m)
    pub first_moment: Vector3<f64>,
    /// about the frame origin (kg·m²)
    pub rot_origin: Matrix3<f64>,
}

impl SpatialInertia {
    /// From mass, centre of mass and inertia about the centre of mass (same frame).
    #[inline(always)]
    pub fn from_com(mass: f64, com: &Vector3<f64>, inertia_com: &Matrix3<f64>) -> Self {
        SpatialInertia {
            mass,
            first_moment: com * mass,
            rot_origin: inertia_com
                + mass * (Matrix3::identity() * com.norm_squared() - com * com.transpose()),
        }
    }
    /// Momentum of the body moving with twist `t`.
    #[inline(always)]
    pub fn momentum(&self, t: &Twist) -> Wrench {
        Wrench {
            f: t.v * self.mass + t.w.cross(&self.first_moment),
            n: self.first_moment.cross(&t.v) + self.rot_origin * t.w,
        }
    }
}
