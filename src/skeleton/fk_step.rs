//! The forward pass's view of a joint: a small, flat record built once per skeleton, with
//! the joint's motion specialised to what it really needs.
//!
//! Why: a [`Joint`](super::Joint) carries its name, limits and authoring data (hundreds of
//! bytes); FK touches only the parent index, the fixed transform and the motion. Keeping
//! those in a dense array and resolving "which axis" at build time (ozz-animation's
//! runtime/raw split) lets the forward loop rotate two columns of the parent frame per
//! principal-axis angle instead of building and multiplying 3x3 matrices.

use glam::{DMat3, DVec3};

use super::JointKind;
use crate::math::euler::unit_axis;

/// Parent index of a root step.
pub(crate) const NO_PARENT: u32 = u32::MAX;

/// A joint's motion `M(q)`, specialised for the forward pass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum StepMotion {
    /// The 6-DOF root: translation `coords[0..3]`, then the rotation slot.
    Root,
    /// A free joint: the rotation slot.
    Free,
    /// Translation along up to three axes (joint frame).
    Slide { axes: [DVec3; 3], count: u8 },
    /// A hinge about `e_x`. One variant per principal axis, decided at build time, so the
    /// forward pass dispatches once per step (on the motion) instead of twice (on the
    /// motion, then on the axis).
    RotX,
    /// A hinge about `e_y`.
    RotY,
    /// A hinge about `e_z`.
    RotZ,
    /// A hinge about a general unit axis.
    Axis(DVec3),
    /// A universal joint about two principal axes, `R = R_a1(q0) R_a2(q1)`.
    Principal2(u8, u8),
    /// A universal joint about general axes.
    Axis2(DVec3, DVec3),
    /// A gimbal joint with axes `[i, j, k]` in application order: `R = R_k(c) R_j(b) R_i(a)`.
    Euler([u8; 3]),
}

/// One joint as the forward pass reads it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FkStep {
    /// Parent's index, [`NO_PARENT`] for a root. Always less than this step's index.
    pub parent: u32,
    /// Whether the parent is the step just before this one (a chain link): the forward
    /// pass then keeps the parent's frame in registers instead of reading it back.
    pub chained: bool,
    /// First coordinate in the pose's coordinate vector.
    pub coord: u32,
    /// Rotation slot (free joints and the root), 0 otherwise.
    pub rot: u32,
    /// Offset from the parent (parent frame, metres), specialised ([`StepOffset`]).
    pub offset: StepOffset,
    /// Rest rotation, `None` when it is the identity.
    pub rest: Option<DMat3>,
    /// The motion.
    pub motion: StepMotion,
}

/// A step's offset from its parent, with its zero components resolved at build time.
///
/// Why: most rigs place a joint along one axis of its parent (every link of the 7-DOF arm
/// is `(0, 0, l)`), and `t + m · (0, 0, l)` spends six of its nine products and four of its
/// six sums on zeros. [`Self::add_to`] skips them without changing a bit of `t`.
///
/// # Invariants
/// The translation the offset is added to is never `-0.0` (the forward pass starts every
/// frame from `+0.0` and only ever adds to it, and `a + b` is `-0.0` only when both are),
/// so a product with a zero component (`±0.0`) adds nothing; only zero components that are
/// finite `±0.0` are dropped, and the remaining products are summed in glam's order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum StepOffset {
    /// The joint sits at its parent's origin.
    Zero,
    /// `l e_x`.
    AlongX(f64),
    /// `l e_y`.
    AlongY(f64),
    /// `l e_z`.
    AlongZ(f64),
    /// Any other offset.
    Full(DVec3),
}

impl StepOffset {
    /// The specialised form of `offset` (parent frame, metres).
    pub(crate) fn of(offset: DVec3) -> Self {
        match (offset.x == 0.0, offset.y == 0.0, offset.z == 0.0) {
            (true, true, true) => Self::Zero,
            (false, true, true) => Self::AlongX(offset.x),
            (true, false, true) => Self::AlongY(offset.y),
            (true, true, false) => Self::AlongZ(offset.z),
            _ => Self::Full(offset),
        }
    }

    /// `t += m · offset`, bit for bit, for any `t` that is not `-0.0` and a finite `m`
    /// (see the invariants above): `(m_x·0 + m_y·0) + m_z·l` is `m_z·l` when that is not
    /// zero, and some zero when it is, and adding a zero to a `t` that is not `-0.0`
    /// leaves `t` as it is.
    #[inline(always)]
    pub(crate) fn add_to(self, m: &DMat3, t: &mut DVec3) {
        match self {
            Self::Zero => {}
            Self::AlongX(l) => *t += m.x_axis * l,
            Self::AlongY(l) => *t += m.y_axis * l,
            Self::AlongZ(l) => *t += m.z_axis * l,
            Self::Full(v) => *t += *m * v,
        }
    }
}

/// Index of `axis` if it is exactly a principal axis (0 = X, 1 = Y, 2 = Z).
fn principal_axis(axis: DVec3) -> Option<u8> {
    (0u8..3).find(|&k| axis == unit_axis(usize::from(k)))
}

