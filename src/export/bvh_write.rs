//! The BVH writer (Biovision hierarchy: `HIERARCHY` with nested `ROOT`/`JOINT`/`End Site`,
//! then `MOTION` with one line of channel values per frame).
//!
//! Layout (CONVENTIONS.md, Files):
//! - the ROOT has 6 channels, `Xposition Yposition Zposition` then its rotation; its OFFSET is
//!   `0 0 0` and its rest position is carried in the position channels, because readers
//!   disagree on whether position channels add to the OFFSET or replace it;
//! - a gimbal joint writes its three rotation channels in its declared order
//!   ([`EulerOrder::bvh_channels`]: BVH lists rotations in multiplication order);
//! - hinge, universal and free joints (and the root and translational joints) write three
//!   rotation channels in [`BvhWriteOptions::rotation_order`] (default `YXZ`, i.e.
//!   `Zrotation Xrotation Yrotation`, the order of most motion-capture files): BVH has no
//!   hinge or quaternion channel, and three channels are what every reader accepts;
//! - a translational joint writes 6 channels, `Xposition Yposition Zposition` with OFFSET
//!   `0 0 0` (for the same reason as the root), then three rotation channels in
//!   [`BvhWriteOptions::rotation_order`] holding its rest orientation (zeros without one):
//!   6 channels is what readers expect of a joint that translates (Blender writes every
//!   unconnected bone so; Assimp 5.2 reads position channels only on a joint of exactly 6),
//!   and Kinema's reader makes one joint of it again, since its rotation channels hold one
//!   value in every frame (a translational joint; a rotating one at its place when its
//!   position channels hold one value too: a slide that does not move in the take);
//! - each effector becomes an `End Site` under its joint, and a leaf joint without one gets an
//!   `End Site` at its origin, since many readers expect a leaf to end in one;
//! - angles in degrees, lengths in metres times [`BvhWriteOptions::scale`],
//!   `Frame Time = 1 / fps`.
//!
//! A joint's rotation channels carry its whole local rotation `rest · M(q)` (BVH has no rest
//! orientation), decomposed by [`quat_to_euler`] and unwrapped frame to frame (each angle
//! within π of the previous frame's), except for a gimbal joint without rest orientation,
//! whose coordinates are written as they are.

use std::fmt::Write;

use glam::{DQuat, DVec3};

use super::channels::check_frames;
use super::error::{named_animation, named_pose};
use super::sampling::{CANCEL_EVERY, resample_until};
use super::{ExportError, ExportOptions};
use crate::fk::local_trs;
use crate::math::{EulerOrder, quat_to_euler};
use crate::model::{BakedAnimation, Model};
use crate::pose::Pose;
use crate::skeleton::{JointId, JointKind, Skeleton};

/// BVH output options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BvhWriteOptions {
    /// File units per metre (1 for metres, 100 for centimetres). Default 1.
    pub scale: f64,
    /// Write for a Z-up tool: the root's position and rotation are turned by +90° about X
    /// (Kinema's +Y up, +Z forward becomes +Z up, -Y forward). Default false.
    pub z_up: bool,
    /// The Euler order of root, translational, hinge, universal and free joints. Default
    /// [`EulerOrder::YXZ`] (`Zrotation Xrotation Yrotation`).
    pub rotation_order: EulerOrder,
    /// Frame rate of a single-pose export, frames per second. Default 30.
    pub pose_fps: f64,
}

impl Default for BvhWriteOptions {
    fn default() -> Self {
        Self {
            scale: 1.0,
            z_up: false,
            rotation_order: EulerOrder::YXZ,
            pose_fps: 30.0,
        }
    }
}

/// The rotation from Kinema's Y-up frame to a Z-up file's frame (+90° about X).
#[must_use]
pub(crate) fn y_up_to_z_up() -> DQuat {
    DQuat::from_rotation_x(std::f64::consts::FRAC_PI_2)
}

/// What a joint writes.
#[derive(Debug, Clone, Copy)]
struct Channels {
    position: bool,
    rotation: Option<EulerOrder>,
    /// Write the gimbal coordinates directly.
    direct: bool,
}

