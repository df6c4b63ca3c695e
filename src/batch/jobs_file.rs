//! Reading a jobs file: TOML, one `[[job]]` table per group of inputs, checked against the
//! table of job kinds and each kind's option table. Every problem is a [`JobsFileError`] with
//! its span; all of them are collected, not only the first.
//!
//! ```toml
//! [[job]]
//! inputs = ["clips/*.kin", "extra/walk.kin"]   # paths or globs, relative to this file
//! output = "out/{stem}.glb"                     # {stem} {name} {ext} {dir} {job}
//! run = { bake = 30, fps = 60 }                 # the kind and its options (`kinema run`'s)
//! ```

use std::ops::Range;
use std::path::PathBuf;

use toml::de::{DeTable, DeValue};

use super::diag::{JobsFileError, Reporter};
use super::kinds::{JOB_KINDS, JobKind, OptionSetting, OptionValues, job_kind};
use super::options::{DiagnosticFormat, InBatch, OptionValue, RunOption};

/// The keys of a `[[job]]` table besides its kind.
pub const JOB_KEYS: &[&str] = &["inputs", "output"];

/// A string of the jobs file and where it is.
#[derive(Debug, Clone, PartialEq)]
pub struct Located {
    /// The text.
    pub text: String,
    /// Its byte range in the jobs file.
    pub span: Range<usize>,
}

/// One `[[job]]` table.
#[derive(Debug)]
pub struct JobSpec {
    /// Its index among the file's jobs (0-based).
    pub index: usize,
    /// What it does.
    pub kind: &'static JobKind,
    /// The kind's options, checked.
    pub values: OptionValues,
    /// Input paths or globs, relative to the jobs file's folder.
    pub inputs: Vec<Located>,
    /// The output pattern.
    pub output: Located,
}

/// A read jobs file.
#[derive(Debug)]
pub struct JobsFile {
    /// Its folder: inputs, outputs and `allow-path` are relative to it.
    pub dir: PathBuf,
    /// Its jobs in order.
    pub jobs: Vec<JobSpec>,
    /// Builds errors that point into it.
    pub reporter: Reporter,
}

type Spanned<T> = toml::Spanned<T>;

/// Reads the jobs file `name` (for messages) with `text`, in folder `dir`.
///
/// # Errors
/// Every problem found, each with its span.
pub fn read_jobs(name: &str, text: &str, dir: PathBuf) -> Result<JobsFile, Vec<JobsFileError>> {
    let reporter = Reporter::new(name, text);
    let root = DeTable::parse(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        vec![reporter.error(
            "kinema::batch_toml",
            span,
            format!("the jobs file is not valid TOML: {}", e.message()),
            "here",
            Some("see https://toml.io; a job is a `[[job]]` table".into()),
        )]
    })?;
    let mut errors = Vec::new();
    let mut jobs = Vec::new();
    for (key, value) in root.get_ref() {
        if key.get_ref() != "job" {
            errors.push(unknown_key(
                &reporter,
                key,
                &["job"],
                "at the top of a jobs file",
            ));
            continue;
        }
        let DeValue::Array(tables) = value.get_ref() else {
            errors.push(reporter.error(
                "kinema::batch_type",
                value.span(),
                "`job` is a list of tables",
                "not an array of tables",
                Some("write each job as a `[[job]]` table".into()),
            ));
            continue;
        };
        for (index, table) in tables.iter().enumerate() {
            match read_job(&reporter, &dir, index, table) {
                Ok(job) => jobs.push(job),
                Err(mut e) => errors.append(&mut e),
            }
        }
    }
    if jobs.is_empty() && errors.is_empty() {
        errors.push(reporter.error(
            "kinema::batch_no_jobs",
            0..0,
            "the jobs file lists no job",
            "no `[[job]]` table",
            Some("add `[[job]]` with `inputs`, `output` and `run = {}`".into()),
        ));
    }
    if errors.is_empty() {
        Ok(JobsFile {
            dir,
            jobs,
            reporter,
        })
    } else {
        Err(errors)
    }
}

fn unknown_key(
    reporter: &Reporter,
    key: &Spanned<std::borrow::Cow<'_, str>>,
    known: &[&str],
    where_: &str,
) -> JobsFileError {
    let name = key.get_ref();
    let hint = crate::lang::suggest::did_you_mean(name, known.iter().copied())
        .unwrap_or_else(|| format!("the keys here are: {}", known.join(", ")));
    reporter.error(
        "kinema::batch_unknown_key",
        key.span(),
        format!("unknown key `{name}` {where_}"),
        "unknown key",
        Some(hint),
    )
}

