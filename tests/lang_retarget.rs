#![allow(clippy::unwrap_used, clippy::expect_used)]
#[test]
fn dbg() {
    let loader = kinema::script::ScriptLoader::default();
    let r = kinema::lang::load_file_with(std::path::Path::new("/tmp/rl/s.kin"), None, &loader);
    let (m, _) = r.unwrap();
    eprintln!("anims {}", m.animations.len());
}
