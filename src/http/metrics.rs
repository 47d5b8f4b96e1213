//! Prometheus metrics in the text exposition format, kept in a small
//! hand-rolled registry (counters and fixed-bucket histograms behind one
//! mutex; the hot path takes it once per request).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::sync::Mutex;

use super::pool::PoolGauges;

/// Latency buckets, seconds.
const LATENCY_BUCKETS: [f64; 14] = [
    0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0,
];

#[derive(Debug, Clone, Default)]
struct Histogram {
    counts: [u64; LATENCY_BUCKETS.len()],
    sum: f64,
    count: u64,
}

impl Histogram {
    fn observe(&mut self, v: f64) {
        for (i, b) in LATENCY_BUCKETS.iter().enumerate() {
            if v <= *b {
                self.counts[i] += 1;
            }
        }
        self.sum += v;
        self.count += 1;
    }

    fn write(&self, out: &mut String, name: &str, labels: &str) {
        let sep = if labels.is_empty() { "" } else { "," };
        for (i, b) in LATENCY_BUCKETS.iter().enumerate() {
            let _ = writeln!(
                out,
                "{name}_bucket{{{labels}{sep}le=\"{b}\"}} {}",
                self.counts[i]
            );
        }
        let _ = writeln!(
            out,
            "{name}_bucket{{{labels}{sep}le=\"+Inf\"}} {}",
            self.count
        );
        let braces = if labels.is_empty() {
            String::new()
        } else {
            format!("{{{labels}}}")
        };
        let _ = writeln!(out, "{name}_sum{braces} {}", self.sum);
        let _ = writeln!(out, "{name}_count{braces} {}", self.count);
    }
}

#[derive(Debug, Default)]
struct Inner {
    requests: BTreeMap<(String, u16), u64>,
    latency: BTreeMap<String, Histogram>,
    planning: Histogram,
    inference: Histogram,
    rejected_overload: u64,
}

/// The service's metrics.
#[derive(Debug, Default)]
pub struct Metrics {
    inner: Mutex<Inner>,
}

impl Metrics {
    /// Records one finished request.
    pub fn observe_request(&self, route: &str, status: u16, seconds: f64) {
        if let Ok(mut m) = self.inner.lock() {
            *m.requests.entry((route.to_string(), status)).or_default() += 1;
            m.latency
                .entry(route.to_string())
                .or_default()
                .observe(seconds);
        }
    }

    /// Records a planning run's wall time and, for learned planners, its
    /// model time (encoder + sampler graph) in the inference histogram.
    pub fn observe_plan(&self, planning_s: f64, inference_s: Option<f64>) {
        if let Ok(mut m) = self.inner.lock() {
            m.planning.observe(planning_s);
            if let Some(s) = inference_s {
                m.inference.observe(s);
            }
        }
    }

    /// Counts a request turned away because the queue was full.
    pub fn reject_overload(&self) {
        if let Ok(mut m) = self.inner.lock() {
            m.rejected_overload += 1;
        }
    }

    /// The exposition text.
    pub fn render(&self, pool: &PoolGauges) -> String {
        use std::sync::atomic::Ordering;
        let mut s = String::new();
        let Ok(m) = self.inner.lock() else {
            return s;
        };
        s.push_str("# HELP rrtformer_http_requests_total HTTP requests by route and status.\n");
        s.push_str("# TYPE rrtformer_http_requests_total counter\n");
        for ((route, status), n) in &m.requests {
            let _ = writeln!(
                s,
                "rrtformer_http_requests_total{{route=\"{route}\",status=\"{status}\"}} {n}"
            );
        }
        s.push_str("# HELP rrtformer_http_request_duration_seconds Request latency by route.\n");
        s.push_str("# TYPE rrtformer_http_request_duration_seconds histogram\n");
        for (route, h) in &m.latency {
            h.write(
                &mut s,
                "rrtformer_http_request_duration_seconds",
                &format!("route=\"{route}\""),
            );
        }
        s.push_str("# HELP rrtformer_planning_duration_seconds Planner wall time per plan.\n");
        s.push_str("# TYPE rrtformer_planning_duration_seconds histogram\n");
        m.planning
            .write(&mut s, "rrtformer_planning_duration_seconds", "");
        s.push_str("# HELP rrtformer_inference_duration_seconds Model time (encoder + sampler graph) per rrt_star_former plan.\n");
        s.push_str("# TYPE rrtformer_inference_duration_seconds histogram\n");
        m.inference
            .write(&mut s, "rrtformer_inference_duration_seconds", "");
        s.push_str("# HELP rrtformer_plan_queue_depth Plans waiting for a worker.\n");
        s.push_str("# TYPE rrtformer_plan_queue_depth gauge\n");
        let _ = writeln!(
            s,
            "rrtformer_plan_queue_depth {}",
            pool.queued.load(Ordering::Relaxed)
        );
        s.push_str("# HELP rrtformer_plans_in_flight Plans running on workers.\n");
        s.push_str("# TYPE rrtformer_plans_in_flight gauge\n");
        let _ = writeln!(
            s,
            "rrtformer_plans_in_flight {}",
            pool.running.load(Ordering::Relaxed)
        );
        s.push_str("# HELP rrtformer_rejected_overload_total Requests answered 503 OVERLOADED.\n");
        s.push_str("# TYPE rrtformer_rejected_overload_total counter\n");
        let _ = writeln!(
            s,
            "rrtformer_rejected_overload_total {}",
            m.rejected_overload
        );
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_counters_histograms_and_gauges() {
        let m = Metrics::default();
        m.observe_request("/v1/plan", 200, 0.003);
        m.observe_request("/v1/plan", 200, 0.2);
        m.observe_request("/v1/plan", 503, 0.0001);
        m.observe_plan(0.1, Some(0.0));
        m.reject_overload();
        let text = m.render(&PoolGauges::default());
        assert!(text.contains("rrtformer_http_requests_total{route=\"/v1/plan\",status=\"200\"} 2"));
        assert!(text.contains(
            "rrtformer_http_request_duration_seconds_bucket{route=\"/v1/plan\",le=\"0.005\"} 2"
        ));
        assert!(
            text.contains("rrtformer_http_request_duration_seconds_count{route=\"/v1/plan\"} 3")
        );
        assert!(text.contains("rrtformer_planning_duration_seconds_bucket{le=\"0.1\"} 1"));
        assert!(text.contains("rrtformer_rejected_overload_total 1"));
        assert!(text.contains("rrtformer_plan_queue_depth 0"));
    }
}
