//! The data model of an `ik-cases/1` or `ik-cases/2` file (docs/ik-cases.md) and its
//! validation: a file that loads names only known chains, joints, effectors and goals, and
//! every case has one start value per degree of freedom.
//!
//! `ik-cases/2` adds, all optional so that every `ik-cases/1` file reads as before: free
//! (ball) joints with swing-cone and twist limits, trees (`parent`), named effectors,
//! segment masses, sets with several goals (with priorities) and a balance goal.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;
use thiserror::Error;

/// The first format tag this module reads.
pub const FORMAT: &str = "ik-cases/1";
/// The extended format tag (free joints, trees, several goals, balance).
pub const FORMAT_2: &str = "ik-cases/2";

/// Why a cases file cannot be used.
#[derive(Debug, Error)]
pub enum CasesError {
    /// The file cannot be read (missing, too large, not UTF-8): a usage or I/O error.
    #[error("cannot read `{path}`: {source}")]
    Read {
        /// The file, as given.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file was read but is not a valid `ik-cases/1` file: an input error.
    #[error("{0}")]
    Invalid(String),
}

/// A whole cases file.
#[derive(Debug, Clone, Deserialize)]
pub struct CasesFile {
    /// Always [`FORMAT`] once loaded.
    pub format: String,
    /// The chains, by name.
    pub chains: BTreeMap<String, ChainSpec>,
    /// The sets, in file order.
    pub sets: Vec<SetSpec>,
    /// The success criterion (the documented defaults when absent).
    #[serde(default)]
    pub success: Option<Criterion>,
}

/// The success criterion of docs/ik-cases.md.
#[derive(Debug, Clone, Copy, Deserialize)]
pub struct Criterion {
    /// Largest position error of a success (metres or chain units).
    pub position_tolerance: f64,
    /// Largest orientation error of a success (radians).
    pub orientation_tolerance: f64,
    /// Iteration budget per case.
    pub max_iterations: usize,
    /// How far outside a limit a joint value may be (radians or metres).
    pub limit_slack: f64,
}

impl Default for Criterion {
    fn default() -> Self {
        Self {
            position_tolerance: 1e-4,
            orientation_tolerance: 1e-3,
            max_iterations: 200,
            limit_slack: 1e-9,
        }
    }
}

/// A chain: joints (a serial list, or a tree through `parent`), the default effector's
/// offset and further named effectors.
#[derive(Debug, Clone, Deserialize)]
pub struct ChainSpec {
    /// The joints, base first; a joint's parent comes before it.
    pub joints: Vec<JointSpec>,
    /// Translation after the last joint, in its frame: the default effector (origin of the
    /// last joint when absent).
    #[serde(default)]
    pub effector_offset: [f64; 3],
    /// Further effectors by name (`ik-cases/2`), for the goals of multi-goal sets.
    #[serde(default)]
    pub effectors: BTreeMap<String, EffectorSpec>,
}

/// A named effector: a point fixed to a joint.
#[derive(Debug, Clone, Deserialize)]
pub struct EffectorSpec {
    /// The joint it is fixed to (a `name` of the chain's joints).
    pub joint: String,
    /// Its position in that joint's frame (after the joint's motion).
    pub offset: [f64; 3],
}

/// `[-inf, inf]`: no limit (free joints have none of this kind).
fn unlimited() -> [f64; 2] {
    [f64::NEG_INFINITY, f64::INFINITY]
}

/// One joint of a chain: 1 DOF (`revolute`, `prismatic`) or 3 (`free`).
#[derive(Debug, Clone, Deserialize)]
pub struct JointSpec {
    /// The joint's name in the file.
    pub name: String,
    /// `revolute`, `prismatic` or `free` (`ik-cases/2`).
    #[serde(rename = "type")]
    pub kind: String,
    /// The joint this one hangs from (`ik-cases/2`): a name of an earlier joint; absent: the
    /// previous joint of the list (the chain's base for the first).
    #[serde(default)]
    pub parent: Option<String>,
    /// Translation from the parent's frame, applied before the joint's motion.
    pub offset: [f64; 3],
    /// Rotation axis or slide direction, in the joint's frame (unused by free joints).
    #[serde(default)]
    pub axis: [f64; 3],
    /// Inclusive range `[lo, hi]` (radians or metres); required for revolute and prismatic
    /// joints, unused by free ones.
    #[serde(default = "unlimited")]
    pub limits: [f64; 2],
    /// Free joints: the swing cone's half-angle `[a]`, or its two half-angles `[about x,
    /// about z]` (radians, in `[0, π]`), about the rest direction, the joint's local +Y.
    #[serde(default)]
    pub swing: Option<Vec<f64>>,
    /// Free joints: the twist range `[lo, hi]` about the joint's local +Y (radians).
    #[serde(default)]
    pub twist: Option<[f64; 2]>,
    /// The mass of the segment this joint moves (kg, > 0), for balance goals.
    #[serde(default)]
    pub mass: Option<f64>,
    /// The centre of that mass in the joint's frame (metres); absent: the segment's
    /// midpoint, half the mean offset of the joint's children and effectors.
    #[serde(default)]
    pub com: Option<[f64; 3]>,
}

impl JointSpec {
    /// Number of values the joint takes in `q`: 3 for a free joint (a rotation vector), 1
    /// otherwise.
    #[must_use]
    pub fn dof(&self) -> usize {
        if self.is_free() { 3 } else { 1 }
    }

