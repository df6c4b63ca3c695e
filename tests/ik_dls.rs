//! Damped least squares from the fully stretched, singular start: targets beyond reach end at
//! the reach boundary with no NaN and bounded steps; planar3's unreachable error is within 1 %
//! of `distance - reach`; a fixed damping meets the same cases in millimetres, metres and
//! kilometres; stacked goals, weights, the null-space objective and invalid input.
#![allow(clippy::unwrap_used)]

use std::collections::BTreeMap;
use std::path::Path;

use glam::{DQuat, DVec3};
use kinema::fk::WorldTransforms;
use kinema::ik::cases::CasesFile;
use kinema::ik::cases::chain::BuiltChain;
use kinema::ik::cases::judge::judge;
use kinema::ik::{
    Dls, GoalTerms, IkError, IkGoal, IkProblem, IkSolver, Method, MethodConfig, NullSpace,
    NullSpaceTarget, ParamValue, StopReason, WithGoalTerms,
};
use kinema::pose::Pose;
use kinema::skeleton::{JointDef, JointKind, Skeleton, SkeletonBuilder};
use serde_json::Value;

fn planar(n: usize) -> Skeleton {
    let mut b = SkeletonBuilder::new("planar");
    let root = b.add_root("root", DVec3::ZERO).unwrap();
    let mut parent = root;
    for i in 0..n {
        let off = if i == 0 { DVec3::ZERO } else { DVec3::X };
        parent = b
            .add_joint(
                parent,
                JointDef::new(format!("j{i}"), JointKind::Hinge { axis: DVec3::Z }, off),
            )
            .unwrap();
    }
    b.add_effector(parent, "tip", DVec3::X).unwrap();
    b.build().unwrap()
}

#[test]
fn beyond_reach_from_the_singular_start_ends_on_the_boundary() {
    let s = planar(3);
    let tip = s.find_point("tip").unwrap();
    for t in [
        DVec3::new(5.0, 0.0, 0.0),
        DVec3::new(-4.0, 0.1, 0.0),
        DVec3::new(0.0, 3.5, 0.0),
        DVec3::new(2.0, 2.5, 0.0),
    ] {
        // Bounded steps: one iteration at a time, the largest joint change stays below max_step.
        let dls = Dls::default();
        let mut pose = Pose::rest(&s);
        let mut prev = pose.coords_all().to_vec();
        for _ in 0..60 {
            let mut one = dls;
            one.iterations.max_iterations = 1;
            one.iterations.restarts = 0;
            let _ = one
                .solve(&s, &mut pose, &[IkGoal::position(tip, t)])
                .unwrap();
            let now = pose.coords_all().to_vec();
            let step = now
                .iter()
                .zip(&prev)
                .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
            assert!(step <= dls.max_step + 1e-12, "{t}: step {step}");
            assert!(now.iter().all(|v| v.is_finite()));
            prev = now;
        }
        let mut pose = Pose::rest(&s);
        let r = dls
            .solve(&s, &mut pose, &[IkGoal::position(tip, t)])
            .unwrap();
        assert!(!r.converged);
        assert_eq!(r.stop, StopReason::Unreachable);
        let p = WorldTransforms::compute(&s, &pose).position(tip);
        let gap = t.length() - 3.0;
        assert!((p.length() - 3.0).abs() < 1e-4, "{t}: at {p}");
        assert!(
            (r.position_error - gap).abs() <= 0.01 * gap,
            "{t}: {} vs {gap}",
            r.position_error
        );
    }
}

/// The true closest reach of the data set's chains where it is known in closed form:
/// planar3 (links 1, 1, 1 about z, limits ±π) reaches the whole disc of radius 3, so the best
/// error is `|t| - 3`; slider_arm (lift z in [0, 1], then yaw / shoulder / elbow at
/// z = lift + 0.5 with links 0.5 + 0.5, shoulder ±π/2 and yaw ±π cover every direction)
/// reaches the union of unit balls centred on the segment z in [0.5, 1.5], so the best error is
/// the distance to that segment minus 1.
fn true_closest_error(set: &str, t: DVec3) -> Option<f64> {
    match set {
        "planar3" => Some(t.length() - 3.0),
        "slider_arm" => {
            let c = DVec3::new(0.0, 0.0, t.z.clamp(0.5, 1.5));
            Some((t - c).length() - 1.0)
        }
        _ => None,
    }
}

