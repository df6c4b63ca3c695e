// The parent's name is misspelt.
let b = skeleton("arm");
let s = b.root("shoulder", vec3(0, 0, 0));
let e = b.joint("elbow", "shouldr", hinge("x"), vec3(0, -0.3, 0));
b.build();
