//! Spatial algebra in Featherstone's notation, with vectors ordered (linear, angular) as in
//! Pinocchio. Everything here is small, `Copy` and allocation-free.
//!
//! Unless a doc says otherwise, spatial vectors are expressed in the world frame and taken
//! about the world origin: a motion `(lin, ang)` means the body's angular velocity `ang` and
//! the velocity `lin` of the body point that currently sits at the world origin.

use nalgebra::{Matrix3, Vector3};

use crate::lane::Lane;

/// A rigid transform. Maps child coordinates to parent coordinates:
/// `x_parent = rotation * x_child + translation`.
///
/// `T` is `f64`, or [`crate::F64x4`] for four poses side by side (see [`crate::Lane`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose<T: Lane = f64> {
    pub rotation: Matrix3<T>,
    pub translation: Vector3<T>,
}

impl Default for Pose {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Pose {
    pub const IDENTITY: Pose = Pose {
        rotation: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        translation: Vector3::new(0.0, 0.0, 0.0),
    };

    /// URDF convention: `rpy` are fixed-axis roll, pitch, yaw, i.e. `R = Rz(y) Ry(p) Rx(r)`.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        Self::new(rpy_to_matrix(rpy), Vector3::from(xyz))
    }
}

impl<T: Lane> Pose<T> {
    #[inline(always)]
    pub fn new(rotation: Matrix3<T>, translation: Vector3<T>) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// The identity in every lane.
    #[inline(always)]
    pub fn identity() -> Self {
        Self::new(Matrix3::identity(), Vector3::zeros())
    }

    /// `pose` in every lane.
    #[inline(always)]
    pub fn splat(pose: &Pose) -> Self {
        Self::new(
            T::splat_matrix(&pose.rotation),
            T::splat_vector(&pose.translation),
        )
    }

    /// Lane `k`'s pose.
    #[inline(always)]
    pub fn lane(&self, k: usize) -> Pose {
        // Entry by entry from the lanes in place: `map` copied the whole four-lane matrix
        // through the stack for each lane taken out.
        Pose::new(
            Matrix3::from_fn(|r, c| self.rotation[(r, c)].lane(k)),
            Vector3::from_fn(|r, _| self.translation[r].lane(k)),
        )
    }

    /// `self * other`: first `other` (grandchild -> child), then `self` (child -> parent).
    #[inline(always)]
    pub fn compose(&self, other: &Pose<T>) -> Pose<T> {
        Pose {
            rotation: self.rotation * other.rotation,
            translation: self.rotation * other.translation + self.translation,
        }
    }

    #[inline(always)]
    pub fn inverse(&self) -> Pose<T> {
        let rt = self.rotation.transpose();
        Pose {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }

    #[inline(always)]
    pub fn transform_point(&self, p: &Vector3<T>) -> Vector3<T> {
        self.rotation * p + self.translation
    }
}

/// `R = Rz(yaw) Ry(pitch) Rx(roll)`.
pub fn rpy_to_matrix(rpy: [f64; 3]) -> Matrix3<f64> {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// Rotation by `angle` (rad) about the unit vector `axis` (Rodrigues).
#[inline(always)]
pub fn axis_angle<T: Lane>(axis: &Vector3<T>, angle: T) -> Matrix3<T> {
    let (s, c) = angle.lane_sin_cos();
    axis_angle_sin_cos(axis, s, c)
}

/// [`axis_angle`] from the angle's sine and cosine.
#[inline(always)]
pub(crate) fn axis_angle_sin_cos<T: Lane>(axis: &Vector3<T>, s: T, c: T) -> Matrix3<T> {
    let t = T::one() - c;
    let (x, y, z) = (axis.x, axis.y, axis.z);
    Matrix3::new(
        t * x * x + c,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        t * y * y + c,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        t * z * z + c,
    )
}

/// Skew-symmetric matrix: `skew(a) * b = a × b`.
#[inline(always)]
pub fn skew<T: Lane>(a: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -a.z, a.y, a.z, z, -a.x, -a.y, a.x, z)
}

/// A spatial motion vector (twist or spatial acceleration).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion<T: Lane = f64> {
    pub lin: Vector3<T>,
    pub ang: Vector3<T>,
}

