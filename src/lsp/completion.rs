//! Completion by context ([`crate::lsp::context`]): joints of the skeleton in scope (in
//! poses and keys, after `ik`, `pin`, `interpolate`, `chain`), effectors first after
//! `ik` and `pin`, methods after `using` and their parameters inside its parentheses,
//! easings after `ease`, interpolation names, units right after a number, skeletons after
//! `on`, poses after `from` and in keys, and keywords. Every list comes from the
//! language's one table for it.

use lsp_types::{CompletionItem, CompletionItemKind, CompletionTextEdit, Range, TextEdit};

use crate::lang::ast::{EASING_NAMES, InterpMode, Unit};
use crate::lang::check::program::JointKindDef;
use crate::lang::syntax::keywords::KEYWORDS;
use crate::lsp::analysis::Analysis;
use crate::lsp::context::{self, Context};

/// What to offer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Offer {
    Joints {
        effectors_first: bool,
        star: bool,
    },
    Interpolations,
    Methods,
    Params,
    ContactParams,
    /// The options of `= retarget "FILE" (..)`: the one table and the contact parameters.
    RetargetOptions,
    Easings,
    Units,
    Skeletons,
    Poses {
        rest: bool,
    },
    Keywords(&'static [&'static str]),
}

const SKELETON_BODY: &[&str] = &["joint", "effector", "root", "at", "rest", "limits"];
const JOINT_TYPES: &[&str] = &["hinge", "universal", "gimbal", "free", "translational"];
const ANIMATION_BODY: &[&str] = &[
    "fps",
    "loop",
    "clamp",
    "interpolate",
    "ik",
    "pin",
    "balance",
];
const SOLVE_BODY: &[&str] = &["ik", "balance"];
const TOP: &[&str] = &["import", "let", "skeleton", "pose", "solve", "animation"];
const GOAL_OPTIONS: &[&str] = &[
    "orient",
    "weight",
    "tolerance",
    "chain",
    "using",
    "during",
    "blend",
    "auto",
];

/// The completions at byte `offset` of the document in `range_of` (which turns the
/// partial word's span into the client's range).
#[must_use]
pub fn complete(
    a: &Analysis,
    src: &str,
    offset: usize,
    range_of: impl Fn(usize, usize) -> Range,
) -> Vec<CompletionItem> {
    let ctx = context::at(src, offset);
    let range = range_of(ctx.partial_start, offset.max(ctx.partial_start));
    let offers = offers(&ctx, src);
    let mut out = Vec::new();
    for o in offers {
        items(a, &ctx, o, &mut out);
    }
    for (i, it) in out.iter_mut().enumerate() {
        it.sort_text = Some(format!("{i:05}"));
        it.text_edit = Some(CompletionTextEdit::Edit(TextEdit::new(
            range,
            it.insert_text.take().unwrap_or_else(|| it.label.clone()),
        )));
    }
    out
}

