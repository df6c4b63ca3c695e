//! Every solver's result respects the joint limits on the public case set (a subset per
//! solver in debug builds, every case with `--release`), and an unreachable target never
//! claims success.
#![allow(clippy::unwrap_used)]

use std::path::Path;

use kinema::ik::Method;
use kinema::pose::Pose;

#[test]
fn every_solver_respects_limits_on_the_public_set() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/data/ik_cases.json");
    let mut sets = kinema::ik::cases::prepare_sets(&path).unwrap();
    // Debug builds are ~30x slower: every 15th reachable case plus every unreachable one.
    let stride = if cfg!(debug_assertions) { 15 } else { 1 };
    let mut checked = 0;
    for set in &mut sets {
        let picks: Vec<usize> = (0..set.cases.len())
            .filter(|&i| !set.cases[i].reachable || i % stride == 0)
            .collect();
        for method in Method::ALL {
            let solver = method.solver(200);
            for &i in &picks {
                let mut pose = Pose::rest(&set.skeleton);
                set.prepare(i, &mut pose).unwrap();
                let report = match solver.solve_problem(&mut set.problem, &mut pose) {
                    Ok(r) => r,
                    // A method that cannot express the set (FABRIK on a pose goal, ...).
                    Err(kinema::ik::IkError::Unsupported { .. }) => break,
                    Err(e) => panic!("{} {}: {e}", set.name, method.name()),
                };
                let v = pose.limit_violations(&set.skeleton, 1e-9);
                assert!(
                    v.is_empty(),
                    "{} {} {}: {v:?}",
                    set.name,
                    method.name(),
                    set.cases[i].id
                );
                assert!(pose.coords_all().iter().all(|x| x.is_finite()));
                assert!(report.position_error.is_finite() && report.orientation_error.is_finite());
                assert!(report.iterations <= 200);
                if !set.cases[i].reachable {
                    assert!(
                        !report.converged,
                        "{} {} {} claims success",
                        set.name,
                        method.name(),
                        set.cases[i].id
                    );
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 400, "{checked}");
}
