// tentacle_wave.rhai: a long chain (default 40 segments) of universal joints animated by a
// travelling sine wave whose amplitude tapers toward the tip.
//   angle_i(t) = A * (1 - 0.6 i / N) * sin(2 pi f t - k i)   about z, and a quarter-phase
//   smaller sway about x.
// Joints: N + 1.  Frames: round(duration * fps) + 1 (t_k = k / fps, last key included).

let n = arg("segments", 40);
let fps = arg("fps", 30);
let duration = arg("duration", 2.0);          // seconds
let amplitude = deg(arg("amplitude_deg", 12.0));
let frequency = arg("frequency", 1.0);        // waves per second
let wavenumber = arg("wavenumber", 0.35);     // radians of phase per segment
if n < 1 || n > 5000 { throw `segments must be 1 to 5000, got ${n}`; }

let b = skeleton("tentacle");
let parent = b.root("base", vec3(0, 0, 0));
let names = [];
for i in 0..n {
    let name = `seg_${i}`;
    parent = b.joint(name, parent,
        universal("z", "x").limit(deg(-45), deg(45)).limit(deg(-45), deg(45)),
        vec3(0, 0.05, 0));
    names.push(name);
}
b.effector("tip", parent, vec3(0, 0.05, 0));
let sk = b.build();

let a = animation("wave", sk, fps);
let frames = (duration * fps).round().to_int();
for k in 0..=frames {
    let t = k / (fps * 1.0);
    let p = pose(sk);
    for i in 0..n {
        let taper = 1.0 - 0.6 * i / n;
        let phase = 2.0 * PI() * frequency * t - wavenumber * i;
        p.set(names[i], [amplitude * taper * sin(phase), amplitude * 0.3 * taper * cos(phase)]);
    }
    a.push(p);
}
save_animation(a);
save_pose("rest", pose(sk));
sk
