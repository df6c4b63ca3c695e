//! Keyframe animation on the 60-joint humanoid: sampling one frame of a clip that keys
//! every joint, and baking 60 s at 120 fps (7201 frames) of a walk with 4 pinned
//! effectors (both feet during their stances, both hands in short holds), IK solved per
//! frame by `PositionDls` (the reaching pose nearest the interpolated one, warm-started
//! with the previous frame's correction) and by `IkFrameSolver` (the same, with the IK
//! layer's DLS as its fallback; the language's default). Aims: a sample under 5 µs, a
//! bake under 0.25 s (240x real time).

use criterion::{Criterion, criterion_group, criterion_main};
use kinema::anim::{
    Clip, ClipBuilder, IkFrameSolver, IkTarget, IkTrack, Interpolation, PositionDls, ScalarKey,
    bake,
};
use kinema::pose::Pose;
use kinema::skeleton::{PointId, Skeleton};
use std::hint::black_box;

/// A walk of `cycles` 2-s cycles; every other joint keyed every 0.5 s with a small
/// oscillation inside its limits, so the clip has a channel for every coordinate.
fn walk(s: &Skeleton, cycles: usize) -> Option<Clip> {
    let mut b = ClipBuilder::new(s, "walk");
    let pelvis = s.find("pelvis").ok()?;
    let thigh = [s.find("thigh_l").ok()?, s.find("thigh_r").ok()?];
    let calf = [s.find("calf_l").ok()?, s.find("calf_r").ok()?];
    let legs = [thigh[0], thigh[1], calf[0], calf[1]];
    let others: Vec<_> = s
        .joint_ids()
        .filter(|j| *j != pelvis && !legs.contains(j))
        .collect();
    let end = 2.0 * cycles as f64;
    let mut pose = Pose::rest(s);
    for k in 0..=4 * cycles {
        let t = 0.5 * k as f64;
        let q: Vec<f64> = (0..s.q_len())
            .map(|i| 0.05 * (t * 1.3 + i as f64 * 0.7).sin())
            .collect();
        pose.set_q(s, &q).ok()?;
        pose.clamp_to_limits(s);
        b.key_joints(t, &pose, &others).ok()?;
    }
    let lin = Interpolation::Linear;
    for k in 0..=2 * cycles {
        let t = k as f64;
        b.key_coord(pelvis, 1, ScalarKey::new(t, 0.9, lin)).ok()?;
        b.key_coord(pelvis, 2, ScalarKey::new(t, 0.5 * t, lin))
            .ok()?;
        let (l, r) = if k % 2 == 0 { (-0.4, 0.2) } else { (0.2, -0.4) };
        b.key_coord(thigh[0], 0, ScalarKey::new(t, l, lin)).ok()?;
        b.key_coord(thigh[1], 0, ScalarKey::new(t, r, lin)).ok()?;
    }
    let bz = Interpolation::Bezier;
    for c in 0..cycles {
        let t = 2.0 * c as f64;
        for (dt, l, r) in [
            (0.0, 0.2, 0.2),
            (0.5, 0.2, 1.0),
            (1.0, 0.2, 0.2),
            (1.5, 1.0, 0.2),
        ] {
            b.key_coord(calf[0], 0, ScalarKey::new(t + dt, l, bz))
                .ok()?;
            b.key_coord(calf[1], 0, ScalarKey::new(t + dt, r, bz))
                .ok()?;
        }
    }
    b.key_coord(calf[0], 0, ScalarKey::new(end, 0.2, bz)).ok()?;
    b.key_coord(calf[1], 0, ScalarKey::new(end, 0.2, bz)).ok()?;
    b.build().ok()
}

fn pins(s: &Skeleton, cycles: usize) -> Option<Vec<IkTrack>> {
    let e = |n: &str| s.find_effector(n).ok().map(PointId::Effector);
    let (fl, fr, hl, hr) = (
        e("foot_l_sole")?,
        e("foot_r_sole")?,
        e("hand_l_tip")?,
        e("hand_r_tip")?,
    );
    let mut tracks = Vec::new();
    for c in 0..cycles {
        let t = 2.0 * c as f64;
        for (p, a, b, blend) in [
            (fl, t, t + 1.0, 0.2),
            (fr, t + 1.0, t + 2.0, 0.2),
            (hl, t + 0.3, t + 0.7, 0.1),
            (hr, t + 1.3, t + 1.7, 0.1),
        ] {
            tracks.push(
                IkTrack::new(s, p, a, b, IkTarget::Pin)
                    .ok()?
                    .with_blend(s, 0.0, blend)
                    .ok()?,
            );
        }
    }
    Some(tracks)
}

fn bench_anim(c: &mut Criterion) {
    let Ok(s) = kinema::rigs::humanoid() else {
        return;
    };
    let Some(clip) = walk(&s, 30) else { return };
    let Some(tracks) = pins(&s, 30) else { return };
    let mut group = c.benchmark_group("anim");
    let mut pose = Pose::rest(&s);
    let mut t = 0.0;
    group.bench_function(
        format!(
            "sample humanoid ({} joints, {:?} channels)",
            s.len(),
            clip.channel_counts()
        ),
        |b| {
            b.iter(|| {
                t = (t + 0.0123) % 60.0;
                clip.sample(black_box(t), &mut pose)
            });
        },
    );
    group.sample_size(10);
    group.bench_function(
        "bake 60 s at 120 fps, 4 pinned effectors, PositionDls",
        |b| {
            b.iter(|| bake(&s, &clip, 120.0, &tracks, &mut PositionDls::default()));
        },
    );
    group.bench_function(
        "bake 60 s at 120 fps, 4 pinned effectors, IkFrameSolver",
        |b| {
            b.iter(|| bake(&s, &clip, 120.0, &tracks, &mut IkFrameSolver::default()));
        },
    );
    group.finish();
    // One bake's metrics per solver, for the note.
    for (name, baked) in [
        (
            "PositionDls",
            bake(&s, &clip, 120.0, &tracks, &mut PositionDls::default()),
        ),
        (
            "IkFrameSolver",
            bake(&s, &clip, 120.0, &tracks, &mut IkFrameSolver::default()),
        ),
    ] {
        let Ok(baked) = baked else { continue };
        let worst = baked
            .metrics
            .pins
            .iter()
            .map(|p| p.drift_max)
            .fold(0.0, f64::max);
        let without = baked
            .metrics
            .pins
            .iter()
            .map(|p| p.drift_max_without)
            .fold(f64::INFINITY, f64::min);
        println!(
            "bake ({name}): {} frames, {:?}, worst pinned drift {worst:.2e} m, smallest unpinned drift {without:.2e} m",
            baked.frames.len(),
            baked.metrics.solves
        );
    }
}

criterion_group!(benches, bench_anim);
criterion_main!(benches);
