// Imports a helper module from the script's own folder.
import "parts/legs" as legs;
let b = skeleton("imported");
let root = b.root("root", vec3(0, 0.5, 0));
legs::add_legs(b, root, 3);
b.build()