    /// Whether the joint is a free (ball) joint.
    #[must_use]
    pub fn is_free(&self) -> bool {
        self.kind == "free"
    }

    /// The swing half-angles `(about x, about z)` of a free joint, when it has a cone.
    #[must_use]
    pub fn cone(&self) -> Option<(f64, f64)> {
        match self.swing.as_deref()? {
            [a] => Some((*a, *a)),
            [a, b] => Some((*a, *b)),
            _ => None,
        }
    }
}

impl ChainSpec {
    /// Number of values of `q`: the joints' DOF summed.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.joints.iter().map(JointSpec::dof).sum()
    }

    /// The index of each joint's parent (`None`: the base), by the `parent` rule.
    ///
    /// # Errors
    /// A message when a `parent` names no earlier joint.
    pub fn parents(&self) -> Result<Vec<Option<usize>>, String> {
        let mut out = Vec::with_capacity(self.joints.len());
        for (i, j) in self.joints.iter().enumerate() {
            out.push(match &j.parent {
                None => i.checked_sub(1),
                Some(name) => Some(
                    self.joints[..i]
                        .iter()
                        .position(|p| &p.name == name)
                        .ok_or_else(|| {
                            format!(
                                "joint `{}`: parent `{name}` is not an earlier joint",
                                j.name
                            )
                        })?,
                ),
            });
        }
        Ok(out)
    }

    /// Whether every joint is a 1-DOF joint of a serial chain (the `ik-cases/1` model).
    #[must_use]
    pub fn is_serial(&self) -> bool {
        self.joints.iter().all(|j| !j.is_free())
            && self.parents().is_ok_and(|p| {
                p.iter()
                    .enumerate()
                    .all(|(i, &par)| par == i.checked_sub(1))
            })
    }
}

/// A named set of cases on one chain: one goal on the default effector (`goal`), or several
/// (`goals`, `ik-cases/2`) and an optional balance goal.
#[derive(Debug, Clone, Deserialize)]
pub struct SetSpec {
    /// The set's name.
    pub name: String,
    /// The chain it uses (a key of [`CasesFile::chains`]).
    pub chain: String,
    /// `position` or `pose` (one goal on the default effector), or `multi` (`goals`).
    pub goal: String,
    /// Multi-goal sets: the goals, in the order of each case's `targets`.
    #[serde(default)]
    pub goals: Vec<GoalSpec>,
    /// Multi-goal sets, optional: the centre of mass kept over the support polygon.
    #[serde(default)]
    pub balance: Option<BalanceSpec>,
    /// The cases.
    pub cases: Vec<CaseSpec>,
}

