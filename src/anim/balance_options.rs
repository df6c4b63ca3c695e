//! The one table of `balance over ..` options ([`BALANCE_OPTIONS`]): which a solve's
//! balance takes, which an animation's balance (`balance over .. during`, a
//! [`super::BalanceTrack`]) takes, and why an animation's refuses the others. The language's
//! checker, the REPL (which writes the language) and Rhai's `a.balance(..)` all read it, so
//! no option is accepted in one place and ignored in another.

/// What an option of `balance over ..` measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BalanceOptionUnit {
    /// A length in metres (`1mm` in the language, a number of metres in Rhai).
    Length,
    /// A time in seconds (`0.2s`, `6f`; a number of seconds in Rhai).
    Time,
    /// A plain positive number.
    Number,
    /// A whole priority level.
    Level,
}

/// One option of `balance over ..`: the row of [`BALANCE_OPTIONS`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BalanceOptionSpec {
    /// The name as written: `tolerance`.
    pub name: &'static str,
    /// What it measures.
    pub unit: BalanceOptionUnit,
    /// Whether a solve's `balance over ..` takes it.
    pub in_solve: bool,
    /// Whether an animation's `balance over .. during` takes it.
    pub in_animation: bool,
    /// What it does (for an option an animation refuses: why it would do nothing there).
    pub doc: &'static str,
}

impl BalanceOptionSpec {
    const fn new(
        name: &'static str,
        unit: BalanceOptionUnit,
        (in_solve, in_animation): (bool, bool),
        doc: &'static str,
    ) -> Self {
        Self {
            name,
            unit,
            in_solve,
            in_animation,
            doc,
        }
    }
}

/// Why `weight` and `priority` are refused in an animation.
const ALONE: &str = "an animation's balance is solved below its pins and goals, alone on its \
                     level: it would do nothing there";
const TOLERANCE: &str = "how far outside the support the CoM's ground projection may be and \
                         count as balanced (default 0.1 mm)";
const BLEND: &str = "ramps the correction in after the range's start and out before its end \
                     (both ramps fit in the range)";

/// Every option of `balance over ..`, in the grammar's order: (in a solve, in an animation).
pub const BALANCE_OPTIONS: &[BalanceOptionSpec] = &[
    BalanceOptionSpec::new("weight", BalanceOptionUnit::Number, (true, false), ALONE),
    BalanceOptionSpec::new(
        "tolerance",
        BalanceOptionUnit::Length,
        (true, true),
        TOLERANCE,
    ),
    BalanceOptionSpec::new("priority", BalanceOptionUnit::Level, (true, false), ALONE),
    BalanceOptionSpec::new("blend", BalanceOptionUnit::Time, (false, true), BLEND),
];

/// The row named `name`, if any.
#[must_use]
pub fn balance_option(name: &str) -> Option<&'static BalanceOptionSpec> {
    BALANCE_OPTIONS.iter().find(|o| o.name == name)
}

/// The names of the options an animation's balance takes, comma-separated: `tolerance, blend`.
#[must_use]
pub fn animation_balance_options() -> String {
    BALANCE_OPTIONS
        .iter()
        .filter(|o| o.in_animation)
        .map(|o| o.name)
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_answers_by_name() {
        assert_eq!(animation_balance_options(), "tolerance, blend");
        assert!(balance_option("weight").is_some_and(|o| !o.in_animation && o.in_solve));
        assert!(balance_option("blend").is_some_and(|o| o.in_animation && !o.in_solve));
        assert!(balance_option("nope").is_none());
        for o in BALANCE_OPTIONS {
            assert!(o.in_solve || o.in_animation, "{}", o.name);
        }
    }
}
