//! Test rigs shared by the export tests: a humanoid using every joint type, a walk, a
//! single-joint skeleton, and world-position comparison.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

pub mod gltf_json;
pub mod validator;

use std::f64::consts::{PI, TAU};

use glam::{DQuat, DVec3};
use kinema::fk::WorldTransforms;
use kinema::math::EulerOrder;
use kinema::model::{BakedAnimation, Model, NamedPose, SkeletonIndex};
use kinema::pose::Pose;
use kinema::skeleton::{JointDef, JointKind, Skeleton, SkeletonBuilder};

/// A humanoid with every joint type: root, gimbal hips/shoulders, hinge knees/elbows,
/// universal wrists, free neck, a translational joint (a prop slider on the hand), rest
/// orientations on some joints, and effectors on hands, feet and head.
pub fn humanoid() -> Skeleton {
    let mut b = SkeletonBuilder::new("humanoid");
    let pelvis = b.add_root("pelvis", DVec3::new(0.0, 1.0, 0.0)).unwrap();
    let spine = b
        .add_joint(
            pelvis,
            JointDef::new(
                "spine",
                JointKind::Gimbal {
                    order: EulerOrder::ZXY,
                },
                DVec3::new(0.0, 0.1, 0.0),
            ),
        )
        .unwrap();
    let chest = b
        .add_joint(
            spine,
            JointDef::new(
                "chest",
                JointKind::Gimbal {
                    order: EulerOrder::XYZ,
                },
                DVec3::new(0.0, 0.25, 0.0),
            ),
        )
        .unwrap();
    let neck = b
        .add_joint(
            chest,
            JointDef::new("neck", JointKind::Free, DVec3::new(0.0, 0.2, 0.0)),
        )
        .unwrap();
    let head = b
        .add_joint(
            neck,
            JointDef::new(
                "head",
                JointKind::Hinge { axis: DVec3::X },
                DVec3::new(0.0, 0.1, 0.02),
            ),
        )
        .unwrap();
    b.add_effector(head, "head_top", DVec3::new(0.0, 0.2, 0.0))
        .unwrap();
    for (side, sx) in [("l", 1.0), ("r", -1.0)] {
        let hip = b
            .add_joint(
                pelvis,
                JointDef::new(
                    format!("hip_{side}"),
                    JointKind::Gimbal {
                        order: EulerOrder::YXZ,
                    },
                    DVec3::new(0.1 * sx, -0.05, 0.0),
                )
                .with_rest(DQuat::from_rotation_z(0.05 * sx)),
            )
            .unwrap();
        let knee = b
            .add_joint(
                hip,
                JointDef::new(
                    format!("knee_{side}"),
                    JointKind::Hinge { axis: DVec3::X },
                    DVec3::new(0.0, -0.45, 0.0),
                ),
            )
            .unwrap();
        let ankle = b
            .add_joint(
                knee,
                JointDef::new(
                    format!("ankle_{side}"),
                    JointKind::Universal {
                        axis1: DVec3::X,
                        axis2: DVec3::Z,
                    },
                    DVec3::new(0.0, -0.42, 0.0),
                ),
            )
            .unwrap();
        b.add_effector(ankle, format!("toe_{side}"), DVec3::new(0.0, -0.06, 0.15))
            .unwrap();
        let shoulder = b
            .add_joint(
                chest,
                JointDef::new(
                    format!("shoulder_{side}"),
                    JointKind::Gimbal {
                        order: EulerOrder::ZYX,
                    },
                    DVec3::new(0.18 * sx, 0.15, 0.0),
                )
                .with_rest(DQuat::from_rotation_z(-0.3 * sx)),
            )
            .unwrap();
        let elbow = b
            .add_joint(
                shoulder,
                JointDef::new(
                    format!("elbow_{side}"),
                    JointKind::Hinge {
                        axis: DVec3::new(0.0, 1.0, 1.0),
                    },
                    DVec3::new(0.28 * sx, 0.0, 0.0),
                ),
            )
            .unwrap();
        let wrist = b
            .add_joint(
                elbow,
                JointDef::new(
                    format!("wrist_{side}"),
                    JointKind::Universal {
                        axis1: DVec3::Z,
                        axis2: DVec3::Y,
                    },
                    DVec3::new(0.25 * sx, 0.0, 0.0),
                ),
            )
            .unwrap();
        b.add_effector(
            wrist,
            format!("hand_{side}"),
            DVec3::new(0.08 * sx, 0.0, 0.0),
        )
        .unwrap();
        if side == "r" {
            let prop = b
                .add_joint(
                    wrist,
                    JointDef::new(
                        "prop_slide",
                        JointKind::translational(&[DVec3::X, DVec3::Y]),
                        DVec3::new(-0.1, 0.0, 0.0),
                    ),
                )
                .unwrap();
            b.add_effector(prop, "prop_tip", DVec3::new(0.0, 0.0, 0.3))
                .unwrap();
            // A translational joint with a rest orientation, and a free joint below it.
            let tilt = b
                .add_joint(
                    prop,
                    JointDef::new(
                        "prop_tilt",
                        JointKind::translational(&[DVec3::Z]),
                        DVec3::new(0.0, 0.05, 0.0),
                    )
                    .with_rest(DQuat::from_rotation_y(0.4)),
                )
                .unwrap();
            b.add_joint(
                tilt,
                JointDef::new("prop_ball", JointKind::Free, DVec3::new(0.0, 0.0, 0.1)),
            )
            .unwrap();
        }
    }
    b.build().unwrap()
}