/// One goal of a multi-goal set.
#[derive(Debug, Clone, Deserialize)]
pub struct GoalSpec {
    /// The effector (a key of the chain's `effectors`).
    pub effector: String,
    /// `position` or `pose`.
    pub kind: String,
    /// Priority level: 0 first; a larger level acts only in the null space of the smaller.
    #[serde(default)]
    pub priority: u32,
}

impl GoalSpec {
    /// Whether the goal includes an orientation.
    #[must_use]
    pub fn is_pose(&self) -> bool {
        self.kind == "pose"
    }
}

/// A balance goal: the ground projection (x, z with +Y up) of the centre of mass of the
/// chain's `mass`es inside the convex hull of the support effectors' projections.
#[derive(Debug, Clone, Deserialize)]
pub struct BalanceSpec {
    /// The support effectors (keys of the chain's `effectors`).
    pub support: Vec<String>,
    /// Priority level (as a goal's).
    #[serde(default)]
    pub priority: u32,
}

impl SetSpec {
    /// Whether the set's single goal includes an orientation.
    #[must_use]
    pub fn is_pose(&self) -> bool {
        self.goal == "pose"
    }

    /// Whether the set has several goals (`goal: "multi"`).
    #[must_use]
    pub fn is_multi(&self) -> bool {
        self.goal == "multi"
    }
}

/// One case.
#[derive(Debug, Clone, Deserialize)]
pub struct CaseSpec {
    /// The case id.
    pub id: String,
    /// Whether some joint vector reaches the target.
    pub reachable: bool,
    /// The target (single-goal sets).
    #[serde(default)]
    pub target: Option<TargetSpec>,
    /// One target per goal of a multi-goal set, in the order of its `goals`.
    #[serde(default)]
    pub targets: Vec<TargetSpec>,
    /// Start joint values, in `joints` order (three for a free joint: its rotation vector).
    pub q0: Vec<f64>,
    /// Unreachable cases: a lower bound of the position error any joint vector can reach.
    #[serde(default)]
    pub min_position_error: Option<f64>,
    /// Unreachable cases, optional: the least position error any joint vector inside the
    /// limits reaches (`kinema ik-bench` searches for it when absent, see [`super::least`]).
    #[serde(default)]
    pub least_position_error: Option<f64>,
}

/// A case's target.
#[derive(Debug, Clone, Default, Deserialize)]
pub struct TargetSpec {
    /// Effector position, in the chain's base frame.
    pub position: [f64; 3],
    /// Pose goals: effector orientation as a unit quaternion `[w, x, y, z]`.
    #[serde(default)]
    pub orientation: Option<[f64; 4]>,
}

