//! A chain of a cases file built as a Kinema skeleton: the root fixed at the origin, outside
//! the movable set; a revolute is a hinge, a prismatic a one-axis translational joint; the
//! effector at `effector_offset`. [`PreparedSet`] compiles a set once for benches and tests.

use std::collections::{BTreeMap, HashSet};
use std::path::Path;

use glam::{DQuat, DVec3};

use super::format::{CaseSpec, CasesError, CasesFile, ChainSpec, JointSpec, SetSpec};
use super::multi::MultiProblem;
use crate::ik::{IkError, IkGoal, IkProblem, WithGoalTerms};
use crate::math::{quat_from_wxyz, rotvec_exp, rotvec_log};
use crate::pose::Pose;
use crate::skeleton::{
    JointDef, JointId, JointKind, Limit, PointId, Skeleton, SkeletonBuilder, SwingTwist,
    validate_name,
};

/// Where a file joint's values live in a [`Pose`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Slot {
    /// One coordinate (a hinge angle or a slide).
    Coord(usize),
    /// A free joint's rotation (three values in the file: its rotation vector).
    Rot(usize),
}

/// A chain of the file built as a Kinema skeleton.
pub struct BuiltChain {
    /// The skeleton (root, the file's joints, the effector `ik_bench_tip` and the file's
    /// named effectors).
    pub skeleton: Skeleton,
    /// The first file joint: goals move it and the joints after it.
    pub first: JointId,
    /// The default effector.
    pub tip: PointId,
    /// The file's named effectors.
    pub effectors: BTreeMap<String, PointId>,
    /// The file's joints with a mass: `(joint, kg, centre in its frame if given)`.
    pub masses: Vec<(JointId, f64, Option<DVec3>)>,
    slots: Vec<Slot>,
}

impl BuiltChain {
    /// Builds chain `name` of the file.
    ///
    /// # Errors
    /// A message naming the chain and joint: no joints, an unknown joint type, or what the
    /// skeleton builder refuses (a zero axis, inverted limits, ...).
    pub fn build(name: &str, spec: &ChainSpec) -> Result<Self, String> {
        if spec.joints.is_empty() {
            return Err(format!("chain `{name}` has no joints"));
        }
        let parents = spec.parents().map_err(|e| format!("chain `{name}`: {e}"))?;
        let mut b = SkeletonBuilder::new(if validate_name(name).is_ok() {
            name
        } else {
            "chain"
        });
        let mut used = HashSet::new();
        let mut unique = |wanted: &str, fallback: String| {
            let n = if validate_name(wanted).is_ok() && !used.contains(wanted) {
                wanted.to_string()
            } else {
                fallback
            };
            used.insert(n.clone());
            n
        };
        let root_name = unique("ik_bench_root", "ik_bench_root_".into());
        let root = b
            .add_root(root_name, DVec3::ZERO)
            .map_err(|e| e.to_string())?;
        let mut drafts = Vec::with_capacity(spec.joints.len());
        let mut names = Vec::new();
        for (i, j) in spec.joints.iter().enumerate() {
            let kind = joint_kind(name, i, j)?;
            let jname = unique(&j.name, format!("ik_bench_j{i}"));
            let def = joint_def(j, jname.clone(), kind);
            let parent = parents[i].map_or(root, |p| drafts[p]);
            let id = b
                .add_joint(parent, def)
                .map_err(|e| format!("chain `{name}`, joint {i} (`{}`): {e}", j.name))?;
            drafts.push(id);
            names.push(jname);
        }
        let tip_name = unique("ik_bench_tip", "ik_bench_tip_".into());
        let last = *drafts.last().unwrap_or(&root);
        b.add_effector(
            last,
            tip_name.clone(),
            DVec3::from_array(spec.effector_offset),
        )
        .map_err(|e| format!("chain `{name}`: {e}"))?;
        let mut effector_names = Vec::new();
        for (k, (ename, e)) in spec.effectors.iter().enumerate() {
            let Some(i) = spec.joints.iter().position(|j| j.name == e.joint) else {
                return Err(format!("chain `{name}`, effector `{ename}`: unknown joint"));
            };
            let n = unique(ename, format!("ik_bench_e{k}"));
            b.add_effector(drafts[i], n.clone(), DVec3::from_array(e.offset))
                .map_err(|err| format!("chain `{name}`, effector `{ename}`: {err}"))?;
            effector_names.push((ename.clone(), n));
        }
        let skeleton = b.build().map_err(|e| format!("chain `{name}`: {e}"))?;
        let ids: Vec<JointId> = names
            .iter()
            .map(|n| skeleton.find(n))
            .collect::<Result<_, _>>()
            .map_err(|e| e.to_string())?;
        let slots = slots(&skeleton, &ids);
        let tip = skeleton.find_point(&tip_name).map_err(|e| e.to_string())?;
        let effectors = effector_names
            .into_iter()
            .map(|(file, n)| skeleton.find_point(&n).map(|p| (file, p)))
            .collect::<Result<_, _>>()
            .map_err(|e| e.to_string())?;
        Ok(Self {
            first: ids[0],
            skeleton,
            tip,
            effectors,
            masses: masses(spec, &ids),
            slots,
        })
    }

