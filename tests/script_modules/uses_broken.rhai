// The error is inside an imported module's function.
import "parts/legs" as legs;
let b = skeleton("broken");
b.root("root", vec3(0, 0, 0));
legs::broken(b);
