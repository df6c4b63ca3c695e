//! The BVH reader's MOTION section: `Frames:`, `Frame Time:`, then one line of channel
//! values per frame, each line turned into one pose per skeleton (position channels
//! replacing or adding to the OFFSET as [`BvhPositions`] says; angles in degrees).

use glam::{DQuat, DVec3};

use super::ImportError;
use super::bvh_read::{BvhReadOptions, Slot, TurnKind, axis_vec};
use super::bvh_read_syntax::{Channel, Cursor, RawJoint, Token, parse_number};
use super::channels::Interpolation;
use super::imported::ImportedAnimation;
use crate::model::SkeletonIndex;
use crate::pose::Pose;
use crate::skeleton::{JointId, Skeleton};

#[cfg(doc)]
use super::bvh_read::BvhPositions;

/// How far a channel's value may stray from its first frame's and still count as holding
/// one value in every frame, relative to the value's size (absolute below one file unit or
/// degree): far below the 6 decimals most files print, so only the same number written
/// again (or a writer's rounding in its 10th significant digit) is one value.
pub(super) const HELD_TOLERANCE: f64 = 1e-9;

/// Whether `x` is `first` within [`HELD_TOLERANCE`].
fn same(first: f64, x: f64) -> bool {
    (x - first).abs() <= HELD_TOLERANCE * first.abs().max(x.abs()).max(1.0)
}

/// The MOTION section's numbers, read before the joints are built: whether a joint's
/// position or rotation channels hold one value in every frame decides what it becomes.
pub(super) struct Motion {
    frame_count: usize,
    dt: f64,
    /// Channels per frame.
    total: usize,
    /// The channel values, frame after frame (`total` a frame).
    values: Vec<f64>,
    /// What the reading noticed (extra lines, a hierarchy without channels).
    pub(super) notes: Vec<String>,
}

/// Reads the MOTION section after the hierarchy: every frame line's values.
pub(super) fn read_values(c: &mut Cursor<'_>, raw: &[RawJoint]) -> Result<Motion, ImportError> {
    let (frame_count, dt, mut line) = motion_header(c)?;
    let total: usize = raw.iter().map(|j| j.channels.len()).sum();
    let mut motion = Motion {
        frame_count,
        dt,
        total,
        values: Vec::new(),
        notes: Vec::new(),
    };
    if total == 0 {
        no_channels(c, line, frame_count, &mut motion.notes)?;
        return Ok(motion);
    }
    let mut values = Vec::with_capacity(total);
    let lines = &c.lines;
    let mut read = 0;
    while read < frame_count {
        let Some(l) = lines.get(line) else {
            return Err(ImportError::bvh(
                lines.len().max(1),
                1,
                format!("the file ends after {read} of {frame_count} frames"),
            ));
        };
        line += 1;
        if l.trim().is_empty() {
            continue;
        }
        frame_values(l, line, &mut values)?;
        if values.len() != total {
            return Err(ImportError::bvh(
                line,
                1,
                format!(
                    "frame {} has {} values; the hierarchy has {total} channels",
                    read + 1,
                    values.len()
                ),
            ));
        }
        motion.values.extend_from_slice(&values);
        read += 1;
    }
    if lines[line.min(lines.len())..]
        .iter()
        .any(|l| !l.trim().is_empty())
    {
        motion.notes.push(format!("the file has more data lines than its {frame_count} frames; the extra lines were ignored"));
    }
    Ok(motion)
}

impl Motion {
    /// For each channel of the hierarchy (file order): its value when every frame holds
    /// that one value (within [`HELD_TOLERANCE`] of the first frame's), `None` when it
    /// changes or there is no frame.
    pub(super) fn held(&self) -> Vec<Option<f64>> {
        let Some(first) = self.values.get(..self.total) else {
            return vec![None; self.total];
        };
        let mut held = vec![true; self.total];
        for frame in self.values.chunks_exact(self.total.max(1)).skip(1) {
            for ((h, x), f) in held.iter_mut().zip(frame).zip(first) {
                *h &= same(*f, *x);
            }
        }
        held.iter()
            .zip(first)
            .map(|(h, f)| h.then_some(*f))
            .collect()
    }

