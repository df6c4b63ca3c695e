//! `random_rig.rhai` with 100 seeds: every rig evaluates, FK is finite, and the default IK
//! solver converges to a reachable target: the FK of random coordinates within the limits.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod script_common;

use kinema::fk::WorldTransforms;
use kinema::ik::{Dls, IkGoal, IkSolver};
use kinema::pose::Pose;
use kinema::script::{Runner, ScriptArg};
use kinema::skeleton::{PointId, Skeleton};
use script_common::{check_model, script_path};

/// SplitMix64, so the test's targets are reproducible.
struct Rng(u64);
impl Rng {
    fn f(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Random coordinates inside every limit; the root stays at rest (the default goal moves
/// the joints above the effector, not the root), free joints get rotation vectors of angle
/// up to 1 rad.
fn random_q(s: &Skeleton, rng: &mut Rng) -> Vec<f64> {
    let mut q = Pose::rest(s).to_q(s);
    for j in s.joints().iter().skip(1) {
        let range = j.q_range();
        for (k, i) in range.enumerate() {
            let (lo, hi) = match j.limit(k).filter(|_| !j.kind().has_rotation()) {
                Some(l) => (l.lo, l.hi),
                None if j.kind().has_rotation() => (-0.6, 0.6),
                None if j.kind().coord_is_angle() => (-1.5, 1.5),
                None => (-0.1, 0.1),
            };
            q[i] = lo + (hi - lo) * rng.f();
        }
    }
    q
}

#[test]
fn hundred_random_rigs_evaluate_and_ik_converges() {
    let mut rng = Rng(2026);
    let mut failures = Vec::new();
    for seed in 0..100_i64 {
        let out = Runner::default()
            .run_file(
                &script_path("random_rig.rhai"),
                &vec![("seed".to_string(), ScriptArg::Int(seed))],
            )
            .unwrap_or_else(|e| panic!("seed {seed}:\n{}", e.render_plain(100)));
        check_model(&out.model).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        let s = &out.model.skeletons[0];
        let target_pose = Pose::from_q(s, &random_q(s, &mut rng)).unwrap();
        let world = WorldTransforms::compute(s, &target_pose);
        assert!(world.joints().iter().all(|t| t.is_finite()), "seed {seed}");
        // The effector on the deepest leaf: the longest chain, the hardest goal.
        let (index, _) = s
            .effectors()
            .iter()
            .enumerate()
            .max_by_key(|(_, e)| s.joint(e.joint()).depth())
            .unwrap();
        let point = PointId::Effector(s.effector_id(index).unwrap());
        let target = world.position(point);
        let mut pose = Pose::rest(s);
        let report = Dls::default()
            .solve(s, &mut pose, &[IkGoal::position(point, target)])
            .unwrap();
        let reached = WorldTransforms::compute(s, &pose).position(point);
        assert!(
            pose.limit_violations(s, 1e-9).is_empty(),
            "seed {seed}: limits broken"
        );
        if !report.converged || reached.distance(target) > 1e-4 {
            failures.push(format!(
                "seed {seed}: {:?}, error {:.2e} m",
                report.stop,
                reached.distance(target)
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "IK did not converge:\n{}",
        failures.join("\n")
    );
}