impl CasesFile {
    /// Reads and validates the file at `path`.
    ///
    /// # Errors
    /// [`CasesError::Read`] when it cannot be read, [`CasesError::Invalid`] when it is not
    /// a valid `ik-cases/1` file (see [`CasesFile::parse`]).
    pub fn load(path: &Path) -> Result<Self, CasesError> {
        let text = crate::files::read_bytes(path, crate::files::MAX_DATA_BYTES)
            .and_then(crate::files::utf8)
            .map_err(|source| CasesError::Read {
                path: path.display().to_string(),
                source,
            })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parses and validates `text`; `name` names the file in messages.
    ///
    /// # Errors
    /// [`CasesError::Invalid`]: not JSON of this shape, another format, a set naming an
    /// unknown chain or goal, a case whose `q0` does not match its chain, a negative or
    /// non-finite `least_position_error`, a pose case without an orientation.
    pub fn parse(text: &str, name: &str) -> Result<Self, CasesError> {
        let bad = CasesError::Invalid;
        let file: CasesFile = serde_json::from_str(text)
            .map_err(|e| bad(format!("`{name}` is not a valid ik-cases file: {e}")))?;
        if file.format != FORMAT && file.format != FORMAT_2 {
            return Err(bad(format!(
                "`{name}`: unsupported format `{}` (expected `{FORMAT}` or `{FORMAT_2}`)",
                file.format
            )));
        }
        check_criterion(&file.criterion()).map_err(bad)?;
        for (cname, chain) in &file.chains {
            check_chain(cname, chain).map_err(bad)?;
        }
        for set in &file.sets {
            let chain = file.chains.get(&set.chain).ok_or_else(|| {
                bad(format!(
                    "set `{}` names the unknown chain `{}`",
                    set.name, set.chain
                ))
            })?;
            check_set(set, chain).map_err(bad)?;
        }
        Ok(file)
    }

    /// The success criterion: the file's, or the documented defaults.
    #[must_use]
    pub fn criterion(&self) -> Criterion {
        self.success.unwrap_or_default()
    }
}

/// Most degrees of freedom of one chain. The least-error search of an unreachable case
/// (`least.rs`) costs about 22 000 forward passes of the whole chain, so a file with a
/// million joints would run for hours: it is refused with this bound instead. A humanoid
/// has about 50, the tentacle of `ik_cases.json` 40.
pub const MAX_DOF: usize = 1024;

/// Largest magnitude of a length (offsets, slide limits, targets, start values) or an angle
/// limit: far beyond any chain (a million km), and small enough that squared errors and the
/// sums of reach stay finite, so that no answer or ratio becomes NaN or infinite.
pub const MAX_MAGNITUDE: f64 = 1e9;

/// How far a unit vector's length (a joint axis, a target quaternion) may be from 1: the
/// rounding of 6 printed digits; a longer or shorter vector is not what the file's FK means
/// (Rodrigues' formula needs a unit axis).
pub const UNIT_SLACK: f64 = 1e-6;

/// The success criterion must make sense: tolerances finite and > 0, the limit slack finite
/// and >= 0, an iteration budget of 1 to [`MAX_ITERATIONS`](crate::ik::params::MAX_ITERATIONS).
fn check_criterion(c: &Criterion) -> Result<(), String> {
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if !(positive(c.position_tolerance) && positive(c.orientation_tolerance)) {
        return Err("`success`: the tolerances must be finite numbers > 0".into());
    }
    if !(c.limit_slack.is_finite() && c.limit_slack >= 0.0) {
        return Err("`success`: `limit_slack` must be a finite number >= 0".into());
    }
    let most = crate::ik::params::MAX_ITERATIONS;
    if !(1..=most).contains(&c.max_iterations) {
        return Err(format!(
            "`success`: `max_iterations` must be 1 to {most} (it is {})",
            c.max_iterations
        ));
    }
    Ok(())
}

/// Whether every value of `v` is at most [`MAX_MAGNITUDE`] in size.
fn bounded(v: &[f64]) -> bool {
    v.iter().all(|x| x.abs() <= MAX_MAGNITUDE)
}

/// Whether `v` is a unit vector within [`UNIT_SLACK`].
fn unit(v: &[f64]) -> bool {
    let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    (n - 1.0).abs() <= UNIT_SLACK
}

/// The checks of one chain: at most [`MAX_DOF`] degrees of freedom, unique joint names, known
/// joint types, unit axes and finite limits where they are needed, lengths within
/// [`MAX_MAGNITUDE`], cones and twists in range, parents and effectors that name joints,
/// masses > 0.
// Long: one check after the other over the chain's joints and effectors, each with its
// message.
fn check_chain(name: &str, chain: &ChainSpec) -> Result<(), String> {
    if chain.dof() > MAX_DOF {
        return Err(format!(
            "chain `{name}` has {} degrees of freedom; at most {MAX_DOF} are supported",
            chain.dof()
        ));
    }
    chain
        .parents()
        .map_err(|e| format!("chain `{name}`: {e}"))?;
    let mut seen = std::collections::HashSet::new();
    if !bounded(&chain.effector_offset) {
        return Err(format!(
            "chain `{name}`: `effector_offset` is larger than {MAX_MAGNITUDE:e}"
        ));
    }
    for j in &chain.joints {
        let at = || format!("chain `{name}`, joint `{}`", j.name);
        if !seen.insert(j.name.as_str()) {
            return Err(format!(
                "{}: the name is used twice (parents and effectors name joints)",
                at()
            ));
        }
        match j.kind.as_str() {
            "revolute" | "prismatic" if !(j.limits[0].is_finite() && j.limits[1].is_finite()) => {
                return Err(format!(
                    "{}: a {} joint needs finite `limits`",
                    at(),
                    j.kind
                ));
            }
            "revolute" | "prismatic" if !unit(&j.axis) => {
                return Err(format!(
                    "{}: `axis` {:?} is not a unit vector (docs/ik-cases.md: the FK's Rodrigues \
                     formula needs one); divide it by its length",
                    at(),
                    j.axis
                ));
            }
            "free" => {
                if j.swing.is_some() && j.cone().is_none() {
                    return Err(format!("{}: `swing` has one or two half-angles", at()));
                }
                let half = |v: f64| (0.0..=std::f64::consts::PI).contains(&v);
                if j.cone().is_some_and(|(a, b)| !(half(a) && half(b))) {
                    return Err(format!("{}: swing half-angles must be in [0, pi]", at()));
                }
                if let Some([lo, hi]) = j.twist
                    && !(lo.is_finite() && hi.is_finite() && lo <= hi)
                {
                    return Err(format!("{}: `twist` must be [lo, hi] with lo <= hi", at()));
                }
            }
            // The builder names the unknown type with what it expects.
            _ => {}
        }
        let limited = matches!(j.kind.as_str(), "revolute" | "prismatic");
        if !(bounded(&j.offset) && (!limited || bounded(&j.limits))) {
            return Err(format!(
                "{}: `offset` and `limits` must be at most {MAX_MAGNITUDE:e} in size",
                at()
            ));
        }
        if j.mass.is_some_and(|m| !(m.is_finite() && m > 0.0)) {
            return Err(format!("{}: `mass` must be a positive number of kg", at()));
        }
        if j.com.is_some_and(|c| c.iter().any(|v| !v.is_finite())) {
            return Err(format!("{}: `com` must be finite", at()));
        }
    }
    for (e, spec) in &chain.effectors {
        if !chain.joints.iter().any(|j| j.name == spec.joint) {
            return Err(format!(
                "chain `{name}`, effector `{e}`: unknown joint `{}`",
                spec.joint
            ));
        }
    }
    Ok(())
}

/// The checks of one set against its chain: the goal kinds, effectors that exist, one
/// target per goal and one start value per DOF in every case.
fn check_set(set: &SetSpec, chain: &ChainSpec) -> Result<(), String> {
    let multi = set.is_multi();
    if !multi && set.goal != "position" && set.goal != "pose" {
        return Err(format!(
            "set `{}`: unknown goal `{}` (expected \"position\", \"pose\" or \"multi\")",
            set.name, set.goal
        ));
    }
    if multi && set.goals.is_empty() {
        return Err(format!(
            "set `{}`: a multi-goal set needs `goals`",
            set.name
        ));
    }
    if !multi && (!set.goals.is_empty() || set.balance.is_some()) {
        return Err(format!(
            "set `{}`: `goals` and `balance` need `\"goal\": \"multi\"`",
            set.name
        ));
    }
    check_goals(set, chain)?;
    let dof = chain.dof();
    for c in &set.cases {
        check_case(c, set, dof)?;
    }
    Ok(())
}

/// The goals of a multi-goal set (each a position or a pose of an effector of the chain)
/// and its balance (support effectors of the chain, and a chain with masses).
fn check_goals(set: &SetSpec, chain: &ChainSpec) -> Result<(), String> {
    let known = |e: &str| chain.effectors.contains_key(e);
    for g in &set.goals {
        if g.kind != "position" && g.kind != "pose" {
            return Err(format!(
                "set `{}`: goal kind `{}` (expected \"position\" or \"pose\")",
                set.name, g.kind
            ));
        }
        if !known(&g.effector) {
            return Err(format!(
                "set `{}`: unknown effector `{}`",
                set.name, g.effector
            ));
        }
    }
    if let Some(b) = &set.balance {
        if b.support.is_empty() {
            return Err(format!(
                "set `{}`: balance needs support effectors",
                set.name
            ));
        }
        if let Some(e) = b.support.iter().find(|e| !known(e)) {
            return Err(format!(
                "set `{}`: unknown support effector `{e}`",
                set.name
            ));
        }
        if !chain.joints.iter().any(|j| j.mass.is_some()) {
            return Err(format!(
                "set `{}`: balance needs a chain with masses",
                set.name
            ));
        }
    }
    Ok(())
}

/// One case of `set`: a start value per DOF (`dof` of them), a valid least error, and a
/// target per goal (with an orientation for a pose goal).
fn check_case(c: &CaseSpec, set: &SetSpec, dof: usize) -> Result<(), String> {
    let multi = set.is_multi();
    if c.q0.len() != dof {
        return Err(format!(
            "case `{}`: q0 has {} values for {dof} degrees of freedom",
            c.id,
            c.q0.len(),
        ));
    }
    if !bounded(&c.q0) {
        return Err(format!(
            "case `{}`: q0 has a value larger than {MAX_MAGNITUDE:e}",
            c.id
        ));
    }
    if c.min_position_error
        .is_some_and(|v| !(v.is_finite() && v >= 0.0))
    {
        return Err(format!(
            "case `{}`: min_position_error must be a finite number >= 0",
            c.id
        ));
    }
    for t in c.target.iter().chain(&c.targets) {
        check_target(&c.id, t)?;
    }
    if c.least_position_error
        .is_some_and(|v| !(v.is_finite() && v >= 0.0))
    {
        return Err(format!(
            "case `{}`: least_position_error must be a finite number >= 0",
            c.id
        ));
    }
    if multi {
        if c.targets.len() != set.goals.len() {
            return Err(format!(
                "case `{}`: {} targets for {} goals",
                c.id,
                c.targets.len(),
                set.goals.len()
            ));
        }
        for (t, g) in c.targets.iter().zip(&set.goals) {
            if g.is_pose() && t.orientation.is_none() {
                return Err(format!(
                    "case `{}`: a pose goal without an orientation",
                    c.id
                ));
            }
        }
    } else {
        let Some(t) = &c.target else {
            return Err(format!("case `{}`: no `target`", c.id));
        };
        if set.is_pose() && t.orientation.is_none() {
            return Err(format!(
                "case `{}`: a pose goal without an orientation",
                c.id
            ));
        }
    }
    Ok(())
}

/// A target of case `id`: a position within [`MAX_MAGNITUDE`], a unit orientation
/// quaternion.
fn check_target(id: &str, t: &TargetSpec) -> Result<(), String> {
    if !bounded(&t.position) {
        return Err(format!(
            "case `{id}`: the target position is larger than {MAX_MAGNITUDE:e}"
        ));
    }
    if let Some(o) = t.orientation
        && !unit(&o)
    {
        return Err(format!(
            "case `{id}`: the target orientation {o:?} is not a unit quaternion [w, x, y, z]"
        ));
    }
    Ok(())
}

impl CaseSpec {
    /// The target of a single-goal case (the first target of a multi-goal one; the origin
    /// when there is none, which [`CasesFile::parse`] refuses).
    #[must_use]
    pub fn single(&self) -> TargetSpec {
        self.target
            .clone()
            .or_else(|| self.targets.first().cloned())
            .unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn malformed_files_are_invalid_and_missing_ones_unreadable() {
        for text in [
            "{",
            r#"{"format": "other", "chains": {}, "sets": []}"#,
            r#"{"format": "ik-cases/1", "chains": {}, "sets": [{"name": "s", "chain": "x", "goal": "position", "cases": []}]}"#,
            r#"{"format": "ik-cases/1", "chains": {"c": {"joints": [], "effector_offset": [0,0,0]}}, "sets": [{"name": "s", "chain": "c", "goal": "aim", "cases": []}]}"#,
            r#"{"format": "ik-cases/1", "chains": {"c": {"joints": [], "effector_offset": [0,0,0]}}, "sets": [{"name": "s", "chain": "c", "goal": "position", "cases": [{"id": "a", "reachable": true, "target": {"position": [0,0,0]}, "q0": [1]}]}]}"#,
        ] {
            assert!(
                matches!(CasesFile::parse(text, "f"), Err(CasesError::Invalid(_))),
                "{text}"
            );
        }
        let dir = tempfile::tempdir().unwrap();
        assert!(matches!(
            CasesFile::load(&dir.path().join("missing.json")),
            Err(CasesError::Read { .. })
        ));
    }

    /// A valid one-joint file that the next test breaks in one place at a time.
    const ONE: &str = r#"{"format": "ik-cases/1",
      "success": {"position_tolerance": 1e-4, "orientation_tolerance": 1e-3, "max_iterations": 200, "limit_slack": 1e-9},
      "chains": {"c": {"joints": [
        {"name": "a", "type": "revolute", "offset": [0, 0, 0], "axis": [0.6, 0, 0.8], "limits": [-1, 1]},
        {"name": "b", "type": "prismatic", "offset": [1, 0, 0], "axis": [0, 1, 0], "limits": [0, 1]}],
        "effector_offset": [1, 0, 0]}},
      "sets": [{"name": "s", "chain": "c", "goal": "pose", "cases": [
        {"id": "u", "reachable": false, "target": {"position": [9, 0, 0], "orientation": [1, 0, 0, 0]},
         "q0": [0, 0.5], "min_position_error": 6.0}]}]}"#;