    /// One animation per skeleton with a frame: each frame's values as one pose per
    /// skeleton.
    pub(super) fn animations(
        &self,
        raw: &[RawJoint],
        slots: &[Slot],
        skeletons: &[Skeleton],
        options: &BvhReadOptions,
    ) -> Result<Vec<ImportedAnimation>, ImportError> {
        if self.total == 0 {
            return Ok(Vec::new());
        }
        let mut frames: Vec<Vec<Pose>> = skeletons
            .iter()
            .map(|_| Vec::with_capacity(self.frame_count))
            .collect();
        let ids = slot_ids(slots, skeletons)?;
        let mut scratch = Scratch::default();
        for values in self.values.chunks_exact(self.total) {
            let poses = frame_poses(values, (raw, slots, &ids), skeletons, options, &mut scratch)?;
            for (list, p) in frames.iter_mut().zip(poses) {
                list.push(p);
            }
        }
        let (fps, dt) = (1.0 / self.dt, self.dt);
        let times: Vec<f64> = (0..self.frame_count).map(|k| k as f64 * dt).collect();
        Ok(frames
            .into_iter()
            .enumerate()
            .filter(|(_, f)| !f.is_empty())
            .map(|(k, frames)| ImportedAnimation {
                name: skeletons[k].name().to_string(),
                skeleton: SkeletonIndex(k),
                fps,
                times: times.clone(),
                frames,
                interpolation: Interpolation::Linear,
                joint_interpolation: Vec::new(),
                source: None,
            })
            .collect())
    }
}

/// A hierarchy without channels (every joint `CHANNELS 0`): its frames hold no values, so
/// writers put a blank line per frame or none at all, and nothing moves. The skeleton is
/// imported without an animation, with a note; a data line is still an error, since no
/// channel can take its values. (Counting blank lines as frames would let `Frames: 10^12`
/// ask for that many poses with nothing in the file to bound it.)
fn no_channels(
    c: &Cursor<'_>,
    line: usize,
    frame_count: usize,
    notes: &mut Vec<String>,
) -> Result<(), ImportError> {
    let rest = c.lines.get(line..).unwrap_or_default();
    if let Some((i, l)) = rest.iter().enumerate().find(|(_, l)| !l.trim().is_empty()) {
        let column = l.chars().take_while(|ch| ch.is_whitespace()).count() + 1;
        return Err(ImportError::bvh(
            line + i + 1,
            column,
            "a frame line with values, but the hierarchy has no channels (every joint has \
             `CHANNELS 0`) to take them"
                .to_owned(),
        ));
    }
    if frame_count > 0 {
        notes.push(format!(
            "the hierarchy has no channels, so its {frame_count} frames hold no values: the \
             skeleton was imported without an animation"
        ));
    }
    Ok(())
}

/// `Frames: N` and `Frame Time: DT` (either with its colon apart): the frame count, the
/// frame time in seconds (positive) and the 1-based line of the frame time (data starts on
/// the next line).
fn motion_header(c: &mut Cursor<'_>) -> Result<(usize, f64, usize), ImportError> {
    let frames_tok = c.expect("`Frames:`")?;
    let count = if frames_tok.text.eq_ignore_ascii_case("frames:") {
        c.expect("the frame count")?
    } else if frames_tok.text.eq_ignore_ascii_case("frames") {
        c.keyword(":")?;
        c.expect("the frame count")?
    } else {
        return Err(ImportError::bvh(
            frames_tok.line,
            frames_tok.column,
            format!("expected `Frames:`, found `{}`", frames_tok.text),
        ));
    };
    let frame_count = count.text.parse::<usize>().map_err(|_| {
        ImportError::bvh(
            count.line,
            count.column,
            format!("expected a frame count, found `{}`", count.text),
        )
    })?;
    c.keyword("Frame")?;
    let time_tok = c.expect("`Time:`")?;
    if !time_tok.text.eq_ignore_ascii_case("time:") {
        if time_tok.text.eq_ignore_ascii_case("time") {
            c.keyword(":")?;
        } else {
            return Err(ImportError::bvh(
                time_tok.line,
                time_tok.column,
                format!("expected `Time:`, found `{}`", time_tok.text),
            ));
        }
    }
    let dt_tok = c.expect("the frame time")?;
    let dt = parse_number(dt_tok, "the frame time in seconds")?;
    if dt <= 0.0 {
        return Err(ImportError::bvh(
            dt_tok.line,
            dt_tok.column,
            format!("the frame time {dt} is not positive"),
        ));
    }
    // Its rate `1 / dt` must be one every layer takes: a frame time of 1e-300 s put keys
    // closer than the 1 ns the language keeps them apart (the import wrote a script that
    // did not check), and 1e300 s put them past f32 in a glTF.
    if !super::fps_fits(1.0 / dt) {
        return Err(ImportError::bvh(
            dt_tok.line,
            dt_tok.column,
            format!(
                "the frame time {} s is outside {} s to {} s (a rate of {} to {} frames per \
                 second)",
                dt_tok.text,
                1.0 / super::MAX_FPS,
                1.0 / super::MIN_FPS,
                super::MIN_FPS,
                super::MAX_FPS
            ),
        ));
    }
    Ok((frame_count, dt, dt_tok.line))
}

