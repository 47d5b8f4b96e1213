//! The Markdown report: provenance header, the paper's Table II layout
//! (means over successful scenes), medians, success, cost ÷ reference, and
//! per-scene ratios against `rrt_star` (geometric means, same run).

use std::fmt::Write as _;

use super::ResultRow;

/// Provenance printed at the top of the report.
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
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

fn median(v: &[f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    Some(if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    })
}

fn geo_mean(v: &[f64]) -> Option<f64> {
    let v: Vec<f64> = v
        .iter()
        .copied()
        .filter(|x| *x > 0.0 && x.is_finite())
        .collect();
    (!v.is_empty()).then(|| (v.iter().map(|x| x.ln()).sum::<f64>() / v.len() as f64).exp())
}

fn fmt(v: Option<f64>, digits: usize) -> String {
    match v {
        Some(x) => format!("{x:.digits$}"),
        None => "–".into(),
    }
}

/// Planner names in first-seen order.
pub fn planner_names(rows: &[ResultRow]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for r in rows {
        if !names.contains(&r.planner) {
            names.push(r.planner.clone());
        }
    }
    names
}

/// Renders the report.
pub fn markdown(rows: &[ResultRow], prov: &Provenance) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Benchmark: `{}`, {} scenes, {} ms budget\n",
        prov.family, prov.scenes, prov.budget_ms
    );
    let _ = writeln!(s, "- command: `{}`", prov.command);
    let _ = writeln!(s, "- commit: `{}`", prov.commit);
    let _ = writeln!(s, "- machine: {}", prov.machine);
    let _ = writeln!(s, "- date: {}", prov.date);
    let invalid = rows.iter().filter(|r| r.defect.is_some()).count();
    let _ = writeln!(
        s,
        "- independent validator: {} paths checked, {invalid} invalid\n",
        rows.iter()
            .filter(|r| r.success || r.defect.is_some())
            .count()
    );
    let names = planner_names(rows);
    let by =
        |name: &str| -> Vec<&ResultRow> { rows.iter().filter(|r| r.planner == name).collect() };

    let _ = writeln!(s, "## Table II layout (means over successful scenes)\n");
    let _ = writeln!(s, "| method | success | time to first solution (s) | nodes | iterations | initial cost | final cost | final / reference |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    for name in &names {
        let rs = by(name);
        let ok: Vec<&&ResultRow> = rs.iter().filter(|r| r.success).collect();
        let col = |f: &dyn Fn(&ResultRow) -> Option<f64>| {
            mean(&ok.iter().filter_map(|r| f(r)).collect::<Vec<_>>())
        };
        let _ = writeln!(
            s,
            "| {name} | {:.1} % ({}/{}) | {} | {} | {} | {} | {} | {} |",
            100.0 * ok.len() as f64 / rs.len().max(1) as f64,
            ok.len(),
            rs.len(),
            fmt(col(&|r| r.time_to_first_solution_ms.map(|t| t / 1e3)), 5),
            fmt(col(&|r| r.nodes_at_first_solution.map(|n| n as f64)), 1),
            fmt(
                col(&|r| r.iterations_to_first_solution.map(|n| n as f64)),
                1
            ),
            fmt(col(&|r| r.initial_cost), 2),
            fmt(col(&|r| r.final_cost), 2),
            fmt(col(&|r| Some(r.final_cost? / r.reference_cost?)), 4),
        );
    }

    let _ = writeln!(s, "\n## Medians and anytime costs (successful scenes)\n");
    let _ = writeln!(s, "| method | median time to first solution (ms) | median iterations | median initial cost | mean cost at 100 ms | mean cost at 500 ms | median final cost | mean planning time (ms) |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    for name in &names {
        let rs = by(name);
        let ok: Vec<&&ResultRow> = rs.iter().filter(|r| r.success).collect();
        let vals = |f: &dyn Fn(&ResultRow) -> Option<f64>| {
            ok.iter().filter_map(|r| f(r)).collect::<Vec<_>>()
        };
        let _ = writeln!(
            s,
            "| {name} | {} | {} | {} | {} | {} | {} | {} |",
            fmt(median(&vals(&|r| r.time_to_first_solution_ms)), 3),
            fmt(
                median(&vals(&|r| r.iterations_to_first_solution.map(|n| n as f64))),
                0
            ),
            fmt(median(&vals(&|r| r.initial_cost)), 2),
            fmt(mean(&vals(&|r| r.cost_at_100ms)), 2),
            fmt(mean(&vals(&|r| r.cost_at_500ms)), 2),
            fmt(median(&vals(&|r| r.final_cost)), 2),
            fmt(mean(&vals(&|r| Some(r.planning_time_ms))), 1),
        );
    }

    let baseline = "rrt_star";
    if names.iter().any(|n| n == baseline) && names.len() > 1 {
        let _ = writeln!(s, "\n## Ratios against `{baseline}` (per scene, geometric mean over scenes both solved)\n");
        let _ = writeln!(s, "| method | scenes | time to first solution | iterations to first solution | initial cost | final cost |");
        let _ = writeln!(s, "|---|---|---|---|---|---|");
        let base: Vec<&ResultRow> = by(baseline);
        for name in names.iter().filter(|n| *n != baseline) {
            let mut ratios: [Vec<f64>; 4] = Default::default();
            let mut n = 0;
            for r in by(name).iter().filter(|r| r.success) {
                let Some(b) = base.iter().find(|b| b.seed == r.seed && b.success) else {
                    continue;
                };
                n += 1;
                let pairs = [
                    (r.time_to_first_solution_ms, b.time_to_first_solution_ms),
                    (
                        r.iterations_to_first_solution.map(|x| x as f64),
                        b.iterations_to_first_solution.map(|x| x as f64),
                    ),
                    (r.initial_cost, b.initial_cost),
                    (r.final_cost, b.final_cost),
                ];
                for (i, (x, y)) in pairs.into_iter().enumerate() {
                    if let (Some(x), Some(y)) = (x, y) {
                        if y > 0.0 {
                            ratios[i].push(x / y);
                        }
                    }
                }
            }
            let _ = writeln!(
                s,
                "| {name} | {n} | {} | {} | {} | {} |",
                fmt(geo_mean(&ratios[0]), 3),
                fmt(geo_mean(&ratios[1]), 3),
                fmt(geo_mean(&ratios[2]), 4),
                fmt(geo_mean(&ratios[3]), 4),
            );
        }
    }
    if invalid > 0 {
        let _ = writeln!(s, "\n## Invalid paths (the run fails)\n");
        for r in rows.iter().filter(|r| r.defect.is_some()) {
            let _ = writeln!(
                s,
                "- {} seed {}: {}",
                r.planner,
                r.seed,
                r.defect.as_deref().unwrap_or("")
            );
        }
    }
    let _ = writeln!(
        s,
        "\nTimes are wall-clock on a shared machine; compare planners only within this report. \
         `astar`/`theta_star` rows are grid planners (one shot, no anytime improvement); \
         `theta_star` is also the reference cost."
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(planner: &str, seed: u64, ttfs: f64, cost: f64) -> ResultRow {
        ResultRow {
            family: "paper2d".into(),
            seed,
            planner: planner.into(),
            success: true,
            time_to_first_solution_ms: Some(ttfs),
            iterations_to_first_solution: Some(100),
            nodes_at_first_solution: Some(80),
            initial_cost: Some(cost * 1.1),
            cost_at_100ms: Some(cost),
            cost_at_500ms: Some(cost),
            final_cost: Some(cost),
            reference_cost: Some(cost / 1.01),
            planning_time_ms: 1000.0,
            iterations: Some(1000),
            nodes: Some(900),
            collision_checks: Some(5000),
            valid: true,
            defect: None,
            cost_history: vec![[ttfs, cost]],
        }
    }

    #[test]
    fn ratios_are_geometric_means_of_per_scene_ratios() {
        let rows = vec![
            row("rrt_star", 0, 1.0, 100.0),
            row("rrt_star", 1, 4.0, 100.0),
            row("other", 0, 2.0, 100.0),
            row("other", 1, 2.0, 100.0),
        ];
        let prov = Provenance {
            command: "x".into(),
            commit: "c".into(),
            machine: "m".into(),
            date: "d".into(),
            family: "paper2d".into(),
            scenes: 2,
            budget_ms: 1000.0,
        };
        let md = markdown(&rows, &prov);
        // Ratios 2 and 0.5 → geometric mean 1.000.
        assert!(
            md.contains("| other | 2 | 1.000 | 1.000 | 1.0000 | 1.0000 |"),
            "{md}"
        );
        assert!(
            md.contains("| rrt_star | 100.0 % (2/2) | 0.00250 |"),
            "{md}"
        );
        assert!(md.contains("0 invalid"));
    }
}
