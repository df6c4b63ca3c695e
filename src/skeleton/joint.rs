//! Joint types: their DOF, local motion `M(q)` and validation.
//!
//! Local transform of a joint (CONVENTIONS.md, Joints): `L = T(offset) · R(rest) · M(q)`;
//! `T(offset) · R(rest)` is fixed and precomputed as [`Joint::pre`].

use glam::{DAffine3, DMat3, DQuat, DVec3};

use super::{JointId, Limit, SkeletonError, SwingTwist};
use crate::math::{EulerOrder, euler_to_mat};

/// Most DOF of any joint (the root: 3 translations, then 3 rotations).
pub const MAX_JOINT_DOF: usize = 6;

/// How a joint moves, with its parameters. Axes are unit vectors in the joint's frame after
/// `T(offset) · R(rest)` (the builder normalises them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointKind {
    /// The skeleton's root: 3 translation then 3 free rotation DOF,
    /// `M = T(p) · R(quat)`. Only the root has this kind.
    Root,
    /// 1 to 3 orthonormal slide axes: `M = T(Σ q_i a_i)`, coordinates in metres.
    Translational {
        /// The axes; only the first `count` are used.
        axes: [DVec3; 3],
        /// How many axes (1 to 3).
        count: usize,
    },
    /// One rotation about `axis`: `M = R(axis, q)`.
    Hinge {
        /// Unit rotation axis.
        axis: DVec3,
    },
    /// Two rotations about perpendicular axes: `M = R(a1, q1) · R(a2, q2)`, first about `a1`,
    /// then about `a2` as rotated by the first.
    Universal {
        /// First axis (fixed in the joint's frame).
        axis1: DVec3,
        /// Second axis, perpendicular to the first (carried by the first rotation).
        axis2: DVec3,
    },
    /// Three Euler angles in a rotation order: `M = euler_to_mat(order, q)`.
    Gimbal {
        /// The rotation order (extrinsic naming, CONVENTIONS.md).
        order: EulerOrder,
    },
    /// A ball joint: `M = R(quat)`; 3 numbers (a rotation vector) in `q`.
    Free,
}

impl JointKind {
    /// A translational joint along the given 1-3 axes (not yet validated).
    #[must_use]
    pub fn translational(axes: &[DVec3]) -> Self {
        let mut a = [DVec3::ZERO; 3];
        for (dst, src) in a.iter_mut().zip(axes) {
            *dst = *src;
        }
        Self::Translational {
            axes: a,
            count: axes.len(),
        }
    }

    /// Degrees of freedom: the joint's share of the generalized coordinates `q`.
    #[must_use]
    pub const fn dof(&self) -> usize {
        match self {
            Self::Root => 6,
            Self::Translational { count, .. } => *count,
            Self::Hinge { .. } => 1,
            Self::Universal { .. } => 2,
            Self::Gimbal { .. } | Self::Free => 3,
        }
    }

    /// How many plain numbers the pose stores for the joint (all DOF except quaternion
    /// rotations): the root's translation, or all coordinates of the other kinds but free.
    #[must_use]
    pub const fn coord_count(&self) -> usize {
        match self {
            Self::Root => 3,
            Self::Free => 0,
            other => other.dof(),
        }
    }

    /// Whether the pose stores a quaternion for the joint (root and free joints).
    #[must_use]
    pub const fn has_rotation(&self) -> bool {
        matches!(self, Self::Root | Self::Free)
    }

    /// Whether a coordinate of the joint is an angle (else a length). Coordinates index the
    /// pose's plain numbers (see [`coord_count`](Self::coord_count)).
    #[must_use]
    pub const fn coord_is_angle(&self) -> bool {
        matches!(
            self,
            Self::Hinge { .. } | Self::Universal { .. } | Self::Gimbal { .. }
        )
    }

