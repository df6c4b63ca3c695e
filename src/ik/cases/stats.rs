//! A set's numbers, as docs/ik-cases.md asks for them: the success rate and the time
//! percentiles over the reachable cases, and on the unreachable ones the NaN count, the
//! claimed successes, and two ratios of the final position error (median and max of each:
//! the acceptance is on the median): to the least error the limits allow
//! ([`super::least`], `least_*`), and to the file's lower bound `min_position_error`
//! (`bound_*`, kept for comparison: it is 15-40 % below the least error on limited chains).
//! Each ratio is one [`RatioSample`].

use super::run::Outcome;

/// The numbers of one method on one set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SetStats {
    /// All cases, reachable or not.
    pub cases: usize,
    /// Reachable cases.
    pub reachable: usize,
    /// Successes / reachable cases (NaN when there is none).
    pub success_rate: f64,
    /// Median solve time of the reachable cases (microseconds).
    pub median_us: f64,
    /// 95th percentile of the same (microseconds).
    pub p95_us: f64,
    /// Mean iterations over the reachable cases.
    pub mean_iters: f64,
    /// Answers (reachable or not) with some joint value outside its limits.
    pub outside_limits: usize,
    /// Unreachable cases.
    pub unreachable: usize,
    /// Unreachable cases that returned NaN (or whose error is not finite).
    pub nan: usize,
    /// Unreachable cases whose answer claimed success.
    pub claimed: usize,
    /// Final position error / least possible error, over the unreachable cases with a
    /// positive least error (`least_*`; >= 1 when the least error is exact: 1 is as close
    /// as the limits let the effector come).
    pub least: RatioSample,
    /// Final position error / `min_position_error`, the file's lower bound, over the
    /// unreachable cases with a positive one (`bound_*`; above 1 even for a perfect answer
    /// wherever the bound is not tight).
    pub bound: RatioSample,
}

/// A ratio `position_error / denominator` over the cases that have a positive denominator
/// and a finite error: how many, and the ratio's median and max (`None` without a case).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RatioSample {
    /// The cases in the sample.
    pub cases: usize,
    /// Median ratio over them.
    pub median: Option<f64>,
    /// Max ratio over them.
    pub max: Option<f64>,
}

impl RatioSample {
    /// The sample of `cases` that have a positive `denom` and a finite final error. A
    /// refused or NaN answer has no ratio: it is counted in [`SetStats::nan`], and left in
    /// here it would sort past every number and make the max (and maybe the median) NaN,
    /// which `--json` writes as `null`, hiding the ratios of the cases that did answer.
    fn of(cases: &[&Outcome], denom: impl Fn(&Outcome) -> Option<f64>) -> Self {
        let mut r: Vec<f64> = cases
            .iter()
            .filter(|o| o.verdict.position_error.is_finite())
            .filter_map(|o| {
                denom(o)
                    .filter(|m| *m > 0.0)
                    .map(|m| o.verdict.position_error / m)
            })
            .collect();
        r.sort_by(f64::total_cmp);
        Self {
            cases: r.len(),
            median: median(&r),
            max: r.last().copied(),
        }
    }
}

fn median(sorted: &[f64]) -> Option<f64> {
    (!sorted.is_empty()).then(|| percentile(sorted, 0.5))
}

/// The `p` quantile (0..=1) of `sorted`, linearly interpolated between ranks (NaN when empty).
#[must_use]
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = p * (sorted.len() - 1) as f64;
    let (lo, hi) = (rank.floor() as usize, rank.ceil() as usize);
    let t = rank - lo as f64;
    sorted[lo] * (1.0 - t) + sorted[hi.min(sorted.len() - 1)] * t
}

impl SetStats {
    /// The numbers of `outcomes` (one set, one method).
    #[must_use]
    pub fn of(outcomes: &[Outcome]) -> Self {
        let reach: Vec<&Outcome> = outcomes.iter().filter(|o| o.reachable).collect();
        let unreach: Vec<&Outcome> = outcomes.iter().filter(|o| !o.reachable).collect();
        let mut times: Vec<f64> = reach.iter().map(|o| o.us).collect();
        times.sort_by(f64::total_cmp);
        let ok = reach.iter().filter(|o| o.verdict.success).count();
        let per_reachable = |x: f64| {
            if reach.is_empty() {
                f64::NAN
            } else {
                x / reach.len() as f64
            }
        };
        Self {
            cases: outcomes.len(),
            reachable: reach.len(),
            success_rate: per_reachable(ok as f64),
            median_us: percentile(&times, 0.5),
            p95_us: percentile(&times, 0.95),
            mean_iters: per_reachable(reach.iter().map(|o| o.iters as f64).sum()),
            outside_limits: outcomes
                .iter()
                .filter(|o| o.error.is_none() && !o.verdict.inside_limits)
                .count(),
            unreachable: unreach.len(),
            nan: unreach
                .iter()
                .filter(|o| o.verdict.nan || !o.verdict.position_error.is_finite())
                .count(),
            claimed: unreach
                .iter()
                .filter(|o| o.claimed || o.verdict.success)
                .count(),
            least: RatioSample::of(&unreach, |o| o.least_err),
            bound: RatioSample::of(&unreach, |o| o.min_err),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ik::cases::judge::Verdict;

    fn unreachable(pos_err: f64, min_err: f64, least_err: f64) -> Outcome {
        Outcome {
            id: "u".into(),
            reachable: false,
            q: vec![0.0],
            us: 1.0,
            iters: 3,
            claimed: false,
            error: None,
            verdict: Verdict {
                position_error: pos_err,
                orientation_error: None,
                inside_limits: true,
                success: false,
                nan: false,
                balance_distance: None,
            },
            min_err: Some(min_err),
            least_err: Some(least_err),
        }
    }

    #[test]
    fn the_ratio_is_a_median_not_a_mean() {
        // Bound ratios 1.0, 1.02, 1.04 and one outlier of 3: mean 1.515, median 1.03, max 3.
        // Least ratios 1, 1, 1.5 and one case without a least error (0: left out).
        let o = [
            unreachable(2.0, 2.0, 2.0),
            unreachable(1.02, 1.0, 1.02),
            unreachable(3.0, 1.0, 2.0),
            unreachable(0.52, 0.5, 0.0),
        ];
        let s = SetStats::of(&o);
        assert_eq!((s.unreachable, s.bound.cases, s.least.cases), (4, 4, 3));
        assert!((s.bound.median.unwrap_or(0.0) - 1.03).abs() < 1e-12);
        assert_eq!(s.bound.max, Some(3.0));
        assert_eq!(s.least.median, Some(1.0));
        assert_eq!(s.least.max, Some(1.5));
        assert!(s.success_rate.is_nan());
    }

    #[test]
    fn a_refused_answer_is_counted_as_nan_not_in_the_ratios() {
        let o = [
            unreachable(1.0, 1.0, 1.0),
            unreachable(f64::NAN, 1.0, 1.0),
            unreachable(1.2, 1.0, 1.0),
        ];
        let s = SetStats::of(&o);
        assert_eq!((s.nan, s.least.cases, s.bound.cases), (1, 2, 2));
        assert_eq!(s.least.max, Some(1.2));
        assert!((s.bound.median.unwrap_or(f64::NAN) - 1.1).abs() < 1e-12);
    }

    #[test]
    fn percentiles_interpolate_between_ranks() {
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(percentile(&v, 0.5), 2.5);
        assert_eq!(percentile(&v, 0.0), 1.0);
        assert_eq!(percentile(&v, 1.0), 4.0);
        assert!(percentile(&[], 0.5).is_nan());
    }
}
