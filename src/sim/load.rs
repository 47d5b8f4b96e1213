//! Load mode: many concurrent `turtlebot` sessions, each paced at `rate`
//! ticks per second of real time, for `duration` seconds.
//!
//! Session `i` uses seed `first_seed + i`; when its robot reaches the goal
//! the next tick sends the old start as the new goal (the robot shuttles
//! between the corners; `goal_changed` re-plans). Tick `k` of session `i`
//! is scheduled at `t0 + (i / sessions + k) / rate` (sessions are spread
//! over one period); a tick sent more than one period after its scheduled
//! time counts as late (the client fell behind because the previous answer
//! had not come yet). The schedule is absolute, so a server that is too
//! slow shows as growing lag, and ticks beyond the end are not sent.

use std::fmt::Write;
use std::time::{Duration, Instant};

use futures_util::StreamExt;
use serde::Serialize;

use super::client::Endpoint;
use super::episode::{Driver, SessionOptions};
use super::report::{Header, Summary};
use super::scenarios::{Scenario, ScenarioKind};

/// Load-mode settings.
#[derive(Debug, Clone, Serialize)]
pub struct LoadOptions {
    /// Concurrent sessions.
    pub sessions: usize,
    /// Ticks per second per session.
    pub rate: f64,
    /// Seconds of paced ticks.
    pub duration_s: f64,
    /// Seed of session 0.
    pub first_seed: u64,
}

/// One window's latencies.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Window {
    /// Window start, s after t0.
    pub from_s: f64,
    /// Window end, s.
    pub to_s: f64,
    /// Ticks sent in it.
    pub ticks: usize,
    /// Late ticks sent in it.
    pub late: usize,
    /// Ack latency of ticks without a re-plan.
    pub ack: Summary,
    /// Plan latency of re-planned ticks.
    pub plan: Summary,
    /// Send time minus scheduled time, ms.
    pub lag: Summary,
}

/// The load run's results.
#[derive(Debug, Clone, Default, Serialize)]
pub struct LoadReport {
    /// Sessions that started ticking.
    pub sessions_started: usize,
    /// Sessions that could not be opened (with why).
    pub open_failures: Vec<String>,
    /// Sessions that stopped early (with why).
    pub session_failures: Vec<String>,
    /// Ticks the schedule held (sessions × rate × duration).
    pub ticks_scheduled: u64,
    /// Ticks sent.
    pub ticks_sent: u64,
    /// Ticks sent more than one period late.
    pub ticks_late: u64,
    /// Ticks with a collision.
    pub collisions: u64,
    /// Goals reached.
    pub goals_reached: u64,
    /// Error messages received.
    pub errors: usize,
    /// The first few error messages.
    pub first_errors: Vec<String>,
    /// Re-plans by reason.
    pub replans: std::collections::BTreeMap<String, u64>,
    /// The first 10 s.
    pub first_window: Window,
    /// The last 10 s.
    pub last_window: Window,
    /// Seconds to open all sessions.
    pub open_s: f64,
}

struct Record {
    at_s: f64,
    replanned: bool,
    latency_ms: f64,
    late: bool,
    lag_ms: f64,
}

fn window(records: &[Record], from_s: f64, to_s: f64) -> Window {
    let inside: Vec<&Record> = records
        .iter()
        .filter(|r| r.at_s >= from_s && r.at_s < to_s)
        .collect();
    let pick = |replanned: bool| {
        let v: Vec<f64> = inside
            .iter()
            .filter(|r| r.replanned == replanned)
            .map(|r| r.latency_ms)
            .collect();
        Summary::of(&v)
    };
    let lags: Vec<f64> = inside.iter().map(|r| r.lag_ms).collect();
    Window {
        from_s,
        to_s,
        ticks: inside.len(),
        late: inside.iter().filter(|r| r.late).count(),
        ack: pick(false),
        plan: pick(true),
        lag: Summary::of(&lags),
    }
}

struct SessionRun {
    records: Vec<Record>,
    collisions: u64,
    goals: u64,
    errors: Vec<String>,
    replans: std::collections::BTreeMap<String, u64>,
    failure: Option<String>,
}

async fn drive(
    mut driver: Driver,
    start: [f64; 2],
    t0: Instant,
    phase: f64,
    o: &LoadOptions,
) -> SessionRun {
    let period = 1.0 / o.rate;
    let mut run = SessionRun {
        records: Vec::new(),
        collisions: 0,
        goals: 0,
        errors: Vec::new(),
        replans: Default::default(),
        failure: None,
    };
    let mut ends = [start, driver.goal];
    for k in 0.. {
        let offset = phase + k as f64 * period;
        if offset >= o.duration_s {
            break;
        }
        let scheduled = t0 + Duration::from_secs_f64(offset);
        let now = Instant::now();
        if now < scheduled {
            tokio::time::sleep_until(scheduled.into()).await;
        }
        let lag = Instant::now()
            .saturating_duration_since(scheduled)
            .as_secs_f64();
        match driver.tick().await {
            Ok(t) => {
                run.records.push(Record {
                    at_s: t.sent_at.saturating_duration_since(t0).as_secs_f64(),
                    replanned: t.replanned,
                    latency_ms: t.latency_ms,
                    late: lag > period,
                    lag_ms: lag * 1e3,
                });
                if t.collided {
                    run.collisions += 1;
                }
                if t.reached {
                    run.goals += 1;
                    ends.swap(0, 1);
                    driver.set_goal(ends[1]);
                }
            }
            Err(e) => {
                run.failure = Some(e.to_string());
                break;
            }
        }
    }
    run.errors = driver.counters.errors.clone();
    run.replans = driver.counters.replans.clone();
    driver.close().await;
    run
}

