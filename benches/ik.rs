//! Criterion benchmarks of the IK solvers on the vendored `benches/data/ik_cases.json`: the
//! time of the solve call alone (setting the target and resetting the pose to `q0` are outside
//! the measurement), cycling over the reachable cases of a set.
//!
//! - group `dls`: the default solver on every set (`dls/planar3`, ..., `dls/slider_arm`);
//! - groups `arm7`, `leg6`, `tentacle40`: every other method that can express the set;
//! - from `benches/data/ik_whole_body.json` (`ik-cases/2`): `dls/shoulder_cone`, and group
//!   `priority`, the task-priority solver on the multi-goal sets (`priority/humanoid_4goals`,
//!   `priority/humanoid_balance`), as `kinema ik-bench` runs them.
//!
//! Every goal keeps the library's default tolerances (1e-5 m, 1e-4 rad: what a script's
//! solve gets), where `kinema ik-bench` gives them 0.9 of the file's criterion
//! (`kinema::ik::cases::GoalTolerances`), so these times are of solves that go further.
//!
//! Short runs, as on a shared machine:
//! `cargo bench --bench ik -- --warm-up-time 1 --measurement-time 3 '^dls/'`.

use std::path::Path;
use std::time::{Duration, Instant};

use criterion::{
    BenchmarkGroup, Criterion, criterion_group, criterion_main, measurement::WallTime,
};
use kinema::ik::cases::{PreparedSet, prepare_sets};
use kinema::ik::{IkSolver, Method, PrioritySolver};
use kinema::pose::Pose;

/// The iteration budget of every solver here: the case files' (`success.max_iterations`),
/// which `kinema ik-bench` gives them.
const BUDGET: usize = 200;

/// Benches `solver` on the reachable cases of `set` as `group/name`; skips a method that
/// cannot express the set (two-bone on a 40-DOF chain, FABRIK on a slide, ...).
fn bench_solver(
    group: &mut BenchmarkGroup<'_, WallTime>,
    name: &str,
    set: &mut PreparedSet,
    solver: &(dyn IkSolver + Send + Sync),
) {
    let reachable: Vec<usize> = (0..set.cases.len())
        .filter(|&i| set.cases[i].reachable)
        .collect();
    let Some(&first) = reachable.first() else {
        return;
    };
    let mut pose = Pose::rest(&set.skeleton);
    if set.prepare(first, &mut pose).is_err()
        || solver.solve_problem(&mut set.problem, &mut pose).is_err()
    {
        return;
    }
    cycle(group, name, set, |set, pose| {
        solver.solve_problem(&mut set.problem, pose).is_ok()
    });
}

/// Benches the task-priority solver on the reachable cases of the multi-goal `set`.
fn bench_priority(group: &mut BenchmarkGroup<'_, WallTime>, set: &mut PreparedSet) {
    if set.multi.is_none() || !set.cases.iter().any(|c| c.reachable) {
        return;
    }
    // The case files' budget, as `kinema ik-bench` gives it (the solver's own default, 400,
    // leaves more to the re-seeds of a miss).
    let solver = PrioritySolver {
        max_iterations: BUDGET,
        ..PrioritySolver::default()
    };
    let name = set.name.clone();
    cycle(group, &name, set, |set, pose| {
        set.multi
            .as_ref()
            .map(|m| m.solve(&solver, &set.skeleton, pose).is_ok())
    });
}

/// Benches `solve` as `group/name`, cycling over the reachable cases of `set`, the clock
/// around `solve` alone.
fn cycle<R>(
    group: &mut BenchmarkGroup<'_, WallTime>,
    name: &str,
    set: &mut PreparedSet,
    mut solve: impl FnMut(&mut PreparedSet, &mut Pose) -> R,
) {
    let reachable: Vec<usize> = (0..set.cases.len())
        .filter(|&i| set.cases[i].reachable)
        .collect();
    if reachable.is_empty() {
        return;
    }
    let mut pose = Pose::rest(&set.skeleton);
    let mut k = 0usize;
    group.bench_function(name, |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                let case = reachable[k % reachable.len()];
                k += 1;
                let _ = set.prepare(case, &mut pose);
                let t0 = Instant::now();
                let r = solve(set, &mut pose);
                total += t0.elapsed();
                std::hint::black_box(r);
            }
            total
        });
    });
}

fn read(name: &str) -> Vec<PreparedSet> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("benches/data")
        .join(name);
    prepare_sets(&path).unwrap_or_else(|e| {
        eprintln!("cannot read {}: {e}", path.display());
        Vec::new()
    })
}

fn ik(c: &mut Criterion) {
    let mut sets = read("ik_cases.json");
    let (mut multi, single): (Vec<_>, Vec<_>) = read("ik_whole_body.json")
        .into_iter()
        .partition(|s| s.multi.is_some());
    sets.extend(single);
    let default = Method::Dls.solver(BUDGET);
    let mut group = c.benchmark_group(Method::Dls.name());
    group.sample_size(20);
    for set in &mut sets {
        let name = set.name.clone();
        bench_solver(&mut group, &name, set, default.as_ref());
    }
    group.finish();
    let mut group = c.benchmark_group("priority");
    group.sample_size(10);
    for set in &mut multi {
        bench_priority(&mut group, set);
    }
    group.finish();
    for set in &mut sets {
        if !matches!(set.name.as_str(), "arm7" | "leg6" | "tentacle40") {
            continue;
        }
        let mut group = c.benchmark_group(set.name.clone());
        group.sample_size(20);
        for method in Method::ALL.into_iter().filter(|m| *m != Method::Dls) {
            let solver = method.solver(BUDGET);
            bench_solver(&mut group, method.name(), set, solver.as_ref());
        }
        group.finish();
    }
}

criterion_group!(benches, ik);
criterion_main!(benches);
