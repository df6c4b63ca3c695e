//! Criterion benchmarks of every IK method on the arm7, leg6 and tentacle40 sets of the
//! vendored `benches/data/ik_cases.json`: the time of the solve call alone (setting the target
//! and resetting the pose to `q0` are outside the measurement), cycling over the reachable
//! cases.

use std::path::Path;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use kinema::cli::ik_bench::prepare_sets;
use kinema::ik::Method;
use kinema::pose::Pose;

fn ik(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/data/ik_cases.json");
    let sets = match prepare_sets(&path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("cannot read {}: {e}", path.display());
            return;
        }
    };
    for mut set in sets {
        if !matches!(set.name.as_str(), "arm7" | "leg6" | "tentacle40") {
            continue;
        }
        let reachable: Vec<usize> = (0..set.cases.len())
            .filter(|&i| set.cases[i].reachable)
            .collect();
        let mut group = c.benchmark_group(set.name.clone());
        group
            .sample_size(20)
            .measurement_time(Duration::from_secs(2))
            .warm_up_time(Duration::from_millis(300));
        for method in Method::ALL {
            let solver = method.solver(200);
            let mut pose = Pose::rest(&set.skeleton);
            if set.prepare(reachable[0], &mut pose).is_err()
                || solver.solve_problem(&mut set.problem, &mut pose).is_err()
            {
                continue; // the method cannot express this set (two-bone on a 40-DOF chain, ...)
            }
            let mut k = 0usize;
            group.bench_function(method.name(), |b| {
                b.iter_custom(|iters| {
                    let mut total = Duration::ZERO;
                    for _ in 0..iters {
                        let case = reachable[k % reachable.len()];
                        k += 1;
                        let _ = set.prepare(case, &mut pose);
                        let t0 = Instant::now();
                        let r = solver.solve_problem(&mut set.problem, &mut pose);
                        total += t0.elapsed();
                        std::hint::black_box(r.ok());
                    }
                    total
                });
            });
        }
        group.finish();
    }
}

criterion_group!(benches, ik);
criterion_main!(benches);
