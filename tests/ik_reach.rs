//! Targets beyond reach end where the limits let the effector come closest: on small hinge
//! chains with tight limits, the default solver's final position error is within 5 % of the
//! least error a brute-force search over the joint box finds (a grid, then a pattern search
//! from its best points), for position goals and for pose goals (whose position comes first
//! once the target is out of reach); every answer stays inside the limits, is finite and
//! does not claim success.
#![allow(clippy::unwrap_used)]

use glam::{DMat3, DQuat, DVec3};
use kinema::fk::WorldTransforms;
use kinema::ik::{Dls, IkGoal, IkSolver, StopReason, WithGoalTerms};
use kinema::pose::Pose;
use kinema::skeleton::{JointDef, JointId, JointKind, Limit, Skeleton, SkeletonBuilder};
use proptest::prelude::*;

/// One hinge of a test chain: offset from the previous joint (before its motion), axis,
/// limits.
#[derive(Debug, Clone, Copy)]
struct Hinge {
    offset: DVec3,
    axis: DVec3,
    lo: f64,
    hi: f64,
}

#[derive(Debug, Clone)]
struct Chain {
    hinges: Vec<Hinge>,
    effector: DVec3,
}

impl Chain {
    /// The effector's position and rotation for joint values `q`, written from the chain's
    /// definition (`T = Tr(o1) R1(q1) ... Tr(on) Rn(qn) Tr(effector)`), not from the library.
    fn fk(&self, q: &[f64]) -> (DVec3, DMat3) {
        let (mut p, mut r) = (DVec3::ZERO, DMat3::IDENTITY);
        for (h, &v) in self.hinges.iter().zip(q) {
            p += r * h.offset;
            r *= DMat3::from_axis_angle(h.axis, v);
        }
        (p + r * self.effector, r)
    }

    /// Upper bound of the distance from the first joint to the effector.
    fn reach(&self) -> f64 {
        self.hinges[1..]
            .iter()
            .map(|h| h.offset.length())
            .sum::<f64>()
            + self.effector.length()
    }

    /// The least position error to `t` over the joint box that a search finds: the best of a
    /// grid of about 20 000 points (`k` values per joint), refined by a pattern search (halving
    /// steps down to 1e-9 rad) from the eight best grid points and from `also` (the solver's
    /// answer). A search is not a proof of the global minimum: the solver may land in a better
    /// basin than the grid's best eight, so its answer seeds one more refinement and the
    /// reference is the least error known, never above the solver's.
    fn least_error(&self, t: DVec3, also: &[f64]) -> f64 {
        let n = self.hinges.len();
        let k = (20_000f64.powf(1.0 / n as f64) as usize).max(2);
        let err = |q: &[f64]| (self.fk(q).0 - t).length();
        let mut grid: Vec<(f64, Vec<f64>)> = Vec::new();
        let mut idx = vec![0usize; n];
        loop {
            let q: Vec<f64> = (0..n)
                .map(|d| {
                    let h = self.hinges[d];
                    h.lo + (h.hi - h.lo) * idx[d] as f64 / (k - 1) as f64
                })
                .collect();
            grid.push((err(&q), q));
            let mut d = 0;
            while d < n {
                idx[d] += 1;
                if idx[d] < k {
                    break;
                }
                idx[d] = 0;
                d += 1;
            }
            if d == n {
                break;
            }
        }
        grid.sort_by(|a, b| a.0.total_cmp(&b.0));
        grid.truncate(8);
        grid.push((err(also), also.to_vec()));
        let mut best = f64::INFINITY;
        for (mut e, mut q) in grid {
            let mut step = 0.1;
            while step > 1e-9 {
                let mut improved = false;
                for d in 0..n {
                    for s in [step, -step] {
                        let mut c = q.clone();
                        c[d] = (c[d] + s).clamp(self.hinges[d].lo, self.hinges[d].hi);
                        let ec = err(&c);
                        if ec < e {
                            (e, q, improved) = (ec, c, true);
                        }
                    }
                }
                if !improved {
                    step *= 0.5;
                }
            }
            best = best.min(e);
        }
        best
    }

