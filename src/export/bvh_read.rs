//! The BVH reader: the motion-capture layout of CMU, Blender, MotionBuilder and our own
//! writer (`HIERARCHY`, `ROOT`/`JOINT` blocks with `OFFSET` and `CHANNELS`, `End Site`,
//! `MOTION`, `Frames:`, `Frame Time:`, then one line of values per frame), several ROOTs
//! included (one skeleton each).
//!
//! Joint types, chosen from the channels (each guess is reported in [`Imported::notes`]):
//! - the ROOT is Kinema's root; its position channels add to its OFFSET;
//! - three rotation channels on distinct axes make a gimbal joint of the matching order
//!   ([`EulerOrder::from_bvh_channels`]), two a universal joint, one a hinge; other
//!   rotation lists (a repeated axis) a free joint;
//! - position channels make a translational joint along the listed axes, adding to the
//!   OFFSET; a joint with both position and rotation channels becomes a translational joint
//!   `NAME_slide` carrying a rotating joint `NAME`;
//! - each `End Site` becomes an effector `PARENT_end` (`PARENT_end2`, ... when there are
//!   several).
//!
//! Names are made to follow Kinema's rules (spaces and `[ ] . : /` become `_`, at most 63
//! bytes, unique). Lengths are multiplied by [`BvhReadOptions::scale`]; a Z-up file
//! ([`BvhReadOptions::z_up`]) is turned at the root, by -90° about X, so the core stays +Y up.
//! Every malformed input is an [`ImportError`] with its line and column, never a panic.

use std::collections::HashSet;
use std::path::Path;

use glam::{DQuat, DVec3};

use super::channels::Interpolation;
use super::imported::{Imported, ImportedAnimation, unique_name};
use super::{ImportError, bvh_write::y_up_to_z_up};
use crate::math::EulerOrder;
use crate::model::SkeletonIndex;
use crate::pose::Pose;
use crate::skeleton::{DraftId, JointDef, JointKind, Skeleton, SkeletonBuilder};

/// BVH input options.
#[derive(Debug, Clone, PartialEq)]
pub struct BvhReadOptions {
    /// Metres per file unit (0.01 for a file in centimetres, 0.0254 for inches). Default 1.
    pub scale: f64,
    /// The file comes from a Z-up tool (+Z up, -Y forward). Default false.
    pub z_up: bool,
}

impl Default for BvhReadOptions {
    fn default() -> Self {
        Self {
            scale: 1.0,
            z_up: false,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Channel {
    Position(usize),
    Rotation(usize),
}

#[derive(Debug)]
struct RawJoint {
    name: String,
    parent: Option<usize>,
    offset: DVec3,
    channels: Vec<Channel>,
    end_sites: Vec<DVec3>,
    line: usize,
}

/// Walks the text token by token, tracking line and column (1-based).
struct Cursor<'a> {
    lines: Vec<&'a str>,
    line: usize,
    byte: usize,
}

#[derive(Debug, Clone, Copy)]
struct Token<'a> {
    text: &'a str,
    line: usize,
    column: usize,
}

impl<'a> Cursor<'a> {
    fn new(text: &'a str) -> Self {
        Self {
            lines: text.lines().collect(),
            line: 0,
            byte: 0,
        }
    }

    fn end_error(&self, what: &str) -> ImportError {
        ImportError::bvh(
            self.lines.len().max(1),
            self.lines.last().map_or(1, |l| l.chars().count() + 1),
            format!("the file ends where {what} was expected"),
        )
    }

    fn next_token(&mut self) -> Option<Token<'a>> {
        while self.line < self.lines.len() {
            let l = self.lines[self.line];
            let rest = l.get(self.byte..).unwrap_or("");
            let skip = rest.len() - rest.trim_start().len();
            let start = self.byte + skip;
            if start >= l.len() {
                self.line += 1;
                self.byte = 0;
                continue;
            }
            let tail = &l[start..];
            let len = tail.find(char::is_whitespace).unwrap_or(tail.len());
            self.byte = start + len;
            return Some(Token {
                text: &tail[..len],
                line: self.line + 1,
                column: l[..start].chars().count() + 1,
            });
        }
        None
    }

