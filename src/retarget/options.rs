//! The one table of retargeting's options ([`RETARGET_OPTIONS`]): `kinema retarget`'s flags
//! (`--map`, `--anim`, `--scale`, `--z-up`, and one flag per contact parameter) and the
//! language's `animation A on S = retarget "FILE" (map: "m.toml", scale: 0.01, ...)` both
//! read it, so that no option is accepted in one and unknown in the other
//! (`tests/lang_retarget.rs` holds the flags to it).
//!
//! Besides its own rows, every row of [`CONTACT_PARAMS`] is an option: the source's foot
//! contacts are found with them and re-pinned on the target ([`super::retarget`]).

use std::path::PathBuf;

use crate::anim::{CONTACT_PARAMS, ContactParams};

/// What a retarget option takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RetargetOptionKind {
    /// A file path, relative to the script (the language) or the working folder (the CLI).
    File,
    /// A name, written as a string in the language (`anim: "walk"`).
    Name,
    /// A positive number without a unit.
    Positive,
    /// On or off: `true` / `false` in the language, a bare flag on the command line.
    Switch,
}

impl RetargetOptionKind {
    /// What the value is, for messages: `a file path as a string`.
    #[must_use]
    pub const fn describe(self) -> &'static str {
        match self {
            Self::File => "a file path as a string (\"cmu.toml\")",
            Self::Name => "a name as a string (\"walk\")",
            Self::Positive => "a positive number",
            Self::Switch => "`true` or `false`",
        }
    }
}

/// One row of [`RETARGET_OPTIONS`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RetargetOptionSpec {
    /// The name as the language writes it (`z_up`); the CLI flag is [`flag_of`] it.
    pub name: &'static str,
    /// What it takes.
    pub kind: RetargetOptionKind,
    /// What it does, one line.
    pub doc: &'static str,
}

/// The command-line flag of the option `name`: `--min-duration` for `min_duration`.
#[must_use]
pub fn flag_of(name: &str) -> String {
    format!("--{}", name.replace('_', "-"))
}

/// Retargeting's own options; the contact parameters ([`CONTACT_PARAMS`]) are options too
/// ([`option_names`]).
pub const RETARGET_OPTIONS: &[RetargetOptionSpec] = &[
    RetargetOptionSpec {
        name: "map",
        kind: RetargetOptionKind::File,
        doc: "a map file of `target_joint = \"source_joint\"` lines; joints it does not name are matched by name",
    },
    RetargetOptionSpec {
        name: "anim",
        kind: RetargetOptionKind::Name,
        doc: "the animation of the file to move (default: the first)",
    },
    RetargetOptionSpec {
        name: "scale",
        kind: RetargetOptionKind::Positive,
        doc: "BVH input: metres per file unit (0.01 for centimetres; default 1)",
    },
    RetargetOptionSpec {
        name: "z_up",
        kind: RetargetOptionKind::Switch,
        doc: "BVH input: the file comes from a Z-up tool; it is turned to +Y up (default false)",
    },
];

/// Every option's name: [`RETARGET_OPTIONS`], then [`CONTACT_PARAMS`].
pub fn option_names() -> impl Iterator<Item = &'static str> + Clone {
    RETARGET_OPTIONS
        .iter()
        .map(|o| o.name)
        .chain(CONTACT_PARAMS.iter().map(|p| p.name))
}

/// The row of retargeting's own option `name`.
#[must_use]
pub fn option_spec(name: &str) -> Option<&'static RetargetOptionSpec> {
    RETARGET_OPTIONS.iter().find(|o| o.name == name)
}

/// Every option as help lists it: `map, anim, scale, z_up, height, speed, ...`.
#[must_use]
pub fn option_list() -> String {
    option_names().collect::<Vec<_>>().join(", ")
}

/// The options of one retarget, every row of the table with its default.
#[derive(Debug, Clone, PartialEq)]
pub struct RetargetOptions {
    /// `map`: the map file.
    pub map: Option<PathBuf>,
    /// `anim`: the animation to move (default: the first).
    pub anim: Option<String>,
    /// `scale`: BVH metres per file unit.
    pub scale: f64,
    /// `z_up`: the BVH file is Z-up.
    pub z_up: bool,
    /// The contact parameters: the source's contacts, re-pinned on the target.
    pub contacts: ContactParams,
}

impl Default for RetargetOptions {
    fn default() -> Self {
        Self {
            map: None,
            anim: None,
            scale: 1.0,
            z_up: false,
            contacts: ContactParams::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_flags_follow_them() {
        let names: Vec<&str> = option_names().collect();
        for (i, n) in names.iter().enumerate() {
            assert!(!names[..i].contains(n), "{n} twice");
        }
        assert_eq!(flag_of("min_duration"), "--min-duration");
        assert_eq!(
            option_spec("z_up").map(|o| flag_of(o.name)),
            Some("--z-up".to_owned())
        );
        assert!(
            option_spec("height").is_none(),
            "contact rows live in CONTACT_PARAMS"
        );
        assert_eq!(
            option_list(),
            "map, anim, scale, z_up, height, speed, blend, min_duration"
        );
    }
}
