//! A linear pre-scan that refuses nesting deeper than [`crate::lang::syntax::limits`] allows,
//! before the recursive-descent parser sees the input.

use crate::lang::ast::Span;
use crate::lang::diag::LangError;
use crate::lang::syntax::comments::{comment_end, string_end};
use crate::lang::syntax::limits::{MAX_BRACE_DEPTH, MAX_PAREN_DEPTH, MAX_UNARY_RUN};

/// The bytes the scan acts on: comment and string openers, brackets, minus.
static SPECIAL: [bool; 256] = {
    let mut t = [false; 256];
    let mut k = 0;
    let special = b"/\"(){}-";
    while k < special.len() {
        t[special[k] as usize] = true;
        k += 1;
    }
    t
};

/// Scans `src` once, skipping comments and strings, and reports the first place where
/// parentheses, braces or a run of unary minus signs nest too deeply.
///
/// # Errors
/// A `kinema::nesting` diagnostic at the bracket that crosses the limit.
pub fn check_nesting(src: &str) -> Result<(), Box<LangError>> {
    let b = src.as_bytes();
    let (mut parens, mut braces, mut minus_run) = (0usize, 0usize, 0usize);
    let mut i = 0;
    let too_deep = |what, limit, at: usize| {
        Box::new(LangError::Nesting {
            what,
            limit,
            span: Span::new(at, at + 1).into(),
        })
    };
    while let Some(&c) = b.get(i) {
        if !SPECIAL[usize::from(c)] {
            // Most bytes are names, digits and spaces: with no run of minus signs open
            // they change nothing, so step over all of them at once.
            if minus_run == 0 {
                let rest = &b[i..];
                i += rest
                    .iter()
                    .position(|&c| SPECIAL[usize::from(c)])
                    .unwrap_or(rest.len());
            } else {
                if !c.is_ascii_whitespace() {
                    minus_run = 0;
                }
                i += 1;
            }
            continue;
        }
        match c {
            b'/' if comment_end(b, i).is_some() => {
                i = comment_end(b, i).unwrap_or(b.len());
                continue;
            }
            b'"' => {
                i = string_end(b, i);
                minus_run = 0;
                continue;
            }
            b'(' => {
                parens += 1;
                if parens > MAX_PAREN_DEPTH {
                    return Err(too_deep("parentheses", MAX_PAREN_DEPTH, i));
                }
            }
            b')' => parens = parens.saturating_sub(1),
            b'{' => {
                braces += 1;
                if braces > MAX_BRACE_DEPTH {
                    return Err(too_deep("braces", MAX_BRACE_DEPTH, i));
                }
            }
            b'}' => braces = braces.saturating_sub(1),
            b'-' => {
                minus_run += 1;
                if minus_run > MAX_UNARY_RUN {
                    return Err(too_deep("minus signs", MAX_UNARY_RUN, i));
                }
            }
            _ => {}
        }
        if c != b'-' && !c.is_ascii_whitespace() {
            minus_run = 0;
        }
        i += 1;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_shallow_and_refuses_deep() {
        assert!(check_nesting("let a = ((1))").is_ok());
        assert!(check_nesting(&"(".repeat(100_000)).is_err());
        assert!(check_nesting(&"{".repeat(super::MAX_BRACE_DEPTH + 1)).is_err());
        assert!(check_nesting(&"- ".repeat(1000)).is_err());
        // Brackets inside comments and strings do not count.
        let commented = format!("// {}\nlet a = 1", "(".repeat(1000));
        assert!(check_nesting(&commented).is_ok());
        let block = format!("/* {} */ import \"{}\"", "{".repeat(5000), "(".repeat(5000));
        assert!(check_nesting(&block).is_ok());
    }
}
