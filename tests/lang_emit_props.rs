//! Property test of the one `.kin` writer: random programs (a rig of `random_rig.rhai`, the
//! same skeleton after its own round trip,
//! random poses, a solve, keys of every interpolation kind with easings, rest and pose keys,
//! per-joint interpolation, an IK goal and a pin) are emitted, parsed, checked and evaluated
//! again; the skeleton is the same and every joint is at the same world transform at every
//! sampled frame and in every pose (1e-12), as evaluating the program itself gives.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "emit_support/mod.rs"]
mod support;

use glam::{DQuat, DVec3};
use kinema::fk::WorldTransforms;
use kinema::ik::{Method, MethodConfig, ParamValue};
use kinema::lang::ast::{InterpMode, Span};
use kinema::lang::check::program::{
    AnimationDef, GoalDef, IkTrackDef, KeyDef, KeyValueDef, Origin, PinDef, PoseDef, Program,
    SolveDef, TargetDef, Timed,
};
use kinema::lang::emit::{pose_def, pose_values, skeleton_def};
use kinema::pose::Pose;
use kinema::script::{Runner, ScriptArg};
use kinema::skeleton::{JointId, JointKind, PointId, Skeleton};
use proptest::prelude::*;
use support::{evaluate, round_trip, same_model};

const HERE: Origin = Origin {
    file: 0,
    span: Span { start: 0, end: 0 },
};

/// xorshift64*: the test's own deterministic numbers.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in [0, 1).
    fn f(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.f()
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn coin(&mut self) -> bool {
        self.next() & 1 == 1
    }
}

fn random_rig(seed: i64, joints: i64) -> Skeleton {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/random_rig.rhai");
    let args = vec![
        ("seed".to_owned(), ScriptArg::Int(seed)),
        ("joints".to_owned(), ScriptArg::Int(joints)),
    ];
    let out = Runner::default().run_file(&path, &args).unwrap();
    let rig = out.model.skeletons.into_iter().next().unwrap();
    // The generator adds joints under random earlier ones; the language declares them
    // depth-first. The emitted skeleton is the same joint by joint, in depth-first order,
    // and that order is the one every program below uses (an IK solve visits the joints in
    // order, so the order is part of what a solve computes).
    let program = Program {
        skeletons: vec![skeleton_def(&rig)],
        ..Program::default()
    };
    let (_, model) = round_trip(&program).unwrap();
    let language = model.skeletons.into_iter().next().unwrap();
    support::same_skeleton(&rig, &language).unwrap();
    language
}

/// A pose with every coordinate inside its limits and random rotations.
fn random_pose(s: &Skeleton, rng: &mut Rng) -> Pose {
    let mut p = Pose::rest(s);
    for id in s.joint_ids() {
        let j = s.joint(id);
        let n = j.kind().coord_count();
        let c: Vec<f64> = (0..n)
            .map(|i| {
                match j
                    .limit(i)
                    .filter(|l| j.parent().is_some() && (l.hi - l.lo) < 1e3)
                {
                    Some(l) => rng.range(l.lo, l.hi),
                    None if j.kind().coord_is_angle() => rng.range(-1.0, 1.0),
                    None => rng.range(-0.2, 0.2),
                }
            })
            .collect();
        p.set_coords(s, id, &c).unwrap();
        if j.kind().has_rotation() {
            let axis = DVec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 1.0).normalize();
            p.set_rotation(s, id, DQuat::from_axis_angle(axis, rng.range(-1.2, 1.2)))
                .unwrap();
        }
    }
    p
}

/// The modes a joint's own `interpolate JOINT MODE` may take (the checker's rule).
fn modes_for(kind: &JointKind) -> &'static [InterpMode] {
    use InterpMode::*;
    match kind {
        JointKind::Free => &[Slerp, Nlerp, Squad, Step],
        JointKind::Gimbal { .. } => &InterpMode::ALL,
        JointKind::Root => &[
            Step, Linear, Bezier, CatmullRom, BSpline, Slerp, Nlerp, Squad,
        ],
        _ => &[Step, Linear, Bezier, CatmullRom, BSpline],
    }
}

fn effector_index(s: &Skeleton, k: usize) -> usize {
    s.len() + k
}

fn effector_world(s: &Skeleton, pose: &Pose, k: usize) -> DVec3 {
    let point = PointId::Effector(s.effector_id(k).unwrap());
    WorldTransforms::compute(s, pose).position(point)
}

fn goal(s: &Skeleton, rng: &mut Rng, k: usize, target: DVec3) -> GoalDef {
    GoalDef {
        effector: effector_index(s, k),
        target: TargetDef::Point(target),
        orient: None,
        weight: if rng.coin() { 1.0 } else { rng.range(0.5, 2.0) },
        tolerance: rng.coin().then(|| rng.range(1e-4, 1e-3)),
        chain_from: None,
        priority: 0,
        origin: HERE,
    }
}

