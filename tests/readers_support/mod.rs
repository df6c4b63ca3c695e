//! Test support for tests/readers_rigs.rs: a spread of rigs and motions (the shipped
//! scripts and `tests/fixtures/readers/general_rig.rhai` with arguments), Kinema's own world
//! positions of every joint and effector at every exported frame, the positions other
//! programs show (three.js through `three_points.mjs`, Blender through `blender_points.py`,
//! Assimp through `assimp_points.c`, with what Assimp is known to misread stated in
//! `assimp_bvh_view` and `assimp_gltf_view`), and their comparison against a tolerance
//! stated from f32 storage.

#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use glam::DVec3;
use kinema::export::{frame_times, resample};
use kinema::fk::WorldTransforms;
use kinema::model::{BakedAnimation, Model};
use kinema::script::{Runner, ScriptLoader, load_file};

/// One rig and motion: a script, its generator arguments, the animation to export.
pub struct Rig {
    pub name: &'static str,
    pub script: PathBuf,
    pub args: Vec<(String, String)>,
    pub anim: &'static str,
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn general(name: &'static str, args: &[(&str, &str)]) -> Rig {
    Rig {
        name,
        script: root().join("tests/fixtures/readers/general_rig.rhai"),
        args: args
            .iter()
            .map(|(k, v)| ((*k).to_string(), (*v).to_string()))
            .collect(),
        anim: "take",
    }
}

/// The spread: every joint type and gimbal order (each general rig has a hinge, a universal,
/// a free joint, a 1-3 DOF slide and gimbals in all six orders, 40 % with rest rotations),
/// a 60-joint chain, a 30-child star, zero-length and 100 m bones, non-ASCII and 63-byte
/// names, a one-frame and a 40 s take, bezier, linear, step, catmull-rom, squad and nlerp
/// keys, 24, 60 and 29.97 fps, keys off the frame grid, the shipped scripts' IK goals and pins, and joints named like the
/// exporter's mesh nodes or its skeleton, and two skeletons with the same joint names.
pub fn rigs() -> Vec<Rig> {
    let mut rigs = vec![
        general("seed1", &[("seed", "1")]),
        general("seed2", &[("seed", "2")]),
        general("step", &[("seed", "12"), ("mode", "2")]),
        general("linear", &[("seed", "11"), ("mode", "1")]),
        general("catmull_rom", &[("seed", "13"), ("mode", "3")]),
        general("squad", &[("seed", "14"), ("mode", "4")]),
        general("nlerp", &[("seed", "15"), ("mode", "5")]),
        general("non_ascii_names", &[("seed", "21"), ("names", "1")]),
        general("long_names", &[("seed", "22"), ("names", "2")]),
        general("zero_and_100m_bones", &[("seed", "23"), ("bones", "1")]),
        general(
            "chain60",
            &[("seed", "24"), ("shape", "1"), ("joints", "60")],
        ),
        general(
            "star30",
            &[("seed", "25"), ("shape", "2"), ("joints", "30")],
        ),
        general("one_frame", &[("seed", "26"), ("keys", "1")]),
        general(
            "forty_seconds",
            &[
                ("seed", "27"),
                ("keys", "30"),
                ("duration", "40"),
                ("joints", "10"),
            ],
        ),
        general("fps24", &[("seed", "28"), ("fps", "24.0")]),
        general("fps60", &[("seed", "29"), ("fps", "60.0")]),
        general("fps29_97", &[("seed", "30"), ("fps", "29.97")]),
        general(
            "keys_off_the_grid",
            &[("seed", "31"), ("duration", "1.37"), ("fps", "10.0")],
        ),
    ];
    for (name, script, anim) in [
        ("arm_wave", "scripts/arm_wave.kin", "wave"),
        ("centipede_crawl", "scripts/centipede_crawl.kin", "crawl"),
        ("tentacle_wave", "scripts/tentacle_wave.rhai", "wave"),
        (
            "name_clash",
            "tests/fixtures/readers/name_clash.kin",
            "swing",
        ),
        (
            "two_skeletons",
            "tests/fixtures/readers/two_skeletons.kin",
            "bow",
        ),
    ] {
        rigs.push(Rig {
            name,
            script: root().join(script),
            args: Vec::new(),
            anim,
        });
    }
    rigs
}

/// Kinema's side of one rig: the model, and the exported animation's times, every joint's
/// and effector's world position per frame, and each point's depth below the root.
pub struct Truth {
    pub model: Model,
    pub fps: f64,
    pub times: Vec<f64>,
    pub points: BTreeMap<String, Vec<DVec3>>,
    pub depth: BTreeMap<String, usize>,
    /// The skeleton's name and its joint names (the other points are effectors).
    pub skeleton: String,
    pub joints: Vec<String>,
    /// The largest distance of any point from the origin at any frame (m).
    pub extent: f64,
}

/// Evaluates `rig` as `kinema run` does and runs Kinema's FK at every frame.
pub fn truth(rig: &Rig) -> Truth {
    let loaded = load_file(
        &rig.script,
        "run",
        None,
        &rig.args,
        &ScriptLoader::default(),
        &Runner::default(),
    )
    .unwrap_or_else(|e| panic!("{}: {e}", rig.name));
    let model = loaded.model;
    let anim = model
        .animations
        .iter()
        .find(|a| a.name == rig.anim)
        .unwrap_or_else(|| panic!("{}: no animation {}", rig.name, rig.anim))
        .clone();
    Truth::of(model, &anim)
}

impl Truth {
    /// Kinema's FK of every frame of `anim`, an animation of `model`.
    pub fn of(model: Model, anim: &BakedAnimation) -> Truth {
        let skeleton = &model.skeletons[anim.skeleton.0];
        let mut points: BTreeMap<String, Vec<DVec3>> = BTreeMap::new();
        let mut extent: f64 = 0.0;
        for pose in &anim.frames {
            let w = WorldTransforms::compute(skeleton, pose);
            let joints = skeleton.joints().iter().map(|j| j.name()).zip(w.joints());
            let effectors = skeleton
                .effectors()
                .iter()
                .map(|e| e.name())
                .zip(w.effectors());
            for (name, t) in joints.chain(effectors) {
                points.entry(name.into()).or_default().push(t.translation);
                extent = extent.max(t.translation.length());
            }
        }
        let mut depth = BTreeMap::new();
        for j in skeleton.joints() {
            depth.insert(j.name().to_string(), j.depth());
        }
        for e in skeleton.effectors() {
            depth.insert(e.name().to_string(), skeleton.joint(e.joint()).depth() + 1);
        }
        Truth {
            fps: anim.fps,
            times: anim.times.clone(),
            points,
            depth,
            skeleton: skeleton.name().to_string(),
            joints: skeleton
                .joints()
                .iter()
                .map(|j| j.name().to_string())
                .collect(),
            extent,
            model,
        }
    }

