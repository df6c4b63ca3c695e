// 10^9 elements, one at a time.
let a = [];
for i in 0..1000000000 {
    a.push(i);
}