    /// A pose of the chain at the file's joint values `q` (in `joints` order).
    #[must_use]
    pub fn pose_at(&self, q: &[f64]) -> Pose {
        let mut pose = Pose::rest(&self.skeleton);
        write_values(&self.slots, q, &mut pose);
        pose
    }

    /// The file's joint values of `pose` (in `joints` order; a free joint's rotation as its
    /// rotation vector).
    #[must_use]
    pub fn values_of(&self, pose: &Pose) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.slots.len());
        for s in &self.slots {
            match *s {
                Slot::Coord(c) => out.push(pose.coords_all().get(c).copied().unwrap_or(f64::NAN)),
                Slot::Rot(r) => {
                    let v = pose
                        .rotations_all()
                        .get(r)
                        .map_or(DVec3::NAN, |q| rotvec_log(*q));
                    out.extend([v.x, v.y, v.z]);
                }
            }
        }
        out
    }

    /// The goal of a case of a set: position, or position and orientation for pose sets.
    #[must_use]
    pub fn goal(&self, position: DVec3, orientation: Option<DQuat>) -> IkGoal {
        match orientation {
            Some(o) => IkGoal::pose(self.tip, position, o),
            None => IkGoal::position(self.tip, position),
        }
        .from_joint(self.first)
    }
}

/// The skeleton joint kind of file joint `i` of chain `name` (`"revolute"`, `"prismatic"`
/// or `"free"`).
fn joint_kind(name: &str, i: usize, j: &JointSpec) -> Result<JointKind, String> {
    let axis = DVec3::from_array(j.axis);
    match j.kind.as_str() {
        "revolute" => Ok(JointKind::Hinge { axis }),
        "prismatic" => Ok(JointKind::translational(&[axis])),
        "free" => Ok(JointKind::Free),
        other => Err(format!(
            "chain `{name}`, joint {i} (`{}`): unknown type `{other}` (expected \"revolute\", \"prismatic\" or \"free\")",
            j.name
        )),
    }
}

/// The joint `jname` of file joint `j`: a free joint with its swing cone and twist range
/// when the file gives one, any other with its one limit.
fn joint_def(j: &JointSpec, jname: String, kind: JointKind) -> JointDef {
    let def = JointDef::new(jname, kind, DVec3::from_array(j.offset));
    if j.is_free() {
        if j.cone().is_some() || j.twist.is_some() {
            return def.with_swing_twist(SwingTwist {
                swing: j.cone(),
                twist: j.twist.map(|[lo, hi]| Limit::new(lo, hi)),
            });
        }
        def
    } else {
        def.with_limits(vec![Some(Limit::new(j.limits[0], j.limits[1]))])
    }
}

/// The joints of `spec` with a mass (`ids`: their skeleton joints, in the same order).
fn masses(spec: &ChainSpec, ids: &[JointId]) -> Vec<(JointId, f64, Option<DVec3>)> {
    spec.joints
        .iter()
        .zip(ids)
        .filter_map(|(j, &id)| j.mass.map(|m| (id, m, j.com.map(DVec3::from_array))))
        .collect()
}

/// Where the values of each joint `ids` live in a pose: its rotation slot, or its first
/// coordinate.
fn slots(skeleton: &Skeleton, ids: &[JointId]) -> Vec<Slot> {
    ids.iter()
        .map(|&id| {
            let j = skeleton.joint(id);
            j.rot_slot()
                .map_or_else(|| Slot::Coord(j.coord_range().start), Slot::Rot)
        })
        .collect()
}

/// Writes the file's joint values `q` into the pose slots `slots` of `pose`.
fn write_values(slots: &[Slot], q: &[f64], pose: &mut Pose) {
    let mut k = 0;
    for s in slots {
        match *s {
            Slot::Coord(c) => {
                if let (Some(slot), Some(&v)) = (pose.coords_all_mut().get_mut(c), q.get(k)) {
                    *slot = v;
                }
                k += 1;
            }
            Slot::Rot(r) => {
                if let (Some(slot), Some(v)) =
                    (pose.rotations_all_mut().get_mut(r), q.get(k..k + 3))
                {
                    *slot = rotvec_exp(DVec3::new(v[0], v[1], v[2]));
                }
                k += 3;
            }
        }
    }
}

