//! Forward kinematics of a 7-joint arm, the 60-joint humanoid and a 500-joint chain.
//! Criterion reports the time per FK pass; divide by the joint count for ns per joint.

use criterion::{Criterion, criterion_group, criterion_main};
use kinema::fk::{WorldTransforms, forward};
use kinema::pose::Pose;
use kinema::skeleton::Skeleton;
use std::hint::black_box;

fn posed(skeleton: &Skeleton) -> Pose {
    let q: Vec<f64> = (0..skeleton.q_len())
        .map(|i| 0.2 * ((i as f64) * 0.77).sin())
        .collect();
    Pose::from_q(skeleton, &q).unwrap_or_else(|_| Pose::rest(skeleton))
}

fn bench_fk(c: &mut Criterion) {
    let rigs: Vec<(&str, Skeleton)> = [
        ("arm7", kinema::rigs::arm7()),
        ("humanoid60", kinema::rigs::humanoid()),
        ("chain500", kinema::rigs::hinge_chain(499, 0.01)),
    ]
    .into_iter()
    .filter_map(|(n, s)| s.ok().map(|s| (n, s)))
    .collect();
    let mut group = c.benchmark_group("fk");
    for (name, skeleton) in &rigs {
        let pose = posed(skeleton);
        let mut world = WorldTransforms::new(skeleton);
        group.bench_function(format!("{name} ({} joints)", skeleton.len()), |b| {
            b.iter(|| forward(black_box(skeleton), black_box(&pose), &mut world));
        });
    }
    group.finish();
}

criterion_group!(benches, bench_fk);
criterion_main!(benches);
