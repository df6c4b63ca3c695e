//! Syntax errors inside a known construct, said in the construct's words: `swing: 60deg..60deg` is
//! "`swing` takes the cone's half-angle, one angle (or two for an elliptical cone)", not pest's
//! "expected `-`, `)` or `,`". The construct is read from the text before the error (the innermost
//! open `(` and the word before it, the statement's last keyword), and what it takes from the
//! tables the checker reads (units, axes, orders, interpolations, easings, the IK methods'
//! parameters). Anything not recognised keeps pest's message.

use crate::lang::ast::{AXIS_NAMES, InterpMode, RotOrder, Span, Unit};
use crate::lang::diag::LangError;
use crate::lang::suggest::did_you_mean;

/// The easings of `ease`, as written (the grammar's `easing`).
use crate::lang::syntax::ast::EASING_NAMES;

/// How far back (lines) a statement is looked for.
const MAX_LINES: usize = 20;

/// One token of the text before the error: a word (`cubic-bezier`, `in-out` included), a
/// number with its unit, or one punctuation character (`..` and `->` as one).
#[derive(Clone, Copy, Debug)]
struct Tok<'s> {
    text: &'s str,
    at: usize,
}

impl Tok<'_> {
    fn is_word(&self) -> bool {
        self.text
            .starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
    }
    fn is_number(&self) -> bool {
        self.text.starts_with(|c: char| c.is_ascii_digit())
    }
}

/// Tokens of `src[start..end]`, comments and strings left out.
fn tokens(src: &str, start: usize, end: usize) -> Vec<Tok<'_>> {
    let b = src.as_bytes();
    let mut out = Vec::new();
    let mut i = start;
    while i < end {
        let c = b[i];
        let from = i;
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        if c == b'/' && b.get(i + 1) == Some(&b'/') {
            while i < end && b[i] != b'\n' {
                i += 1;
            }
            continue;
        }
        if c == b'"' {
            i += 1;
            while i < end && b[i] != b'"' && b[i] != b'\n' {
                i += 1;
            }
            i += 1;
            continue;
        }
        let word = |x: u8| x.is_ascii_alphanumeric() || x == b'_';
        if c.is_ascii_alphabetic() || c == b'_' {
            while i < end && (word(b[i]) || (b[i] == b'-' && i + 1 < end && word(b[i + 1]))) {
                i += 1;
            }
        } else if c.is_ascii_digit() {
            while i < end && (word(b[i]) || (b[i] == b'.' && b.get(i + 1) != Some(&b'.'))) {
                i += 1;
            }
        } else if (c == b'.' && b.get(i + 1) == Some(&b'.'))
            || (c == b'-' && b.get(i + 1) == Some(&b'>'))
        {
            i += 2;
        } else {
            i += src[i..].chars().next().map_or(1, char::len_utf8);
        }
        out.push(Tok {
            text: &src[from..i.min(end)],
            at: from,
        });
    }
    out
}

/// Where the statement holding `pos` starts: its line, or an earlier one when the line
/// continues an open `(`; after the last brace before `pos` on it.
fn statement_start(src: &str, pos: usize) -> usize {
    let line_start = |p: usize| src[..p].rfind('\n').map_or(0, |i| i + 1);
    let mut start = line_start(pos);
    for _ in 0..MAX_LINES {
        let mut depth = 0i64;
        let mut low = 0i64;
        for t in tokens(src, start, pos) {
            match t.text {
                "(" => depth += 1,
                ")" => depth -= 1,
                _ => {}
            }
            low = low.min(depth);
        }
        if low >= 0 || start == 0 {
            break;
        }
        start = line_start(start - 1);
    }
    tokens(src, start, pos)
        .iter()
        .rev()
        .find(|t| t.text == "{" || t.text == "}")
        .map_or(start, |t| t.at + 1)
}

/// What the text before the error says about the construct being parsed.
struct Context<'s> {
    toks: Vec<Tok<'s>>,
    /// Index of the innermost `(` still open at the error, and of the word before it.
    paren: Option<(usize, Option<usize>)>,
    /// The last keyword outside parentheses.
    keyword: Option<&'s str>,
}

/// Statement keywords whose argument a message names.
const KEYWORDS: [&str; 13] = [
    "during",
    "blend",
    "ease",
    "interpolate",
    "chain",
    "weight",
    "tolerance",
    "orient",
    "fps",
    "pin",
    "at",
    "rest",
    "using",
];