#[test]
fn unreachable_cases_of_the_data_set() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/data/ik_cases.json");
    let mut sets = kinema::ik::cases::prepare_sets(&path).unwrap();
    let mut checked = 0;
    for set in &mut sets {
        let tip = set.skeleton.find_point("ik_bench_tip").unwrap();
        for i in 0..set.cases.len() {
            if set.cases[i].reachable {
                continue;
            }
            let mut pose = Pose::rest(&set.skeleton);
            set.prepare(i, &mut pose).unwrap();
            let r = Dls::default()
                .solve_problem(&mut set.problem, &mut pose)
                .unwrap();
            let id = &set.cases[i].id;
            assert!(!r.converged, "{id} claims success");
            assert_eq!(r.stop, StopReason::Unreachable, "{id}");
            assert!(pose.coords_all().iter().all(|v| v.is_finite()), "{id}");
            let t = set.cases[i].target_world;
            let err = (WorldTransforms::compute(&set.skeleton, &pose).position(tip) - t).length();
            assert!(
                err.is_finite() && (err - r.position_error).abs() < 1e-9,
                "{id}"
            );
            let bound = set.cases[i].min_position_error.unwrap();
            assert!(err >= bound - 1e-9, "{id}: {err} below the bound {bound}");
            if let Some(best) = true_closest_error(&set.name, t) {
                assert!(
                    (err - best).abs() <= 0.01 * best,
                    "{id}: error {err}, closest reach {best}"
                );
                checked += 1;
            }
        }
    }
    assert!(checked >= 20, "{checked}");
}

/// `benches/data/ik_cases.json` with every length times `s` (docs/ik-cases.md: the joints'
/// offsets, the effector offset, a prismatic joint's limits and its values in `q0` and
/// `q_star`, the targets, the error bounds, and the criterion's position tolerance): the same
/// problems in other units. Kept: every `every`-th reachable case of each set, and the
/// unreachable ones.
fn shipped_cases_scaled(s: f64, every: usize) -> CasesFile {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/data/ik_cases.json");
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let times = |x: &mut Value| *x = Value::from(x.as_f64().unwrap() * s);
    let times_all = |a: &mut Value| a.as_array_mut().unwrap().iter_mut().for_each(times);
    let mut slides = BTreeMap::new();
    for (name, chain) in v["chains"].as_object_mut().unwrap() {
        let mut is_slide = Vec::new();
        for j in chain["joints"].as_array_mut().unwrap() {
            times_all(&mut j["offset"]);
            is_slide.push(j["type"] == "prismatic");
            if j["type"] == "prismatic" {
                times_all(&mut j["limits"]);
            }
        }
        times_all(&mut chain["effector_offset"]);
        slides.insert(name.clone(), is_slide);
    }
    times(&mut v["success"]["position_tolerance"]);
    for set in v["sets"].as_array_mut().unwrap() {
        let is_slide = &slides[set["chain"].as_str().unwrap()];
        let cases = set["cases"].as_array_mut().unwrap();
        let mut k = 0;
        cases.retain(|c| {
            k += usize::from(c["reachable"] == true);
            c["reachable"] == false || (k - 1) % every == 0
        });
        for c in cases {
            times_all(&mut c["target"]["position"]);
            for key in ["q0", "q_star"] {
                if let Some(q) = c.get_mut(key).and_then(Value::as_array_mut) {
                    q.iter_mut()
                        .zip(is_slide)
                        .filter(|(_, slide)| **slide)
                        .for_each(|(x, _)| times(x));
                }
            }
            for key in ["min_position_error", "least_position_error"] {
                if let Some(e) = c.get_mut(key).filter(|e| e.is_number()) {
                    times(e);
                }
            }
        }
    }
    CasesFile::parse(&v.to_string(), "scaled").unwrap()
}

/// Solves every case of `file` with `config` from its `q0`, the goals' tolerances the
/// defaults with the position's times `s`; per case its id, whether the file's criterion
/// calls the answer a success, and the final position error divided by `s`.
fn solve_cases(file: &CasesFile, config: &MethodConfig, s: f64) -> Vec<(String, bool, f64)> {
    let crit = file.criterion();
    let solver = config.solver();
    let mut out = Vec::new();
    for set in &file.sets {
        let spec = &file.chains[&set.chain];
        let chain = BuiltChain::build(&set.chain, spec).unwrap();
        for case in &set.cases {
            let t = case.single();
            let orientation = t
                .orientation
                .filter(|_| set.is_pose())
                .map(|[w, x, y, z]| DQuat::from_xyzw(x, y, z, w).normalize());
            let goal = chain
                .goal(DVec3::from_array(t.position), orientation)
                .with_tolerances(
                    GoalTerms::DEFAULT_POSITION_TOLERANCE * s,
                    GoalTerms::DEFAULT_ORIENTATION_TOLERANCE,
                );
            let mut problem = IkProblem::new(&chain.skeleton, &[goal]).unwrap();
            let mut pose = chain.pose_at(&case.q0);
            let report = solver.solve_problem(&mut problem, &mut pose).unwrap();
            let q = chain.values_of(&pose);
            let v = judge(spec, case, set.is_pose(), &q, report.iterations, &crit);
            out.push((case.id.clone(), v.success, v.position_error / s));
        }
    }
    out
}