/// The numbers of one frame line (`line`, 1-based) into `values`. A token's column is
/// counted only for the error it makes (searching the line for each token and counting
/// its characters was most of the reading of a 300,000-value line).
fn frame_values(l: &str, line: usize, values: &mut Vec<f64>) -> Result<(), ImportError> {
    values.clear();
    let mut rest = l;
    loop {
        let tail = rest.trim_start();
        if tail.is_empty() {
            return Ok(());
        }
        let len = tail.find(char::is_whitespace).unwrap_or(tail.len());
        let tok = &tail[..len];
        let x = match tok.parse::<f64>() {
            Ok(x) if x.is_finite() => x,
            _ => {
                let at = l.len() - tail.len();
                let t = Token {
                    text: tok,
                    line,
                    column: l[..at].chars().count() + 1,
                };
                parse_number(t, "a channel value")?
            }
        };
        values.push(x);
        rest = &tail[len..];
    }
}

/// The joints of a raw joint's [`Slot`], found once for every frame: `(slide, turn)`.
type SlotIds = (Option<JointId>, Option<JointId>);

/// Each slot's joints, looked up by name once (each frame looked every joint up again).
fn slot_ids(slots: &[Slot], skeletons: &[Skeleton]) -> Result<Vec<SlotIds>, ImportError> {
    slots
        .iter()
        .map(|slot| {
            let sk = &skeletons[slot.skeleton];
            if slot.kind == TurnKind::Root {
                return Ok((None, Some(sk.find(slot.turn.as_deref().unwrap_or(""))?)));
            }
            let slide = slot.slide.as_deref().map(|n| sk.find(n)).transpose()?;
            let turn = slot.turn.as_deref().map(|n| sk.find(n)).transpose()?;
            Ok((slide, turn))
        })
        .collect()
}

/// The per-joint lists of [`frame_poses`], kept from joint to joint and frame to frame.
#[derive(Default)]
struct Scratch {
    pos: Vec<(usize, f64)>,
    rot_axes: Vec<usize>,
    rot_vals: Vec<f64>,
    slide: Vec<f64>,
}

/// One frame's values as one pose per skeleton.
fn frame_poses(
    values: &[f64],
    (raw, slots, ids): (&[RawJoint], &[Slot], &[SlotIds]),
    skeletons: &[Skeleton],
    options: &BvhReadOptions,
    scratch: &mut Scratch,
) -> Result<Vec<Pose>, ImportError> {
    let s = options.scale;
    let mut next = 0;
    let mut poses: Vec<Pose> = skeletons.iter().map(Pose::rest).collect();
    let Scratch {
        pos,
        rot_axes,
        rot_vals,
        slide,
    } = scratch;
    for ((j, slot), &(slide_id, turn_id)) in raw.iter().zip(slots).zip(ids) {
        let sk = &skeletons[slot.skeleton];
        let pose = &mut poses[slot.skeleton];
        let v = &values[next..next + j.channels.len()];
        next += j.channels.len();
        pos.clear();
        rot_axes.clear();
        rot_vals.clear();
        for (ch, x) in j.channels.iter().zip(v) {
            match ch {
                Channel::Position(a) => {
                    pos.push((*a, options.positions.displacement(*a, *x, j.offset, s)));
                }
                Channel::Rotation(a) => {
                    rot_axes.push(*a);
                    rot_vals.push(x.to_radians());
                }
            }
        }
        let quat = rot_axes
            .iter()
            .zip(rot_vals.iter())
            .fold(DQuat::IDENTITY, |q, (a, x)| {
                q * DQuat::from_axis_angle(axis_vec(*a), *x)
            });
        if slot.kind == TurnKind::Root {
            let Some(id) = turn_id else { continue };
            let mut p = DVec3::ZERO;
            for (a, x) in pos.iter() {
                p[*a] += x;
            }
            pose.set_coords(sk, id, &p.to_array())?;
            pose.set_rotation(sk, id, quat)?;
            continue;
        }
        if let Some(id) = slide_id {
            slide.clear();
            slide.extend(pos.iter().map(|x| x.1));
            pose.set_coords(sk, id, slide)?;
        }
        if let Some(id) = turn_id {
            match slot.kind {
                TurnKind::Gimbal => {
                    pose.set_coords(sk, id, &[rot_vals[2], rot_vals[1], rot_vals[0]])?;
                }
                TurnKind::Free => pose.set_rotation(sk, id, quat)?,
                TurnKind::Axes if rot_vals.is_empty() => {}
                _ => pose.set_coords(sk, id, rot_vals)?,
            }
        }
    }
    Ok(poses)
}
