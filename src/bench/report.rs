//! The Markdown report: provenance header, the paper's Table II layout
//! (means over successful scenes), medians, success, cost ÷ reference, and
//! per-scene ratios against `rrt_star` (geometric means, same run).

use std::fmt::Write as _;

use super::provenance::Provenance;
use super::stats::{geo_mean, mean, median};
use super::ResultRow;

/// The paper's Table II (their machine, GPU, Python; not like-for-like, see
/// BENCHMARK.md): scenario, method, time (s), nodes, iterations, initial
/// cost, final cost.
const PAPER_TABLE_II: [(&str, &str, f64, f64, f64, f64, f64); 6] = [
    ("2D", "RRT*", 0.15, 286.04, 335.19, 159.00, 128.67),
    ("2D", "NRRT*", 0.80, 202.45, 314.91, 151.53, 132.47),
    ("2D", "NIRRT*", 1.37, 164.56, 211.96, 147.13, 132.10),
    ("2D", "RRT*former", 0.40, 79.70, 159.22, 139.45, 129.36),
    ("3D", "RRT*", 0.04, 86.45, 98.09, 105.26, 77.71),
    ("3D", "RRT*former", 0.29, 16.65, 36.81, 94.82, 78.27),
];

/// The paper's Table I (2D RRT*former): α, nodes, success %.
const PAPER_TABLE_I: [(f64, f64, f64); 3] = [
    (0.0, 47.02, 84.14),
    (0.5, 79.70, 100.0),
    (1.0, 275.14, 100.0),
];

/// One per-scene figure of a row, for ratios between planners.
pub(crate) type Metric = fn(&ResultRow) -> Option<f64>;

/// Time, nodes and iterations to the first solution, its cost, the final
/// cost: the columns of the report's ratio table.
pub(crate) const RATIO_METRICS: [Metric; 5] = [
    |r| r.time_to_first_solution_ms,
    |r| r.nodes_at_first_solution.map(|x| x as f64),
    |r| r.iterations_to_first_solution.map(|x| x as f64),
    |r| r.initial_cost,
    |r| r.final_cost,
];

/// `candidate ÷ baseline` per scene (same seed, both solved) for each of
/// `metrics`, as geometric means; also the number of scenes both solved.
pub(crate) fn ratio_geomeans(
    candidate: &[&ResultRow],
    baseline: &[&ResultRow],
    metrics: &[Metric],
) -> (usize, Vec<Option<f64>>) {
    let mut per: Vec<Vec<f64>> = vec![Vec::new(); metrics.len()];
    let mut scenes = 0;
    for c in candidate.iter().filter(|r| r.success) {
        let Some(b) = baseline.iter().find(|b| b.seed == c.seed && b.success) else {
            continue;
        };
        scenes += 1;
        for (ratios, metric) in per.iter_mut().zip(metrics) {
            if let (Some(x), Some(y)) = (metric(c), metric(b)) {
                if y > 0.0 {
                    ratios.push(x / y);
                }
            }
        }
    }
    (scenes, per.iter().map(|r| geo_mean(r)).collect())
}