    #[test]
    fn numbers_the_fk_cannot_use_are_refused_with_what_is_wrong() {
        CasesFile::parse(ONE, "f").unwrap();
        // `from => to => what the message says`, one change of ONE a line.
        let table = r#"
[0.6, 0, 0.8] => [0, 0, 5] => not a unit vector
[0.6, 0, 0.8] => [0, 0, 0] => not a unit vector
[1, 0, 0, 0] => [2, 0, 0, 0] => not a unit quaternion
[1, 0, 0, 0] => [0, 0, 0, 0] => not a unit quaternion
"offset": [1, 0, 0] => "offset": [1e308, 1e308, 0] => at most 1e9
"limits": [0, 1] => "limits": [-1e300, 1e300] => at most 1e9
"effector_offset": [1, 0, 0] => "effector_offset": [1e10, 0, 0] => effector_offset
[9, 0, 0] => [1e300, 0, 0] => target position
"q0": [0, 0.5] => "q0": [1e300, 0.5] => q0
"min_position_error": 6.0 => "min_position_error": -1 => min_position_error
"position_tolerance": 1e-4 => "position_tolerance": -1 => tolerances
"orientation_tolerance": 1e-3 => "orientation_tolerance": 0 => tolerances
"limit_slack": 1e-9 => "limit_slack": -1 => limit_slack
"max_iterations": 200 => "max_iterations": 0 => max_iterations
"max_iterations": 200 => "max_iterations": 1000000000000000 => max_iterations
"name": "b" => "name": "a" => used twice
"#;
        for row in table.lines().filter(|l| !l.is_empty()) {
            let [from, to, says]: [&str; 3] =
                row.split(" => ").collect::<Vec<_>>().try_into().unwrap();
            let text = ONE.replace(from, to);
            assert_ne!(text, ONE, "{from}");
            match CasesFile::parse(&text, "f") {
                Err(CasesError::Invalid(m)) => assert!(m.contains(says), "{to}: {m}"),
                other => panic!("{to}: {other:?}"),
            }
        }
    }

