//! Episode results, their aggregation over seeds, and the markdown report.

use std::collections::BTreeMap;
use std::fmt::Write;

use serde::Serialize;

use super::episode::Counters;
use super::scenarios::ScenarioKind;

/// p50/p99/max of a sample (nearest rank), ms.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct Summary {
    /// Sample size.
    pub n: usize,
    /// Median.
    pub p50: Option<f64>,
    /// 99th percentile.
    pub p99: Option<f64>,
    /// Maximum.
    pub max: Option<f64>,
}

use crate::bench::stats::quantile;

impl Summary {
    /// The summary of `values`.
    pub fn of(values: &[f64]) -> Self {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        v.sort_by(f64::total_cmp);
        Self {
            n: v.len(),
            p50: quantile(&v, 0.5),
            p99: quantile(&v, 0.99),
            max: v.last().copied(),
        }
    }
}

/// One episode (scenario × seed).
#[derive(Debug, Clone, Serialize)]
pub struct EpisodeReport {
    /// The scenario.
    pub scenario: ScenarioKind,
    /// The seed.
    pub seed: u64,
    /// Whether the robot reached the goal.
    pub reached: bool,
    /// Why the episode stopped early (an error), if it did.
    pub failure: Option<String>,
    /// The counters (ticks, collisions, re-plans, latencies, errors, …).
    #[serde(flatten)]
    pub counters: Counters,
    /// Re-plan latency summary.
    pub replan_latency: Summary,
    /// Ack latency summary.
    pub ack_latency: Summary,
    /// Theta* cost on the static map (see the module docs of `sim`).
    pub optimal: Option<f64>,
    /// `travelled / optimal` for episodes that reached the goal.
    pub ratio: Option<f64>,
    /// Wall time of the episode, s.
    pub wall_s: f64,
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("–".into(), |x| format!("{x:.digits$}"))
}

fn reasons(map: &BTreeMap<String, u64>) -> String {
    let parts: Vec<String> = map
        .iter()
        .filter(|(k, _)| k.as_str() != "initial")
        .map(|(k, v)| format!("{k} {v}"))
        .collect();
    if parts.is_empty() {
        "–".into()
    } else {
        parts.join(", ")
    }
}

fn lat3(s: &Summary) -> String {
    format!("{} / {} / {}", opt(s.p50, 1), opt(s.p99, 1), opt(s.max, 1))
}

fn lat2(s: &Summary) -> String {
    format!("{} / {}", opt(s.p50, 1), opt(s.p99, 1))
}

/// The aggregate of one scenario's episodes.
#[derive(Debug, Clone, Serialize)]
pub struct Aggregate {
    /// The scenario.
    pub scenario: ScenarioKind,
    /// Episodes.
    pub episodes: usize,
    /// Episodes that reached the goal.
    pub reached: usize,
    /// Mean ticks of the episodes that reached the goal.
    pub mean_ticks: Option<f64>,
    /// Ticks with a collision, all episodes.
    pub collisions: u64,
    /// Re-plans by reason, all episodes.
    pub replans: BTreeMap<String, u64>,
    /// Stale plan messages ignored, all episodes.
    pub stale_plans: u64,
    /// Stale plan messages by reason.
    pub stale_by_reason: BTreeMap<String, u64>,
    /// Pooled re-plan latency.
    pub replan_latency: Summary,
    /// Pooled ack latency.
    pub ack_latency: Summary,
    /// Pooled server planning time of the re-plans.
    pub server_planning: Summary,
    /// Mean `travelled / optimal` over the episodes that reached the goal.
    pub mean_ratio: Option<f64>,
    /// Worst ratio.
    pub max_ratio: Option<f64>,
    /// Error messages, all episodes.
    pub errors: usize,
    /// Episodes that stopped early.
    pub failures: usize,
}

/// Aggregates `episodes` (all of one scenario).
pub fn aggregate(scenario: ScenarioKind, episodes: &[EpisodeReport]) -> Aggregate {
    let reached: Vec<&EpisodeReport> = episodes.iter().filter(|e| e.reached).collect();
    let mean = |v: &[f64]| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
    let ticks: Vec<f64> = reached.iter().map(|e| e.counters.ticks as f64).collect();
    let ratios: Vec<f64> = reached.iter().filter_map(|e| e.ratio).collect();
    let mut replans = BTreeMap::new();
    for e in episodes {
        for (k, v) in &e.counters.replans {
            *replans.entry(k.clone()).or_default() += v;
        }
    }
    let pooled = |f: fn(&Counters) -> &Vec<f64>| {
        let all: Vec<f64> = episodes
            .iter()
            .flat_map(|e| f(&e.counters).iter().copied())
            .collect();
        Summary::of(&all)
    };
    Aggregate {
        scenario,
        episodes: episodes.len(),
        reached: reached.len(),
        mean_ticks: mean(&ticks),
        collisions: episodes.iter().map(|e| e.counters.collisions).sum(),
        replans,
        stale_plans: episodes.iter().map(|e| e.counters.stale_plans).sum(),
        stale_by_reason: {
            let mut m = BTreeMap::new();
            for e in episodes {
                for (k, v) in &e.counters.stale_by_reason {
                    *m.entry(k.clone()).or_default() += v;
                }
            }
            m
        },
        replan_latency: pooled(|c| &c.replan_latency_ms),
        ack_latency: pooled(|c| &c.ack_latency_ms),
        server_planning: pooled(|c| &c.server_planning_ms),
        mean_ratio: mean(&ratios),
        max_ratio: ratios.iter().copied().reduce(f64::max),
        errors: episodes.iter().map(|e| e.counters.errors.len()).sum(),
        failures: episodes.iter().filter(|e| e.failure.is_some()).count(),
    }
}

