//! Quaternion helpers at the `(w, x, y, z)` edge.
//!
//! glam stores `x, y, z, w`; Kinema writes `(w, x, y, z)` in the language, docs and
//! diagnostics (CONVENTIONS.md). These two functions are the only place the order flips.

use glam::DQuat;

/// Builds a quaternion from components written `(w, x, y, z)` (Hamilton convention).
///
/// The result is not normalised; callers that accept user input normalise and reject
/// zero-length input themselves.
#[must_use]
pub fn quat_from_wxyz(w: f64, x: f64, y: f64, z: f64) -> DQuat {
    DQuat::from_xyzw(x, y, z, w)
}

/// Components of `q` written `(w, x, y, z)`.
#[must_use]
pub fn quat_to_wxyz(q: DQuat) -> [f64; 4] {
    [q.w, q.x, q.y, q.z]
}

/// Returns `q` or `-q`, whichever lies in the same hemisphere as `reference`
/// (non-negative dot product). Both represent the same rotation; choosing the one near the
/// previous sample keeps a sampled rotation track continuous (needed by glTF readers that
/// interpolate components).
#[must_use]
pub fn hemisphere_continuous(reference: DQuat, q: DQuat) -> DQuat {
    if reference.dot(q) < 0.0 { -q } else { q }
}

/// Angle in radians, in `[0, π]`, of the rotation that takes `a` to `b`:
/// `2 atan2(|v|, |w|)` of `a⁻¹ b`, which is accurate for small and large angles alike
/// (unlike `2 acos(w)`).
#[must_use]
pub fn quat_angle_between(a: DQuat, b: DQuat) -> f64 {
    let d = a.conjugate() * b;
    let v = glam::DVec3::new(d.x, d.y, d.z).length();
    2.0 * v.atan2(d.w.abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wxyz_round_trip() {
        let q = quat_from_wxyz(0.5, 0.5, -0.5, 0.5);
        assert_eq!(quat_to_wxyz(q), [0.5, 0.5, -0.5, 0.5]);
        assert_eq!(q.w, 0.5);
        assert_eq!(q.y, -0.5);
    }

    #[test]
    fn angle_between_is_short_arc() {
        let a = DQuat::from_rotation_y(0.3);
        let b = DQuat::from_rotation_y(1.0);
        assert!((quat_angle_between(a, b) - 0.7).abs() < 1e-12);
        assert!((quat_angle_between(a, -b) - 0.7).abs() < 1e-12);
        assert!(quat_angle_between(a, a).abs() < 1e-15);
    }

    #[test]
    fn hemisphere_flip() {
        let a = DQuat::from_rotation_x(0.1);
        let b = -DQuat::from_rotation_x(0.2);
        assert!(hemisphere_continuous(a, b).dot(a) > 0.0);
    }
}
