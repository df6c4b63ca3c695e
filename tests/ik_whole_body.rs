//! The whole-body property of issue #19: for random poses inside every limit of
//! `scripts/humanoid.kin` (free shoulders, hips and head with cones and twists), the targets
//! made by FK of the pose (both soles pinned at priority 0, both hands at priority 1, each
//! position and orientation) are met by the task-priority solver from the rest pose, to the
//! bench's success criterion (1e-4 m, 1e-3 rad), and every joint of every solution is inside
//! its limits. The same solve on `benches/data/ik_whole_body.json` is judged by its own FK.
#![allow(clippy::unwrap_used)]

#[path = "ik_support/mod.rs"]
mod ik_support;

use std::path::Path;

use glam::DQuat;
use ik_support::{Rng, assert_inside, random_pose};
use kinema::fk::WorldTransforms;
use kinema::ik::cases::{CasesFile, run_file};
use kinema::ik::{IkTask, Method, PrioritySolver};
use kinema::pose::Pose;
use kinema::skeleton::Skeleton;
use proptest::prelude::*;

fn humanoid() -> Skeleton {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/humanoid.kin");
    let src = std::fs::read_to_string(path).unwrap();
    let (model, _) = kinema::lang::eval_source("humanoid.kin", &src).unwrap();
    model.skeletons[0].clone()
}

/// Solves the FK targets of a random in-limit pose drawn from `seed`; returns the largest
/// position and orientation errors.
fn solve_random(s: &Skeleton, seed: u64) -> (f64, f64) {
    let (pos, rot, _) = solve_random_diag(s, seed, &PrioritySolver::default());
    (pos, rot)
}

/// [`solve_random`], with what a miss needs to be understood: the tasks missed (name, m,
/// rad), the joints on a limit, and the root's distance from the truth's; solved by
/// `solver`.
fn solve_random_diag(s: &Skeleton, seed: u64, solver: &PrioritySolver) -> (f64, f64, String) {
    let mut rng = Rng(seed);
    let truth = random_pose(s, &mut rng);
    let world = WorldTransforms::compute(s, &truth);
    let tasks: Vec<IkTask> = [("l_sole", 0), ("r_sole", 0), ("l_hand", 1), ("r_hand", 1)]
        .iter()
        .map(|&(e, level)| {
            let p = s.find_point(e).unwrap();
            let f = world.point(p);
            IkTask::pose(p, f.translation, DQuat::from_mat3(&f.matrix3)).with_priority(level)
        })
        .collect();
    let mut pose = Pose::rest(s);
    pose.clamp_to_limits(s);
    let report = solver.solve(s, &mut pose, &tasks).unwrap();
    // The budget is the solver's own: every phase, the re-seeds included, counts in it.
    assert!(
        report.iterations <= solver.max_iterations,
        "seed {seed}: {} iterations",
        report.iterations
    );
    assert_inside(s, &pose, &format!("seed {seed}"));
    let got = WorldTransforms::compute(s, &pose);
    let (mut pos, mut rot) = (0.0f64, 0.0f64);
    for t in &tasks {
        let f = got.point(t.effector);
        let kinema::ik::TaskTarget::Pose {
            position,
            orientation,
        } = t.target
        else {
            unreachable!("every task here is a pose task");
        };
        pos = pos.max((f.translation - position).length());
        rot = rot.max(DQuat::from_mat3(&f.matrix3).angle_between(orientation));
    }
    // The report says what was measured here.
    assert_eq!(report.converged, report.tasks.iter().all(|t| t.met));
    let mut diag = String::new();
    for (t, o) in ["l_sole", "r_sole", "l_hand", "r_hand"]
        .iter()
        .zip(&report.tasks)
    {
        if !o.met {
            diag += &format!(
                " {t}:{:.1e}m/{:.1e}rad",
                o.position_error.unwrap_or(0.0),
                o.angle_error.unwrap_or(0.0)
            );
        }
    }
    let on: Vec<String> = pose
        .limit_violations(s, -1e-6)
        .iter()
        .map(|v| format!("{}[{}]", s.joint(v.joint).name(), v.coord))
        .collect();
    let root = s.joint_ids().next().unwrap();
    let dr = (got.joint(root).translation - world.joint(root).translation).length();
    diag += &format!(
        " | on limit: {} | root off {dr:.3} m | iters {} restarts {}",
        on.join(" "),
        report.iterations,
        report.restarts
    );
    (pos, rot, diag)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]
    /// What holds today: every answer is inside every limit (checked in `solve_random`) and
    /// finite, whether or not the targets were met.
    #[test]
    fn humanoid_answers_stay_inside_the_limits_and_finite(seed in any::<u64>()) {
        let s = humanoid();
        let (pos, rot) = solve_random(&s, seed);
        prop_assert!(pos.is_finite() && rot.is_finite(), "seed {seed}");
    }
}

