//! Euler angles in the six Tait-Bryan orders, with extrinsic naming (Blender, Maya).
//!
//! An order lists the axes in the order the rotations are APPLIED, about the parent's fixed
//! axes: order `XYZ` with angles `(a, b, c)` is `R = Rz(c) · Ry(b) · Rx(a)` (CONVENTIONS.md).
//!
//! # Gimbal lock
//! When the middle angle is ±90° the first and third axes line up and one DOF is lost. The
//! decomposition [`mat_to_euler`] stays finite and exact there by the rule: **when
//! `|cos b| < 1e-14` (below that, `a` carries no information) the first angle `a` is set to 0 and the whole remaining rotation goes into
//! `c`**. Near (but not at) lock, `a` is computed from small matrix entries and may be
//! inaccurate, but `c` is recomputed from a column that is always well conditioned, so the
//! product `Rz(c)·Ry(b)·Rx(a)` reproduces the input rotation to rounding.
//!
//! # BVH
//! A BVH `CHANNELS` line lists rotations in the order they are *multiplied*:
//! `Zrotation Xrotation Yrotation` means `R = Rz · Rx · Ry`, i.e. extrinsic order `YXZ`.
//! [`EulerOrder::from_bvh_channels`] and [`EulerOrder::bvh_channels`] are the one conversion.

use glam::{DMat3, DQuat, DVec3};
use std::fmt;

/// One of the six Tait-Bryan rotation orders, named by the axes in the order they are applied.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EulerOrder {
    /// `R = Rz(c) Ry(b) Rx(a)`.
    XYZ,
    /// `R = Ry(c) Rz(b) Rx(a)`.
    XZY,
    /// `R = Rz(c) Rx(b) Ry(a)`.
    YXZ,
    /// `R = Rx(c) Rz(b) Ry(a)`.
    YZX,
    /// `R = Ry(c) Rx(b) Rz(a)`.
    ZXY,
    /// `R = Rx(c) Ry(b) Rz(a)`.
    ZYX,
}

impl EulerOrder {
    /// All six orders.
    pub const ALL: [EulerOrder; 6] = [
        Self::XYZ,
        Self::XZY,
        Self::YXZ,
        Self::YZX,
        Self::ZXY,
        Self::ZYX,
    ];

    /// Axis indices (0 = x, 1 = y, 2 = z) in application order.
    #[must_use]
    pub const fn axes(self) -> [usize; 3] {
        match self {
            Self::XYZ => [0, 1, 2],
            Self::XZY => [0, 2, 1],
            Self::YXZ => [1, 0, 2],
            Self::YZX => [1, 2, 0],
            Self::ZXY => [2, 0, 1],
            Self::ZYX => [2, 1, 0],
        }
    }

    /// The order whose axes (in application order) are `axes`, if they are a permutation of
    /// `0, 1, 2`.
    #[must_use]
    pub fn from_axes(axes: [usize; 3]) -> Option<Self> {
        Self::ALL.into_iter().find(|o| o.axes() == axes)
    }

    /// The canonical name, e.g. `"ZXY"`.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::XYZ => "XYZ",
            Self::XZY => "XZY",
            Self::YXZ => "YXZ",
            Self::YZX => "YZX",
            Self::ZXY => "ZXY",
            Self::ZYX => "ZYX",
        }
    }

    /// Parses an order name (case-insensitive), e.g. `"zxy"`.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|o| o.name().eq_ignore_ascii_case(name))
    }

    /// `+1` if the axes are a cyclic permutation of `x, y, z` (XYZ, YZX, ZXY), else `-1`.
    #[must_use]
    pub const fn parity(self) -> f64 {
        match self {
            Self::XYZ | Self::YZX | Self::ZXY => 1.0,
            _ => -1.0,
        }
    }

    /// The order of a BVH `CHANNELS` rotation list given as axis letters in file order
    /// (`['Z', 'X', 'Y']` for `Zrotation Xrotation Yrotation`), which is the multiplication
    /// order: the Kinema (application) order is its reverse.
    #[must_use]
    pub fn from_bvh_channels(letters: [char; 3]) -> Option<Self> {
        let idx = |c: char| match c.to_ascii_uppercase() {
            'X' => Some(0),
            'Y' => Some(1),
            'Z' => Some(2),
            _ => None,
        };
        Self::from_axes([idx(letters[2])?, idx(letters[1])?, idx(letters[0])?])
    }

    /// The BVH channel letters (file order, the multiplication order) for this order.
    #[must_use]
    pub fn bvh_channels(self) -> [char; 3] {
        const L: [char; 3] = ['X', 'Y', 'Z'];
        let [i, j, k] = self.axes();
        [L[k], L[j], L[i]]
    }
}

