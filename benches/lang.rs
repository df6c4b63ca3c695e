//! Language throughput: parse+check (and check+eval) of a generated 1 MB script, and
//! the check of a 1,000-line script, the rendering of 16,000 errors. `cargo bench --bench lang`.
//!
//! This measures what `kinema check` and `kinema run` do, so it runs with the binary's
//! allocator (mimalloc, src/main.rs); `cargo bench --bench lang --no-default-features`
//! measures the same with the system allocator.

#[cfg(feature = "mimalloc")]
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

use std::fmt::Write as _;
use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use kinema::lang::eval::backend::CoreBackend;
use kinema::lang::source::MemLoader;

/// A script of about `bytes` bytes: arm-like skeletons, each with poses.
#[must_use]
pub fn generate(bytes: usize) -> String {
    let mut s = String::from("// generated\nlet upper = 0.3\nlet fore = upper * 0.8\n");
    let mut i = 0;
    while s.len() < bytes {
        let _ = write!(
            s,
            "skeleton arm{i} {{
  root pelvis at (0, 1, 0) {{
    joint spine: gimbal(ZXY) at (0, 0.1, 0) limits(-30deg..30deg, -20deg..20deg, -45deg..45deg) {{
      joint shoulder: free at (0.2, 0.4, 0) limits(swing: 120deg, twist: -90deg..90deg) {{
        joint elbow: hinge(x) at (0, -upper, 0) limits(-150deg..0deg) {{
          joint wrist: universal(x, z) at (0, -fore, 0) {{
            effector hand at (0, -0.08, 0)
          }}
        }}
      }}
    }}
    joint lift: translational(y) limits(0..10cm)
  }}
}}
pose reach{i} on arm{i} from rest {{
  shoulder = euler(XYZ, 0deg, 0deg, 80deg) // a comment
  elbow = -45deg
  wrist = (10deg, 0deg)
  spine = (5deg, 0deg, 10deg)
  lift = 5cm
  pelvis.position = (0, 1 + 0.02 * sin(30deg), 0)
}}
"
        );
        i += 1;
    }
    s
}

fn check(src: &str) -> bool {
    let (_, d) = kinema::lang::check_with(Path::new("bench.kin"), src, &MemLoader::new());
    d.has_errors()
}

fn benches(c: &mut Criterion) {
    let big = generate(1 << 20);
    let mut g = c.benchmark_group("lang");
    g.throughput(Throughput::Bytes(big.len() as u64));
    g.sample_size(10);
    g.bench_function("parse_check_1mb", |b| {
        b.iter(|| assert!(!check(black_box(&big))))
    });
    g.bench_function("check_eval_1mb", |b| {
        b.iter(|| {
            kinema::lang::eval_source_with(
                "bench.kin",
                black_box(&big),
                &MemLoader::new(),
                &CoreBackend::default(),
            )
            .is_ok()
        })
    });
    g.finish();
    let mut small = generate(1);
    while small.lines().count() < 1000 {
        small = generate(small.len() + 2000);
    }
    let lines: Vec<&str> = small.lines().collect();
    let cut = lines
        .iter()
        .take(1000)
        .rposition(|l| l.starts_with('}'))
        .unwrap_or(0);
    let thousand = lines[..=cut].join("\n");
    let mut g = c.benchmark_group("lang_small");
    g.bench_function("check_1000_lines", |b| {
        b.iter(|| assert!(!check(black_box(&thousand))))
    });
    // Rendering is capped (the first 100 in full, then a count), so 16,000 errors in a
    // 16,000-line file cost about what 100 do: this once took 16.7 s.
    let many: String = (0..16_000).map(|i| format!("let a{i} = zz{i}\n")).collect();
    let (_, errors) = kinema::lang::check_with(Path::new("many.kin"), &many, &MemLoader::new());
    assert_eq!(errors.error_count(), 16_000);
    g.bench_function("render_16000_errors", |b| {
        b.iter(|| black_box(errors.render(100)).len())
    });
    g.finish();
}

criterion_group!(lang, benches);
criterion_main!(lang);
