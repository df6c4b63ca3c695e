//! Which source joint drives each target joint: by name (the same name, else the same
//! canonical name from [`crate::skeleton::aliases`]), or by a map file.
//!
//! # Map files
//! A TOML table of strings, target joint = source joint, under an optional `[joints]`
//! header; `#` starts a comment:
//!
//! ```toml
//! [joints]
//! l_hip = "LeftUpLeg"
//! "r_hip" = "RightUpLeg"
//! ```
//!
//! A joint the file names is driven by the joint it gives; the others are matched by name.

use super::RetargetError;
use crate::skeleton::{JointId, Skeleton, canonical_name, closest_names};

/// Pairs (target joint, source joint); each target joint at most once.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct JointMap {
    source_of: Vec<Option<JointId>>,
}

impl JointMap {
    /// The source joint driving target joint `target`, if any.
    #[must_use]
    pub fn source_of(&self, target: JointId) -> Option<JointId> {
        self.source_of.get(target.index()).copied().flatten()
    }

    /// How many target joints are driven.
    #[must_use]
    pub fn len(&self) -> usize {
        self.source_of.iter().flatten().count()
    }

    /// Whether no joint is driven.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Matches every joint of `target` by name in `source`: the same name, else the same
    /// canonical name ([`canonical_name`]); the roots are paired when nothing else pairs
    /// the target's root. `explicit` pairs (from a map file) come first.
    #[must_use]
    pub fn by_names(source: &Skeleton, target: &Skeleton, explicit: &[(JointId, JointId)]) -> Self {
        let canon: Vec<Option<String>> = source
            .joints()
            .iter()
            .map(|j| canonical_name(j.name()))
            .collect();
        let mut source_of: Vec<Option<JointId>> = vec![None; target.len()];
        for t in target.joint_ids() {
            if let Some(&(_, s)) = explicit.iter().find(|(tj, _)| *tj == t) {
                source_of[t.index()] = Some(s);
                continue;
            }
            let name = target.joint(t).name();
            let same = source.find(name).ok();
            let by_canon = || {
                let c = canonical_name(name)?;
                let i = canon
                    .iter()
                    .position(|s| s.as_deref() == Some(c.as_str()))?;
                source.joint_ids().nth(i)
            };
            source_of[t.index()] = same.or_else(by_canon);
        }
        if source_of[0].is_none() {
            source_of[0] = Some(JointId::ROOT);
        }
        Self { source_of }
    }

    /// Reads a map file's text (see the module docs) into explicit pairs.
    ///
    /// # Errors
    /// [`RetargetError::MapFile`] with the line for a line that is not `name = "name"`, or a
    /// name that is not a joint of its skeleton (with the nearest names).
    pub fn parse_map(
        text: &str,
        source: &Skeleton,
        target: &Skeleton,
    ) -> Result<Vec<(JointId, JointId)>, RetargetError> {
        let mut pairs = Vec::new();
        for (i, raw) in text.lines().enumerate() {
            let line = i + 1;
            let l = strip_comment(raw).trim();
            if l.is_empty() || l == "[joints]" {
                continue;
            }
            let err = |message: String| RetargetError::MapFile { line, message };
            let Some((k, v)) = l.split_once('=') else {
                return Err(err("expected `target_joint = \"source_joint\"`".to_owned()));
            };
            let key = unquote(k.trim()).unwrap_or(k.trim());
            let Some(value) = unquote(v.trim()) else {
                return Err(err(format!(
                    "the source joint of `{key}` must be a quoted string"
                )));
            };
            let find = |sk: &Skeleton, name: &str, role: &str| {
                sk.find(name).map_err(|_| {
                    let names: Vec<&str> = sk.joints().iter().map(|j| j.name()).collect();
                    let near = closest_names(name, names.iter().copied());
                    let hint = if near.is_empty() {
                        String::new()
                    } else {
                        format!(" (did you mean `{}`?)", near.join("`, `"))
                    };
                    err(format!(
                        "the {role} skeleton `{}` has no joint `{name}`{hint}",
                        sk.name()
                    ))
                })
            };
            pairs.push((find(target, key, "target")?, find(source, value, "source")?));
        }
        Ok(pairs)
    }
}

fn strip_comment(l: &str) -> &str {
    let mut quoted = false;
    for (i, c) in l.char_indices() {
        match c {
            '"' => quoted = !quoted,
            '#' if !quoted => return &l[..i],
            _ => {}
        }
    }
    l
}

fn unquote(s: &str) -> Option<&str> {
    s.strip_prefix('"')?.strip_suffix('"')
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::{JointDef, JointKind, SkeletonBuilder};
    use glam::DVec3;

    fn legs(names: [&str; 3]) -> Skeleton {
        let mut b = SkeletonBuilder::new("s");
        let root = b
            .add_root(names[0], DVec3::ZERO)
            .unwrap_or_else(|e| panic!("{e}"));
        let hip = b
            .add_joint(
                root,
                JointDef::new(names[1], JointKind::Free, DVec3::new(0.1, 0.0, 0.0)),
            )
            .unwrap_or_else(|e| panic!("{e}"));
        b.add_joint(
            hip,
            JointDef::new(names[2], JointKind::Free, DVec3::new(0.0, -0.4, 0.0)),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        b.build().unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn names_match_across_conventions_and_map_files_win() {
        let src = legs(["Hips", "LeftUpLeg", "LeftLeg"]);
        let dst = legs(["hips", "l_hip", "l_knee"]);
        let m = JointMap::by_names(&src, &dst, &[]);
        assert_eq!(m.len(), 3);
        assert_eq!(
            m.source_of(JointId::from_index(2)),
            Some(JointId::from_index(2))
        );
        let pairs = JointMap::parse_map(
            "# a comment\n[joints]\nl_knee = \"LeftUpLeg\" # swapped on purpose\n",
            &src,
            &dst,
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let m = JointMap::by_names(&src, &dst, &pairs);
        assert_eq!(
            m.source_of(JointId::from_index(2)),
            Some(JointId::from_index(1))
        );
        let e = JointMap::parse_map("l_knee = \"LeftLge\"\n", &src, &dst).unwrap_err();
        assert!(e.to_string().contains("did you mean `LeftLeg`"), "{e}");
        assert!(JointMap::parse_map("l_knee LeftLeg\n", &src, &dst).is_err());
        assert!(JointMap::parse_map("l_knee = LeftLeg\n", &src, &dst).is_err());
    }
}