    /// What a BVH file of the same take holds: BVH frames stand one `Frame Time` apart, so
    /// a take whose keys are off its frame grid is resampled onto it (as the writer does),
    /// and frame `k` is at `k / fps`: an end off the grid (1.37 s at 10 fps) is the next
    /// frame's time (1.4 s), where a clamped take holds its end pose.
    pub fn on_grid(&self, anim: &str) -> Truth {
        let a = self
            .model
            .animations
            .iter()
            .find(|a| a.name == anim)
            .unwrap();
        let grid = frame_times(a.times[0], *a.times.last().unwrap(), a.fps);
        let mut a = if grid.len() == a.times.len() {
            a.clone()
        } else {
            let joints = self.model.skeletons[a.skeleton.0].len();
            resample(a, a.fps, joints).unwrap()
        };
        let t0 = a.times[0];
        for (k, t) in a.times.iter_mut().enumerate() {
            *t = t0 + k as f64 / a.fps;
        }
        Truth::of(self.model.clone(), &a)
    }

    /// The tolerance at a point (m): f32 keeps about 7 digits, and each level of the tree
    /// composes one more rounded transform, so 2e-6 of the rig's extent per level (BVH's six
    /// decimals, 5e-7 m and 1.7e-8 rad, fit in it). A wrong rotation order, a unit or a
    /// frame off are centimetres.
    pub fn tolerance(&self, name: &str) -> f64 {
        2e-6 * (1.0 + self.extent) * (1.0 + self.depth.get(name).copied().unwrap_or(0) as f64)
    }
}

/// How far a reader's positions are from Kinema's.
#[derive(Debug, Default)]
pub struct Compared {
    /// The largest error (m), where, at which frame, and that point's tolerance.
    pub worst: f64,
    pub at: String,
    pub frame: usize,
    /// The largest error relative to its point's tolerance (1 is the bound).
    pub worst_ratio: f64,
    /// Names Kinema has and the reader does not show (or shows a different frame count of).
    pub missing: Vec<String>,
}

/// Compares the reader's `points` with Kinema's, for the names `only` keeps.
pub fn compare(
    truth: &Truth,
    points: &BTreeMap<String, Vec<DVec3>>,
    only: impl Fn(&str) -> bool,
) -> Compared {
    let mut c = Compared::default();
    for (name, want) in &truth.points {
        if !only(name) {
            continue;
        }
        let Some(got) = points.get(name).filter(|g| g.len() == want.len()) else {
            c.missing.push(name.clone());
            continue;
        };
        let tol = truth.tolerance(name);
        for (k, (a, b)) in want.iter().zip(got).enumerate() {
            let d = a.distance(*b);
            if d / tol > c.worst_ratio || d.is_nan() {
                c.worst_ratio = if d.is_nan() { f64::INFINITY } else { d / tol };
            }
            if d > c.worst || d.is_nan() {
                c.worst = d;
                c.at = name.clone();
                c.frame = k;
            }
        }
    }
    c
}

/// `{"points": {"name": [[x, y, z], ...]}}` as a map.
pub fn points_of(v: &serde_json::Value) -> BTreeMap<String, Vec<DVec3>> {
    v["points"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, list)| {
            let seq = list
                .as_array()
                .unwrap()
                .iter()
                .map(|p| {
                    let a: Vec<f64> = p
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|x| x.as_f64().unwrap_or(f64::NAN))
                        .collect();
                    DVec3::new(a[0], a[1], a[2])
                })
                .collect();
            (k.clone(), seq)
        })
        .collect()
}

