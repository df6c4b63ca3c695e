//! Blending two poses: linear interpolation of plain coordinates and slerp of quaternions
//! (`kinema render` draws an animation between its frames with it). The REPL's takes are
//! baked by the language, from the text `:save` writes (see `lang_bridge.rs`), not here.

use crate::pose::Pose;

/// The pose between `a` (at 0) and `b` (at 1).
#[must_use]
pub fn blend(a: &Pose, b: &Pose, u: f64) -> Pose {
    let mut out = a.clone();
    for (o, (x, y)) in out
        .coords_all_mut()
        .iter_mut()
        .zip(a.coords_all().iter().zip(b.coords_all()))
    {
        *o = x + (y - x) * u;
    }
    for (o, (x, y)) in out
        .rotations_all_mut()
        .iter_mut()
        .zip(a.rotations_all().iter().zip(b.rotations_all()))
    {
        *o = x.slerp(*y, u).normalize();
    }
    out
}
