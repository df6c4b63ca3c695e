// 10^9 elements at once.
let a = [];
a.pad(1000000000, 0);
