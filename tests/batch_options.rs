//! The jobs file against its tables: every flag of `kinema run` is an option of a `run` job
//! under the same name (one table, `kinema::batch::RUN_OPTIONS`), and every problem of a jobs
//! file is a diagnostic with its span in the TOML and a help line.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use clap::CommandFactory as _;
use kinema::batch::{InBatch, RUN_OPTIONS, read_jobs};

#[test]
fn run_flags_and_the_option_table_are_the_same_list() {
    let cli = kinema::cli::Cli::command();
    let run = cli.find_subcommand("run").unwrap();
    let mut flags: Vec<String> = run
        .get_arguments()
        .filter(|a| !a.is_positional() && !a.is_global_set())
        .filter_map(|a| a.get_long().map(str::to_string))
        .filter(|l| l != "help")
        .collect();
    flags.sort();
    let mut table: Vec<String> = RUN_OPTIONS.iter().map(|o| o.name.to_string()).collect();
    table.sort();
    assert_eq!(flags, table);
}

fn errors_of(toml: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    match read_jobs("jobs.toml", toml, dir.path().to_path_buf()) {
        Ok(_) => String::new(),
        Err(errors) => kinema::batch::render_all(&errors, 200),
    }
}

#[test]
fn every_run_key_is_accepted_in_a_job() {
    let toml = r#"
[[job]]
inputs = ["a.kin"]
output = "out/{stem}.glb"
[job.run]
message-format = "json"
anim = "walk"
pose = "rest"
bake = 30
fps = 60.5
arg = { legs = "12", seed = 3 }
allow-path = ["lib"]
"#;
    let dir = tempfile::tempdir().unwrap();
    let file = read_jobs("jobs.toml", toml, dir.path().to_path_buf()).unwrap();
    let names: Vec<&str> = file.jobs[0].values.values.iter().map(|(n, _)| *n).collect();
    for o in RUN_OPTIONS.iter().filter(|o| o.in_batch == InBatch::Key) {
        assert!(names.contains(&o.name), "{} not read", o.name);
    }
}

#[test]
fn an_unknown_key_points_at_itself_with_a_hint() {
    let text = "[[job]]\ninputs = [\"a.kin\"]\noutput = \"out/{stem}.glb\"\nrun = { fsp = 30 }\n";
    let r = errors_of(text);
    assert!(r.contains("kinema::batch_unknown_key"), "{r}");
    assert!(r.contains("unknown key `fsp` in `run`"), "{r}");
    assert!(r.contains("did you mean `fps`?"), "{r}");
    assert!(r.contains("jobs.toml:4:9"), "the span is the key's: {r}");
}

#[test]
fn jobs_file_problems_are_all_reported_with_spans() {
    let cases: &[(&str, &[&str])] = &[
        (
            "[[job]]\ninput = [\"a.kin\"]\noutput = \"o/{stem}.glb\"\nrun = {}\n",
            &[
                "unknown key `input` in a job",
                "did you mean `inputs`?",
                "this job has no `inputs`",
            ],
        ),
        (
            "[[job]]\ninputs = [\"a.kin\"]\noutput = \"o/{stem}.glb\"\n",
            &["this job does not say what to do", "add one of `run = {}`"],
        ),
        (
            "[[job]]\ninputs = [\"a.kin\"]\noutput = \"o/{stme}.glb\"\nrun = {}\n",
            &["unknown placeholder `{stme}`", "did you mean `stem`?"],
        ),
        (
            "[[job]]\ninputs = [\"a.kin\"]\noutput = \"o/all.glb\"\nrun = {}\n",
            &["every input would write the same file"],
        ),
        (
            "[[job]]\ninputs = [\"a.kin\"]\noutput = \"o/{stem}.glb\"\nrun = { watch = true }\n",
            &[
                "`watch` cannot be used in a batch",
                "outputs newer than their inputs are skipped",
            ],
        ),
        (
            "[[job]]\ninputs = [\"a.kin\"]\noutput = \"o/{stem}.glb\"\nrun = { output = \"x.glb\" }\n",
            &["`output` is the job's, not `run`'s"],
        ),
        (
            "[[job]]\ninputs = [\"a.kin\"]\noutput = \"o/{stem}.glb\"\nrun = { fps = -3, bake = \"x\", message-format = \"xml\" }\n",
            &[
                "`fps` is a positive number",
                "`bake` is a positive number",
                "`message-format` is `\"human\"` or `\"json\"`",
            ],
        ),
        (
            "[[job]]\ninputs = 3\noutput = \"o/{stem}.glb\"\nrun = {}\n",
            &["`inputs` is a list of paths or globs"],
        ),
        (
            "jobs = 1\n",
            &["unknown key `jobs` at the top", "did you mean `job`?"],
        ),
        ("[[job]\n", &["kinema::batch_toml", "not valid TOML"]),
        ("", &["lists no job"]),
    ];
    for (text, wants) in cases {
        let r = errors_of(text);
        for w in *wants {
            assert!(r.contains(w), "{text:?}: wanted {w:?} in\n{r}");
        }
        assert!(r.contains("jobs.toml"), "{r}");
    }
}