    fn skeleton(&self) -> (Skeleton, Vec<JointId>) {
        let mut b = SkeletonBuilder::new("chain");
        let mut parent = b.add_root("base", DVec3::ZERO).unwrap();
        let mut ids = Vec::new();
        for (i, h) in self.hinges.iter().enumerate() {
            let def = JointDef::new(format!("j{i}"), JointKind::Hinge { axis: h.axis }, h.offset)
                .with_limits(vec![Some(Limit::new(h.lo, h.hi))]);
            parent = b.add_joint(parent, def).unwrap();
            ids.push(parent);
        }
        b.add_effector(parent, "tip", self.effector).unwrap();
        let s = b.build().unwrap();
        let ids = (0..self.hinges.len())
            .map(|i| s.find(&format!("j{i}")).unwrap())
            .collect();
        (s, ids)
    }
}

/// Solves `goal` (built for the chain's tip, from its first joint) from the zero pose with the
/// default solver; returns the joint values and the report's stop reason and claim.
fn solve(chain: &Chain, goal: impl Fn(kinema::skeleton::PointId) -> IkGoal) -> (Vec<f64>, bool) {
    let (s, ids) = chain.skeleton();
    let tip = s.find_point("tip").unwrap();
    let mut pose = Pose::rest(&s);
    let r = Dls::default()
        .solve(&s, &mut pose, &[goal(tip).from_joint(ids[0])])
        .unwrap();
    assert_eq!(r.stop, StopReason::Unreachable, "{r:?}");
    assert!(pose.limit_violations(&s, 1e-9).is_empty());
    let q: Vec<f64> = ids
        .iter()
        .map(|&id| pose.coords_all()[s.joint(id).coord_range().start])
        .collect();
    assert!(q.iter().all(|v| v.is_finite()));
    // The library's own FK agrees with the test's.
    let p = WorldTransforms::compute(&s, &pose).position(tip);
    assert!((p - chain.fk(&q).0).length() < 1e-9);
    (q, r.converged)
}

const AXES: [DVec3; 3] = [DVec3::X, DVec3::Y, DVec3::Z];

/// Three or four hinges about principal axes, links of 0.2 to 0.5 along random directions,
/// each limit 0.4 to 2.4 rad wide somewhere in [-2.5, 2.5] (tight enough to hold the chain
/// back from pointing at most targets), and a target 1.1 to 1.6 reaches away.
fn chain_and_target() -> impl Strategy<Value = (Chain, DVec3)> {
    let hinge = (
        0usize..3,
        prop::array::uniform3(-1.0f64..1.0),
        0.2f64..0.5,
        -2.5f64..2.5,
        0.4f64..2.4,
    );
    (
        prop::collection::vec(hinge, 3..=4),
        prop::array::uniform3(-1.0f64..1.0),
        1.1f64..1.6,
    )
        .prop_filter_map("degenerate direction", |(hs, dir, k)| {
            let dir = DVec3::from_array(dir);
            if dir.length() < 0.1 {
                return None;
            }
            let mut hinges = Vec::new();
            for (i, (a, o, len, mid, width)) in hs.into_iter().enumerate() {
                let o = DVec3::from_array(o);
                if o.length() < 0.1 {
                    return None;
                }
                let lo = (mid - 0.5 * width).max(-2.5);
                hinges.push(Hinge {
                    offset: if i == 0 {
                        DVec3::ZERO
                    } else {
                        o.normalize() * len
                    },
                    axis: AXES[a],
                    lo,
                    hi: lo + width,
                });
            }
            let chain = Chain {
                hinges,
                effector: DVec3::Z * 0.3,
            };
            let t = dir.normalize() * chain.reach() * k;
            Some((chain, t))
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn a_position_beyond_reach_ends_within_5_percent_of_the_least_error(
        (chain, t) in chain_and_target()
    ) {
        let (q, claimed) = solve(&chain, |tip| IkGoal::position(tip, t));
        prop_assert!(!claimed);
        let err = (chain.fk(&q).0 - t).length();
        let least = chain.least_error(t, &q);
        prop_assert!(err <= 1.05 * least, "error {err}, least {least}");
    }

    #[test]
    fn a_pose_beyond_reach_puts_its_position_first(
        (chain, t) in chain_and_target(),
        turn in prop::array::uniform3(-2.0f64..2.0),
    ) {
        let o = DQuat::from_scaled_axis(DVec3::from_array(turn));
        let (q, claimed) = solve(&chain, |tip| IkGoal::pose(tip, t, o));
        prop_assert!(!claimed);
        let err = (chain.fk(&q).0 - t).length();
        let least = chain.least_error(t, &q);
        prop_assert!(err <= 1.05 * least, "error {err}, least position error {least}");
    }
}
