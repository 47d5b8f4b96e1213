//! `rrtformer bench --suite`: every scene family, the three RRT* planners
//! (`rrt_star`, `informed_rrt_star`, `rrt_star_former`) on the same seeds,
//! one table per family, and the learned ÷ uniform ratios that decide
//! whether the learned sampler pays for itself.
//!
//! Every run is anytime (no stop at the first solution) for the whole
//! budget, so one run gives the first-solution figures, the cost at a 50 ms
//! deadline and the cost at the end of the budget. Ratios are geometric
//! means over scenes of per-scene ratios against `rrt_star` (same seed,
//! same run, every model cost included); the p90 ratio is the ratio of the
//! two p90s. A family is *hard* when `rrt_star` needs at least
//! [`HARD_MEDIAN_MS`] to its first solution at the median.

use std::fmt::Write as _;

use super::provenance::Provenance;
use super::report::{fmt, ratio_geomeans, Metric, RATIO_METRICS};
use super::runner::{run, BenchConfig, BenchError};
use super::stats::{median, quantile};
use super::{cost_at, ResultRow};
use crate::scenes::Family;

/// The planners every family runs, uniform baseline first.
pub const SUITE_PLANNERS: [&str; 3] = ["rrt_star", "informed_rrt_star", "rrt_star_former"];

/// The median time to a first solution of `rrt_star` from which a family
/// counts as hard (about a thousand iterations).
pub const HARD_MEDIAN_MS: f64 = 1.0;

/// The deadline of the anytime cost column.
pub const DEADLINE_MS: f64 = 50.0;

/// One planner on one family.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PlannerSummary {
    /// The planner.
    pub planner: String,
    /// Scenes run.
    pub scenes: usize,
    /// Scenes with a validated path within the budget.
    pub solved: usize,
    /// Median / p90 wall time to the first solution (solved scenes), ms.
    pub first_ms_p50: Option<f64>,
    /// p90 of the same.
    pub first_ms_p90: Option<f64>,
    /// Median nodes at the first solution.
    pub nodes_p50: Option<f64>,
    /// Median iterations to the first solution.
    pub iterations_p50: Option<f64>,
    /// Median cost of the first solution.
    pub initial_cost_p50: Option<f64>,
    /// Scenes solved by the deadline.
    pub solved_by_deadline: usize,
    /// Median cost at the end of the budget.
    pub final_cost_p50: Option<f64>,
    /// Scenes where the model engaged (learned planners).
    pub engaged: Option<usize>,
}

/// Learned ÷ uniform on one family.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Ratios {
    /// Scenes both solved.
    pub scenes: usize,
    /// Wall time to the first solution (geomean of per-scene ratios).
    pub first_time: Option<f64>,
    /// p90 of the learned planner's first-solution times ÷ uniform's p90.
    pub first_time_p90: Option<f64>,
    /// Nodes at the first solution.
    pub nodes: Option<f64>,
    /// Iterations to the first solution.
    pub iterations: Option<f64>,
    /// Cost of the first solution.
    pub initial_cost: Option<f64>,
    /// Cost at the deadline (scenes both solved by then).
    pub cost_at_deadline: Option<f64>,
    /// Cost at the end of the budget.
    pub final_cost: Option<f64>,
}

/// One family's tables.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FamilySummary {
    /// The family.
    pub family: String,
    /// Whether `rrt_star` needs ≥ [`HARD_MEDIAN_MS`] at the median.
    pub hard: bool,
    /// One entry per planner, in [`SUITE_PLANNERS`] order.
    pub planners: Vec<PlannerSummary>,
    /// `rrt_star_former` ÷ `rrt_star`.
    pub learned_vs_uniform: Ratios,
    /// Paths rejected by the independent validator (must be 0).
    pub invalid: usize,
}

/// Runs `families` with `base`'s settings (its family and planners are
/// replaced; runs are anytime) and summarises each.
///
/// # Errors
/// The first [`BenchError`] of a family's run.
pub fn run_suite(
    families: &[Family],
    base: &BenchConfig,
) -> Result<(Vec<FamilySummary>, Vec<ResultRow>), BenchError> {
    let mut summaries = Vec::new();
    let mut all = Vec::new();
    for &family in families {
        let config = BenchConfig {
            family,
            planners: SUITE_PLANNERS.iter().map(|s| s.to_string()).collect(),
            stop_on_first_solution: false,
            ..base.clone()
        };
        let rows = run(&config)?;
        summaries.push(summarise(family.name(), &rows));
        all.extend(rows);
    }
    Ok((summaries, all))
}

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v
}

