// There is no `hing`.
let b = skeleton("arm");
let s = b.root("shoulder", vec3(0, 0, 0));
let e = b.joint("elbow", s, hing("x"), vec3(0, -0.3, 0));
