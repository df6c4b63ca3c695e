//! The BVH reader: the motion-capture layout of CMU, Blender, MotionBuilder and our own
//! writer (`HIERARCHY`, `ROOT`/`JOINT` blocks with `OFFSET` and `CHANNELS`, `End Site`,
//! `MOTION`, `Frames:`, `Frame Time:`, then one line of values per frame), several ROOTs
//! included (one skeleton each).
//!
//! Joint types, chosen from the channels (each guess is reported in [`Imported::notes`]):
//! - the ROOT is Kinema's root; its position channels replace its OFFSET (Blender, bvhio and
//!   MotionBuilder read them so; [`BvhPositions::Add`], three.js's reading, adds them);
//! - three rotation channels on distinct axes make a gimbal joint of the matching order
//!   ([`EulerOrder::from_bvh_channels`]), two a universal joint, one a hinge; other
//!   rotation lists (a repeated axis) a free joint;
//! - position channels make a translational joint along the listed axes, replacing (or
//!   adding to) the OFFSET the same way;
//! - a joint with both position and rotation channels (6 channels: what Blender writes for
//!   every unconnected bone and Kinema for a translational joint) is one joint when one kind
//!   holds one value in every frame (each channel within 1e-9 of its first frame's value,
//!   relative to its size, absolute below 1: the same number printed again): positions
//!   held, a rotating joint at that position (also when the rotations are held too: they
//!   are its pose); only rotations held, a translational joint whose rest orientation is
//!   that rotation (none when it is the identity). When both change (or the file has no
//!   frame), it becomes a translational joint `NAME_slide` carrying a rotating joint `NAME`;
//! - each `End Site` becomes an effector `PARENT_end` (`PARENT_end2`, ... when there are
//!   several).
//!
//! Names are made to follow Kinema's rules (spaces and `[ ] . : /` become `_`, at most 63
//! bytes, unique). Lengths are multiplied by [`BvhReadOptions::scale`]; a Z-up file
//! ([`BvhReadOptions::z_up`]) is turned at the root, by -90° about X, so the core stays +Y up.
//! Every malformed input is an [`ImportError`] with its line and column, never a panic.

use std::collections::HashSet;
use std::path::Path;
use std::rc::Rc;

use glam::{DQuat, DVec3};

use super::bvh_read_motion::read_values;
use super::bvh_read_syntax::{Channel, Cursor, RawJoint, parse_hierarchy};
use super::imported::{
    Imported, Renamed, UsedNames, fit_name, mark_notes, point_name, unique_name,
};
use super::{ImportError, bvh_write::y_up_to_z_up};
use crate::math::EulerOrder;
use crate::model::SkeletonIndex;
use crate::skeleton::{DraftId, JointDef, JointKind, Skeleton, SkeletonBuilder, SkeletonError};

/// BVH input options.
#[derive(Debug, Clone, PartialEq)]
pub struct BvhReadOptions {
    /// Metres per file unit (0.01 for a file in centimetres, 0.0254 for inches). Default 1.
    pub scale: f64,
    /// The file comes from a Z-up tool (+Z up, -Y forward). Default false.
    pub z_up: bool,
    /// How position channels combine with the joint's OFFSET. Default
    /// [`BvhPositions::Replace`].
    pub positions: BvhPositions,
}

impl Default for BvhReadOptions {
    fn default() -> Self {
        Self {
            scale: 1.0,
            z_up: false,
            positions: BvhPositions::Replace,
        }
    }
}

/// How a joint's position channels combine with its `OFFSET`: the readers disagree.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BvhPositions {
    /// The channel values are the joint's position in its parent: they replace the OFFSET
    /// on the axes they list (Blender, bvhio, MotionBuilder; Blender writes them so).
    #[default]
    Replace,
    /// The channel values are added to the OFFSET (three.js's `BVHLoader`).
    Add,
}

impl BvhPositions {
    /// The one table of the readings: name (as the CLI spells it), value, help text.
    pub const TABLE: [(&'static str, Self, &'static str); 2] = [
        (
            "replace",
            Self::Replace,
            "position channels replace the OFFSET (Blender, bvhio, MotionBuilder)",
        ),
        (
            "add",
            Self::Add,
            "position channels add to the OFFSET (three.js)",
        ),
    ];