/// One `[[job]]` table.
fn read_job(
    reporter: &Reporter,
    dir: &std::path::Path,
    index: usize,
    table: &Spanned<DeValue<'_>>,
) -> Result<JobSpec, Vec<JobsFileError>> {
    let DeValue::Table(t) = table.get_ref() else {
        return Err(vec![reporter.error(
            "kinema::batch_type",
            table.span(),
            "a job is a table",
            "not a table",
            Some("write each job as a `[[job]]` table".into()),
        )]);
    };
    let mut errors = Vec::new();
    let (inputs, output, kind) = read_job_keys(reporter, dir, t, &mut errors);
    missing_keys(reporter, table, t, &mut errors);
    if let Some(out) = &output
        && let Err(e) = super::pattern::check(&out.text)
    {
        errors.push(reporter.error(
            "kinema::batch_output",
            out.span.clone(),
            e.message,
            e.label,
            Some(e.help),
        ));
    }
    match (inputs, output, kind) {
        (Some(inputs), Some(output), Some((kind, values))) if errors.is_empty() => Ok(JobSpec {
            index,
            kind,
            values,
            inputs,
            output,
        }),
        _ => Err(errors),
    }
}

/// A job's `inputs`, `output` and kind with its options, as read so far.
type JobKeys = (
    Option<Vec<Located>>,
    Option<Located>,
    Option<(&'static JobKind, OptionValues)>,
);

/// The keys of a job's table `t`, in the file's order: its `inputs`, its `output` and its one
/// kind (with its options), each `None` when absent or wrong (the error is in `errors`).
fn read_job_keys(
    reporter: &Reporter,
    dir: &std::path::Path,
    t: &DeTable<'_>,
    errors: &mut Vec<JobsFileError>,
) -> JobKeys {
    let mut known: Vec<&str> = JOB_KEYS.to_vec();
    known.extend(JOB_KINDS.iter().map(|k| k.name));
    let (mut inputs, mut output, mut kind) = (None, None, None);
    for (key, value) in t {
        match key.get_ref().as_ref() {
            "inputs" => match strings(value) {
                Some(list) if !list.is_empty() => inputs = Some(list),
                _ => errors.push(type_error(
                    reporter,
                    value,
                    "`inputs` is a list of paths or globs",
                    "[\"clips/*.kin\"]",
                )),
            },
            "output" => match value.get_ref().as_str() {
                Some(s) => {
                    output = Some(Located {
                        text: s.to_string(),
                        span: value.span(),
                    });
                }
                None => errors.push(type_error(
                    reporter,
                    value,
                    "`output` is a pattern string",
                    "\"out/{stem}.glb\"",
                )),
            },
            name => match job_kind(name) {
                Some(k) if kind.is_some() => errors.push(reporter.error(
                    "kinema::batch_two_kinds",
                    key.span(),
                    format!("a job does one thing; this one also says `{}`", k.name),
                    "second kind",
                    Some("split it into two `[[job]]` tables".into()),
                )),
                Some(k) => match read_options(reporter, dir, k, value) {
                    Ok(values) => kind = Some((k, values)),
                    Err(mut e) => errors.append(&mut e),
                },
                None => errors.push(unknown_key(reporter, key, &known, "in a job")),
            },
        }
    }
    (inputs, output, kind)
}

/// An error (spanning the job `table`) for each key its table `t` lacks: `inputs`,
/// `output`, and a kind. A key present but wrong has its own error already.
fn missing_keys(
    reporter: &Reporter,
    table: &Spanned<DeValue<'_>>,
    t: &DeTable<'_>,
    errors: &mut Vec<JobsFileError>,
) {
    let missing = |what: &str, example: &str| {
        reporter.error(
            "kinema::batch_missing_key",
            table.span(),
            format!("this job has no `{what}`"),
            "in this job",
            Some(format!("add `{what} = {example}`")),
        )
    };
    if !t.contains_key("inputs") {
        errors.push(missing("inputs", "[\"clips/*.kin\"]"));
    }
    if !t.contains_key("output") {
        errors.push(missing("output", "\"out/{stem}.glb\""));
    }
    if !JOB_KINDS.iter().any(|k| t.contains_key(k.name)) {
        let names: Vec<String> = JOB_KINDS
            .iter()
            .map(|k| format!("`{} = {{}}`", k.name))
            .collect();
        errors.push(reporter.error(
            "kinema::batch_missing_kind",
            table.span(),
            "this job does not say what to do",
            "in this job",
            Some(format!("add one of {}", names.join(", "))),
        ));
    }
}

fn type_error(
    reporter: &Reporter,
    value: &Spanned<DeValue<'_>>,
    message: &str,
    example: &str,
) -> JobsFileError {
    reporter.error(
        "kinema::batch_type",
        value.span(),
        message,
        "wrong type",
        Some(format!("for example `{example}`")),
    )
}

/// A string, or an array of strings, with their spans.
fn strings(value: &Spanned<DeValue<'_>>) -> Option<Vec<Located>> {
    match value.get_ref() {
        DeValue::String(s) => Some(vec![Located {
            text: s.to_string(),
            span: value.span(),
        }]),
        DeValue::Array(items) => items
            .iter()
            .map(|v| {
                v.get_ref().as_str().map(|s| Located {
                    text: s.to_string(),
                    span: v.span(),
                })
            })
            .collect(),
        _ => None,
    }
}

/// A kind's table, checked against its option table.
fn read_options(
    reporter: &Reporter,
    dir: &std::path::Path,
    kind: &JobKind,
    value: &Spanned<DeValue<'_>>,
) -> Result<OptionValues, Vec<JobsFileError>> {
    let DeValue::Table(t) = value.get_ref() else {
        return Err(vec![type_error(
            reporter,
            value,
            &format!("`{}` is a table of options", kind.name),
            &format!("{} = {{ fps = 60 }}", kind.name),
        )]);
    };
    let keys: Vec<&str> = kind
        .options
        .iter()
        .filter(|o| o.in_batch == InBatch::Key)
        .map(|o| o.name)
        .collect();
    let mut errors = Vec::new();
    let mut values = OptionValues::default();
    for (key, v) in t {
        let name = key.get_ref().as_ref();
        let Some(option) = kind.options.iter().find(|o| o.name == name) else {
            errors.push(unknown_key(
                reporter,
                key,
                &keys,
                &format!("in `{}` (options of `kinema {}`)", kind.name, kind.name),
            ));
            continue;
        };
        match option.in_batch {
            InBatch::Key => match setting(option, v, dir) {
                Ok(s) => values.values.push((option.name, s)),
                Err((message, example)) => errors.push(type_error(reporter, v, &message, &example)),
            },
            InBatch::OutputPattern => errors.push(reporter.error(
                "kinema::batch_output_in_options",
                key.span(),
                format!("`{name}` is the job's, not `{}`'s", kind.name),
                "one output per input",
                Some("write `output = \"out/{stem}.glb\"` in the job table".into()),
            )),
            InBatch::Refused(why) => errors.push(reporter.error(
                "kinema::batch_refused_option",
                key.span(),
                format!("`{name}` cannot be used in a batch"),
                "not in a batch",
                Some(why.into()),
            )),
        }
    }
    if errors.is_empty() {
        Ok(values)
    } else {
        Err(errors)
    }
}

/// One option's value, or `(message, example)`.
// Long: one arm per `OptionValue` kind of the options table, each its type's check and the
// message and example that say how to write it.
fn setting(
    option: &RunOption,
    v: &Spanned<DeValue<'_>>,
    dir: &std::path::Path,
) -> Result<OptionSetting, (String, String)> {
    let name = option.name;
    let value = v.get_ref();
    match option.value {
        OptionValue::Text => value
            .as_str()
            .map(|s| OptionSetting::Text(s.to_string()))
            .ok_or_else(|| {
                (
                    format!("`{name}` is a string"),
                    format!("{name} = \"walk\""),
                )
            }),
        OptionValue::Fps => {
            let x = match value {
                DeValue::Integer(i) => i.as_str().parse::<f64>().ok(),
                DeValue::Float(f) => f.as_str().parse::<f64>().ok(),
                _ => None,
            };
            match x {
                Some(x) if crate::export::fps_fits(x) => Ok(OptionSetting::Number(x)),
                _ => Err((
                    format!(
                        "`{name}` is a positive number of frames per second from {} to {}",
                        crate::export::MIN_FPS,
                        crate::export::MAX_FPS
                    ),
                    format!("{name} = 30"),
                )),
            }
        }
        OptionValue::NameValues => {
            let bad = || {
                (
                    format!("`{name}` is a table of strings"),
                    format!("{name} = {{ legs = \"12\" }}"),
                )
            };
            let DeValue::Table(t) = value else {
                return Err(bad());
            };
            let mut out = Vec::new();
            for (k, v) in t {
                let text = match v.get_ref() {
                    DeValue::String(s) => s.to_string(),
                    DeValue::Integer(i) => i.as_str().to_string(),
                    DeValue::Float(f) => f.as_str().to_string(),
                    DeValue::Boolean(b) => b.to_string(),
                    _ => return Err(bad()),
                };
                out.push((k.get_ref().to_string(), text));
            }
            Ok(OptionSetting::NameValues(out))
        }
        OptionValue::Folders => strings(v)
            .map(|l| OptionSetting::Folders(l.into_iter().map(|s| dir.join(s.text)).collect()))
            .ok_or_else(|| {
                (
                    format!("`{name}` is a list of folders"),
                    format!("{name} = [\"../lib\"]"),
                )
            }),
        OptionValue::MessageFormat => match value.as_str() {
            Some("human") => Ok(OptionSetting::Format(DiagnosticFormat::Human)),
            Some("json") => Ok(OptionSetting::Format(DiagnosticFormat::Json)),
            _ => Err((
                format!("`{name}` is `\"human\"` or `\"json\"`"),
                format!("{name} = \"json\""),
            )),
        },
        OptionValue::Flag => value.as_bool().map(OptionSetting::Flag).ok_or_else(|| {
            (
                format!("`{name}` is true or false"),
                format!("{name} = true"),
            )
        }),
    }
}
