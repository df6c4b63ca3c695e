//! Export of 60 s, 120 fps walks (7201 frames): glTF (`.glb` bytes and `.gltf` + `.bin`
//! bytes, mesh and skin included) and BVH text, for
//! - `scripts/walk.kin`'s humanoid (22 joints): its 1 s cycle sampled at 120 fps by the
//!   language (IK pins included) and repeated 60 times, moving on by one cycle's travel;
//! - a synthetic 60-joint humanoid with every joint type.
//!
//! In memory, so the numbers measure the exporter, not the disk.
#![allow(clippy::unwrap_used)]

use std::f64::consts::TAU;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::{DQuat, DVec3};
use kinema::export::{ExportOptions, bvh_string, glb_bytes, gltf_bytes};
use kinema::math::EulerOrder;
use kinema::model::{BakedAnimation, Model, SkeletonIndex};
use kinema::pose::Pose;
use kinema::skeleton::{DraftId, JointDef, JointKind, Skeleton, SkeletonBuilder};

fn gimbal(order: EulerOrder) -> JointKind {
    JointKind::Gimbal { order }
}

fn add(
    b: &mut SkeletonBuilder,
    parent: DraftId,
    name: &str,
    kind: JointKind,
    offset: DVec3,
) -> DraftId {
    b.add_joint(parent, JointDef::new(name, kind, offset))
        .unwrap()
}

/// 60 joints: pelvis, 4 spine, neck, head, jaw, 2 eyes; per side a clavicle, shoulder, upper
/// arm twist, elbow, forearm twist, wrist, 15 finger joints, hip, knee, ankle, toe.
fn humanoid60() -> Skeleton {
    let mut b = SkeletonBuilder::new("humanoid60");
    let pelvis = b.add_root("pelvis", DVec3::new(0.0, 1.0, 0.0)).unwrap();
    let mut spine = pelvis;
    for k in 0..4 {
        spine = add(
            &mut b,
            spine,
            &format!("spine{k}"),
            gimbal(EulerOrder::ZXY),
            DVec3::new(0.0, 0.12, 0.0),
        );
    }
    let neck = add(
        &mut b,
        spine,
        "neck",
        JointKind::Free,
        DVec3::new(0.0, 0.1, 0.0),
    );
    let head = add(
        &mut b,
        neck,
        "head",
        gimbal(EulerOrder::YXZ),
        DVec3::new(0.0, 0.1, 0.0),
    );
    add(
        &mut b,
        head,
        "jaw",
        JointKind::Hinge { axis: DVec3::X },
        DVec3::new(0.0, -0.03, 0.05),
    );
    add(
        &mut b,
        head,
        "eye_l",
        JointKind::Universal {
            axis1: DVec3::Y,
            axis2: DVec3::X,
        },
        DVec3::new(0.03, 0.05, 0.08),
    );
    add(
        &mut b,
        head,
        "eye_r",
        JointKind::Universal {
            axis1: DVec3::Y,
            axis2: DVec3::X,
        },
        DVec3::new(-0.03, 0.05, 0.08),
    );
    for (s, x) in [("l", 1.0), ("r", -1.0)] {
        let clav = add(
            &mut b,
            spine,
            &format!("clavicle_{s}"),
            gimbal(EulerOrder::XYZ),
            DVec3::new(0.05 * x, 0.05, 0.0),
        );
        let sh = add(
            &mut b,
            clav,
            &format!("shoulder_{s}"),
            JointKind::Free,
            DVec3::new(0.12 * x, 0.0, 0.0),
        );
        let tw = add(
            &mut b,
            sh,
            &format!("arm_twist_{s}"),
            JointKind::Hinge { axis: DVec3::X },
            DVec3::new(0.14 * x, 0.0, 0.0),
        );
        let el = add(
            &mut b,
            tw,
            &format!("elbow_{s}"),
            JointKind::Hinge { axis: DVec3::Y },
            DVec3::new(0.14 * x, 0.0, 0.0),
        );
        let ft = add(
            &mut b,
            el,
            &format!("forearm_twist_{s}"),
            JointKind::Hinge { axis: DVec3::X },
            DVec3::new(0.12 * x, 0.0, 0.0),
        );
        let wr = add(
            &mut b,
            ft,
            &format!("wrist_{s}"),
            JointKind::Universal {
                axis1: DVec3::Z,
                axis2: DVec3::Y,
            },
            DVec3::new(0.12 * x, 0.0, 0.0),
        );
        for f in 0..5 {
            let mut p = wr;
            for k in 0..3 {
                let off = if k == 0 {
                    DVec3::new(0.08 * x, 0.0, 0.02 * (f as f64 - 2.0))
                } else {
                    DVec3::new(0.03 * x, 0.0, 0.0)
                };
                p = add(
                    &mut b,
                    p,
                    &format!("finger{f}_{k}_{s}"),
                    JointKind::Hinge { axis: DVec3::Z },
                    off,
                );
            }
            b.add_effector(
                p,
                format!("finger{f}_tip_{s}"),
                DVec3::new(0.02 * x, 0.0, 0.0),
            )
            .unwrap();
        }
        let hip = add(
            &mut b,
            pelvis,
            &format!("hip_{s}"),
            gimbal(EulerOrder::YXZ),
            DVec3::new(0.1 * x, -0.05, 0.0),
        );
        let knee = add(
            &mut b,
            hip,
            &format!("knee_{s}"),
            JointKind::Hinge { axis: DVec3::X },
            DVec3::new(0.0, -0.45, 0.0),
        );
        let ankle = add(
            &mut b,
            knee,
            &format!("ankle_{s}"),
            JointKind::Universal {
                axis1: DVec3::X,
                axis2: DVec3::Z,
            },
            DVec3::new(0.0, -0.42, 0.0),
        );
        let toe = add(
            &mut b,
            ankle,
            &format!("toe_{s}"),
            JointKind::Hinge { axis: DVec3::X },
            DVec3::new(0.0, -0.05, 0.12),
        );
        b.add_effector(toe, format!("toe_tip_{s}"), DVec3::new(0.0, 0.0, 0.05))
            .unwrap();
    }
    let s = b.build().unwrap();
    assert_eq!(s.len(), 60);
    s
}