    /// The reading named `name` in [`Self::TABLE`].
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::TABLE
            .iter()
            .find(|(n, _, _)| *n == name)
            .map(|(_, v, _)| *v)
    }

    /// This reading's name in [`Self::TABLE`].
    #[must_use]
    pub fn name(self) -> &'static str {
        Self::TABLE
            .iter()
            .find(|(_, v, _)| *v == self)
            .map_or("replace", |(n, _, _)| n)
    }

    /// The joint-frame displacement, along each position channel's axis, that a channel
    /// value `x` (file units) makes for a joint whose OFFSET is `offset`: `x - offset[axis]`
    /// when the value replaces the OFFSET, `x` when it adds to it; times `scale`.
    pub(super) fn displacement(self, axis: usize, x: f64, offset: DVec3, scale: f64) -> f64 {
        match self {
            Self::Replace => (x - offset[axis.min(2)]) * scale,
            Self::Add => x * scale,
        }
    }
}

/// How one raw joint maps to the built skeleton.
#[derive(Debug, Clone)]
pub(super) struct Slot {
    pub(super) skeleton: usize,
    /// Joint that takes the position channels (the root, or a translational joint).
    pub(super) slide: Option<String>,
    /// Joint that takes the rotation channels.
    pub(super) turn: Option<String>,
    pub(super) kind: TurnKind,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum TurnKind {
    Root,
    Gimbal,
    Axes,
    Free,
}

pub(super) fn axis_vec(a: usize) -> DVec3 {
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

/// The BVH file's two sections: HIERARCHY (raw joints, then one skeleton per ROOT with its
/// end sites as effectors) and MOTION (one pose per frame line).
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
    // The frames are read before the joints are built (a joint whose position or rotation
    // channels hold one value becomes one joint), but the hierarchy's errors still come
    // first: with a MOTION error, the joints are built as if nothing were held.
    let motion = read_values(&mut c, &raw);
    let held = match &motion {
        Ok(m) => m.held(),
        Err(_) => vec![None; raw.iter().map(|j| j.channels.len()).sum()],
    };
    let mut build = Build::new(options);
    build.file_names = Rc::new(raw.iter().map(|j| j.name.clone()).collect());
    let mut next = 0;
    for j in &raw {
        let n = j.channels.len();
        build.add(j, name, &held[next..next + n])?;
        next += n;
    }
    build.add_end_sites(&raw)?;
    let Build {
        builders,
        slots,
        mut notes,
        note_skeletons,
        renamed,
        ..
    } = build;
    let skeletons: Vec<Skeleton> = builders
        .into_iter()
        .map(SkeletonBuilder::build)
        .collect::<Result<_, _>>()?;
    let motion = motion?;
    let animations = motion.animations(&raw, &slots, &skeletons, options)?;
    notes.extend(motion.notes);
    Ok(Imported {
        skeletons,
        animations,
        poses: Vec::new(),
        notes,
        lossy: Vec::new(),
        note_skeletons,
        renamed,
    })
}

/// The skeletons being built from the raw joints, one builder per ROOT.
struct Build {
    builders: Vec<SkeletonBuilder>,
    /// The draft joint each raw joint's children hang from.
    drafts: Vec<DraftId>,
    slots: Vec<Slot>,
    used_by: Vec<UsedNames>,
    /// The joint names the file gives, which no `_N` suffix makes (see [`UsedNames`]).
    file_names: Rc<HashSet<String>>,
    notes: Vec<String>,
    /// Which skeleton the notes are about (see [`Imported::note_skeletons`]).
    note_skeletons: Vec<(std::ops::Range<usize>, SkeletonIndex)>,
    /// The joint names changed.
    renamed: Vec<Renamed>,
    to_y_up: DQuat,
    scale: f64,
    positions: BvhPositions,
}

impl Build {
    fn new(options: &BvhReadOptions) -> Self {
        Self {
            builders: Vec::new(),
            drafts: Vec::new(),
            slots: Vec::new(),
            used_by: Vec::new(),
            file_names: Rc::default(),
            notes: Vec::new(),
            note_skeletons: Vec::new(),
            renamed: Vec::new(),
            to_y_up: if options.z_up {
                y_up_to_z_up().inverse()
            } else {
                DQuat::IDENTITY
            },
            scale: options.scale,
            positions: options.positions,
        }
    }

