// spine.rhai: a spine of N vertebrae (default 24), each a gimbal joint (ZXY) with limits
// that shrink toward the ends, curving gently like a human spine at rest.
// Joints: N + 1 (the pelvis root and N vertebrae).  Effectors: 1 (the skull).

let n = arg("vertebrae", 24);
if n < 1 || n > 10000 {
    throw `vertebrae must be 1 to 10000, got ${n}`;
}
let length = arg("length", 0.6);             // metres, pelvis to skull base
let gap = length / n;

let b = skeleton(arg("name", "spine"));
let parent = b.root("pelvis", vec3(0, 1.0, 0));
for i in 0..n {
    // Position along the spine, 0 at the pelvis and 1 at the skull.
    let s = (i + 0.5) / n;
    // A lordosis/kyphosis S-curve as a rest orientation about x (sagittal bending).
    let curve = deg(6.0 * sin(s * 2.0 * PI()) / n * 24.0);
    // Mid-spine vertebrae bend and twist the most.
    let reach = 0.5 + 0.5 * sin(s * PI());
    let spec = gimbal("ZXY")
        .limit(deg(-4) * reach, deg(4) * reach)      // z: side bend
        .limit(deg(-6) * reach, deg(8) * reach)      // x: flexion / extension
        .limit(deg(-3) * reach, deg(3) * reach)      // y: twist
        .rest(rot("x", curve));
    parent = b.joint(`vertebra_${i}`, parent, spec, vec3(0, gap, 0));
}
b.effector("skull", parent, vec3(0, 0.1, 0));
b.build()
