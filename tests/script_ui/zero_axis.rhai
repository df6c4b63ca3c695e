// A hinge needs a direction to turn about.
let b = skeleton("arm");
let s = b.root("shoulder", vec3(0, 0, 0));
let axis = vec3(0, 0, 0);
let e = b.joint("elbow", s, hinge(axis), vec3(0, -0.3, 0));
b.build();
