//! What the importers produce: built skeletons and keyed poses, independent of the language,
//! so the `.kin` writer (in the CLI) and any other consumer can turn them into a script or a
//! [`Model`].

use std::collections::{HashMap, HashSet};
use std::ops::Range;
use std::rc::Rc;

use crate::fk::{WorldTransforms, forward};
use crate::model::{BakedAnimation, Model, NamedPose, SkeletonIndex};
use crate::pose::Pose;
use crate::skeleton::{Skeleton, validate_name};

use super::channels::Interpolation;
use super::sampling::{frame_times, interpolate_pose};

/// An animation read from a file: one pose per key time.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportedAnimation {
    /// Name (sanitised to Kinema's name rules).
    pub name: String,
    /// The skeleton it animates, an index into [`Imported::skeletons`].
    pub skeleton: SkeletonIndex,
    /// A sampling rate in frames per second, never a grid the keys are moved onto: the
    /// file's frame rate (BVH `Frame Time`), or for glTF the rate the animation's extras
    /// state (as Kinema writes them) when its keys agree with it, else the rate inferred
    /// from the key times (the smallest common rate whose frame grid holds every key time,
    /// ..., 30 when none does; see `gltf_read_motion.rs`).
    pub fps: f64,
    /// Key times in seconds, strictly increasing, exactly the file's (glTF: the union of
    /// its channels' key times, plus the dense samples of channels the language cannot
    /// interpolate as the file does, see [`Imported::lossy`]).
    pub times: Vec<f64>,
    /// One pose per key.
    pub frames: Vec<Pose>,
    /// How the joints interpolate between the keys when [`Self::joint_interpolation`] does
    /// not say: [`Interpolation::Step`] when every joint steps, else
    /// [`Interpolation::Linear`] (plain coordinates linearly, rotations by slerp).
    pub interpolation: Interpolation,
    /// Per joint of the skeleton (by [`crate::skeleton::JointId`] index), how it
    /// interpolates between keys: glTF STEP channels [`Interpolation::Step`], LINEAR ones
    /// [`Interpolation::Linear`] (CUBICSPLINE ones are sampled densely and
    /// [`Interpolation::Linear`]). Empty: every joint as [`Self::interpolation`].
    pub joint_interpolation: Vec<Interpolation>,
    /// Where the animation and each of its keys are in the file it was read from, so that
    /// what is wrong with a take can be pointed at there (glTF; `None` for BVH, whose
    /// frames are its lines, and for takes made by Kinema).
    pub source: Option<AnimationSource>,
}

/// Where an imported glTF animation and its keys are in the file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AnimationSource {
    /// Its index in the file's `animations`.
    pub index: usize,
    /// Its name in the file, if it has one (the take's name is that name made valid and
    /// unique).
    pub name: Option<String>,
    /// The channels its keys come from.
    pub channels: Vec<ChannelSource>,
    /// Per key of the take (as [`ImportedAnimation::times`]), the channel (an index into
    /// [`Self::channels`]) and the key of its sampler's input that holds that time; `None`
    /// for a sample the importer added between the file's keys.
    pub keys: Vec<Option<(u32, u32)>>,
}

/// One glTF animation channel an imported take read its keys from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ChannelSource {
    /// Its index in the animation's `channels`.
    pub channel: usize,
    /// Its sampler: an index into the animation's `samplers`.
    pub sampler: usize,
    /// The accessor of the sampler's input (the key times).
    pub input: usize,
}

impl AnimationSource {
    /// `animations[2]` (and ` `walk`` when it has a name), as messages name the take.
    #[must_use]
    pub fn label(&self) -> String {
        match &self.name {
            Some(n) => format!("animations[{}] `{}`", self.index, shown_name(n)),
            None => format!("animations[{}]", self.index),
        }
    }

    /// Where key `k` of the take is in the file: `animations[2].samplers[0].input (accessor
    /// 7), key 12 (channels[3])`; for a sample the importer added, the file's next key
    /// after it (the end of the stretch it was sampled in).
    #[must_use]
    pub fn key_path(&self, k: usize) -> Option<String> {
        let (c, key) = self.keys.get(k..)?.iter().find_map(|x| *x)?;
        let ch = self.channels.get(c as usize)?;
        Some(format!(
            "animations[{}].samplers[{}].input (accessor {}), key {key} (channels[{}])",
            self.index, ch.sampler, ch.input, ch.channel
        ))
    }
}

