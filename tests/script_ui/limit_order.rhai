// lo > hi.
let b = skeleton("arm");
let s = b.root("shoulder", vec3(0, 0, 0));
let spec = hinge("x").limit(deg(30), deg(-30));