/// The seed of case `i` of the whole-body property's sweeps.
fn sweep_seed(i: u64) -> u64 {
    i.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0x1234
}

/// Solves the cases `range` of the sweep; prints each miss (and, with `KINEMA_SWEEP_ALL`,
/// each solved case) with [`solve_random_diag`]'s diagnosis; returns how many were solved.
fn sweep(s: &Skeleton, range: std::ops::Range<u64>, solver: &PrioritySolver) -> usize {
    let mut solved = 0;
    for i in range {
        let seed = sweep_seed(i);
        let (pos, rot, diag) = solve_random_diag(s, seed, solver);
        if pos < 1e-4 && rot < 1e-3 {
            solved += 1;
            if std::env::var("KINEMA_SWEEP_ALL").is_ok() {
                println!("ok i={i}:{diag}");
            }
        } else {
            println!("miss i={i} seed={seed}:{diag}");
        }
    }
    solved
}

/// The acceptance of issue #19: the FK targets of random in-limit poses are met by
/// `PrioritySolver::default()` (its stacked damped least-squares try, then the task-priority
/// iteration, then after a miss the geometric trunk fits, `src/ik/priority/trunk_fit.rs`,
/// the analytic limb re-seeds and the trunk re-seeds, `src/ik/priority/reseed.rs`, each
/// refinement capped so that every pole and trunk sample gets its turn), every phase within
/// the solver's own budget of 400 iterations (asserted in `solve_random_diag`). Measured on
/// the seeds `i * 0x9E3779B97F4A7C15 ^ 0x1234`: 999 of i < 1000, 1000 of i in 1000..2000
/// and 1000 of 2000..3000 (`humanoid_seed_sweep` below; the miss is i = 296, the hands
/// 8.9e-3 and 2.3e-2 m short with the spine and the left clavicle on their stops and the
/// budget spent). Without the trunk fits 999, 999 and 999 (the misses i = 270, both hands
/// 8e-2 and 9.6e-2 m short, i = 1843, 1.4e-3 and 2.1e-3 m, and i = 2007, 9.3e-2 and
/// 2.1e-2 m, which the fits meet: the last three seeds of this test). Within a budget of
/// 200 the solver meets 993, 996 and 998 (985, 990 and 986 without the fits: the re-seeds
/// get 50 iterations, which the limb poles spent before the trunk re-seeds ran), 300 995,
/// 998 and 997 (988 and 993 on the first two without them); before the re-seeds 960.
/// Tried with the fits: the re-seeds from the better of the stacked and the task-priority
/// answers (`wbgeo7`'s choice; alone, without the fits, 1000, 1000 and 1000 at 400 but
/// 975, 975 and 966 at 200) 999, 1000 and 999 at 400, 991, 991 and 995 at 200; only the
/// fits' first start from the better of the two, 999, 1000, 1000 and 995, 997, 997; the
/// fits after the limb poles instead of before, 998, 1000, 999 and 985, 990, 986.
/// This test runs every 20th seed of the first two sets and the three seeds the fits newly
/// meet (103 solves, a deterministic list, not proptest's random seeds: at 99.9 % a random
/// 64-case run would fail one run in sixteen). Tried without gain before the fits, within
/// 200 iterations: the trunk re-seeds
/// before the limb poles when a trunk joint is on its stop (981 / 987); skipping the
/// task-priority iteration for the re-seeds (976 / 980); 3 or 5 stacked restarts instead
/// of 10 for a larger reserve (984 / 983); and earlier, restarting near the stuck pose
/// instead of from a fresh random one, stall counts 4/12, step caps 0.2/0.4 rad, a
/// Liégeois null-space pull toward the start or rest pose in the stacked try (gain
/// 0.02-0.2 drops `humanoid_4goals` to 77-88 %), trunk refinements of 8-60 iterations
/// instead of 15, 1 or 64 reach-checked trunk draws instead of 16. In `humanoid_balance`
/// the stacked try meets every task but not the balance in about 60 % of the cases, and the
/// one-level phase that follows (3-4 iterations) is what makes its median slower than
/// `humanoid_4goals`'.
#[test]
fn humanoid_fk_targets_of_in_limit_poses_are_solved_inside_the_limits() {
    let s = humanoid();
    for i in (0..2000).step_by(20).chain([270, 1843, 2007]) {
        let seed = sweep_seed(i);
        let (pos, rot, diag) = solve_random_diag(&s, seed, &PrioritySolver::default());
        assert!(
            pos < 1e-4 && rot < 1e-3,
            "i={i} seed {seed}: {pos:e} m, {rot:e} rad;{diag}"
        );
    }
}