impl<'s> Context<'s> {
    fn read(src: &'s str, pos: usize) -> Self {
        let toks = tokens(src, statement_start(src, pos), pos);
        let mut stack = Vec::new();
        let mut keyword = None;
        for (k, t) in toks.iter().enumerate() {
            match t.text {
                "(" => stack.push(k),
                ")" => {
                    stack.pop();
                }
                w if stack.is_empty() && KEYWORDS.contains(&w) => keyword = Some(t.text),
                _ => {}
            }
        }
        let paren = stack.last().map(|&k| {
            let head = k.checked_sub(1).filter(|&h| toks[h].is_word());
            (k, head)
        });
        Self {
            toks,
            paren,
            keyword,
        }
    }

    /// The word before the innermost open `(`.
    fn head(&self) -> Option<&'s str> {
        self.paren.and_then(|(_, h)| h).map(|h| self.toks[h].text)
    }

    /// Whether the paren's word follows `using` (a method's parameters).
    fn after_using(&self) -> bool {
        self.paren
            .and_then(|(_, h)| h)
            .and_then(|h| h.checked_sub(1))
            .is_some_and(|u| self.toks[u].text == "using")
    }

    /// The tokens of the current argument of the innermost `(`, and its index.
    fn argument(&self) -> (&[Tok<'s>], usize) {
        let Some((open, _)) = self.paren else {
            return (&[], 0);
        };
        let mut depth = 0;
        let (mut from, mut index) = (open + 1, 0);
        for (k, t) in self.toks.iter().enumerate().skip(open + 1) {
            match t.text {
                "(" => depth += 1,
                ")" => depth -= 1,
                "," if depth == 0 => {
                    from = k + 1;
                    index += 1;
                }
                _ => {}
            }
        }
        (&self.toks[from..], index)
    }
}

/// The end of the expression that starts at `from`: the first `,` or `)` outside
/// parentheses, or the end of the line.
fn expression_end(src: &str, from: usize) -> usize {
    let mut depth = 0i64;
    for (i, c) in src[from..].char_indices() {
        match c {
            '(' => depth += 1,
            ')' if depth == 0 => return from + i,
            ')' => depth -= 1,
            ',' if depth == 0 => return from + i,
            '\n' => return from + i,
            _ => {}
        }
    }
    src.len()
}

fn syntax(message: String, label: &str, span: (usize, usize), help: String) -> LangError {
    let (start, end) = (span.0, span.1.max(span.0 + 1));
    LangError::Syntax {
        message,
        label: label.to_owned(),
        span: Span::new(start, end).into(),
        help: Some(help),
    }
}

/// The token at `pos` (a word, a number with its unit, or one character).
fn word_at(src: &str, pos: usize) -> &str {
    let end = (pos + 200).min(src.len());
    let end = (end..=src.len())
        .find(|&e| src.is_char_boundary(e))
        .unwrap_or(src.len());
    let toks = tokens(src, pos, end);
    match toks.first() {
        Some(t) if t.at == pos => t.text,
        _ => "",
    }
}

/// A construct-named message for the syntax error at `pos` of `src`, or `None` to keep
/// pest's.
#[must_use]
pub(crate) fn explain(src: &str, pos: usize) -> Option<LangError> {
    // pest stops at the blank after a number (where a unit could have followed).
    let pos = pos + src.get(pos..)?.len() - src.get(pos..)?.trim_start_matches([' ', '\t']).len();
    let cx = Context::read(src, pos);
    let found = word_at(src, pos);
    unit_after_space(pos, &cx, found)
        .or_else(|| in_limits(src, pos, &cx))
        .or_else(|| in_call(src, pos, &cx, found))
        .or_else(|| after_keyword(pos, &cx, found))
        .or_else(|| at_line_start(src, pos, &cx, found))
        .or_else(|| punctuation(src, pos, &cx, found))
        .or_else(|| key_without_colon(src, pos, &cx, found))
}

