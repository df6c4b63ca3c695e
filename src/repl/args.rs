//! Arguments of REPL commands: numbers with units (`0.5s`, `12f`, `30cm`), vectors
//! `(x, y, z)` and plain words, with spans into the typed line for diagnostics.
//!
//! Joint values of `:set` are not parsed here: they go through the language, exactly as a
//! pose block would read them. These are the command arguments the language has no
//! statement for (an `:ik` target, a `:key` time).

use glam::DVec3;

use super::diag::{ReplError, span};
use super::input::{TokenKind, tokens};

/// Frames per second assumed for times written in frames (`12f`) when the animation does
/// not say otherwise.
pub const DEFAULT_FPS: f64 = 30.0;

/// A number with its optional unit suffix, and where it is typed.
#[derive(Debug, Clone, PartialEq)]
struct Number {
    value: f64,
    unit: String,
    start: usize,
    end: usize,
}

fn parse_number(text: &str, offset: usize) -> Result<Number, ReplError> {
    let toks = tokens(text);
    let trimmed_start = text.len() - text.trim_start().len();
    let bad = |label: &str| ReplError::BadValue {
        message: format!("expected a number, found `{}`", text.trim()),
        span: span(
            offset + trimmed_start,
            offset + text.trim_end().len().max(trimmed_start),
        ),
        label: label.into(),
        help: None,
    };
    let (negative, tok) = match toks.as_slice() {
        [t] if t.kind == TokenKind::Number => (false, t),
        [m, t] if t.kind == TokenKind::Number && &text[m.range.clone()] == "-" => (true, t),
        _ => return Err(bad("not a number")),
    };
    let lexeme = &text[tok.range.clone()];
    let digits_end = lexeme
        .char_indices()
        .find(|&(i, c)| c.is_ascii_alphabetic() && !is_exponent(lexeme, i))
        .map_or(lexeme.len(), |(i, _)| i);
    let value: f64 = lexeme[..digits_end]
        .parse()
        .map_err(|_| bad("not a number"))?;
    Ok(Number {
        value: if negative { -value } else { value },
        unit: lexeme[digits_end..].to_string(),
        start: offset + toks.first().map_or(0, |t| t.range.start),
        end: offset + tok.range.end,
    })
}

/// Whether the `e` at byte `i` of a number lexeme is an exponent (followed by a digit or a
/// sign and a digit), not the start of a unit.
fn is_exponent(lexeme: &str, i: usize) -> bool {
    let rest = &lexeme.as_bytes()[i..];
    matches!(rest.first(), Some(b'e' | b'E'))
        && match rest.get(1) {
            Some(b'+' | b'-') => rest.get(2).is_some_and(u8::is_ascii_digit),
            Some(d) => d.is_ascii_digit(),
            None => false,
        }
}

/// A length in metres: a bare number is metres; `m`, `cm`, `mm` convert.
///
/// # Errors
/// Not a number, or a unit that is not a length (an angle where a length belongs).
pub fn parse_length(text: &str, offset: usize) -> Result<f64, ReplError> {
    let n = parse_number(text, offset)?;
    let scale = match n.unit.as_str() {
        "" | "m" => 1.0,
        "cm" => 0.01,
        "mm" => 0.001,
        other => {
            return Err(wrong_unit(
                &n,
                other,
                "length",
                "metres, or carry `m`, `cm` or `mm`",
            ));
        }
    };
    finite(n.value * scale, n.start, n.end)
}

/// `expected a WHAT, found a number in `UNIT``, with the units a WHAT takes as help.
fn wrong_unit(n: &Number, unit: &str, what: &str, takes: &str) -> ReplError {
    ReplError::BadValue {
        message: format!("expected a {what}, found a number in `{unit}`"),
        span: span(n.start, n.end),
        label: format!("not a {what}"),
        help: Some(format!("{what}s are {takes}")),
    }
}