/// A fixed damping is a fraction of the chain's reach, so a rig in millimetres or kilometres
/// is solved as the same rig in metres: on the shipped sets scaled by 1e-3 and 1e3 (the
/// criterion's and the goals' position tolerances with them), `dls_fixed` and `dls` given a
/// `damping` (a fixed damping too) meet the same cases as at 1 m and end every case as close
/// (within 1 %: rounding can send a restart elsewhere). With the damping in metres, 0.05 m
/// buried a millimetre chain's singular values: `dls_fixed` met 0 of these 150 reachable cases
/// at 1e-3 (0 to 6 % of each whole set), and 0.1 m left `dls(damping: 0.1)` 0 too.
#[test]
fn a_fixed_damping_meets_the_same_cases_in_mm_m_and_km() {
    let mut explicit = MethodConfig::new(Method::Dls);
    explicit.set("damping", ParamValue::Number(0.1)).unwrap();
    for config in [MethodConfig::new(Method::DlsFixed), explicit] {
        let at_m = solve_cases(&shipped_cases_scaled(1.0, 8), &config, 1.0);
        let met = at_m.iter().filter(|c| c.1).count();
        // 150 reachable cases (25 per set) and 60 unreachable ones.
        assert!(met >= 145, "{}: {met} met at 1 m", config.to_source());
        for s in [1e-3, 1e3] {
            let at_s = solve_cases(&shipped_cases_scaled(s, 8), &config, s);
            assert_eq!(at_s.len(), at_m.len());
            for (m, here) in at_m.iter().zip(&at_s) {
                assert!(
                    m.1 == here.1 && (here.2 - m.2).abs() <= 0.01 * m.2.max(1e-4),
                    "{} {} at scale {s}: met {}, error {} (in the 1 m rig's metres); at 1 m: met {}, error {}",
                    config.to_source(),
                    m.0,
                    here.1,
                    here.2,
                    m.1,
                    m.2
                );
            }
        }
    }
}

#[test]
fn stacked_goals_and_weights() {
    // A Y-shaped tree: two arms on a shared spine; both tips reachable at once.
    let mut b = SkeletonBuilder::new("tree");
    let root = b.add_root("root", DVec3::ZERO).unwrap();
    let spine = b
        .add_joint(root, JointDef::new("spine", JointKind::Free, DVec3::ZERO))
        .unwrap();
    let mut tips = Vec::new();
    for (k, side) in [-1.0, 1.0].into_iter().enumerate() {
        let a = b
            .add_joint(
                spine,
                JointDef::new(
                    format!("a{k}"),
                    JointKind::Free,
                    DVec3::new(0.2 * side, 0.5, 0.0),
                ),
            )
            .unwrap();
        let e = b
            .add_joint(
                a,
                JointDef::new(
                    format!("e{k}"),
                    JointKind::Hinge { axis: DVec3::Z },
                    DVec3::X * 0.3 * side,
                ),
            )
            .unwrap();
        b.add_effector(e, format!("tip{k}"), DVec3::X * 0.3 * side)
            .unwrap();
        tips.push(format!("tip{k}"));
    }
    let s = b.build().unwrap();
    let t0 = s.find_point(&tips[0]).unwrap();
    let t1 = s.find_point(&tips[1]).unwrap();
    // Targets made by FK from a known pose, so that both goals are reachable at once (q: root
    // 6, spine 3, then each arm's free joint 3 and elbow 1).
    let q_star = [
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.2, -0.3, 0.25, 0.4, 0.1, -0.5, 0.9, -0.3, 0.6, 0.2, -1.1,
    ];
    let star = Pose::from_q(&s, &q_star).unwrap();
    let w = WorldTransforms::compute(&s, &star);
    let goals = [
        IkGoal::position(t0, w.position(t0)),
        IkGoal::pose(t1, w.position(t1), DQuat::from_mat3(&w.point(t1).matrix3)),
    ];
    let mut pose = Pose::rest(&s);
    let r = Dls::default().solve(&s, &mut pose, &goals).unwrap();
    assert!(r.converged, "{r:?}");
    let w = WorldTransforms::compute(&s, &pose);
    assert!((w.position(t0) - goals[0].target_world).length() < 1e-5);
    assert!((w.position(t1) - goals[1].target_world).length() < 1e-5);
    // Conflicting goals on one tip: the weighted least-squares point, `(w_a² a + w_b² b) /
    // (w_a² + w_b²)` (within reach), the heavier goal nearer.
    let a = DVec3::new(0.3, 0.8, 0.0);
    let b2 = DVec3::new(-0.3, 0.8, 0.0);
    let conflict = [
        IkGoal::position(t1, a).with_weight(3.0),
        IkGoal::position(t1, b2),
    ];
    let mut pose = Pose::rest(&s);
    let r = Dls::default().solve(&s, &mut pose, &conflict).unwrap();
    assert!(!r.converged);
    let p = WorldTransforms::compute(&s, &pose).position(t1);
    assert!((p - (9.0 * a + b2) / 10.0).length() < 1e-4, "{p}");
    assert!((p - a).length() < (p - b2).length());
}

