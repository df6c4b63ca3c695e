//! Rhai types for vectors (`Vec3`, metres), quaternions (`Quat`, constructed and printed
//! `(w, x, y, z)` as CONVENTIONS.md requires) and angles (`Angle`, from `deg()` / `rad()`).
//!
//! Values, not handles: copying one copies it, and no function changes it in place.

use glam::{DQuat, DVec3};
use rhai::{Array, Dynamic, Engine, INT};

use super::api_error::{RhaiResult, api};
use super::value::{Angle, fmt_num, to_angle, to_axis, to_f64, to_str};
use crate::math::{EulerOrder, euler_to_quat, quat_from_wxyz, quat_to_euler};

#[allow(clippy::cast_precision_loss)]
fn int_f(i: INT) -> f64 {
    i as f64
}

/// Registers `name(a: T, b: number)` for both Rhai number types.
fn reg_num<T, R, F>(engine: &mut Engine, name: &str, f: F)
where
    T: Clone + Send + Sync + 'static,
    R: Clone + Send + Sync + 'static,
    F: Fn(T, f64) -> R + Clone + Send + Sync + 'static,
{
    let g = f.clone();
    engine.register_fn(name, move |a: T, b: f64| f(a, b));
    engine.register_fn(name, move |a: T, b: INT| g(a, int_f(b)));
}

// The mirror of `reg_num`: Rhai matches signatures by argument order, so each order is
// registered on its own.
/// Registers `name(b: number, a: T)` for both Rhai number types.
fn reg_num_left<T, R, F>(engine: &mut Engine, name: &str, f: F)
where
    T: Clone + Send + Sync + 'static,
    R: Clone + Send + Sync + 'static,
    F: Fn(f64, T) -> R + Clone + Send + Sync + 'static,
{
    let g = f.clone();
    engine.register_fn(name, move |b: f64, a: T| f(b, a));
    engine.register_fn(name, move |b: INT, a: T| g(int_f(b), a));
}

/// `vec3(x, y, z)` printed.
#[must_use]
pub(crate) fn fmt_vec3(v: DVec3) -> String {
    format!("vec3({}, {}, {})", fmt_num(v.x), fmt_num(v.y), fmt_num(v.z))
}

/// `quat(w, x, y, z)` printed.
#[must_use]
pub(crate) fn fmt_quat(q: DQuat) -> String {
    format!(
        "quat({}, {}, {}, {})",
        fmt_num(q.w),
        fmt_num(q.x),
        fmt_num(q.y),
        fmt_num(q.z)
    )
}

/// An angle printed with its unit, in degrees (`30deg`), as the language writes it.
#[must_use]
pub(crate) fn fmt_angle(a: Angle) -> String {
    format!("{}deg", fmt_num(a.0.to_degrees()))
}

/// Parses a rotation-order name such as `"ZXY"`.
pub(crate) fn parse_order(d: &Dynamic) -> RhaiResult<EulerOrder> {
    let name = to_str(d, "the rotation order")?;
    EulerOrder::from_name(&name.to_uppercase()).map_or_else(
        || {
            api(
                format!("`{name}` is not a rotation order"),
                "use one of \"XYZ\", \"XZY\", \"YXZ\", \"YZX\", \"ZXY\", \"ZYX\"",
            )
        },
        Ok,
    )
}

/// A unit quaternion from `(w, x, y, z)`.
fn make_quat(w: &Dynamic, x: &Dynamic, y: &Dynamic, z: &Dynamic) -> RhaiResult<DQuat> {
    let q = quat_from_wxyz(
        to_f64(w, "w")?,
        to_f64(x, "x")?,
        to_f64(y, "y")?,
        to_f64(z, "z")?,
    );
    normalized(q)
}

fn normalized(q: DQuat) -> RhaiResult<DQuat> {
    let len = q.length();
    if !len.is_finite() || len < 1e-12 {
        return api(
            format!(
                "{} is not a rotation (zero or non-finite length)",
                fmt_quat(q)
            ),
            "a quaternion (w, x, y, z) needs a non-zero length; quat(1, 0, 0, 0) is no rotation",
        );
    }
    Ok(q / len)
}