    /// The keyword of the kind in the language and in messages.
    #[must_use]
    pub const fn type_name(&self) -> &'static str {
        match self {
            Self::Root => "root",
            Self::Translational { .. } => "translational",
            Self::Hinge { .. } => "hinge",
            Self::Universal { .. } => "universal",
            Self::Gimbal { .. } => "gimbal",
            Self::Free => "free",
        }
    }

    /// Local motion `M` as a rigid transform, from the joint's plain coordinates and its
    /// quaternion (identity for kinds without one).
    ///
    /// `coords` must hold [`coord_count`](Self::coord_count) numbers; missing ones read as 0.
    #[must_use]
    pub fn motion(&self, coords: &[f64], rot: DQuat) -> DAffine3 {
        let c = |i: usize| coords.get(i).copied().unwrap_or(0.0);
        match *self {
            Self::Root => DAffine3 {
                matrix3: DMat3::from_quat(rot),
                translation: DVec3::new(c(0), c(1), c(2)),
            },
            Self::Translational { axes, count } => {
                let mut t = DVec3::ZERO;
                for (i, a) in axes.iter().take(count).enumerate() {
                    t += *a * c(i);
                }
                DAffine3::from_translation(t)
            }
            Self::Hinge { axis } => DAffine3::from_mat3(axis_rotation(axis, c(0))),
            Self::Universal { axis1, axis2 } => {
                DAffine3::from_mat3(axis_rotation(axis1, c(0)) * axis_rotation(axis2, c(1)))
            }
            Self::Gimbal { order } => DAffine3::from_mat3(euler_to_mat(order, [c(0), c(1), c(2)])),
            Self::Free => DAffine3::from_mat3(DMat3::from_quat(rot)),
        }
    }

    /// Validates and normalises the kind's axes. `name` is for the error.
    ///
    /// # Errors
    /// [`SkeletonError::ZeroAxis`], [`SkeletonError::NotPerpendicular`],
    /// [`SkeletonError::AxisCount`], [`SkeletonError::NonFinite`].
    pub fn validated(self, name: &str) -> Result<Self, SkeletonError> {
        let unit = |v: DVec3, index: usize| -> Result<DVec3, SkeletonError> {
            if !v.is_finite() {
                return Err(SkeletonError::NonFinite {
                    joint: name.into(),
                    what: "an axis",
                });
            }
            let len = v.length();
            if len < 1e-9 {
                return Err(SkeletonError::ZeroAxis {
                    joint: name.into(),
                    index,
                });
            }
            Ok(v / len)
        };
        let perpendicular = |a: DVec3, b: DVec3, first: usize, second: usize| {
            let cos = a.dot(b);
            if cos.abs() > 1e-6 {
                Err(SkeletonError::NotPerpendicular {
                    joint: name.into(),
                    first,
                    second,
                    cos,
                })
            } else {
                Ok(())
            }
        };
        Ok(match self {
            Self::Translational { axes, count } => {
                if !(1..=3).contains(&count) {
                    return Err(SkeletonError::AxisCount {
                        joint: name.into(),
                        count,
                    });
                }
                let mut out = [DVec3::ZERO; 3];
                for i in 0..count {
                    out[i] = unit(axes[i], i + 1)?;
                    for j in 0..i {
                        perpendicular(out[j], out[i], j + 1, i + 1)?;
                    }
                }
                Self::Translational { axes: out, count }
            }
            Self::Hinge { axis } => Self::Hinge {
                axis: unit(axis, 1)?,
            },
            Self::Universal { axis1, axis2 } => {
                let (a1, a2) = (unit(axis1, 1)?, unit(axis2, 2)?);
                perpendicular(a1, a2, 1, 2)?;
                Self::Universal {
                    axis1: a1,
                    axis2: a2,
                }
            }
            other => other,
        })
    }
}

/// Rotation matrix about a unit `axis`, with fast paths for the principal axes (most rigs use
/// them, and `from_rotation_x` skips Rodrigues' products).
#[inline]
#[must_use]
pub(crate) fn axis_rotation(axis: DVec3, angle: f64) -> DMat3 {
    if axis == DVec3::X {
        DMat3::from_rotation_x(angle)
    } else if axis == DVec3::Y {
        DMat3::from_rotation_y(angle)
    } else if axis == DVec3::Z {
        DMat3::from_rotation_z(angle)
    } else {
        DMat3::from_axis_angle(axis, angle)
    }
}

/// A joint as authored: what a script or a generator declares.
#[derive(Debug, Clone, PartialEq)]
pub struct JointDef {
    /// Unique name (see [`super::validate_name`]).
    pub name: String,
    /// How the joint moves.
    pub kind: JointKind,
    /// Translation from the parent's frame, in the parent's frame (metres).
    pub offset: DVec3,
    /// Rest orientation relative to the parent, applied before the motion.
    pub rest: DQuat,
    /// Per-coordinate limits `[lo, hi]` (radians or metres); `None` for an unlimited
    /// coordinate. May be shorter than the coordinate count (the rest are unlimited).
    pub limits: Vec<Option<Limit>>,
    /// Swing-twist limits of a free joint (`None`: unlimited).
    pub swing_twist: Option<SwingTwist>,
}