    fn expect(&mut self, what: &str) -> Result<Token<'a>, ImportError> {
        self.next_token().ok_or_else(|| self.end_error(what))
    }

    fn keyword(&mut self, word: &str) -> Result<Token<'a>, ImportError> {
        let t = self.expect(&format!("`{word}`"))?;
        if t.text.eq_ignore_ascii_case(word) {
            Ok(t)
        } else {
            Err(ImportError::bvh(
                t.line,
                t.column,
                format!("expected `{word}`, found `{}`", t.text),
            ))
        }
    }

    /// The rest of the current line (a joint name may contain spaces), without a trailing `{`.
    fn rest_of_line(&mut self, after: Token<'a>) -> Result<(String, bool), ImportError> {
        let l = self.lines.get(self.line).copied().unwrap_or("");
        let rest = if after.line == self.line + 1 {
            l.get(self.byte..).unwrap_or("").trim()
        } else {
            ""
        };
        self.byte = l.len();
        let (name, brace) = match rest.strip_suffix('{') {
            Some(n) => (n.trim(), true),
            None => (rest, false),
        };
        if name.is_empty() {
            return Err(ImportError::bvh(
                after.line,
                after.column,
                format!("`{}` needs a name on the same line", after.text),
            ));
        }
        Ok((name.to_string(), brace))
    }

    fn number(&mut self, what: &str) -> Result<f64, ImportError> {
        let t = self.expect(what)?;
        parse_number(t, what)
    }
}

fn parse_number(t: Token<'_>, what: &str) -> Result<f64, ImportError> {
    match t.text.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(ImportError::bvh(
            t.line,
            t.column,
            format!("expected {what} (a finite number), found `{}`", t.text),
        )),
    }
}

fn parse_channel(t: Token<'_>) -> Result<Channel, ImportError> {
    let lower = t.text.to_ascii_lowercase();
    let axis = |c: Option<char>| match c {
        Some('x') => Some(0),
        Some('y') => Some(1),
        Some('z') => Some(2),
        _ => None,
    };
    let a = axis(lower.chars().next());
    match (a, lower.get(1..).unwrap_or("")) {
        (Some(a), "position") => Ok(Channel::Position(a)),
        (Some(a), "rotation") => Ok(Channel::Rotation(a)),
        _ => Err(ImportError::bvh(
            t.line,
            t.column,
            format!(
                "unknown channel `{}` (expected Xposition ... Zrotation)",
                t.text
            ),
        )),
    }
}

