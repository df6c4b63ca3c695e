//! Recovery for a file that does not parse: every syntax error is reported, and every item
//! that parses is handed on, so the checker reports its mistakes too.
//!
//! pest stops at its first error, so the file is cut into items first: an item starts at
//! an item keyword (`import`, `let`, `skeleton`, `pose`, `solve`, `animation`) at brace
//! depth 0, or at the start of an unindented line (where an item follows one whose `}` is
//! missing). Each item is parsed on its own (the fast parser, then pest for the message).
//! Braces are matched first, with indentation as the tie-breaker (as rustc does): a `{`
//! never closed is reported at the `{`, naming its construct, and the items it spoils
//! report nothing more. The names that broken items declare are handed on too, so that the
//! checker treats them as declared but unknown instead of reporting each use.
//!
//! Scripts that parse never come here ([`crate::lang::syntax::parse`] is the fast path).

use crate::lang::ast::{Item, Span};
use crate::lang::diag::LangError;
use crate::lang::position::line_col;
use crate::lang::syntax::comments::{comment_end, string_end};

/// Items whose pest re-parse is paid for (each costs the length of the text before it);
/// later broken items still poison their names but report nothing.
const MAX_REPORTED: usize = 100;

/// The items that start a top-level declaration.
const ITEM_KEYWORDS: [&str; 6] = ["import", "let", "skeleton", "pose", "solve", "animation"];

/// What a file that does not parse still gives.
#[derive(Debug, Default)]
pub struct Recovered {
    /// The items that parsed, in source order.
    pub items: Vec<Item>,
    /// Every syntax error found, in source order.
    pub errors: Vec<LangError>,
    /// `(keyword, name)` of each item that did not parse: `("skeleton", "arm")`.
    pub broken: Vec<(&'static str, String)>,
}

/// One token the recovery looks at: a word, `{` or `}`.
#[derive(Clone, Copy, Debug)]
struct Tok<'s> {
    text: &'s str,
    at: usize,
    /// The indentation (bytes of blanks) of the token's line.
    indent: usize,
    /// True when nothing but blanks precedes it on its line.
    first: bool,
}

/// Words and braces of `src`, comments and strings skipped.
fn tokens(src: &str) -> Vec<Tok<'_>> {
    let b = src.as_bytes();
    let mut out = Vec::new();
    let (mut i, mut line_start, mut first) = (0, 0, true);
    let indent_of = |ls: usize| {
        b[ls..]
            .iter()
            .take_while(|&&c| c == b' ' || c == b'\t')
            .count()
    };
    while let Some(&c) = b.get(i) {
        match c {
            b'\n' | b'\r' => {
                i += 1;
                line_start = i;
                first = true;
                continue;
            }
            b' ' | b'\t' => {
                i += 1;
                continue;
            }
            b'/' if b.get(i + 1) == Some(&b'/') => {
                i = comment_end(b, i).unwrap_or(b.len());
                continue;
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                let end = comment_end(b, i).unwrap_or(b.len()).min(b.len());
                if let Some(n) = b[i..end].iter().rposition(|&c| c == b'\n') {
                    line_start = i + n + 1;
                }
                i = end;
            }
            b'"' => i = string_end(b, i),
            b'{' | b'}' => {
                out.push(Tok {
                    text: &src[i..=i],
                    at: i,
                    indent: indent_of(line_start),
                    first,
                });
                i += 1;
            }
            c if c.is_ascii_alphanumeric() || c == b'_' => {
                let start = i;
                while b
                    .get(i)
                    .is_some_and(|&c| c.is_ascii_alphanumeric() || c == b'_')
                {
                    i += 1;
                }
                out.push(Tok {
                    text: &src[start..i],
                    at: start,
                    indent: indent_of(line_start),
                    first,
                });
            }
            _ => {
                // Other punctuation and non-ASCII text: step over one char.
                i += src[i..].chars().next().map_or(1, char::len_utf8);
            }
        }
        first = false;
    }
    out
}