/// Registers `Vec3`, `Quat`, `Angle` and their functions and operators.
pub(crate) fn register(engine: &mut Engine) {
    register_vec3(engine);
    register_quat(engine);
    register_angle(engine);
}

fn register_vec3(engine: &mut Engine) {
    engine.register_type_with_name::<DVec3>("Vec3");
    engine.register_fn(
        "vec3",
        |x: Dynamic, y: Dynamic, z: Dynamic| -> RhaiResult<DVec3> {
            Ok(DVec3::new(
                to_f64(&x, "x")?,
                to_f64(&y, "y")?,
                to_f64(&z, "z")?,
            ))
        },
    );
    engine.register_fn("vec3", |a: Array| -> RhaiResult<DVec3> {
        super::value::to_vec3(&Dynamic::from(a), "the array")
    });
    engine.register_fn("axis", |d: Dynamic| to_axis(&d, "the axis"));
    engine.register_get("x", |v: &mut DVec3| v.x);
    engine.register_get("y", |v: &mut DVec3| v.y);
    engine.register_get("z", |v: &mut DVec3| v.z);
    engine.register_fn("+", |a: DVec3, b: DVec3| a + b);
    engine.register_fn("-", |a: DVec3, b: DVec3| a - b);
    engine.register_fn("-", |a: DVec3| -a);
    engine.register_fn("==", |a: DVec3, b: DVec3| a == b);
    engine.register_fn("!=", |a: DVec3, b: DVec3| a != b);
    reg_num(engine, "*", |a: DVec3, s: f64| a * s);
    reg_num_left(engine, "*", |s: f64, a: DVec3| a * s);
    reg_num(engine, "/", |a: DVec3, s: f64| a / s);
    engine.register_fn("dot", |a: DVec3, b: DVec3| a.dot(b));
    engine.register_fn("cross", |a: DVec3, b: DVec3| a.cross(b));
    engine.register_fn("length", |a: &mut DVec3| a.length());
    engine.register_fn("distance", |a: DVec3, b: DVec3| a.distance(b));
    engine.register_fn("normalize", |a: &mut DVec3| -> RhaiResult<DVec3> {
        let len = a.length();
        if !len.is_finite() || len < 1e-12 {
            return api(
                format!("{} has no direction (zero length)", fmt_vec3(*a)),
                "normalize a non-zero vector",
            );
        }
        Ok(*a / len)
    });
    engine.register_fn(
        "lerp",
        |a: DVec3, b: DVec3, t: Dynamic| -> RhaiResult<DVec3> { Ok(a.lerp(b, to_f64(&t, "t")?)) },
    );
    engine.register_fn("to_string", |a: &mut DVec3| fmt_vec3(*a));
    engine.register_fn("to_debug", |a: &mut DVec3| fmt_vec3(*a));
    engine.register_fn("to_array", |a: &mut DVec3| -> Array {
        vec![a.x.into(), a.y.into(), a.z.into()]
    });
}

