//! Turns pest's errors into `kinema::syntax` diagnostics that name what was expected by
//! role ("expected a joint type: hinge, universal, gimbal, free or translational"), in
//! the manner of pest's own `meta/src/parser.rs` (`rename_meta_rule`).

use pest::error::{Error, ErrorVariant, InputLocation};

use crate::lang::ast::Span;
use crate::lang::diag::LangError;
use crate::lang::syntax::pest::grammar::Rule;

/// What a rule means to a user, or `None` for rules never reported on their own.
// Long: one arm per rule of `grammar/kinema.pest` that a syntax error can name.
#[must_use]
pub(crate) fn describe(rule: Rule) -> Option<&'static str> {
    use Rule::*;
    Some(match rule {
        EOI => "end of file",
        import_item => "`import`",
        let_item => "`let`",
        skeleton_item => "`skeleton`",
        pose_item => "`pose`",
        solve_item => "`solve`",
        animation_item => "`animation`",
        ident | variable | key_pose | interp_target => "a name",
        string | string_text => "a quoted file name",
        number => "a number",
        unit => "a unit: deg, rad, s, ms, f, m, cm or mm",
        quantity => "a number",
        expr | call | tuple | quat_lit | rot_lit | euler_lit => "an expression",
        neg | sub => "`-`",
        add => "`+`",
        mul => "`*`",
        div => "`/`",
        axis | axis_name => "an axis: x, y, z, -x, -y, -z or a vector",
        order => "a rotation order: XYZ, XZY, YXZ, YZX, ZXY, ZYX (or XYX, XZX, YXY, YZY, ZXZ, ZYZ)",
        range => "a range `lo..hi`",
        root_decl => "`root NAME`",
        joint_decl => "`joint NAME: TYPE`",
        effector_decl => "`effector NAME`",
        joint_body => "`{`",
        at_attr => "`at`",
        rest_attr => "`rest`",
        limits_attr => "`limits`",
        mass_attr => "`mass`",
        com_attr => "`com at`",
        limit | swing_limit | twist_limit => "a limit: `lo..hi`, `swing: ANGLE` or `twist: lo..hi`",
        joint_type | hinge_type | universal_type | gimbal_type | free_type | translational_type => {
            "a joint type: hinge, universal, gimbal, free or translational"
        }
        pose_base => "`from`",
        base_rest => "`rest`",
        pose_body => "`{`",
        assignment | joint_ref => "`joint = value`",
        solve_body => "`{`",
        ik_goal | ik_track => "`ik`",
        target | path_target => "a target: a position `(x, y, z)` or `path { ... }`",
        path_key => "a path key `TIME: (x, y, z)`",
        orient_opt => "`orient`",
        weight_opt => "`weight`",
        tolerance_opt => "`tolerance`",
        chain_opt => "`chain`",
        using_opt => "`using`",
        priority_opt => "`priority`",
        balance_goal => "`balance over`",
        balance_support | balance_point | balance_points => {
            "a support: effector names `l_sole, r_sole` or a point `(x, y, z)`"
        }
        param => "a parameter `name: value`",
        anim_body => "`{`",
        fps_stmt => "`fps`",
        loop_stmt => "`loop`",
        clamp_stmt => "`clamp`",
        interp_stmt => "`interpolate`",
        all_joints => "`*`",
        interp_mode => {
            "an interpolation: step, linear, bezier, catmull-rom, bspline, slerp, nlerp, squad or euler"
        }
        pin_track => "`pin`",
        balance_track => "`balance over .. during`",
        pin_auto => "`pin EFFECTOR, ... auto(...)`",
        during => "`during`",
        blend_opt => "`blend`",
        key => "a key `TIME: POSE`",
        key_interp => "`interpolate`",
        ease_opt => "`ease`",
        easing | ease_in | ease_out | ease_in_out | cubic_bezier => {
            "an easing: in, out, in-out or cubic-bezier(x1, y1, x2, y2)"
        }
        generator => "`= generate \"FILE.rhai\" (name: value, ...)`",
        retarget_src => "`= retarget \"FILE.bvh\" (name: value, ...)`",
        retarget_opt => "a retarget option `name: value`",
        _ => return keyword(rule),
    })
}

