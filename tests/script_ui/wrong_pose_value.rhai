// A universal joint takes two angles.
let b = skeleton("arm");
let s = b.root("shoulder", vec3(0, 0, 0));
b.joint("wrist", s, universal("x", "z"), vec3(0, -0.5, 0));
let sk = b.build();
let p = pose(sk);
p.set("wrist", [deg(10)]);
