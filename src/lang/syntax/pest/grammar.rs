//! The pest grammar's generated parser and the small helpers every lowering file shares
//! (spans, identifiers, skipping keyword pairs). The lowering files use this one; it uses
//! none of them.

use pest::iterators::Pair;

use crate::lang::syntax::span::{Ident, Span};

/// The generated parser for `grammar/kinema.pest`.
#[derive(pest_derive::Parser)]
#[grammar = "../grammar/kinema.pest"]
pub struct KinemaParser;

pub(crate) type P<'i> = Pair<'i, Rule>;

/// The byte span of a pair.
pub(crate) fn span_of(p: &P<'_>) -> Span {
    let s = p.as_span();
    Span::new(s.start(), s.end())
}

/// An identifier pair as an [`Ident`].
pub(crate) fn ident(p: &P<'_>) -> Ident {
    Ident {
        name: p.as_str().to_owned(),
        span: span_of(p),
    }
}

/// True for the keyword rules, which carry no information past parsing.
pub(crate) fn is_keyword(rule: Rule) -> bool {
    use Rule::*;
    matches!(
        rule,
        kw_import
            | kw_let
            | kw_skeleton
            | kw_root
            | kw_joint
            | kw_effector
            | kw_at
            | kw_rest
            | kw_limits
            | kw_swing
            | kw_twist
            | kw_hinge
            | kw_universal
            | kw_gimbal
            | kw_free
            | kw_translational
            | kw_pose
            | kw_on
            | kw_from
            | kw_solve
            | kw_ik
            | kw_orient
            | kw_weight
            | kw_tolerance
            | kw_chain
            | kw_using
            | kw_animation
            | kw_fps
            | kw_loop
            | kw_clamp
            | kw_interpolate
            | kw_ease
            | kw_pin
            | kw_during
            | kw_blend
            | kw_auto
            | kw_path
            | kw_quat
            | kw_rot
            | kw_euler
            | kw_cubic_bezier
            | kw_generate
            | kw_retarget
            | kw_mass
            | kw_com
            | kw_balance
            | kw_over
            | kw_priority
    )
}

/// The children of a pair without its keyword pairs.
pub(crate) fn children<'i>(p: P<'i>) -> impl Iterator<Item = P<'i>> {
    p.into_inner().filter(|c| !is_keyword(c.as_rule()))
}

/// Takes the next child; the grammar guarantees it exists.
pub(crate) fn next<'i>(it: &mut impl Iterator<Item = P<'i>>, rule: &str) -> P<'i> {
    match it.next() {
        Some(p) => p,
        None => unreachable!("grammar rule `{rule}` has fewer children than the parser expects"),
    }
}
