// centipede.rhai: a centipede with N legs (default 12), for `kinema run` or
//   skeleton bugs = generate "centipede.rhai" (legs: 12)
//
// Body: ceil(N / 2) segments, the first is the root, each next one a universal joint
// (yaw and pitch, limited). Legs alternate left and right along the body, one pair per
// segment; each leg is 3 joints with limits (hip: universal, knee: hinge, ankle: hinge) and
// a foot effector.
// Joints: ceil(N / 2) + 3 N.  Effectors: N + 1 (every foot, and the head).

let legs = arg("legs", 12);
if legs < 1 || legs > 1000 {
    throw `legs must be 1 to 1000, got ${legs}`;
}
let segment_length = arg("segment", 0.12);   // metres between body segments
let thigh = arg("thigh", 0.08);
let shin = arg("shin", 0.10);
let foot = arg("foot", 0.06);

let segments = (legs + 1) / 2;
let b = skeleton(arg("name", "centipede"));

// One leg on `side` (+1 left, -1 right) of body segment `seg`.
fn leg(b, seg, index, side, thigh, shin, foot) {
    let s = if side > 0 { "l" } else { "r" };
    let hip = b.joint(`hip_${index}_${s}`, seg,
        universal("y", "z").limit(deg(-35), deg(35)).limit(deg(-30), deg(60)),
        vec3(side * 0.04, 0, 0));
    let knee = b.joint(`knee_${index}_${s}`, hip,
        hinge("z").limit(deg(-100), deg(10)),
        vec3(side * thigh, 0, 0));
    let ankle = b.joint(`ankle_${index}_${s}`, knee,
        hinge("z").limit(deg(-45), deg(45)),
        vec3(side * shin, -0.02, 0));
    b.effector(`foot_${index}_${s}`, ankle, vec3(0, -foot, 0));
}

let body = b.root("segment_0", vec3(0, 0.15, 0));
let placed = 0;
for i in 0..segments {
    if i > 0 {
        body = b.joint(`segment_${i}`, body,
            universal("y", "x").limit(deg(-20), deg(20)).limit(deg(-10), deg(10)),
            vec3(0, 0, -segment_length));
    }
    // Left then right; an odd count leaves the last segment with one leg.
    for side in [1, -1] {
        if placed < legs {
            leg(b, body, i, side, thigh, shin, foot);
            placed += 1;
        }
    }
}
// The head sits ahead of the first segment.
b.effector("head", "segment_0", vec3(0, 0, segment_length));
b.build()
