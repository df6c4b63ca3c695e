//! A rotation channel: unit-quaternion keys interpolated by step, slerp, nlerp or
//! squad, evaluated for rotation and angular velocity.

use glam::{DQuat, DVec3};

use super::key_times::{self, KeyTimes};
use super::slerp::{
    nlerp_with_velocity, quat_log, same_hemisphere, slerp_by_log, slerp_with_velocity,
};
use super::squad::{squad_by_logs, squad_control, squad_with_velocity};
use super::{AnimError, Extrapolation};

/// How the segment from a rotation key to the next is interpolated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RotationInterpolation {
    /// Hold this key's rotation until the next key.
    Step,
    /// Spherical linear interpolation on the short arc: constant angular speed.
    #[default]
    Slerp,
    /// Normalised linear interpolation on the short arc: slerp's path, faster in
    /// the middle, cheaper.
    Nlerp,
    /// Shoemake's squad: a spherical cubic through the keys, C1 at keys whose
    /// neighbouring intervals are equal.
    Squad,
}

/// A key of a rotation channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotationKey {
    /// Time (s). Strictly increasing within a channel.
    pub time: f64,
    /// Rotation, a unit quaternion (written `(w, x, y, z)`; glam order inside).
    pub rotation: DQuat,
    /// How the segment from this key to the next is interpolated.
    pub interpolation: RotationInterpolation,
}

/// Rotation and angular velocity of a rotation channel at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotationSample {
    /// Unit quaternion, in the hemisphere-continuous chain of the keys.
    pub rotation: DQuat,
    /// Angular velocity (rad/s) in the frame the rotation maps into (the parent
    /// frame for a joint): `dq/dt = ½ ω q`. Zero where held.
    pub angular_velocity: DVec3,
}

/// An immutable rotation curve built from [`RotationKey`]s.
///
/// Building normalises the keys and flips each to the hemisphere of the previous
/// one, so every method takes the short arc and consecutive samples are
/// hemisphere-continuous (what glTF rotation samplers want); a key `q` may thus be
/// returned as `-q`, the same rotation. Squad control quaternions are computed
/// once here, and so is each key interval's `log(q_i* q_i+1)` (and its controls'), so a
/// sample of the rotation alone ([`Self::rotation`], what a bake asks per frame) costs no
/// `atan2` for slerp and one for squad.
///
/// # Invariants
/// At least one key; times finite and strictly increasing; `aligned[i] ·
/// aligned[i+1] >= 0`; `logs` and `control_logs` have one entry per key interval.
#[derive(Debug, Clone, PartialEq)]
pub struct RotationChannel {
    keys: Vec<RotationKey>,
    times: KeyTimes,
    aligned: Vec<DQuat>,
    controls: Vec<DQuat>,
    /// `log(aligned[i]* aligned[i+1])` per key interval.
    logs: Vec<DVec3>,
    /// `log(controls[i]* controls[i+1])` per key interval.
    control_logs: Vec<DVec3>,
}

/// `log(a[i]* a[i+1])` for each consecutive pair.
fn interval_logs(a: &[DQuat]) -> Vec<DVec3> {
    a.windows(2)
        .map(|w| quat_log(w[0].conjugate() * w[1]))
        .collect()
}

impl RotationChannel {
    /// How far from 1 a key's norm may be (it is then normalised): enough for
    /// quaternions typed with four decimals.
    pub const UNIT_TOLERANCE: f64 = 1e-3;

    /// Builds a rotation channel from its keys (in time order).
    ///
    /// # Errors
    /// [`AnimError::NoKeys`], [`AnimError::NonFinite`],
    /// [`AnimError::KeyTimesNotIncreasing`], and [`AnimError::NotUnitQuaternion`]
    /// for a key whose norm is off 1 by more than [`Self::UNIT_TOLERANCE`].
    pub fn new(keys: Vec<RotationKey>, extrapolation: Extrapolation) -> Result<Self, AnimError> {
        let times = KeyTimes::new(keys.iter().map(|k| k.time).collect(), extrapolation)?;
        let mut aligned: Vec<DQuat> = Vec::with_capacity(keys.len());
        for (index, key) in keys.iter().enumerate() {
            if !key.rotation.is_finite() {
                return Err(AnimError::NonFinite {
                    index,
                    what: "rotation",
                });
            }
            let norm = key.rotation.length();
            if (norm - 1.0).abs() > Self::UNIT_TOLERANCE {
                return Err(AnimError::NotUnitQuaternion { index, norm });
            }
            let q = key.rotation * (1.0 / norm);
            aligned.push(match aligned.last() {
                Some(&p) => same_hemisphere(p, q),
                None => q,
            });
        }
        let n = aligned.len();
        let controls = (0..n)
            .map(|i| match (i.checked_sub(1), aligned.get(i + 1)) {
                (Some(p), Some(&next)) => squad_control(aligned[p], aligned[i], next),
                _ => aligned[i],
            })
            .collect::<Vec<DQuat>>();
        Ok(Self {
            times,
            keys,
            logs: interval_logs(&aligned),
            control_logs: interval_logs(&controls),
            aligned,
            controls,
        })
    }

