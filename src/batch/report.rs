//! The batch report (`--report OUT.json`, format `kinema-batch-report/1`): per job its input,
//! output, kind, status, exit status, time, frames and pins' drift, plus the shard it ran in;
//! and merging the reports of a cluster run's shards into one (`--merge`).

use serde_json::{Value, json};

use super::execute::{BatchRun, JobStatus};

/// The report's format tag.
pub const REPORT_FORMAT: &str = "kinema-batch-report/1";

/// The JSON report of `run`, for the jobs file named `jobs_file`.
#[must_use]
pub fn report_json(run: &BatchRun, jobs_file: &str) -> Value {
    let jobs: Vec<Value> = run
        .records
        .iter()
        .map(|r| {
            let p = &r.planned;
            let mut job = json!({
                "id": p.id,
                "job": p.job,
                "kind": r.kind,
                "input": p.input_rel.to_string_lossy(),
                "output": p.output_rel.to_string_lossy(),
                "seconds": r.seconds,
            });
            let extra = match &r.status {
                JobStatus::Done(d) => json!({
                    "status": "ok",
                    "exit_status": 0,
                    "frames": d.frames,
                    "pins": d.pins.iter().map(|pin| (&pin.animation, &pin.held)).map(|(animation, pin)| json!({
                        "animation": animation,
                        "effector": pin.measured.effector_name,
                        "range_s": pin.measured.range,
                        "frames": pin.measured.frames,
                        "drift_max_m": pin.drift_max,
                        "drift_max_without_pin_m": pin.drift_max_without,
                    })).collect::<Vec<_>>(),
                    "warnings": d.warnings,
                }),
                JobStatus::Skipped => json!({"status": "skipped", "exit_status": 0}),
                JobStatus::Failed(f) => json!({
                    "status": "failed",
                    "exit_status": f.status,
                    "diagnostics": f.diagnostics,
                }),
            };
            if let (Some(job), Value::Object(extra)) = (job.as_object_mut(), extra) {
                job.extend(extra);
            }
            job
        })
        .collect();
    json!({
        "format": REPORT_FORMAT,
        "jobs_file": jobs_file,
        "shards": [{"index": run.shard.index, "count": run.shard.count}],
        "jobs_total": run.jobs_total,
        "threads": run.threads,
        "seconds": run.seconds,
        "summary": summary_json(&jobs),
        "jobs": jobs,
    })
}

fn summary_json(jobs: &[Value]) -> Value {
    let count = |s: &str| jobs.iter().filter(|j| j["status"] == s).count();
    let frames: u64 = jobs.iter().filter_map(|j| j["frames"].as_u64()).sum();
    json!({
        "ok": count("ok"),
        "failed": count("failed"),
        "skipped": count("skipped"),
        "frames": frames,
    })
}

/// Merges the reports of shards of one jobs file into one report: jobs in list order.
///
/// # Errors
/// A message when a report is not one of ours, the reports are of different jobs files or
/// shard counts, or a job appears twice.
pub fn merge_reports(reports: &[(String, Value)]) -> Result<Value, String> {
    let mut jobs: Vec<Value> = Vec::new();
    let mut shards: Vec<Value> = Vec::new();
    let (mut file, mut total, mut count) = (None::<Value>, None::<Value>, None::<Value>);
    for (name, r) in reports {
        if r["format"] != REPORT_FORMAT {
            return Err(format!(
                "`{name}` is not a batch report (no \"format\": \"{REPORT_FORMAT}\")"
            ));
        }
        let same = |seen: &mut Option<_>, v, what: &str| match seen {
            Some(s) if *s != v => Err(format!(
                "`{name}` has another {what} than the reports before it"
            )),
            _ => {
                *seen = Some(v);
                Ok(())
            }
        };
        same(&mut file, r["jobs_file"].clone(), "jobs file")?;
        same(&mut total, r["jobs_total"].clone(), "job count")?;
        for s in r["shards"].as_array().into_iter().flatten() {
            same(&mut count, s["count"].clone(), "shard count")?;
            if shards.contains(s) {
                return Err(format!(
                    "`{name}` holds shard {}/{} again",
                    s["index"], s["count"]
                ));
            }
            shards.push(s.clone());
        }
        jobs.extend(r["jobs"].as_array().into_iter().flatten().cloned());
    }
    jobs.sort_by_key(|j| j["id"].as_u64().unwrap_or(u64::MAX));
    if let Some(w) = jobs.windows(2).find(|w| w[0]["id"] == w[1]["id"]) {
        return Err(format!(
            "job {} ({}) is in two reports",
            w[0]["id"], w[0]["input"]
        ));
    }
    shards.sort_by_key(|s| s["index"].as_u64().unwrap_or(0));
    let missing: Vec<u64> = match count.and_then(|c| c.as_u64()) {
        Some(n) => (0..n)
            .filter(|i| !shards.iter().any(|s| s["index"] == *i))
            .collect(),
        None => Vec::new(),
    };
    Ok(json!({
        "format": REPORT_FORMAT,
        "jobs_file": file.unwrap_or(Value::Null),
        "shards": shards,
        "missing_shards": missing,
        "jobs_total": total.unwrap_or(Value::Null),
        "seconds": reports.iter().filter_map(|(_, r)| r["seconds"].as_f64()).fold(0.0, f64::max),
        "summary": summary_json(&jobs),
        "jobs": jobs,
    }))
}