/// Parses the HIERARCHY section into joints in file order (parents first).
fn parse_hierarchy(c: &mut Cursor<'_>) -> Result<Vec<RawJoint>, ImportError> {
    c.keyword("HIERARCHY")?;
    let mut joints: Vec<RawJoint> = Vec::new();
    // Open blocks: Some(joint index) for a joint, None for an End Site.
    let mut stack: Vec<Option<usize>> = Vec::new();
    loop {
        let t = c.expect(if stack.is_empty() {
            "`ROOT` or `MOTION`"
        } else {
            "`OFFSET`, `CHANNELS`, `JOINT`, `End Site` or `}`"
        })?;
        let word = t.text.to_ascii_uppercase();
        let in_block = !stack.is_empty();
        match word.as_str() {
            "MOTION" if !in_block => {
                if joints.is_empty() {
                    return Err(ImportError::bvh(
                        t.line,
                        t.column,
                        "`MOTION` before any `ROOT`",
                    ));
                }
                return Ok(joints);
            }
            "ROOT" | "JOINT" => {
                if (word == "ROOT") == in_block {
                    let msg = if in_block {
                        "`ROOT` inside a joint (use `JOINT`)"
                    } else {
                        "`JOINT` outside a `ROOT`"
                    };
                    return Err(ImportError::bvh(t.line, t.column, msg));
                }
                let parent = match stack.last() {
                    Some(Some(p)) => Some(*p),
                    Some(None) => {
                        return Err(ImportError::bvh(
                            t.line,
                            t.column,
                            "a joint inside an `End Site`",
                        ));
                    }
                    None => None,
                };
                let (name, brace) = c.rest_of_line(t)?;
                if !brace {
                    c.keyword("{")?;
                }
                joints.push(RawJoint {
                    name,
                    parent,
                    offset: DVec3::ZERO,
                    channels: Vec::new(),
                    end_sites: Vec::new(),
                    line: t.line,
                });
                stack.push(Some(joints.len() - 1));
            }
            "END" if in_block => {
                let site = c.expect("`Site`")?;
                let brace = site.text.ends_with('{');
                if !site.text.trim_end_matches('{').eq_ignore_ascii_case("site") {
                    return Err(ImportError::bvh(
                        site.line,
                        site.column,
                        format!("expected `Site`, found `{}`", site.text),
                    ));
                }
                if !brace {
                    c.keyword("{")?;
                }
                match stack.last() {
                    Some(Some(j)) => {
                        let j = *j;
                        joints[j].end_sites.push(DVec3::ZERO);
                    }
                    _ => {
                        return Err(ImportError::bvh(
                            t.line,
                            t.column,
                            "an `End Site` inside an `End Site`",
                        ));
                    }
                }
                stack.push(None);
            }
            "OFFSET" if in_block => {
                let v = DVec3::new(
                    c.number("an OFFSET x")?,
                    c.number("an OFFSET y")?,
                    c.number("an OFFSET z")?,
                );
                match stack.last() {
                    Some(Some(j)) => joints[*j].offset = v,
                    _ => {
                        // The End Site's offset: the last site of the enclosing joint.
                        if let Some(Some(j)) = stack.iter().rev().nth(1)
                            && let Some(site) = joints[*j].end_sites.last_mut()
                        {
                            *site = v;
                        }
                    }
                }
            }
            "CHANNELS" if in_block => {
                let Some(Some(j)) = stack.last().copied() else {
                    return Err(ImportError::bvh(
                        t.line,
                        t.column,
                        "`CHANNELS` inside an `End Site`",
                    ));
                };
                let nt = c.expect("a channel count")?;
                let n = nt
                    .text
                    .parse::<usize>()
                    .ok()
                    .filter(|n| *n <= 64)
                    .ok_or_else(|| {
                        ImportError::bvh(
                            nt.line,
                            nt.column,
                            format!("expected a channel count (0 to 64), found `{}`", nt.text),
                        )
                    })?;
                let mut list = Vec::with_capacity(n);
                for _ in 0..n {
                    let ct = c.expect("a channel name")?;
                    let ch = parse_channel(ct)?;
                    if list.contains(&ch) && matches!(ch, Channel::Position(_)) {
                        return Err(ImportError::bvh(
                            ct.line,
                            ct.column,
                            format!("channel `{}` is listed twice", ct.text),
                        ));
                    }
                    list.push(ch);
                }
                joints[j].channels = list;
            }
            "}" if in_block => {
                stack.pop();
            }
            _ => {
                let expected = if in_block {
                    "`OFFSET`, `CHANNELS`, `JOINT`, `End Site` or `}`"
                } else {
                    "`ROOT` or `MOTION`"
                };
                return Err(ImportError::bvh(
                    t.line,
                    t.column,
                    format!("expected {expected}, found `{}`", t.text),
                ));
            }
        }
    }
}