/// A name read from a file as a message shows it: at most 64 characters, control
/// characters as `\u{..}`.
fn shown_name(name: &str) -> String {
    let mut out = String::new();
    for (k, c) in name.chars().enumerate() {
        if k == 64 {
            out.push_str("...");
            break;
        }
        if c.is_control() {
            out.push_str(&format!("\\u{{{:X}}}", u32::from(c)));
        } else {
            out.push(c);
        }
    }
    out
}

impl ImportedAnimation {
    /// Whether the keys sit on the frame grid `t_0 + k / fps` (to 1e-6 s).
    #[must_use]
    pub fn is_uniform(&self) -> bool {
        let t0 = self.times.first().copied().unwrap_or(0.0);
        self.times
            .iter()
            .enumerate()
            .all(|(k, t)| (t - (t0 + k as f64 / self.fps)).abs() < 1e-6)
    }

    /// How joint `index` interpolates between keys.
    #[must_use]
    pub fn joint_mode(&self, index: usize) -> Interpolation {
        self.joint_interpolation
            .get(index)
            .copied()
            .unwrap_or(self.interpolation)
    }

    /// The pose at time `t` (seconds) on `skeleton`: each joint interpolated between its
    /// neighbouring keys as [`Self::joint_mode`] says, held outside the key range.
    #[must_use]
    pub fn pose_at(&self, skeleton: &Skeleton, t: f64) -> Option<Pose> {
        let n = self.times.len().min(self.frames.len());
        if n == 0 {
            return None;
        }
        let k = self.times[..n].partition_point(|&x| x <= t);
        if k == 0 || k == n {
            return Some(self.frames[k.saturating_sub(1)].clone());
        }
        let (t0, t1) = (self.times[k - 1], self.times[k]);
        let out = self.blend(
            skeleton,
            &self.frames[k - 1],
            &self.frames[k],
            (t - t0) / (t1 - t0),
        );
        Some(out)
    }

    /// The pose a fraction `u` of the way from key `a` to key `b`: each joint as
    /// [`Self::joint_mode`] says (step joints hold `a`, the others as [`interpolate_pose`]).
    #[must_use]
    pub fn blend(&self, skeleton: &Skeleton, a: &Pose, b: &Pose, u: f64) -> Pose {
        let mut out = interpolate_pose(a, b, u);
        for id in skeleton.joint_ids() {
            if self.joint_mode(id.index()) != Interpolation::Step {
                continue;
            }
            let j = skeleton.joint(id);
            let range = j.coord_range();
            if let (Some(dst), Some(src)) = (
                out.coords_all_mut().get_mut(range.clone()),
                a.coords_all().get(range),
            ) {
                dst.copy_from_slice(src);
            }
            if let Some(slot) = j.rot_slot()
                && let (Some(dst), Some(src)) = (
                    out.rotations_all_mut().get_mut(slot),
                    a.rotations_all().get(slot),
                )
            {
                *dst = *src;
            }
        }
        out
    }

    /// The keys to keep so that interpolating between them as the animation does
    /// ([`Self::blend`]) reproduces every dropped key's world joint and effector positions
    /// within `tolerance` metres; see [`reduce_keys`].
    #[must_use]
    pub fn reduce(&self, skeleton: &Skeleton, tolerance: f64) -> Vec<usize> {
        let n = self.times.len().min(self.frames.len());
        reduce_keys_with(
            skeleton,
            &self.times[..n],
            &self.frames[..n],
            tolerance,
            |a, b, u| self.blend(skeleton, a, b, u),
        )
    }

