//! Quaternions of rotations about axes, straight from the half-angles: one inlined
//! `sin`/`cos` ([`super::sincos`]) per axis, no rotation matrix in between.
//!
//! Why: an exporter needs a joint's local rotation as a quaternion every frame. Building the
//! matrix (`euler_to_mat`, three libm `sin_cos` calls and two 3×3 products) and converting it
//! back (`DQuat::from_mat3`: a square root, a division and four branches) cost about 8k
//! instructions per frame of the humanoid walk (callgrind, issue #22); the product of the
//! axis quaternions is the same rotation with a fraction of the work.
//!
//! Source: rotation by `θ` about a unit axis `u` is `(cos θ/2, u sin θ/2)` (CONVENTIONS.md,
//! Rotations), and Euler order `(i, j, k)` with angles `(a, b, c)` is
//! `Q_k(c) · Q_j(b) · Q_i(a)` ([`super::euler_to_quat`], which this matches to rounding).

use glam::{DQuat, DVec3};

use super::EulerOrder;
use super::sincos::sin_cos;

/// Rotation by `angle` (radians) about principal axis `axis` (0 = x, 1 = y, 2 = z):
/// `(cos θ/2, e_axis sin θ/2)`.
#[inline]
#[must_use]
pub fn principal_quat(axis: usize, angle: f64) -> DQuat {
    let (s, c) = sin_cos(0.5 * angle);
    match axis {
        0 => DQuat::from_xyzw(s, 0.0, 0.0, c),
        1 => DQuat::from_xyzw(0.0, s, 0.0, c),
        _ => DQuat::from_xyzw(0.0, 0.0, s, c),
    }
}

/// Rotation by `angle` (radians) about the unit vector `axis`: `(cos θ/2, axis sin θ/2)`.
#[inline]
#[must_use]
pub fn unit_axis_quat(axis: DVec3, angle: f64) -> DQuat {
    let (s, c) = sin_cos(0.5 * angle);
    DQuat::from_xyzw(axis.x * s, axis.y * s, axis.z * s, c)
}

/// Quaternion of the Euler angles `[a, b, c]` (radians) in `order`:
/// `Q_k(c) · Q_j(b) · Q_i(a)`, each factor from [`principal_quat`].
#[inline]
#[must_use]
pub fn euler_quat(order: EulerOrder, angles: [f64; 3]) -> DQuat {
    let [i, j, k] = order.axes();
    principal_quat(k, angles[2]) * principal_quat(j, angles[1]) * principal_quat(i, angles[0])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{euler_to_mat, euler_to_quat};
    use glam::DMat3;

    /// Largest component difference of two quaternions of the same rotation, sign aligned.
    fn diff(p: DQuat, q: DQuat) -> f64 {
        let q = if p.dot(q) < 0.0 { -q } else { q };
        (p - q)
            .to_array()
            .iter()
            .fold(0.0_f64, |m, x| m.max(x.abs()))
    }

    fn angles() -> impl Iterator<Item = [f64; 3]> {
        // A deterministic spread over a few turns, including the lock of the middle angle.
        (0..400).map(|n| {
            let t = f64::from(n);
            [
                (t * 0.731).sin() * 3.5,
                if n % 50 == 0 {
                    std::f64::consts::FRAC_PI_2
                } else {
                    (t * 0.377).cos() * 1.6
                },
                (t * 1.913).sin() * 7.0,
            ]
        })
    }

    #[test]
    fn euler_quat_matches_the_axis_angle_product_and_the_matrix() {
        let mut worst_mat = 0.0_f64;
        for order in EulerOrder::ALL {
            for a in angles() {
                let q = euler_quat(order, a);
                assert!((q.length() - 1.0).abs() < 1e-15, "{order} {a:?}");
                assert!(diff(q, euler_to_quat(order, a)) < 1e-15, "{order} {a:?}");
                let m = DQuat::from_mat3(&euler_to_mat(order, a)).normalize();
                worst_mat = worst_mat.max(diff(q, m));
            }
        }
        // Against the matrix route the export used before.
        eprintln!("max |diff| against from_mat3 of euler_to_mat: {worst_mat:e}");
        assert!(worst_mat <= 1e-15, "max |diff| {worst_mat:e}");
    }

    #[test]
    fn axis_quats_match_glam() {
        let axis = DVec3::new(0.3, -0.5, 0.8).normalize();
        for [a, b, _] in angles() {
            for (i, e) in [DVec3::X, DVec3::Y, DVec3::Z].into_iter().enumerate() {
                assert!(diff(principal_quat(i, a), DQuat::from_axis_angle(e, a)) < 1e-15);
            }
            let q = unit_axis_quat(axis, b);
            assert!(diff(q, DQuat::from_axis_angle(axis, b)) < 1e-15);
            let m = DQuat::from_mat3(&DMat3::from_axis_angle(axis, b));
            assert!(diff(q, m) < 1e-15);
        }
    }
}
