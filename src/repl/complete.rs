//! Tab completion: commands after `:`, joint/effector/pose/animation names where a command
//! expects one, IK method names after `using`, file paths after `:load`, `:save`, `:show`
//! and `:export`, and keywords plus every name in scope in language statements.

use std::path::Path;

use super::commands::COMMANDS;
use super::state::ReplState;

/// IK methods offered after `using`: the names of the one table of methods.
fn ik_methods() -> Vec<String> {
    crate::ik::params::METHODS
        .iter()
        .map(|m| m.name.to_string())
        .collect()
}

/// Names in scope in the session, by kind.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ScopeNames {
    /// Joints of the current skeleton.
    pub joints: Vec<String>,
    /// Effectors of the current skeleton.
    pub effectors: Vec<String>,
    /// Joints and effectors of every other skeleton.
    pub other_points: Vec<String>,
    /// Skeleton names.
    pub skeletons: Vec<String>,
    /// Pose names.
    pub poses: Vec<String>,
    /// Animation names (the script's and the takes').
    pub animations: Vec<String>,
}

impl ScopeNames {
    /// Whether `name` is any known name (for highlighting).
    #[must_use]
    pub fn contains(&self, name: &str) -> bool {
        [
            &self.joints,
            &self.effectors,
            &self.other_points,
            &self.skeletons,
            &self.poses,
            &self.animations,
        ]
        .iter()
        .any(|v| v.iter().any(|n| n == name))
    }
}

fn word_start(line: &str, pos: usize) -> usize {
    line[..pos]
        .char_indices()
        .rev()
        .find(|&(_, c)| {
            !(c.is_ascii_alphanumeric() || c == '_' || c == ':' || c == '-' || c == '.')
        })
        .map_or(0, |(i, c)| i + c.len_utf8())
}

fn matching(prefix: &str, candidates: impl IntoIterator<Item = String>) -> Vec<String> {
    let mut out: Vec<String> = candidates
        .into_iter()
        .filter(|c| c.starts_with(prefix))
        .collect();
    out.sort();
    out.dedup();
    out
}

/// Completes a path: entries of the typed directory that start with the typed file name;
/// directories get a trailing `/`. Hidden files only when the prefix starts with `.`.
#[must_use]
pub fn complete_path(typed: &str) -> Vec<String> {
    let (dir, prefix) = match typed.rfind('/') {
        Some(i) => (&typed[..=i], &typed[i + 1..]),
        None => ("", typed),
    };
    let read_from = if dir.is_empty() {
        Path::new(".")
    } else {
        Path::new(dir)
    };
    let Ok(entries) = std::fs::read_dir(read_from) else {
        return Vec::new();
    };
    let mut out: Vec<String> = entries
        .filter_map(Result::ok)
        .filter_map(|e| {
            let name = e.file_name().to_str()?.to_string();
            if !name.starts_with(prefix) || (name.starts_with('.') && !prefix.starts_with('.')) {
                return None;
            }
            let slash = if e.file_type().ok()?.is_dir() {
                "/"
            } else {
                ""
            };
            Some(format!("{dir}{name}{slash}"))
        })
        .collect();
    out.sort();
    out
}

impl ReplState {
    /// The names in scope: the current skeleton's joints and effectors, other skeletons'
    /// points, skeletons, poses and animations.
    #[must_use]
    pub fn scope_names(&self) -> ScopeNames {
        let m = &self.doc.model;
        let current = self.doc.current().map(|(i, _, _)| i);
        let mut names = ScopeNames::default();
        for (i, s) in m.skeletons.iter().enumerate() {
            names.skeletons.push(s.name().to_string());
            let is_current = current.is_some_and(|c| c.0 == i);
            let joints = s.joints().iter().map(|j| j.name().to_string());
            let effectors = s.effectors().iter().map(|e| e.name().to_string());
            if is_current {
                names.joints.extend(joints);
                names.effectors.extend(effectors);
            } else {
                names.other_points.extend(joints.chain(effectors));
            }
        }
        names.poses = m.poses.iter().map(|p| p.name.clone()).collect();
        names.animations = m.animations.iter().map(|a| a.name.clone()).collect();
        for t in &self.doc.takes {
            if !names.animations.contains(&t.name) {
                names.animations.push(t.name.clone());
            }
        }
        names
    }

