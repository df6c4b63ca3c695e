// The error is inside a function; the call site is labelled too.
fn leg(b, parent, i) {
    let hip = b.joint(`hip_${i}`, parent, universal("x", "x"), vec3(0.1, 0, 0));
    hip
}
let b = skeleton("bug");
let body = b.root("body", vec3(0, 0.2, 0));
leg(b, body, 0);
