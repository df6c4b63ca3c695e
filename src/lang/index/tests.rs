use super::*;
use crate::lang::source::MemLoader;

fn index(files: &[(&str, &str)]) -> (Program, Index) {
    let mut loader = MemLoader::new();
    for (p, t) in files {
        loader.insert(p, *t);
    }
    let (program, _) =
        crate::lang::check_with(std::path::Path::new(files[0].0), files[0].1, &loader);
    let index = Index::build(&program);
    (program, index)
}

/// The `(file, text)` of every occurrence of the symbol at the first `needle` in file 0.
fn refs_of(files: &[(&str, &str)], needle: &str) -> Vec<(usize, usize, bool)> {
    let (_, ix) = index(files);
    let at = files[0].1.find(needle).unwrap_or(usize::MAX);
    let Some(o) = ix.at(0, at) else {
        return Vec::new();
    };
    ix.references(o.symbol)
        .map(|r| (r.file, r.span.start, r.is_def))
        .collect()
}

const SRC: &str = "let l = 0.3\nskeleton s {\n  root hips at (0, 1, 0) {\n    joint knee: hinge(x) at (0, -l, 0) {\n      effector foot at (0, -l, 0)\n    }\n  }\n}\npose p on s { knee = 10deg }\nsolve q from p { ik foot -> (0, 0.5, 0) chain knee }\nanimation a on s {\n  fps 30\n  0s: p\n  12f: { knee = 20deg }\n  pin foot during 0s..1s\n}\n";

#[test]
fn joints_resolve_in_poses_solves_and_animations() {
    let knee: Vec<usize> = refs_of(&[("m.kin", SRC)], "knee")
        .iter()
        .map(|r| r.1)
        .collect();
    let all: Vec<usize> = SRC.match_indices("knee").map(|(i, _)| i).collect();
    assert_eq!(knee, all);
    let foot = refs_of(&[("m.kin", SRC)], "foot");
    assert_eq!(foot.len(), 3);
    assert!(foot[0].2, "the effector's declaration first");
}

#[test]
fn constants_poses_and_skeletons() {
    let l = refs_of(&[("m.kin", SRC)], "l =");
    assert_eq!(l.len(), 3);
    let p = refs_of(&[("m.kin", SRC)], "p on");
    assert_eq!(
        p.iter().map(|r| r.1).collect::<Vec<_>>(),
        vec![
            SRC.find("p on").unwrap_or(0),
            SRC.find("from p").unwrap_or(0) + 5,
            SRC.find("0s: p").unwrap_or(0) + 4
        ]
    );
    assert_eq!(refs_of(&[("m.kin", SRC)], "s {").len(), 3);
}

#[test]
fn imports_name_their_file_and_what_it_declares() {
    let main = "import \"lib.kin\"\npose p on s { knee = 10deg * k }\n";
    let lib = "let k = 2\nskeleton s {\n  root hips {\n    joint knee: hinge(x)\n  }\n}\n";
    let files = [("m.kin", main), ("lib.kin", lib)];
    let (_, ix) = index(&files);
    let o = ix.at(0, main.find("lib").unwrap_or(0)).copied();
    let file = o.map(|o| ix.symbols[o.symbol].def);
    assert_eq!(
        file,
        Some(Some(Origin {
            file: 1,
            span: Span::new(0, 0)
        }))
    );
    let knee = refs_of(&files, "knee");
    assert_eq!(
        knee,
        vec![
            (0, main.find("knee").unwrap_or(0), false),
            (1, lib.find("knee").unwrap_or(0), true)
        ]
    );
    assert_eq!(refs_of(&files, "k }").len(), 2);
}

#[test]
fn broken_files_keep_what_parses() {
    let src = "skeleton s {\n  root hips {\n    joint knee: hinge(x)\n  }\n}\npose p on s { knee = }\npose r on s { knee = 5deg }\n";
    let refs = refs_of(&[("m.kin", src)], "knee");
    assert_eq!(
        refs.len(),
        2,
        "the declaration and the pose that parses: {refs:?}"
    );
}

#[test]
fn numbers_and_joint_types() {
    let (_, ix) = index(&[("m.kin", SRC)]);
    let f = SRC.find("12f").unwrap_or(0);
    let n = ix.number_at(0, f + 1).copied();
    assert_eq!(
        n.map(|n| (n.value, n.unit, n.fps)),
        Some((12.0, Some(Unit::F), Some(30.0)))
    );
    assert_eq!(ix.joint_types.len(), 1);
    assert_eq!(ix.joint_types[0].span.start, SRC.find("hinge").unwrap_or(0));
}
