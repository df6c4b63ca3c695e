//! `kinema batch` throughput: 200 copies of the walk made 60 s long at 120 fps with its pins
//! (`support/long_walk.rs`: the shipped 22-joint humanoid, each foot pinned at its sole and
//! its toe through every stance), each job parsed, checked, baked with its pins solved per
//! frame and written as `.glb`, with `-j 1` and `-j 2`. Criterion reports the time per batch;
//! frames per second are `200 * 7201 / time`, per core at `-j 1`, and the parallel efficiency
//! is `t(-j 1) / (2 t(-j 2))`. Aims: 100,000 frames per second per core, 90 % efficiency.
//!
//! This measures what `kinema batch` does, so it runs with the binary's allocator (mimalloc,
//! src/main.rs): with glibc's, two jobs' threads contend on its arenas and the bench measured
//! an allocator the CLI does not use. `--no-default-features` measures the system allocator.

#[cfg(feature = "mimalloc")]
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[path = "support/long_walk.rs"]
mod long_walk;

use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, SamplingMode, criterion_group, criterion_main};
use kinema::batch::{BatchOptions, ProgressMode, Shard, plan, read_jobs, run_batch};

/// Copies of the walk (`KINEMA_BATCH_COPIES` overrides it, for a quick profile run).
const COPIES: usize = 200;

fn copies() -> usize {
    std::env::var("KINEMA_BATCH_COPIES")
        .ok()
        .and_then(|v| v.parse().ok())
        .filter(|&n| n > 0)
        .unwrap_or(COPIES)
}
/// Frames of each: 60 s at 120 fps, both ends included.
const FRAMES: usize = 7201;

fn workspace() -> Option<tempfile::TempDir> {
    let dir = tempfile::tempdir().ok()?;
    let clips = dir.path().join("clips");
    std::fs::create_dir_all(&clips).ok()?;
    let scripts = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts");
    for name in ["walk.kin", "humanoid.kin"] {
        std::fs::copy(scripts.join(name), clips.join(name)).ok()?;
    }
    let text = long_walk::long_walk(60, 120);
    for i in 0..copies() {
        std::fs::write(clips.join(format!("walk_{i:03}.kin")), &text).ok()?;
    }
    let jobs = "[[job]]\ninputs = [\"clips/walk_*.kin\"]\noutput = \"out/{stem}.glb\"\nrun = { anim = \"long_walk\" }\n";
    std::fs::write(dir.path().join("jobs.toml"), jobs).ok()?;
    Some(dir)
}

fn bench_batch(c: &mut Criterion) {
    let Some(dir) = workspace() else { return };
    let jobs_path = dir.path().join("jobs.toml");
    let Ok(text) = std::fs::read_to_string(&jobs_path) else {
        return;
    };
    let Ok(file) = read_jobs("jobs.toml", &text, dir.path().to_path_buf()) else {
        return;
    };
    let Ok(list) = plan(&file) else { return };
    let mut group = c.benchmark_group("batch");
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(1));
    for threads in [1, 2] {
        let options = BatchOptions {
            threads: Some(threads),
            shard: Shard::ALL,
            force: true,
            progress: ProgressMode::Silent,
        };
        group.bench_function(
            format!("{} walks x {FRAMES} pinned frames, -j {threads}", copies()),
            |b| {
                b.iter(|| {
                    let run = run_batch(&file, &jobs_path, &list, &options);
                    assert!(run.is_ok_and(|r| r.failed() == 0 && r.records.len() == copies()));
                });
            },
        );
    }
    group.finish();
}

criterion_group!(benches, bench_batch);
criterion_main!(benches);
