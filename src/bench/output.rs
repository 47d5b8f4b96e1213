//! The files a benchmark run leaves in its output folder: `results.json`
//! (provenance and every row), `report.md` ([`super::report`]) and
//! `cost_vs_time.png` ([`super::plot`]).

use std::path::Path;

use serde::Serialize;

use super::provenance::Provenance;
use super::runner::BenchError;
use super::{plot, report, ResultRow};

/// `results.json`.
#[derive(Debug, Serialize)]
pub struct ResultsFile<'a> {
    /// Budget per run, ms.
    pub budget_ms: f64,
    /// The command line.
    pub command: &'a str,
    /// The commit the binary was built from.
    pub commit: &'a str,
    /// When it ran (UTC).
    pub date: &'a str,
    /// Scene family.
    pub family: &'a str,
    /// CPU model and core count.
    pub machine: &'a str,
    /// One row per scene × planner.
    pub rows: &'a [ResultRow],
}

impl<'a> ResultsFile<'a> {
    /// The file of `rows` under `prov`.
    pub fn new(rows: &'a [ResultRow], prov: &'a Provenance) -> Self {
        Self {
            budget_ms: prov.budget_ms,
            command: &prov.command,
            commit: &prov.commit,
            date: &prov.date,
            family: &prov.family,
            machine: &prov.machine,
            rows,
        }
    }

    /// Compact JSON with every object's keys in sorted order, as the file
    /// has always been written (through `serde_json::Value`, whose maps
    /// sort), so that results stay byte-comparable across versions.
    pub fn to_json(&self) -> String {
        serde_json::to_value(self)
            .map(|v| v.to_string())
            .unwrap_or_default()
    }
}

/// Writes `results.json` and `report.md` to `out` (created), then the plot.
///
/// # Errors
/// [`BenchError::Write`] when the folder or either file cannot be written.
/// A plot that cannot be drawn is not an error: its reason is returned
/// (`Ok(Some(reason))`) for the caller to warn about.
pub fn write(
    out: &Path,
    rows: &[ResultRow],
    prov: &Provenance,
) -> Result<Option<String>, BenchError> {
    std::fs::create_dir_all(out)
        .and_then(|_| {
            std::fs::write(
                out.join("results.json"),
                ResultsFile::new(rows, prov).to_json(),
            )
        })
        .and_then(|_| std::fs::write(out.join("report.md"), report::markdown(rows, prov)))
        .map_err(|source| BenchError::Write {
            dir: out.to_path_buf(),
            source,
        })?;
    Ok(plot::cost_vs_time_png(rows, prov.budget_ms, &out.join("cost_vs_time.png")).err())
}
