//! [`Done`]: what a finished motion job hands back besides the file it wrote.

use crate::lang::Diagnostic;

/// A finished job: its result, the report a command prints, and what the inputs said.
#[derive(Debug)]
pub struct Done<T> {
    /// What was made and measured.
    pub result: T,
    /// The report, as the command prints it.
    pub report: String,
    /// The input scripts' warnings (none for a motion file).
    pub warnings: Vec<Diagnostic>,
    /// Other notes on the inputs (a generator's gimbal findings).
    pub notes: Vec<String>,
}