    /// Adds raw joint `j` (its parent already added): a new skeleton for a ROOT, else the
    /// translational and rotating joints its channels ask for (`held`: the value each of its
    /// channels holds in every frame, if it does).
    fn add(&mut self, j: &RawJoint, name: &str, held: &[Option<f64>]) -> Result<(), ImportError> {
        let start = self.notes.len();
        let Some(p) = j.parent else {
            self.add_root(j, name)?;
            let s = SkeletonIndex(self.builders.len() - 1);
            mark_notes(&mut self.note_skeletons, start..self.notes.len(), s);
            return Ok(());
        };
        self.add_joint(j, p, held)?;
        let s = SkeletonIndex(self.slots[p].skeleton);
        mark_notes(&mut self.note_skeletons, start..self.notes.len(), s);
        Ok(())
    }

    /// Adds the rotating joint `n` of `slot`'s skeleton under `parent`, typed by its rotation
    /// channels ([`rotating_kind`]), and returns it.
    fn add_turn(
        &mut self,
        slot: &mut Slot,
        parent: DraftId,
        n: String,
        rotations: &[usize],
        offset: DVec3,
    ) -> Result<DraftId, SkeletonError> {
        let (kind, turn) = rotating_kind(&n, rotations, &mut self.notes);
        let def = JointDef::new(n.clone(), kind, offset);
        let id = self.builders[slot.skeleton].add_joint(parent, def)?;
        slot.turn = Some(n);
        slot.kind = turn;
        Ok(id)
    }

    /// Adds raw joint `j` under the raw joint `p`: the translational and rotating joints its
    /// channels ask for (`held`: the value each channel holds in every frame, if it does).
    /// A joint with both position and rotation channels is one joint when one kind holds
    /// one value ([`Fold`]), else a slide carrying the rotating joint: the rotating joint is
    /// named first and its slide after it (`NAME_slide`), so that the file's name is said
    /// renamed only where it is.
    // Long: one match over the three readings of a joint's channels ([`Fold`]: held
    // positions, held rotations, neither), each arm the joints it adds and the note that says
    // why, in the order the doc above gives them.
    fn add_joint(
        &mut self,
        j: &RawJoint,
        p: usize,
        held: &[Option<f64>],
    ) -> Result<(), ImportError> {
        let positions: Vec<usize> = j.channels.iter().filter_map(Channel::position).collect();
        let rotations: Vec<usize> = j.channels.iter().filter_map(Channel::rotation).collect();
        let skeleton = self.slots[p].skeleton;
        let mut parent = self.drafts[p];
        let mut offset = j.offset * self.scale;
        let mut slot = Slot {
            skeleton,
            slide: None,
            turn: None,
            kind: TurnKind::Axes,
        };
        let err = |e| joint_error(j, e);
        let index = SkeletonIndex(skeleton);
        let name = |b: &mut Self| {
            point_name(
                &j.name,
                &mut b.used_by[skeleton],
                &mut b.notes,
                &mut b.renamed,
                index,
            )
        };
        match Fold::of(j, held) {
            Fold::At(values) => {
                let n = name(self);
                for (a, x) in positions.iter().zip(&values) {
                    offset[*a] += self.positions.displacement(*a, *x, j.offset, self.scale);
                }
                let at = match self.positions {
                    BvhPositions::Replace => "that position",
                    BvhPositions::Add => "its OFFSET plus that",
                };
                self.notes.push(format!(
                    "`{n}` has position channels that hold {} in every frame: imported as a \
                     rotating joint at {at}, without a slide",
                    value_list(&values)
                ));
                parent = self
                    .add_turn(&mut slot, parent, n, &rotations, offset)
                    .map_err(err)?;
            }
            Fold::Rest(values) => {
                let n = name(self);
                let rest = rotations
                    .iter()
                    .zip(&values)
                    .fold(DQuat::IDENTITY, |q, (a, x)| {
                        q * DQuat::from_axis_angle(axis_vec(*a), x.to_radians())
                    });
                // The position channels move the joint along its parent's axes; the
                // translational joint's axes are in its rest frame.
                let axes: Vec<DVec3> = positions
                    .iter()
                    .map(|a| clean_axis(rest.inverse() * axis_vec(*a)))
                    .collect();
                let mut def = JointDef::new(n.clone(), JointKind::translational(&axes), offset);
                let with_rest = rest.xyz().length() > 1e-12;
                if with_rest {
                    def = def.with_rest(rest);
                }
                self.notes.push(format!(
                    "`{n}` has rotation channels that hold {} degrees in every frame: imported \
                     as a translational joint{}",
                    value_list(&values),
                    if with_rest {
                        " with that rest orientation"
                    } else {
                        ""
                    }
                ));
                parent = self.builders[skeleton]
                    .add_joint(parent, def)
                    .map_err(err)?;
                slot.slide = Some(n);
            }
            Fold::None => {
                let rotates = !rotations.is_empty() || positions.is_empty();
                let turn_name = rotates.then(|| name(self));
                if !positions.is_empty() {
                    let n = match &turn_name {
                        Some(turn) => {
                            fit_name(&format!("{turn}_slide"), &mut self.used_by[skeleton]).0
                        }
                        None => name(self),
                    };
                    let axes: Vec<DVec3> = positions.iter().map(|a| axis_vec(*a)).collect();
                    let def = JointDef::new(n.clone(), JointKind::translational(&axes), offset);
                    parent = self.builders[skeleton]
                        .add_joint(parent, def)
                        .map_err(err)?;
                    offset = DVec3::ZERO;
                    if let Some(turn) = &turn_name {
                        self.notes.push(format!(
                            "`{turn}` has position and rotation channels, and neither kind \
                             holds one value in every frame: imported as translational `{n}` \
                             carrying the rotating joint"
                        ));
                    }
                    slot.slide = Some(n);
                }
                if let Some(n) = turn_name {
                    parent = self
                        .add_turn(&mut slot, parent, n, &rotations, offset)
                        .map_err(err)?;
                }
            }
        }
        self.drafts.push(parent);
        self.slots.push(slot);
        Ok(())
    }