/// `5 deg`, `90 degs`: a unit (or a misspelt one) after a space.
fn unit_after_space(pos: usize, cx: &Context<'_>, found: &str) -> Option<LangError> {
    let last = cx.toks.last()?;
    if !found.starts_with(|c: char| c.is_ascii_alphabetic()) {
        return None;
    }
    let unit = Unit::from_suffix(found).or_else(|| Unit::closest(found))?;
    if !last.is_number() || last.text.contains(|c: char| c.is_ascii_alphabetic()) {
        return None;
    }
    let glued = format!("{}{}", last.text, unit.as_str());
    let message = if Unit::from_suffix(found).is_some() {
        format!("a unit follows its number without a space: `{glued}`")
    } else {
        format!("`{found}` is no unit; did you mean `{glued}`?")
    };
    Some(syntax(
        message,
        "a number, a space, a unit",
        (last.at, pos + found.len()),
        format!(
            "write `{glued}`; units: {} (after the number, without a space)",
            Unit::listing()
        ),
    ))
}

/// Inside `limits(...)`: `swing` takes an angle (or two), `twist` a range, a hinge's limit a range.
fn in_limits(src: &str, pos: usize, cx: &Context<'_>) -> Option<LangError> {
    if cx.head()? != "limits" || cx.after_using() {
        return None;
    }
    let (arg, _) = cx.argument();
    let named = match arg {
        [name, colon, ..] if colon.text == ":" => Some(name.text),
        _ => None,
    };
    let value_at = arg
        .get(if named.is_some() { 2 } else { 0 })
        .map_or(pos, |t| t.at);
    let rest = &src[pos..expression_end(src, pos)];
    let has_range = arg.iter().any(|t| t.text == "..") || rest.contains("..");
    match named {
        Some("swing") if has_range => Some(syntax(
            "`swing` takes the cone's half-angle, one angle (or two for an elliptical cone)"
                .to_owned(),
            "a range; `swing` takes an angle",
            (value_at, expression_end(src, pos)),
            "write `swing: 60deg`: the largest angle the bone may turn away from its rest \
             direction (`swing: (60deg, 30deg)`: about x, about z); a range `lo..hi` is what \
             `twist` takes"
                .to_owned(),
        )),
        Some("twist") if !has_range => Some(syntax(
            "`twist` takes a range of angles `lo..hi`, the turn about the bone".to_owned(),
            "one angle; `twist` takes a range",
            (value_at, expression_end(src, pos)),
            "e.g. `twist: -30deg..30deg`".to_owned(),
        )),
        None if !has_range => Some(syntax(
            "`limits` takes a range `lo..hi` per coordinate".to_owned(),
            "one value; a limit is a range",
            (value_at, expression_end(src, pos)),
            "e.g. `limits(0deg..150deg)` on a hinge, two ranges on a universal joint; a free \
             joint takes `swing: ANGLE` and `twist: lo..hi`"
                .to_owned(),
        )),
        _ => None,
    }
}

/// `(0, -0.3 0)`: two values of a tuple without the `,` between them; `r = 1,`: a `,`
/// after a statement; `joint knee: hing(x)`: a joint type misspelt.
fn punctuation(src: &str, pos: usize, cx: &Context<'_>, found: &str) -> Option<LangError> {
    let end = pos + found.len().max(1);
    let prev = cx.toks.last()?;
    if cx.paren.is_some_and(|(_, head)| head.is_none())
        && (prev.is_number() || prev.is_word() || prev.text == ")")
        && (found.starts_with(|c: char| c.is_ascii_alphanumeric()) || found == "(" || found == "-")
    {
        return Some(syntax(
            "a `,` is missing between two values of `( ... )`".to_owned(),
            "a `,` is missing before this",
            (pos, end),
            "write the values of a vector or a tuple with a `,` between each two: `(0, -0.3, 0)`"
                .to_owned(),
        ));
    }
    if found == "," && cx.paren.is_none() {
        return Some(syntax(
            "a `,` does not separate statements".to_owned(),
            "remove this `,`",
            (pos, end),
            "each statement stands on its own line (or after the one before), without a `,`"
                .to_owned(),
        ));
    }
    let types = ["hinge", "universal", "gimbal", "free", "translational"];
    if prev.text == ":"
        && cx.toks.first().is_some_and(|t| t.text == "joint")
        && let Some(close) = did_you_mean(found, types)
    {
        let _ = src;
        return Some(syntax(
            format!("unknown joint type `{found}`"),
            "not a joint type",
            (pos, end),
            format!("{close} the joint types: {}", types.join(", ")),
        ));
    }
    None
}

