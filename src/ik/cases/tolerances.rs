//! The tolerances the bench gives the solvers' goals: a fixed fraction of the cases file's
//! success criterion ([`CRITERION_FRACTION`]), so that a solve stops where it is judged a
//! success, not at the library's default (1e-5 m, 1e-4 rad) whatever the file asks.

use super::format::Criterion;
use crate::ik::MethodConfig;

/// The fraction of the criterion's tolerances each goal is given. Every solver stops on
/// `error <= tolerance`, measured with the library's FK, and the judge accepts
/// `error < criterion`, measured with its own (`judge.rs`); the two agree to rounding (at
/// most 1.6e-15 m and 7e-16 rad on the chains of both shipped files), so any fraction
/// below 1 makes a solve that stops a success, and each step down only buys iterations. 0.9
/// leaves a tenth of the criterion (1e-5 m at the default 1e-4 m), ten orders of magnitude
/// above that rounding.
///
/// Measured with every method on `benches/data/ik_cases.json` and `ik_whole_body.json`, on
/// copies of both with criteria of 1e-7 m / 1e-5 rad and 1e-2 m / 1e-2 rad, and on 600
/// held-out reachable cases per whole-body set (`examples/ik_cases_gen.rs`, another seed):
/// the fractions 0.1, 0.25, 0.5, 0.9, 0.99 and 1 meet the same cases on every set, but for
/// one case each of two sets of the shipped files: `jt` meets one more of `arm7_pose` at
/// 0.99 and 1, and the task-priority solver misses `humanoid_balance-0034` at 0.5 alone,
/// spending its whole budget there (a case at the budget's edge whose outcome follows the
/// solver's path, whose thresholds scale with the tolerances, not the margin). 0.1 repeats
/// the old fixed tolerances' results. From 0.5 to 0.9 `dls` saves up to 0.1 iterations a
/// case, `jt` and `ccd` 1 to 5.
pub const CRITERION_FRACTION: f64 = 0.9;

/// The tolerances of every goal of one method's solves (metres or chain units, radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalTolerances {
    /// Position tolerance of each goal (and the balance goal's distance from its support).
    pub position: f64,
    /// Orientation tolerance of each pose goal.
    pub orientation: f64,
}

impl GoalTolerances {
    /// [`CRITERION_FRACTION`] of `crit`'s tolerances; an explicit `tolerance` of `config`
    /// (`--param tolerance=...`) replaces the position tolerance as given, without the
    /// fraction: the user asked for that number.
    #[must_use]
    pub fn of(crit: &Criterion, config: &MethodConfig) -> Self {
        Self {
            position: config
                .tolerance()
                .unwrap_or(CRITERION_FRACTION * crit.position_tolerance),
            orientation: CRITERION_FRACTION * crit.orientation_tolerance,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ik::{Method, ParamValue};

    #[test]
    fn the_goals_get_a_fraction_of_the_criterion_unless_a_tolerance_is_given() {
        let crit = Criterion {
            position_tolerance: 1e-7,
            orientation_tolerance: 1e-5,
            ..Criterion::default()
        };
        let mut config = MethodConfig::new(Method::Dls);
        let t = GoalTolerances::of(&crit, &config);
        assert_eq!(
            (t.position, t.orientation),
            (CRITERION_FRACTION * 1e-7, CRITERION_FRACTION * 1e-5)
        );
        assert!(t.position < 1e-7 && t.orientation < 1e-5);
        config.set("tolerance", ParamValue::Number(1e-3)).unwrap();
        let t = GoalTolerances::of(&crit, &config);
        assert_eq!(
            (t.position, t.orientation),
            (1e-3, CRITERION_FRACTION * 1e-5)
        );
    }
}