/// What three.js shows of `truth`'s skeleton: the smallest tree at the scene root that holds
/// every one of its names (two skeletons may share joint names), else the file-wide names.
pub fn three_points(truth: &Truth, shown: &serde_json::Value) -> BTreeMap<String, Vec<DVec3>> {
    let trees = shown["trees"].as_array().cloned().unwrap_or_default();
    let best = trees
        .iter()
        .map(|t| points_of(&serde_json::json!({ "points": t })))
        .filter(|t| truth.points.keys().all(|n| t.contains_key(n)))
        .min_by_key(BTreeMap::len);
    best.unwrap_or_else(|| points_of(shown))
}

/// What Blender shows of `truth`'s skeleton: the bones of its armature (bone names are
/// unique within one armature only), the one named after the skeleton (its rig node's name:
/// the skeleton's, or `SKELETON_rig`) if there is one, else the smallest that has a bone of
/// every joint name (a BVH's, named after the file); and the effectors among the other
/// objects (object names are unique in the file).
pub fn blender_points(truth: &Truth, shown: &serde_json::Value) -> BTreeMap<String, Vec<DVec3>> {
    let armatures = shown["armatures"].as_object().unwrap();
    let bones = |v: &serde_json::Value| points_of(&serde_json::json!({ "points": v }));
    let rig = format!("{}_rig", truth.skeleton);
    let named = armatures
        .get(&truth.skeleton)
        .or_else(|| armatures.get(&rig));
    let mut points = named.map(bones).unwrap_or_else(|| {
        armatures
            .values()
            .map(bones)
            .filter(|b| truth.joints.iter().all(|n| b.contains_key(n)))
            .min_by_key(BTreeMap::len)
            .unwrap_or_default()
    });
    let objects = points_of(&serde_json::json!({ "points": shown["objects"] }));
    for (name, seq) in objects {
        if !truth.joints.contains(&name) {
            points.insert(name, seq);
        }
    }
    points
}

/// The joint names of a BVH file (ROOT and JOINT lines; End Sites have none).
pub fn bvh_joints(file: &Path) -> Vec<String> {
    std::fs::read_to_string(file)
        .unwrap()
        .lines()
        .filter_map(|l| {
            let mut w = l.split_whitespace();
            matches!(w.next(), Some("ROOT" | "JOINT")).then(|| w.next().unwrap_or("").to_string())
        })
        .collect()
}

