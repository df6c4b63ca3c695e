// lean_balance.rhai: balance along time from Rhai, the language's `balance over .. during`
// (scripts/lean_balance.kin). A body on two legs leans its heavy torso 50 degrees to its right
// over a second and stands up again. Keyed alone, the lean carries the centre of mass about
// 9 cm past the outer edge of the right foot; `a.balance(..)` keeps its ground projection
// inside the support polygon of the soles and toes on every frame of 0 s..2 s (the hips
// shift back over the feet, the feet stay where they are), ramped in and out over 0.2 s.
// `kinema run scripts/lean_balance.rhai` reports the CoM's worst distance from the polygon
// with and without the balance; `--arg balance=false` bakes the lean alone.
//
// Masses (kg): hips 10, torso 40 (its centre 0.4 m up the spine), each thigh 5, each shin 3.
let b = skeleton("body");
let hips = b.root("hips", vec3(0, 0.95, 0));
b.mass(hips, 10);
let spine = b.joint("spine", hips, free().mass(40, vec3(0, 0.4, 0)), vec3(0, 0.1, 0));
b.effector("head", spine, vec3(0, 0.6, 0));
for side in [["l", 0.1], ["r", -0.1]] {
    let hip = b.joint(side[0] + "_hip", hips, free().mass(5), vec3(side[1], -0.05, 0));
    let knee = b.joint(side[0] + "_knee", hip, hinge("x").mass(3), vec3(0, -0.43, 0));
    b.effector(side[0] + "_sole", knee, vec3(0, -0.43, -0.05));
    b.effector(side[0] + "_toe", knee, vec3(0, -0.43, 0.15));
}
let sk = b.build();

let lean = pose(sk).with_joint("spine", rot("z", deg(-50)));
let a = animation("lean", sk, 30);
a.key(0.0, pose(sk));
a.key(1.0, lean);
a.key(2.0, pose(sk));
if arg("balance", true) {
    a.balance(["l_sole", "r_sole", "l_toe", "r_toe"], 0.0, 2.0, #{tolerance: 0.001, blend: 0.2});
}
save_animation(a);