    /// Completions for `line` with the cursor at byte `pos`: the byte where the replaced
    /// word starts and the candidates, sorted.
    #[must_use]
    pub fn complete(&self, line: &str, pos: usize) -> (usize, Vec<String>) {
        let pos = (0..=pos.min(line.len()))
            .rev()
            .find(|&p| line.is_char_boundary(p))
            .unwrap_or(0);
        let head = &line[..pos];
        let trimmed = head.trim_start();
        let command = trimmed
            .starts_with(':')
            .then(|| trimmed.split_whitespace().next().unwrap_or(""));
        // The command word itself.
        if let Some(cmd) = command
            && !trimmed.contains(char::is_whitespace)
        {
            let start = head.len() - trimmed.len();
            return (
                start,
                matching(cmd, COMMANDS.iter().map(|c| c.name.to_string())),
            );
        }
        if let Some(cmd) = command
            && matches!(cmd, ":load" | ":save" | ":show" | ":export")
        {
            let arg_start = head.len() - trimmed.len() + cmd.len();
            let rest = &head[arg_start..];
            let start = arg_start + (rest.len() - rest.trim_start().len());
            return (start, complete_path(&head[start..]));
        }
        let start = word_start(line, pos);
        let prefix = &line[start..pos];
        let names = self.scope_names();
        let previous = head[..start].split_whitespace().last().unwrap_or("");
        let candidates = candidates(&names, command, previous);
        (start, matching(prefix, candidates))
    }

    /// A hint shown after the cursor: the rest of a command's syntax (`:ik` shows
    /// ` EFFECTOR -> (x, y, z) [using METHOD]`), or `None`.
    #[must_use]
    pub fn hint(&self, line: &str, pos: usize) -> Option<String> {
        if pos != line.len() {
            return None;
        }
        let t = line.trim_start();
        let word = t.split_whitespace().next()?;
        let info = COMMANDS.iter().find(|c| c.name == word)?;
        if info.args.is_empty() {
            return None;
        }
        if t == word {
            Some(format!(" {}", info.args))
        } else if t == format!("{word} ") {
            Some(info.args.to_string())
        } else {
            None
        }
    }
}

/// The names that may follow `previous` in a line of `command` (`None` for a language
/// statement).
fn candidates(names: &ScopeNames, command: Option<&str>, previous: &str) -> Vec<String> {
    match command {
        Some(":set") => names.joints.clone(),
        Some(":fk") => names
            .joints
            .iter()
            .chain(&names.effectors)
            .cloned()
            .collect(),
        Some(":ik" | ":compare") if previous == "using" => ik_methods(),
        Some(":ik" | ":compare") => names
            .effectors
            .iter()
            .chain(&names.joints)
            .cloned()
            .chain(["using".to_string()])
            .collect(),
        Some(":pose") => names
            .poses
            .iter()
            .cloned()
            .chain(["rest".to_string()])
            .collect(),
        Some(":anim") => names.animations.clone(),
        Some(":com") => names
            .effectors
            .iter()
            .chain(&names.joints)
            .cloned()
            .collect(),
        // `:balance over POINT, .. [OPTION ..] during ..`: the points, and the words and
        // options (the table's, as the language takes them) after them.
        Some(":balance") => names
            .effectors
            .iter()
            .chain(&names.joints)
            .cloned()
            .chain(["over", "during", "clear"].map(str::to_string))
            .chain(
                crate::anim::BALANCE_OPTIONS
                    .iter()
                    .filter(|o| o.in_animation)
                    .map(|o| o.name.to_string()),
            )
            .collect(),
        Some(_) => Vec::new(),
        None if previous == "using" => ik_methods(),
        None => {
            let in_scope = [
                &names.joints,
                &names.effectors,
                &names.other_points,
                &names.skeletons,
                &names.poses,
                &names.animations,
            ];
            let keywords = super::input::keywords().map(str::to_string);
            keywords
                .chain(in_scope.into_iter().flatten().cloned())
                .collect()
        }
    }
}