/// An opened session: its driver, id and start.
type Opened = (Driver, String, [f64; 2]);

/// Runs load mode against `endpoint`.
pub async fn run(endpoint: &Endpoint, o: &LoadOptions, opts: &SessionOptions) -> LoadReport {
    let mut report = LoadReport {
        ticks_scheduled: (o.sessions as f64 * o.rate * o.duration_s).round() as u64,
        ..LoadReport::default()
    };
    let opened_at = Instant::now();
    // Open the sessions a few at a time (each plans once), then start the
    // paced ticks together.
    let opened: Vec<Result<Opened, String>> = futures_util::stream::iter(0..o.sessions)
        .map(|i| async move {
            let seed = o.first_seed + i as u64;
            let s = Scenario::build(ScenarioKind::Turtlebot, seed, std::path::Path::new("."))
                .map_err(|e| e.to_string())?;
            let mut last = String::new();
            for attempt in 0..20u64 {
                match Driver::open(endpoint, &s, opts).await {
                    Ok((d, id)) => return Ok((d, id, s.start)),
                    Err(e) => last = e.to_string(),
                }
                tokio::time::sleep(Duration::from_millis(100 * (attempt + 1))).await;
            }
            Err(format!("session {i}: {last}"))
        })
        .buffer_unordered(4)
        .collect()
        .await;
    report.open_s = opened_at.elapsed().as_secs_f64();
    let mut drivers = Vec::new();
    for r in opened {
        match r {
            Ok(d) => drivers.push(d),
            Err(e) => report.open_failures.push(e),
        }
    }
    report.sessions_started = drivers.len();
    let t0 = Instant::now() + Duration::from_millis(200);
    let n = drivers.len().max(1);
    let mut tasks = Vec::new();
    let mut ids = Vec::new();
    for (i, (driver, id, start)) in drivers.into_iter().enumerate() {
        let phase = i as f64 / n as f64 / o.rate;
        let o = o.clone();
        ids.push(id);
        tasks.push(tokio::spawn(async move {
            drive(driver, start, t0, phase, &o).await
        }));
    }
    let mut records = Vec::new();
    for t in tasks {
        match t.await {
            Ok(run) => {
                report.collisions += run.collisions;
                report.goals_reached += run.goals;
                report.errors += run.errors.len();
                for e in run.errors {
                    if report.first_errors.len() < 5 {
                        report.first_errors.push(e);
                    }
                }
                for (k, v) in run.replans {
                    *report.replans.entry(k).or_default() += v;
                }
                if let Some(f) = run.failure {
                    report.session_failures.push(f);
                }
                records.extend(run.records);
            }
            Err(e) => report.session_failures.push(format!("task: {e}")),
        }
    }
    for id in ids {
        endpoint.delete_session(&id).await;
    }
    report.ticks_sent = records.len() as u64;
    report.ticks_late = records.iter().filter(|r| r.late).count() as u64;
    let w = 10.0f64.min(o.duration_s);
    report.first_window = window(&records, 0.0, w);
    report.last_window = window(&records, o.duration_s - w, o.duration_s);
    report
}

fn opt(v: Option<f64>) -> String {
    v.map_or("–".into(), |x| format!("{x:.1}"))
}

/// The markdown report of a load run.
pub fn markdown(header: &Header, o: &LoadOptions, r: &LoadReport) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# rrtformer sim --load\n");
    let _ = writeln!(s, "- command: `{}`", header.command);
    let _ = writeln!(s, "- server: {}", header.server);
    let _ = writeln!(
        s,
        "- {} turtlebot sessions ({} opened in {:.1} s), {} ticks/s each for {} s; planner `{}`, replan_time_ms {}",
        o.sessions, r.sessions_started, r.open_s, o.rate, o.duration_s, header.planner, header.replan_time_ms
    );
    let _ = writeln!(
        s,
        "- ticks: {} scheduled, {} sent, {} late (sent > 1 period after schedule); collisions {}; goals reached {}; errors {}; sessions stopped early {}\n",
        r.ticks_scheduled,
        r.ticks_sent,
        r.ticks_late,
        r.collisions,
        r.goals_reached,
        r.errors,
        r.session_failures.len()
    );
    let _ = writeln!(
        s,
        "| window | ticks | late | ack p50 / p99 ms (n) | plan p50 / p99 ms (n) | lag p50 / p99 / max ms |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for (name, w) in [("first", &r.first_window), ("last", &r.last_window)] {
        let _ = writeln!(
            s,
            "| {name} {:.0}–{:.0} s | {} | {} | {} / {} ({}) | {} / {} ({}) | {} / {} / {} |",
            w.from_s,
            w.to_s,
            w.ticks,
            w.late,
            opt(w.ack.p50),
            opt(w.ack.p99),
            w.ack.n,
            opt(w.plan.p50),
            opt(w.plan.p99),
            w.plan.n,
            opt(w.lag.p50),
            opt(w.lag.p99),
            opt(w.lag.max),
        );
    }
    let reasons: Vec<String> = r.replans.iter().map(|(k, v)| format!("{k} {v}")).collect();
    let _ = writeln!(s, "\nre-plans by reason: {}", reasons.join(", "));
    for e in r
        .first_errors
        .iter()
        .chain(r.open_failures.iter().take(3))
        .chain(r.session_failures.iter().take(3))
    {
        let _ = writeln!(s, "- {}", e.replace('\n', " "));
    }
    s
}