/// Writes the times as a JSON array into `dir`; returns the file.
pub fn times_file(dir: &Path, times: &[f64]) -> PathBuf {
    let path = dir.join("times.json");
    std::fs::write(&path, serde_json::to_string(times).unwrap()).unwrap();
    path
}

/// `node three_points.mjs FILE TIMES`; panics with node's stderr when it fails.
pub fn three(file: &Path, times: &Path) -> serde_json::Value {
    let out = Command::new("node")
        .arg(root().join("tests/readers_support/three_points.mjs"))
        .arg(file)
        .arg(times)
        .output()
        .expect("node runs");
    assert!(
        out.status.success(),
        "three.js on {}: {}",
        file.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Blender (`blender_points.py`) on `file`, sampled at `times` with the scene at `fps`.
pub fn blender(file: &Path, times: &Path, fps: f64, dir: &Path) -> serde_json::Value {
    let json = dir.join("blender.json");
    let out = Command::new("blender")
        .args([
            "-b",
            "--factory-startup",
            "--python-exit-code",
            "1",
            "--python",
        ])
        .arg(root().join("tests/readers_support/blender_points.py"))
        .arg("--")
        .arg(file)
        .arg(times)
        .arg(fps.to_string())
        .arg(&json)
        .output()
        .expect("blender runs (apt-get install blender python3-numpy)");
    assert!(
        out.status.success(),
        "Blender on {}:\n{}\n{}",
        file.display(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap()
}

/// Where Kinema's skin puts every `stride`-th vertex of the generated body mesh at each frame
/// of `anim`: `sum_j w_j W_j(t) W_j(rest)^-1 v`, the glTF skinning equation over Kinema's own
/// FK, weights and bind pose; and the tolerance of the deepest joint that moves it.
pub fn skin_truth(truth: &Truth, anim: &str, stride: usize) -> (Vec<Vec<DVec3>>, f64) {
    let a = truth
        .model
        .animations
        .iter()
        .find(|a| a.name == anim)
        .unwrap();
    let skeleton = &truth.model.skeletons[a.skeleton.0];
    let rest = WorldTransforms::compute(skeleton, &kinema::pose::Pose::rest(skeleton));
    let body = kinema::export::body_mesh(skeleton, &rest);
    let bind: Vec<glam::DAffine3> = rest.joints().iter().map(|w| w.inverse()).collect();
    let picked: Vec<usize> = (0..body.positions.len()).step_by(stride.max(1)).collect();
    let depth = skeleton
        .joints()
        .iter()
        .map(|j| j.depth())
        .max()
        .unwrap_or(0);
    let tol = 2e-6 * (1.0 + truth.extent) * (2.0 + depth as f64);
    let frames = a
        .frames
        .iter()
        .map(|pose| {
            let w = WorldTransforms::compute(skeleton, pose);
            picked
                .iter()
                .map(|&i| {
                    let v = body.positions[i];
                    let inf = &body.influences[i];
                    inf.joints
                        .iter()
                        .zip(inf.weights)
                        .map(|(&j, wt)| {
                            let j = usize::from(j);
                            f64::from(wt)
                                * w.joints()[j].transform_point3(bind[j].transform_point3(v))
                        })
                        .sum()
                })
                .collect()
        })
        .collect();
    (frames, tol)
}

/// The largest distance between Kinema's skinned vertices and a reader's (one of `skins` as
/// `three_points.mjs` prints them), with the frame and vertex row where it is; infinite for
/// another mesh (another vertex count).
pub fn compare_skin(want: &[Vec<DVec3>], skin: &serde_json::Value) -> (f64, usize, usize) {
    let got = skin["vertices"].as_array().unwrap();
    if got.len() != want.len() {
        return (f64::INFINITY, 0, 0);
    }
    let mut worst = (0.0, 0, 0);
    for (k, (w, g)) in want.iter().zip(got).enumerate() {
        let g = g.as_array().unwrap();
        if g.len() != w.len() {
            return (f64::INFINITY, k, 0);
        }
        for (i, (a, b)) in w.iter().zip(g).enumerate() {
            let b: Vec<f64> = b
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap_or(f64::NAN))
                .collect();
            let d = a.distance(DVec3::new(b[0], b[1], b[2]));
            if d > worst.0 || d.is_nan() {
                worst = (d, k, i);
            }
        }
    }
    worst
}

/// The Assimp reader, `assimp_points.c` built against Debian's libassimp-dev (once per test
/// binary, into cargo's temporary folder for tests, named after a hash of its source: built
/// under a name of this process and renamed into place, so that test binaries of other
/// checkouts sharing the target folder never run a half-written or another version); panics
/// with the compiler's output when it does not build.
fn assimp_program() -> &'static Path {
    use std::hash::{Hash, Hasher};
    static PROGRAM: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    PROGRAM.get_or_init(|| {
        let source = root().join("tests/readers_support/assimp_points.c");
        let mut hash = std::collections::hash_map::DefaultHasher::new();
        std::fs::read(&source).unwrap().hash(&mut hash);
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
        let exe = dir.join(format!("assimp_points-{:016x}", hash.finish()));
        let building = dir.join(format!("assimp_points.{}.tmp", std::process::id()));
        let out = Command::new("cc")
            .args(["-O2", "-Wall", "-Wextra", "-o"])
            .arg(&building)
            .arg(&source)
            .args(["-lassimp", "-lm"])
            .output()
            .expect("cc runs");
        assert!(
            out.status.success(),
            "assimp_points.c does not build (apt-get install libassimp-dev):\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        std::fs::rename(&building, &exe).unwrap();
        exe
    })
}

/// `assimp_points FILE TIMES`: what Assimp (5.2, Debian's libassimp) shows of `file`;
/// panics with its stderr when it fails.
pub fn assimp(file: &Path, times: &Path) -> serde_json::Value {
    let out = Command::new(assimp_program())
        .arg(file)
        .arg(times)
        .output()
        .expect("assimp_points runs");
    assert!(
        out.status.success(),
        "Assimp on {}: {}",
        file.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// What Assimp 5.2 shows of `truth`'s glTF (its take `anim`), where it reads it wrong in a
/// way that is known and stated: an Assimp animation channel names its node
/// (`aiNodeAnim::mNodeName`, the glTF node's name: `CreateNodeAnim` in
/// code/AssetLib/glTF2/glTF2Importer.cpp), where glTF's channel gives the node's index, and
/// glTF names are "not necessarily unique" (glTF 2.0, `name`; Assimp issues #869 and #3368,
/// the latter open). A channel then drives the first node of its name (`aiNode::FindNode`,
/// depth first): the joints of the take's skeleton that an earlier skeleton has a joint or
/// effector name of stay at their node's transform, the rest pose, while the earlier
/// skeleton's node of that name plays their motion. Returns Kinema's FK of the take with
/// those joints held at rest, and their names (none when every name is unique).
pub fn assimp_gltf_view(truth: &Truth, anim: &str) -> (Truth, Vec<String>) {
    let a = truth
        .model
        .animations
        .iter()
        .find(|a| a.name == anim)
        .unwrap();
    let skeletons = &truth.model.skeletons;
    let earlier: std::collections::HashSet<&str> = skeletons[..a.skeleton.0]
        .iter()
        .flat_map(|s| {
            let joints = s.joints().iter().map(|j| j.name());
            joints.chain(s.effectors().iter().map(|e| e.name()))
        })
        .collect();
    let skeleton = &skeletons[a.skeleton.0];
    let shared: Vec<_> = skeleton
        .joints()
        .iter()
        .filter(|j| earlier.contains(j.name()))
        .collect();
    let rest = kinema::pose::Pose::rest(skeleton);
    let mut held = a.clone();
    for pose in &mut held.frames {
        for j in &shared {
            let coords = j.coord_range();
            pose.coords_all_mut()[coords.clone()].copy_from_slice(&rest.coords_all()[coords]);
            if let Some(r) = j.rot_slot() {
                pose.rotations_all_mut()[r] = rest.rotations_all()[r];
            }
        }
    }
    let names = shared.iter().map(|j| j.name().to_string()).collect();
    let points = Truth::of(truth.model.clone(), &held).points;
    (truth.with_points(points), names)
}

impl Truth {
    /// The same rig, times and tolerances with other positions.
    fn with_points(&self, points: BTreeMap<String, Vec<DVec3>>) -> Truth {
        Truth {
            model: self.model.clone(),
            fps: self.fps,
            times: self.times.clone(),
            points,
            depth: self.depth.clone(),
            skeleton: self.skeleton.clone(),
            joints: self.joints.clone(),
            extent: self.extent,
        }
    }
}
