//! The one table of joint-name aliases: which joint of a humanoid a name means, across the
//! naming conventions of the common sources. Retargeting matches joints with it and
//! `kinema cleanup` finds the feet with it.
//!
//! A name is read as a side and a body part: `LeftUpLeg` (BVH, CMU), `mixamorig:LeftUpLeg`
//! (Mixamo; `mixamorig_LeftUpLeg` once an importer has made it a Kinema name), `thigh.L` or
//! `thigh_L` (Blender) and `l_hip` (Kinema) all read as (left, `hip`). The canonical name is
//! Kinema's: [`canonical_name`] gives `l_hip`.

/// Which side of the body a joint is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// The character's left (+X in Kinema's frame).
    Left,
    /// The character's right.
    Right,
    /// On the midline (hips, spine, head).
    Center,
}

/// Body parts: the canonical Kinema name (without its `l_`/`r_`) and every alias, lower case,
/// without side markers. A Kinema joint sits where the bone it moves begins, so the hip joint
/// is BVH's `UpLeg` bone and Blender's `thigh`.
pub const BODY_PARTS: &[(&str, &[&str])] = &[
    ("hips", &["hips", "pelvis", "hip_root"]),
    ("spine", &["spine", "lowerback", "spine0", "abdomen"]),
    ("chest", &["chest", "spine1", "spine_001", "spine001"]),
    (
        "upper_chest",
        &[
            "upper_chest",
            "upperchest",
            "spine2",
            "spine_002",
            "spine002",
        ],
    ),
    ("neck", &["neck", "neck1", "neck_001"]),
    ("head", &["head"]),
    (
        "head_top",
        &["head_top", "headtop_end", "head_end", "headend", "head_tip"],
    ),
    (
        "clavicle",
        &["clavicle", "shoulder", "collar", "shoulder_joint"],
    ),
    (
        "shoulder",
        &["shoulder", "arm", "upperarm", "upper_arm", "humerus"],
    ),
    (
        "elbow",
        &["elbow", "forearm", "lowerarm", "lower_arm", "fore_arm"],
    ),
    ("wrist", &["wrist", "hand"]),
    (
        "hip",
        &["hip", "upleg", "thigh", "upperleg", "upper_leg", "femur"],
    ),
    (
        "knee",
        &[
            "knee",
            "leg",
            "shin",
            "lowerleg",
            "lower_leg",
            "calf",
            "tibia",
        ],
    ),
    ("ankle", &["ankle", "foot"]),
    ("toe", &["toe", "toebase", "toe_base", "toes", "ball"]),
    ("sole", &["sole", "heel"]),
    ("toe_tip", &["toe_tip", "toe_end", "toetip", "toes_end"]),
    ("hand", &["hand_tip", "hand_end", "hand_effector"]),
];

/// Aliases shared by two parts (`shoulder` is Kinema's upper-arm joint but Mixamo's and
/// Blender's clavicle; `hand` is BVH's wrist joint but Kinema's hand effector) read as the
/// earlier part of [`BODY_PARTS`], except in a Kinema name (`l_shoulder`: snake case with a
/// lower-case side prefix), which is first read as the part of that exact name.
/// Splits a name into its side and the rest, lower case: `LeftUpLeg` -> (Left, `upleg`),
/// `thigh_L` -> (Left, `thigh`), `l_hip` -> (Left, `hip`), `Hips` -> (Center, `hips`).
#[must_use]
pub fn split_side(name: &str) -> (Side, String, bool) {
    let mut s = name.to_ascii_lowercase();
    for prefix in ["mixamorig:", "mixamorig_", "mixamorig", "bip01_", "bip01 "] {
        if let Some(rest) = s.strip_prefix(prefix) {
            s = rest.to_owned();
            break;
        }
    }
    let kinema = |rest: &str| {
        !rest.is_empty()
            && rest
                .bytes()
                .all(|b| b.is_ascii_lowercase() || b == b'_' || b.is_ascii_digit())
    };
    for (prefix, side) in [("l_", Side::Left), ("r_", Side::Right)] {
        if let Some(rest) = s.strip_prefix(prefix) {
            let snake = kinema(rest) && name.starts_with(&prefix[..1]);
            return (side, rest.to_owned(), snake);
        }
    }
    for (prefix, side) in [("left", Side::Left), ("right", Side::Right)] {
        if let Some(rest) = s.strip_prefix(prefix) {
            return (side, rest.trim_start_matches(['_', ' ']).to_owned(), false);
        }
    }
    for (suffix, side) in [
        (".l", Side::Left),
        ("_l", Side::Left),
        (".r", Side::Right),
        ("_r", Side::Right),
        ("left", Side::Left),
        ("right", Side::Right),
    ] {
        if let Some(rest) = s.strip_suffix(suffix) {
            return (side, rest.trim_end_matches(['_', '.']).to_owned(), false);
        }
    }
    // CMU's `LHipJoint`, `RThumb`: one capital letter for the side.
    let b = name.as_bytes();
    if b.len() > 2 && (b[0] == b'L' || b[0] == b'R') && b[1].is_ascii_uppercase() {
        let side = if b[0] == b'L' {
            Side::Left
        } else {
            Side::Right
        };
        return (side, s[1..].to_owned(), false);
    }
    (Side::Center, s, false)
}