    /// A ROOT: a new skeleton (`name`, then `name_2`, ...) whose root joint is turned to +Y
    /// up when the file is Z-up.
    fn add_root(&mut self, j: &RawJoint, name: &str) -> Result<(), ImportError> {
        let skel_name = if self.builders.is_empty() {
            name.to_string()
        } else {
            format!("{name}_{}", self.builders.len() + 1)
        };
        let skel_name = unique_name(&skel_name, &mut UsedNames::default(), &mut Vec::new());
        let mut used = UsedNames::reserving(Rc::clone(&self.file_names));
        let mut b = SkeletonBuilder::new(skel_name);
        let index = SkeletonIndex(self.builders.len());
        let jn = point_name(
            &j.name,
            &mut used,
            &mut self.notes,
            &mut self.renamed,
            index,
        );
        let def = JointDef::new(
            jn.clone(),
            JointKind::Root,
            self.to_y_up * (j.offset * self.scale),
        )
        .with_rest(self.to_y_up);
        self.drafts
            .push(b.add_root_def(def).map_err(|e| joint_error(j, e))?);
        self.builders.push(b);
        self.used_by.push(used);
        self.slots.push(Slot {
            skeleton: self.builders.len() - 1,
            slide: Some(jn.clone()),
            turn: Some(jn),
            kind: TurnKind::Root,
        });
        Ok(())
    }

