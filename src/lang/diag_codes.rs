//! The stable codes of the language's diagnostics, one line each: the table the language
//! reference lists (docs/language.md, "Diagnostics", generated from it by a test) and
//! the language server links each diagnostic to (`codeDescription`). A test holds it to
//! the codes `diag.rs` declares.

/// `(code, what it reports)`, in `diag.rs` order.
pub const CODES: &[(&str, &str)] = &[
    ("kinema::syntax", "The source does not follow the grammar."),
    (
        "kinema::nesting",
        "Brackets or expressions nested deeper than the language allows.",
    ),
    (
        "kinema::unknown_joint",
        "A joint name that the skeleton does not have.",
    ),
    (
        "kinema::unknown_skeleton",
        "A skeleton name that is not declared.",
    ),
    (
        "kinema::unknown_pose",
        "A pose name that is not declared (before this point).",
    ),
    (
        "kinema::unknown_constant",
        "A constant that no `let` declares.",
    ),
    (
        "kinema::unknown_function",
        "A function the language does not have.",
    ),
    (
        "kinema::unknown_method",
        "An IK method the language does not know.",
    ),
    (
        "kinema::unknown_param",
        "A parameter the IK method does not take.",
    ),
    (
        "kinema::unknown_field",
        "`joint.field` with a field the joint does not have.",
    ),
    (
        "kinema::arity",
        "The wrong number of values, arguments or axes.",
    ),
    (
        "kinema::unit_mismatch",
        "A quantity of the wrong dimension (an angle where a length belongs, ...).",
    ),
    (
        "kinema::missing_unit",
        "A bare number where an angle or a time is needed.",
    ),
    (
        "kinema::type_mismatch",
        "A value of the wrong kind (a rotation where a number belongs, ...).",
    ),
    (
        "kinema::duplicate_name",
        "A name declared twice in the same namespace.",
    ),
    (
        "kinema::duplicate_option",
        "An option or assignment given twice.",
    ),
    (
        "kinema::time_order",
        "Key times that do not strictly increase.",
    ),
    (
        "kinema::import_cycle",
        "A file imports itself, directly or through others.",
    ),
    ("kinema::import", "An import that cannot be read."),
    (
        "kinema::read",
        "The main file cannot be read or is not text.",
    ),
    ("kinema::limit", "A value outside a joint limit (warning)."),
    (
        "kinema::axis",
        "A bad axis: zero length, not perpendicular, not orthonormal.",
    ),
    (
        "kinema::range",
        "A range with its ends the wrong way round or empty.",
    ),
    (
        "kinema::value",
        "A value that is not allowed here (negative weight, zero fps, division by zero, ...).",
    ),
    (
        "kinema::interpolation",
        "An interpolant that does not fit the joint (slerp on a hinge, ...).",
    ),
    (
        "kinema::no_fps",
        "A frame time (`12f`) where no `fps` is known.",
    ),
    (
        "kinema::frame_budget",
        "An animation whose sampling would exceed the frame budget.",
    ),
    (
        "kinema::skeleton_mismatch",
        "A pose or goal used with a skeleton it does not belong to.",
    ),
    (
        "kinema::solver_conflict",
        "Goals of one solve asking for different IK methods.",
    ),
    ("kinema::name", "A name that file formats cannot carry."),
    ("kinema::no_keys", "An animation without keys."),
    (
        "kinema::quat_norm",
        "A quaternion that is not unit length (warning; it is normalised).",
    ),
    (
        "kinema::gimbal_lock",
        "A gimbal joint near lock in a sampled frame or an IK result (warning)",
    ),
    (
        "kinema::anim_range",
        "A pin or IK range that lies (partly) outside the animation's keys (warning).",
    ),
    (
        "kinema::goal_overlap",
        "Two goals (a pin and an IK goal, say) on one effector at overlapping times (warning).",
    ),
    (
        "kinema::ik_unreached",
        "An animation IK goal out of reach at some frames (warning).",
    ),
    (
        "kinema::unsupported",
        "A construct the kinematics core does not support (yet).",
    ),
    (
        "kinema::generate",
        "A `generate` script failed (or no generator runs in this context).",
    ),
    (
        "kinema::retarget",
        "A `retarget` motion or map file that cannot be read, or a motion that cannot be moved onto the skeleton.",
    ),
    (
        "kinema::unknown_option",
        "An option that `retarget` does not take.",
    ),
    (
        "kinema::eval",
        "The kinematics core refused the lowered data.",
    ),
];

/// The HTML anchor of `code`'s row in docs/language.md: `kinema::unknown_joint` ->
/// `code-unknown_joint`.
#[must_use]
pub fn anchor(code: &str) -> String {
    format!("code-{}", code.strip_prefix("kinema::").unwrap_or(code))
}

/// The reference's table of codes (a generated section of docs/language.md).
#[must_use]
pub fn markdown_table() -> String {
    let mut out = String::from("| code | reports |\n| --- | --- |\n");
    for (code, what) in CODES {
        out.push_str(&format!(
            "| <a id=\"{}\"></a>`{code}` | {what} |\n",
            anchor(code)
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    /// Every `code(kinema::...)` that diag.rs declares is in the table, and nothing else.
    #[test]
    fn the_table_lists_every_declared_code() {
        let src = include_str!("diag.rs");
        let mut declared: Vec<&str> = src
            .match_indices("code(kinema::")
            .filter_map(|(i, _)| {
                let rest = &src[i + 5..];
                rest.find(')').map(|e| &rest[..e])
            })
            .collect();
        declared.sort_unstable();
        declared.dedup();
        let mut listed: Vec<&str> = super::CODES.iter().map(|c| c.0).collect();
        listed.sort_unstable();
        assert_eq!(declared, listed);
    }
}
