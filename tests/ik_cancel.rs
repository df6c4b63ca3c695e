//! Long native IK work stops at its deadline or cancel flag ([`Cancel`]), with the best pose
//! so far and `StopReason::Cancelled`; FABRIK is linear in the chain per iteration.

#![allow(clippy::unwrap_used)]

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use glam::DVec3;
use kinema::ik::{Cancel, Ccd, Dls, Fabrik, IkGoal, IkProblem, IkSolver, StopReason};
use kinema::pose::Pose;
use kinema::skeleton::{EffectorId, JointDef, JointKind, PointId, Skeleton, SkeletonBuilder};

/// A planar chain of `n` hinges about Z, `len` metres apart, with a tip effector.
fn planar(n: usize, len: f64) -> Skeleton {
    let mut b = SkeletonBuilder::new("planar");
    let mut parent = b.add_root("root", DVec3::ZERO).unwrap();
    for i in 0..n {
        let off = if i == 0 { DVec3::ZERO } else { DVec3::X * len };
        let def = JointDef::new(format!("j{i}"), JointKind::Hinge { axis: DVec3::Z }, off);
        parent = b.add_joint(parent, def).unwrap();
    }
    b.add_effector(parent, "tip", DVec3::X * len).unwrap();
    b.build().unwrap()
}

fn tip() -> PointId {
    PointId::Effector(EffectorId::from_index(0))
}

#[test]
fn an_expired_deadline_stops_every_iterative_solver_at_once() {
    let s = planar(50, 0.1);
    let goal = IkGoal::position(tip(), DVec3::new(1.0, 3.0, 0.0));
    let solvers: [Box<dyn IkSolver>; 3] = [
        Box::new(Dls::default()),
        Box::new(Ccd::default()),
        Box::new(Fabrik::default()),
    ];
    for solver in solvers {
        let mut problem = IkProblem::new(&s, std::slice::from_ref(&goal)).unwrap();
        problem.set_cancel(Cancel::never().with_deadline(Instant::now()));
        let mut pose = Pose::rest(&s);
        let r = solver.solve_problem(&mut problem, &mut pose).unwrap();
        assert_eq!(r.stop, StopReason::Cancelled, "{}: {r:?}", solver.name());
        assert!(!r.converged);
        assert_eq!(r.iterations, 0, "{}", solver.name());
        assert!(r.position_error.is_finite());
        // Without the deadline the same problem is worked on.
        problem.set_cancel(Cancel::never());
        let r = solver.solve_problem(&mut problem, &mut pose).unwrap();
        assert!(r.iterations > 0, "{}: {r:?}", solver.name());
        assert_ne!(r.stop, StopReason::Cancelled, "{}: {r:?}", solver.name());
    }
}

#[test]
fn a_cancel_flag_set_from_another_thread_stops_a_long_solve() {
    // 2,000 hinges and a target just out of reach of a stiff start: many iterations.
    let s = planar(2_000, 0.001);
    let goal = IkGoal::position(tip(), DVec3::new(-0.5, 1.2, 0.0));
    let mut problem = IkProblem::new(&s, &[goal]).unwrap();
    let flag = Arc::new(AtomicBool::new(false));
    problem.set_cancel(Cancel::never().with_flag(Arc::clone(&flag)));
    let setter = {
        let flag = Arc::clone(&flag);
        std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(50));
            flag.store(true, Ordering::Relaxed);
        })
    };
    let mut solver = Ccd::default();
    solver.iterations.max_iterations = 10_000_000;
    solver.iterations.restarts = 1_000_000;
    let mut pose = Pose::rest(&s);
    let start = Instant::now();
    let r = solver.solve_problem(&mut problem, &mut pose).unwrap();
    let took = start.elapsed();
    setter.join().unwrap();
    assert_eq!(r.stop, StopReason::Cancelled, "{r:?}");
    assert!(took < Duration::from_secs(10), "took {took:?}");
    assert!(r.position_error.is_finite());
}

#[test]
fn fabrik_is_linear_in_the_chain_per_iteration() {
    // One FABRIK solve of 10,000 joints took 16 s (a forward pass per node: O(n^2)).
    let n = 10_000;
    let s = planar(n, 0.001);
    let goal = IkGoal::position(tip(), DVec3::new(2.0, 5.0, 0.0));
    let mut solver = Fabrik::default();
    solver.iterations.max_iterations = 20;
    let mut pose = Pose::rest(&s);
    let start = Instant::now();
    let r = solver.solve(&s, &mut pose, &[goal]).unwrap();
    let took = start.elapsed();
    assert!(r.iterations > 0 && r.position_error.is_finite(), "{r:?}");
    // 20 iterations of 10,000 joints: well under a second unoptimised when linear;
    // the quadratic sweep needed 2e9 joint updates.
    assert!(took < Duration::from_secs(8), "took {took:?}");
    // And it moves the tip toward the target, as FABRIK should.
    let mut world = kinema::fk::WorldTransforms::new(&s);
    kinema::fk::forward(&s, &pose, &mut world);
    let d = (world.position(tip()) - DVec3::new(2.0, 5.0, 0.0)).length();
    assert!(d < 0.1, "tip {d} m from the target (9.4 m at rest): {r:?}");
}

#[test]
fn a_rhai_solve_stops_at_the_run_time_limit() {
    use kinema::script::{Limits, Runner, ScriptErrorKind};
    // Few operations (the script's own clock is read every 1,024), so only the solve's own
    // check of the deadline can end this run; a time limit of zero has already passed.
    let src = "let b = skeleton(\"arm\");\n\
               let r = b.root(\"r\", vec3(0, 0, 0));\n\
               let e = b.joint(\"e\", r, hinge(vec3(1, 0, 0)), vec3(0, 1, 0));\n\
               b.effector(\"tip\", e, vec3(0, 1, 0));\n\
               let sk = b.build();\n\
               let s = solve(pose(sk), goal(\"tip\", vec3(0, 0.5, 1.2)));\n";
    let runner = Runner {
        limits: Limits {
            time_limit: Duration::ZERO,
            ..Limits::default()
        },
        ..Runner::default()
    };
    let e = runner.run_source("t.rhai", src, &vec![]).unwrap_err();
    assert_eq!(e.kind(), ScriptErrorKind::Limit, "{}", e.render_plain(100));
    assert!(e.message().contains("time limit"), "{}", e.message());
    assert_eq!(e.line(), Some(6), "{}", e.render_plain(100));
    // With time to spare the same script runs.
    assert!(Runner::default().run_source("t.rhai", src, &vec![]).is_ok());
}
