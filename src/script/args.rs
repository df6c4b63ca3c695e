//! Script inputs: `kinema run gen.rhai --arg legs=12 --arg name=bug` passes typed named
//! values into the script, readable as variables (`legs`) or with a default
//! (`arg("legs", 8)`).

use rhai::{Dynamic, INT};

use super::{ScriptError, ScriptErrorKind};

/// One argument's value. From text, `--arg` guesses the type: an integer, else a float, else
/// `true`/`false`, else a string; quotes force a string (`name="12"`).
#[derive(Debug, Clone, PartialEq)]
pub enum ScriptArg {
    /// A Rhai `INT`.
    Int(i64),
    /// A Rhai `FLOAT`.
    Float(f64),
    /// A bool.
    Bool(bool),
    /// A string.
    Str(String),
}

impl ScriptArg {
    /// The Rhai value.
    pub fn to_dynamic(&self) -> Dynamic {
        match self {
            Self::Int(i) => Dynamic::from(*i as INT),
            Self::Float(f) => Dynamic::from(*f),
            Self::Bool(b) => Dynamic::from(*b),
            Self::Str(s) => Dynamic::from(s.clone()),
        }
    }

    /// The type's name in messages.
    #[must_use]
    pub fn type_name(&self) -> &'static str {
        match self {
            Self::Int(_) => "int",
            Self::Float(_) => "float",
            Self::Bool(_) => "bool",
            Self::Str(_) => "string",
        }
    }

    /// Parses a value's text with the rules above.
    #[must_use]
    pub fn parse_value(text: &str) -> Self {
        let t = text.trim();
        if let Some(inner) = t
            .strip_prefix('"')
            .and_then(|r| r.strip_suffix('"'))
            .or_else(|| t.strip_prefix('\'').and_then(|r| r.strip_suffix('\'')))
        {
            return Self::Str(inner.to_string());
        }
        if let Ok(i) = t.parse::<i64>() {
            return Self::Int(i);
        }
        if let Ok(f) = t.parse::<f64>()
            && f.is_finite()
        {
            return Self::Float(f);
        }
        match t {
            "true" => Self::Bool(true),
            "false" => Self::Bool(false),
            _ => Self::Str(text.to_string()),
        }
    }
}

/// Named arguments in the order given.
pub type ScriptArgs = Vec<(String, ScriptArg)>;

/// Parses one `name=value` (`--arg`'s text).
///
/// # Errors
/// `kinema::rhai_arg` when there is no `=`, or the name is not a Rhai identifier.
pub fn parse_arg(text: &str) -> Result<(String, ScriptArg), ScriptError> {
    let Some((name, value)) = text.split_once('=') else {
        return Err(
            ScriptError::new(ScriptErrorKind::Arg, format!("`--arg {text}` has no value"))
                .with_help("write --arg name=value, e.g. --arg legs=12"),
        );
    };
    let name = name.trim();
    check_name(name)?;
    Ok((name.to_string(), ScriptArg::parse_value(value)))
}

/// Checks that `name` can be a Rhai variable: ASCII letter or `_` first, then letters,
/// digits, `_`.
///
/// # Errors
/// `kinema::rhai_arg`.
pub fn check_name(name: &str) -> Result<(), ScriptError> {
    let mut chars = name.chars();
    let ok = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
    if ok {
        Ok(())
    } else {
        Err(ScriptError::new(
            ScriptErrorKind::Arg,
            format!("`{name}` is not a valid argument name"),
        )
        .with_help("an argument name is a Rhai identifier: letters, digits and `_`, not starting with a digit"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_typed() {
        assert_eq!(ScriptArg::parse_value("12"), ScriptArg::Int(12));
        assert_eq!(ScriptArg::parse_value("-0.5"), ScriptArg::Float(-0.5));
        assert_eq!(ScriptArg::parse_value("true"), ScriptArg::Bool(true));
        assert_eq!(ScriptArg::parse_value("bug"), ScriptArg::Str("bug".into()));
        assert_eq!(
            ScriptArg::parse_value("\"12\""),
            ScriptArg::Str("12".into())
        );
        assert_eq!(ScriptArg::parse_value("inf"), ScriptArg::Str("inf".into()));
    }

    #[test]
    fn names_are_checked() {
        assert_eq!(
            parse_arg("legs=12").ok(),
            Some(("legs".to_string(), ScriptArg::Int(12)))
        );
        assert!(parse_arg("legs").is_err());
        assert!(parse_arg("1legs=2").is_err());
        assert!(parse_arg("a-b=2").is_err());
    }
}