/// The three 1000-seed sweeps of the property above (`i < 1000`, `1000..2000` and
/// `2000..3000`, the third one unseen by the tuning of the solver's budget shares), held to
/// 99.9 %, 99.8 % and 99.8 %; `KINEMA_SEEDS_FROM` / `KINEMA_SEEDS_TO` run one range
/// instead, held to 99.9 %, and `KINEMA_SWEEP_BUDGET` sets the solver's `max_iterations`
/// (default 400) to measure another budget. Prints each miss: the tasks missed and by how much, the joints on a limit,
/// the root's distance from the truth's, the iterations and restarts (`KINEMA_SWEEP_ALL`
/// prints the solved seeds too). Run it in release (`cargo test --release --test
/// ik_whole_body humanoid_seed_sweep -- --ignored --nocapture`, about two seconds; a debug
/// build took 48 s for the first two sets).
#[test]
#[ignore = "3000 whole-body solves: run with `cargo test --release --test ik_whole_body -- --ignored`"]
fn humanoid_seed_sweep() {
    let s = humanoid();
    let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<u64>().ok());
    let mut solver = PrioritySolver::default();
    if let Some(budget) = env("KINEMA_SWEEP_BUDGET") {
        solver.max_iterations = usize::try_from(budget).unwrap();
    }
    if let (Some(from), Some(to)) = (env("KINEMA_SEEDS_FROM"), env("KINEMA_SEEDS_TO")) {
        let solved = sweep(&s, from..to, &solver);
        println!("solved {solved} of {}", to - from);
        assert!(solved as u64 * 1000 >= 999 * (to - from), "{solved}");
        return;
    }
    let first = sweep(&s, 0..1000, &solver);
    let second = sweep(&s, 1000..2000, &solver);
    let third = sweep(&s, 2000..3000, &solver);
    println!("solved {first} of i < 1000, {second} of 1000..2000, {third} of 2000..3000");
    assert!(
        first >= 999 && second >= 998 && third >= 998,
        "{first} {second} {third}"
    );
}

/// On `benches/data/ik_whole_body.json`, judged by the file's own FK: every answer inside
/// its limits, no NaN, no unreachable case claimed; `shoulder_cone` is solved (the
/// humanoid sets' success rates are ik-bench's to report: below 100 % today).
#[test]
fn the_whole_body_cases_stay_inside_the_limits_and_never_claim_the_unreachable() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/data/ik_whole_body.json");
    let mut file = CasesFile::load(&path).unwrap();
    // Every 10th reachable case and every unreachable one, to keep the test short.
    for set in &mut file.sets {
        let mut k = 0;
        set.cases.retain(|c| {
            k += 1;
            !c.reachable || k % 10 == 0
        });
    }
    let results = run_file(&file, &[Method::Dls], 1).unwrap();
    assert_eq!(results.len(), 3);
    for r in &results {
        assert!(r.skipped.is_none(), "{}: {:?}", r.set, r.skipped);
        let st = r.stats();
        assert!(st.unreachable > 0 && st.reachable > 0, "{}", r.set);
        assert_eq!(
            (st.nan, st.claimed, st.outside_limits),
            (0, 0, 0),
            "{}",
            r.set
        );
        for o in &r.outcomes {
            assert!(
                o.error.is_none() && o.verdict.inside_limits,
                "{} {}",
                r.set,
                o.id
            );
            if r.set == "shoulder_cone" && o.reachable {
                assert!(
                    o.verdict.success,
                    "{}: {} m",
                    o.id, o.verdict.position_error
                );
            }
        }
    }
}
