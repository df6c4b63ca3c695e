//! `--message-format json`: every diagnostic of every UI script, and the CLI's output, hold
//! to `docs/diagnostic.schema.json` (validated here by a small validator for the keywords
//! the schema uses: type, enum, required, properties, additionalProperties, items, minimum,
//! `$ref: "#"`).

use std::path::Path;
use std::process::Command;

use kinema::lang;
use kinema::script::ScriptLoader;
use serde_json::Value;

fn type_ok(t: &str, v: &Value) -> bool {
    match t {
        "object" => v.is_object(),
        "array" => v.is_array(),
        "string" => v.is_string(),
        "integer" => v.is_u64() || v.is_i64(),
        "boolean" => v.is_boolean(),
        "null" => v.is_null(),
        _ => false,
    }
}

fn validate(schema: &Value, root: &Value, v: &Value, at: &str, errs: &mut Vec<String>) {
    if schema.get("$ref").and_then(Value::as_str) == Some("#") {
        return validate(root, root, v, at, errs);
    }
    if let Some(t) = schema.get("type") {
        let ok = match t {
            Value::String(t) => type_ok(t, v),
            Value::Array(ts) => ts.iter().filter_map(Value::as_str).any(|t| type_ok(t, v)),
            _ => false,
        };
        if !ok {
            errs.push(format!("{at}: {v} is not {t}"));
        }
    }
    if let Some(e) = schema.get("enum").and_then(Value::as_array)
        && !e.contains(v)
    {
        errs.push(format!("{at}: {v} not in {e:?}"));
    }
    if let Some(min) = schema.get("minimum").and_then(Value::as_u64)
        && v.as_u64().is_some_and(|n| n < min)
    {
        errs.push(format!("{at}: {v} < {min}"));
    }
    if let Some(obj) = v.as_object() {
        let props = schema.get("properties").and_then(Value::as_object);
        for r in schema
            .get("required")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
        {
            if let Some(r) = r.as_str()
                && !obj.contains_key(r)
            {
                errs.push(format!("{at}: missing `{r}`"));
            }
        }
        for (k, x) in obj {
            match props.and_then(|p| p.get(k)) {
                Some(s) => validate(s, root, x, &format!("{at}.{k}"), errs),
                None if schema.get("additionalProperties") == Some(&Value::Bool(false)) => {
                    errs.push(format!("{at}: unexpected `{k}`"));
                }
                None => {}
            }
        }
    }
    if let (Some(items), Some(arr)) = (schema.get("items"), v.as_array()) {
        for (i, x) in arr.iter().enumerate() {
            validate(items, root, x, &format!("{at}[{i}]"), errs);
        }
    }
}

fn schema() -> Value {
    let text = std::fs::read_to_string("docs/diagnostic.schema.json").unwrap_or_default();
    serde_json::from_str(&text).unwrap_or(Value::Null)
}

#[test]
fn every_ui_diagnostic_holds_to_the_schema() -> Result<(), Box<dyn std::error::Error>> {
    let schema = schema();
    assert!(schema.is_object(), "docs/diagnostic.schema.json must parse");
    let mut count = 0;
    let mut errs = Vec::new();
    for entry in std::fs::read_dir("tests/ui")? {
        let path = entry?.path();
        if path.extension().is_none_or(|x| x != "kin") {
            continue;
        }
        let Ok(src) = std::fs::read_to_string(&path) else {
            continue;
        };
        let (_, diags) = lang::check_with(&path, &src, &ScriptLoader::default());
        for line in lang::report_json::json_lines(&diags.items).lines() {
            let v: Value = serde_json::from_str(line)?;
            validate(&schema, &schema, &v, &path.display().to_string(), &mut errs);
            count += 1;
        }
    }
    assert!(count > 100, "only {count} diagnostics");
    assert!(errs.is_empty(), "{}", errs.join("\n"));
    Ok(())
}

#[test]
fn the_cli_prints_one_object_a_line_with_character_columns()
-> Result<(), Box<dyn std::error::Error>> {
    let out = Command::new(env!("CARGO_BIN_EXE_kinema"))
        .args(["check", "--message-format", "json"])
        .arg(Path::new("tests/ui/columns_after_umlaut.kin"))
        .output()?;
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8(out.stderr)?;
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{stderr}");
    let v: Value = serde_json::from_str(lines[0])?;
    let schema = schema();
    let mut errs = Vec::new();
    validate(&schema, &schema, &v, "cli", &mut errs);
    assert!(errs.is_empty(), "{errs:?}");
    assert_eq!(v["code"], "kinema::unknown_joint");
    let span = &v["spans"][0];
    // `  /* Ellbogen, gebeugt (größer) */ elbw`: `ö` and `ß` are two bytes each.
    assert_eq!(span["column_start"], 36, "{v}");
    assert_eq!(span["line_start"], 22, "{v}");
    let (start, end) = (span["byte_start"].as_u64(), span["byte_end"].as_u64());
    assert_eq!(end.zip(start).map(|(e, s)| e - s), Some(4));
    assert_eq!(span["primary"], true);
    Ok(())
}

#[test]
fn human_output_in_a_pipe_has_no_colour_unless_forced() -> Result<(), Box<dyn std::error::Error>> {
    let run = |force: Option<&str>, term: &str| -> std::io::Result<String> {
        let mut c = Command::new(env!("CARGO_BIN_EXE_kinema"));
        c.args(["check", "tests/ui/duplicate_joint.kin"])
            .env_remove("NO_COLOR")
            .env("TERM", term);
        match force {
            Some(f) => c.env("CLICOLOR_FORCE", f),
            None => c.env_remove("CLICOLOR_FORCE"),
        };
        Ok(String::from_utf8_lossy(&c.output()?.stderr).into_owned())
    };
    let plain = run(None, "xterm")?;
    assert!(!plain.contains('\u{1b}'), "{plain}");
    assert!(plain.contains('╭'), "{plain}");
    let forced = run(Some("1"), "xterm")?;
    assert!(forced.contains("\u{1b}["), "{forced}");
    let dumb = run(None, "dumb")?;
    assert!(!dumb.contains('╭') && dumb.contains(",-"), "{dumb}");
    Ok(())
}