fn planner_summary(name: &str, rows: &[&ResultRow]) -> PlannerSummary {
    let solved: Vec<&&ResultRow> = rows.iter().filter(|r| r.success).collect();
    let col = |f: &dyn Fn(&ResultRow) -> Option<f64>| -> Vec<f64> {
        sorted(solved.iter().filter_map(|r| f(r)).collect())
    };
    let first = col(&|r| r.time_to_first_solution_ms);
    PlannerSummary {
        planner: name.to_string(),
        scenes: rows.len(),
        solved: solved.len(),
        first_ms_p50: median(&first),
        first_ms_p90: quantile(&first, 0.9),
        nodes_p50: median(&col(&|r| r.nodes_at_first_solution.map(|n| n as f64))),
        iterations_p50: median(&col(&|r| r.iterations_to_first_solution.map(|n| n as f64))),
        initial_cost_p50: median(&col(&|r| r.initial_cost)),
        solved_by_deadline: solved
            .iter()
            .filter(|r| cost_at(&r.cost_history, DEADLINE_MS).is_some())
            .count(),
        final_cost_p50: median(&col(&|r| r.final_cost)),
        engaged: rows.iter().any(|r| r.learned.is_some()).then(|| {
            rows.iter()
                .filter(|r| r.learned.as_ref().is_some_and(|l| l.engaged_at.is_some()))
                .count()
        }),
    }
}

/// The summary of one family's rows.
pub fn summarise(family: &str, rows: &[ResultRow]) -> FamilySummary {
    let by =
        |name: &str| -> Vec<&ResultRow> { rows.iter().filter(|r| r.planner == name).collect() };
    let planners: Vec<PlannerSummary> = SUITE_PLANNERS
        .iter()
        .map(|n| planner_summary(n, &by(n)))
        .collect();
    let (uniform, learned) = (by(SUITE_PLANNERS[0]), by(SUITE_PLANNERS[2]));
    let metrics: [Metric; 6] = [
        RATIO_METRICS[0],
        RATIO_METRICS[1],
        RATIO_METRICS[2],
        RATIO_METRICS[3],
        |r| cost_at(&r.cost_history, DEADLINE_MS),
        RATIO_METRICS[4],
    ];
    let (scenes, r) = ratio_geomeans(&learned, &uniform, &metrics);
    let p90 = |p: &PlannerSummary| p.first_ms_p90;
    let ratio_p90 = match (p90(&planners[2]), p90(&planners[0])) {
        (Some(a), Some(b)) if b > 0.0 => Some(a / b),
        _ => None,
    };
    FamilySummary {
        family: family.to_string(),
        hard: planners[0]
            .first_ms_p50
            .is_some_and(|m| m >= HARD_MEDIAN_MS),
        learned_vs_uniform: Ratios {
            scenes,
            first_time: r[0],
            first_time_p90: ratio_p90,
            nodes: r[1],
            iterations: r[2],
            initial_cost: r[3],
            cost_at_deadline: r[4],
            final_cost: r[5],
        },
        invalid: rows.iter().filter(|r| r.defect.is_some()).count(),
        planners,
    }
}

/// `rrtformer bench --suite`: runs every family ([`run_suite`]) and writes
/// `report.md` (with the run's provenance) and `suite.json` (summaries and
/// rows) to `config.out_dir`. Returns the report and the number of paths the
/// independent validator rejected.
///
/// # Errors
/// As [`run_suite`]; [`BenchError::Io`] when the folder cannot be written.
pub fn run_and_write(config: &BenchConfig, command: String) -> Result<(String, usize), BenchError> {
    let (summaries, rows) = run_suite(&Family::ALL, config)?;
    let prov = Provenance::of_run(config, command);
    let header = format!(
        "# Benchmark suite: every family, {} scenes each, {} ms budget\n\n\
         - command: `{}`\n- commit: `{}`\n- machine: {}\n- date: {}\n- models: {}\n\n\
         Times are wall-clock on a shared machine, every model cost included; compare \
         planners only within this report.",
        config.scenes,
        config.budget_ms,
        prov.command,
        prov.commit,
        prov.machine,
        prov.date,
        prov.models.join(", "),
    );
    let md = markdown(&summaries, config.budget_ms, &header);
    let json = serde_json::json!({"families": summaries, "rows": rows});
    std::fs::create_dir_all(&config.out_dir)?;
    std::fs::write(config.out_dir.join("suite.json"), json.to_string())?;
    std::fs::write(config.out_dir.join("report.md"), &md)?;
    let invalid = summaries.iter().map(|f| f.invalid).sum();
    Ok((md, invalid))
}

