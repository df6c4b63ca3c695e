//! Counts in messages: `1 iteration`, `2 iterations`. Every message that prints a count with
//! a noun goes through [`count`], so no "1 iterations" slips through.

/// `n` and `noun`, plural when `n != 1`: `count(1, "effector")` is `1 effector`. The plural
/// adds `s` (`es` after `s`, `x`, `ch`, `sh`); see [`count_irregular`] for other nouns.
#[must_use]
pub fn count(n: usize, noun: &str) -> String {
    if n == 1 {
        return format!("1 {noun}");
    }
    let suffix = if ["s", "x", "ch", "sh"].iter().any(|e| noun.ends_with(e)) {
        "es"
    } else {
        "s"
    };
    format!("{n} {noun}{suffix}")
}

/// `n` and `one` or `many`: `count_irregular(2, "vertex", "vertices")`.
#[must_use]
pub fn count_irregular(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn singular_and_plural() {
        assert_eq!(count(1, "iteration"), "1 iteration");
        assert_eq!(count(0, "iteration"), "0 iterations");
        assert_eq!(count(2, "effector"), "2 effectors");
        assert_eq!(count(2, "match"), "2 matches");
        assert_eq!(count_irregular(2, "vertex", "vertices"), "2 vertices");
        assert_eq!(count_irregular(1, "vertex", "vertices"), "1 vertex");
    }
}
