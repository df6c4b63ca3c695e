//! The BVH reader's syntax: a cursor over the text's tokens (line and column kept for every
//! diagnostic) and the HIERARCHY section, read keyword by keyword into raw joints in file
//! order (parents first). What the joints become is `bvh_read.rs`'s business.

use glam::DVec3;

use super::ImportError;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Channel {
    Position(usize),
    Rotation(usize),
}

#[derive(Debug)]
pub(super) struct RawJoint {
    pub(super) name: String,
    pub(super) parent: Option<usize>,
    pub(super) offset: DVec3,
    pub(super) channels: Vec<Channel>,
    pub(super) end_sites: Vec<DVec3>,
    pub(super) line: usize,
}

/// Walks the text token by token, tracking line and column (1-based).
pub(super) struct Cursor<'a> {
    pub(super) lines: Vec<&'a str>,
    pub(super) line: usize,
    byte: usize,
    /// Characters before `byte` on the current line, advanced with it: a column counted
    /// from the line's start for every token made a 3.9 MB line of `OFFSET`s (or of
    /// `End Site`s) quadratic, minutes for one file.
    chars: usize,
}

#[derive(Debug, Clone, Copy)]
pub(super) struct Token<'a> {
    pub(super) text: &'a str,
    pub(super) line: usize,
    pub(super) column: usize,
}

impl<'a> Cursor<'a> {
    pub(super) fn new(text: &'a str) -> Self {
        Self {
            lines: text.lines().collect(),
            line: 0,
            byte: 0,
            chars: 0,
        }
    }

    pub(super) fn end_error(&self, what: &str) -> ImportError {
        ImportError::bvh(
            self.lines.len().max(1),
            self.lines.last().map_or(1, |l| l.chars().count() + 1),
            format!("the file ends where {what} was expected"),
        )
    }

    pub(super) fn next_token(&mut self) -> Option<Token<'a>> {
        while self.line < self.lines.len() {
            let l = self.lines[self.line];
            let rest = l.get(self.byte..).unwrap_or("");
            let skip = rest.len() - rest.trim_start().len();
            let start = self.byte + skip;
            if start >= l.len() {
                self.line += 1;
                self.byte = 0;
                self.chars = 0;
                continue;
            }
            let tail = &l[start..];
            let len = tail.find(char::is_whitespace).unwrap_or(tail.len());
            let column = self.chars + rest[..skip].chars().count() + 1;
            self.byte = start + len;
            self.chars = column - 1 + tail[..len].chars().count();
            return Some(Token {
                text: &tail[..len],
                line: self.line + 1,
                column,
            });
        }
        None
    }

    pub(super) fn expect(&mut self, what: &str) -> Result<Token<'a>, ImportError> {
        self.next_token().ok_or_else(|| self.end_error(what))
    }

    pub(super) fn keyword(&mut self, word: &str) -> Result<Token<'a>, ImportError> {
        let t = self.expect(&format!("`{word}`"))?;
        if t.text.eq_ignore_ascii_case(word) {
            Ok(t)
        } else {
            Err(ImportError::bvh(
                t.line,
                t.column,
                format!("expected `{word}`, found `{}`", t.text),
            ))
        }
    }

    /// The rest of the current line (a joint name may contain spaces), without a trailing `{`.
    pub(super) fn rest_of_line(&mut self, after: Token<'a>) -> Result<(String, bool), ImportError> {
        let l = self.lines.get(self.line).copied().unwrap_or("");
        let rest = if after.line == self.line + 1 {
            l.get(self.byte..).unwrap_or("").trim()
        } else {
            ""
        };
        if after.line == self.line + 1 {
            self.chars += l.get(self.byte..).unwrap_or("").chars().count();
        }
        self.byte = l.len();
        let (name, brace) = match rest.strip_suffix('{') {
            Some(n) => (n.trim(), true),
            None => (rest, false),
        };
        if name.is_empty() {
            return Err(ImportError::bvh(
                after.line,
                after.column,
                format!("`{}` needs a name on the same line", after.text),
            ));
        }
        Ok((name.to_string(), brace))
    }

    pub(super) fn number(&mut self, what: &str) -> Result<f64, ImportError> {
        let t = self.expect(what)?;
        parse_number(t, what)
    }
}