/// A keyword rule as the user writes it.
fn keyword(rule: Rule) -> Option<&'static str> {
    use Rule::*;
    Some(match rule {
        kw_import => "`import`",
        kw_let => "`let`",
        kw_skeleton => "`skeleton`",
        kw_root => "`root`",
        kw_joint => "`joint`",
        kw_effector => "`effector`",
        kw_at => "`at`",
        kw_rest => "`rest`",
        kw_limits => "`limits`",
        kw_swing => "`swing`",
        kw_twist => "`twist`",
        kw_hinge => "`hinge`",
        kw_universal => "`universal`",
        kw_gimbal => "`gimbal`",
        kw_free => "`free`",
        kw_translational => "`translational`",
        kw_pose => "`pose`",
        kw_on => "`on`",
        kw_from => "`from`",
        kw_solve => "`solve`",
        kw_ik => "`ik`",
        kw_orient => "`orient`",
        kw_weight => "`weight`",
        kw_tolerance => "`tolerance`",
        kw_chain => "`chain`",
        kw_using => "`using`",
        kw_animation => "`animation`",
        kw_fps => "`fps`",
        kw_loop => "`loop`",
        kw_clamp => "`clamp`",
        kw_interpolate => "`interpolate`",
        kw_ease => "`ease`",
        kw_pin => "`pin`",
        kw_during => "`during`",
        kw_blend => "`blend`",
        kw_auto => "`auto`",
        kw_path => "`path`",
        kw_quat => "`quat`",
        kw_rot => "`rot`",
        kw_euler => "`euler`",
        kw_cubic_bezier => "`cubic-bezier`",
        kw_generate => "`generate`",
        kw_retarget => "`retarget`",
        kw_mass => "`mass`",
        kw_com => "`com`",
        kw_balance => "`balance`",
        kw_over => "`over`",
        kw_priority => "`priority`",
        _ => return None,
    })
}

/// A hint for the rule the user most likely meant.
fn hint(rules: &[Rule]) -> Option<String> {
    use Rule::*;
    let has = |r: Rule| rules.contains(&r);
    let h = if has(joint_type) {
        "write e.g. `hinge(x)`, `universal(x, z)`, `gimbal(ZXY)`, `free` or `translational(y)`"
    } else if has(unit) {
        "a unit follows the number without a space: `30deg`, `0.5s`, `12cm`"
    } else if has(interp_mode) {
        "e.g. `interpolate shoulder slerp`"
    } else if has(easing) {
        "e.g. `0.5s: wave ease in-out`"
    } else if has(root_decl) {
        "a skeleton holds one `root NAME at (x, y, z) { ... }`"
    } else if has(order) {
        "the order lists the axes in the order the rotations are applied"
    } else if has(import_item) && has(let_item) {
        "a file holds `import`, `let`, `skeleton`, `pose`, `solve` and `animation` items"
    } else {
        return None;
    };
    Some(h.to_owned())
}

/// Joins descriptions as "a, b or c", without duplicates.
fn join_or(items: &[&str]) -> String {
    let mut v: Vec<&str> = Vec::new();
    for i in items {
        if !v.contains(i) {
            v.push(i);
        }
    }
    match v.as_slice() {
        [] => "something else".to_owned(),
        [one] => (*one).to_owned(),
        [init @ .., last] => format!("{} or {}", init.join(", "), last),
    }
}

/// The token that starts at `pos`, for "found ..." and the label's span.
fn found_at(src: &str, pos: usize) -> (String, usize, usize) {
    let rest = src.get(pos..).unwrap_or("");
    let Some(c) = rest.chars().next() else {
        // Point at the last character of the file: an empty span at the end shows no label.
        let end = src.trim_end().len();
        let start = src
            .get(..end)
            .and_then(|s| s.char_indices().last())
            .map_or(0, |(i, _)| i);
        return ("end of file after this".to_owned(), start, end - start);
    };
    if c.is_ascii_alphanumeric() || c == '_' {
        let n = rest
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '.'))
            .unwrap_or(rest.len());
        let word = rest.get(..n).unwrap_or("");
        return (format!("`{word}`"), pos, n);
    }
    (format!("`{c}`"), pos, c.len_utf8())
}

