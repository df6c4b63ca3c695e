// A missing closing parenthesis.
let b = skeleton("arm");
let root = b.root("base", vec3(0, 0, 0);
b.build();
