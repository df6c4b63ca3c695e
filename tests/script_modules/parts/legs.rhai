// A helper module: `n` two-joint legs under `parent`.
fn add_legs(b, parent, n) {
    for i in 0..n {
        let hip = b.joint(`hip_${i}`, parent, hinge("z").limit(deg(-45), deg(45)), vec3(0.1 * i, 0, 0));
        b.joint(`knee_${i}`, hip, hinge("z").limit(deg(-90), deg(0)), vec3(0, -0.2, 0));
    }
}
fn broken(b) {
    b.joint("x", "nobody", hinge("z"), vec3(0, 0, 0));
}
