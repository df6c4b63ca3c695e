//! Joint-name rules and "did you mean" suggestions.

/// Checks the file rules for joint and effector names (CONVENTIONS.md, Files): non-empty, at
/// most 63 bytes, no white space and none of `[ ] . : /`, so every DCC tool keeps the name.
///
/// # Errors
/// The reason, as a short phrase.
pub fn validate_name(name: &str) -> Result<(), &'static str> {
    if name.is_empty() {
        return Err("a name cannot be empty");
    }
    if name.len() > 63 {
        return Err("a name has at most 63 bytes");
    }
    if name.chars().any(char::is_whitespace) {
        return Err("a name cannot contain white space");
    }
    if name
        .chars()
        .any(|c| matches!(c, '[' | ']' | '.' | ':' | '/'))
    {
        return Err("a name cannot contain `[`, `]`, `.`, `:` or `/`");
    }
    if name.chars().any(char::is_control) {
        return Err("a name cannot contain control characters");
    }
    Ok(())
}

/// Edit distance between `a` and `b` in chars, as rustc's suggestions count it: insertions,
/// deletions, substitutions and transpositions of two neighbours (`idel` -> `idle`) cost one
/// each, and letters that differ only in case match (`CCD` -> `ccd` costs nothing). The one
/// edit distance of the project: the language's and the REPL's suggestions use it too.
#[must_use]
pub fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().flat_map(char::to_lowercase).collect();
    let b: Vec<char> = b.chars().flat_map(char::to_lowercase).collect();
    // Three rows of the optimal-string-alignment table: before last, last, current.
    let mut before: Vec<usize> = vec![0; b.len() + 1];
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for (i, &ca) in a.iter().enumerate() {
        cur[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != cb);
            let mut d = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
            if i > 0 && j > 0 && ca == b[j - 1] && a[i - 1] == cb {
                d = d.min(before[j - 1] + 1);
            }
            cur[j + 1] = d;
        }
        std::mem::swap(&mut before, &mut prev);
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

/// Up to three candidates closest to `name`, within an edit distance of a third of the
/// longer name (at least 1, at most 3), nearest first; ties keep the candidates' order.
#[must_use]
pub fn closest_names<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Vec<String> {
    let mut scored: Vec<(usize, &str)> = candidates
        .into_iter()
        .filter_map(|c| {
            let d = edit_distance(name, c);
            let bound = (name.chars().count().max(c.chars().count()) / 3).clamp(1, 3);
            (d <= bound).then_some((d, c))
        })
        .collect();
    scored.sort_by_key(|&(d, _)| d);
    scored
        .into_iter()
        .take(3)
        .map(|(_, c)| c.to_string())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances() {
        assert_eq!(edit_distance("elbow", "elbow"), 0);
        assert_eq!(edit_distance("elbw", "elbow"), 1);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("idel", "idle"), 1);
        assert_eq!(edit_distance("r_hpi", "r_hip"), 1);
        assert_eq!(edit_distance("CCD", "ccd"), 0);
        assert_eq!(edit_distance("ab", "ba"), 1);
        assert_eq!(edit_distance("abc", "ca"), 3);
    }

    #[test]
    fn suggestions() {
        let names = ["elbow", "wrist", "shoulder", "elbow_r"];
        assert_eq!(closest_names("elbw", names), vec!["elbow"]);
        assert_eq!(closest_names("Wrist", names), vec!["wrist"]);
        assert!(closest_names("pelvis", names).is_empty());
    }

    #[test]
    fn name_rules() {
        assert!(validate_name("left_knee").is_ok());
        assert!(validate_name("").is_err());
        assert!(validate_name("a b").is_err());
        assert!(validate_name("arm.L").is_err());
        assert!(validate_name("a:b").is_err());
        assert!(validate_name(&"x".repeat(64)).is_err());
        assert!(validate_name(&"x".repeat(63)).is_ok());
    }
}