/// What each construct written as `NAME(...)` takes.
fn takes(head: &str) -> Option<(&'static str, String)> {
    let axes = AXIS_NAMES.join(", ");
    Some(match head {
        "hinge" => (
            "`hinge` takes one axis",
            format!(
                "e.g. `hinge(x)`; an axis is {axes} or a direction such as (1, 1, 0); two axes make a `universal(x, z)` joint"
            ),
        ),
        "universal" => (
            "`universal` takes two axes",
            format!(
                "e.g. `universal(x, z)`: first about x, then about the turned z; an axis is {axes} or a direction"
            ),
        ),
        "translational" => (
            "`translational` takes one to three axes",
            format!(
                "e.g. `translational(y)` or `translational(x, z)`; an axis is {axes} or a direction"
            ),
        ),
        "gimbal" => (
            "`gimbal` takes a rotation order",
            format!(
                "orders: {}; the order lists the axes in the order the rotations are applied",
                RotOrder::NAMES.join(", ")
            ),
        ),
        "rot" => (
            "`rot` takes an axis and an angle",
            format!("e.g. `rot(x, 30deg)`; an axis is {axes} or a direction"),
        ),
        "quat" => (
            "`quat` takes four numbers, w first",
            "e.g. `quat(1, 0, 0, 0)` (w, x, y, z)".to_owned(),
        ),
        "euler" => (
            "`euler` takes a rotation order and three angles",
            format!(
                "e.g. `euler(ZXY, 10deg, 0deg, 5deg)`; orders: {}",
                RotOrder::NAMES.join(", ")
            ),
        ),
        "cubic-bezier" => (
            "`cubic-bezier` takes four numbers",
            "e.g. `cubic-bezier(0.42, 0, 0.58, 1)` (x1, y1, x2, y2, as in CSS)".to_owned(),
        ),
        _ => return None,
    })
}

/// Inside `hinge(...)`, `rot(...)`, `using METHOD(...)` and the other calls of the grammar.
fn in_call(src: &str, pos: usize, cx: &Context<'_>, found: &str) -> Option<LangError> {
    // The error at the construct's own name (pest gave the whole of `hinge(x, y)` up).
    if let Some((message, help)) = takes(found)
        && src[pos + found.len()..].starts_with('(')
    {
        let open = pos + found.len();
        let close = expression_end(src, open + 1);
        let end = if src[close..].starts_with(')') {
            close + 1
        } else {
            close
        };
        return Some(syntax(
            message.to_owned(),
            &format!("this `{found}`"),
            (pos, end),
            help,
        ));
    }
    let head = cx.head()?;
    let end = pos + found.len().max(1);
    if cx.after_using() {
        let params = crate::ik::params::find_language_method(head).map_or_else(
            || "parameters".to_owned(),
            |m| {
                let names: Vec<&str> = m.params.iter().map(|p| p.name).collect();
                format!("parameters: {}", names.join(", "))
            },
        );
        let example = crate::ik::params::find_language_method(head)
            .and_then(|m| m.params.first())
            .map_or_else(
                || "name: value".to_owned(),
                |p| format!("{}: {}", p.name, p.default),
            );
        return Some(syntax(
            format!("`using {head}(...)` takes parameters `name: value`"),
            &format!("found `{found}`"),
            (pos, end),
            format!("e.g. `using {head}({example})`; `{head}` has {params}"),
        ));
    }
    let (message, mut help) = takes(head)?;
    if head == "gimbal"
        && let Some(close) = did_you_mean(found, RotOrder::NAMES)
    {
        help = format!("{close} {help}");
    }
    Some(syntax(
        message.to_owned(),
        &format!("found `{found}`"),
        (pos, end),
        help,
    ))
}