#[test]
fn null_space_pulls_toward_the_start_without_breaking_the_goal() {
    let s = planar(5);
    let tip = s.find_point("tip").unwrap();
    let t = DVec3::new(2.0, 2.0, 0.0);
    let start = Pose::from_q(&s, &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5, 0.4, 0.3, 0.2, 0.1]).unwrap();
    let goal = IkGoal::position(tip, t);
    let mut plain = start.clone();
    let r = Dls::default().solve(&s, &mut plain, &[goal]).unwrap();
    assert!(r.converged);
    let ns = Dls {
        null_space: Some(NullSpace {
            toward: NullSpaceTarget::Start,
            gain: 0.2,
        }),
        ..Dls::default()
    };
    let mut pulled = start.clone();
    let r = ns.solve(&s, &mut pulled, &[goal]).unwrap();
    assert!(r.converged, "{r:?}");
    let dist = |p: &Pose| -> f64 {
        p.coords_all()
            .iter()
            .zip(start.coords_all())
            .map(|(a, b)| (a - b) * (a - b))
            .sum()
    };
    assert!(
        dist(&pulled) <= dist(&plain) + 1e-9,
        "{} vs {}",
        dist(&pulled),
        dist(&plain)
    );
}

#[test]
fn invalid_input_is_an_error_and_nothing_else_is() {
    let s = planar(3);
    let tip = s.find_point("tip").unwrap();
    assert_eq!(IkProblem::new(&s, &[]).err(), Some(IkError::NoGoals));
    let nan = IkGoal::position(tip, DVec3::new(f64::NAN, 0.0, 0.0));
    assert!(matches!(
        IkProblem::new(&s, &[nan]),
        Err(IkError::NonFinite { .. })
    ));
    let neg = IkGoal::position(tip, DVec3::X).with_weight(-1.0);
    assert!(matches!(
        IkProblem::new(&s, &[neg]),
        Err(IkError::InvalidGoal { .. })
    ));
    let other = planar(4);
    let mut pose = Pose::rest(&other);
    let r = Dls::default().solve(&s, &mut pose, &[IkGoal::position(tip, DVec3::X)]);
    assert!(matches!(r, Err(IkError::PoseMismatch { .. })));
    let mut bad = Dls::default();
    bad.iterations.max_iterations = 0;
    let mut pose = Pose::rest(&s);
    assert!(matches!(
        bad.solve(&s, &mut pose, &[IkGoal::position(tip, DVec3::X)]),
        Err(IkError::InvalidConfig { .. })
    ));
    // Weight 0: nothing to do, the pose is unchanged, and the goal is reported unmet (it is
    // 9 m away): a report never claims what did not happen.
    let mut pose = Pose::rest(&s);
    let r = Dls::default()
        .solve(
            &s,
            &mut pose,
            &[IkGoal::position(tip, DVec3::Y * 9.0).with_weight(0.0)],
        )
        .unwrap();
    assert!(!r.converged);
    assert!(r.position_error > 1.0, "{r:?}");
    assert_eq!(pose, Pose::rest(&s));
}