    #[test]
    fn a_chain_of_more_than_max_dof_is_refused_before_anything_is_built() {
        let joint = r#"{"name": "j", "type": "revolute", "offset": [0.1, 0, 0], "axis": [0, 0, 1], "limits": [-1, 1]}"#;
        let chain = |n: usize| {
            let joints: Vec<String> = (0..n)
                .map(|i| joint.replace("\"j\"", &format!("\"j{i}\"")))
                .collect();
            format!(
                r#"{{"format": "ik-cases/1", "chains": {{"c": {{"joints": [{}]}}}}, "sets": []}}"#,
                joints.join(",")
            )
        };
        CasesFile::parse(&chain(MAX_DOF), "f").unwrap();
        match CasesFile::parse(&chain(MAX_DOF + 1), "f") {
            Err(CasesError::Invalid(m)) => assert!(m.contains("at most 1024"), "{m}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn the_criterion_defaults_to_the_documented_numbers() {
        let f =
            CasesFile::parse(r#"{"format": "ik-cases/1", "chains": {}, "sets": []}"#, "f").unwrap();
        let c = f.criterion();
        assert_eq!(
            (
                c.position_tolerance,
                c.orientation_tolerance,
                c.max_iterations
            ),
            (1e-4, 1e-3, 200)
        );
    }

    #[test]
    fn version_2_checks_free_joints_parents_goals_and_targets() {
        let ok = r#"{"format": "ik-cases/2", "chains": {"c": {"joints": [
            {"name": "a", "type": "free", "offset": [0,0,0], "swing": [1.0], "twist": [-1, 1], "mass": 2},
            {"name": "b", "type": "revolute", "parent": "a", "offset": [0,1,0], "axis": [1,0,0], "limits": [-1, 1]}],
            "effectors": {"e": {"joint": "b", "offset": [0,1,0]}}}},
          "sets": [{"name": "s", "chain": "c", "goal": "multi",
            "goals": [{"effector": "e", "kind": "pose", "priority": 1}],
            "balance": {"support": ["e"]},
            "cases": [{"id": "x", "reachable": true, "q0": [0,0,0,0],
              "targets": [{"position": [0,2,0], "orientation": [1,0,0,0]}]}]}]}"#;
        let f = CasesFile::parse(ok, "f").unwrap();
        assert_eq!(f.chains["c"].dof(), 4);
        assert!(!f.chains["c"].is_serial());
        assert_eq!(f.sets[0].goals[0].priority, 1);
        for (from, to) in [
            ("\"q0\": [0,0,0,0]", "\"q0\": [0]"),
            ("\"parent\": \"a\"", "\"parent\": \"zz\""),
            ("\"swing\": [1.0]", "\"swing\": [4.0]"),
            ("\"twist\": [-1, 1]", "\"twist\": [1, -1]"),
            ("\"mass\": 2", "\"mass\": -2"),
            ("\"effector\": \"e\"", "\"effector\": \"nope\""),
            ("\"support\": [\"e\"]", "\"support\": []"),
            (", \"orientation\": [1,0,0,0]", ""),
            ("\"goal\": \"multi\"", "\"goal\": \"position\""),
            ("\"limits\": [-1, 1]", "\"limits\": null"),
        ] {
            let text = ok.replace(from, to);
            assert_ne!(text, ok, "{from}");
            assert!(
                matches!(CasesFile::parse(&text, "f"), Err(CasesError::Invalid(_))),
                "{to}"
            );
        }
    }
}