/// "joint `l_elbow`", "skeleton `arm`", "the path": what the `{` at token `k` opens.
fn owner(toks: &[Tok<'_>], k: usize) -> String {
    let line_first = toks[..k].iter().rposition(|t| t.first).unwrap_or(0);
    let before = &toks[line_first..k];
    for (j, t) in before.iter().enumerate().rev() {
        let named = |kind: &str| match before.get(j + 1) {
            Some(n) if n.text != "{" && n.text != "}" => format!("{kind} `{}`", n.text),
            _ => format!("this {kind}"),
        };
        match t.text {
            "skeleton" | "root" | "joint" | "pose" | "solve" | "animation" => {
                return named(t.text);
            }
            "path" => return "the path".to_owned(),
            _ => {}
        }
    }
    "this block".to_owned()
}

/// Where a brace is, as `line:col`.
fn at(src: &str, offset: usize) -> String {
    let lc = line_col(src, offset);
    format!("{}:{}", lc.line, lc.column)
}

/// Matches braces, and reports each `{` never closed and each `}` that closes nothing.
/// A `}` that starts its line less indented than the line of the innermost open `{`
/// closes an outer block: the inner `{` is the one left open.
fn braces(src: &str, toks: &[Tok<'_>]) -> Vec<LangError> {
    let opens = toks.iter().filter(|t| t.text == "{").count();
    let closes = toks.iter().filter(|t| t.text == "}").count();
    if opens == closes {
        return Vec::new(); // Balanced: pest's message for the item says more.
    }
    let mut errors = Vec::new();
    let mut stack: Vec<usize> = Vec::new();
    let unclosed = |k: usize, end: Option<usize>| {
        let t = toks[k];
        let what = owner(toks, k);
        LangError::Brace {
            message: format!("the `{{` of {what} at {} is never closed", at(src, t.at)),
            label: "this `{` is never closed".to_owned(),
            span: Span::new(t.at, t.at + 1).into(),
            context_label: "the block must end before here".to_owned(),
            context: end.map(|e| Span::new(e, e + 1).into()),
            help: Some(format!(
                "add a `}}` indented as the line of this `{{` ({} spaces), where {what} ends",
                t.indent
            )),
        }
    };
    for (k, t) in toks.iter().enumerate() {
        match t.text {
            "{" => stack.push(k),
            "}" => {
                if t.first && opens > closes {
                    while let Some(&top) = stack.last() {
                        if toks[top].indent <= t.indent {
                            break;
                        }
                        stack.pop();
                        errors.push(unclosed(top, Some(t.at)));
                    }
                }
                if t.first
                    && opens < closes
                    && stack.last().is_some_and(|&top| toks[top].indent < t.indent)
                    && toks[k - 1].text == "}"
                    && toks[k - 1].indent == t.indent
                {
                    // Two `}` at one indentation, the second deeper than any open `{`.
                    errors.push(extra(src, t.at, Some(toks[k - 1].at)));
                    continue;
                }
                if stack.pop().is_none() {
                    errors.push(extra(src, t.at, None));
                }
            }
            w if t.first && t.indent == 0 && ITEM_KEYWORDS.contains(&w) && opens > closes => {
                // An unindented item keyword inside a block: the block is left open.
                if let Some(top) = stack.pop() {
                    errors.push(unclosed(top, Some(t.at)));
                }
                stack.clear();
            }
            _ => {}
        }
    }
    if let Some(&top) = stack.last() {
        errors.push(unclosed(top, None));
    }
    errors
}

/// An extra `}` at `offset` (`prev`: the `}` it repeats).
fn extra(src: &str, offset: usize, prev: Option<usize>) -> LangError {
    LangError::Brace {
        message: format!("extra `}}` at {}: it closes nothing", at(src, offset)),
        label: "this `}` closes nothing".to_owned(),
        span: Span::new(offset, offset + 1).into(),
        context_label: "this `}` already closes the block".to_owned(),
        context: prev.map(|p| Span::new(p, p + 1).into()),
        help: Some("remove it".to_owned()),
    }
}

/// Byte ranges of the items of `src` (and of any text before the first item).
fn item_ranges(src: &str, toks: &[Tok<'_>]) -> Vec<(usize, usize)> {
    let mut starts = vec![0];
    let mut depth = 0usize;
    for t in toks {
        match t.text {
            "{" => depth += 1,
            "}" => depth = depth.saturating_sub(1),
            // An item keyword at depth 0 or at the start of an unindented line; any word
            // starting an unindented line at depth 0 (text that is no item) too.
            w if (ITEM_KEYWORDS.contains(&w) && (depth == 0 || (t.first && t.indent == 0)))
                || (depth == 0 && t.first && t.indent == 0) =>
            {
                depth = 0;
                if t.at > 0 {
                    starts.push(t.at);
                }
            }
            _ => {}
        }
    }
    starts.push(src.len());
    starts.windows(2).map(|w| (w[0], w[1])).collect()
}

/// True when `text` holds only white space and comments.
fn blank(text: &str) -> bool {
    let mut c = crate::lang::syntax::descent::Cursor::new(text);
    c.skip();
    c.at_end()
}

/// pest parses a file's recovery may run in all (each costs the length of the text before
/// its item); past them, a broken item reports its first error only.
const MAX_PARSES: usize = 300;

/// Statements of one item blanked out (or stood in for) before the item is given up.
const MAX_STATEMENT_ERRORS: usize = 20;

/// Parses the item `src[start..end]` with pest; at each syntax error inside the item's
/// block, the statement on the error's line is reported and taken out (blanked, offsets
/// kept), and the item parsed again, so that a block with three independent mistakes
/// reports three and the rest of it is checked. A joint or effector line is not taken out
/// but stood in for by its bare declaration (`effector hand`, `joint elbow: hinge(x)`, or
/// `joint elbow: free` when its type is what is broken), so that its children and the
/// poses that name it report nothing more. The items, when the item parsed in the end.
fn statements(
    src: &str,
    start: usize,
    end: usize,
    budget: &mut usize,
) -> (Option<Vec<Item>>, Vec<LangError>) {
    let mut text = format!("{}{}", " ".repeat(start), &src[start..end]);
    let mut errors: Vec<LangError> = Vec::new();
    let mut tried_free = false;
    loop {
        *budget = budget.saturating_sub(1);
        match crate::lang::syntax::pest::parse_with_pest(&text) {
            Ok(file) => return (Some(file.items), errors),
            Err(e) => {
                let at = e.offset();
                let same_line = errors
                    .last()
                    .is_some_and(|p| line_of(&text, p.offset()) == line_of(&text, at));
                if errors.len() >= MAX_STATEMENT_ERRORS || *budget == 0 {
                    return (None, errors);
                }
                if !same_line {
                    errors.push(*e);
                    tried_free = false;
                } else if tried_free {
                    return (None, errors);
                } else {
                    tried_free = true;
                }
                let Some((from, to, stand_in)) = statement_at(&text, start, at, tried_free) else {
                    return (None, errors);
                };
                let pad = (to - from).saturating_sub(stand_in.len());
                text.replace_range(from..to, &format!("{stand_in}{}", " ".repeat(pad)));
            }
        }
    }
}

/// The byte range of the line holding `at`.
fn line_of(text: &str, at: usize) -> (usize, usize) {
    let at = at.min(text.len());
    let from = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let to = text[at..].find('\n').map_or(text.len(), |i| at + i);
    (from, to)
}

/// The statement to take out for an error at `at` of an item starting at `item`: the
/// error's line (or, at a line's closing `}`, the line before it), when it lies inside the
/// item's block and holds one whole statement. Returns its range and what stands in for
/// it (empty: blanked). `free`: a joint's type is replaced too.
fn statement_at(text: &str, item: usize, at: usize, free: bool) -> Option<(usize, usize, String)> {
    let (mut from, mut to) = line_of(text, at);
    if text[from..to].trim_start().starts_with('}') || text[from..at].trim().is_empty() && at >= to
    {
        let before = text[..from].trim_end().len();
        (from, to) = line_of(text, before.checked_sub(1)?);
    }
    // Inside the item's block, not its header line.
    if from <= item || !text[item..from].contains('{') {
        return None;
    }
    let line = &text[from..to];
    let body = line.split("//").next().unwrap_or(line);
    let count = |c: char| body.matches(c).count();
    if count('(') != count(')') || count('}') > 0 || count('{') > 1 {
        return None;
    }
    let trimmed = body.trim_start();
    let indent = &line[..line.len() - line.trim_start().len()];
    let mut words = trimmed.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'));
    let first = words.next().unwrap_or("");
    let name = words.find(|w| !w.is_empty()).unwrap_or("");
    let opens = count('{') == 1;
    let stand_in = match first {
        "joint" | "effector" | "root" if name.is_empty() => return None,
        "joint" => {
            let ty = trimmed
                .split_once(':')
                .map(|(_, rest)| rest.trim_start())
                .map(|rest| {
                    let end = rest.find(')').map_or_else(
                        || {
                            rest.find(|c: char| !c.is_ascii_alphanumeric())
                                .unwrap_or(rest.len())
                        },
                        |i| i + 1,
                    );
                    &rest[..end]
                })
                .filter(|t| !t.is_empty())
                .unwrap_or("free");
            let ty = if free {
                corrected_type(ty)
            } else {
                ty.to_owned()
            };
            format!(
                "{indent}joint {name}: {ty}{}",
                if opens { " {" } else { "" }
            )
        }
        "effector" | "root" => format!("{indent}{first} {name}{}", if opens { " {" } else { "" }),
        _ if opens => return None,
        _ => String::new(),
    };
    if stand_in.len() > to - from {
        return None;
    }
    Some((from, to, stand_in))
}

/// The joint types, as written (the grammar's `joint_type`).
const JOINT_TYPES: [&str; 5] = ["hinge", "universal", "gimbal", "free", "translational"];

/// `hing(x)` -> `hinge(x)`: the closest joint type with the same arguments, else `free`.
fn corrected_type(ty: &str) -> String {
    let word_end = ty
        .find(|c: char| !c.is_ascii_alphanumeric())
        .unwrap_or(ty.len());
    match crate::lang::suggest::closest(&ty[..word_end], JOINT_TYPES) {
        Some(t) if t != "free" => format!("{t}{}", &ty[word_end..]),
        _ => "free".to_owned(),
    }
}

/// Parses a file that [`crate::lang::syntax::parse`] refused, item by item.
#[must_use]
pub fn recover(src: &str) -> Recovered {
    let toks = tokens(src);
    let mut out = Recovered {
        errors: braces(src, &toks),
        ..Recovered::default()
    };
    let spoiled: Vec<usize> = out.errors.iter().map(LangError::offset).collect();
    let mut reported = 0;
    let mut parses = MAX_PARSES;
    for (start, end) in item_ranges(src, &toks) {
        let text = &src[start..end];
        if blank(text) {
            continue;
        }
        let cut = &src[..end];
        if let Some(item) = crate::lang::syntax::descent::parse_item(cut, start) {
            out.items.push(item);
            continue;
        }
        // The fast parser gave up: pest parses the item alone, at its place, statement by
        // statement.
        let parsed = if reported < MAX_REPORTED {
            reported += 1;
            Some(statements(src, start, end, &mut parses))
        } else {
            None
        };
        let quiet = spoiled.iter().any(|&o| o >= start && o < end);
        match parsed {
            Some((Some(items), errors)) => {
                if !quiet {
                    out.errors.extend(errors);
                }
                out.items.extend(items);
                continue;
            }
            Some((None, errors)) if !quiet => out.errors.extend(errors),
            _ => {}
        }
        let words: Vec<&str> = toks
            .iter()
            .filter(|t| t.at >= start && t.at < end)
            .take(2)
            .map(|t| t.text)
            .collect();
        if let [kw, name] = words.as_slice()
            && let Some(kw) = ITEM_KEYWORDS.iter().find(|k| *k == kw)
        {
            out.broken.push((kw, (*name).to_owned()));
        } else if let Some(first) = words.first()
            && let Some(rest) = text.trim_start().strip_prefix(*first)
            && rest.trim_start().starts_with('=')
        {
            // `name = value` without `let`: a constant meant, poisoned like one.
            out.broken.push(("let", (*first).to_owned()));
        }
    }
    out.errors.sort_by_key(LangError::offset);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn messages(src: &str) -> Vec<String> {
        recover(src)
            .errors
            .iter()
            .map(ToString::to_string)
            .collect()
    }

    #[test]
    fn every_broken_item_reports_and_the_rest_parse() {
        let src = "let a = 1,\nlet b = 2\npose p on s {\n  x = \n}\nlet c = 3\n";
        let r = recover(src);
        // The pose keeps its place: only its broken statement is blanked (recovery inside
        // blocks), so `p` is declared and only `let a` is poisoned.
        assert_eq!(r.items.len(), 3, "{r:?}");
        assert_eq!(r.errors.len(), 2, "{r:?}");
        assert_eq!(r.broken, vec![("let", "a".to_owned())]);
    }

    #[test]
    fn an_unclosed_brace_names_its_joint() {
        let src = "skeleton s {\n  root r {\n    joint a: hinge(x) at (0, 1, 0) {\n      effector e at (0, 1, 0)\n  }\n}\nlet x = 1\n";
        let m = messages(src);
        assert_eq!(
            m,
            vec!["the `{` of joint `a` at 3:36 is never closed".to_owned()]
        );
        assert_eq!(recover(src).items.len(), 1);
    }

    #[test]
    fn an_extra_brace_is_labelled() {
        let src = "skeleton s {\n  root r {\n    effector e at (0, 1, 0)\n  }\n  }\n}\nlet x = 1\n";
        assert_eq!(
            messages(src),
            vec!["extra `}` at 5:3: it closes nothing".to_owned()]
        );
    }
}
