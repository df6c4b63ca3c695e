//! The data model of an `ik-cases/1` file (docs/ik-cases.md) and its validation: a file that
//! loads names only known chains and goals, and every case has one start value per joint.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;
use thiserror::Error;

/// The format tag this module reads.
pub const FORMAT: &str = "ik-cases/1";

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

/// A serial chain: 1-DOF joints, then the effector offset.
#[derive(Debug, Clone, Deserialize)]
pub struct ChainSpec {
    /// The joints, base first.
    pub joints: Vec<JointSpec>,
    /// Translation after the last joint, in its frame.
    pub effector_offset: [f64; 3],
}

/// One 1-DOF joint of a chain.
#[derive(Debug, Clone, Deserialize)]
pub struct JointSpec {
    /// The joint's name in the file.
    pub name: String,
    /// `revolute` or `prismatic`.
    #[serde(rename = "type")]
    pub kind: String,
    /// Translation from the previous frame, applied before the joint's motion.
    pub offset: [f64; 3],
    /// Rotation axis or slide direction, in the joint's frame.
    pub axis: [f64; 3],
    /// Inclusive range `[lo, hi]` (radians or metres).
    pub limits: [f64; 2],
}

/// A named set of cases on one chain with one kind of goal.
#[derive(Debug, Clone, Deserialize)]
pub struct SetSpec {
    /// The set's name.
    pub name: String,
    /// The chain it uses (a key of [`CasesFile::chains`]).
    pub chain: String,
    /// `position` or `pose`.
    pub goal: String,
    /// The cases.
    pub cases: Vec<CaseSpec>,
}

impl SetSpec {
    /// Whether the set's goals include an orientation.
    #[must_use]
    pub fn is_pose(&self) -> bool {
        self.goal == "pose"
    }
}

/// One case.
#[derive(Debug, Clone, Deserialize)]
pub struct CaseSpec {
    /// The case id.
    pub id: String,
    /// Whether some joint vector reaches the target.
    pub reachable: bool,
    /// The target.
    pub target: TargetSpec,
    /// Start joint values, in `joints` order.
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
#[derive(Debug, Clone, Deserialize)]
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
        if file.format != FORMAT {
            return Err(bad(format!(
                "`{name}`: unsupported format `{}` (expected `{FORMAT}`)",
                file.format
            )));
        }
        for set in &file.sets {
            let chain = file.chains.get(&set.chain).ok_or_else(|| {
                bad(format!(
                    "set `{}` names the unknown chain `{}`",
                    set.name, set.chain
                ))
            })?;
            if set.goal != "position" && set.goal != "pose" {
                return Err(bad(format!(
                    "set `{}`: unknown goal `{}` (expected \"position\" or \"pose\")",
                    set.name, set.goal
                )));
            }
            for c in &set.cases {
                if c.q0.len() != chain.joints.len() {
                    return Err(bad(format!(
                        "case `{}`: q0 has {} values for {} joints",
                        c.id,
                        c.q0.len(),
                        chain.joints.len()
                    )));
                }
                if c.least_position_error
                    .is_some_and(|v| !(v.is_finite() && v >= 0.0))
                {
                    return Err(bad(format!(
                        "case `{}`: least_position_error must be a finite number >= 0",
                        c.id
                    )));
                }
                if set.is_pose() && c.target.orientation.is_none() {
                    return Err(bad(format!(
                        "case `{}`: a pose goal without an orientation",
                        c.id
                    )));
                }
            }
        }
        Ok(file)
    }

    /// The success criterion: the file's, or the documented defaults.
    #[must_use]
    pub fn criterion(&self) -> Criterion {
        self.success.unwrap_or_default()
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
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
}
