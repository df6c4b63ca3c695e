//! A chain of a cases file built as a Kinema skeleton: the root fixed at the origin, outside
//! the movable set; a revolute is a hinge, a prismatic a one-axis translational joint; the
//! effector at `effector_offset`. [`PreparedSet`] compiles a set once for benches and tests.

use std::collections::HashSet;
use std::path::Path;

use glam::{DQuat, DVec3};

use super::format::{CasesError, CasesFile, ChainSpec, SetSpec};
use crate::ik::{IkError, IkGoal, IkProblem};
use crate::math::quat_from_wxyz;
use crate::pose::Pose;
use crate::skeleton::{
    JointDef, JointId, JointKind, Limit, PointId, Skeleton, SkeletonBuilder, validate_name,
};

/// A chain of the file built as a Kinema skeleton.
pub struct BuiltChain {
    /// The skeleton (root, the file's joints, the effector `ik_bench_tip`).
    pub skeleton: Skeleton,
    /// The first file joint: goals move it and the joints after it.
    pub first: JointId,
    /// The effector.
    pub tip: PointId,
    /// Pose coordinate of each file joint, in file order.
    pub coord: Vec<usize>,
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
        let mut parent = root;
        let mut names = Vec::new();
        for (i, j) in spec.joints.iter().enumerate() {
            let axis = DVec3::from_array(j.axis);
            let kind = match j.kind.as_str() {
                "revolute" => JointKind::Hinge { axis },
                "prismatic" => JointKind::translational(&[axis]),
                other => {
                    return Err(format!(
                        "chain `{name}`, joint {i} (`{}`): unknown type `{other}` (expected \"revolute\" or \"prismatic\")",
                        j.name
                    ));
                }
            };
            let jname = unique(&j.name, format!("ik_bench_j{i}"));
            let def = JointDef::new(jname.clone(), kind, DVec3::from_array(j.offset))
                .with_limits(vec![Some(Limit::new(j.limits[0], j.limits[1]))]);
            parent = b
                .add_joint(parent, def)
                .map_err(|e| format!("chain `{name}`, joint {i} (`{}`): {e}", j.name))?;
            names.push(jname);
        }
        let tip_name = unique("ik_bench_tip", "ik_bench_tip_".into());
        b.add_effector(
            parent,
            tip_name.clone(),
            DVec3::from_array(spec.effector_offset),
        )
        .map_err(|e| format!("chain `{name}`: {e}"))?;
        let skeleton = b.build().map_err(|e| format!("chain `{name}`: {e}"))?;
        let ids: Vec<JointId> = names
            .iter()
            .map(|n| skeleton.find(n))
            .collect::<Result<_, _>>()
            .map_err(|e| e.to_string())?;
        let coord = ids
            .iter()
            .map(|&id| skeleton.joint(id).coord_range().start)
            .collect();
        let tip = skeleton.find_point(&tip_name).map_err(|e| e.to_string())?;
        Ok(Self {
            first: ids[0],
            skeleton,
            tip,
            coord,
        })
    }

    /// A pose of the chain at the file's joint values `q` (in `joints` order).
    #[must_use]
    pub fn pose_at(&self, q: &[f64]) -> Pose {
        let mut pose = Pose::rest(&self.skeleton);
        write_values(&self.coord, q, &mut pose);
        pose
    }

    /// The file's joint values of `pose` (in `joints` order).
    #[must_use]
    pub fn values_of(&self, pose: &Pose) -> Vec<f64> {
        self.coord
            .iter()
            .map(|&c| pose.coords_all().get(c).copied().unwrap_or(f64::NAN))
            .collect()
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

/// Writes the file's joint values `q` into the pose coordinates `coord` of `pose`.
fn write_values(coord: &[usize], q: &[f64], pose: &mut Pose) {
    for (&k, &v) in coord.iter().zip(q) {
        if let Some(slot) = pose.coords_all_mut().get_mut(k) {
            *slot = v;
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

/// A set of an `ik-cases/1` file built for solving (used by `benches/ik.rs`): the chain as a
/// skeleton, the goal compiled into an [`IkProblem`], and the cases.
pub struct PreparedSet {
    /// The set's name.
    pub name: String,
    /// The chain as a Kinema skeleton.
    pub skeleton: Skeleton,
    /// The compiled problem (target of the first case).
    pub problem: IkProblem,
    /// The cases.
    pub cases: Vec<PreparedCase>,
    coord: Vec<usize>,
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
        self.problem
            .set_target(0, c.target_world, c.orientation_world)?;
        *pose = Pose::rest(&self.skeleton);
        write_values(&self.coord, &c.q0, pose);
        Ok(())
    }
}

/// Reads an `ik-cases/1` file and prepares every set that has cases.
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
            .map(|c| PreparedCase {
                id: c.id.clone(),
                reachable: c.reachable,
                target_world: DVec3::from_array(c.target.position),
                orientation_world: orientation_of(set, c.target.orientation),
                q0: c.q0.clone(),
                min_position_error: c.min_position_error,
            })
            .collect();
        let Some(first) = cases.first() else { continue };
        let goal = chain.goal(first.target_world, first.orientation_world);
        let problem = IkProblem::new(&chain.skeleton, &[goal])
            .map_err(|e| CasesError::Invalid(e.to_string()))?;
        out.push(PreparedSet {
            name: set.name.clone(),
            skeleton: chain.skeleton,
            problem,
            cases,
            coord: chain.coord,
        });
    }
    Ok(out)
}