/// The suite report: one table per family, then the ratios of every
/// family in one table.
pub fn markdown(summaries: &[FamilySummary], budget_ms: f64, header: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{header}");
    for f in summaries {
        let _ = writeln!(
            s,
            "\n## `{}`{}\n",
            f.family,
            if f.hard { " (hard)" } else { "" }
        );
        let _ = writeln!(s, "| planner | success at {budget_ms:.0} ms | first solution p50 (ms) | p90 (ms) | nodes p50 | iterations p50 | initial cost p50 | solved by {DEADLINE_MS:.0} ms | final cost p50 | model engaged |");
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
        for p in &f.planners {
            let _ = writeln!(
                s,
                "| {} | {}/{} | {} | {} | {} | {} | {} | {}/{} | {} | {} |",
                p.planner,
                p.solved,
                p.scenes,
                fmt(p.first_ms_p50, 3),
                fmt(p.first_ms_p90, 3),
                fmt(p.nodes_p50, 0),
                fmt(p.iterations_p50, 0),
                fmt(p.initial_cost_p50, 2),
                p.solved_by_deadline,
                p.scenes,
                fmt(p.final_cost_p50, 2),
                p.engaged
                    .map_or("–".to_string(), |e| format!("{e}/{}", p.scenes)),
            );
        }
    }
    let _ = writeln!(s, "\n## `rrt_star_former` ÷ `rrt_star` (geometric mean of per-scene ratios; p90: ratio of p90s)\n");
    let _ = writeln!(s, "| family | hard | scenes | first-solution time | p90 | nodes | iterations | initial cost | cost at {DEADLINE_MS:.0} ms | final cost | invalid paths |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|");
    for f in summaries {
        let r = &f.learned_vs_uniform;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            f.family,
            if f.hard { "yes" } else { "no" },
            r.scenes,
            fmt(r.first_time, 3),
            fmt(r.first_time_p90, 3),
            fmt(r.nodes, 3),
            fmt(r.iterations, 3),
            fmt(r.initial_cost, 4),
            fmt(r.cost_at_deadline, 4),
            fmt(r.final_cost, 4),
            f.invalid,
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::report::tests::row;

    #[test]
    fn ratios_compare_the_learned_planner_with_rrt_star_scene_by_scene() {
        // rrt_star: 2 ms and 4 ms; the learned planner: 1 ms and 1 ms
        // (ratios 0.5 and 0.25 → geomean 0.354); informed in between.
        let mut rows = vec![
            row("rrt_star", 0, 2.0, 100.0),
            row("rrt_star", 1, 4.0, 100.0),
            row("informed_rrt_star", 0, 3.0, 100.0),
            row("informed_rrt_star", 1, 3.0, 100.0),
            row("rrt_star_former", 0, 1.0, 90.0),
            row("rrt_star_former", 1, 1.0, 95.0),
        ];
        rows[4].learned = Some(crate::bench::LearnedRow {
            uniform_ratio: 0.5,
            learned_samples: 1,
            uniform_samples: 1,
            guided_samples: 0,
            inference_calls: 1,
            inference_time_ms: 0.1,
            inference_wait_ms: 0.0,
            stalls: 0,
            encoder_time_ms: 0.1,
            setup_time_ms: 0.1,
            engage_after: 500,
            engaged_at: Some(500),
        });
        let f = summarise("gaps2d", &rows);
        assert!(f.hard, "rrt_star's median is 3 ms ≥ 1 ms");
        let r = &f.learned_vs_uniform;
        assert_eq!(r.scenes, 2);
        assert!((r.first_time.unwrap() - 0.125f64.sqrt()).abs() < 1e-9);
        assert!((r.final_cost.unwrap() - (0.9f64 * 0.95).sqrt()).abs() < 1e-9);
        assert_eq!(f.planners[2].engaged, Some(1));
        assert_eq!(f.planners[0].engaged, None);
        assert_eq!(f.invalid, 0);
        let md = markdown(&[f], 1000.0, "# t");
        assert!(md.contains("## `gaps2d` (hard)"), "{md}");
        assert!(md.contains("| gaps2d | yes | 2 | 0.354 |"), "{md}");
    }

    #[test]
    fn a_family_rrt_star_solves_quickly_is_not_hard() {
        let rows = vec![row("rrt_star", 0, 0.2, 10.0), row("rrt_star", 1, 0.3, 10.0)];
        assert!(!summarise("paper2d", &rows).hard);
    }
}
