//! The immutable runtime [`Skeleton`] and its typed handles.

use glam::DVec3;

use super::fk_step::{FkStep, NO_PARENT, StepMotion, StepOffset};
use super::name_index::NameIndex;
use super::{Joint, SkeletonError, closest_names};

/// Defines a typed index handle: a `u32` newtype with `from_index` and `index`, one type per
/// kind of index so that a joint index is never taken for an effector index (STYLE.md,
/// typed handles; rustc's `newtype_index!` is the model). Each type and method keeps its own
/// doc comment, written at the call.
macro_rules! index_handle {
    (
        $(#[$doc:meta])*
        pub struct $name:ident;
        $(#[$from_doc:meta])*
        fn from_index;
        $(#[$index_doc:meta])*
        fn index;
    ) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub struct $name(u32);

        impl $name {
            $(#[$from_doc])*
            #[must_use]
            pub const fn from_index(index: usize) -> Self {
                Self(index as u32)
            }

            $(#[$index_doc])*
            #[must_use]
            pub const fn index(self) -> usize {
                self.0 as usize
            }
        }
    };
}

index_handle! {
    /// Handle of a joint in one [`Skeleton`]: its index in depth-first order (parents first).
    pub struct JointId;
    /// The handle of the joint at `index` in depth-first order. Not checked against any
    /// skeleton; prefer [`Skeleton::find`].
    fn from_index;
    /// Index in depth-first order.
    fn index;
}

impl JointId {
    /// The root joint of every skeleton.
    pub const ROOT: JointId = JointId(0);
}

index_handle! {
    /// Handle of an effector point in one [`Skeleton`].
    pub struct EffectorId;
    /// The handle of the effector at `index`.
    fn from_index;
    /// Index among the skeleton's effectors.
    fn index;
}

/// A point that IK goals and exporters can name: a joint's origin or an effector.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PointId {
    /// The origin of a joint's frame.
    Joint(JointId),
    /// An effector point.
    Effector(EffectorId),
}

/// A named point fixed to a joint (a hand, a toe tip): what IK goals usually move.
#[derive(Debug, Clone, PartialEq)]
pub struct Effector {
    pub(crate) name: String,
    pub(crate) joint: JointId,
    pub(crate) offset: DVec3,
}

impl Effector {
    /// The effector's unique name.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The joint it is fixed to.
    #[must_use]
    pub fn joint(&self) -> JointId {
        self.joint
    }
    /// Offset in the joint's frame (metres).
    #[must_use]
    pub fn offset(&self) -> DVec3 {
        self.offset
    }
}

/// A validated skeleton: joints in depth-first order as declared (so every parent comes
/// before its children and the root is [`JointId::ROOT`]), effectors, and the layout of the
/// pose and of the generalized coordinates `q`.
///
/// Built by [`SkeletonBuilder`](super::SkeletonBuilder); immutable afterwards.
#[derive(Debug, Clone, PartialEq)]
pub struct Skeleton {
    name: String,
    joints: Vec<Joint>,
    effectors: Vec<Effector>,
    children: Vec<Vec<JointId>>,
    by_name: NameIndex<PointId>,
    coord_len: usize,
    rot_len: usize,
    q_len: usize,
    coord_lo: Vec<f64>,
    coord_hi: Vec<f64>,
    fk_steps: Vec<FkStep>,
}

/// The name of a point in the lists of a skeleton being built ("" for a handle outside them).
fn point_name<'a>(joints: &'a [Joint], effectors: &'a [Effector], p: PointId) -> &'a str {
    match p {
        PointId::Joint(j) => joints.get(j.index()).map_or("", |j| j.name.as_str()),
        PointId::Effector(e) => effectors.get(e.index()).map_or("", |e| e.name.as_str()),
    }
}

impl Skeleton {
    pub(crate) fn from_parts(
        name: String,
        joints: Vec<Joint>,
        effectors: Vec<Effector>,
        coord_len: usize,
        rot_len: usize,
        q_len: usize,
    ) -> Self {
        let mut children = vec![Vec::new(); joints.len()];
        let mut by_name = NameIndex::with_capacity(joints.len() + effectors.len());
        let mut coord_lo = vec![f64::NEG_INFINITY; coord_len];
        let mut coord_hi = vec![f64::INFINITY; coord_len];
        for (i, j) in joints.iter().enumerate() {
            if let Some(p) = j.parent {
                children[p.index()].push(JointId::from_index(i));
            }
            by_name.insert(PointId::Joint(JointId::from_index(i)), |p| {
                point_name(&joints, &effectors, p)
            });
            for (k, c) in j.coord_range().enumerate() {
                if let Some(l) = j.limit(k) {
                    coord_lo[c] = l.lo;
                    coord_hi[c] = l.hi;
                }
            }
        }
        let fk_steps = joints
            .iter()
            .enumerate()
            .map(|(i, j)| FkStep {
                parent: j
                    .parent
                    .and_then(|p| u32::try_from(p.index()).ok())
                    .unwrap_or(NO_PARENT),
                chained: j.parent.is_some_and(|p| p.index() + 1 == i),
                coord: u32::try_from(j.coord_start).unwrap_or(u32::MAX),
                rot: j.rot_slot.and_then(|r| u32::try_from(r).ok()).unwrap_or(0),
                offset: StepOffset::of(j.offset),
                rest: (!j.pre_is_translation).then(|| glam::DMat3::from_quat(j.rest)),
                motion: StepMotion::of(&j.kind),
            })
            .collect();
        for i in 0..effectors.len() {
            by_name.insert(PointId::Effector(EffectorId::from_index(i)), |p| {
                point_name(&joints, &effectors, p)
            });
        }
        Self {
            name,
            joints,
            effectors,
            children,
            by_name,
            coord_len,
            rot_len,
            q_len,
            coord_lo,
            coord_hi,
            fk_steps,
        }
    }

    /// The joints as the forward pass reads them (same order and indices as [`joints`](Self::joints)).
    pub(crate) fn fk_steps(&self) -> &[FkStep] {
        &self.fk_steps
    }

    /// The skeleton's name.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// All joints, in depth-first order (index = [`JointId::index`]).
    #[must_use]
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Number of joints.
    #[must_use]
    pub fn len(&self) -> usize {
        self.joints.len()
    }

    /// Whether the skeleton has no joint (never true for a built skeleton).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    /// Iterator over joint ids in depth-first order.
    pub fn joint_ids(&self) -> impl ExactSizeIterator<Item = JointId> + use<> {
        (0..self.joints.len()).map(JointId::from_index)
    }

    /// The joint `id`.
    ///
    /// # Panics
    /// If `id` does not belong to this skeleton (ids come from [`find`](Self::find) or
    /// iteration, so this is a programming error, not a user-data one).
    #[must_use]
    pub fn joint(&self, id: JointId) -> &Joint {
        &self.joints[id.index()]
    }

    /// The joint `id`, or `None` if out of range.
    #[must_use]
    pub fn get(&self, id: JointId) -> Option<&Joint> {
        self.joints.get(id.index())
    }

    /// The children of `id`, in declaration order.
    #[must_use]
    pub fn children(&self, id: JointId) -> &[JointId] {
        self.children.get(id.index()).map_or(&[], Vec::as_slice)
    }

    /// The effectors.
    #[must_use]
    pub fn effectors(&self) -> &[Effector] {
        &self.effectors
    }

    /// The effector `id`.
    ///
    /// # Panics
    /// If `id` does not belong to this skeleton.
    #[must_use]
    pub fn effector(&self, id: EffectorId) -> &Effector {
        &self.effectors[id.index()]
    }

    fn lookup(&self, name: &str) -> Option<PointId> {
        self.by_name
            .find(name, |p| point_name(&self.joints, &self.effectors, p))
    }

    /// Whether a joint or an effector is named `name`: [`Self::find_point`] without the
    /// suggestions its error computes (an edit distance to every name), for callers that
    /// ask many skeletons.
    #[must_use]
    pub fn has_point(&self, name: &str) -> bool {
        self.lookup(name).is_some()
    }

    /// Looks up a joint or an effector by name.
    ///
    /// # Errors
    /// [`SkeletonError::UnknownName`] with up to three close names.
    pub fn find_point(&self, name: &str) -> Result<PointId, SkeletonError> {
        self.lookup(name).ok_or_else(|| SkeletonError::UnknownName {
            name: name.into(),
            suggestions: closest_names(
                name,
                (self.joints.iter().map(|j| j.name.as_str()))
                    .chain(self.effectors.iter().map(|e| e.name.as_str())),
            ),
        })
    }

    /// Looks up a joint by name.
    ///
    /// # Errors
    /// [`SkeletonError::UnknownName`] with up to three close joint names.
    pub fn find(&self, name: &str) -> Result<JointId, SkeletonError> {
        match self.lookup(name) {
            Some(PointId::Joint(id)) => Ok(id),
            _ => Err(SkeletonError::UnknownName {
                name: name.into(),
                suggestions: closest_names(name, self.joints.iter().map(|j| j.name.as_str())),
            }),
        }
    }

    /// Looks up an effector by name.
    ///
    /// # Errors
    /// [`SkeletonError::UnknownName`] with up to three close effector names.
    pub fn find_effector(&self, name: &str) -> Result<EffectorId, SkeletonError> {
        match self.lookup(name) {
            Some(PointId::Effector(id)) => Ok(id),
            _ => Err(SkeletonError::UnknownName {
                name: name.into(),
                suggestions: closest_names(name, self.effectors.iter().map(|e| e.name.as_str())),
            }),
        }
    }

    /// The name of a point.
    #[must_use]
    pub fn point_name(&self, p: PointId) -> &str {
        match p {
            PointId::Joint(j) => self.joint(j).name(),
            PointId::Effector(e) => self.effector(e).name(),
        }
    }

    /// The joint a point is fixed to, and its offset in that joint's frame.
    #[must_use]
    pub fn point_anchor(&self, p: PointId) -> (JointId, DVec3) {
        match p {
            PointId::Joint(j) => (j, DVec3::ZERO),
            PointId::Effector(e) => (self.effector(e).joint, self.effector(e).offset),
        }
    }

    /// Path from the root to `id`, both included, root first.
    #[must_use]
    pub fn path_from_root(&self, id: JointId) -> Vec<JointId> {
        let mut path = Vec::with_capacity(self.joint(id).depth + 1);
        let mut cur = Some(id);
        while let Some(j) = cur {
            path.push(j);
            cur = self.joint(j).parent;
        }
        path.reverse();
        path
    }

    /// Whether `ancestor` is `id` or one of its ancestors.
    #[must_use]
    pub fn is_ancestor_or_self(&self, ancestor: JointId, id: JointId) -> bool {
        // Parents come first: once below `ancestor`'s index, the path cannot reach it.
        std::iter::successors(Some(id), |&j| self.joint(j).parent)
            .take_while(|&j| j >= ancestor)
            .any(|j| j == ancestor)
    }

    /// Number of plain coordinates in a pose (all DOF except quaternion rotations).
    #[must_use]
    pub fn coord_len(&self) -> usize {
        self.coord_len
    }

    /// Number of quaternions in a pose (root and free joints).
    #[must_use]
    pub fn rot_len(&self) -> usize {
        self.rot_len
    }

    /// Length of the generalized-coordinate vector `q` (total DOF).
    #[must_use]
    pub fn q_len(&self) -> usize {
        self.q_len
    }

    /// Lower limits of the plain coordinates (`-∞` where unlimited).
    #[must_use]
    pub fn coord_lo(&self) -> &[f64] {
        &self.coord_lo
    }

    /// Upper limits of the plain coordinates (`+∞` where unlimited).
    #[must_use]
    pub fn coord_hi(&self) -> &[f64] {
        &self.coord_hi
    }
}