/// Punctuation pest expected (from its error detail), as descriptions.
fn expected_tokens(e: &Error<Rule>) -> Vec<String> {
    let Some(attempts) = e.parse_attempts() else {
        return Vec::new();
    };
    let mut out = Vec::new();
    let punct = [",", ")", "(", "{", "}", ":", "=", "..", "->", "\""];
    for t in attempts.expected_tokens() {
        let token = t.to_string();
        if punct.contains(&token.as_str()) {
            out.push(format!("`{token}`"));
        }
    }
    out
}

/// "names are ASCII" when a name with a non-ASCII letter (`coudé`) starts at `pos`.
fn non_ascii_name(src: &str, pos: usize) -> Option<LangError> {
    let rest = src.get(pos..)?;
    let len: usize = rest
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .map(char::len_utf8)
        .sum();
    let word = rest.get(..len)?;
    let bad = word.chars().find(|c| !c.is_ascii())?;
    Some(LangError::Syntax {
        message: format!("names are ASCII; `{word}` has `{bad}`"),
        label: "not an ASCII name".to_owned(),
        span: Span::new(pos, pos + len).into(),
        help: Some(
            "a name is ASCII letters, digits and `_`, starting with a letter or `_` \
             (file formats and DCC tools keep such names unchanged)"
                .to_owned(),
        ),
    })
}

/// "a skeleton has one root" when pest stopped at a second `root`: at the `}` before it,
/// or at the `root` itself.
fn second_root(src: &str, pos: usize, found: &str, span: miette::SourceSpan) -> Option<LangError> {
    let span = if found == "`root`" {
        span
    } else {
        src.get(pos..)
            .and_then(|r| r.strip_prefix('}'))
            .map(|r| (pos + 1 + (r.len() - r.trim_start().len()), r.trim_start()))
            .filter(|(_, r)| {
                r.strip_prefix("root").is_some_and(|t| {
                    !t.starts_with(|c: char| c.is_ascii_alphanumeric() || c == '_')
                })
            })
            .map(|(at, _)| Span::new(at, at + 4).into())?
    };
    Some(LangError::Syntax {
        message: "a skeleton has one root; this is a second `root`".to_owned(),
        label: "a second root".to_owned(),
        span,
        help: Some(
            "make it a joint of the first root: `joint NAME: TYPE at (x, y, z) { ... }`, \
             or declare a second skeleton"
                .to_owned(),
        ),
    })
}

/// Converts a pest error into a `kinema::syntax` diagnostic.
pub(crate) fn from_pest(e: &Error<Rule>, src: &str) -> LangError {
    let pos = match e.location {
        InputLocation::Pos(p) => p,
        InputLocation::Span((s, _)) => s,
    };
    let (found, start, width) = found_at(src, pos);
    let span = Span::new(start, start + width).into();
    match &e.variant {
        ErrorVariant::ParsingError {
            positives,
            negatives,
        } => {
            let rules: &[Rule] = if positives.is_empty() {
                negatives
            } else {
                positives
            };
            let is_op = |r: &Rule| {
                matches!(
                    r,
                    Rule::add | Rule::sub | Rule::mul | Rule::div | Rule::unit
                )
            };
            let tokens = expected_tokens(e);
            let specific = rules.iter().any(|r| !is_op(r)) || !tokens.is_empty();
            // An expression could always go on (`+ - * /`, a unit): say so only when
            // nothing else was expected.
            let kept: Vec<Rule> = rules
                .iter()
                .copied()
                .filter(|r| !(specific && is_op(r)))
                .collect();
            let mut descs: Vec<&str> = kept.iter().filter_map(|r| describe(*r)).collect();
            descs.extend(tokens.iter().map(String::as_str));
            let message = if positives.is_empty() && !negatives.is_empty() {
                format!("unexpected {}", join_or(&descs))
            } else {
                format!("expected {}", join_or(&descs))
            };
            if let Some(e) = non_ascii_name(src, pos) {
                return e;
            }
            if let Some(e) = crate::lang::syntax::explain::explain(src, pos) {
                return e;
            }
            if descs.contains(&"`}`")
                && let Some(e) = second_root(src, pos, &found, span)
            {
                return e;
            }
            LangError::Syntax {
                message,
                label: format!("found {found}"),
                span,
                help: hint(&kept),
            }
        }
        ErrorVariant::CustomError { message } => LangError::Syntax {
            message: format!("the parser gave up: {message}"),
            label: "here".to_owned(),
            span,
            help: Some("simplify the script around this point".to_owned()),
        },
    }
}
