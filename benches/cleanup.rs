//! Footskate cleanup of 60 s of 120 fps motion on `scripts/humanoid.kin` (22 joints): the
//! walk cycle of `scripts/walk.kin` without its pins (so its feet slide), sampled at 120 fps
//! and repeated 60 times, one stride further each time, as an imported take would come in
//! (a clip keyed at every frame: 7201 frames). One iteration is the whole of
//! `kinema cleanup` but the files: contacts found on both feet, pins solved per frame,
//! skate and steps measured before and after. Aim: under 0.5 s.

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec3;
use kinema::anim::{ContactParams, clean_up, find_feet, frame_clip};
use kinema::pose::Pose;
use kinema::skeleton::{JointId, Skeleton};
use std::hint::black_box;

/// The walk without pins at 120 fps, repeated to 60 s: times and frames.
fn take() -> Option<(Skeleton, Vec<f64>, Vec<Pose>)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts");
    let src = std::fs::read_to_string(root.join("walk.kin")).ok()?;
    let src: String = src
        .lines()
        .filter(|l| !l.trim_start().starts_with("pin "))
        .map(|l| format!("{l}\n"))
        .collect();
    let name = root.join("walk_without_pins.kin");
    let backend = kinema::lang::eval::backend::CoreBackend::with_fps(Some(120.0));
    let (model, _) = kinema::lang::eval_source_with(
        &name.display().to_string(),
        &src,
        &kinema::lang::source::FsLoader,
        &backend,
    )
    .ok()?;
    let anim = model.animations.first()?;
    let skeleton = model.skeletons.get(anim.skeleton.0)?.clone();
    let cycle = anim.frames.len() - 1;
    let stride = {
        let first = anim.frames.first()?.coords(&skeleton, JointId::ROOT);
        let last = anim.frames.last()?.coords(&skeleton, JointId::ROOT);
        DVec3::new(last[0] - first[0], 0.0, last[2] - first[2])
    };
    let (mut times, mut frames) = (Vec::new(), Vec::new());
    for rep in 0..60 {
        for k in 0..cycle {
            let mut pose = anim.frames[k].clone();
            let c = pose.coords(&skeleton, JointId::ROOT).to_vec();
            let moved = [
                c[0] + stride.x * rep as f64,
                c[1],
                c[2] + stride.z * rep as f64,
            ];
            pose.set_coords(&skeleton, JointId::ROOT, &moved).ok()?;
            times.push((rep * cycle + k) as f64 / 120.0);
            frames.push(pose);
        }
    }
    times.push(60.0);
    frames.push(frames.last()?.clone());
    Some((skeleton, times, frames))
}

fn bench_cleanup(c: &mut Criterion) {
    let Some((s, times, frames)) = take() else {
        eprintln!("benches/cleanup.rs: the walk did not load");
        return;
    };
    let Ok(feet) = find_feet(&s) else {
        eprintln!("benches/cleanup.rs: no feet");
        return;
    };
    let Ok(clip) = frame_clip(&s, "take", &times, &frames) else {
        return;
    };
    let mut params = ContactParams::default();
    let _ = params.set("speed", 0.4);
    let mut group = c.benchmark_group("cleanup");
    group.sample_size(10);
    group.bench_function("60 s at 120 fps, humanoid (7201 frames, 2 feet)", |b| {
        b.iter(|| {
            black_box(clean_up(&s, &clip, 120.0, &feet, &params).map(|r| r.baked.frames.len()))
        });
    });
    group.finish();
}

criterion_group!(benches, bench_cleanup);
criterion_main!(benches);
