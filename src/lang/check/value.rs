//! Compile-time values of Kinema expressions: numbers with a dimension, tuples and
//! rotations. Units are converted at the literal: inside, lengths are metres, angles
//! radians and times seconds (CONVENTIONS.md).

use std::fmt;

use glam::{DQuat, DVec3};

use crate::lang::ast::{RotOrder, Unit};

/// The physical dimension of a number.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Dim {
    /// A bare number: a ratio, a weight, or (where a length belongs) metres.
    Scalar,
    /// Metres.
    Length,
    /// Radians.
    Angle,
    /// Seconds.
    Time,
    /// Metres per second (`0.3m/s`).
    Speed,
    /// Kilograms (`8kg`).
    Mass,
}

impl Dim {
    /// What `unit` measures.
    #[must_use]
    pub const fn of_unit(unit: Unit) -> Dim {
        match unit {
            Unit::Deg | Unit::Rad => Dim::Angle,
            Unit::S | Unit::Ms | Unit::F => Dim::Time,
            Unit::M | Unit::Cm | Unit::Mm => Dim::Length,
            Unit::MPerS | Unit::CmPerS => Dim::Speed,
            Unit::Kg | Unit::G => Dim::Mass,
        }
    }

    /// "a length", "an angle", ... for messages.
    #[must_use]
    pub const fn article(self) -> &'static str {
        match self {
            Dim::Scalar => "a bare number",
            Dim::Length => "a length",
            Dim::Angle => "an angle",
            Dim::Time => "a time",
            Dim::Speed => "a speed",
            Dim::Mass => "a mass",
        }
    }
}

/// A rotation as written; converted to a quaternion with [`Rotation::to_quat`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rotation {
    /// A unit quaternion.
    Quat(DQuat),
    /// Extrinsic Euler angles (radians) in `order` (CONVENTIONS.md).
    Euler(RotOrder, [f64; 3]),
}

/// The unit quaternion of a rotation by `angle` (radians) about a principal axis.
fn axis_quat(axis: u8, angle: f64) -> DQuat {
    match axis {
        0 => DQuat::from_rotation_x(angle),
        1 => DQuat::from_rotation_y(angle),
        _ => DQuat::from_rotation_z(angle),
    }
}

/// Extrinsic Euler angles to a quaternion: order `ABC` with angles `(a, b, c)` is
/// `R = R_C(c) * R_B(b) * R_A(a)` (the first axis is applied first, about fixed axes,
/// CONVENTIONS.md). Tait-Bryan orders use the core's [`crate::math::euler_to_quat`]; the
/// proper orders (`ZXZ`, ...), which only `euler(...)` values accept, compose the same way.
#[must_use]
pub fn euler_to_quat(order: RotOrder, angles: [f64; 3]) -> DQuat {
    if let Some(o) = crate::math::EulerOrder::from_axes(order.axes.map(usize::from)) {
        return crate::math::euler_to_quat(o, angles);
    }
    let [a, b, c] = order.axes;
    axis_quat(c, angles[2]) * axis_quat(b, angles[1]) * axis_quat(a, angles[0])
}

impl Rotation {
    /// The rotation as a unit quaternion.
    #[must_use]
    pub fn to_quat(self) -> DQuat {
        match self {
            Rotation::Quat(q) => q,
            Rotation::Euler(order, angles) => euler_to_quat(order, angles),
        }
    }
}

/// The numbers of a tuple with their dimensions; up to four stay inline.
pub type Numbers = smallvec::SmallVec<[(f64, Dim); 4]>;

/// A compile-time value.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A number with its dimension (SI units).
    Num(f64, Dim),
    /// Two or more numbers: a vector, or several coordinates.
    Tuple(Numbers),
    /// A rotation.
    Rot(Rotation),
}

impl Value {
    /// "a length", "a tuple of 3 values", "a rotation" for messages.
    #[must_use]
    pub fn describe(&self) -> String {
        match self {
            Value::Num(_, d) => d.article().to_owned(),
            Value::Tuple(v) => format!("a tuple of {} values", v.len()),
            Value::Rot(_) => "a rotation".to_owned(),
        }
    }

    /// A tuple of three numbers as a vector (ignoring dimensions).
    #[must_use]
    pub fn as_vec3(&self) -> Option<DVec3> {
        match self {
            Value::Tuple(v) if v.len() == 3 => Some(DVec3::new(v[0].0, v[1].0, v[2].0)),
            _ => None,
        }
    }
}

/// Formats a number without trailing noise (`0.3`, `1.5e-7`).
pub(crate) fn fmt_num(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || (1e-4..1e15).contains(&a) {
        decimals(v, 6)
    } else {
        format!("{v:e}")
    }
}

/// `v` rounded to `places` decimals with the trailing zeros (and a bare point) cut, and a
/// negative that rounds to zero written `0`: `0.3`, `-1.25`, `2`.
pub(crate) fn decimals(v: f64, places: usize) -> String {
    let s = format!("{v:.places$}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_owned()
    } else {
        s.to_owned()
    }
}

/// A quantity with its natural unit for messages (`-160°`, `0.12 m`, `0.5 s`).
pub(crate) struct Shown(pub f64, pub Dim);

impl fmt::Display for Shown {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.1 {
            Dim::Angle => write!(f, "{}deg", fmt_num(self.0.to_degrees())),
            Dim::Length => write!(f, "{} m", fmt_num(self.0)),
            Dim::Time => write!(f, "{} s", fmt_num(self.0)),
            Dim::Speed => write!(f, "{} m/s", fmt_num(self.0)),
            Dim::Mass => write!(f, "{} kg", fmt_num(self.0)),
            Dim::Scalar => write!(f, "{}", fmt_num(self.0)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimals_cut_trailing_zeros_and_negative_zero() {
        assert_eq!(decimals(0.3, 6), "0.3");
        assert_eq!(decimals(-1.25, 4), "-1.25");
        assert_eq!(decimals(2.0, 4), "2");
        assert_eq!(decimals(10.0, 6), "10");
        assert_eq!(decimals(0.000_04, 4), "0");
        assert_eq!(decimals(-0.000_04, 4), "0");
        assert_eq!(decimals(1.234_56, 4), "1.2346");
    }

    #[test]
    fn proper_orders_compose_in_application_order() {
        let Some(zxz) = RotOrder::parse("ZXZ") else {
            panic!("ZXZ is an order")
        };
        let q = euler_to_quat(zxz, [0.3, -0.7, 1.1]);
        let want = DQuat::from_rotation_z(1.1)
            * DQuat::from_rotation_x(-0.7)
            * DQuat::from_rotation_z(0.3);
        assert!((q.dot(want).abs() - 1.0).abs() < 1e-12, "{q} vs {want}");
    }

    #[test]
    fn tait_bryan_orders_match_the_core() {
        let Some(xyz) = RotOrder::parse("XYZ") else {
            panic!("XYZ is an order")
        };
        let q = euler_to_quat(xyz, [0.2, 0.4, -0.5]);
        let want = DQuat::from_rotation_z(-0.5)
            * DQuat::from_rotation_y(0.4)
            * DQuat::from_rotation_x(0.2);
        assert!((q.dot(want).abs() - 1.0).abs() < 1e-12, "{q} vs {want}");
    }

    #[test]
    fn numbers_print_without_noise() {
        assert_eq!(fmt_num(0.3), "0.3");
        assert_eq!(fmt_num(-0.0), "0");
        assert_eq!(
            Shown(std::f64::consts::FRAC_PI_2, Dim::Angle).to_string(),
            "90deg"
        );
    }
}