    /// A channel holding `rotation` forever (normalised; identity if it is zero
    /// or not finite).
    #[must_use]
    pub fn constant(rotation: DQuat) -> Self {
        let norm = rotation.length();
        let q = if norm.is_finite() && norm > 1e-12 {
            rotation * (1.0 / norm)
        } else {
            DQuat::IDENTITY
        };
        Self {
            keys: vec![RotationKey {
                time: 0.0,
                rotation: q,
                interpolation: RotationInterpolation::Step,
            }],
            times: KeyTimes::single(),
            aligned: vec![q],
            controls: vec![q],
            logs: Vec::new(),
            control_logs: Vec::new(),
        }
    }

    key_times::key_time_accessors!(RotationKey);

    /// Rotation at time `t` (s): [`Self::sample`]'s rotation, without the angular velocity
    /// (squad's is numerical, five evaluations) and with the intervals' logarithms cached.
    #[must_use]
    pub fn rotation(&self, t: f64) -> DQuat {
        let last = || self.aligned.last().copied().unwrap_or(DQuat::IDENTITY);
        let (Some(span), _) = self.times.locate(t) else {
            return last();
        };
        let (i, u) = (span.index, span.u);
        let (Some(&q0), Some(&q1), Some(key), Some(&v)) = (
            self.aligned.get(i),
            self.aligned.get(i + 1),
            self.keys.get(i),
            self.logs.get(i),
        ) else {
            return last();
        };
        if span.at_end {
            return q1;
        }
        match key.interpolation {
            RotationInterpolation::Step if u >= 1.0 => q1,
            RotationInterpolation::Step => q0,
            RotationInterpolation::Slerp => slerp_by_log(q0, v, u),
            RotationInterpolation::Nlerp => nlerp_with_velocity(q0, q1, u, 0.0).0,
            RotationInterpolation::Squad => {
                match (self.controls.get(i), self.control_logs.get(i)) {
                    (Some(&a0), Some(&va)) => squad_by_logs(q0, v, a0, va, u),
                    _ => last(),
                }
            }
        }
    }

