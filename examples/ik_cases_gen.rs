//! Writes `benches/data/ik_whole_body.json` (format `ik-cases/2`, docs/ik-cases.md): the
//! case sets `shoulder_cone`, `humanoid_4goals` and `humanoid_balance`, 200 cases each, from a
//! fixed seed, so that the file can be remade byte for byte:
//!
//! ```text
//! cargo run --release --example ik_cases_gen -- benches/data/ik_whole_body.json
//! ```
//!
//! - `shoulder_cone`: an arm with a free shoulder (elliptical swing cone and a twist range),
//!   an elbow hinge and a hand, position goals.
//! - `humanoid_4goals`: `scripts/humanoid.kin` as a tree of the file's joints (its root as
//!   three slides and a free joint, each universal joint as two revolutes and each gimbal
//!   as three, in the order their rotations apply), both soles pinned (position and
//!   orientation, priority 0) and both hands reaching (position and orientation, priority 1).
//! - `humanoid_balance`: the same, with the centre of mass kept over the support polygon of
//!   the soles and toe tips (priority 0); segment masses below.
//!
//! Reachable cases (190 per set) are made by FK (the file's own, `judge_frames`) of a joint
//! vector drawn uniformly inside every limit (a free joint's rotation uniform over its cone's
//! ellipse and its twist range), the humanoid's root at rest; for `humanoid_balance` a draw
//! whose centre of mass is not over its own support polygon is drawn again. Unreachable cases
//! (10 per set, at the end): for the arm, the target 1.2 to 1.5 times the arm's reach from
//! the shoulder; for the humanoid, one hand's target moved 4 m ahead of the pelvis, beyond
//! what the legs, trunk and arm can span with both soles pinned.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::f64::consts::PI;

use glam::{DMat3, DQuat, DVec3};
use kinema::ik::balance::support;
use kinema::ik::cases::format::ChainSpec;
use kinema::ik::cases::judge::{centre_of_mass, effector_at, judge_frames};
use kinema::math::EulerOrder;
use kinema::skeleton::{JointKind, Skeleton, SwingTwist};
use serde_json::{Value, json};

/// The fixed seed.
const SEED: u64 = 0x19_B0D1;
const REACHABLE: usize = 190;
const UNREACHABLE: usize = 10;