/// The orientation goal of a case: only pose sets have one.
pub(super) fn orientation_of(set: &SetSpec, orientation: Option<[f64; 4]>) -> Option<DQuat> {
    match (set.is_pose(), orientation) {
        (true, Some([w, x, y, z])) => Some(quat_from_wxyz(w, x, y, z)),
        _ => None,
    }
}

/// One case of a [`PreparedSet`].
#[derive(Debug, Clone)]
pub struct PreparedCase {
    /// The case id.
    pub id: String,
    /// Whether the file marks it reachable.
    pub reachable: bool,
    /// Target position, world space.
    pub target_world: DVec3,
    /// Target orientation (pose goals).
    pub orientation_world: Option<DQuat>,
    /// Start joint values, in the file's joint order.
    pub q0: Vec<f64>,
    /// Unreachable cases: the file's lower bound of the position error any pose can reach.
    pub min_position_error: Option<f64>,
}

/// A set of a cases file built for solving (used by `benches/ik.rs`): the chain as a
/// skeleton, the goal compiled into an [`IkProblem`] (single-goal sets) or into
/// task-priority tasks ([`MultiProblem`], multi-goal sets), and the cases. The goals keep
/// the library's default tolerances (1e-5 m, 1e-4 rad), what a script's solve gets: the
/// benches time the solvers as users run them, where `kinema ik-bench` gives the goals a
/// fraction of the file's criterion ([`super::GoalTolerances`]).
pub struct PreparedSet {
    /// The set's name.
    pub name: String,
    /// The chain as a Kinema skeleton.
    pub skeleton: Skeleton,
    /// The compiled problem (target of the first case; the default effector's goal, which
    /// multi-goal sets do not use).
    pub problem: IkProblem,
    /// Multi-goal sets: the tasks, pointed at the prepared case.
    pub multi: Option<MultiProblem>,
    /// The cases.
    pub cases: Vec<PreparedCase>,
    specs: Vec<CaseSpec>,
    slots: Vec<Slot>,
}

impl PreparedSet {
    /// Points the problem at `case` and resets `pose` to its `q0` (both outside the timing).
    ///
    /// # Errors
    /// As [`IkProblem::set_target`].
    pub fn prepare(&mut self, case: usize, pose: &mut Pose) -> Result<(), IkError> {
        let Some(c) = self.cases.get(case) else {
            return Ok(());
        };
        if let (Some(m), Some(spec)) = (self.multi.as_mut(), self.specs.get(case)) {
            m.point_at(spec);
        } else {
            self.problem
                .set_target(0, c.target_world, c.orientation_world)?;
        }
        *pose = Pose::rest(&self.skeleton);
        write_values(&self.slots, &c.q0, pose);
        Ok(())
    }
}

/// Reads a cases file and prepares every set that has cases.
///
/// # Errors
/// As [`CasesFile::load`], and [`CasesError::Invalid`] for a chain that cannot be built.
pub fn prepare_sets(path: &Path) -> Result<Vec<PreparedSet>, CasesError> {
    let file = CasesFile::load(path)?;
    let mut out = Vec::new();
    for set in &file.sets {
        let spec = file
            .chains
            .get(&set.chain)
            .ok_or_else(|| CasesError::Invalid(format!("unknown chain `{}`", set.chain)))?;
        let chain = BuiltChain::build(&set.chain, spec).map_err(CasesError::Invalid)?;
        let cases: Vec<PreparedCase> = set
            .cases
            .iter()
            .map(|c| {
                let t = c.single();
                PreparedCase {
                    id: c.id.clone(),
                    reachable: c.reachable,
                    target_world: DVec3::from_array(t.position),
                    orientation_world: orientation_of(set, t.orientation),
                    q0: c.q0.clone(),
                    min_position_error: c.min_position_error,
                }
            })
            .collect();
        let Some(first) = cases.first() else { continue };
        let goal = chain.goal(first.target_world, first.orientation_world);
        let problem = IkProblem::new(&chain.skeleton, &[goal])
            .map_err(|e| CasesError::Invalid(e.to_string()))?;
        let multi = if set.is_multi() {
            Some(MultiProblem::new(set, &chain).map_err(CasesError::Invalid)?)
        } else {
            None
        };
        out.push(PreparedSet {
            name: set.name.clone(),
            skeleton: chain.skeleton,
            problem,
            multi,
            cases,
            specs: set.cases.clone(),
            slots: chain.slots,
        });
    }
    Ok(out)
}