    /// The animation as baked frames on `skeleton`: every key at its exact time, and the
    /// frames of its rate in between (CONVENTIONS.md, Animation: `fps` is a sampling rate).
    ///
    /// # Errors
    /// [`TakeOverBudget`] when those frames of every joint exceed the frame budget
    /// ([`crate::anim::check_joint_frames`], the rule of every sampling): two keys a
    /// million seconds apart at 30 fps asked for 3 x 10^7 poses (the limit was 10^7 frames
    /// whatever the joints, and above it the keys were kept alone, not baked at the rate).
    pub fn to_baked(&self, skeleton: &Skeleton) -> Result<BakedAnimation, TakeOverBudget> {
        let n = self.times.len().min(self.frames.len());
        let (times, frames) = match (self.times.first(), self.times.get(n.wrapping_sub(1))) {
            (Some(&start), Some(&end)) if self.fps.is_finite() && self.fps > 0.0 => {
                let grid = crate::anim::grid_frames(start, end, self.fps);
                crate::anim::check_joint_frames(grid + n as f64, skeleton.len()).map_err(
                    |budget| TakeOverBudget {
                        name: self.name.clone(),
                        file: self.source.as_ref().map(AnimationSource::label),
                        budget,
                    },
                )?;
                let times = merge_times(&frame_times(start, end, self.fps), &self.times[..n]);
                let frames = times
                    .iter()
                    .filter_map(|t| self.pose_at(skeleton, *t))
                    .collect();
                (times, frames)
            }
            _ => (self.times[..n].to_vec(), self.frames[..n].to_vec()),
        };
        Ok(BakedAnimation {
            name: self.name.clone(),
            skeleton: self.skeleton,
            fps: self.fps,
            times,
            frames,
            pins: Vec::new(),
            goals: Vec::new(),
            contacts: Vec::new(),
            balance: Vec::new(),
        })
    }
}

/// An imported take too long to bake at its rate within the frame budget.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "animation `{name}`{}: baked at its rate: {budget}",
    .file.as_ref().map(|f| format!(" ({f} in the file)")).unwrap_or_default()
)]
pub struct TakeOverBudget {
    /// The take, as the importer names it.
    pub name: String,
    /// Where it is in the file (glTF), as messages name it.
    pub file: Option<String>,
    /// What it asks of the budget.
    pub budget: crate::anim::FrameBudgetError,
}

/// The sorted union of frame times and key times, a frame within 1e-9 s of a key giving
/// way to the key (whose time is exact).
fn merge_times(frames: &[f64], keys: &[f64]) -> Vec<f64> {
    let mut all: Vec<f64> = keys.to_vec();
    all.extend(
        frames
            .iter()
            .filter(|f| {
                let i = keys.partition_point(|k| k < f);
                let near = |j: usize| keys.get(j).is_some_and(|k| (k - *f).abs() < 1e-9);
                !(near(i) || i > 0 && near(i - 1))
            })
            .copied(),
    );
    all.sort_by(f64::total_cmp);
    all
}

/// The result of an import.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Imported {
    /// The skeletons, built and validated.
    pub skeletons: Vec<Skeleton>,
    /// The animations.
    pub animations: Vec<ImportedAnimation>,
    /// Poses the file holds besides its rest: a glTF file's node state when it is not the
    /// skin's bind pose (the rest), as `kinema run --pose` writes it.
    pub poses: Vec<NamedPose>,
    /// What the importer guessed, renamed or dropped, one sentence each (joint-type guesses,
    /// names changed to fit the name rules, unsupported channels), for the user to read.
    pub notes: Vec<String>,
    /// What the script cannot carry as the file has it, one sentence each (channels
    /// sampled densely because the language cannot interpolate them as the file does, node
    /// scale dropped): also in [`Self::notes`]; `kinema import` prints these on stderr.
    pub lossy: Vec<String>,
    /// Which skeleton notes are about, as runs of [`Self::notes`] (index ranges, in order,
    /// apart): the joint a note in a run names is one of that skeleton's, even when another
    /// skeleton has a joint of the same name. Notes in no run are about the file.
    pub note_skeletons: Vec<(Range<usize>, SkeletonIndex)>,
    /// The names the importer changed (to fit Kinema's name rules, or because an earlier
    /// joint or animation has them), with their names in the file; each also said in
    /// [`Self::notes`] where it has a note.
    pub renamed: Vec<Renamed>,
}

/// A name the importer changed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Renamed {
    /// The skeleton it is, or is part of, or animates.
    pub skeleton: SkeletonIndex,
    /// What it names.
    pub item: NamedItem,
    /// Its name now (Kinema's).
    pub name: String,
    /// Its name in the file.
    pub file: String,
    /// Why it changed.
    pub why: RenameReason,
    /// The index in [`Imported::notes`] of the sentence that says so, if there is one.
    pub note: Option<usize>,
}

/// What a [`Renamed`] name names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum NamedItem {
    /// The skeleton itself.
    Skeleton,
    /// One of its joints or effectors.
    Point,
    /// One of its animations.
    Animation,
}

/// Why the importer changed a name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RenameReason {
    /// The file's name breaks Kinema's name rules (white space, control characters,
    /// `[ ] . : /`, more than 63 bytes, empty).
    Rules,
    /// An earlier item of its kind has that name.
    Taken,
}