fn channels_of(skeleton: &Skeleton, id: JointId, order: EulerOrder) -> Channels {
    let j = skeleton.joint(id);
    let has_rest = j.rest() != DQuat::IDENTITY;
    match *j.kind() {
        JointKind::Root => Channels {
            position: true,
            rotation: Some(order),
            direct: false,
        },
        // 6 channels, rest orientation or not (module docs).
        JointKind::Translational { .. } => Channels {
            position: true,
            rotation: Some(order),
            direct: false,
        },
        JointKind::Gimbal { order: own } => Channels {
            position: false,
            rotation: Some(own),
            direct: !has_rest,
        },
        JointKind::Hinge { .. } | JointKind::Universal { .. } | JointKind::Free => Channels {
            position: false,
            rotation: Some(order),
            direct: false,
        },
    }
}

/// Appends `x` with 6 decimals, straight into `out` (no allocation per number); a value that
/// rounds to zero is written `0.000000`, without a sign.
fn num(out: &mut String, x: f64) {
    let start = out.len();
    let _ = write!(out, "{x:.6}");
    if out.get(start..) == Some("-0.000000") {
        out.truncate(start);
        out.push_str("0.000000");
    }
}

fn check(x: f64, what: impl FnOnce() -> String) -> Result<f64, ExportError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(ExportError::NonFinite { what: what() })
    }
}

/// The take to write: the chosen animation, or the chosen pose as one frame, or the first
/// animation, or the first skeleton's rest pose.
fn take(model: &Model, options: &ExportOptions) -> Result<(usize, BakedAnimation), ExportError> {
    let one_frame = |skeleton: usize, name: &str, pose: Pose| BakedAnimation {
        name: name.into(),
        skeleton: crate::model::SkeletonIndex(skeleton),
        fps: options.bake_fps.unwrap_or(options.bvh.pose_fps),
        times: vec![0.0],
        frames: vec![pose],
        pins: Vec::new(),
        goals: Vec::new(),
        contacts: Vec::new(),
        balance: Vec::new(),
    };
    let anim = if let Some(name) = &options.animation {
        named_animation(model, name)?.clone()
    } else if let Some(name) = &options.pose {
        let p = named_pose(model, name)?;
        one_frame(p.skeleton.0, name, p.pose.clone())
    } else if let Some(a) = model.animations.first() {
        a.clone()
    } else {
        let s = model.skeletons.first().ok_or(ExportError::EmptyModel)?;
        one_frame(0, "rest", Pose::rest(s))
    };
    let joints = model
        .skeletons
        .get(anim.skeleton.0)
        .map_or(1, Skeleton::len);
    let anim = match options.bake_fps {
        Some(fps) if anim.frames.len() > 1 => resample_until(&anim, fps, joints, &options.cancel)?,
        // BVH holds frames one `Frame Time` apart: a bake that keeps its keys' exact times
        // off its grid is resampled onto the grid (glTF keeps the key times).
        _ if anim.frames.len() > 1 && !on_grid(&anim) => {
            resample_until(&anim, anim.fps, joints, &options.cancel)?
        }
        _ => anim,
    };
    Ok((anim.skeleton.0, anim))
}

/// Whether `anim`'s frames stand at `start + k / fps` (the last one at the end), the only
/// times a BVH file can hold.
fn on_grid(anim: &BakedAnimation) -> bool {
    let (Some(&start), Some(&end)) = (anim.times.first(), anim.times.last()) else {
        return true;
    };
    if !(anim.fps.is_finite() && anim.fps > 0.0 && (end - start) * anim.fps < 1e8) {
        return true; // refused later, with its own message
    }
    let grid = super::sampling::frame_times(start, end, anim.fps);
    grid.len() == anim.times.len()
        && grid
            .iter()
            .zip(&anim.times)
            .all(|(g, t)| (g - t).abs() <= 1e-9 * (1.0 + g.abs()))
}

