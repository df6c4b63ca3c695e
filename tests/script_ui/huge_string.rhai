// Doubling a string until it is too long.
let s = "kinema";
loop {
    s += s;
}