fn register_quat(engine: &mut Engine) {
    engine.register_type_with_name::<DQuat>("Quat");
    engine.register_fn("quat", |w: Dynamic, x: Dynamic, y: Dynamic, z: Dynamic| {
        make_quat(&w, &x, &y, &z)
    });
    engine.register_fn("quat_identity", || DQuat::IDENTITY);
    engine.register_fn(
        "rot",
        |axis: Dynamic, angle: Dynamic| -> RhaiResult<DQuat> {
            let a = to_axis(&axis, "the rotation axis")?;
            let len = a.length();
            if !len.is_finite() || len < 1e-12 {
                return api(
                    "the rotation axis has zero length",
                    "give a non-zero axis, e.g. \"y\" or vec3(0, 1, 0)",
                );
            }
            Ok(DQuat::from_axis_angle(
                a / len,
                to_angle(&angle, "the angle")?,
            ))
        },
    );
    engine.register_fn(
        "euler",
        |order: Dynamic, a: Dynamic, b: Dynamic, c: Dynamic| -> RhaiResult<DQuat> {
            let order = parse_order(&order)?;
            Ok(euler_to_quat(
                order,
                [
                    to_angle(&a, "the first angle")?,
                    to_angle(&b, "the second angle")?,
                    to_angle(&c, "the third angle")?,
                ],
            ))
        },
    );
    engine.register_get("w", |q: &mut DQuat| q.w);
    engine.register_get("x", |q: &mut DQuat| q.x);
    engine.register_get("y", |q: &mut DQuat| q.y);
    engine.register_get("z", |q: &mut DQuat| q.z);
    engine.register_fn("*", |a: DQuat, b: DQuat| (a * b).normalize());
    engine.register_fn("*", |a: DQuat, v: DVec3| a * v);
    engine.register_fn("==", |a: DQuat, b: DQuat| a == b);
    engine.register_fn("!=", |a: DQuat, b: DQuat| a != b);
    engine.register_fn("inverse", |q: &mut DQuat| q.conjugate());
    engine.register_fn("angle", |q: &mut DQuat| {
        Angle(2.0 * q.w.abs().min(1.0).acos())
    });
    engine.register_fn("angle_to", |a: DQuat, b: DQuat| {
        Angle(crate::math::quat_angle_between(a, b))
    });
    engine.register_fn(
        "to_euler",
        |q: &mut DQuat, order: Dynamic| -> RhaiResult<Array> {
            let order = parse_order(&order)?;
            Ok(quat_to_euler(order, *q)
                .into_iter()
                .map(|a| Dynamic::from(Angle(a)))
                .collect())
        },
    );
    engine.register_fn(
        "slerp",
        |a: DQuat, b: DQuat, t: Dynamic| -> RhaiResult<DQuat> { Ok(a.slerp(b, to_f64(&t, "t")?)) },
    );
    engine.register_fn("to_string", |q: &mut DQuat| fmt_quat(*q));
    engine.register_fn("to_debug", |q: &mut DQuat| fmt_quat(*q));
}

fn register_angle(engine: &mut Engine) {
    engine.register_type_with_name::<Angle>("Angle");
    engine.register_fn("deg", |x: Dynamic| -> RhaiResult<Angle> {
        Ok(Angle(to_f64(&x, "degrees")?.to_radians()))
    });
    engine.register_fn("rad", |x: Dynamic| -> RhaiResult<Angle> {
        Ok(Angle(to_f64(&x, "radians")?))
    });
    engine.register_get("deg", |a: &mut Angle| a.0.to_degrees());
    engine.register_get("rad", |a: &mut Angle| a.0);
    engine.register_fn("+", |a: Angle, b: Angle| Angle(a.0 + b.0));
    engine.register_fn("-", |a: Angle, b: Angle| Angle(a.0 - b.0));
    engine.register_fn("-", |a: Angle| Angle(-a.0));
    reg_num(engine, "*", |a: Angle, s: f64| Angle(a.0 * s));
    reg_num_left(engine, "*", |s: f64, a: Angle| Angle(a.0 * s));
    reg_num(engine, "/", |a: Angle, s: f64| Angle(a.0 / s));
    engine.register_fn("/", |a: Angle, b: Angle| a.0 / b.0);
    engine.register_fn("==", |a: Angle, b: Angle| a.0 == b.0);
    engine.register_fn("!=", |a: Angle, b: Angle| a.0 != b.0);
    engine.register_fn("<", |a: Angle, b: Angle| a.0 < b.0);
    engine.register_fn("<=", |a: Angle, b: Angle| a.0 <= b.0);
    engine.register_fn(">", |a: Angle, b: Angle| a.0 > b.0);
    engine.register_fn(">=", |a: Angle, b: Angle| a.0 >= b.0);
    engine.register_fn("sin", |a: Angle| a.0.sin());
    engine.register_fn("cos", |a: Angle| a.0.cos());
    engine.register_fn("tan", |a: Angle| a.0.tan());
    engine.register_fn("abs", |a: Angle| Angle(a.0.abs()));
    engine.register_fn("to_string", |a: &mut Angle| fmt_angle(*a));
    engine.register_fn("to_debug", |a: &mut Angle| fmt_angle(*a));
}
