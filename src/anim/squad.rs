//! Shoemake's squad: a C1 spherical cubic through its key rotations.

use glam::{DQuat, DVec3};

use super::slerp::{angular_velocity, quat_exp, quat_log, slerp_by_log, slerp_unflipped};

/// Squad's inner control quaternion at key `q` between neighbours `prev`, `next`
/// (all in one hemisphere chain): `s = q exp(-(log(q* next) + log(q* prev)) / 4)`
/// (Shoemake, "Animating rotation with quaternion curves", SIGGRAPH 1985; Eberly,
/// "Quaternion algebra and calculus", §6). It makes the curve C1 at `q`.
#[must_use]
pub fn squad_control(prev: DQuat, q: DQuat, next: DQuat) -> DQuat {
    let inv = q.conjugate();
    let v = quat_log(inv * next) + quat_log(inv * prev);
    (q * quat_exp(v * -0.25)).normalize()
}

/// `squad(q0, q1, a0, a1, h) = slerp(slerp(q0, q1, h), slerp(a0, a1, h), 2h(1-h))`
/// with unflipped slerps (the caller aligns the hemispheres once for the whole
/// key list, so the curve cannot jump mid-segment). Passes through `q0` at `h = 0`
/// and `q1` at `h = 1`.
#[must_use]
pub fn squad(q0: DQuat, q1: DQuat, a0: DQuat, a1: DQuat, h: f64) -> DQuat {
    let (p, _) = slerp_unflipped(q0, q1, h);
    let (r, _) = slerp_unflipped(a0, a1, h);
    slerp_unflipped(p, r, 2.0 * h * (1.0 - h)).0
}

/// [`squad`] with the two outer logarithms given (`v = log(q0* q1)`, `va = log(a0* a1)`,
/// fixed per key interval): the same value, one `atan2` instead of three.
#[must_use]
pub(crate) fn squad_by_logs(q0: DQuat, v: DVec3, a0: DQuat, va: DVec3, h: f64) -> DQuat {
    let p = slerp_by_log(q0, v, h);
    let r = slerp_by_log(a0, va, h);
    slerp_unflipped(p, r, 2.0 * h * (1.0 - h)).0
}

/// Squad and its angular velocity when `h` advances at `dh_dt` (1/s).
///
/// The angular velocity is NUMERICAL: a Richardson-extrapolated central
/// difference of the quaternion in `h` (steps 1e-3 and 5e-4, error O(1e-12)),
/// turned into `ω = 2 q' q*` (rad/s, in the frame the rotations map into). Squad
/// is a smooth closed form in `h` on and beyond `[0, 1]`, so the difference is
/// well defined at the segment ends too.
#[must_use]
pub fn squad_with_velocity(
    q0: DQuat,
    q1: DQuat,
    a0: DQuat,
    a1: DQuat,
    h: f64,
    dh_dt: f64,
) -> (DQuat, DVec3) {
    let q = squad(q0, q1, a0, a1, h);
    let diff = |step: f64| {
        (squad(q0, q1, a0, a1, h + step) - squad(q0, q1, a0, a1, h - step)) * (0.5 / step)
    };
    let (d1, d2) = (diff(1e-3), diff(5e-4));
    let dq_dh = (d2 * 4.0 - d1) * (1.0 / 3.0);
    (q, angular_velocity(q, dq_dh * dh_dt))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn squad_passes_through_and_is_c1_at_the_middle_key() {
        let keys = [
            DQuat::from_rotation_x(0.0),
            DQuat::from_rotation_y(0.8),
            DQuat::from_axis_angle(DVec3::new(1.0, 0.0, 1.0).normalize(), 1.2),
        ];
        let a1 = squad_control(keys[0], keys[1], keys[2]);
        let (a0, a2) = (keys[0], keys[2]);
        let left = |h| squad_with_velocity(keys[0], keys[1], a0, a1, h, 1.0);
        let right = |h| squad_with_velocity(keys[1], keys[2], a1, a2, h, 1.0);
        assert!((left(1.0).0.dot(keys[1]) - 1.0).abs() < 1e-12);
        assert!((right(0.0).0.dot(keys[1]) - 1.0).abs() < 1e-12);
        assert!((left(0.0).0.dot(keys[0]) - 1.0).abs() < 1e-12);
        let (wl, wr) = (left(1.0).1, right(0.0).1);
        assert!((wl - wr).length() < 1e-6, "{wl} vs {wr}");
    }
}