/// The BVH text of one take of `model` (see the module docs for the layout and
/// [`ExportOptions`] for which take).
///
/// # Errors
/// [`ExportError::EmptyModel`], [`ExportError::UnknownAnimation`],
/// [`ExportError::UnknownPose`], [`ExportError::InvalidFps`],
/// [`ExportError::Inconsistent`] (frames that do not fit the skeleton), and
/// [`ExportError::NonFinite`] for any NaN or infinite value.
pub fn bvh_string(model: &Model, options: &ExportOptions) -> Result<String, ExportError> {
    let (si, anim) = take(model, options)?;
    let skeleton = model
        .skeleton(crate::model::SkeletonIndex(si))
        .ok_or_else(|| ExportError::Inconsistent {
            what: format!("animation `{}` refers to a missing skeleton", anim.name),
        })?;
    let o = options.bvh;
    check_take(skeleton, &anim, &o)?;
    let chans: Vec<Channels> = skeleton
        .joint_ids()
        .map(|id| channels_of(skeleton, id, o.rotation_order))
        .collect();
    let mut out =
        String::with_capacity(64 * skeleton.len() + anim.frames.len() * skeleton.len() * 30);
    out.push_str("HIERARCHY\n");
    Hierarchy {
        out: &mut out,
        skeleton,
        chans: &chans,
        scale: o.scale,
    }
    .write()?;
    out.push_str("MOTION\n");
    let _ = writeln!(out, "Frames: {}", anim.frames.len());
    let _ = writeln!(out, "Frame Time: {:.10}", 1.0 / anim.fps);
    let to_file = if o.z_up {
        y_up_to_z_up()
    } else {
        DQuat::IDENTITY
    };
    let mut prev: Vec<[f64; 3]> = vec![[0.0; 3]; skeleton.len()];
    for (k, pose) in anim.frames.iter().enumerate() {
        if k % CANCEL_EVERY == 0 && options.cancel.is_cancelled() {
            return Err(ExportError::Cancelled);
        }
        for (i, joint) in skeleton.joints().iter().enumerate() {
            let what =
                |part: &'static str| move || format!("frame {k}, joint `{}`, {part}", joint.name());
            let (mut t, mut r) = local_trs(joint, pose);
            if joint.parent().is_none() {
                t = to_file * t;
                r = to_file * r;
            }
            let c = chans[i];
            if c.position {
                for x in (t * o.scale).to_array() {
                    num(&mut out, check(x, what("position"))?);
                    out.push(' ');
                }
            }
            if let Some(order) = c.rotation {
                let direct = c.direct.then(|| pose.coords_all().get(joint.coord_range()));
                let angles =
                    rotation_angles(order, r, direct.flatten(), (k > 0).then_some(prev[i]));
                prev[i] = angles;
                // Channels are written in file (multiplication) order: the reverse of the
                // application order the angles are in.
                for n in [2, 1, 0] {
                    num(&mut out, check(angles[n].to_degrees(), what("rotation"))?);
                    out.push(' ');
                }
            }
        }
        if out.ends_with(' ') {
            out.pop();
        }
        out.push('\n');
    }
    Ok(out)
}

/// Refuses a take that cannot be written: a scale or rate that is not a positive number,
/// frames that do not fit the skeleton.
fn check_take(
    skeleton: &Skeleton,
    anim: &BakedAnimation,
    o: &BvhWriteOptions,
) -> Result<(), ExportError> {
    if !(o.scale.is_finite() && o.scale > 0.0) {
        return Err(ExportError::Inconsistent {
            what: format!("BVH scale {} is not a positive number", o.scale),
        });
    }
    if !(anim.fps.is_finite() && anim.fps > 0.0) {
        return Err(ExportError::InvalidFps { fps: anim.fps });
    }
    check_frames(skeleton, anim)
}

/// A joint's rotation angles in application order (radians): its gimbal coordinates as
/// they are (`direct`), or its local rotation `r` decomposed in `order`, each angle within
/// π of the previous frame's (`prev`).
fn rotation_angles(
    order: EulerOrder,
    r: DQuat,
    direct: Option<&[f64]>,
    prev: Option<[f64; 3]>,
) -> [f64; 3] {
    if let Some(q) = direct {
        return [0, 1, 2].map(|n| q.get(n).copied().unwrap_or(0.0));
    }
    let mut a = quat_to_euler(order, r);
    if let Some(prev) = prev {
        for (x, p) in a.iter_mut().zip(prev) {
            *x += std::f64::consts::TAU * ((p - *x) / std::f64::consts::TAU).round();
        }
    }
    a
}

/// Deepest indentation written (tabs); deeper joints are written at this depth, so the file
/// stays linear in the number of joints.
pub const MAX_INDENT: usize = 32;