fn method(rng: &mut Rng) -> Option<MethodConfig> {
    let mut m = MethodConfig::new(if rng.coin() { Method::Dls } else { Method::Ccd });
    if rng.coin() {
        m.set("max_iters", ParamValue::Number(40.0)).unwrap();
    }
    rng.coin().then_some(m)
}

/// Keys at random times with every kind of value, easing and segment interpolation.
fn keys(s: &Skeleton, rng: &mut Rng, mode: InterpMode, n: usize) -> Vec<KeyDef> {
    let mut t = rng.range(0.0, 0.3);
    (0..n)
        .map(|k| {
            let value = match rng.below(4) {
                0 if k > 0 => KeyValueDef::Rest,
                1 => KeyValueDef::Pose(0),
                _ => {
                    let pose = random_pose(s, rng);
                    let joints: Vec<JointId> =
                        s.joint_ids().filter(|_| rng.below(4) != 0).collect();
                    KeyValueDef::Partial(pose_values(s, &pose, &joints))
                }
            };
            let key = KeyDef {
                time: t,
                value,
                ease: rng
                    .coin()
                    .then(|| [rng.f(), rng.range(-0.5, 1.5), rng.f(), rng.range(-0.5, 1.5)]),
                interp: (k % 2 == 1).then_some(mode),
                origin: HERE,
            };
            t += rng.range(0.1, 0.45);
            key
        })
        .collect()
}

/// A random program on rig `seed`: pose `p0`, a solve from it, an animation.
fn random_program(seed: i64, joints: i64, rng: &mut Rng, mode: InterpMode) -> Program {
    let s = random_rig(seed, joints);
    let p0 = random_pose(&s, rng);
    let n_eff = s.effectors().len();
    let reach = effector_world(&s, &random_pose(&s, rng), 0);
    let solve = PoseDef {
        name: "reach".into(),
        skeleton: 0,
        base: Some(0),
        values: Vec::new(),
        solve: Some(SolveDef {
            method: method(rng),
            goals: vec![goal(&s, rng, 0, reach)],
            balance: None,
        }),
        origin: HERE,
    };
    let n_keys = 2 + rng.below(4);
    let keys = keys(&s, rng, mode, n_keys);
    let (start, end) = (keys[0].time, keys[keys.len() - 1].time);
    let mid = 0.5 * (start + end);
    let mut anim = AnimationDef {
        name: "take".into(),
        skeleton: 0,
        fps: Some([8.0, 10.0, 12.5][rng.below(3)]),
        looping: rng.coin(),
        keys,
        default_interp: Some(mode),
        interp: Vec::new(),
        ik: Vec::new(),
        pins: Vec::new(),
        auto_pins: Vec::new(),
        balance: Vec::new(),
        origin: HERE,
    };
    for id in s.joint_ids() {
        if rng.below(3) != 0 {
            continue;
        }
        let modes = modes_for(s.joint(id).kind());
        anim.interp
            .push((id.index(), modes[rng.below(modes.len())]));
    }
    if n_eff >= 2 && rng.coin() {
        let target = effector_world(&s, &p0, 0) + DVec3::new(0.02, -0.01, 0.01);
        anim.ik.push(Timed {
            what: IkTrackDef {
                goal: goal(&s, rng, 0, target),
                method: method(rng),
            },
            range: (start, mid),
            blend: if rng.coin() { 0.0 } else { 0.1 },
        });
        anim.pins.push(Timed {
            what: PinDef {
                effector: effector_index(&s, n_eff - 1),
                origin: HERE,
            },
            range: (mid, end),
            blend: if rng.coin() { 0.0 } else { 0.05 },
        });
    }
    Program {
        skeletons: vec![skeleton_def(&s)],
        poses: vec![pose_def("p0", 0, &s, &p0), solve],
        animations: vec![anim],
        ..Program::default()
    }
}

fn check(seed: i64, joints: i64, key_seed: u64, mode: InterpMode) -> Result<(), String> {
    let mut rng = Rng(key_seed | 1);
    let program = random_program(seed, joints, &mut rng, mode);
    let original = evaluate(&program);
    let (text, again) = round_trip(&program)?;
    same_model(&original, &again).map_err(|e| format!("{e}\n{}", support::head(&text)))
}

/// Every interpolation kind, as the animation's default and on keys, on one rig.
#[test]
fn every_interpolation_kind_round_trips() {
    for (k, mode) in InterpMode::ALL.into_iter().enumerate() {
        check(7, 14, 0x9E37_79B9 + k as u64, mode).unwrap_or_else(|e| panic!("{mode:?}: {e}"));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    #[test]
    fn random_programs_round_trip(
        seed in 0i64..10_000,
        joints in 6i64..24,
        key_seed in any::<u64>(),
        mode in 0usize..InterpMode::ALL.len(),
    ) {
        let r = check(seed, joints, key_seed, InterpMode::ALL[mode]);
        prop_assert!(r.is_ok(), "{}", r.err().unwrap_or_default());
    }
}
