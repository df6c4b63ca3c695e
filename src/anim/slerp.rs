//! Quaternion log/exp, slerp and nlerp, each with its angular velocity.
//!
//! Quaternions are Hamilton and unit length; they are written `(w, x, y, z)` in
//! docs, glam stores `x, y, z, w`. An angular velocity `ω` (rad/s) is expressed in
//! the frame the quaternion maps INTO (the parent frame for a joint's local
//! rotation): `dq/dt = ½ ω q`, with `ω` read as the pure quaternion `(0, ω)`.

use glam::{DQuat, DVec3};

/// `sin(x) / x`, accurate near 0 (Taylor series below 1e-4).
#[must_use]
fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        let x2 = x * x;
        1.0 - x2 / 6.0 + x2 * x2 / 120.0
    } else {
        x.sin() / x
    }
}

/// Logarithm of a unit quaternion: the vector `v` with `q = exp(v) = (cos|v|,
/// v/|v| sin|v|)`, i.e. half the rotation vector. `|v|` is in `[0, π]`; computed
/// with `atan2` so it stays accurate for `q` near the identity.
#[must_use]
pub fn quat_log(q: DQuat) -> DVec3 {
    let xyz = DVec3::new(q.x, q.y, q.z);
    let s = xyz.length();
    if s < 1e-300 {
        return DVec3::ZERO;
    }
    let half_angle = s.atan2(q.w);
    xyz * (half_angle / s)
}

/// Exponential of a pure quaternion `(0, v)`: the unit quaternion
/// `(cos|v|, sinc(|v|) v)`, a rotation by `2|v|` about `v`. Sine and cosine from one
/// inlined reduction ([`crate::math::sincos`]).
#[must_use]
pub fn quat_exp(v: DVec3) -> DQuat {
    let theta = v.length();
    let (s, c) = crate::math::sincos::sin_cos(theta);
    let k = if theta.abs() < 1e-4 {
        sinc(theta)
    } else {
        s / theta
    };
    DQuat::from_xyzw(v.x * k, v.y * k, v.z * k, c)
}

/// Angular velocity `ω = 2 (dq/dt) q*` (vector part), in the frame `q` maps into
/// (rad/s), from a unit quaternion and its time derivative as a 4-vector.
#[must_use]
pub fn angular_velocity(q: DQuat, q_dot: DQuat) -> DVec3 {
    let w = q_dot * q.conjugate();
    DVec3::new(2.0 * w.x, 2.0 * w.y, 2.0 * w.z)
}

/// `q1`, or `-q1` if that is closer to `q0` (`q0 · q1 < 0`): the same rotation
/// in `q0`'s hemisphere, so interpolation takes the short arc.
#[must_use]
pub fn same_hemisphere(q0: DQuat, q1: DQuat) -> DQuat {
    if q0.dot(q1) < 0.0 { -q1 } else { q1 }
}

/// Spherical linear interpolation WITHOUT the hemisphere flip:
/// `q0 exp(s log(q0* q1))` (Shoemake, "Animating rotation with quaternion
/// curves", SIGGRAPH 1985). Returns the rotation and `log(q0* q1)`.
#[must_use]
pub(crate) fn slerp_unflipped(q0: DQuat, q1: DQuat, s: f64) -> (DQuat, DVec3) {
    let v = quat_log(q0.conjugate() * q1);
    (slerp_by_log(q0, v, s), v)
}

/// `q0 exp(s v)` normalised, with `v = log(q0* q1)` computed once (per key interval, by
/// the channel): slerp without its `atan2`, what sampling a long clip repeats per frame.
#[must_use]
#[inline]
pub(crate) fn slerp_by_log(q0: DQuat, v: DVec3, s: f64) -> DQuat {
    (q0 * quat_exp(v * s)).normalize()
}

/// Slerp from `q0` to `q1` at fraction `s` in `[0, 1]` along the SHORT arc
/// (`q1` is flipped to `q0`'s hemisphere first). Constant angular speed; unit
/// length; stable for nearly equal quaternions (log/exp with `atan2` and a
/// series `sinc`, no division by `sin Ω`).
#[must_use]
pub fn slerp(q0: DQuat, q1: DQuat, s: f64) -> DQuat {
    slerp_unflipped(q0, same_hemisphere(q0, q1), s).0
}