/// What the report says about how it was made.
#[derive(Debug, Clone, Serialize)]
pub struct Header {
    /// The command line.
    pub command: String,
    /// The server (in-process with N workers, or a URL).
    pub server: String,
    /// Planner.
    pub planner: String,
    /// `replan_time_ms`.
    pub replan_time_ms: f64,
}

/// The markdown report of the episodes and their aggregates.
pub fn markdown(header: &Header, episodes: &[EpisodeReport], aggregates: &[Aggregate]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# rrtformer sim\n");
    let _ = writeln!(s, "- command: `{}`", header.command);
    let _ = writeln!(s, "- server: {}", header.server);
    let _ = writeln!(
        s,
        "- planner: `{}`, replan_time_ms {}",
        header.planner, header.replan_time_ms
    );
    let _ = writeln!(
        s,
        "- latencies in ms at the client: re-plan = send → the plan message for the acked \
         map version (ticks acked `replanned: true`); ack = send → ack (other ticks)"
    );
    let _ = writeln!(
        s,
        "- optimal = Theta* (`scenes::theta_star`) on the static map without the moving \
         obstacles, inflated by the robot radius: when obstacles moved it is a lower bound on \
         what any collision-free route could cost (up to Theta*'s own small excess over the \
         true any-angle optimum)\n"
    );
    let _ = writeln!(s, "## Aggregate\n");
    let _ = writeln!(
        s,
        "| scenario | seeds | goal reached | mean ticks | collisions | re-plans by reason | \
         stale plans by reason | re-plan latency p50 / p99 / max | server planning_time p50 / max | \
         ack latency p50 / p99 | travelled / optimal mean (max) | errors | failed runs |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for a in aggregates {
        let _ = writeln!(
            s,
            "| {} | {} | {}/{} | {} | {} | {} | {} | {} | {} / {} | {} | {} ({}) | {} | {} |",
            a.scenario,
            a.episodes,
            a.reached,
            a.episodes,
            opt(a.mean_ticks, 0),
            a.collisions,
            reasons(&a.replans),
            reasons(&a.stale_by_reason),
            lat3(&a.replan_latency),
            opt(a.server_planning.p50, 1),
            opt(a.server_planning.max, 1),
            lat2(&a.ack_latency),
            opt(a.mean_ratio, 3),
            opt(a.max_ratio, 3),
            a.errors,
            a.failures,
        );
    }
    for a in aggregates {
        let _ = writeln!(s, "\n## {}\n", a.scenario);
        let _ = writeln!(
            s,
            "| seed | goal | ticks | collisions | re-plans by reason | stale plans | no-path ticks | \
             re-plan latency p50 / p99 / max | ack latency p50 / p99 | travelled | optimal | \
             ratio | errors |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|---|---|");
        for e in episodes.iter().filter(|e| e.scenario == a.scenario) {
            let errors = match (&e.failure, e.counters.errors.first()) {
                (Some(f), _) => format!("{} (stopped: {f})", e.counters.errors.len()),
                (None, Some(first)) => format!("{} (first: {first})", e.counters.errors.len()),
                (None, None) => "0".into(),
            };
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.2} | {} | {} | {} |",
                e.seed,
                if e.reached { "yes" } else { "no" },
                e.counters.ticks,
                e.counters.collisions,
                reasons(&e.counters.replans),
                reasons(&e.counters.stale_by_reason),
                e.counters.no_path_ticks,
                lat3(&e.replan_latency),
                lat2(&e.ack_latency),
                e.counters.travelled,
                opt(e.optimal, 2),
                opt(e.ratio, 3),
                errors.replace('|', "\\|"),
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_quantiles() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(quantile(&v, 0.5), Some(50.0));
        assert_eq!(quantile(&v, 0.99), Some(99.0));
        assert_eq!(quantile(&[3.0], 0.99), Some(3.0));
        assert_eq!(quantile(&[], 0.5), None);
        let s = Summary::of(&[5.0, 1.0, 3.0]);
        assert_eq!((s.n, s.p50, s.max), (3, Some(3.0), Some(5.0)));
    }
}