    /// Rotation and angular velocity at time `t` (s). Never allocates.
    #[must_use]
    pub fn sample(&self, t: f64) -> RotationSample {
        let hold = |q: DQuat| RotationSample {
            rotation: q,
            angular_velocity: DVec3::ZERO,
        };
        let (Some(span), held) = self.times.locate(t) else {
            return hold(self.aligned.last().copied().unwrap_or(DQuat::IDENTITY));
        };
        let (i, u) = (span.index, span.u);
        let (Some(&q0), Some(&q1), Some(key)) = (
            self.aligned.get(i),
            self.aligned.get(i + 1),
            self.keys.get(i),
        ) else {
            return hold(self.aligned.last().copied().unwrap_or(DQuat::IDENTITY));
        };
        let rate = 1.0 / span.dt;
        let (rotation, angular_velocity) = match key.interpolation {
            RotationInterpolation::Step if u >= 1.0 => (q1, DVec3::ZERO),
            RotationInterpolation::Step => (q0, DVec3::ZERO),
            RotationInterpolation::Slerp => slerp_with_velocity(q0, q1, u, rate),
            RotationInterpolation::Nlerp => nlerp_with_velocity(q0, q1, u, rate),
            RotationInterpolation::Squad => {
                squad_with_velocity(q0, q1, self.controls[i], self.controls[i + 1], u, rate)
            }
        };
        // Exactly the key at the last key (the formulas reach it up to rounding).
        let rotation = if span.at_end { q1 } else { rotation };
        RotationSample {
            rotation,
            angular_velocity: if held { DVec3::ZERO } else { angular_velocity },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(time: f64, rotation: DQuat, interpolation: RotationInterpolation) -> RotationKey {
        RotationKey {
            time,
            rotation,
            interpolation,
        }
    }

    #[test]
    fn errors_are_typed() {
        let q = DQuat::IDENTITY;
        let slerp = RotationInterpolation::Slerp;
        assert_eq!(
            RotationChannel::new(vec![], Extrapolation::Clamp),
            Err(AnimError::NoKeys)
        );
        let e = RotationChannel::new(
            vec![key(1.0, q, slerp), key(1.0, q, slerp)],
            Extrapolation::Clamp,
        );
        assert!(matches!(
            e,
            Err(AnimError::KeyTimesNotIncreasing { index: 1, .. })
        ));
        let e = RotationChannel::new(vec![key(0.0, q * 2.0, slerp)], Extrapolation::Clamp);
        assert!(matches!(
            e,
            Err(AnimError::NotUnitQuaternion { index: 0, .. })
        ));
    }

    #[test]
    fn step_holds_and_ends_on_the_last_key() {
        let a = DQuat::from_rotation_z(0.5);
        let b = DQuat::from_rotation_z(1.5);
        let step = RotationInterpolation::Step;
        let c = RotationChannel::new(
            vec![key(0.0, a, step), key(1.0, b, step)],
            Extrapolation::Clamp,
        )
        .unwrap();
        let same = |p: DQuat, q: DQuat| (p.dot(q) - 1.0).abs() < 1e-15;
        assert!(same(c.rotation(0.99), a));
        assert!(same(c.rotation(1.0), b));
        assert!(same(c.rotation(7.0), b));
        assert_eq!(c.sample(0.5).angular_velocity, DVec3::ZERO);
    }

    /// The rotation-only path (cached logs, no velocity) gives exactly the rotation of the
    /// full sample, for every interpolation, inside, at and outside the keys, clamped and
    /// cycling.
    #[test]
    fn rotation_alone_equals_the_samples_rotation() {
        let axis = |x: f64, y: f64, z: f64| DVec3::new(x, y, z).normalize();
        let rotations = [
            DQuat::IDENTITY,
            DQuat::from_axis_angle(axis(1.0, 2.0, 0.5), 1.1),
            DQuat::from_axis_angle(axis(-0.3, 1.0, 0.2), 2.9),
            -DQuat::from_axis_angle(axis(0.0, 0.2, 1.0), 0.4),
            DQuat::from_axis_angle(axis(1.0, -1.0, 1.0), 3.1),
        ];
        let kinds = [
            RotationInterpolation::Step,
            RotationInterpolation::Slerp,
            RotationInterpolation::Nlerp,
            RotationInterpolation::Squad,
        ];
        for extrapolation in [Extrapolation::Clamp, Extrapolation::Cycle] {
            for (shift, _) in kinds.iter().enumerate() {
                let keys = rotations
                    .iter()
                    .enumerate()
                    .map(|(i, &q)| key(0.7 * i as f64, q, kinds[(i + shift) % kinds.len()]))
                    .collect();
                let c = RotationChannel::new(keys, extrapolation).unwrap();
                for k in -50..400 {
                    let t = f64::from(k) * 0.0123;
                    assert_eq!(c.rotation(t), c.sample(t).rotation, "t = {t}");
                }
            }
        }
        let held = RotationChannel::constant(rotations[1]);
        assert_eq!(held.rotation(3.0), held.sample(3.0).rotation);
    }

    #[test]
    fn cycle_loops() {
        let slerp = RotationInterpolation::Slerp;
        let c = RotationChannel::new(
            vec![
                key(0.0, DQuat::IDENTITY, slerp),
                key(1.0, DQuat::from_rotation_y(1.0), slerp),
                key(2.0, DQuat::IDENTITY, slerp),
            ],
            Extrapolation::Cycle,
        )
        .unwrap();
        let a = c.rotation(0.25);
        let b = c.rotation(4.25);
        assert!((a.dot(b) - 1.0).abs() < 1e-12);
        assert!((c.sample(2.5).angular_velocity.y - 1.0).abs() < 1e-9);
    }
}