pub(crate) fn fmt(v: Option<f64>, digits: usize) -> String {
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

/// The learned sampler's work, Table I (α ablation) and the paper's
/// figures, when learned planners ran.
fn learned_sections(s: &mut String, rows: &[ResultRow], names: &[String], prov: &Provenance) {
    let learned: Vec<&String> = names
        .iter()
        .filter(|n| rows.iter().any(|r| &r.planner == *n && r.learned.is_some()))
        .collect();
    if learned.is_empty() {
        return;
    }
    let _ = writeln!(s, "\n## Learned sampler work (means over all scenes)\n");
    let _ = writeln!(s, "| method | α | engage after | engaged | learned samples | guided samples | uniform samples | inference calls | inference (ms, own thread) | planner waited (ms) | model stalls | encoder (ms) | set-up incl. encoder (ms) | median inference per call (ms) |");
    let _ = writeln!(
        s,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for name in &learned {
        let ls: Vec<&super::LearnedRow> = rows
            .iter()
            .filter(|r| &r.planner == *name)
            .filter_map(|r| r.learned.as_ref())
            .collect();
        let m = |f: &dyn Fn(&super::LearnedRow) -> f64| {
            mean(&ls.iter().map(|l| f(l)).collect::<Vec<_>>())
        };
        let per_call: Vec<f64> = ls
            .iter()
            .filter(|l| l.inference_calls > 0)
            .map(|l| l.inference_time_ms / l.inference_calls as f64)
            .collect();
        let engaged = ls.iter().filter(|l| l.engaged_at.is_some()).count();
        let _ = writeln!(
            s,
            "| {name} | {} | {} | {engaged}/{} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            fmt(ls.first().map(|l| l.uniform_ratio), 2),
            ls.first().map_or(0, |l| l.engage_after),
            ls.len(),
            fmt(m(&|l| l.learned_samples as f64), 1),
            fmt(m(&|l| l.guided_samples as f64), 1),
            fmt(m(&|l| l.uniform_samples as f64), 1),
            fmt(m(&|l| l.inference_calls as f64), 1),
            fmt(m(&|l| l.inference_time_ms), 3),
            fmt(m(&|l| l.inference_wait_ms), 3),
            fmt(m(&|l| l.stalls as f64), 1),
            fmt(m(&|l| l.encoder_time_ms), 3),
            fmt(m(&|l| l.setup_time_ms), 3),
            fmt(median(&per_call), 3),
        );
    }
    // Table I: the α ablation, when more than one α ran.
    let mut alphas: Vec<(f64, &String)> = learned
        .iter()
        .filter_map(|n| {
            let a = rows
                .iter()
                .find(|r| &r.planner == *n)?
                .learned
                .as_ref()?
                .uniform_ratio;
            Some((a, *n))
        })
        .collect();
    alphas.sort_by(|a, b| a.0.total_cmp(&b.0));
    if alphas.len() > 1 {
        let _ = writeln!(
            s,
            "\n## Table I layout: the α ablation (ours next to the paper's 2D figures)\n"
        );
        let _ = writeln!(
            s,
            "| α | method | nodes (mean, successful) | success | paper: nodes | paper: success |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|");
        for (a, name) in &alphas {
            let rs: Vec<&ResultRow> = rows.iter().filter(|r| &r.planner == *name).collect();
            let ok: Vec<f64> = rs
                .iter()
                .filter(|r| r.success)
                .filter_map(|r| r.nodes_at_first_solution.map(|n| n as f64))
                .collect();
            let paper = PAPER_TABLE_I.iter().find(|p| (p.0 - a).abs() < 1e-9);
            let _ = writeln!(
                s,
                "| {a} | {name} | {} | {:.1} % | {} | {} |",
                fmt(mean(&ok), 1),
                100.0 * rs.iter().filter(|r| r.success).count() as f64 / rs.len().max(1) as f64,
                paper.map_or("–".into(), |p| format!("{:.2}", p.1)),
                paper.map_or("–".into(), |p| format!("{:.2} %", p.2)),
            );
        }
    }
    let scenario = if prov.family.contains("3d") {
        "3D"
    } else {
        "2D"
    };
    let _ = writeln!(s, "\n## The paper's Table II figures ({scenario}; their machine, GPU, Python — context, not like-for-like)\n");
    let _ = writeln!(
        s,
        "| method | time (s) | nodes | iterations | initial cost | final cost |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for p in PAPER_TABLE_II.iter().filter(|p| p.0 == scenario) {
        let _ = writeln!(
            s,
            "| {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |",
            p.1, p.2, p.3, p.4, p.5, p.6
        );
    }
    let _ = writeln!(
        s,
        "\nThe paper's public code checks only new points (not edges) against obstacles, \
         charges a fixed step per edge and fixes start (5, 5) and goal (90, 90); compare \
         its ratios (RRT*former ÷ RRT*: nodes {:.2} in 2D, {:.2} in 3D) with ours, not the \
         absolute figures.",
        79.70 / 286.04,
        16.65 / 86.45
    );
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
    if !prov.models.is_empty() {
        let _ = writeln!(
            s,
            "- learned models (sampler sha256): {}",
            prov.models.join(", ")
        );
    }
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
        let _ = writeln!(s, "| method | scenes | time to first solution | nodes at first solution | iterations to first solution | initial cost | final cost |");
        let _ = writeln!(s, "|---|---|---|---|---|---|---|");
        let base: Vec<&ResultRow> = by(baseline);
        for name in names.iter().filter(|n| *n != baseline) {
            let (n, ratios) = ratio_geomeans(&by(name), &base, &RATIO_METRICS);
            let _ = writeln!(
                s,
                "| {name} | {n} | {} | {} | {} | {} | {} |",
                fmt(ratios[0], 3),
                fmt(ratios[1], 3),
                fmt(ratios[2], 3),
                fmt(ratios[3], 4),
                fmt(ratios[4], 4),
            );
        }
    }
    learned_sections(&mut s, rows, &names, prov);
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
pub(crate) mod tests {
    use super::*;

    pub(crate) fn row(planner: &str, seed: u64, ttfs: f64, cost: f64) -> ResultRow {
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
            learned: None,
        }
    }

    fn provenance(scenes: u64, models: Vec<String>) -> Provenance {
        Provenance {
            command: "x".into(),
            commit: "c".into(),
            machine: "m".into(),
            date: "d".into(),
            family: "paper2d".into(),
            scenes,
            budget_ms: 1000.0,
            models,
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
        let md = markdown(&rows, &provenance(2, Vec::new()));
        // Ratios 2 and 0.5 → geometric mean 1.000.
        assert!(
            md.contains("| other | 2 | 1.000 | 1.000 | 1.000 | 1.0000 | 1.0000 |"),
            "{md}"
        );
        assert!(!md.contains("Table I layout"), "{md}");
        assert!(
            md.contains("| rrt_star | 100.0 % (2/2) | 0.00250 |"),
            "{md}"
        );
        assert!(md.contains("0 invalid"));
    }

    #[test]
    fn alpha_ablation_is_reported_next_to_the_paper() {
        let learned = |alpha: f64| super::super::LearnedRow {
            uniform_ratio: alpha,
            learned_samples: 10,
            uniform_samples: 10,
            guided_samples: 0,
            inference_calls: 4,
            inference_time_ms: 0.8,
            inference_wait_ms: 0.1,
            stalls: 0,
            encoder_time_ms: 0.2,
            setup_time_ms: 0.3,
            engage_after: 500,
            engaged_at: Some(512),
        };
        let mut rows = vec![row("rrt_star", 0, 1.0, 100.0)];
        for (name, a) in [("rrt_star_former@0", 0.0), ("rrt_star_former", 0.5)] {
            let mut r = row(name, 0, 2.0, 100.0);
            r.learned = Some(learned(a));
            rows.push(r);
        }
        rows[1].success = false;
        let md = markdown(
            &rows,
            &provenance(1, vec!["rrtformer2d 0123456789ab".into()]),
        );
        assert!(
            md.contains("| 0 | rrt_star_former@0 | – | 0.0 % | 47.02 | 84.14 % |"),
            "{md}"
        );
        assert!(
            md.contains("| 0.5 | rrt_star_former | 80.0 | 100.0 % | 79.70 | 100.00 % |"),
            "{md}"
        );
        // Median time per inference call: 0.8 ms / 4 calls.
        assert!(md.contains("| 0.200 |"), "{md}");
        assert!(md.contains("rrtformer2d 0123456789ab"), "{md}");
    }
}