fn offers(ctx: &Context<'_>, src: &str) -> Vec<Offer> {
    if ctx.after_number {
        return vec![Offer::Units];
    }
    let prev = ctx.back(0).map_or("", |t| t.text);
    if (prev == "(" || prev == ",") && method_of(ctx).is_some() {
        return vec![Offer::Params];
    }
    if (prev == "(" || prev == ",") && in_auto(ctx) {
        return vec![Offer::ContactParams];
    }
    if (prev == "(" || prev == ",") && in_retarget(ctx) {
        return vec![Offer::RetargetOptions];
    }
    let statement_interpolate =
        |t: Option<&context::Tok<'_>>| t.is_some_and(|t| t.text == "interpolate" && t.first);
    match prev {
        "using" => return vec![Offer::Methods],
        "ease" => return vec![Offer::Easings],
        // `balance over A, B`: the support points, effectors (soles, toe tips) first.
        "ik" | "pin" | "over" => {
            return vec![Offer::Joints {
                effectors_first: true,
                star: false,
            }];
        }
        "," if in_balance_list(ctx) => {
            return vec![Offer::Joints {
                effectors_first: true,
                star: false,
            }];
        }
        "balance" => return vec![Offer::Keywords(&["over"])],
        "chain" => {
            return vec![Offer::Joints {
                effectors_first: false,
                star: false,
            }];
        }
        "interpolate" if statement_interpolate(ctx.back(0)) => {
            return vec![Offer::Joints {
                effectors_first: false,
                star: true,
            }];
        }
        "interpolate" | "path" => return vec![Offer::Interpolations],
        "on" => return vec![Offer::Skeletons],
        "from" => return vec![Offer::Poses { rest: true }],
        ":" if ctx.depth == 1 && ctx.item_keyword() == Some("animation") => {
            return vec![Offer::Poses { rest: true }];
        }
        ":" if ctx.back(2).is_some_and(|t| t.text == "joint") => {
            return vec![Offer::Keywords(JOINT_TYPES)];
        }
        _ => {}
    }
    if (prev == "*" || context::is_word(prev)) && statement_interpolate(ctx.back(1)) {
        return vec![Offer::Interpolations];
    }
    if ctx.at_line_start(src) {
        return match (ctx.item_keyword(), ctx.depth) {
            (_, 0) => vec![Offer::Keywords(TOP)],
            (Some("pose"), 1) | (Some("animation"), 2) => vec![Offer::Joints {
                effectors_first: false,
                star: false,
            }],
            (Some("animation"), 1) => vec![Offer::Keywords(ANIMATION_BODY)],
            (Some("solve"), 1) => vec![Offer::Keywords(SOLVE_BODY)],
            (Some("skeleton"), _) => vec![Offer::Keywords(SKELETON_BODY)],
            _ => vec![Offer::Keywords(KEYWORDS)],
        };
    }
    if matches!(ctx.item_keyword(), Some("solve" | "animation")) && ctx.depth >= 1 {
        return vec![Offer::Keywords(GOAL_OPTIONS), Offer::Keywords(KEYWORDS)];
    }
    vec![Offer::Keywords(KEYWORDS)]
}

/// The method of the innermost open parenthesis when it follows `using METHOD`.
fn method_of<'s>(ctx: &Context<'s>) -> Option<&'s str> {
    let &open = ctx.parens.last()?;
    let m = ctx.item.get(open.checked_sub(1)?)?;
    let u = ctx.item.get(open.checked_sub(2)?)?;
    (u.text == "using").then_some(m.text)
}

/// Whether the innermost open parenthesis is `auto(` (a `pin ... auto(..)` statement).
fn in_auto(ctx: &Context<'_>) -> bool {
    ctx.parens
        .last()
        .and_then(|&open| ctx.item.get(open.checked_sub(1)?))
        .is_some_and(|t| t.text == "auto")
}

/// Whether the cursor follows `balance over A, B,`: a list of support points.
fn in_balance_list(ctx: &Context<'_>) -> bool {
    let mut k = 0;
    while let Some(t) = ctx.back(k) {
        match t.text {
            "over" => return ctx.back(k + 1).is_some_and(|b| b.text == "balance"),
            "," => {}
            w if context::is_word(w) => {}
            _ => return false,
        }
        k += 1;
    }
    false
}

/// Whether the innermost open parenthesis follows `retarget "FILE"`.
fn in_retarget(ctx: &Context<'_>) -> bool {
    ctx.parens
        .last()
        .and_then(|&open| ctx.item.get(open.checked_sub(2)?))
        .is_some_and(|t| t.text == "retarget")
}

/// A `name: ` completion with its detail and documentation.
fn param_item(name: &str, detail: String, doc: &str) -> CompletionItem {
    let mut it = item(name, CompletionItemKind::PROPERTY, Some(detail));
    it.documentation = Some(lsp_types::Documentation::String(doc.to_owned()));
    it.insert_text = Some(format!("{name}: "));
    it
}

/// The contact parameters ([`crate::anim::CONTACT_PARAMS`]), of `auto(..)` and `retarget`.
fn contact_items(out: &mut Vec<CompletionItem>) {
    for prm in crate::anim::CONTACT_PARAMS {
        let detail = format!("{} (default {})", prm.range_text(), prm.default_text);
        out.push(param_item(prm.name, detail, prm.doc));
    }
}

/// The skeleton the cursor's item works on: `on SKELETON`, or a solve's start pose's.
fn skeleton_in_scope(a: &Analysis, ctx: &Context<'_>) -> Option<usize> {
    let p = &a.program;
    if let Some(name) = ctx.header_after("on") {
        return p.skeletons.iter().position(|s| s.name == name);
    }
    let from = ctx.header_after("from")?;
    p.poses.iter().find(|d| d.name == from).map(|d| d.skeleton)
}

