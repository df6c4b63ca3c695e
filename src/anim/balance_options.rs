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

/// Every option of `balance over ..`, in the grammar's order.
pub const BALANCE_OPTIONS: &[BalanceOptionSpec] = &[
    BalanceOptionSpec {
        name: "weight",
        unit: BalanceOptionUnit::Number,
        in_solve: true,
        in_animation: false,
        doc: "an animation's balance is solved below its pins and goals, alone on its level: \
              a weight there would do nothing",
    },
    BalanceOptionSpec {
        name: "tolerance",
        unit: BalanceOptionUnit::Length,
        in_solve: true,
        in_animation: true,
        doc: "how far outside the support the CoM's ground projection may be and count as \
              balanced (default 0.1 mm)",
    },
    BalanceOptionSpec {
        name: "priority",
        unit: BalanceOptionUnit::Level,
        in_solve: true,
        in_animation: false,
        doc: "an animation's balance is solved below its pins and goals, alone on its level: \
              a priority there would do nothing",
    },
    BalanceOptionSpec {
        name: "blend",
        unit: BalanceOptionUnit::Time,
        in_solve: false,
        in_animation: true,
        doc: "ramps the correction in after the range's start and out before its end (both \
              ramps fit in the range)",
    },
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
