//! One robot in one session: the tick loop of the simulation discipline
//! (see the module docs of [`crate::sim`]).

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use serde_json::{json, Value};

use super::client::{Endpoint, Plan, ServerMessage, Stream};
use super::scenarios::Scenario;
use super::world::World;
use super::SimError;
use crate::map::distance;
use crate::validate::segment_is_free;

/// How far (world units) a plan's first point may be from the robot's
/// reported position and still count as planned from it (positions make a
/// JSON round trip, which is exact for f64; this only absorbs noise).
const SAME_POINT: f64 = 1e-6;

/// How the sim talks to the session.
#[derive(Debug, Clone)]
pub struct SessionOptions {
    /// Planner name.
    pub planner: String,
    /// `params.replan_time_ms`.
    pub replan_time_ms: f64,
    /// `params.max_time_ms` of the first plan.
    pub initial_time_ms: f64,
    /// How long to wait for the answer to one tick before giving up.
    pub reply_timeout: Duration,
    /// Retries of a message answered `OVERLOADED` or `RATE_LIMITED` before
    /// giving up.
    pub overload_retries: u32,
    /// At most this many messages per second of real time (`None`: as fast
    /// as the answers come). The service limits each session's update
    /// messages (`max_update_rate`, default 50 per second).
    pub max_tick_rate: Option<f64>,
}

impl Default for SessionOptions {
    fn default() -> Self {
        Self {
            planner: "rrt_star_former".into(),
            replan_time_ms: 50.0,
            initial_time_ms: 500.0,
            reply_timeout: Duration::from_secs(30),
            overload_retries: 20,
            max_tick_rate: Some(40.0),
        }
    }
}

/// The `POST /v1/sessions` body for a world at tick 0.
pub fn session_body(
    world: &World,
    start: [f64; 2],
    goal: [f64; 2],
    seed: u64,
    opts: &SessionOptions,
) -> Value {
    let g = world.static_map();
    let mut params = json!({
        "seed": seed,
        "max_time_ms": opts.initial_time_ms,
        "replan_time_ms": opts.replan_time_ms,
    });
    if world.robot_radius() > 0.0 {
        params["robot_radius"] = json!(world.robot_radius());
    }
    json!({
        "map": {
            "format": "grid",
            "size": g.size(),
            "resolution": g.resolution(),
            "origin": g.origin(),
            "cells": world.cells(),
        },
        "start": start,
        "goal": goal,
        "planner": opts.planner,
        "params": params,
    })
}

/// What one tick did.
#[derive(Debug, Clone)]
pub struct Tick {
    /// When its message was sent.
    pub sent_at: Instant,
    /// Whether the ack said `replanned`.
    pub replanned: bool,
    /// Send → matching plan (re-planned) or send → ack (not), ms.
    pub latency_ms: f64,
    /// Whether the swept motion hit the true map.
    pub collided: bool,
    /// Whether the robot is at the goal now.
    pub reached: bool,
}

/// Counters of a session's run (an episode, or a load-mode session).
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct Counters {
    /// Ticks done.
    pub ticks: u64,
    /// Ticks whose swept motion hit the true map.
    pub collisions: u64,
    /// Plans adopted, by reason (`initial` for the first).
    pub replans: BTreeMap<String, u64>,
    /// Plan messages that did not start at the robot's reported position
    /// (for an earlier position, e.g. a late `improved` plan): not followed.
    pub stale_plans: u64,
    /// The stale plans by reason.
    pub stale_by_reason: BTreeMap<String, u64>,
    /// Ticks the robot waited because the plan was `no_path`.
    pub no_path_ticks: u64,
    /// Ticks where the robot was off its plan (moved onto it first).
    pub off_plan_ticks: u64,
    /// Re-plan latency (send → plan), ms, for ticks answered by a re-plan.
    pub replan_latency_ms: Vec<f64>,
    /// Ack latency (send → ack), ms, for ticks without a re-plan.
    pub ack_latency_ms: Vec<f64>,
    /// The server's `stats.planning_time_ms` of the plans that answered
    /// re-planned ticks, ms.
    pub server_planning_ms: Vec<f64>,
    /// Error messages received (code: detail).
    pub errors: Vec<String>,
    /// Length travelled, world units.
    pub travelled: f64,
}

