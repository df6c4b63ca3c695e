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
        // The fast parser gave up: pest parses the item alone, at its place.
        let padded = format!("{}{text}", " ".repeat(start));
        let parsed = if reported < MAX_REPORTED {
            reported += 1;
            Some(crate::lang::syntax::pest::parse_with_pest(&padded))
        } else {
            None
        };
        match parsed {
            Some(Ok(file)) => {
                out.items.extend(file.items);
                continue;
            }
            Some(Err(e)) if !spoiled.iter().any(|&o| o >= start && o < end) => {
                out.errors.push(*e);
            }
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
        assert_eq!(r.items.len(), 2, "{r:?}");
        assert_eq!(r.errors.len(), 2, "{r:?}");
        assert_eq!(
            r.broken,
            vec![("let", "a".to_owned()), ("pose", "p".to_owned())]
        );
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
