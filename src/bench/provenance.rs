//! Where a benchmark's figures come from: the command line, the commit the
//! binary was built from, the machine, the time and the learned models,
//! printed at the top of `report.md` and stored in `results.json`.

use super::runner::BenchConfig;

/// Provenance of one benchmark run.
#[derive(Debug, Clone)]
pub struct Provenance {
    /// The exact command line.
    pub command: String,
    /// `git describe`-style commit.
    pub commit: String,
    /// CPU model and core count.
    pub machine: String,
    /// UTC timestamp.
    pub date: String,
    /// Scene family.
    pub family: String,
    /// Number of scenes.
    pub scenes: u64,
    /// Budget per run.
    pub budget_ms: f64,
    /// The learned models used (`name sha256-prefix`), if any.
    pub models: Vec<String>,
}

impl Provenance {
    /// The provenance of running `config` now, from `command` (the command
    /// line as typed), on this machine.
    pub fn of_run(config: &BenchConfig, command: String) -> Self {
        Self {
            command,
            commit: COMMIT.to_string(),
            machine: machine_description(),
            date: utc_now(),
            family: config.family.to_string(),
            scenes: config.scenes,
            budget_ms: config.budget_ms,
            models: config
                .models
                .iter()
                .flat_map(|m| m.models())
                .map(|m| format!("{} {}", m.info().name, &m.info().sampler_sha256[..12]))
                .collect(),
        }
    }
}

/// The commit the crate was built from (`git describe --always --dirty`,
/// embedded by `build.rs`; "unknown" outside a git checkout).
pub const COMMIT: &str = env!("RRTFORMER_GIT_COMMIT");

/// Now, UTC, to the second: `2026-01-31T12:00:00Z`.
pub fn utc_now() -> String {
    humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string()
}

/// "CPU model, N cores, OS" (the CPU from `/proc/cpuinfo` where there is
/// one).
pub fn machine_description() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    format!("{cpu}, {cores} cores, {}", std::env::consts::OS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_date_is_utc_to_the_second() {
        let d = utc_now();
        assert_eq!(d.len(), "2026-01-31T12:00:00Z".len(), "{d}");
        assert!(d.ends_with('Z') && d.as_bytes()[10] == b'T', "{d}");
    }

    #[test]
    fn the_machine_names_its_cores() {
        assert!(machine_description().contains(" cores, "));
    }
}
