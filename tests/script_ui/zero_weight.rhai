// A goal of weight 0 is never solved: it is refused, not reported as reached.
let b = skeleton("arm");
let s = b.root("shoulder", vec3(0, 0, 0));
let g = goal("shoulder", vec3(0, 5, 0)).weight(0);
