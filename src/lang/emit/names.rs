//! Names made valid and unique in one place: every name the emitter writes (skeletons,
//! joints, effectors, poses, animations) goes through [`Idents::assign`].
//!
//! A Kinema identifier is `[A-Za-z_][A-Za-z0-9_]*` (the grammar's `ident`), at most
//! [`MAX_NAME_BYTES`] bytes (the file rule of CONVENTIONS.md). Keywords are names like any
//! other where a name stands (the grammar's keywords are atomic rules: `joint at: hinge(x)`
//! parses); the one name a namespace may refuse is passed to [`Idents::with_taken`] (`rest`
//! among poses). Imported files bring names such as `Bone-1`, `Épaule` or `1st`: each becomes
//! a unique identifier, and the emitter writes the original in a comment beside the
//! declaration, so the mapping can be undone by hand.

use std::collections::HashSet;

/// Longest name the checker accepts (bytes; `lang::check::MAX_NAME_BYTES`).
pub const MAX_NAME_BYTES: usize = crate::lang::check::MAX_NAME_BYTES;

/// Whether `name` can be written as it is: an identifier of the grammar, short enough.
#[must_use]
pub fn is_ident(name: &str) -> bool {
    let mut chars = name.chars();
    let Some(first) = chars.next() else {
        return false;
    };
    name.len() <= MAX_NAME_BYTES
        && (first.is_ascii_alphabetic() || first == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// The identifier base for `name`: every character outside `[A-Za-z0-9_]` becomes `_`, a
/// leading digit gets a `_` in front, a name of nothing but replaced characters (or none)
/// is prefixed with `fallback`, and the result is cut to [`MAX_NAME_BYTES`].
fn ident_base(name: &str, fallback: &str) -> String {
    let mut out: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if out.chars().all(|c| c == '_') && !name.contains('_') {
        out = format!("{fallback}{out}");
    }
    if out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert(0, '_');
    }
    out.truncate(MAX_NAME_BYTES);
    out
}

/// Hands out unique identifiers within one namespace (the joints and effectors of one
/// skeleton, the skeletons of a file, its poses, its animations).
#[derive(Debug, Default)]
pub struct Idents {
    used: HashSet<String>,
}

impl Idents {
    /// An empty namespace.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// A namespace in which `taken` are already used (`rest` among poses): a name in it is
    /// mangled like an invalid one (`rest` -> `rest_2`).
    #[must_use]
    pub fn with_taken(taken: &[&str]) -> Self {
        Self {
            used: taken.iter().map(|s| (*s).to_owned()).collect(),
        }
    }

    /// Identifiers for `names`, in order: the names that are valid identifiers keep
    /// themselves (the first of duplicates wins), then the others are mangled
    /// (`ident_base` with `fallback`) and made unique with `_2`, `_3`, ...
    /// So a valid name never loses its spelling to a mangled one (`Bone-1` and `Bone_1`).
    pub fn assign(&mut self, names: &[&str], fallback: &str) -> Vec<String> {
        let mut out: Vec<Option<String>> = vec![None; names.len()];
        for (slot, name) in out.iter_mut().zip(names) {
            if is_ident(name) && self.used.insert((*name).to_owned()) {
                *slot = Some((*name).to_owned());
            }
        }
        names
            .iter()
            .zip(out)
            .map(|(name, slot)| slot.unwrap_or_else(|| self.claim_mangled(name, fallback)))
            .collect()
    }

    /// A unique identifier for `name` on its own.
    pub fn claim(&mut self, name: &str, fallback: &str) -> String {
        if is_ident(name) && self.used.insert(name.to_owned()) {
            return name.to_owned();
        }
        self.claim_mangled(name, fallback)
    }

    fn claim_mangled(&mut self, name: &str, fallback: &str) -> String {
        let base = ident_base(name, fallback);
        let mut id = base.clone();
        let mut k = 2;
        while self.used.contains(&id) {
            let suffix = format!("_{k}");
            let mut stem = base.clone();
            stem.truncate(MAX_NAME_BYTES - suffix.len());
            id = format!("{stem}{suffix}");
            k += 1;
        }
        self.used.insert(id.clone());
        id
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn valid_names_stay_and_others_are_mangled_uniquely() {
        let mut ids = Idents::new();
        let names = [
            "Bone-1", "hips", "Bone_1", "Bone 1", "1st", "Épaule", "€", "€", "at", "hips",
        ];
        let got = ids.assign(&names, "joint");
        assert_eq!(
            got,
            [
                "Bone_1_2", "hips", "Bone_1", "Bone_1_3", "_1st", "_paule", "joint_", "joint__2",
                "at", "hips_2"
            ]
        );
        let long = "é".repeat(40);
        let a = ids.claim(&long, "joint");
        let b = ids.claim(&long, "joint");
        assert!(is_ident(&a) && is_ident(&b) && a != b, "{a} {b}");
    }

    #[test]
    fn identifier_rule() {
        assert!(is_ident("_a1"));
        assert!(!is_ident("1a"));
        assert!(!is_ident(""));
        assert!(!is_ident("a-b"));
        assert!(!is_ident(&"a".repeat(64)));
    }

    #[test]
    fn taken_names_are_mangled() {
        let mut poses = Idents::with_taken(&["rest"]);
        assert_eq!(poses.assign(&["rest", "p"], "pose"), ["rest_2", "p"]);
    }
}