fn walk(s: &Skeleton, seconds: f64, fps: f64) -> BakedAnimation {
    let n = (seconds * fps) as usize;
    let mut times = Vec::with_capacity(n + 1);
    let mut frames = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let t = k as f64 / fps;
        let phase = TAU * t;
        let mut p = Pose::rest(s);
        for id in s.joint_ids() {
            let j = s.joint(id);
            let i = id.index() as f64;
            let vals: Vec<f64> = (0..j.kind().coord_count())
                .map(|c| {
                    if matches!(j.kind(), JointKind::Root) {
                        [0.0, 0.02 * (2.0 * phase).sin(), 1.3 * t][c]
                    } else {
                        0.4 * (phase + i + c as f64).sin()
                    }
                })
                .collect();
            p.set_coords(s, id, &vals).unwrap();
            if j.rot_slot().is_some() {
                p.set_rotation(
                    s,
                    id,
                    DQuat::from_rotation_y(0.2 * phase.sin())
                        * DQuat::from_rotation_x(0.1 * phase.cos()),
                )
                .unwrap();
            }
        }
        times.push(t);
        frames.push(p);
    }
    BakedAnimation {
        name: "walk".into(),
        skeleton: SkeletonIndex(0),
        fps,
        times,
        frames,
        pins: Vec::new(),
        goals: Vec::new(),
        contacts: Vec::new(),
        balance: Vec::new(),
    }
}

/// `scripts/walk.kin` at 120 fps, its cycle repeated to `seconds`.
fn walk_kin(seconds: f64) -> Model {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/walk.kin");
    let (mut model, _) = kinema::lang::load_file_with_fps(&path, Some(120.0)).unwrap();
    let cycle = model.find_animation("walk").unwrap().clone();
    let s = &model.skeletons[cycle.skeleton.0];
    let root = s.joint_ids().next().unwrap();
    let first = cycle.frames.first().unwrap().coords(s, root).to_vec();
    let last = cycle.frames.last().unwrap().coords(s, root).to_vec();
    let period = cycle.times.last().unwrap() - cycle.times.first().unwrap();
    let per_cycle = cycle.frames.len() - 1;
    let total = (seconds / period).round() as usize * per_cycle;
    let mut times = Vec::with_capacity(total + 1);
    let mut frames = Vec::with_capacity(total + 1);
    for k in 0..=total {
        let (n, i) = (k / per_cycle, k % per_cycle);
        let (n, i) = if k == total {
            (n - 1, per_cycle)
        } else {
            (n, i)
        };
        let mut pose = cycle.frames[i].clone();
        let p: Vec<f64> = (0..3)
            .map(|a| pose.coords(s, root)[a] + n as f64 * (last[a] - first[a]))
            .collect();
        pose.set_coords(s, root, &p).unwrap();
        times.push(k as f64 / cycle.fps);
        frames.push(pose);
    }
    model.poses.clear();
    model.animations = vec![BakedAnimation {
        times,
        frames,
        pins: Vec::new(),
        goals: Vec::new(),
        contacts: Vec::new(),
        balance: Vec::new(),
        ..cycle
    }];
    model
}

fn bench(c: &mut Criterion) {
    let model = walk_kin(60.0);
    assert_eq!(model.animations[0].frames.len(), 7201);
    let options = ExportOptions::default();
    let mut g = c.benchmark_group("export_walk_kin_60s_120fps_22_joints");
    g.sample_size(10);
    g.bench_function("glb", |b| {
        b.iter(|| glb_bytes(&model, &options).unwrap().len())
    });
    g.bench_function("bvh", |b| {
        b.iter(|| bvh_string(&model, &options).unwrap().len())
    });
    g.finish();

    let s = humanoid60();
    let anim = walk(&s, 60.0, 120.0);
    let model = Model {
        masses: Vec::new(),
        skeletons: vec![s],
        poses: Vec::new(),
        animations: vec![anim],
    };
    let options = ExportOptions::default();
    let mut g = c.benchmark_group("export_walk_60s_120fps_60_joints");
    g.sample_size(10);
    g.bench_function("glb", |b| {
        b.iter(|| glb_bytes(&model, &options).unwrap().len())
    });
    g.bench_function("gltf_bin", |b| {
        b.iter(|| gltf_bytes(&model, &options, "walk.bin").unwrap().1.len())
    });
    g.bench_function("bvh", |b| {
        b.iter(|| bvh_string(&model, &options).unwrap().len())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