/// The canonical body part of a name (`hip` for `LeftUpLeg`) and its side, if the table knows
/// it. A limb part needs a side and a midline part has none.
#[must_use]
pub fn body_part(name: &str) -> Option<(Side, &'static str)> {
    let (side, rest, kinema) = split_side(name);
    let compact: String = rest
        .chars()
        .filter(|c| !matches!(c, '_' | '.' | ' ' | '-'))
        .collect();
    let same = |a: &str| a.chars().filter(|c| *c != '_').eq(compact.chars());
    let exact = BODY_PARTS.iter().find(|(part, _)| kinema && same(part));
    let (part, _) = exact.or_else(|| {
        BODY_PARTS
            .iter()
            .find(|(_, aliases)| aliases.iter().any(|a| same(a)))
    })?;
    let midline = matches!(
        *part,
        "hips" | "spine" | "chest" | "upper_chest" | "neck" | "head" | "head_top"
    );
    (midline == (side == Side::Center)).then_some((side, *part))
}

/// The Kinema name of a joint known to the table: `LeftUpLeg`, `mixamorig:LeftUpLeg`,
/// `thigh.L` -> `l_hip`; `Hips` -> `hips`. `None` for a name the table does not know.
#[must_use]
pub fn canonical_name(name: &str) -> Option<String> {
    let (side, part) = body_part(name)?;
    Some(match side {
        Side::Left => format!("l_{part}"),
        Side::Right => format!("r_{part}"),
        Side::Center => part.to_owned(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_conventions_agree() {
        for (names, want) in [
            (
                &[
                    "LeftUpLeg",
                    "mixamorig:LeftUpLeg",
                    "mixamorig_LeftUpLeg",
                    "thigh.L",
                    "thigh_L",
                    "l_hip",
                ][..],
                "l_hip",
            ),
            (&["RightLeg", "shin.R", "r_knee"][..], "r_knee"),
            (&["LeftFoot", "foot.L", "l_ankle"][..], "l_ankle"),
            (
                &["LeftArm", "upper_arm.L", "l_shoulder", "mixamorig:LeftArm"][..],
                "l_shoulder",
            ),
            (
                &[
                    "LeftShoulder",
                    "shoulder.L",
                    "l_clavicle",
                    "mixamorig:LeftShoulder",
                ][..],
                "l_clavicle",
            ),
            (&["LeftForeArm", "forearm.L", "l_elbow"][..], "l_elbow"),
            (&["LeftHand", "hand.L", "l_wrist"][..], "l_wrist"),
            (&["Hips", "hips", "mixamorig:Hips", "pelvis"][..], "hips"),
            (&["Spine1", "chest"][..], "chest"),
            (&["Head", "head"][..], "head"),
            (&["LeftToeBase", "toe.L", "l_toe"][..], "l_toe"),
            (&["l_sole"][..], "l_sole"),
            (&["l_hand"][..], "l_hand"),
        ] {
            for n in names {
                assert_eq!(canonical_name(n).as_deref(), Some(want), "{n}");
            }
        }
        assert_eq!(canonical_name("tail_03"), None);
        assert_eq!(canonical_name("shoulder"), None, "a shoulder needs a side");
    }
}