/// After `during`, `blend`, `ease`, `interpolate`, `pin`, `fps` and the goal options.
fn after_keyword(pos: usize, cx: &Context<'_>, found: &str) -> Option<LangError> {
    let kw = cx.keyword?;
    let end = pos + found.len().max(1);
    let label = format!("found `{found}`");
    let modes = InterpMode::ALL.map(InterpMode::as_str);
    let (message, help) = match kw {
        "during" if crate::lang::ast::GOAL_OPTION_NAMES.contains(&found) => (
            format!("`{found}` cannot follow `during t0..t1`"),
            "the options of `ik` and `balance` go before `during`: e.g. `balance over l_sole, \
             r_sole tolerance 1mm during 0s..1s`"
                .to_owned(),
        ),
        "during" => (
            "`during` takes a time range `t0..t1`".to_owned(),
            "e.g. `during 0.2s..0.6s`".to_owned(),
        ),
        "blend" => (
            "`blend` takes a time, the length of the ramps in and out".to_owned(),
            "e.g. `blend 0.1s`".to_owned(),
        ),
        "ease" => (
            "`ease` takes an easing: in, out, in-out or cubic-bezier(x1, y1, x2, y2)".to_owned(),
            did_you_mean(found, EASING_NAMES).unwrap_or_else(|| {
                "e.g. `1s: wave ease in-out` or `ease cubic-bezier(0.42, 0, 0.58, 1)`".to_owned()
            }),
        ),
        "interpolate" => (
            format!(
                "`interpolate` takes a joint (or `*`) and an interpolation: {}",
                modes.join(", ")
            ),
            did_you_mean(found, modes)
                .unwrap_or_else(|| "e.g. `interpolate shoulder slerp`".to_owned()),
        ),
        "pin" => (
            "`pin` takes an effector and `during t0..t1`".to_owned(),
            "e.g. `pin l_sole during 0s..0.5s blend 0.1s`".to_owned(),
        ),
        "fps" => (
            "`fps` takes a rate in frames per second".to_owned(),
            "e.g. `fps 30`".to_owned(),
        ),
        "chain" => (
            "`chain` takes a joint: the top of the chain that may move".to_owned(),
            "e.g. `chain shoulder`".to_owned(),
        ),
        "weight" | "tolerance" | "orient" => (
            format!(
                "`{kw}` takes {}",
                match kw {
                    "weight" => "a number greater than 0",
                    "tolerance" => "a length",
                    _ => "a rotation",
                }
            ),
            format!(
                "e.g. `{}`",
                match kw {
                    "weight" => "weight 0.5",
                    "tolerance" => "tolerance 1mm",
                    _ => "orient rot(x, 90deg)",
                }
            ),
        ),
        _ => return None,
    };
    Some(syntax(message, &label, (pos, end), help))
}

/// An error at the start of a line (`}` after `blend` with nothing): the statement that
/// ended too early is on the line before; the span is its last token.
fn at_line_start(src: &str, pos: usize, cx: &Context<'_>, found: &str) -> Option<LangError> {
    // At the line's first token, or its second when the first is a word the statement
    // before took as its argument (`weight` then `ik` on the next line).
    if cx.toks.len() > 1 || cx.toks.iter().any(|t| !t.is_word()) {
        return None;
    }
    let line_start = src[..pos].rfind('\n').map_or(0, |i| i + 1);
    if cx.toks.first().is_some_and(|t| {
        t.at != line_start + (src[line_start..].len() - src[line_start..].trim_start().len())
    }) {
        return None;
    }
    let before = src[..line_start].trim_end();
    if before.is_empty() {
        return None;
    }
    let prev = Context::read(src, before.len());
    let last = prev.toks.last()?;
    if !cx.toks.is_empty() && !KEYWORDS.contains(&last.text) {
        return None;
    }
    let e = after_keyword(before.len(), &prev, found)?;
    let LangError::Syntax { message, help, .. } = e else {
        return None;
    };
    Some(LangError::Syntax {
        message,
        label: format!("`{}` ends the line without it", last.text),
        span: Span::new(last.at, last.at + last.text.len()).into(),
        help,
    })
}

/// A key without its `:` (`0.5s passing`), in an animation.
fn key_without_colon(src: &str, pos: usize, cx: &Context<'_>, found: &str) -> Option<LangError> {
    if cx.paren.is_some() {
        return None;
    }
    // The time: the token before the error, or (pest gave the key up) the one at it.
    let (time, time_at) = match cx.toks.as_slice() {
        [t] if t.is_number() => (t.text, t.at),
        [] if found.starts_with(|c: char| c.is_ascii_digit()) => (found, pos),
        _ => return None,
    };
    let after = time_at + time.len();
    let next_at = after + (src[after..].len() - src[after..].trim_start().len());
    let next = word_at(src, next_at);
    if next.is_empty() || next == ":" {
        return None;
    }
    let in_animation = src[..time_at]
        .rfind('{')
        .map(|b| &src[src[..b].rfind('\n').map_or(0, |l| l + 1)..b])
        .is_some_and(|line| line.trim_start().starts_with("animation"));
    if !in_animation {
        return None;
    }
    Some(syntax(
        format!("a key is `TIME: POSE`; a `:` follows the time `{time}`"),
        "a `:` is missing here",
        (after, next_at + next.len()),
        format!("write `{time}: {next}`"),
    ))
}