pub(super) fn parse_number(t: Token<'_>, what: &str) -> Result<f64, ImportError> {
    match t.text.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(ImportError::bvh(
            t.line,
            t.column,
            format!("expected {what} (a finite number), found `{}`", t.text),
        )),
    }
}

fn parse_channel(t: Token<'_>) -> Result<Channel, ImportError> {
    let lower = t.text.to_ascii_lowercase();
    let axis = |c: Option<char>| match c {
        Some('x') => Some(0),
        Some('y') => Some(1),
        Some('z') => Some(2),
        _ => None,
    };
    let a = axis(lower.chars().next());
    match (a, lower.get(1..).unwrap_or("")) {
        (Some(a), "position") => Ok(Channel::Position(a)),
        (Some(a), "rotation") => Ok(Channel::Rotation(a)),
        _ => Err(ImportError::bvh(
            t.line,
            t.column,
            format!(
                "unknown channel `{}` (expected Xposition ... Zrotation)",
                t.text
            ),
        )),
    }
}

/// What the hierarchy reader expects next, for its messages.
const IN_BLOCK: &str = "`OFFSET`, `CHANNELS`, `JOINT`, `End Site` or `}`";
const AT_TOP: &str = "`ROOT` or `MOTION`";

/// Parses the HIERARCHY section into joints in file order (parents first), one keyword at a
/// time; the cursor is left after `MOTION`.
pub(super) fn parse_hierarchy(c: &mut Cursor<'_>) -> Result<Vec<RawJoint>, ImportError> {
    c.keyword("HIERARCHY")?;
    let mut h = Hierarchy::default();
    loop {
        let t = c.expect(if h.stack.is_empty() { AT_TOP } else { IN_BLOCK })?;
        let word = t.text.to_ascii_uppercase();
        let in_block = !h.stack.is_empty();
        match word.as_str() {
            "MOTION" if !in_block => {
                if h.joints.is_empty() {
                    return Err(ImportError::bvh(
                        t.line,
                        t.column,
                        "`MOTION` before any `ROOT`",
                    ));
                }
                return Ok(h.joints);
            }
            "ROOT" | "JOINT" => h.open_joint(c, t, word == "ROOT")?,
            "END" if in_block => h.open_end_site(c, t)?,
            "OFFSET" if in_block => h.offset(c)?,
            "CHANNELS" if in_block => h.channels(c, t)?,
            "}" if in_block => {
                h.stack.pop();
            }
            _ => {
                let expected = if in_block { IN_BLOCK } else { AT_TOP };
                return Err(ImportError::bvh(
                    t.line,
                    t.column,
                    format!("expected {expected}, found `{}`", t.text),
                ));
            }
        }
    }
}

/// The joints read so far and the open blocks: `Some(joint index)` for a joint, `None` for
/// an `End Site`.
#[derive(Default)]
struct Hierarchy {
    joints: Vec<RawJoint>,
    stack: Vec<Option<usize>>,
}