impl Motion {
    pub const ZERO: Motion = Motion {
        lin: Vector3::new(0.0, 0.0, 0.0),
        ang: Vector3::new(0.0, 0.0, 0.0),
    };
}

impl<T: Lane> Motion<T> {
    /// Zero in every lane.
    #[inline(always)]
    pub fn zero() -> Self {
        Self::new(Vector3::zeros(), Vector3::zeros())
    }

    /// Lane `k`'s motion.
    #[inline(always)]
    pub fn lane(&self, k: usize) -> Motion {
        Motion::new(
            Vector3::from_fn(|r, _| self.lin[r].lane(k)),
            Vector3::from_fn(|r, _| self.ang[r].lane(k)),
        )
    }

    #[inline(always)]
    pub fn new(lin: Vector3<T>, ang: Vector3<T>) -> Self {
        Self { lin, ang }
    }

    /// Motion cross product `self × m` (derivative of `m` moving with velocity `self`).
    #[inline(always)]
    pub fn cross(&self, m: &Motion<T>) -> Motion<T> {
        Motion {
            lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang),
            ang: self.ang.cross(&m.ang),
        }
    }

    /// Force cross product `self ×* f`.
    #[inline(always)]
    pub fn cross_force(&self, f: &Wrench<T>) -> Wrench<T> {
        Wrench {
            force: self.ang.cross(&f.force),
            torque: self.ang.cross(&f.torque) + self.lin.cross(&f.force),
        }
    }

    /// Power pairing `self · f`.
    #[inline(always)]
    pub fn dot(&self, f: &Wrench<T>) -> T {
        self.lin.dot(&f.force) + self.ang.dot(&f.torque)
    }

    /// Velocity of the body point `p` (world coordinates) for this world-origin twist.
    #[inline(always)]
    pub fn point_velocity(&self, p: &Vector3<T>) -> Vector3<T> {
        self.lin + self.ang.cross(p)
    }

    #[inline(always)]
    pub fn scale(&self, s: T) -> Motion<T> {
        Motion {
            lin: self.lin * s,
            ang: self.ang * s,
        }
    }
}

impl<T: Lane> std::ops::Add for Motion<T> {
    type Output = Motion<T>;
    #[inline(always)]
    fn add(self, o: Motion<T>) -> Motion<T> {
        Motion {
            lin: self.lin + o.lin,
            ang: self.ang + o.ang,
        }
    }
}

impl<T: Lane> std::ops::AddAssign for Motion<T> {
    #[inline(always)]
    fn add_assign(&mut self, o: Motion<T>) {
        self.lin += o.lin;
        self.ang += o.ang;
    }
}

/// A spatial force: `force` (N) and `torque` (N·m) about the reference point (by default the
/// world origin).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wrench<T: Lane = f64> {
    pub force: Vector3<T>,
    pub torque: Vector3<T>,
}

impl Wrench {
    pub const ZERO: Wrench = Wrench {
        force: Vector3::new(0.0, 0.0, 0.0),
        torque: Vector3::new(0.0, 0.0, 0.0),
    };
}

impl<T: Lane> Wrench<T> {
    pub fn new(force: Vector3<T>, torque: Vector3<T>) -> Self {
        Self { force, torque }
    }

    /// Zero in every lane.
    #[inline(always)]
    pub fn zero() -> Self {
        Self::new(Vector3::zeros(), Vector3::zeros())
    }

    #[inline(always)]
    pub fn scale(&self, s: T) -> Wrench<T> {
        Wrench {
            force: self.force * s,
            torque: self.torque * s,
        }
    }