/// A time in seconds: a bare number is seconds; `s`, `ms` convert, `f` counts frames at `fps`.
///
/// # Errors
/// Not a number, a unit that is not a time, or a negative time.
pub fn parse_time(text: &str, offset: usize, fps: f64) -> Result<f64, ReplError> {
    let n = parse_number(text, offset)?;
    let seconds = match n.unit.as_str() {
        "" | "s" => n.value,
        "ms" => n.value * 1e-3,
        "f" => n.value / fps,
        other => {
            return Err(wrong_unit(
                &n,
                other,
                "time",
                "seconds, or carry `s`, `ms` or `f` (frames)",
            ));
        }
    };
    if seconds < 0.0 {
        return Err(ReplError::BadValue {
            message: "a keyframe time cannot be negative".into(),
            span: span(n.start, n.end),
            label: "negative".into(),
            help: None,
        });
    }
    finite(seconds, n.start, n.end)
}

fn finite(v: f64, start: usize, end: usize) -> Result<f64, ReplError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ReplError::BadValue {
            message: "the number is too large".into(),
            span: span(start, end),
            label: "not finite".into(),
            help: None,
        })
    }
}

/// A position `(x, y, z)` in metres (each component a length).
///
/// # Errors
/// Missing parentheses, not three components, or a component that is not a length.
pub fn parse_vec3(text: &str, offset: usize) -> Result<DVec3, ReplError> {
    let lead = text.len() - text.trim_start().len();
    let body = text.trim();
    let inner = body
        .strip_prefix('(')
        .and_then(|b| b.strip_suffix(')'))
        .ok_or_else(|| ReplError::BadValue {
            message: format!("expected a position `(x, y, z)`, found `{body}`"),
            span: span(offset + lead, offset + lead + body.len()),
            label: "not a vector".into(),
            help: Some("write three lengths in parentheses: `(0.4, 1.5, 0.2)`".into()),
        })?;
    let mut at = offset + lead + 1;
    let mut out = Vec::with_capacity(3);
    for part in inner.split(',') {
        out.push(parse_length(part, at)?);
        at += part.len() + 1;
    }
    match out.as_slice() {
        &[x, y, z] => Ok(DVec3::new(x, y, z)),
        _ => Err(ReplError::BadValue {
            message: format!("a position has 3 components, found {}", out.len()),
            span: span(offset + lead, offset + lead + body.len()),
            label: "here".into(),
            help: Some("write three lengths in parentheses: `(0.4, 1.5, 0.2)`".into()),
        }),
    }
}

/// `WORD` and the byte offset where it starts, after skipping white space, with the rest.
#[must_use]
pub fn split_word(text: &str) -> (&str, usize, &str) {
    let lead = text.len() - text.trim_start().len();
    let rest = &text[lead..];
    let end = rest.find(char::is_whitespace).unwrap_or(rest.len());
    (&rest[..end], lead, &rest[end..])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lengths_times_vectors() {
        assert_eq!(parse_length(" 30cm", 0).unwrap(), 0.3);
        assert_eq!(parse_length("-2", 0).unwrap(), -2.0);
        assert_eq!(parse_length("1.5e-1", 0).unwrap(), 0.15);
        assert_eq!(parse_time("250ms", 0, 30.0).unwrap(), 0.25);
        assert_eq!(parse_time("15f", 0, 30.0).unwrap(), 0.5);
        assert_eq!(parse_time("2", 0, 30.0).unwrap(), 2.0);
        assert_eq!(
            parse_vec3(" (0.4, 150cm, -0.2)", 0).unwrap(),
            DVec3::new(0.4, 1.5, -0.2)
        );
    }

    #[test]
    fn errors_point_at_the_component() {
        let e = parse_vec3("(0.4, 30deg, 0)", 10).unwrap_err();
        let ReplError::BadValue { span, message, .. } = e else {
            panic!("{e:?}")
        };
        assert_eq!((span.offset(), span.len()), (16, 5), "{message}");
        assert!(parse_vec3("(1, 2)", 0).is_err());
        assert!(parse_vec3("1, 2, 3", 0).is_err());
        assert!(parse_time("-1s", 0, 30.0).is_err());
        assert!(parse_time("1deg", 0, 30.0).is_err());
        assert!(parse_length("1e999", 0).is_err());
        assert!(parse_length("abc", 0).is_err());
    }

    #[test]
    fn words() {
        assert_eq!(split_word("  hand -> (1,2,3)"), ("hand", 2, " -> (1,2,3)"));
        assert_eq!(split_word(""), ("", 0, ""));
    }
}
