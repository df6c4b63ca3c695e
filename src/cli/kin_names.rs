//! Identifiers for imported names: Kinema joint names may hold characters that the
//! language's identifiers (`[A-Za-z_][A-Za-z0-9_]*`, at most 63 bytes) do not, such as
//! `Bone-1`, `Épaule` or `1st`. The `.kin` writer maps each name to a unique identifier and
//! keeps the original in a comment beside the declaration, so the mapping can be undone by
//! hand ("reversibly-ish").

use std::collections::HashSet;

/// Longest identifier the checker accepts (bytes).
const MAX_IDENT_BYTES: usize = 63;

/// Whether `name` is a language identifier the checker accepts as a name.
#[must_use]
pub fn is_ident(name: &str) -> bool {
    let mut chars = name.chars();
    let Some(first) = chars.next() else {
        return false;
    };
    name.len() <= MAX_IDENT_BYTES
        && (first.is_ascii_alphabetic() || first == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// The identifier base for `name`: every character outside `[A-Za-z0-9_]` becomes `_`, a
/// leading digit gets a `_` in front, an empty result is `joint`.
#[must_use]
fn ident_base(name: &str) -> String {
    let mut out: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if out.is_empty() || out.chars().all(|c| c == '_') && !name.contains('_') {
        out = format!("joint{out}");
    }
    if out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert(0, '_');
    }
    out.truncate(MAX_IDENT_BYTES);
    out
}

/// Hands out unique identifiers within one namespace (the joints and effectors of one
/// skeleton, the skeletons of a file, its animations).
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

    /// A unique identifier for `name`: `name` itself when it is an identifier not yet used,
    /// else its mangled form (every other character `_`, a leading digit prefixed) with `_2`, `_3`, ... against clashes.
    pub fn claim(&mut self, name: &str) -> String {
        let base = if is_ident(name) {
            name.to_owned()
        } else {
            ident_base(name)
        };
        let mut id = base.clone();
        let mut k = 2;
        while self.used.contains(&id) {
            let suffix = format!("_{k}");
            let mut stem = base.clone();
            stem.truncate(MAX_IDENT_BYTES - suffix.len());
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
    fn identifiers_stay_and_others_are_mangled_uniquely() {
        let mut ids = Idents::new();
        assert_eq!(ids.claim("hips"), "hips");
        assert_eq!(ids.claim("Bone-1"), "Bone_1");
        assert_eq!(ids.claim("Bone_1"), "Bone_1_2");
        assert_eq!(ids.claim("Bone 1"), "Bone_1_3");
        assert_eq!(ids.claim("1st"), "_1st");
        assert_eq!(ids.claim("Épaule"), "_paule");
        assert_eq!(ids.claim("€"), "joint_");
        assert_eq!(ids.claim("€"), "joint__2");
        let long = "é".repeat(40);
        let id = ids.claim(&long);
        assert!(is_ident(&id), "{id}");
        assert!(is_ident(&ids.claim(&long)));
    }

    #[test]
    fn identifier_rule() {
        assert!(is_ident("_a1"));
        assert!(!is_ident("1a"));
        assert!(!is_ident(""));
        assert!(!is_ident("a-b"));
        assert!(!is_ident(&"a".repeat(64)));
    }
}
