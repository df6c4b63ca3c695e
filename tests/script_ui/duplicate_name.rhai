// Names are unique in a skeleton.
let b = skeleton("arm");
let s = b.root("shoulder", vec3(0, 0, 0));
b.joint("elbow", s, hinge("x"), vec3(0, -0.3, 0));
b.joint("elbow", s, hinge("y"), vec3(0, -0.3, 0));