/// Slerp and its angular velocity when `s` advances at `ds_dt` (1/s, e.g. the
/// inverse of the key interval): `ω = rotate(q0, 2 log(q0* q1)) ds/dt`, constant
/// along the arc (rad/s, in the frame the rotations map into).
#[must_use]
pub fn slerp_with_velocity(q0: DQuat, q1: DQuat, s: f64, ds_dt: f64) -> (DQuat, DVec3) {
    let (q, v) = slerp_unflipped(q0, same_hemisphere(q0, q1), s);
    (q, q0 * (2.0 * ds_dt * v))
}

/// Normalised linear interpolation along the short arc:
/// `normalize((1 - s) q0 + s q1)`. Cheaper than slerp; same path, non-constant
/// speed (fastest in the middle of the arc).
#[must_use]
pub fn nlerp(q0: DQuat, q1: DQuat, s: f64) -> DQuat {
    nlerp_with_velocity(q0, q1, s, 0.0).0
}

/// Nlerp and its angular velocity when `s` advances at `ds_dt` (1/s):
/// with `p = (1-s) q0 + s q1`, `dq/ds = (p' - q (q · p')) / |p|`.
#[must_use]
pub fn nlerp_with_velocity(q0: DQuat, q1: DQuat, s: f64, ds_dt: f64) -> (DQuat, DVec3) {
    let q1 = same_hemisphere(q0, q1);
    let p = q0 + (q1 - q0) * s;
    // q0 · q1 >= 0 after the flip, so |p| >= 1/sqrt(2) for unit keys.
    let len = p.length().max(1e-12);
    let q = p * (1.0 / len);
    let dp = q1 - q0;
    let dq_ds = (dp - q * q.dot(dp)) * (1.0 / len);
    (q, angular_velocity(q, dq_ds * ds_dt))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DQuat, b: DQuat, tol: f64) -> bool {
        (a - b).length() < tol || (a + b).length() < tol
    }

    #[test]
    fn log_exp_round_trip() {
        for &(axis, angle) in &[
            (DVec3::X, 0.0),
            (DVec3::Y, 1e-9),
            (DVec3::new(1.0, 2.0, 3.0).normalize(), 2.0),
            (DVec3::Z, 3.1),
        ] {
            let q = DQuat::from_axis_angle(axis, angle);
            assert!(close(quat_exp(quat_log(q)), q, 1e-14));
            assert!((quat_log(q).length() - angle / 2.0).abs() < 1e-14);
        }
    }

    #[test]
    fn slerp_hits_its_ends_and_halfway() {
        let q0 = DQuat::from_rotation_y(0.3);
        let q1 = DQuat::from_rotation_y(1.3);
        assert!(close(slerp(q0, q1, 0.0), q0, 1e-14));
        assert!(close(slerp(q0, q1, 1.0), q1, 1e-14));
        assert!(close(
            slerp(q0, q1, 0.5),
            DQuat::from_rotation_y(0.8),
            1e-14
        ));
        let (_, w) = slerp_with_velocity(q0, q1, 0.2, 2.0);
        assert!((w - DVec3::new(0.0, 2.0, 0.0)).length() < 1e-12);
    }

    #[test]
    fn nearly_equal_quaternions_are_stable() {
        let q0 = DQuat::from_rotation_x(0.7);
        let q1 = DQuat::from_rotation_x(0.7 + 1e-12);
        let q = slerp(q0, q1, 0.5);
        assert!(q.is_finite());
        assert!((q.length() - 1.0).abs() < 1e-15);
        let (_, w) = slerp_with_velocity(q0, q1, 0.5, 1.0);
        assert!((w.x - 1e-12).abs() < 1e-15, "{w}");
        let (_, w) = slerp_with_velocity(q0, q0, 0.5, 1.0);
        assert_eq!(w, DVec3::ZERO);
    }

    #[test]
    fn nlerp_velocity_matches_finite_difference() {
        let q0 = DQuat::from_rotation_z(0.2);
        let q1 = DQuat::from_axis_angle(DVec3::new(1.0, 1.0, 0.0).normalize(), 1.5);
        let h = 1e-6;
        let (q, w) = nlerp_with_velocity(q0, q1, 0.3, 1.0);
        let qa = nlerp(q0, q1, 0.3 - h);
        let qb = nlerp(q0, q1, 0.3 + h);
        let fd = angular_velocity(q, (qb - qa) * (0.5 / h));
        assert!((w - fd).length() < 1e-7, "{w} vs {fd}");
    }
}