impl RenameReason {
    /// The reason as the notes give it, for an item of `kind` (`joint`, `animation`).
    #[must_use]
    pub fn says(self, kind: &str) -> String {
        match self {
            Self::Rules => "Kinema's name rules".to_owned(),
            Self::Taken => format!("an earlier {kind} has that name"),
        }
    }
}

impl Imported {
    /// The skeleton note `index` is about (see [`Self::note_skeletons`], whose runs are in
    /// order and apart: found by bisection, so placing every note of an import of 50,000
    /// skeletons stays linear).
    #[must_use]
    pub fn note_skeleton(&self, index: usize) -> Option<SkeletonIndex> {
        let k = self
            .note_skeletons
            .partition_point(|(run, _)| run.end <= index);
        self.note_skeletons
            .get(k)
            .filter(|(run, _)| run.contains(&index))
            .map(|(_, s)| *s)
    }
}

/// Marks the notes `run` as about `skeleton` in `runs` (see [`Imported::note_skeletons`]),
/// joined to the last run when they follow it.
pub(super) fn mark_notes(
    runs: &mut Vec<(Range<usize>, SkeletonIndex)>,
    run: Range<usize>,
    skeleton: SkeletonIndex,
) {
    if run.is_empty() {
        return;
    }
    match runs.last_mut() {
        Some((last, s)) if *s == skeleton && last.end == run.start => last.end = run.end,
        _ => runs.push((run, skeleton)),
    }
}

impl Imported {
    /// The imported data as a [`Model`]: the skeletons, and each animation baked at its rate.
    ///
    /// # Errors
    /// [`TakeOverBudget`] for the first take that the frame budget cannot bake.
    pub fn to_model(&self) -> Result<Model, TakeOverBudget> {
        let mut animations = Vec::with_capacity(self.animations.len());
        for a in &self.animations {
            if let Some(s) = self.skeletons.get(a.skeleton.0) {
                animations.push(a.to_baked(s)?);
            }
        }
        Ok(Model {
            skeletons: self.skeletons.clone(),
            poses: self.poses.clone(),
            animations,
            masses: Vec::new(),
        })
    }
}

/// The indices of the frames to keep so that linear interpolation between kept frames
/// (plain coordinates linearly, quaternions by slerp) reproduces every dropped frame's world
/// joint and effector positions within `tolerance` metres (`--reduce TOL`). The first and
/// last frames are always kept. Greedy: each kept frame reaches as far as the tolerance
/// allows.
#[must_use]
pub fn reduce_keys(
    skeleton: &Skeleton,
    times: &[f64],
    frames: &[Pose],
    tolerance: f64,
) -> Vec<usize> {
    reduce_keys_with(skeleton, times, frames, tolerance, interpolate_pose)
}

/// Where every joint and then every effector of `skeleton` stands in `pose` (world space,
/// metres): what key reduction compares between a frame and its interpolation. `world` is
/// the scratch the forward pass writes.
pub(crate) fn point_positions(
    skeleton: &Skeleton,
    pose: &Pose,
    world: &mut WorldTransforms,
) -> Vec<glam::DVec3> {
    forward(skeleton, pose, world);
    world
        .joints()
        .iter()
        .chain(world.effectors())
        .map(|w| w.translation)
        .collect()
}

/// [`reduce_keys`] with the interpolation `blend(a, b, u)` between two kept frames.
fn reduce_keys_with(
    skeleton: &Skeleton,
    times: &[f64],
    frames: &[Pose],
    tolerance: f64,
    blend: impl Fn(&Pose, &Pose, f64) -> Pose,
) -> Vec<usize> {
    let n = times.len().min(frames.len());
    if n <= 2 {
        return (0..n).collect();
    }
    let mut world = WorldTransforms::new(skeleton);
    let positions =
        |pose: &Pose, world: &mut WorldTransforms| point_positions(skeleton, pose, world);
    let reference: Vec<_> = frames[..n]
        .iter()
        .map(|p| positions(p, &mut world))
        .collect();
    let fits = |i: usize, j: usize, world: &mut WorldTransforms| {
        (i + 1..j).all(|k| {
            let u = (times[k] - times[i]) / (times[j] - times[i]);
            let p = positions(&blend(&frames[i], &frames[j], u), world);
            p.iter()
                .zip(&reference[k])
                .all(|(a, b)| (*a - *b).length() <= tolerance)
        })
    };
    let mut keep = vec![0];
    let mut i = 0;
    while i < n - 1 {
        let mut j = i + 1;
        while j + 1 < n && fits(i, j + 1, &mut world) {
            j += 1;
        }
        keep.push(j);
        i = j;
    }
    keep
}

