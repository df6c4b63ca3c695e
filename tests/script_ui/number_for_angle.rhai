// Limits of a hinge are angles: -150 what?
let b = skeleton("arm");
let s = b.root("shoulder", vec3(0, 0, 0));
let e = b.joint("elbow", s, hinge("x").limit(-150, 0), vec3(0, -0.3, 0));
