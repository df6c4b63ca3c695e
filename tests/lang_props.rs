//! Robustness: arbitrary bytes and mutated copies of every script never make the
//! language panic, hang or overflow the stack; whatever parses formats to text that
//! parses again.

use kinema::lang::eval::backend::CoreBackend;
use kinema::lang::source::MemLoader;
use kinema::lang::{eval_source_with, format_source, parse_source};
use proptest::prelude::*;

mod lang_common;
use lang_common::{parsers_agree, scripts};

/// Runs everything the language offers on `src`; panics only on a bug.
fn exercise(src: &str) {
    let _ = parsers_agree(src);
    let mut loader = MemLoader::new();
    loader.insert("other.kin", "let shared = 1\n");
    let _ = eval_source_with("fuzz.kin", src, &loader, &CoreBackend::default());
    if let Ok(formatted) = format_source(src) {
        let again = parse_source("formatted.kin", &formatted);
        assert!(again.is_ok(), "formatted text does not parse:\n{formatted}");
    }
}

const TOKENS: &[&str] = &[
    "{",
    "}",
    "(",
    ")",
    ",",
    ":",
    "=",
    "..",
    "->",
    "-",
    "+",
    "*",
    "/",
    "deg",
    "rad",
    "s",
    "ms",
    "f",
    "cm",
    "0",
    "1e309",
    "90deg",
    "joint",
    "root",
    "effector",
    "hinge(x)",
    "free",
    "gimbal(XYZ)",
    "universal(x, z)",
    "translational(y)",
    "pose",
    "solve",
    "animation",
    "ik",
    "pin",
    "during",
    "blend",
    "path",
    "ease",
    "in-out",
    "interpolate",
    "slerp",
    "quat(1, 0, 0, 0)",
    "rot(y, 1rad)",
    "euler(ZXY, 1deg, 2deg, 3deg)",
    "import \"other.kin\"",
    "import \"fuzz.kin\"",
    "let",
    "limits(",
    "swing:",
    "twist:",
    "\"",
    "//",
    "/*",
    "*/",
    "\n",
    "pi",
    "sin(",
    "1/0",
];

#[derive(Clone, Debug)]
enum Mutation {
    Delete(usize, usize),
    Duplicate(usize, usize),
    Insert(usize, usize),
    Truncate(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 0usize..40).prop_map(|(a, n)| Mutation::Delete(a, n)),
        (any::<usize>(), 0usize..80).prop_map(|(a, n)| Mutation::Duplicate(a, n)),
        (any::<usize>(), 0usize..TOKENS.len()).prop_map(|(a, t)| Mutation::Insert(a, t)),
        any::<usize>().prop_map(Mutation::Truncate),
    ]
}

fn apply(src: &str, muts: &[Mutation]) -> String {
    let mut s: Vec<char> = src.chars().collect();
    for m in muts {
        let len = s.len().max(1);
        match *m {
            Mutation::Delete(a, n) => {
                let a = a % len;
                let b = (a + n).min(s.len());
                if a < b {
                    s.drain(a..b);
                }
            }
            Mutation::Duplicate(a, n) => {
                let a = a % len;
                let b = (a + n).min(s.len());
                let piece: Vec<char> = s.get(a..b).map(<[char]>::to_vec).unwrap_or_default();
                s.splice(a..a, piece);
            }
            Mutation::Insert(a, t) => {
                let a = (a % len).min(s.len());
                s.splice(a..a, TOKENS[t].chars());
            }
            Mutation::Truncate(a) => s.truncate(a % len),
        }
    }
    s.into_iter().collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes(bytes in prop::collection::vec(any::<u8>(), 0..600)) {
        exercise(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn token_soup(tokens in prop::collection::vec(0usize..TOKENS.len(), 0..120)) {
        let src: Vec<&str> = tokens.into_iter().map(|t| TOKENS[t]).collect();
        exercise(&src.join(" "));
    }

    #[test]
    fn mutated_scripts(pick in any::<usize>(), muts in prop::collection::vec(mutation(), 1..6)) {
        let all = scripts();
        prop_assume!(!all.is_empty());
        let src = &all[pick % all.len()];
        exercise(&apply(src, &muts));
    }
}

#[test]
fn every_script_survives_single_deletions() {
    // Deterministic sweep: delete each line of each script in turn.
    for src in scripts() {
        let lines: Vec<&str> = src.lines().collect();
        for skip in 0..lines.len() {
            let text: Vec<&str> = lines
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != skip)
                .map(|(_, l)| *l)
                .collect();
            exercise(&text.join("\n"));
        }
    }
}
