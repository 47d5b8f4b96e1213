//! The benchmark runner: scenes × planners under BENCHMARK.md's protocol,
//! every path checked by the independent validator, results as JSON, a
//! Markdown report (the paper's Table II layout plus success, medians and
//! ratios) and a cost-vs-time plot.
//!
//! Layout:
//! - [`runner`]: runs the planners (ours, A*/Theta*, and optionally the
//!   OMPL peer through `bench/peers/run.sh`) and collects [`ResultRow`]s.
//! - [`provenance`]: command, commit, machine, date and models of a run.
//! - [`report`]: the Markdown report.
//! - [`suite`]: every family × the three RRT* planners, one table per
//!   family and the learned ÷ uniform ratios (`rrtformer bench --suite`).
//! - [`plot`]: the PNG plot.
//! - [`output`]: `results.json` and writing the output folder.
//! - [`stats`]: means, medians and quantiles (also the sim's).
//!
//! [`run_and_write`] is the whole `rrtformer bench` command.

mod order;
pub mod output;
pub mod plot;
pub mod provenance;
pub mod report;
pub mod runner;
pub mod stats;
pub mod suite;

use serde::{Deserialize, Serialize};

use provenance::Provenance;
use runner::{BenchConfig, BenchError};

/// A finished benchmark whose output folder has been written.
#[derive(Debug, Clone)]
pub struct BenchRun {
    /// Every scene × planner result.
    pub rows: Vec<ResultRow>,
    /// Why `cost_vs_time.png` was not drawn, if it was not (the other
    /// files were written).
    pub plot_error: Option<String>,
}

impl BenchRun {
    /// Paths that failed the independent validator (a failed run: there
    /// should be none).
    pub fn invalid(&self) -> usize {
        self.rows.iter().filter(|r| r.defect.is_some()).count()
    }
}

/// Runs `config` and writes `results.json`, `report.md` and
/// `cost_vs_time.png` to `config.out_dir`, with the provenance of this run
/// (`command` is the command line as typed).
///
/// # Errors
/// As [`runner::run`]; [`BenchError::Write`] when the folder cannot be
/// written.
pub fn run_and_write(config: &BenchConfig, command: String) -> Result<BenchRun, BenchError> {
    let rows = runner::run(config)?;
    let prov = Provenance::of_run(config, command);
    let plot_error = output::write(&config.out_dir, &rows, &prov)?;
    Ok(BenchRun { rows, plot_error })
}

/// One scene × planner result, with every BENCHMARK.md metric.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResultRow {
    /// Scene family.
    pub family: String,
    /// Scene seed.
    pub seed: u64,
    /// Planner name.
    pub planner: String,
    /// A validated path was found within the budget.
    pub success: bool,
    /// Wall time to the first solution, ms.
    pub time_to_first_solution_ms: Option<f64>,
    /// Sampler calls until then.
    pub iterations_to_first_solution: Option<u64>,
    /// Tree size (root included) then.
    pub nodes_at_first_solution: Option<u64>,
    /// Length of the first path.
    pub initial_cost: Option<f64>,
    /// Best cost at 100 ms.
    pub cost_at_100ms: Option<f64>,
    /// Best cost at 500 ms.
    pub cost_at_500ms: Option<f64>,
    /// Best cost at the end of the budget (no post-processing).
    pub final_cost: Option<f64>,
    /// Any-angle (Theta*) reference cost of the scene.
    pub reference_cost: Option<f64>,
    /// Wall time of the whole run, ms.
    pub planning_time_ms: f64,
    /// Sampler calls in total.
    pub iterations: Option<u64>,
    /// Tree nodes at the end.
    pub nodes: Option<u64>,
    /// State and motion checks.
    pub collision_checks: Option<u64>,
    /// The returned path passed the independent validator (`false` with
    /// `success == false` means there was no path; with a path it is a
    /// failure of the run).
    pub valid: bool,
    /// Why the path was rejected, if it was.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub defect: Option<String>,
    /// `[t_ms, cost]` improvements.
    pub cost_history: Vec<[f64; 2]>,
    /// Learned planners: the sampler's and encoder's work.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub learned: Option<LearnedRow>,
}

/// The learned sampler's counters in one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearnedRow {
    /// α of the run.
    pub uniform_ratio: f64,
    /// Samples drawn from a predicted mixture.
    pub learned_samples: u64,
    /// Uniform samples.
    pub uniform_samples: u64,
    /// Draws down the cost-to-go guide.
    #[serde(default)]
    pub guided_samples: u64,
    /// Sampler-graph runs.
    pub inference_calls: u64,
    /// Time in the sampler graph, ms (on the inference thread).
    pub inference_time_ms: f64,
    /// Time the planner waited for the inference thread, ms.
    #[serde(default)]
    pub inference_wait_ms: f64,
    /// Times the model was paused for making no progress.
    #[serde(default)]
    pub stalls: u64,
    /// Time in the encoder, ms.
    pub encoder_time_ms: f64,
    /// Set-up at the hand-over (resampling + encoder), ms; included in the
    /// times above.
    pub setup_time_ms: f64,
    /// Iterations without a solution before the model engages.
    #[serde(default)]
    pub engage_after: u64,
    /// The iteration at which it engaged (`None`: it never did).
    #[serde(default)]
    pub engaged_at: Option<u64>,
}

/// Best cost known at `t_ms` from an improvement history.
pub fn cost_at(history: &[[f64; 2]], t_ms: f64) -> Option<f64> {
    history
        .iter()
        .take_while(|h| h[0] <= t_ms)
        .last()
        .map(|h| h[1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cost_at_takes_the_last_improvement_before_t() {
        let h = [[0.5, 150.0], [40.0, 140.0], [300.0, 131.0]];
        assert_eq!(cost_at(&h, 0.1), None);
        assert_eq!(cost_at(&h, 100.0), Some(140.0));
        assert_eq!(cost_at(&h, 500.0), Some(131.0));
    }
}
