//! Conversions from Rhai values to Kinema's: numbers (Rhai's `INT` or `FLOAT`), angles,
//! vectors, axes and quaternions, each failing with a `kinema::rhai_type` error that names
//! what was expected; and the one number printer the `to_string` functions share.

use glam::{DQuat, DVec3};
use rhai::{Array, Dynamic, FLOAT, INT};

use super::api_error::{RhaiResult, type_error};

/// An angle, stored in radians. Scripts make one with `deg(30)` or `rad(0.5)`; Kinema's
/// functions take an `Angle` wherever a joint angle belongs, so a bare number is never
/// silently read as degrees or radians (CONVENTIONS.md, Units).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct Angle(pub f64);

/// How a value is described in messages ("an angle", "a float (2.5)").
#[must_use]
pub(crate) fn describe(d: &Dynamic) -> String {
    if let Some(i) = d.clone().try_cast::<INT>() {
        format!("an integer ({i})")
    } else if let Some(f) = d.clone().try_cast::<FLOAT>() {
        format!("a float ({})", fmt_num(f))
    } else if d.is::<Angle>() {
        "an angle".into()
    } else if d.is::<DVec3>() {
        "a vector".into()
    } else if d.is::<DQuat>() {
        "a quaternion".into()
    } else if d.is_string() {
        "a string".into()
    } else if d.is_array() {
        "an array".into()
    } else if d.is_map() {
        "an object map".into()
    } else if d.is_unit() {
        "`()` (nothing)".into()
    } else if d.is_bool() {
        "a bool".into()
    } else {
        format!("a value of type `{}`", d.type_name())
    }
}

/// A number from an `INT` or a `FLOAT`.
///
/// # Errors
/// `kinema::rhai_type` for other values; `what` names the parameter.
pub(crate) fn to_f64(d: &Dynamic, what: &str) -> RhaiResult<f64> {
    if let Some(i) = d.clone().try_cast::<INT>() {
        #[allow(clippy::cast_precision_loss)]
        return Ok(i as f64);
    }
    if let Some(f) = d.clone().try_cast::<FLOAT>() {
        return Ok(f);
    }
    if d.is::<Angle>() {
        return type_error(
            format!("{what} is a length or a plain number, not an angle"),
            "angles belong to hinge, universal and gimbal joints; lengths are in metres",
        );
    }
    type_error(
        format!("{what} must be a number, got {}", describe(d)),
        "write an integer or a float, e.g. 0.25",
    )
}

/// An angle in radians from an [`Angle`].
///
/// # Errors
/// `kinema::rhai_type` for anything else, bare numbers included.
pub(crate) fn to_angle(d: &Dynamic, what: &str) -> RhaiResult<f64> {
    if let Some(a) = d.clone().try_cast::<Angle>() {
        return Ok(a.0);
    }
    type_error(
        format!("{what} must be an angle, got {}", describe(d)),
        "write the unit: deg(30) or rad(0.5)",
    )
}

/// A vector from a `Vec3` or an array of three numbers.
///
/// # Errors
/// `kinema::rhai_type` for anything else.
pub(crate) fn to_vec3(d: &Dynamic, what: &str) -> RhaiResult<DVec3> {
    if let Some(v) = d.clone().try_cast::<DVec3>() {
        return Ok(v);
    }
    if let Some(a) = d.clone().try_cast::<Array>()
        && a.len() == 3
    {
        return Ok(DVec3::new(
            to_f64(&a[0], what)?,
            to_f64(&a[1], what)?,
            to_f64(&a[2], what)?,
        ));
    }
    type_error(
        format!("{what} must be a vector, got {}", describe(d)),
        "write vec3(x, y, z) (metres) or [x, y, z]",
    )
}

/// An axis from a vector, or a name: `"x"`, `"y"`, `"z"`, `"-x"`, `"-y"`, `"-z"`. The axis is
/// not normalised here (the builder does it and rejects zero length).
///
/// # Errors
/// `kinema::rhai_type` for anything else.
pub(crate) fn to_axis(d: &Dynamic, what: &str) -> RhaiResult<DVec3> {
    if let Some(s) = d.read_lock::<rhai::ImmutableString>() {
        let v = match s.as_str() {
            "x" | "X" | "+x" => DVec3::X,
            "y" | "Y" | "+y" => DVec3::Y,
            "z" | "Z" | "+z" => DVec3::Z,
            "-x" | "-X" => DVec3::NEG_X,
            "-y" | "-Y" => DVec3::NEG_Y,
            "-z" | "-Z" => DVec3::NEG_Z,
            other => {
                return type_error(
                    format!("{what}: `{other}` is not an axis name"),
                    "name an axis \"x\", \"y\", \"z\" (or \"-x\", ...) or give vec3(x, y, z)",
                );
            }
        };
        return Ok(v);
    }
    to_vec3(d, what)
}

/// A quaternion value.
///
/// # Errors
/// `kinema::rhai_type` for anything else.
pub(crate) fn to_quat(d: &Dynamic, what: &str) -> RhaiResult<DQuat> {
    if let Some(q) = d.clone().try_cast::<DQuat>() {
        return Ok(q);
    }
    type_error(
        format!("{what} must be a quaternion, got {}", describe(d)),
        "write quat(w, x, y, z), rot(axis, angle) or euler(\"XYZ\", a, b, c)",
    )
}

/// A string value.
///
/// # Errors
/// `kinema::rhai_type` for anything else.
pub(crate) fn to_str(d: &Dynamic, what: &str) -> RhaiResult<String> {
    if let Some(s) = d.read_lock::<rhai::ImmutableString>() {
        return Ok(s.to_string());
    }
    type_error(
        format!("{what} must be a string, got {}", describe(d)),
        "write a name in double quotes, e.g. \"elbow\"",
    )
}

/// `x` printed briefly: rounded to 9 decimals, without trailing zeros (`0.3`, `-1`, `1e-12`
/// prints as `0`).
#[must_use]
pub(crate) fn fmt_num(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    let r = (x * 1e9).round() / 1e9;
    let r = if r == 0.0 { 0.0 } else { r }; // no "-0"
    let s = format!("{r:.9}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_print_briefly() {
        assert_eq!(fmt_num(0.3), "0.3");
        assert_eq!(fmt_num(-1.0), "-1");
        assert_eq!(fmt_num(1e-12), "0");
        assert_eq!(fmt_num(-1e-12), "0");
        assert_eq!(fmt_num(30.000000000000004), "30");
        assert_eq!(fmt_num(0.123456789), "0.123456789");
    }

    #[test]
    fn conversions() {
        assert_eq!(to_f64(&Dynamic::from(2_i64), "x").ok(), Some(2.0));
        assert!(to_f64(&Dynamic::from(Angle(1.0)), "x").is_err());
        assert!(to_angle(&Dynamic::from(1.0_f64), "x").is_err());
        assert_eq!(
            to_axis(&Dynamic::from("-y"), "axis").ok(),
            Some(DVec3::NEG_Y)
        );
        let arr: Array = vec![1_i64.into(), 2.5_f64.into(), 0_i64.into()];
        assert_eq!(
            to_vec3(&Dynamic::from(arr), "v").ok(),
            Some(DVec3::new(1.0, 2.5, 0.0))
        );
    }
}
