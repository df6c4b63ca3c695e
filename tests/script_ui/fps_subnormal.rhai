// A frame rate that is positive but whose frame time 1 / fps is infinite.
let b = skeleton("s");
let r = b.root("r", vec3(0, 1, 0));
b.effector("e", r, vec3(0, 0.1, 0));
let a = animation("a", b.build(), 1e-320);
