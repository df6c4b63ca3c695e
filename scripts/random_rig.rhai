// random_rig.rhai: a seeded random rig for tests and benchmarks. Every joint type appears
// (after the root, the first five joints are one of each: hinge, universal, gimbal, free,
// translational; then types are random), parents are random earlier joints, offsets and
// axes are random, limits are random but always contain 0 so the rest pose is valid, and
// every leaf carries an effector.
// Joints: `joints` (default 12, at least 6).  Same seed, same rig.

let seed = arg("seed", 1);
let count = arg("joints", 12);
if count < 6 || count > 5000 { throw `joints must be 6 to 5000, got ${count}`; }
let r = rng(seed);

let b = skeleton(`random_${seed}`);
let joints = [b.root("root", vec3(r.range(-1.0, 1.0), r.range(0.5, 1.5), r.range(-1.0, 1.0)))];
let children = [0];

// A random angular limit containing 0.
fn angle_limit(r) {
    [-r.angle(deg(5), deg(150)), r.angle(deg(5), deg(150))]
}

// A random unit axis that is not too close to `avoid` (for perpendicular pairs we project).
fn perpendicular(r, a) {
    let v = r.unit_vec3();
    let p = v - a * dot(v, a);
    if p.length() < 0.1 { p = cross(a, vec3(1, 0, 0)); }
    if p.length() < 0.1 { p = cross(a, vec3(0, 1, 0)); }
    p.normalize()
}

let kinds = ["hinge", "universal", "gimbal", "free", "translational"];
let orders = ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"];
for i in 1..count {
    let kind = if i <= 5 { kinds[i - 1] } else { r.pick(kinds) };
    let spec = switch kind {
        "hinge" => hinge(r.unit_vec3()).limits([angle_limit(r)]),
        "universal" => {
            let a1 = r.unit_vec3();
            universal(a1, perpendicular(r, a1)).limits([angle_limit(r), angle_limit(r)])
        }
        "gimbal" => gimbal(r.pick(orders)).limits([angle_limit(r), angle_limit(r), angle_limit(r)]),
        "free" => free(),
        _ => {
            let a1 = r.unit_vec3();
            if r.chance(0.5) {
                translational(a1).limits([[-r.range(0.01, 0.2), r.range(0.01, 0.2)]])
            } else {
                translational([a1, perpendicular(r, a1)])
                    .limits([[-r.range(0.01, 0.2), r.range(0.01, 0.2)], ()])
            }
        }
    };
    if r.chance(0.3) { spec = spec.rest(r.quat()); }
    let parent = r.int(0, joints.len() - 1);
    let offset = r.unit_vec3() * r.range(0.05, 0.4);
    joints.push(b.joint(`j${i}_${kind}`, joints[parent], spec, offset));
    children[parent] += 1;
    children.push(0);
}
for i in 0..joints.len() {
    if children[i] == 0 {
        b.effector(`tip_${i}`, joints[i], r.unit_vec3() * r.range(0.05, 0.2));
    }
}
b.build()
