//! Writing a report's files into an output folder, each whole or not at all.

use std::path::Path;

use crate::atomic::write_atomically;
use crate::{csv, json, markdown, EvalError, Report};

/// Writes `table2.md`, `table2.csv`, `table2.json`, `grasps.csv` and `trials.jsonl` (every
/// trial, what `--merge` and `--resume` read) into `out`.
///
/// # Errors
/// A file cannot be written.
pub fn write_report(out: &Path, report: &Report) -> Result<(), EvalError> {
    let write = |name: &str, text: &str| write_atomically(&out.join(name), text.as_bytes());
    write("table2.md", &markdown::table2(report))?;
    write("table2.csv", &csv::table2(report))?;
    let value = json::table2(report);
    write("table2.json", &serde_json::to_string_pretty(&value)?)?;
    write("grasps.csv", &csv::grasps(report))?;
    let mut jsonl = String::new();
    for t in &report.trials {
        jsonl.push_str(&serde_json::to_string(t)?);
        jsonl.push('\n');
    }
    write("trials.jsonl", &jsonl)
}