#[test]
fn globs_matching_nothing_and_outputs_written_twice_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("a")).unwrap();
    std::fs::create_dir_all(dir.path().join("b")).unwrap();
    std::fs::write(dir.path().join("a/walk.kin"), "").unwrap();
    std::fs::write(dir.path().join("b/walk.kin"), "").unwrap();
    let text = "[[job]]\ninputs = [\"*/walk.kin\", \"none/*.kin\"]\noutput = \"out/{stem}.glb\"\nrun = {}\n";
    let file = read_jobs("jobs.toml", text, dir.path().to_path_buf()).unwrap();
    let errors = kinema::batch::plan(&file).unwrap_err();
    let r = kinema::batch::render_all(&errors, 100);
    assert!(r.contains("this glob matches no file"), "{r}");
    assert!(
        r.contains("`out/walk.glb` would be written from both `a/walk.kin` and `b/walk.kin`"),
        "{r}"
    );
    assert!(r.contains("add `{dir}`"), "{r}");
    let fixed = text
        .replace("out/{stem}", "out/{dir}/{stem}")
        .replace(", \"none/*.kin\"", "");
    let file = read_jobs("jobs.toml", &fixed, dir.path().to_path_buf()).unwrap();
    let jobs = kinema::batch::plan(&file).unwrap();
    let outs: Vec<String> = jobs
        .iter()
        .map(|j| j.output_rel.display().to_string())
        .collect();
    assert_eq!(outs, ["out/a/walk.glb", "out/b/walk.glb"]);
}

#[test]
fn a_bad_jobs_file_exits_1_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let jobs = dir.path().join("jobs.toml");
    std::fs::write(
        &jobs,
        "[[job]]\ninputs = [\"*.kin\"]\noutput = \"out/{stem}.glb\"\nrun = { fsp = 1 }\n",
    )
    .unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_kinema"))
        .arg("batch")
        .arg(&jobs)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("did you mean `fps`?"));
    assert!(!dir.path().join("out").exists());
    for bad in ["3/3", "x/2", "1", "0/0"] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_kinema"))
            .arg("batch")
            .arg(&jobs)
            .args(["--shard", bad])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "--shard {bad}");
    }
}

#[test]
fn a_jobs_file_of_50000_unknown_keys_shows_100_errors_and_counts_the_rest() {
    // Every error was rendered, each reading the file from its start: minutes for 50,000.
    let toml: String = (0..50_000).map(|i| format!("k{i} = 1\n")).collect();
    let start = std::time::Instant::now();
    let r = errors_of(&toml);
    let took = start.elapsed();
    assert_eq!(
        r.matches("kinema::batch_unknown_key").count(),
        100,
        "{}",
        &r[..500]
    );
    assert!(
        r.ends_with("... and 49,900 more errors (not shown)\n"),
        "{}",
        &r[r.len() - 300..]
    );
    assert!(took < std::time::Duration::from_secs(20), "took {took:?}");
}
