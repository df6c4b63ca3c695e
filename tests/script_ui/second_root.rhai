// A skeleton has one root.
let b = skeleton("two");
b.root("a", vec3(0, 0, 0));
b.root("b", vec3(1, 0, 0));