impl Hierarchy {
    /// `ROOT NAME {` (outside any block) or `JOINT NAME {` (inside a joint).
    fn open_joint<'a>(
        &mut self,
        c: &mut Cursor<'a>,
        t: Token<'a>,
        root: bool,
    ) -> Result<(), ImportError> {
        let in_block = !self.stack.is_empty();
        if root == in_block {
            let msg = if in_block {
                "`ROOT` inside a joint (use `JOINT`)"
            } else {
                "`JOINT` outside a `ROOT`"
            };
            return Err(ImportError::bvh(t.line, t.column, msg));
        }
        let parent = match self.stack.last() {
            Some(Some(p)) => Some(*p),
            Some(None) => {
                return Err(ImportError::bvh(
                    t.line,
                    t.column,
                    "a joint inside an `End Site`",
                ));
            }
            None => None,
        };
        let (name, brace) = c.rest_of_line(t)?;
        if !brace {
            c.keyword("{")?;
        }
        self.joints.push(RawJoint {
            name,
            parent,
            offset: DVec3::ZERO,
            channels: Vec::new(),
            end_sites: Vec::new(),
            line: t.line,
        });
        self.stack.push(Some(self.joints.len() - 1));
        Ok(())
    }

    /// `End Site {` inside a joint.
    fn open_end_site(&mut self, c: &mut Cursor<'_>, t: Token<'_>) -> Result<(), ImportError> {
        let site = c.expect("`Site`")?;
        let brace = site.text.ends_with('{');
        if !site.text.trim_end_matches('{').eq_ignore_ascii_case("site") {
            return Err(ImportError::bvh(
                site.line,
                site.column,
                format!("expected `Site`, found `{}`", site.text),
            ));
        }
        if !brace {
            c.keyword("{")?;
        }
        let Some(Some(j)) = self.stack.last().copied() else {
            return Err(ImportError::bvh(
                t.line,
                t.column,
                "an `End Site` inside an `End Site`",
            ));
        };
        self.joints[j].end_sites.push(DVec3::ZERO);
        self.stack.push(None);
        Ok(())
    }

    /// `OFFSET x y z`: of the open joint, or of the open End Site (the last site of the
    /// enclosing joint).
    fn offset(&mut self, c: &mut Cursor<'_>) -> Result<(), ImportError> {
        let v = DVec3::new(
            c.number("an OFFSET x")?,
            c.number("an OFFSET y")?,
            c.number("an OFFSET z")?,
        );
        match self.stack.last() {
            Some(Some(j)) => self.joints[*j].offset = v,
            _ => {
                if let Some(Some(j)) = self.stack.iter().rev().nth(1)
                    && let Some(site) = self.joints[*j].end_sites.last_mut()
                {
                    *site = v;
                }
            }
        }
        Ok(())
    }

    /// `CHANNELS N name...` of the open joint (at most 64; a position channel once).
    fn channels(&mut self, c: &mut Cursor<'_>, t: Token<'_>) -> Result<(), ImportError> {
        let Some(Some(j)) = self.stack.last().copied() else {
            return Err(ImportError::bvh(
                t.line,
                t.column,
                "`CHANNELS` inside an `End Site`",
            ));
        };
        let nt = c.expect("a channel count")?;
        let n = nt
            .text
            .parse::<usize>()
            .ok()
            .filter(|n| *n <= 64)
            .ok_or_else(|| {
                ImportError::bvh(
                    nt.line,
                    nt.column,
                    format!("expected a channel count (0 to 64), found `{}`", nt.text),
                )
            })?;
        let mut list = Vec::with_capacity(n);
        for _ in 0..n {
            let ct = c.expect("a channel name")?;
            let ch = parse_channel(ct)?;
            if list.contains(&ch) && matches!(ch, Channel::Position(_)) {
                return Err(ImportError::bvh(
                    ct.line,
                    ct.column,
                    format!("channel `{}` is listed twice", ct.text),
                ));
            }
            list.push(ch);
        }
        self.joints[j].channels = list;
        Ok(())
    }
}

impl Channel {
    /// The axis (0, 1, 2 for X, Y, Z) of a position channel.
    pub(super) fn position(&self) -> Option<usize> {
        match self {
            Self::Position(a) => Some(*a),
            Self::Rotation(_) => None,
        }
    }

    /// The axis of a rotation channel.
    pub(super) fn rotation(&self) -> Option<usize> {
        match self {
            Self::Rotation(a) => Some(*a),
            Self::Position(_) => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_count_characters_across_a_line_and_restart_on_the_next() {
        let mut c = Cursor::new("  ROOT é{ ü  OFFSET\n\tx  yz");
        let got: Vec<(&str, usize, usize)> = std::iter::from_fn(|| c.next_token())
            .map(|t| (t.text, t.line, t.column))
            .collect();
        assert_eq!(
            got,
            [
                ("ROOT", 1, 3),
                ("é{", 1, 8),
                ("ü", 1, 11),
                ("OFFSET", 1, 14),
                ("x", 2, 2),
                ("yz", 2, 5),
            ]
        );
    }

    #[test]
    fn a_name_read_to_the_end_of_its_line_leaves_the_next_line_counted_from_one() {
        let mut c = Cursor::new("ROOT ünï cödé {\nOFFSET 1");
        let root = c.next_token().unwrap();
        assert_eq!(
            c.rest_of_line(root).unwrap(),
            ("ünï cödé".to_string(), true)
        );
        let t = c.next_token().unwrap();
        assert_eq!((t.text, t.line, t.column), ("OFFSET", 2, 1));
    }
}
