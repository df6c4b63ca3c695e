// Strict variables: a typo is caught before the script runs.
let legs = 4;
for i in 0..leggs {
    print(i);
}