/// How one raw joint maps to the built skeleton.
#[derive(Debug, Clone)]
struct Slot {
    skeleton: usize,
    /// Joint that takes the position channels (the root, or a translational joint).
    slide: Option<String>,
    /// Joint that takes the rotation channels.
    turn: Option<String>,
    kind: TurnKind,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum TurnKind {
    Root,
    Gimbal,
    Axes,
    Free,
}

fn axis_vec(a: usize) -> DVec3 {
    [DVec3::X, DVec3::Y, DVec3::Z][a.min(2)]
}

/// Reads BVH text.
///
/// # Errors
/// [`ImportError::Malformed`] with the line and column of the first problem (a missing or
/// unexpected keyword, a bad number, a frame with the wrong number of values, a file that
/// ends early), [`ImportError::Skeleton`] when the hierarchy is not a valid skeleton.
pub fn read_bvh_str(text: &str, options: &BvhReadOptions) -> Result<Imported, ImportError> {
    read_named(text, options, "take")
}

/// Reads a BVH file; the skeleton and the animation take the file's stem as name.
///
/// # Errors
/// [`ImportError::Io`] and the errors of [`read_bvh_str`].
pub fn read_bvh(path: &Path, options: &BvhReadOptions) -> Result<Imported, ImportError> {
    let bytes = crate::files::read_bytes(path, crate::files::MAX_DATA_BYTES).map_err(|source| {
        ImportError::Io {
            path: path.to_path_buf(),
            source,
        }
    })?;
    let text = String::from_utf8_lossy(&bytes);
    let stem = path
        .file_stem()
        .map_or_else(|| "take".into(), |s| s.to_string_lossy().into_owned());
    read_named(&text, options, &stem)
}

fn read_named(text: &str, options: &BvhReadOptions, name: &str) -> Result<Imported, ImportError> {
    if !(options.scale.is_finite() && options.scale > 0.0) {
        return Err(ImportError::bvh(
            1,
            1,
            format!("the scale {} is not a positive number", options.scale),
        ));
    }
    let mut c = Cursor::new(text.strip_prefix('\u{feff}').unwrap_or(text));
    let raw = parse_hierarchy(&mut c)?;
    let mut notes = Vec::new();
    let to_y_up = if options.z_up {
        y_up_to_z_up().inverse()
    } else {
        DQuat::IDENTITY
    };
    let s = options.scale;

    // Build one skeleton per ROOT.
    let mut builders: Vec<SkeletonBuilder> = Vec::new();
    let mut drafts: Vec<DraftId> = Vec::with_capacity(raw.len());
    let mut slots: Vec<Slot> = Vec::with_capacity(raw.len());
    let mut used_by: Vec<HashSet<String>> = Vec::new();
    for j in &raw {
        let err = |e| -> ImportError {
            match e {
                crate::skeleton::SkeletonError::InvalidName { .. }
                | crate::skeleton::SkeletonError::DuplicateName { .. } => ImportError::Skeleton(e),
                other => ImportError::bvh(j.line, 1, other.to_string()),
            }
        };
        let positions: Vec<usize> = j
            .channels
            .iter()
            .filter_map(|c| {
                if let Channel::Position(a) = c {
                    Some(*a)
                } else {
                    None
                }
            })
            .collect();
        let rotations: Vec<usize> = j
            .channels
            .iter()
            .filter_map(|c| {
                if let Channel::Rotation(a) = c {
                    Some(*a)
                } else {
                    None
                }
            })
            .collect();
        let Some(p) = j.parent else {
            used_by.push(HashSet::new());
            let used = used_by
                .last_mut()
                .ok_or_else(|| ImportError::bvh(j.line, 1, "internal: no name set"))?;
            let skel_name = if builders.is_empty() {
                name.to_string()
            } else {
                format!("{name}_{}", builders.len() + 1)
            };
            let mut sink = Vec::new();
            let skel_name = unique_name(&skel_name, &mut HashSet::new(), &mut sink);
            let mut b = SkeletonBuilder::new(skel_name);
            let jn = unique_name(&j.name, used, &mut notes);
            let def = JointDef::new(jn.clone(), JointKind::Root, to_y_up * (j.offset * s))
                .with_rest(to_y_up);
            drafts.push(b.add_root_def(def).map_err(err)?);
            builders.push(b);
            slots.push(Slot {
                skeleton: builders.len() - 1,
                slide: Some(jn.clone()),
                turn: Some(jn),
                kind: TurnKind::Root,
            });
            continue;
        };
        let skeleton = slots[p].skeleton;
        let b = &mut builders[skeleton];
        let used = &mut used_by[skeleton];
        let mut parent = drafts[p];
        let mut offset = j.offset * s;
        let mut slot = Slot {
            skeleton,
            slide: None,
            turn: None,
            kind: TurnKind::Axes,
        };
        if !positions.is_empty() {
            let slide_name = if rotations.is_empty() {
                j.name.clone()
            } else {
                format!("{}_slide", j.name)
            };
            let n = unique_name(&slide_name, used, &mut notes);
            let axes: Vec<DVec3> = positions.iter().map(|a| axis_vec(*a)).collect();
            parent = b
                .add_joint(
                    parent,
                    JointDef::new(n.clone(), JointKind::translational(&axes), offset),
                )
                .map_err(err)?;
            offset = DVec3::ZERO;
            if !rotations.is_empty() {
                notes.push(format!("`{}` has position and rotation channels: imported as translational `{n}` carrying the rotating joint", j.name));
            }
            slot.slide = Some(n);
        }
        if !rotations.is_empty() || positions.is_empty() {
            let n = unique_name(&j.name, used, &mut notes);
            let (kind, turn) = match rotations.as_slice() {
                [a, b2, c3] => {
                    match EulerOrder::from_bvh_channels([a, b2, c3].map(|x| ['X', 'Y', 'Z'][*x])) {
                        Some(order) => (JointKind::Gimbal { order }, TurnKind::Gimbal),
                        None => {
                            notes.push(format!(
                                "`{}` repeats a rotation axis: imported as a free joint",
                                j.name
                            ));
                            (JointKind::Free, TurnKind::Free)
                        }
                    }
                }
                [a, b2] if a != b2 => {
                    notes.push(format!(
                        "`{}` has two rotation channels: imported as a universal joint",
                        j.name
                    ));
                    (
                        JointKind::Universal {
                            axis1: axis_vec(*a),
                            axis2: axis_vec(*b2),
                        },
                        TurnKind::Axes,
                    )
                }
                [a] => {
                    notes.push(format!(
                        "`{}` has one rotation channel: imported as a hinge",
                        j.name
                    ));
                    (JointKind::Hinge { axis: axis_vec(*a) }, TurnKind::Axes)
                }
                [] => {
                    notes.push(format!(
                        "`{}` has no channels: imported as a hinge about X held at 0",
                        j.name
                    ));
                    (JointKind::Hinge { axis: DVec3::X }, TurnKind::Axes)
                }
                _ => {
                    notes.push(format!(
                        "`{}` has {} rotation channels: imported as a free joint",
                        j.name,
                        rotations.len()
                    ));
                    (JointKind::Free, TurnKind::Free)
                }
            };
            parent = b
                .add_joint(parent, JointDef::new(n.clone(), kind, offset))
                .map_err(err)?;
            slot.turn = Some(n);
            slot.kind = turn;
        }
        drafts.push(parent);
        slots.push(slot);
    }
    for (i, j) in raw.iter().enumerate() {
        let b = &mut builders[slots[i].skeleton];
        for (k, site) in j.end_sites.iter().enumerate() {
            let base = slots[i]
                .turn
                .clone()
                .or_else(|| slots[i].slide.clone())
                .unwrap_or_default();
            let n = if k == 0 {
                format!("{base}_end")
            } else {
                format!("{base}_end{}", k + 1)
            };
            let n = unique_name(&n, &mut used_by[slots[i].skeleton], &mut Vec::new());
            b.add_effector(drafts[i], n, *site * s)
                .map_err(|e| ImportError::bvh(j.line, 1, e.to_string()))?;
        }
    }
    let skeletons: Vec<Skeleton> = builders
        .into_iter()
        .map(SkeletonBuilder::build)
        .collect::<Result<_, _>>()?;

    // MOTION.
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
    let total: usize = raw.iter().map(|j| j.channels.len()).sum();
    let mut frames: Vec<Vec<Pose>> = skeletons
        .iter()
        .map(|_| Vec::with_capacity(frame_count.min(c.lines.len())))
        .collect();
    let mut values = Vec::with_capacity(total);
    let mut line = dt_tok.line; // 1-based line of the frame time; data starts on the next.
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
        values.clear();
        // Byte and character position after the last token, advanced token by token so a
        // long line is read in linear time (a 600,000-value line once took 18 s).
        let (mut col, mut chars) = (0, 0);
        for tok in l.split_whitespace() {
            let at = l[col..].find(tok).map_or(col, |p| col + p);
            chars += l[col..at].chars().count();
            let t = Token {
                text: tok,
                line,
                column: chars + 1,
            };
            chars += tok.chars().count();
            col = at + tok.len();
            values.push(parse_number(t, "a channel value")?);
        }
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
        let mut next = 0;
        let mut poses: Vec<Pose> = skeletons.iter().map(Pose::rest).collect();
        for (j, slot) in raw.iter().zip(&slots) {
            let sk = &skeletons[slot.skeleton];
            let pose = &mut poses[slot.skeleton];
            let v = &values[next..next + j.channels.len()];
            next += j.channels.len();
            let mut pos = Vec::new();
            let mut rot_axes = Vec::new();
            let mut rot_vals = Vec::new();
            for (ch, x) in j.channels.iter().zip(v) {
                match ch {
                    Channel::Position(a) => pos.push((*a, x * s)),
                    Channel::Rotation(a) => {
                        rot_axes.push(*a);
                        rot_vals.push(x.to_radians());
                    }
                }
            }
            let quat = rot_axes
                .iter()
                .zip(&rot_vals)
                .fold(DQuat::IDENTITY, |q, (a, x)| {
                    q * DQuat::from_axis_angle(axis_vec(*a), *x)
                });
            if slot.kind == TurnKind::Root {
                let id = sk.find(slot.turn.as_deref().unwrap_or(""))?;
                let mut p = [0.0; 3];
                for (a, x) in &pos {
                    p[*a] += x;
                }
                pose.set_coords(sk, id, &p)?;
                pose.set_rotation(sk, id, quat)?;
                continue;
            }
            if let Some(n) = &slot.slide {
                let id = sk.find(n)?;
                let p: Vec<f64> = pos.iter().map(|x| x.1).collect();
                pose.set_coords(sk, id, &p)?;
            }
            if let Some(n) = &slot.turn {
                let id = sk.find(n)?;
                match slot.kind {
                    TurnKind::Gimbal => {
                        pose.set_coords(sk, id, &[rot_vals[2], rot_vals[1], rot_vals[0]])?
                    }
                    TurnKind::Free => pose.set_rotation(sk, id, quat)?,
                    TurnKind::Axes if rot_vals.is_empty() => {}
                    _ => pose.set_coords(sk, id, &rot_vals)?,
                }
            }
        }
        for (list, p) in frames.iter_mut().zip(poses) {
            list.push(p);
        }
        read += 1;
    }
    if lines[line.min(lines.len())..]
        .iter()
        .any(|l| !l.trim().is_empty())
    {
        notes.push(format!("the file has more data lines than its {frame_count} frames; the extra lines were ignored"));
    }
    let fps = 1.0 / dt;
    let times: Vec<f64> = (0..frame_count).map(|k| k as f64 * dt).collect();
    let animations = frames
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
        })
        .collect();
    Ok(Imported {
        skeletons,
        animations,
        notes,
    })
}