/// SplitMix64 (Steele, Lea and Flood, OOPSLA 2014).
struct Rng(u64);
impl Rng {
    fn f(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mix = |z: u64, shift: u32, k: u64| (z ^ (z >> shift)).wrapping_mul(k);
        let z = mix(
            mix(self.0, 30, 0xBF58_476D_1CE4_E5B9),
            27,
            0x94D0_49BB_1331_11EB,
        );
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Segment masses as fractions of body mass (Winter, "Biomechanics and Motor Control of
/// Human Movement", 4th ed., table 4.1), for a 70 kg body: the trunk's thorax split between
/// chest and upper chest, head and neck split 3:1. The clavicles and toes carry none.
const MASS_FRACTIONS: [(&str, f64); 17] = [
    ("hips", 0.142),
    ("spine", 0.139),
    ("chest", 0.108),
    ("upper_chest", 0.108),
    ("neck", 0.020),
    ("head", 0.061),
    ("l_shoulder", 0.028),
    ("r_shoulder", 0.028),
    ("l_elbow", 0.016),
    ("r_elbow", 0.016),
    ("l_wrist", 0.006),
    ("r_wrist", 0.006),
    ("l_hip", 0.100),
    ("r_hip", 0.100),
    ("l_knee", 0.0465),
    ("r_knee", 0.0465),
    ("l_ankle", 0.0145),
];
const BODY_KG: f64 = 70.0;

fn mass_of(name: &str) -> Option<f64> {
    let n = if name == "r_ankle" { "l_ankle" } else { name };
    MASS_FRACTIONS
        .iter()
        .find(|(j, _)| *j == n)
        .map(|(_, f)| (f * BODY_KG * 1e6).round() / 1e6)
}

fn arr(v: DVec3) -> Value {
    json!([v.x, v.y, v.z])
}

fn axis(i: usize) -> DVec3 {
    [DVec3::X, DVec3::Y, DVec3::Z][i]
}

/// `humanoid.kin` as a chain of the file: every joint's last part keeps its name, so that
/// children, effectors and masses attach to it.
fn humanoid_chain(s: &Skeleton) -> Value {
    let mut joints = Vec::new();
    let mut push = |j: Value| joints.push(j);
    for id in s.joint_ids() {
        let j = s.joint(id);
        assert!(
            j.rest().abs_diff_eq(DQuat::IDENTITY, 1e-15),
            "{}: rest rotations are not in the file format",
            j.name()
        );
        let parent = j.parent().map(|p| s.joint(p).name().to_string());
        let lim = |k: usize| {
            let l = j.limit(k).expect("every humanoid joint is limited");
            json!([l.lo, l.hi])
        };
        let mass = mass_of(j.name());
        let last = |mut v: Value| {
            if let Some(m) = mass {
                v["mass"] = json!(m);
            }
            v
        };
        let name = j.name().to_string();
        let part = |k: &str| format!("{name}_{k}");
        match *j.kind() {
            JointKind::Root => {
                for (k, a) in ["x", "y", "z"].iter().enumerate() {
                    let mut v = json!({"name": part(a), "type": "prismatic",
                        "offset": arr(if k == 0 { j.offset() } else { DVec3::ZERO }),
                        "axis": arr(axis(k)), "limits": [-1.0, 1.0]});
                    if k > 0 {
                        v["parent"] = json!(part(["x", "y"][k - 1]));
                    }
                    push(v);
                }
                push(last(
                    json!({"name": name, "type": "free", "parent": part("z"),
                    "offset": [0.0, 0.0, 0.0]}),
                ));
            }
            JointKind::Hinge { axis } => push(last(json!({"name": name, "type": "revolute",
                "parent": parent, "offset": arr(j.offset()), "axis": arr(axis), "limits": lim(0)}))),
            JointKind::Universal { axis1, axis2 } => {
                push(
                    json!({"name": part("a"), "type": "revolute", "parent": parent,
                    "offset": arr(j.offset()), "axis": arr(axis1), "limits": lim(0)}),
                );
                push(last(
                    json!({"name": name, "type": "revolute", "parent": part("a"),
                    "offset": [0.0, 0.0, 0.0], "axis": arr(axis2), "limits": lim(1)}),
                ));
            }
            JointKind::Gimbal { order } => {
                // R = R_k(c) R_j(b) R_i(a) (CONVENTIONS.md): the k part outermost.
                let [i, jx, k] = EulerOrder::axes(order);
                push(
                    json!({"name": part("a"), "type": "revolute", "parent": parent,
                    "offset": arr(j.offset()), "axis": arr(axis(k)), "limits": lim(2)}),
                );
                push(
                    json!({"name": part("b"), "type": "revolute", "parent": part("a"),
                    "offset": [0.0, 0.0, 0.0], "axis": arr(axis(jx)), "limits": lim(1)}),
                );
                push(last(
                    json!({"name": name, "type": "revolute", "parent": part("b"),
                    "offset": [0.0, 0.0, 0.0], "axis": arr(axis(i)), "limits": lim(0)}),
                ));
            }
            JointKind::Free => {
                let mut v = json!({"name": name, "type": "free", "parent": parent,
                    "offset": arr(j.offset())});
                if let Some(st) = j.swing_twist() {
                    if let Some((a, b)) = st.swing {
                        v["swing"] = json!([a, b]);
                    }
                    if let Some(t) = st.twist {
                        v["twist"] = json!([t.lo, t.hi]);
                    }
                }
                push(last(v));
            }
            JointKind::Translational { .. } => panic!("{name}: no slides in humanoid.kin"),
        }
    }
    let effectors: serde_json::Map<String, Value> = s
        .effectors()
        .iter()
        .map(|e| {
            (
                e.name().to_string(),
                json!({"joint": s.joint(e.joint()).name(), "offset": arr(e.offset())}),
            )
        })
        .collect();
    json!({"joints": joints, "effectors": effectors})
}

fn shoulder_chain() -> Value {
    json!({"joints": [
        {"name": "shoulder", "type": "free", "offset": [0.0, 0.0, 0.0],
         "swing": [1.3, 0.9], "twist": [-1.0, 1.4]},
        {"name": "elbow", "type": "revolute", "offset": [0.0, -0.3, 0.0],
         "axis": [1.0, 0.0, 0.0], "limits": [-2.5, 0.0]}],
        "effector_offset": [0.0, -0.28, 0.0]})
}

/// A joint vector inside every limit of `spec`; `fixed` joints (by name prefix) stay at 0.
fn random_q(spec: &ChainSpec, rng: &mut Rng, fixed: &str) -> Vec<f64> {
    let mut q = Vec::new();
    for j in &spec.joints {
        let keep = !fixed.is_empty() && j.name.starts_with(fixed);
        if j.is_free() {
            let st = SwingTwist {
                swing: j.cone(),
                twist: j.twist.map(|[lo, hi]| kinema::skeleton::Limit::new(lo, hi)),
            };
            let u = [rng.f(), rng.f(), rng.f()];
            let v = if keep {
                DVec3::ZERO
            } else {
                kinema::math::rotvec_log(st.sample(u))
            };
            q.extend([v.x, v.y, v.z]);
        } else {
            let [lo, hi] = j.limits;
            let x = lo + (hi - lo) * rng.f();
            q.push(if keep { 0.0 } else { x });
        }
    }
    q
}

/// The start rule of docs/ik-cases.md: 0 where 0 is strictly inside the range, else the
/// middle; a free joint at its rest.
fn start_q(spec: &ChainSpec) -> Vec<f64> {
    let mut q = Vec::new();
    for j in &spec.joints {
        if j.is_free() {
            q.extend([0.0; 3]);
        } else {
            let [lo, hi] = j.limits;
            q.push(if lo < 0.0 && 0.0 < hi {
                0.0
            } else {
                0.5 * (lo + hi)
            });
        }
    }
    q
}

fn wxyz(r: DMat3) -> Value {
    let q = DQuat::from_mat3(&r).normalize();
    let q = if q.w < 0.0 { -q } else { q };
    json!([q.w, q.x, q.y, q.z])
}

fn shoulder_set(spec: &ChainSpec, rng: &mut Rng) -> Value {
    let q0 = start_q(spec);
    let reach = 0.3 + 0.28;
    let mut cases = Vec::new();
    for i in 0..REACHABLE {
        let q = random_q(spec, rng, "");
        let (p, _) = kinema::ik::cases::judge::judge_fk(spec, &q);
        cases.push(
            json!({"id": format!("shoulder_cone-{i:04}"), "reachable": true,
            "target": {"position": arr(p)}, "q_star": q, "q0": q0}),
        );
    }
    for i in 0..UNREACHABLE {
        let z = 2.0 * rng.f() - 1.0;
        let phi = 2.0 * PI * rng.f();
        let r = (1.0 - z * z).sqrt();
        let dir = DVec3::new(r * phi.cos(), z, r * phi.sin());
        let dist = reach * (1.2 + 0.3 * rng.f());
        cases.push(
            json!({"id": format!("shoulder_cone-{:04}", REACHABLE + i), "reachable": false,
            "target": {"position": arr(dir * dist)}, "q_star": null, "q0": q0,
            "min_position_error": dist - reach}),
        );
    }
    json!({"name": "shoulder_cone", "chain": "shoulder_arm", "goal": "position", "cases": cases})
}

const SUPPORT: [&str; 4] = ["l_sole", "l_toe_tip", "r_sole", "r_toe_tip"];

/// Whether the centre of mass of `q` is over its own support polygon.
fn balanced(spec: &ChainSpec, q: &[f64]) -> bool {
    let f = judge_frames(spec, q);
    let ground: Vec<_> = SUPPORT
        .iter()
        .map(|e| support::ground(effector_at(spec, &f, e).unwrap().0))
        .collect();
    let c = centre_of_mass(spec, &f).unwrap();
    support::distance(&support::convex_hull(&ground), support::ground(c)) == 0.0
}

fn humanoid_set(spec: &ChainSpec, rng: &mut Rng, name: &str, balance: bool) -> Value {
    let q0 = start_q(spec);
    let goals = [("l_sole", 0), ("r_sole", 0), ("l_hand", 1), ("r_hand", 1)];
    let mut cases = Vec::new();
    let mut draws = 0;
    for i in 0..REACHABLE + UNREACHABLE {
        let reachable = i < REACHABLE;
        let q = loop {
            draws += 1;
            let q = random_q(spec, rng, "hips");
            if !balance || balanced(spec, &q) {
                break q;
            }
        };
        let f = judge_frames(spec, &q);
        let mut targets: Vec<Value> = goals
            .iter()
            .map(|(e, _)| {
                let (p, r) = effector_at(spec, &f, e).unwrap();
                json!({"position": arr(p), "orientation": wxyz(r)})
            })
            .collect();
        if !reachable {
            let hand = 2 + i % 2;
            let pelvis = DVec3::new(0.0, 0.95, 0.0);
            let ahead = pelvis + DVec3::new(0.5 * rng.f() - 0.25, 0.3 * rng.f(), 4.0);
            targets[hand]["position"] = arr(ahead);
        }
        cases.push(
            json!({"id": format!("{name}-{i:04}"), "reachable": reachable,
            "targets": targets, "q_star": if reachable { json!(q) } else { Value::Null },
            "q0": q0}),
        );
    }
    eprintln!("{name}: {draws} draws for {} cases", cases.len());
    let mut set = json!({"name": name, "chain": "humanoid", "goal": "multi",
        "goals": goals.iter().map(|(e, p)| json!({"effector": e, "kind": "pose", "priority": p}))
            .collect::<Vec<_>>(),
        "cases": cases});
    if balance {
        set["balance"] = json!({"support": SUPPORT, "priority": 0});
    }
    set
}

fn main() {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "benches/data/ik_whole_body.json".into());
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let src = std::fs::read_to_string(root.join("scripts/humanoid.kin")).unwrap();
    let (model, _) = kinema::lang::eval_source("humanoid.kin", &src).unwrap();
    let human = humanoid_chain(&model.skeletons[0]);
    let arm = shoulder_chain();
    let human_spec: ChainSpec = serde_json::from_value(human.clone()).unwrap();
    let arm_spec: ChainSpec = serde_json::from_value(arm.clone()).unwrap();
    let mut rng = Rng(SEED);
    let sets = vec![
        shoulder_set(&arm_spec, &mut rng),
        humanoid_set(&human_spec, &mut rng, "humanoid_4goals", false),
        humanoid_set(&human_spec, &mut rng, "humanoid_balance", true),
    ];
    let doc = json!({
        "format": "ik-cases/2",
        "generator": "cargo run --release --example ik_cases_gen -- benches/data/ik_whole_body.json",
        "seed": SEED, "n_reachable_per_set": REACHABLE, "units": "metres, radians, kg",
        "success": {"position_tolerance": 1e-4, "orientation_tolerance": 1e-3,
                    "max_iterations": 200, "limit_slack": 1e-9},
        "chains": {"shoulder_arm": arm, "humanoid": human},
        "sets": sets,
    });
    let text = serde_json::to_string(&doc).unwrap();
    // Validate what was written with the reader the bench uses.
    kinema::ik::cases::CasesFile::parse(&text, &out).unwrap();
    std::fs::write(&out, text + "\n").unwrap();
    eprintln!("wrote {out}");
}
