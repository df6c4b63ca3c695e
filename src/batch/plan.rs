//! The job list: every job's inputs expanded (globs sorted), each paired with its output,
//! in a fixed order that every shard of a cluster run computes the same way.

use std::path::{Path, PathBuf};

use super::diag::JobsFileError;
use super::jobs_file::{JobsFile, Located};

/// One input of one job, and the output it writes.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedJob {
    /// Position in the whole job list (the same in every shard).
    pub id: usize,
    /// Index of its `[[job]]` table.
    pub job: usize,
    /// The input as named relative to the jobs file's folder (for messages and reports).
    pub input_rel: PathBuf,
    /// The input's path.
    pub input: PathBuf,
    /// The output as named relative to the jobs file's folder.
    pub output_rel: PathBuf,
    /// The output's path.
    pub output: PathBuf,
}

fn is_glob(text: &str) -> bool {
    text.contains(['*', '?', '['])
}

/// The files `input` names: itself, or a glob's regular files in sorted order.
fn expand_input(dir: &Path, input: &Located) -> Result<Vec<PathBuf>, String> {
    if !is_glob(&input.text) {
        return Ok(vec![dir.join(&input.text)]);
    }
    let base = glob::Pattern::escape(&dir.to_string_lossy());
    let full = if Path::new(&input.text).is_absolute() || base.is_empty() {
        input.text.clone()
    } else {
        format!("{base}/{}", input.text)
    };
    let paths = glob::glob(&full).map_err(|e| format!("not a valid glob: {e}"))?;
    let mut files: Vec<PathBuf> = paths
        .filter_map(Result::ok)
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    if files.is_empty() {
        return Err("this glob matches no file".into());
    }
    Ok(files)
}

/// Every job of `file`, in order: jobs as listed, each job's inputs as listed (a glob's
/// matches sorted by path), an input listed twice in one job once.
///
/// # Errors
/// A glob that is invalid or matches nothing, an output of an unknown format, and two jobs
/// that would write the same output.
pub fn plan(file: &JobsFile) -> Result<Vec<PlannedJob>, Vec<JobsFileError>> {
    let r = &file.reporter;
    let mut errors = Vec::new();
    let mut out: Vec<PlannedJob> = Vec::new();
    let mut outputs: std::collections::HashMap<PathBuf, usize> = std::collections::HashMap::new();
    for spec in &file.jobs {
        let mut seen: Vec<PathBuf> = Vec::new();
        for input in &spec.inputs {
            let files = match expand_input(&file.dir, input) {
                Ok(f) => f,
                Err(why) => {
                    errors.push(r.error(
                        "kinema::batch_input",
                        input.span.clone(),
                        why,
                        "here",
                        Some("inputs are relative to the jobs file's folder".into()),
                    ));
                    continue;
                }
            };
            for path in files {
                if seen.contains(&path) {
                    continue;
                }
                seen.push(path.clone());
                let input_rel = path
                    .strip_prefix(&file.dir)
                    .map_or_else(|_| path.clone(), Path::to_path_buf);
                let output_rel = super::pattern::expand(&spec.output.text, &input_rel, spec.index);
                let output = file.dir.join(&output_rel);
                if crate::export::Format::from_path(&output).is_none() {
                    errors.push(r.error(
                        "kinema::batch_output",
                        spec.output.span.clone(),
                        format!("`{}` is not a file type `run` writes", output_rel.display()),
                        "unknown extension",
                        Some("end the pattern with `.glb`, `.gltf` or `.bvh`".into()),
                    ));
                    break;
                }
                if let Some(&other) = outputs.get(&output) {
                    let first: &PlannedJob = &out[other];
                    errors.push(r.error(
                        "kinema::batch_same_output",
                        spec.output.span.clone(),
                        format!(
                            "`{}` would be written from both `{}` and `{}`",
                            output_rel.display(),
                            first.input_rel.display(),
                            input_rel.display()
                        ),
                        "the same output twice",
                        Some("add `{dir}` (or `{job}`) to the pattern so that each input has its own".into()),
                    ));
                    continue;
                }
                outputs.insert(output.clone(), out.len());
                out.push(PlannedJob {
                    id: out.len(),
                    job: spec.index,
                    input_rel,
                    input: path,
                    output_rel,
                    output,
                });
            }
        }
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(errors)
    }
}

/// A shard `I/N` of the job list: `I` in `0..N`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard's index.
    pub index: usize,
    /// How many shards there are.
    pub count: usize,
}

impl Shard {
    /// The whole list.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parses `I/N` (what `$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT` gives).
    ///
    /// # Errors
    /// A message when it is not two numbers with `I < N`.
    pub fn parse(s: &str) -> Result<Shard, String> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| format!("expected I/N (such as 0/4), got `{s}`"))?;
        let parse = |x: &str| {
            x.trim()
                .parse::<usize>()
                .map_err(|_| format!("expected I/N with whole numbers, got `{s}`"))
        };
        let (index, count) = (parse(i)?, parse(n)?);
        if count == 0 || index >= count {
            return Err(format!(
                "in I/N, I counts from 0 and is less than N (0/{count} .. {}/{count}), got `{s}`",
                count.saturating_sub(1)
            ));
        }
        Ok(Shard { index, count })
    }

    /// Whether job `id` belongs to this shard: every `count`-th job from `index`, so that each
    /// shard gets the same share of every `[[job]]` table.
    #[must_use]
    pub fn takes(&self, id: usize) -> bool {
        id % self.count == self.index
    }
}