impl StepMotion {
    /// The specialised motion of `kind` (axes already validated and normalised).
    pub(crate) fn of(kind: &JointKind) -> Self {
        match *kind {
            JointKind::Root => Self::Root,
            JointKind::Free => Self::Free,
            JointKind::Translational { axes, count } => Self::Slide {
                axes,
                count: u8::try_from(count.min(3)).unwrap_or(3),
            },
            JointKind::Hinge { axis } => match principal_axis(axis) {
                Some(0) => Self::RotX,
                Some(1) => Self::RotY,
                Some(_) => Self::RotZ,
                None => Self::Axis(axis),
            },
            JointKind::Universal { axis1, axis2 } => {
                match (principal_axis(axis1), principal_axis(axis2)) {
                    (Some(a), Some(b)) => Self::Principal2(a, b),
                    _ => Self::Axis2(axis1, axis2),
                }
            }
            JointKind::Gimbal { order } => {
                let [i, j, k] = order.axes();
                // `axes()` is a permutation of 0..3, so the casts are exact.
                Self::Euler([i as u8, j as u8, k as u8])
            }
        }
    }
}

/// `m · R_axis(angle)` for a principal axis, in place: only two columns change
/// (`R_x` has columns `e_x, (0, c, s), (0, -s, c)`, and cyclically for Y and Z). The sine
/// and cosine come from one inlined reduction ([`crate::math::sincos`]), not a libm call.
///
/// One branch on the axis, each arm straight-line code ([`rotate_columns`]): selecting the
/// two columns and writing them back by two matches on the runtime axis, as before, took
/// 134 instructions per pass of the 7-DOF arm in this function's lines, 42 now (callgrind,
/// `benches/fk.rs`).
#[inline(always)]
pub(crate) fn rotate_principal(m: &mut DMat3, axis: u8, angle: f64) {
    match axis {
        0 => rotate_about::<0>(m, angle),
        1 => rotate_about::<1>(m, angle),
        _ => rotate_about::<2>(m, angle),
    }
}

/// [`rotate_principal`] about an axis known at compile time (the hinge variants).
#[inline(always)]
pub(crate) fn rotate_about<const AXIS: u8>(m: &mut DMat3, angle: f64) {
    let (s, c) = crate::math::sincos::sin_cos(angle);
    rotate_columns::<AXIS>(m, s, c);
}

/// `m · R_AXIS` by the angle whose sine and cosine are `s`, `c`: columns `a, b` (the two
/// after `AXIS`, cyclically) become `a c + b s` and `b c - a s`.
#[inline(always)]
fn rotate_columns<const AXIS: u8>(m: &mut DMat3, s: f64, c: f64) {
    let (a, b) = match AXIS {
        0 => (&mut m.y_axis, &mut m.z_axis),
        1 => (&mut m.z_axis, &mut m.x_axis),
        _ => (&mut m.x_axis, &mut m.y_axis),
    };
    let (na, nb) = (*a * c + *b * s, *b * c - *a * s);
    *a = na;
    *b = nb;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn principal_rotation_in_place_equals_the_product() {
        let m = DMat3::from_cols(
            DVec3::new(0.3, -1.2, 0.7),
            DVec3::new(2.0, 0.1, -0.4),
            DVec3::new(-0.5, 0.9, 1.1),
        );
        for axis in 0u8..3 {
            for angle in [-2.5, -0.3, 0.0, 0.8, 3.0] {
                let mut got = m;
                rotate_principal(&mut got, axis, angle);
                let want = m * DMat3::from_axis_angle(unit_axis(usize::from(axis)), angle);
                assert!(got.abs_diff_eq(want, 1e-14), "axis {axis} angle {angle}");
            }
        }
    }

    /// `add_to` equals `t + m · offset` bit for bit, zeros in `m`, `t` and the offset
    /// included (any `t` but `-0.0`, which the forward pass never holds).
    #[test]
    fn offset_add_is_the_full_product_bit_for_bit() {
        let entries = [0.0, -0.0, 0.37, -1.25, 1e-300, -2.0];
        let offsets = [
            DVec3::ZERO,
            DVec3::new(-0.0, 0.0, -0.0),
            DVec3::new(0.3, 0.0, 0.0),
            DVec3::new(-0.0, -0.2, 0.0),
            DVec3::new(0.0, -0.0, 0.15),
            DVec3::new(0.1, 0.0, -0.4),
            DVec3::new(0.1, 0.2, 0.3),
        ];
        let mut k = 0usize;
        let mut pick = || {
            k = (k * 7 + 3) % entries.len();
            entries[k]
        };
        for _ in 0..400 {
            let m = DMat3::from_cols_array(&std::array::from_fn(|_| pick()));
            let t = DVec3::new(pick(), pick(), pick()).map(|x| x + 0.0);
            for offset in offsets {
                let want = t + m * offset;
                let mut got = t;
                StepOffset::of(offset).add_to(&m, &mut got);
                assert_eq!(
                    got.to_array().map(f64::to_bits),
                    want.to_array().map(f64::to_bits),
                    "m {m} t {t} offset {offset}"
                );
            }
        }
    }

    #[test]
    fn kinds_specialise() {
        assert_eq!(
            StepMotion::of(&JointKind::Hinge { axis: DVec3::Y }),
            StepMotion::RotY
        );
        assert_eq!(
            StepMotion::of(&JointKind::Hinge { axis: DVec3::X }),
            StepMotion::RotX
        );
        assert_eq!(
            StepMotion::of(&JointKind::Hinge { axis: DVec3::Z }),
            StepMotion::RotZ
        );
        let a = DVec3::new(1.0, 1.0, 0.0).normalize();
        assert_eq!(
            StepMotion::of(&JointKind::Hinge { axis: a }),
            StepMotion::Axis(a)
        );
        assert_eq!(
            StepMotion::of(&JointKind::Universal {
                axis1: DVec3::Z,
                axis2: DVec3::X
            }),
            StepMotion::Principal2(2, 0)
        );
    }
}