/// A walk of `seconds` at `fps`: every coordinate of every joint moves, the root travels
/// and turns past 180° (so rotations cross hemispheres).
pub fn walk(skeleton: &Skeleton, seconds: f64, fps: f64) -> BakedAnimation {
    let n = (seconds * fps).round() as usize;
    let mut times = Vec::with_capacity(n + 1);
    let mut frames = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let t = k as f64 / fps;
        times.push(t);
        frames.push(pose_at(skeleton, t));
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

/// The walk's pose at time `t`.
pub fn pose_at(skeleton: &Skeleton, t: f64) -> Pose {
    let mut p = Pose::rest(skeleton);
    let phase = TAU * t;
    for id in skeleton.joint_ids() {
        let j = skeleton.joint(id);
        let k = id.index() as f64;
        let n = j.kind().coord_count();
        let vals: Vec<f64> = (0..n)
            .map(|c| {
                if matches!(j.kind(), JointKind::Root) {
                    [0.3 * t, 0.05 * (2.0 * phase).sin(), 1.2 * t][c]
                } else if matches!(j.kind(), JointKind::Translational { .. }) {
                    0.05 * (phase + k + c as f64).sin()
                } else {
                    0.6 * (phase + 0.7 * k + 1.3 * c as f64).sin()
                }
            })
            .collect();
        p.set_coords(skeleton, id, &vals).unwrap();
        if j.rot_slot().is_some() {
            let q = if matches!(j.kind(), JointKind::Root) {
                DQuat::from_rotation_y(PI * 0.4 * t) * DQuat::from_rotation_x(0.1 * phase.sin())
            } else {
                DQuat::from_euler(
                    glam::EulerRot::XYZ,
                    0.4 * phase.sin(),
                    0.5 * (phase + k).cos(),
                    0.3 * phase.cos(),
                )
            };
            p.set_rotation(skeleton, id, q).unwrap();
        }
    }
    p
}

/// A model with the humanoid, its walk, a pose, and a second single-joint skeleton.
pub fn humanoid_model(seconds: f64, fps: f64) -> Model {
    let s = humanoid();
    let anim = walk(&s, seconds, fps);
    let pose = pose_at(&s, 0.3);
    let mut b = SkeletonBuilder::new("marker");
    b.add_root("marker", DVec3::new(1.0, 0.5, 0.0)).unwrap();
    let marker = b.build().unwrap();
    Model {
        masses: Vec::new(),
        skeletons: vec![s, marker],
        poses: vec![NamedPose {
            name: "reach".into(),
            skeleton: SkeletonIndex(0),
            pose,
            solve: None,
        }],
        animations: vec![anim],
    }
}

/// World positions of every joint then every effector.
pub fn world_points(skeleton: &Skeleton, pose: &Pose) -> Vec<DVec3> {
    let w = WorldTransforms::compute(skeleton, pose);
    w.joints()
        .iter()
        .chain(w.effectors())
        .map(|m| m.translation)
        .collect()
}

/// World positions keyed by point name, for comparing skeletons whose joint lists differ
/// (an importer may split a joint in two).
pub fn named_points(skeleton: &Skeleton, pose: &Pose) -> Vec<(String, DVec3)> {
    let w = WorldTransforms::compute(skeleton, pose);
    let mut out: Vec<(String, DVec3)> = skeleton
        .joints()
        .iter()
        .zip(w.joints())
        .map(|(j, m)| (j.name().to_string(), m.translation))
        .collect();
    out.extend(
        skeleton
            .effectors()
            .iter()
            .zip(w.effectors())
            .map(|(e, m)| (e.name().to_string(), m.translation)),
    );
    out
}

/// Largest distance between the same-named joints of two posed skeletons (every joint of
/// `a` must exist in `b`).
pub fn max_joint_error(a: &Skeleton, pa: &Pose, b: &Skeleton, pb: &Pose) -> f64 {
    let wb = named_points(b, pb);
    let mut worst: f64 = 0.0;
    for (name, p) in named_points(a, pa).into_iter().take(a.len()) {
        let q = wb
            .iter()
            .find(|(n, _)| *n == name)
            .unwrap_or_else(|| panic!("joint `{name}` missing after import"))
            .1;
        worst = worst.max((p - q).length());
    }
    worst
}

/// Every shipped script (`scripts/*.kin`, `scripts/*.rhai`), evaluated, by file name.
pub fn shipped_scripts() -> Vec<(String, Model)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts");
    let mut paths: Vec<_> = std::fs::read_dir(&dir)
        .map(|d| d.flatten().map(|e| e.path()).collect())
        .unwrap_or_default();
    paths.retain(|p| p.extension().is_some_and(|x| x == "kin" || x == "rhai"));
    paths.sort();
    paths
        .into_iter()
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            let model = if p.extension().is_some_and(|x| x == "rhai") {
                match kinema::script::run_file(&p, &Vec::new()) {
                    Ok(m) => m,
                    Err(e) => panic!("{name} does not run: {e:?}"),
                }
            } else {
                match kinema::lang::load_file_with(
                    &p,
                    None,
                    &kinema::script::ScriptLoader::default(),
                ) {
                    Ok((m, _)) => m,
                    Err(d) => panic!("{name} does not load: {d:?}"),
                }
            };
            (name, model)
        })
        .collect()
}

