//! The language's keywords (grammar/kinema.pest's `kw_*` rules, held to it by a test): the
//! one list that the language server's and the REPL's completion offer, that rename refuses
//! as new names and that the REPL colours.

/// Every keyword, in the grammar's order.
pub const KEYWORDS: &[&str] = &[
    "import",
    "let",
    "skeleton",
    "root",
    "joint",
    "effector",
    "at",
    "rest",
    "limits",
    "swing",
    "twist",
    "hinge",
    "universal",
    "gimbal",
    "free",
    "translational",
    "pose",
    "on",
    "from",
    "solve",
    "ik",
    "orient",
    "weight",
    "tolerance",
    "chain",
    "using",
    "animation",
    "fps",
    "loop",
    "clamp",
    "interpolate",
    "ease",
    "pin",
    "during",
    "blend",
    "auto",
    "path",
    "quat",
    "rot",
    "euler",
    "cubic-bezier",
    "generate",
    "retarget",
    "mass",
    "com",
    "balance",
    "over",
    "priority",
];

#[cfg(test)]
mod tests {
    #[test]
    fn the_list_is_the_grammars() {
        let grammar = include_str!("../../../grammar/kinema.pest");
        let declared: Vec<&str> = grammar
            .lines()
            .filter(|l| l.starts_with("kw_"))
            .filter_map(|l| l.split('"').nth(1))
            .collect();
        assert_eq!(declared, super::KEYWORDS);
    }
}