    /// A pure force `force` (world frame, N) applied at the world point `point` (m), as a
    /// wrench about the world origin.
    #[inline(always)]
    pub fn at_point(force: Vector3<T>, point: Vector3<T>) -> Self {
        Self {
            force,
            torque: point.cross(&force),
        }
    }
}

impl<T: Lane> std::ops::Add for Wrench<T> {
    type Output = Wrench<T>;
    #[inline(always)]
    fn add(self, o: Wrench<T>) -> Wrench<T> {
        Wrench {
            force: self.force + o.force,
            torque: self.torque + o.torque,
        }
    }
}

impl<T: Lane> std::ops::Sub for Wrench<T> {
    type Output = Wrench<T>;
    #[inline(always)]
    fn sub(self, o: Wrench<T>) -> Wrench<T> {
        Wrench {
            force: self.force - o.force,
            torque: self.torque - o.torque,
        }
    }
}

impl<T: Lane> std::ops::AddAssign for Wrench<T> {
    #[inline(always)]
    fn add_assign(&mut self, o: Wrench<T>) {
        self.force += o.force;
        self.torque += o.torque;
    }
}

/// Rigid-body inertia in the compact form used by RNEA and CRBA: mass `m`, first moment
/// `h = m c` (c the centre of mass) and the rotational inertia `i_o` about the reference
/// point (not about the centre of mass). With this form `I * (v, w) = (m v - h × w,
/// i_o w + h × v)`, and adding two inertias at the same reference point is a plain sum.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Inertia<T: Lane = f64> {
    pub mass: T,
    pub h: Vector3<T>,
    pub i_o: Matrix3<T>,
}

impl Inertia {
    pub const ZERO: Inertia = Inertia {
        mass: 0.0,
        h: Vector3::new(0.0, 0.0, 0.0),
        i_o: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// From mass (kg), centre of mass `com` (m) and rotational inertia about the centre of
    /// mass `i_com` (kg·m²), all in the same frame.
    pub fn from_com(mass: f64, com: Vector3<f64>, i_com: Matrix3<f64>) -> Self {
        let h = com * mass;
        let sc = skew(&com);
        Self {
            mass,
            h,
            i_o: i_com - sc * sc * mass,
        }
    }

    pub fn com(&self) -> Vector3<f64> {
        if self.mass > 0.0 {
            self.h / self.mass
        } else {
            Vector3::zeros()
        }
    }

    /// Rotational inertia about the centre of mass.
    pub fn i_com(&self) -> Matrix3<f64> {
        let c = self.com();
        let sc = skew(&c);
        self.i_o + sc * sc * self.mass
    }
}

impl<T: Lane> Inertia<T> {
    /// Zero in every lane.
    #[inline(always)]
    pub fn zero() -> Self {
        Self {
            mass: T::zero(),
            h: Vector3::zeros(),
            i_o: Matrix3::zeros(),
        }
    }

    /// `inertia` in every lane.
    #[inline(always)]
    pub fn splat(inertia: &Inertia) -> Self {
        Self {
            mass: T::splat(inertia.mass),
            h: T::splat_vector(&inertia.h),
            i_o: T::splat_matrix(&inertia.i_o),
        }
    }

    #[inline(always)]
    pub fn mul(&self, m: &Motion<T>) -> Wrench<T> {
        Wrench {
            force: m.lin * self.mass - self.h.cross(&m.ang),
            torque: self.i_o * m.ang + self.h.cross(&m.lin),
        }
    }