    /// Each `End Site` as an effector `JOINT_end` (`JOINT_end2`, ...) of its joint.
    fn add_end_sites(&mut self, raw: &[RawJoint]) -> Result<(), ImportError> {
        for (i, j) in raw.iter().enumerate() {
            let slot = &self.slots[i];
            let base = slot
                .turn
                .clone()
                .or_else(|| slot.slide.clone())
                .unwrap_or_default();
            for (k, site) in j.end_sites.iter().enumerate() {
                let n = if k == 0 {
                    format!("{base}_end")
                } else {
                    format!("{base}_end{}", k + 1)
                };
                let n = unique_name(&n, &mut self.used_by[slot.skeleton], &mut Vec::new());
                self.builders[slot.skeleton]
                    .add_effector(self.drafts[i], n, *site * self.scale)
                    .map_err(|e| ImportError::bvh(j.line, 1, e.to_string()))?;
            }
        }
        Ok(())
    }
}

/// What a non-root joint with both position and rotation channels becomes, from the
/// values its channels hold in every frame (within
/// [`super::bvh_read_motion::HELD_TOLERANCE`]).
enum Fold {
    /// Its position channels hold these values (in channel order): one rotating joint at
    /// that position (the position channels replace the OFFSET, or add to it, as they do
    /// for a slide). Also when the rotation channels hold one value too: they become the
    /// rotating joint's pose, frame by frame.
    At(Vec<f64>),
    /// Only its rotation channels hold one value (degrees, in channel order): one
    /// translational joint with that rotation as its rest orientation.
    Rest(Vec<f64>),
    /// Both change (or there is no frame, or the joint lacks one kind): a translational
    /// `NAME_slide` carrying the rotating `NAME`.
    None,
}

impl Fold {
    fn of(j: &RawJoint, held: &[Option<f64>]) -> Self {
        let kind = |position: bool| -> Option<Vec<f64>> {
            let mut values = Vec::new();
            for (c, h) in j.channels.iter().zip(held) {
                if c.position().is_some() == position {
                    values.push((*h)?);
                }
            }
            (!values.is_empty()).then_some(values)
        };
        let has = |position: bool| {
            j.channels
                .iter()
                .any(|c| c.position().is_some() == position)
        };
        if !(has(true) && has(false)) || held.len() != j.channels.len() {
            return Self::None;
        }
        if let Some(v) = kind(true) {
            Self::At(v)
        } else if let Some(v) = kind(false) {
            Self::Rest(v)
        } else {
            Self::None
        }
    }
}

/// `x`, or `(x, y, z)`, as a note says the values a joint's channels hold.
fn value_list(values: &[f64]) -> String {
    // `+ 0.0` writes -0 as 0.
    let text: Vec<String> = values.iter().map(|x| format!("{}", x + 0.0)).collect();
    match text.as_slice() {
        [one] => one.clone(),
        _ => format!("({})", text.join(", ")),
    }
}

/// A unit axis with the rounding of a rotation taken off (components within 1e-12 of 0 or
/// ±1 are those), so that an axis the rest orientation turns onto a coordinate axis is
/// written `x`, `-y`, ...
fn clean_axis(a: DVec3) -> DVec3 {
    let snap = |c: f64| {
        if c.abs() < 1e-12 {
            0.0
        } else if (c.abs() - 1.0).abs() < 1e-12 {
            c.signum()
        } else {
            c
        }
    };
    DVec3::new(snap(a.x), snap(a.y), snap(a.z)).normalize()
}

/// A skeleton error at raw joint `j`: name errors as they are, the others at its line.
fn joint_error(j: &RawJoint, e: SkeletonError) -> ImportError {
    match e {
        SkeletonError::InvalidName { .. } | SkeletonError::DuplicateName { .. } => {
            ImportError::Skeleton(e)
        }
        other => ImportError::bvh(j.line, 1, other.to_string()),
    }
}

/// The rotating joint a list of rotation channel axes makes (with the note saying what
/// was guessed, of the joint's Kinema name `name`): three distinct axes a gimbal of that
/// order, two a universal joint, one a hinge, none a hinge held at 0, anything else a free
/// joint.
fn rotating_kind(
    name: &str,
    rotations: &[usize],
    notes: &mut Vec<String>,
) -> (JointKind, TurnKind) {
    match rotations {
        [a, b, c] => match EulerOrder::from_bvh_channels([a, b, c].map(|x| ['X', 'Y', 'Z'][*x])) {
            Some(order) => (JointKind::Gimbal { order }, TurnKind::Gimbal),
            None => {
                notes.push(format!(
                    "`{}` repeats a rotation axis: imported as a free joint",
                    name
                ));
                (JointKind::Free, TurnKind::Free)
            }
        },
        [a, b] if a != b => {
            notes.push(format!(
                "`{}` has two rotation channels: imported as a universal joint",
                name
            ));
            let kind = JointKind::Universal {
                axis1: axis_vec(*a),
                axis2: axis_vec(*b),
            };
            (kind, TurnKind::Axes)
        }
        [a] => {
            notes.push(format!(
                "`{}` has one rotation channel: imported as a hinge",
                name
            ));
            (JointKind::Hinge { axis: axis_vec(*a) }, TurnKind::Axes)
        }
        [] => {
            notes.push(format!(
                "`{}` has no channels: imported as a hinge about X held at 0",
                name
            ));
            (JointKind::Hinge { axis: DVec3::X }, TurnKind::Axes)
        }
        _ => {
            notes.push(format!(
                "`{}` has {} rotation channels: imported as a free joint",
                name,
                rotations.len()
            ));
            (JointKind::Free, TurnKind::Free)
        }
    }
}