/// The names taken in one namespace (a skeleton's joints and effectors, say), and for each
/// base name the next `_N` suffix to try, so that many joints of one name are named in
/// linear time (counting up from `_2` for each of 100,000 joints named `Bone` made
/// 5 x 10^9 names).
#[derive(Debug, Default)]
pub(super) struct UsedNames {
    names: HashSet<String>,
    next_suffix: HashMap<String, usize>,
    /// The names the file gives, which a suffix never makes: a second `arm` becomes
    /// `arm_3` in a file that also has an `arm_2`, so that the file's `arm_2` keeps its name
    /// (it became `arm_2_2`, and a script or a retarget map that names it found another
    /// joint).
    reserved: Rc<HashSet<String>>,
}

impl UsedNames {
    /// A namespace where no suffix makes one of `reserved` (the file's names; shared by
    /// the namespaces of one file).
    pub(super) fn reserving(reserved: Rc<HashSet<String>>) -> Self {
        Self {
            reserved,
            ..Self::default()
        }
    }

    /// Whether `name` is taken.
    fn contains(&self, name: &str) -> bool {
        self.names.contains(name)
    }
}

impl FromIterator<String> for UsedNames {
    fn from_iter<I: IntoIterator<Item = String>>(names: I) -> Self {
        Self {
            names: names.into_iter().collect(),
            next_suffix: HashMap::new(),
            reserved: Rc::default(),
        }
    }
}

/// Makes `raw` a valid Kinema name not in `used` (white space, control characters and
/// `[ ] . : /` become `_`, at most 63 bytes, `_2`, `_3`, ... against clashes: the first
/// free one), records it in `used`, and notes the change when the name had to change.
pub(super) fn unique_name(raw: &str, used: &mut UsedNames, notes: &mut Vec<String>) -> String {
    let (name, why) = fit_name(raw, used);
    if let Some(why) = why {
        notes.push(rename_note("", &name, raw, why, "joint"));
    }
    name
}

/// [`unique_name`] for a point (joint or effector) of skeleton `skeleton`, the change also
/// recorded in `renamed`.
pub(super) fn point_name(
    raw: &str,
    used: &mut UsedNames,
    notes: &mut Vec<String>,
    renamed: &mut Vec<Renamed>,
    skeleton: SkeletonIndex,
) -> String {
    let (name, why) = fit_name(raw, used);
    if let Some(why) = why {
        renamed.push(Renamed {
            skeleton,
            item: NamedItem::Point,
            name: name.clone(),
            file: raw.to_owned(),
            why,
            note: Some(notes.len()),
        });
        notes.push(rename_note("", &name, raw, why, "joint"));
    }
    name
}

/// The sentence of a rename: `` `arm_2` is `arm` in the file (an earlier joint has that
/// name) ``, after `prefix` (`animation `). The name the script has comes first: an
/// importer note goes on the joint of the first name it quotes.
pub(super) fn rename_note(
    prefix: &str,
    name: &str,
    raw: &str,
    why: RenameReason,
    kind: &str,
) -> String {
    format!(
        "{prefix}`{name}` is `{raw}` in the file ({})",
        why.says(kind)
    )
}