/// A robot driving one session over its stream.
pub struct Driver {
    stream: Stream,
    /// The world (the truth).
    pub world: World,
    /// The robot's position.
    pub robot: [f64; 2],
    /// The goal.
    pub goal: [f64; 2],
    speed: f64,
    dt: f64,
    plan: Option<(u64, Plan)>,
    seq: u64,
    opts: SessionOptions,
    /// Updates to add to the next tick's message (e.g. a new goal).
    pending: Vec<Value>,
    /// When the last message was sent (for `max_tick_rate`).
    last_sent: Option<Instant>,
    /// The counters so far.
    pub counters: Counters,
}

fn point(p: &[f64]) -> Option<[f64; 2]> {
    <[f64; 2]>::try_from(p).ok()
}

/// The point of `path` nearest `from`: (distance, segment index, point);
/// the first segment wins a tie.
fn nearest_on(path: &[[f64; 2]], from: [f64; 2]) -> (f64, usize, [f64; 2]) {
    let mut best = (f64::INFINITY, 0usize, from);
    for (i, w) in path.windows(2).enumerate() {
        let (a, b) = (w[0], w[1]);
        let d = [b[0] - a[0], b[1] - a[1]];
        let l2 = d[0] * d[0] + d[1] * d[1];
        let t = if l2 > 0.0 {
            (((from[0] - a[0]) * d[0] + (from[1] - a[1]) * d[1]) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let q = [a[0] + t * d[0], a[1] + t * d[1]];
        let dq = distance(q, from);
        if dq < best.0 {
            best = (dq, i, q);
        }
    }
    best
}

/// Walks `length` along `path` from the point of it nearest `from`;
/// returns the swept polyline (starting at `from`) and whether `from` was
/// off the path.
pub fn advance(path: &[[f64; 2]], from: [f64; 2], length: f64) -> (Vec<[f64; 2]>, bool) {
    let (off, seg, q) = nearest_on(path, from);
    let mut swept = vec![from];
    let mut left = length;
    let mut cur = from;
    let mut waypoints: Vec<[f64; 2]> = Vec::new();
    if off > SAME_POINT {
        waypoints.push(q);
    }
    waypoints.extend_from_slice(&path[(seg + 1).min(path.len())..]);
    for w in waypoints {
        let l = distance(cur, w);
        if l <= left {
            left -= l;
            cur = w;
            swept.push(w);
        } else {
            let t = left / l;
            cur = [cur[0] + t * (w[0] - cur[0]), cur[1] + t * (w[1] - cur[1])];
            swept.push(cur);
            break;
        }
    }
    (swept, off > SAME_POINT)
}

/// What is left of `path` after walking it to `swept`'s end: the end, then
/// the waypoints not yet reached (what the server's trim keeps too). The
/// robot then always starts the next tick at the first point of its plan,
/// so a path that passes near itself never sends it back.
fn rest_of(path: &[[f64; 2]], from: [f64; 2], swept: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let end = *swept.last().unwrap_or(&from);
    // Waypoints reached this tick are in `swept` (after `from`, before the
    // end); the first waypoint after the last reached one comes next.
    let reached = swept.len().saturating_sub(2);
    let (best_d, best, _) = nearest_on(path, from);
    // Off the path, `advance` walked onto it first: that point is in
    // `swept` but is no waypoint of `path`.
    let reached = reached.saturating_sub(usize::from(best_d > SAME_POINT));
    let next = (best + 1 + reached).min(path.len());
    let mut out = vec![end];
    for &p in &path[next..] {
        if distance(p, end) > SAME_POINT {
            out.push(p);
        }
    }
    out
}

impl Driver {
    /// Creates the session for `scenario` and opens its stream.
    ///
    /// # Errors
    /// [`SimError`] when the session cannot be created or connected.
    pub async fn open(
        endpoint: &Endpoint,
        scenario: &Scenario,
        opts: &SessionOptions,
    ) -> Result<(Self, String), SimError> {
        let body = session_body(
            &scenario.world,
            scenario.start,
            scenario.goal,
            scenario.seed,
            opts,
        );
        let id = endpoint.create_session(&body).await?;
        let mut stream = endpoint.connect(&id).await?;
        let mut counters = Counters::default();
        // The first message is the current plan.
        let plan = match stream.next(opts.reply_timeout).await? {
            Some(ServerMessage::Plan {
                map_version, plan, ..
            }) => Some((map_version, plan)),
            other => {
                return Err(SimError::Protocol(format!(
                    "expected the current plan first, got {other:?}"
                )))
            }
        };
        *counters.replans.entry("initial".into()).or_default() += 1;
        Ok((
            Self {
                stream,
                world: scenario.world.clone(),
                robot: scenario.start,
                goal: scenario.goal,
                speed: scenario.speed,
                dt: scenario.dt,
                plan,
                seq: 0,
                opts: opts.clone(),
                pending: Vec::new(),
                last_sent: None,
                counters,
            },
            id,
        ))
    }

    /// Sends a new goal with the next tick.
    pub fn set_goal(&mut self, goal: [f64; 2]) {
        self.goal = goal;
        self.pending.push(json!({"type": "goal", "position": goal}));
    }

    /// Whether the robot is at the goal.
    pub fn at_goal(&self) -> bool {
        distance(self.robot, self.goal) <= SAME_POINT
    }

    /// Whether `plan` starts where the robot was reported (or has no path).
    fn plan_is_for_robot(&self, plan: &Plan) -> bool {
        !plan.solved()
            || plan
                .path
                .first()
                .and_then(|p| point(p))
                .is_some_and(|p| distance(p, self.robot) <= SAME_POINT)
    }

    /// One tick (see the module docs of [`crate::sim`]).
    ///
    /// # Errors
    /// [`SimError`] when the stream fails, no answer comes within the
    /// timeout, or an update is rejected for another reason than
    /// `OVERLOADED` (the session would then disagree with the world).
    pub async fn tick(&mut self) -> Result<Tick, SimError> {
        // (1) Move the obstacles.
        let patches = self.world.step(self.dt, self.robot);
        let mut updates: Vec<Value> = patches.iter().map(|p| p.to_json()).collect();
        updates.append(&mut self.pending);
        updates.push(json!({"type": "robot", "position": self.robot}));
        // (2)–(3) Send, and wait for the ack and the plan it promises.
        let mut retries = 0;
        let (sent_at, replanned, latency_ms) = loop {
            self.pace().await;
            self.seq += 1;
            let seq = self.seq;
            let sent_at = Instant::now();
            self.last_sent = Some(sent_at);
            self.stream
                .send(&json!({"seq": seq, "updates": updates}))
                .await?;
            match self.await_answer(seq, sent_at).await? {
                Answer::Done {
                    replanned,
                    latency_ms,
                } => break (sent_at, replanned, latency_ms),
                Answer::Retry if retries < self.opts.overload_retries => {
                    retries += 1;
                    tokio::time::sleep(Duration::from_millis(20 * retries as u64)).await;
                }
                Answer::Retry => {
                    return Err(SimError::Protocol(format!(
                        "seq {seq}: still OVERLOADED or RATE_LIMITED after {retries} retries"
                    )))
                }
            }
        };
        // (4) Move along the latest plan; (5) check the sweep on the truth.
        let mut collided = false;
        match &self.plan {
            Some((_, plan)) if plan.solved() => {
                let path: Vec<[f64; 2]> = plan.path.iter().filter_map(|p| point(p)).collect();
                let (swept, off) = advance(&path, self.robot, self.speed * self.dt);
                if off {
                    self.counters.off_plan_ticks += 1;
                }
                let rest = rest_of(&path, self.robot, &swept);
                for w in swept.windows(2) {
                    self.counters.travelled += distance(w[0], w[1]);
                    if !segment_is_free(self.world.truth(), w[0], w[1]) {
                        collided = true;
                    }
                }
                if let Some(&last) = swept.last() {
                    self.robot = last;
                }
                if let Some((_, plan)) = self.plan.as_mut() {
                    plan.path = rest.iter().map(|p| p.to_vec()).collect();
                }
            }
            _ => self.counters.no_path_ticks += 1,
        }
        if collided {
            self.counters.collisions += 1;
        }
        self.counters.ticks += 1;
        if replanned {
            self.counters.replan_latency_ms.push(latency_ms);
        } else {
            self.counters.ack_latency_ms.push(latency_ms);
        }
        Ok(Tick {
            sent_at,
            replanned,
            latency_ms,
            collided,
            reached: self.at_goal(),
        })
    }

    /// Waits until `max_tick_rate` allows the next message.
    async fn pace(&self) {
        if let (Some(rate), Some(last)) = (self.opts.max_tick_rate, self.last_sent) {
            if rate > 0.0 {
                let next = last + Duration::from_secs_f64(1.0 / rate);
                tokio::time::sleep_until(next.into()).await;
            }
        }
    }

    async fn await_answer(&mut self, seq: u64, sent_at: Instant) -> Result<Answer, SimError> {
        let deadline = sent_at + self.opts.reply_timeout;
        // (map version, arrival, server planning time) of plans for the
        // robot's position.
        let mut fresh: Vec<(u64, Instant, Option<f64>)> = Vec::new();
        let mut ack: Option<(u64, bool, Instant)> = None;
        loop {
            if let Some((version, replanned, acked_at)) = ack {
                if !replanned {
                    return Ok(Answer::Done {
                        replanned,
                        latency_ms: ms(acked_at - sent_at),
                    });
                }
                if let Some(&(_, at, planning)) = fresh.iter().find(|(v, ..)| *v >= version) {
                    self.counters.server_planning_ms.extend(planning);
                    return Ok(Answer::Done {
                        replanned,
                        latency_ms: ms(at - sent_at),
                    });
                }
            }
            let left = deadline.saturating_duration_since(Instant::now());
            let Some(msg) = self.stream.next(left).await? else {
                return Err(SimError::Protocol(format!(
                    "seq {seq}: no {} within {:?}",
                    if ack.is_some() { "plan" } else { "ack" },
                    self.opts.reply_timeout
                )));
            };
            let now = Instant::now();
            match msg {
                ServerMessage::Plan {
                    map_version,
                    reason,
                    plan,
                } => {
                    let reason = reason.unwrap_or_else(|| "none".into());
                    if !self.plan_is_for_robot(&plan) {
                        self.counters.stale_plans += 1;
                        *self.counters.stale_by_reason.entry(reason).or_default() += 1;
                        continue;
                    }
                    *self.counters.replans.entry(reason).or_default() += 1;
                    let planning = plan.stats.as_ref().and_then(|s| s.planning_time_ms);
                    fresh.push((map_version, now, planning));
                    // The newest wins (a plan for an older map version never
                    // replaces one for a newer).
                    if self.plan.as_ref().is_none_or(|(v, _)| map_version >= *v) {
                        self.plan = Some((map_version, plan));
                    }
                }
                ServerMessage::Ack {
                    seq: Some(s),
                    map_version,
                    replanned,
                } if s == seq => ack = Some((map_version, replanned, now)),
                ServerMessage::Ack { .. } => {}
                ServerMessage::Error {
                    seq: s,
                    code,
                    detail,
                } => {
                    self.counters.errors.push(format!("{code}: {detail}"));
                    // Both leave the session unchanged: send the same again.
                    if s == Some(seq) && (code == "OVERLOADED" || code == "RATE_LIMITED") {
                        return Ok(Answer::Retry);
                    }
                    if s == Some(seq) || s.is_none() {
                        return Err(SimError::Protocol(format!(
                            "seq {seq} rejected: {code}: {detail}"
                        )));
                    }
                }
                ServerMessage::Other(text) => {
                    self.counters
                        .errors
                        .push(format!("unknown message: {text}"));
                }
            }
        }
    }

    /// Closes the stream.
    pub async fn close(self) {
        self.stream.close().await;
    }
}

enum Answer {
    Done { replanned: bool, latency_ms: f64 },
    Retry,
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn advance_walks_the_path_and_stops_at_its_end() {
        let path = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]];
        let (s, off) = advance(&path, [0.0, 0.0], 1.5);
        assert!(!off);
        assert_eq!(s, vec![[0.0, 0.0], [1.0, 0.0], [1.0, 0.5]]);
        let (s, _) = advance(&path, [1.0, 0.5], 10.0);
        assert_eq!(s, vec![[1.0, 0.5], [1.0, 1.0]]);
        // Off the path: first onto it, then along.
        let (s, off) = advance(&path, [0.5, -0.1], 0.2);
        assert!(off);
        assert_eq!(s[1], [0.5, 0.0]);
        assert!((s[2][0] - 0.6).abs() < 1e-12);
    }

    #[test]
    fn the_rest_of_a_path_starts_where_the_robot_stopped() {
        let path = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let (s, _) = advance(&path, [0.0, 0.0], 1.5);
        assert_eq!(
            rest_of(&path, [0.0, 0.0], &s),
            vec![[1.0, 0.5], [1.0, 1.0], [0.0, 1.0]]
        );
        let (s, _) = advance(&path, [0.5, 0.0], 0.2);
        assert_eq!(
            rest_of(&path, [0.5, 0.0], &s),
            vec![[0.7, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
        );
        // Walking onto a waypoint exactly.
        let (s, _) = advance(&path, [0.0, 0.0], 1.0);
        assert_eq!(
            rest_of(&path, [0.0, 0.0], &s),
            vec![[1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
        );
    }
}
