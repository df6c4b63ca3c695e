// A script refuses its input.
let legs = arg("legs", 0);
if legs < 1 {
    throw `legs must be at least 1, got ${legs}`;
}