impl JointDef {
    /// A joint of `kind` at `offset`, rest orientation identity, no limits.
    #[must_use]
    pub fn new(name: impl Into<String>, kind: JointKind, offset: DVec3) -> Self {
        Self {
            name: name.into(),
            kind,
            offset,
            rest: DQuat::IDENTITY,
            limits: Vec::new(),
            swing_twist: None,
        }
    }

    /// Sets the rest orientation.
    #[must_use]
    pub fn with_rest(mut self, rest: DQuat) -> Self {
        self.rest = rest;
        self
    }

    /// Sets the limits, one per coordinate.
    #[must_use]
    pub fn with_limits(mut self, limits: Vec<Option<Limit>>) -> Self {
        self.limits = limits;
        self
    }

    /// Sets the swing-twist limits (free joints only; the builder checks it).
    #[must_use]
    pub fn with_swing_twist(mut self, limits: SwingTwist) -> Self {
        self.swing_twist = Some(limits);
        self
    }
}

/// A joint of a built [`Skeleton`](super::Skeleton): validated, with its place in the pose
/// and in `q`.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub(crate) name: String,
    pub(crate) parent: Option<JointId>,
    pub(crate) kind: JointKind,
    pub(crate) offset: DVec3,
    pub(crate) rest: DQuat,
    pub(crate) limits: [Option<Limit>; 3],
    pub(crate) swing_twist: Option<SwingTwist>,
    pub(crate) pre: DAffine3,
    pub(crate) pre_is_translation: bool,
    pub(crate) coord_start: usize,
    pub(crate) rot_slot: Option<usize>,
    pub(crate) q_start: usize,
    pub(crate) depth: usize,
}

impl Joint {
    /// The joint's unique name.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The parent joint, `None` for the root.
    #[must_use]
    pub fn parent(&self) -> Option<JointId> {
        self.parent
    }
    /// How the joint moves.
    #[must_use]
    pub fn kind(&self) -> &JointKind {
        &self.kind
    }
    /// Rest offset from the parent, in the parent's frame (metres).
    #[must_use]
    pub fn offset(&self) -> DVec3 {
        self.offset
    }
    /// Rest orientation relative to the parent.
    #[must_use]
    pub fn rest(&self) -> DQuat {
        self.rest
    }
    /// `T(offset) · R(rest)`, the fixed part of the local transform.
    #[must_use]
    pub fn pre(&self) -> DAffine3 {
        self.pre
    }
    /// Whether the rest orientation is the identity (`pre` is a pure translation): FK skips a
    /// matrix product for such joints.
    #[must_use]
    pub fn pre_is_translation(&self) -> bool {
        self.pre_is_translation
    }
    /// The limit of plain coordinate `i` (0-based), if any.
    #[must_use]
    pub fn limit(&self, i: usize) -> Option<Limit> {
        self.limits.get(i).copied().flatten()
    }
    /// The swing-twist limits of a free joint, if any.
    #[must_use]
    pub fn swing_twist(&self) -> Option<SwingTwist> {
        self.swing_twist
    }
    /// DOF count (the joint's share of `q`).
    #[must_use]
    pub fn dof(&self) -> usize {
        self.kind.dof()
    }
    /// Range of the joint's plain coordinates in [`Pose::coords_all`](crate::pose::Pose).
    #[must_use]
    pub fn coord_range(&self) -> std::ops::Range<usize> {
        self.coord_start..self.coord_start + self.kind.coord_count()
    }
    /// Index of the joint's quaternion in the pose, for root and free joints.
    #[must_use]
    pub fn rot_slot(&self) -> Option<usize> {
        self.rot_slot
    }
    /// Range of the joint's entries in the generalized coordinates `q`.
    #[must_use]
    pub fn q_range(&self) -> std::ops::Range<usize> {
        self.q_start..self.q_start + self.kind.dof()
    }
    /// Depth in the hierarchy (the root is 0).
    #[must_use]
    pub fn depth(&self) -> usize {
        self.depth
    }
}