impl fmt::Display for EulerOrder {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Below this `cos b` the decomposition is at lock and sets `a = 0`. Forcing `a = 0` changes
/// the rotation by at most `2 cos b`, so the threshold keeps reconstructions within 2e-14.
const LOCK_COS: f64 = 1e-14;

/// Unit vector of axis index `i` (0 = x, 1 = y, 2 = z).
#[must_use]
pub(crate) fn unit_axis(i: usize) -> DVec3 {
    match i {
        0 => DVec3::X,
        1 => DVec3::Y,
        _ => DVec3::Z,
    }
}

/// Quaternion of the Euler angles `angles = [a, b, c]` (radians) in `order`:
/// `Q = Q_k(c) · Q_j(b) · Q_i(a)`.
#[must_use]
pub fn euler_to_quat(order: EulerOrder, angles: [f64; 3]) -> DQuat {
    let [i, j, k] = order.axes();
    DQuat::from_axis_angle(unit_axis(k), angles[2])
        * DQuat::from_axis_angle(unit_axis(j), angles[1])
        * DQuat::from_axis_angle(unit_axis(i), angles[0])
}

/// Rotation matrix of the Euler angles `[a, b, c]` (radians) in `order`:
/// `R = R_k(c) · R_j(b) · R_i(a)`.
#[must_use]
pub fn euler_to_mat(order: EulerOrder, angles: [f64; 3]) -> DMat3 {
    let [i, j, k] = order.axes();
    DMat3::from_axis_angle(unit_axis(k), angles[2])
        * DMat3::from_axis_angle(unit_axis(j), angles[1])
        * DMat3::from_axis_angle(unit_axis(i), angles[0])
}

/// Euler angles `[a, b, c]` of a rotation matrix, with the middle angle `b` in `[-π/2, π/2]`
/// and `a`, `c` in `(-π, π]`. Finite and exact at and near gimbal lock (module docs).
///
/// Derivation: for `R = R_k(c) R_j(b) R_i(a)` with parity `e` (+1 for cyclic orders), row `k`
/// is `(-e sin b, e cos b sin a, cos b cos a)` in the `(i, j, k)` columns, giving `b` and
/// `a`; then column `j` of `N = R R_i(-a) = R_k(c) R_j(b)` is `R_k(c) e_j`, a unit vector in
/// the `i`-`j` plane, giving `c` without any division by `cos b`.
#[must_use]
pub fn mat_to_euler(order: EulerOrder, m: DMat3) -> [f64; 3] {
    let [i, j, k] = order.axes();
    let e = order.parity();
    // r(row, col) with glam's column-major storage.
    let r = |row: usize, col: usize| m.col(col)[row];
    let cos_b = r(k, j).hypot(r(k, k));
    let b = (-e * r(k, i)).atan2(cos_b);
    let a = if cos_b < LOCK_COS {
        0.0
    } else {
        (e * r(k, j)).atan2(r(k, k))
    };
    let (sa, ca) = a.sin_cos();
    // Column j of N = R R_i(-a): R (cos a e_j - e sin a e_k).
    let n_j = m.col(j) * ca - m.col(k) * (e * sa);
    let c = (-e * n_j[i]).atan2(n_j[j]);
    [a, b, c]
}

/// Euler angles `[a, b, c]` of a unit quaternion; see [`mat_to_euler`].
#[must_use]
pub fn quat_to_euler(order: EulerOrder, q: DQuat) -> [f64; 3] {
    mat_to_euler(order, DMat3::from_quat(q.normalize()))
}

/// Distance in radians of the middle angle from gimbal lock: `| |b| - π/2 |` with `b` wrapped
/// to `(-π, π]`. Zero means locked; a joint is reported near lock below a tolerance.
#[must_use]
pub fn gimbal_lock_distance(angles: [f64; 3]) -> f64 {
    let b = angles[1].sin().atan2(angles[1].cos());
    (b.abs() - std::f64::consts::FRAC_PI_2).abs()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn mat_close(a: DMat3, b: DMat3, tol: f64) -> bool {
        (a - b).to_cols_array().iter().all(|x| x.abs() <= tol)
    }

    #[test]
    fn xyz_is_rz_ry_rx() {
        let (a, b, c) = (0.3, -0.4, 1.1);
        let expect =
            DMat3::from_rotation_z(c) * DMat3::from_rotation_y(b) * DMat3::from_rotation_x(a);
        assert!(mat_close(
            euler_to_mat(EulerOrder::XYZ, [a, b, c]),
            expect,
            1e-15
        ));
    }

    #[test]
    fn each_order_composes_in_application_order() {
        let rot = |axis: usize, t: f64| DMat3::from_axis_angle(unit_axis(axis), t);
        for order in EulerOrder::ALL {
            let [i, j, k] = order.axes();
            let m = euler_to_mat(order, [0.2, 0.5, -0.7]);
            assert!(mat_close(
                m,
                rot(k, -0.7) * rot(j, 0.5) * rot(i, 0.2),
                1e-15
            ));
            let q = euler_to_quat(order, [0.2, 0.5, -0.7]);
            assert!(mat_close(DMat3::from_quat(q), m, 1e-15));
        }
    }

    #[test]
    fn bvh_mapping() {
        // Zrotation Xrotation Yrotation: R = Rz Rx Ry, applied Y first: YXZ.
        assert_eq!(
            EulerOrder::from_bvh_channels(['Z', 'X', 'Y']),
            Some(EulerOrder::YXZ)
        );
        for order in EulerOrder::ALL {
            assert_eq!(
                EulerOrder::from_bvh_channels(order.bvh_channels()),
                Some(order)
            );
        }
        assert_eq!(EulerOrder::from_bvh_channels(['Z', 'Z', 'Y']), None);
        assert_eq!(EulerOrder::from_bvh_channels(['Q', 'X', 'Y']), None);
    }

    #[test]
    fn names_round_trip() {
        for order in EulerOrder::ALL {
            assert_eq!(
                EulerOrder::from_name(&order.name().to_lowercase()),
                Some(order)
            );
        }
        assert_eq!(EulerOrder::from_name("XYX"), None);
    }

    #[test]
    fn exact_lock_picks_first_angle_zero() {
        for order in EulerOrder::ALL {
            for b in [FRAC_PI_2, -FRAC_PI_2] {
                let m = euler_to_mat(order, [0.4, b, 0.9]);
                let [a2, b2, c2] = mat_to_euler(order, m);
                assert!(a2.is_finite() && b2.is_finite() && c2.is_finite());
                assert!(
                    mat_close(euler_to_mat(order, [a2, b2, c2]), m, 1e-12),
                    "{order}"
                );
                assert!((gimbal_lock_distance([a2, b2, c2])).abs() < 1e-7);
            }
        }
    }

    #[test]
    fn lock_distance() {
        assert!(gimbal_lock_distance([0.0, FRAC_PI_2, 0.0]) < 1e-15);
        assert!((gimbal_lock_distance([0.0, 0.0, 0.0]) - FRAC_PI_2).abs() < 1e-15);
        assert!(gimbal_lock_distance([0.0, -FRAC_PI_2 + 1e-3, 0.0]) - 1e-3 < 1e-12);
        assert!(gimbal_lock_distance([0.0, PI - FRAC_PI_2, 0.0]) < 1e-15);
    }

    fn order_strategy() -> impl Strategy<Value = EulerOrder> {
        (0usize..6).prop_map(|i| EulerOrder::ALL[i])
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]
        #[test]
        fn euler_quat_euler_reproduces(order in order_strategy(), a in -PI..PI, b in -PI..PI, c in -PI..PI) {
            let q = euler_to_quat(order, [a, b, c]);
            prop_assert!((q.length() - 1.0).abs() < 1e-14);
            let back = quat_to_euler(order, q);
            prop_assert!(back[1].abs() <= FRAC_PI_2 + 1e-15);
            prop_assert!(mat_close(euler_to_mat(order, back), DMat3::from_quat(q), 1e-12));
        }

        #[test]
        fn near_lock_reproduces(order in order_strategy(), a in -PI..PI, c in -PI..PI,
                                sign in prop::bool::ANY, exp in -12.0f64..-1.0, exact in prop::bool::ANY) {
            let eps = if exact { 0.0 } else { 10f64.powf(exp) };
            let b = if sign { FRAC_PI_2 - eps } else { -FRAC_PI_2 + eps };
            let m = euler_to_mat(order, [a, b, c]);
            let back = mat_to_euler(order, m);
            prop_assert!(back.iter().all(|x| x.is_finite()));
            prop_assert!(mat_close(euler_to_mat(order, back), m, 1e-12), "{order} {back:?}");
            let q = euler_to_quat(order, [a, b, c]);
            let back_q = quat_to_euler(order, q);
            prop_assert!(mat_close(euler_to_mat(order, back_q), DMat3::from_quat(q), 1e-12));
        }

        #[test]
        fn within_1e9_of_lock(order in order_strategy(), a in -PI..PI, c in -PI..PI, d in -1e-9f64..1e-9) {
            for base in [FRAC_PI_2, -FRAC_PI_2] {
                let m = euler_to_mat(order, [a, base + d, c]);
                let back = mat_to_euler(order, m);
                prop_assert!(mat_close(euler_to_mat(order, back), m, 1e-12));
            }
        }
    }
}