    /// Expresses an inertia given in a child frame in the parent frame of `pose`.
    ///
    /// Written out entry by entry: the rotated tensor R I Rᵀ and the parallel-axis shift
    /// are symmetric, so only six entries of each are computed. This runs once per body in
    /// every dynamics call.
    #[inline(always)]
    pub fn transform(&self, pose: &Pose<T>) -> Inertia<T> {
        let r = &pose.rotation;
        let p = &pose.translation;
        let m = self.mass;
        let h = r * self.h;
        let ri = r * self.i_o;
        let rot = |a: usize, b: usize| {
            ri[(a, 0)] * r[(b, 0)] + ri[(a, 1)] * r[(b, 1)] + ri[(a, 2)] * r[(b, 2)]
        };
        // i_p = R i_o Rᵀ − [h][p] − [p][h] − m [p][p], with [a][b] = b aᵀ − (a·b) 1:
        // entry (a, b) = rot(a, b) − p_a h_b − h_a p_b − m p_a p_b + δ_ab (2 h·p + m p·p).
        let diag = T::splat(2.0) * h.dot(p) + m * p.dot(p);
        let shift = |a: usize, b: usize| -p[a] * h[b] - h[a] * p[b] - m * p[a] * p[b];
        let xx = rot(0, 0) + shift(0, 0) + diag;
        let yy = rot(1, 1) + shift(1, 1) + diag;
        let zz = rot(2, 2) + shift(2, 2) + diag;
        let xy = rot(0, 1) + shift(0, 1);
        let xz = rot(0, 2) + shift(0, 2);
        let yz = rot(1, 2) + shift(1, 2);
        Inertia {
            mass: m,
            h: h + p * m,
            i_o: Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz),
        }
    }

    /// Kinetic energy `½ vᵀ I v` for a twist about the same reference point.
    #[inline(always)]
    pub fn kinetic_energy(&self, v: &Motion<T>) -> T {
        T::splat(0.5) * v.dot(&self.mul(v))
    }
}

impl<T: Lane> std::ops::Add for Inertia<T> {
    type Output = Inertia<T>;
    #[inline(always)]
    fn add(self, o: Inertia<T>) -> Inertia<T> {
        Inertia {
            mass: self.mass + o.mass,
            h: self.h + o.h,
            i_o: self.i_o + o.i_o,
        }
    }
}

impl<T: Lane> std::ops::AddAssign for Inertia<T> {
    #[inline(always)]
    fn add_assign(&mut self, o: Inertia<T>) {
        self.mass += o.mass;
        self.h += o.h;
        self.i_o += o.i_o;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpy_matches_composed_axis_rotations() {
        let rpy = [0.3, -0.7, 1.9];
        let ex = Vector3::x();
        let ey = Vector3::y();
        let ez = Vector3::z();
        let expected = axis_angle(&ez, rpy[2]) * axis_angle(&ey, rpy[1]) * axis_angle(&ex, rpy[0]);
        assert!((rpy_to_matrix(rpy) - expected).norm() < 1e-14);
    }

    #[test]
    fn inertia_transform_keeps_mass_and_moves_com() {
        let i = Inertia::from_com(
            2.0,
            Vector3::new(0.1, 0.2, 0.3),
            Matrix3::new(0.3, 0.01, 0.02, 0.01, 0.4, 0.03, 0.02, 0.03, 0.5),
        );
        let pose = Pose::new(
            axis_angle(&Vector3::new(1.0, 2.0, 3.0).normalize(), 0.8),
            Vector3::new(-0.5, 0.4, 1.0),
        );
        let t = i.transform(&pose);
        assert_eq!(t.mass, 2.0);
        assert!((t.com() - pose.transform_point(&i.com())).norm() < 1e-14);
        let expected = pose.rotation * i.i_com() * pose.rotation.transpose();
        assert!((t.i_com() - expected).norm() < 1e-13);
    }

    #[test]
    fn force_cross_is_dual_of_motion_cross() {
        // (v × m) · f = -m · (v ×* f)
        let v = Motion::new(Vector3::new(1.0, -2.0, 0.5), Vector3::new(0.3, 0.1, -0.7));
        let m = Motion::new(Vector3::new(-0.4, 0.9, 1.5), Vector3::new(2.0, -1.0, 0.2));
        let f = Wrench::new(Vector3::new(0.6, 0.2, -1.1), Vector3::new(-0.3, 0.8, 0.4));
        let lhs = v.cross(&m).dot(&f);
        let rhs = -m.dot(&v.cross_force(&f));
        assert!((lhs - rhs).abs() < 1e-13);
    }
}