/// `raw` made a valid Kinema name not in `used` (see [`unique_name`]), recorded in `used`,
/// and why it had to change, if it did.
pub(super) fn fit_name(raw: &str, used: &mut UsedNames) -> (String, Option<RenameReason>) {
    let mut base: String = raw
        .chars()
        .map(|c| {
            if c.is_whitespace() || c.is_control() || matches!(c, '[' | ']' | '.' | ':' | '/') {
                '_'
            } else {
                c
            }
        })
        .collect();
    if base.is_empty() {
        base = "joint".into();
    }
    let cut = |s: &str, max: usize| {
        let mut end = s.len().min(max);
        while !s.is_char_boundary(end) {
            end -= 1;
        }
        s[..end].to_string()
    };
    base = cut(&base, 63);
    let mut name = base.clone();
    if used.contains(&name) || validate_name(&name).is_err() {
        // The suffixes below `next` were taken when last tried, and names are never given
        // back: the first free one is at `next` or above.
        let mut k = used.next_suffix.get(&base).copied().unwrap_or(2);
        loop {
            let suffix = format!("_{k}");
            name = format!("{}{suffix}", cut(&base, 63 - suffix.len()));
            k += 1;
            let free = !(used.contains(&name) || used.reserved.contains(&name));
            if free && validate_name(&name).is_ok() {
                break;
            }
        }
        used.next_suffix.insert(base.clone(), k);
    }
    let why = (name != raw).then(|| {
        if used.contains(&base) {
            RenameReason::Taken
        } else {
            RenameReason::Rules
        }
    });
    used.names.insert(name.clone());
    (name, why)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::{JointDef, JointKind, SkeletonBuilder};
    use glam::DVec3;

    #[test]
    fn linear_motion_reduces_to_its_ends() {
        let mut b = SkeletonBuilder::new("s");
        let r = b.add_root("root", DVec3::ZERO).unwrap();
        b.add_joint(
            r,
            JointDef::new("j", JointKind::Hinge { axis: DVec3::Z }, DVec3::X),
        )
        .unwrap();
        let s = b.build().unwrap();
        let root = s.find("root").unwrap();
        let times: Vec<f64> = (0..10).map(|k| k as f64 / 10.0).collect();
        let frames: Vec<Pose> = times
            .iter()
            .map(|t| {
                let mut p = Pose::rest(&s);
                p.set_coords(&s, root, &[*t, 0.0, 0.0]).unwrap();
                p
            })
            .collect();
        assert_eq!(reduce_keys(&s, &times, &frames, 1e-9), vec![0, 9]);
        // A bend in the middle must be kept.
        let mut bent = frames.clone();
        bent[5].set_coords(&s, root, &[0.5, 0.3, 0.0]).unwrap();
        let kept = reduce_keys(&s, &times, &bent, 1e-3);
        assert!(kept.contains(&5), "{kept:?}");
    }

    #[test]
    fn names_taken_many_times_get_the_first_free_suffix() {
        let mut used = UsedNames::default();
        let mut notes = Vec::new();
        // `Bone_3` is taken by a joint of that name before the third `Bone` comes.
        let names: Vec<String> = ["Bone", "Bone", "Bone_3", "Bone", "Bone", "a.b", "a_b"]
            .iter()
            .map(|n| unique_name(n, &mut used, &mut notes))
            .collect();
        assert_eq!(
            names,
            [
                "Bone", "Bone_2", "Bone_3", "Bone_4", "Bone_5", "a_b", "a_b_2"
            ]
        );
        assert_eq!(
            notes[0],
            "`Bone_2` is `Bone` in the file (an earlier joint has that name)"
        );
        // Linear: 20,000 of one name (counting up from `_2` for each took 2 x 10^8 tries).
        for _ in 0..20_000 {
            unique_name("Bone", &mut used, &mut notes);
        }
        assert!(used.contains("Bone_20005"));
        assert!(!used.contains("Bone_20006"));
    }

    /// Baking at the take's rate asks the frame budget first: two keys a million seconds
    /// apart at 30 fps are an error naming the take, not 3 x 10^7 poses (nor, past 10^7
    /// frames, the two keys alone under a rate they do not have).
    #[test]
    fn a_take_too_long_to_bake_is_an_error_naming_it() {
        let mut b = SkeletonBuilder::new("s");
        let root = b
            .add_root_def(JointDef::new("root", JointKind::Root, DVec3::ZERO))
            .unwrap();
        b.add_joint(root, JointDef::new("j", JointKind::Free, DVec3::Y))
            .unwrap();
        let sk = b.build().unwrap();
        let take = |end: f64| ImportedAnimation {
            name: "long".into(),
            skeleton: SkeletonIndex(0),
            fps: 30.0,
            times: vec![0.0, end],
            frames: vec![Pose::rest(&sk), Pose::rest(&sk)],
            interpolation: Interpolation::Linear,
            joint_interpolation: Vec::new(),
            source: None,
        };
        assert_eq!(take(1.0).to_baked(&sk).unwrap().frames.len(), 31);
        let e = take(1e6).to_baked(&sk).unwrap_err();
        assert_eq!(e.name, "long");
        let text = e.to_string();
        assert!(
            text.starts_with("animation `long`: baked at its rate: "),
            "{text}"
        );
        assert!(text.contains("--max-frames"), "{text}");
        let imported = Imported {
            skeletons: vec![sk.clone()],
            animations: vec![take(1e6)],
            ..Imported::default()
        };
        assert!(imported.to_model().is_err());
    }
}