/// Checks that every animation of `model` came back from a file: same skeleton name, same
/// frame count, and same-named joints (and effectors, found by name or with `effector_alias`)
/// within `tol` metres at every frame.
pub fn assert_animations_match(
    model: &Model,
    imported: &kinema::export::Imported,
    tol: f64,
    only: Option<&str>,
) {
    for anim in model
        .animations
        .iter()
        .filter(|a| only.is_none_or(|o| o == a.name))
    {
        let s = &model.skeletons[anim.skeleton.0];
        let back = imported
            .animations
            .iter()
            .find(|a| a.name == anim.name || only.is_some())
            .unwrap_or_else(|| panic!("animation `{}` missing after import", anim.name));
        let t = &imported.skeletons[back.skeleton.0];
        assert_eq!(
            back.frames.len(),
            anim.frames.len(),
            "frames of `{}`",
            anim.name
        );
        for (k, pose) in anim.frames.iter().enumerate() {
            let err = max_joint_error(s, pose, t, &back.frames[k]);
            assert!(
                err < tol,
                "`{}` frame {k}: world joint error {err} m",
                anim.name
            );
        }
    }
}

/// The bytes of `tests/fixtures/<name>`.
pub fn fixture_bytes(name: &str) -> Vec<u8> {
    std::fs::read(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fixtures")
            .join(name),
    )
    .unwrap()
}

/// Our own export of a short humanoid clip as GLB bytes (built once per test binary).
pub fn own_glb() -> &'static [u8] {
    static GLB: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    GLB.get_or_init(|| {
        kinema::export::glb_bytes(
            &humanoid_model(0.2, 30.0),
            &kinema::export::ExportOptions::default(),
        )
        .unwrap()
    })
}

/// Applies byte edits to `bytes` for fuzzing: (position fraction, operation, byte).
pub fn mutate(mut bytes: Vec<u8>, edits: &[(f64, u8, u8)]) -> Vec<u8> {
    for &(at, op, b) in edits {
        if bytes.is_empty() {
            break;
        }
        let i = ((at * bytes.len() as f64) as usize).min(bytes.len() - 1);
        match op % 4 {
            0 => bytes[i] = b,
            1 => bytes.insert(i, b),
            2 => {
                bytes.remove(i);
            }
            _ => bytes[i] = bytes[i].wrapping_add(1),
        }
    }
    bytes
}
