//! Imports through an in-memory loader: diamonds load once, names cross files,
//! diagnostics point into the file they belong to.

use std::path::Path;

use kinema::lang::check_with;
use kinema::lang::source::MemLoader;

fn loader() -> MemLoader {
    let mut l = MemLoader::new();
    l.insert("lib/base.kin", "let bone = 0.3\nskeleton arm {\n  root r {\n    joint elbow: hinge(x) at (0, -bone, 0)\n  }\n}\n");
    l.insert(
        "lib/a.kin",
        "import \"base.kin\"\npose bent on arm { elbow = -30deg }\n",
    );
    l.insert("lib/b.kin", "import \"./base.kin\"\nlet twice = bone * 2\n");
    l
}

#[test]
fn diamond_imports_load_once_and_share_names() {
    let src = "import \"lib/a.kin\"\nimport \"lib/b.kin\"\npose p on arm from bent { elbow = -twice * 100deg }\n";
    let (program, diags) = check_with(Path::new("main.kin"), src, &loader());
    assert!(diags.items.is_empty(), "{}", diags.render(100));
    assert_eq!(program.skeletons.len(), 1, "base.kin is loaded once");
    assert_eq!(program.poses.len(), 2);
}

#[test]
fn diagnostics_point_into_their_own_file() {
    let mut l = loader();
    l.insert("lib/bad.kin", "pose q on arm { elbw = 1deg }\n");
    let src = "import \"lib/base.kin\"\nimport \"lib/bad.kin\"\nlet x = missing\n";
    let (_, diags) = check_with(Path::new("main.kin"), src, &l);
    let files: Vec<String> = diags
        .items
        .iter()
        .map(|d| d.file.name().to_owned())
        .collect();
    assert_eq!(
        diags.codes(),
        ["kinema::unknown_joint", "kinema::unknown_constant"]
    );
    assert_eq!(files, ["lib/bad.kin", "main.kin"]);
}

#[test]
fn a_file_importing_itself_is_a_cycle() {
    let (_, diags) = check_with(
        Path::new("self.kin"),
        "import \"self.kin\"\n",
        &MemLoader::new(),
    );
    assert_eq!(diags.codes(), ["kinema::import_cycle"]);
}
