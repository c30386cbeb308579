//! Rigid transforms and rotations about an axis (nalgebra fixed-size types).

use nalgebra::{Matrix3, Vector3};

/// A 3-vector of `f64`.
pub(crate) type Vec3 = Vector3<f64>;
/// A 3×3 matrix of `f64`.
pub(crate) type Mat3 = Matrix3<f64>;

/// A rigid transform `X_AB`: maps coordinates in frame B to frame A, `p_A = R·p_B + p`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Transform {
    /// Orientation of B in A (columns: B's axes expressed in A).
    pub r: Mat3,
    /// Origin of B expressed in A.
    pub p: Vec3,
}

impl Transform {
    /// The identity.
    pub const IDENTITY: Transform = Transform {
        r: Mat3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        p: Vec3::new(0.0, 0.0, 0.0),
    };

    /// OpenSim's offset-frame convention: `orientation` is a body-fixed x-y-z rotation sequence
    /// (`R = Rx(θx)·Ry(θy)·Rz(θz)`), `translation` the origin in the parent.
    pub fn from_xyz(orientation: [f64; 3], translation: [f64; 3]) -> Transform {
        let r = rotation_about(&Vec3::x(), orientation[0])
            * rotation_about(&Vec3::y(), orientation[1])
            * rotation_about(&Vec3::z(), orientation[2]);
        Transform {
            r,
            p: Vec3::from(translation),
        }
    }

    /// `self · other` (`X_AC = X_AB · X_BC`).
    #[inline]
    pub fn compose(&self, other: &Transform) -> Transform {
        Transform {
            r: self.r * other.r,
            p: self.r * other.p + self.p,
        }
    }

    /// The inverse transform (`X_BA`).
    #[inline]
    pub fn inverse(&self) -> Transform {
        let rt = self.r.transpose();
        Transform {
            r: rt,
            p: -(rt * self.p),
        }
    }

    /// Maps a point.
    #[inline]
    pub fn apply(&self, point: &Vec3) -> Vec3 {
        self.r * point + self.p
    }
}

/// The rotation matrix of a right-handed rotation by `angle` about the unit vector `axis`
/// (Rodrigues' formula, as Simbody's `Rotation(angle, UnitVec3)`).
#[inline]
pub(crate) fn rotation_about(axis: &Vec3, angle: f64) -> Mat3 {
    if angle == 0.0 {
        return Mat3::identity();
    }
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    let (x, y, z) = (axis.x, axis.y, axis.z);
    Mat3::new(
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

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn rotation_about_z_is_the_usual_one() {
        let r = rotation_about(&Vec3::z(), 0.3);
        let (s, c) = 0.3f64.sin_cos();
        assert_relative_eq!(
            r,
            Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
            epsilon = 1e-15
        );
        let axis = Vec3::new(1.0, 2.0, -0.5).normalize();
        let r = rotation_about(&axis, 1.1);
        assert_relative_eq!(r * axis, axis, epsilon = 1e-15);
        assert_relative_eq!(r.transpose() * r, Mat3::identity(), epsilon = 1e-15);
        assert_relative_eq!(r.determinant(), 1.0, epsilon = 1e-15);
    }

    #[test]
    fn compose_and_inverse() {
        let a = Transform::from_xyz([0.1, -0.2, 0.3], [1.0, 2.0, 3.0]);
        let b = Transform::from_xyz([0.5, 0.0, -0.1], [-0.3, 0.2, 0.0]);
        let p = Vec3::new(0.2, -0.7, 1.5);
        assert_relative_eq!(
            a.compose(&b).apply(&p),
            a.apply(&b.apply(&p)),
            epsilon = 1e-14
        );
        assert_relative_eq!(a.inverse().apply(&a.apply(&p)), p, epsilon = 1e-14);
        let x = Transform::from_xyz([0.4, 0.0, 0.0], [0.0; 3]);
        assert_relative_eq!(x.r, rotation_about(&Vec3::x(), 0.4), epsilon = 1e-15);
    }
}