fn item(label: &str, kind: CompletionItemKind, detail: Option<String>) -> CompletionItem {
    CompletionItem {
        label: label.to_owned(),
        kind: Some(kind),
        detail,
        ..CompletionItem::default()
    }
}

/// The joints (and effectors) of the skeleton in scope, effectors first when they are what
/// is asked for, after `*` when every joint may be named.
fn joint_items(
    a: &Analysis,
    ctx: &Context<'_>,
    effectors_first: bool,
    star: bool,
    out: &mut Vec<CompletionItem>,
) {
    if star {
        out.push(item(
            "*",
            CompletionItemKind::OPERATOR,
            Some("every joint".into()),
        ));
    }
    let Some(s) = skeleton_in_scope(a, ctx).and_then(|i| a.program.skeletons.get(i)) else {
        return;
    };
    let mut joints: Vec<&crate::lang::check::program::JointDef> = s.joints.iter().collect();
    if effectors_first {
        joints.sort_by_key(|j| j.kind != JointKindDef::Effector);
    }
    for j in joints {
        let kind = if j.kind == JointKindDef::Effector {
            CompletionItemKind::CONSTANT
        } else {
            CompletionItemKind::FIELD
        };
        let detail = format!("{} of `{}`, {} DOF", j.kind.name(), s.name, j.kind.dof());
        out.push(item(&j.name, kind, Some(detail)));
    }
}

/// The items of offer `o`: one arm per kind of offer, each a few lines over its table.
fn items(a: &Analysis, ctx: &Context<'_>, o: Offer, out: &mut Vec<CompletionItem>) {
    let p = &a.program;
    match o {
        Offer::Joints {
            effectors_first,
            star,
        } => joint_items(a, ctx, effectors_first, star, out),
        Offer::Interpolations => {
            for m in InterpMode::ALL {
                out.push(item(m.as_str(), CompletionItemKind::ENUM_MEMBER, None));
            }
        }
        Offer::Methods => {
            for m in &crate::ik::params::METHODS {
                let mut it = item(m.name, CompletionItemKind::FUNCTION, Some(m.doc.to_owned()));
                it.documentation = Some(lsp_types::Documentation::String(format!(
                    "parameters: {}",
                    m.param_list()
                )));
                out.push(it);
            }
        }
        Offer::Params => {
            let Some(m) = method_of(ctx).and_then(crate::ik::params::find_language_method) else {
                return;
            };
            for prm in m.params {
                let mut it = item(
                    prm.name,
                    CompletionItemKind::PROPERTY,
                    Some(format!("{} (default {})", prm.range_text(), prm.default)),
                );
                it.documentation = Some(lsp_types::Documentation::String(prm.doc.to_owned()));
                it.insert_text = Some(format!("{}: ", prm.name));
                out.push(it);
            }
        }
        Offer::ContactParams => contact_items(out),
        Offer::RetargetOptions => {
            for o in crate::retarget::RETARGET_OPTIONS {
                let detail = o.kind.describe().to_owned();
                out.push(param_item(o.name, detail, o.doc));
            }
            contact_items(out);
        }
        Offer::Easings => {
            for e in EASING_NAMES {
                out.push(item(e, CompletionItemKind::ENUM_MEMBER, None));
            }
        }
        Offer::Units => {
            for u in Unit::ALL {
                out.push(item(u.as_str(), CompletionItemKind::UNIT, None));
            }
        }
        Offer::Skeletons => {
            for s in &p.skeletons {
                out.push(item(&s.name, CompletionItemKind::CLASS, None));
            }
        }
        Offer::Poses { rest } => {
            if rest {
                out.push(item("rest", CompletionItemKind::KEYWORD, None));
            }
            for d in &p.poses {
                out.push(item(&d.name, CompletionItemKind::VARIABLE, None));
            }
        }
        Offer::Keywords(words) => {
            for w in words {
                if !out.iter().any(|i| i.label == *w) {
                    out.push(item(w, CompletionItemKind::KEYWORD, None));
                }
            }
        }
    }
}
