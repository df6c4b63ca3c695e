//! The preview server's rebuild of `scripts/walk.kin` on a save: check + evaluate (IK pins
//! included) + export of the `.glb` in memory, plus the scene JSON the page fetches with it;
//! exactly what `kinema preview` does per change before it tells the page.
#![allow(clippy::unwrap_used)]

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use kinema::export::ExportOptions;
use kinema::preview::build;
use kinema::preview::scene::scene_json;

fn rebuild(c: &mut Criterion) {
    let walk = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/walk.kin");
    let options = ExportOptions::default();
    assert!(build(&walk, None, &options, &[]).is_ok());
    c.bench_function(
        "preview rebuild walk.kin (check + eval + glb + scene JSON)",
        |b| {
            b.iter(|| {
                let built = build(&walk, None, &options, &[]);
                let scene = built.model.as_ref().map(scene_json);
                std::hint::black_box((built.glb, scene))
            });
        },
    );
}

criterion_group!(benches, rebuild);
criterion_main!(benches);