/// The `HIERARCHY` section: each joint's `ROOT`/`JOINT` block with its OFFSET and CHANNELS,
/// its End Sites, then its children, written depth first without recursion (a chain of any
/// length fits the stack).
struct Hierarchy<'a> {
    out: &'a mut String,
    skeleton: &'a Skeleton,
    chans: &'a [Channels],
    /// File units per metre.
    scale: f64,
}

impl Hierarchy<'_> {
    fn write(&mut self) -> Result<(), ExportError> {
        enum Step {
            Open(JointId),
            Close(usize),
        }
        let mut stack = vec![Step::Open(JointId::ROOT)];
        while let Some(step) = stack.pop() {
            match step {
                Step::Close(depth) => self.line(depth, "}"),
                Step::Open(id) => {
                    let depth = self.joint(id)?;
                    stack.push(Step::Close(depth));
                    for &k in self.skeleton.children(id).iter().rev() {
                        stack.push(Step::Open(k));
                    }
                }
            }
        }
        Ok(())
    }

    /// Opens joint `id`'s block: its header, OFFSET, CHANNELS and End Sites; returns its
    /// depth.
    fn joint(&mut self, id: JointId) -> Result<usize, ExportError> {
        let j = self.skeleton.joint(id);
        let depth = j.depth();
        let c = self.chans[id.index()];
        self.tabs(depth);
        let _ = writeln!(
            self.out,
            "{} {}",
            if depth == 0 { "ROOT" } else { "JOINT" },
            j.name()
        );
        self.line(depth, "{");
        let offset = if c.position { DVec3::ZERO } else { j.offset() };
        self.offset(depth + 1, offset, j.name())?;
        self.tabs(depth + 1);
        let n = 3 * usize::from(c.position) + 3 * usize::from(c.rotation.is_some());
        let _ = write!(self.out, "CHANNELS {n}");
        if c.position {
            self.out.push_str(" Xposition Yposition Zposition");
        }
        if let Some(order) = c.rotation {
            for l in order.bvh_channels() {
                let _ = write!(self.out, " {l}rotation");
            }
        }
        self.out.push('\n');
        // End Sites are written before the child joints are opened (they are leaves of this
        // joint; the order of siblings carries no meaning in BVH).
        let mut sites = 0;
        for e in self.skeleton.effectors().iter().filter(|e| e.joint() == id) {
            self.end_site(depth + 1, e.offset(), e.name())?;
            sites += 1;
        }
        if sites == 0 && self.skeleton.children(id).is_empty() {
            self.end_site(depth + 1, DVec3::ZERO, j.name())?;
        }
        Ok(depth)
    }

    fn end_site(&mut self, depth: usize, offset: DVec3, what: &str) -> Result<(), ExportError> {
        self.line(depth, "End Site");
        self.line(depth, "{");
        self.offset(depth + 1, offset, what)?;
        self.line(depth, "}");
        Ok(())
    }

    fn offset(&mut self, depth: usize, v: DVec3, what: &str) -> Result<(), ExportError> {
        self.tabs(depth);
        self.out.push_str("OFFSET");
        for x in (v * self.scale).to_array() {
            self.out.push(' ');
            num(self.out, check(x, || format!("the offset of `{what}`"))?);
        }
        self.out.push('\n');
        Ok(())
    }

    fn line(&mut self, depth: usize, text: &str) {
        self.tabs(depth);
        self.out.push_str(text);
        self.out.push('\n');
    }

    /// Indentation stops deepening at [`MAX_INDENT`] tabs: braces carry the nesting, and a
    /// 99,999-joint chain indented in full was quadratic in size (OOM at 24 GB).
    fn tabs(&mut self, depth: usize) {
        self.out
            .extend(std::iter::repeat_n('\t', depth.min(MAX_INDENT)));
    }
}

#[cfg(test)]
mod tests {
    use super::num;

    #[test]
    fn numbers_have_six_decimals_and_no_negative_zero() {
        let mut out = String::from("x ");
        for v in [-1e-9, -0.5, 1.25, 0.0, -0.0] {
            num(&mut out, v);
            out.push(' ');
        }
        assert_eq!(out, "x 0.000000 -0.500000 1.250000 0.000000 0.000000 ");
    }
}
