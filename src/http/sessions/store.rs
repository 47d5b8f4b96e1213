//! The in-memory session store: random ids, owners (a hash of the API key),
//! idle expiry, admission (the session limit, the per-key quota and the
//! memory budget, checked before a create plans), and per session the lock,
//! the plan channel every stream watches (pub/sub), the cached `GET` view
//! and the update-rate token bucket.

use std::collections::HashMap;
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex, MutexGuard, RwLock};
use std::time::{Duration, Instant};

use tokio::sync::watch;
use uuid::Uuid;

use super::dto;
use crate::api::problem::{ApiError, ErrorCode};
use crate::api::session::{PlanEvent, SessionInfo};
use crate::session::{AnySession, ReplanReason};

/// A hash of the API key that created a session (`None` with auth off).
pub use crate::engine::Owner;

struct Entry {
    owner: Owner,
    last_used: Instant,
    /// [`AnySession::footprint_bytes`].
    bytes: u64,
    handle: SessionHandle,
}

/// A create admitted but not yet inserted: it holds its place in the
/// limits while it plans.
struct Pending {
    owner: Owner,
    bytes: u64,
}

#[derive(Default)]
struct Inner {
    entries: HashMap<Uuid, Entry>,
    pending: HashMap<u64, Pending>,
    next_ticket: u64,
}

impl Inner {
    fn count_of(&self, owner: &Owner) -> usize {
        let held = self.entries.values().filter(|e| &e.owner == owner).count();
        held + self.pending.values().filter(|p| &p.owner == owner).count()
    }

    fn bytes(&self) -> u64 {
        let held: u64 = self.entries.values().map(|e| e.bytes).sum();
        held + self.pending.values().map(|p| p.bytes).sum::<u64>()
    }

    fn len(&self) -> usize {
        self.entries.len() + self.pending.len()
    }
}

/// The limits a [`SessionStore`] admits sessions under.
#[derive(Debug, Clone, Copy)]
pub struct SessionLimits {
    /// Sessions held at most (`max_sessions`).
    pub max_sessions: usize,
    /// Sessions one API key may hold (`max_sessions_per_key`; with auth
    /// off there are no keys and only `max_sessions` applies).
    pub max_per_key: usize,
    /// [`AnySession::footprint_bytes`] of all sessions together
    /// (`max_session_bytes`).
    pub max_bytes: u64,
    /// Idle time after which a session is removed.
    pub ttl: Duration,
    /// Update messages per second per session.
    pub max_update_rate: f64,
}

/// A session create that passed admission; dropping it (a failed plan, a
/// client that went away) gives its place back.
pub struct Admission<'a> {
    store: &'a SessionStore,
    ticket: u64,
    owner: Owner,
}

impl Drop for Admission<'_> {
    fn drop(&mut self) {
        self.store.lock().pending.remove(&self.ticket);
    }
}

/// A session and the channel its plans are published on.
#[derive(Clone)]
pub struct SessionHandle {
    /// The session (locked only by planning workers, never on the async
    /// runtime: a re-plan may hold it for `replan_time_ms`).
    pub session: Arc<Mutex<AnySession>>,
    /// The latest plan event; every stream watches it. A watch channel keeps
    /// only the newest value, so a slow reader skips intermediate plans
    /// (latest wins) instead of buffering them.
    pub events: Arc<watch::Sender<Arc<PlanEvent>>>,
    /// What `GET /v1/sessions/{id}` answers, replaced after every change
    /// (the lock is held only to swap the pointer).
    view: Arc<RwLock<Arc<SessionInfo>>>,
    /// Admission of update messages (`max_update_rate`).
    pub(super) rate: Arc<Mutex<TokenBucket>>,
    /// An improvement is queued or running.
    pub(super) improving: Arc<AtomicBool>,
    /// Raised to stop a running improvement that a change made moot.
    pub(super) improve_cancel: Arc<AtomicBool>,
}

impl SessionHandle {
    /// The session, locked (a panicked holder left it consistent: every
    /// change is staged and committed at once).
    pub(super) fn lock(&self) -> MutexGuard<'_, AnySession> {
        self.session.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// What `GET /v1/sessions/{id}` answers now.
    pub(super) fn info(&self) -> Arc<SessionInfo> {
        self.view.read().unwrap_or_else(|e| e.into_inner()).clone()
    }

    /// Publishes `s` after a change: a re-plan (or improvement) is pushed
    /// to every stream; a trimmed or kept plan on a new map version
    /// replaces the latest event silently, so that a stream opened later
    /// starts from it.
    pub(super) fn publish(
        &self,
        s: &AnySession,
        reason: Option<ReplanReason>,
        silent_change: bool,
    ) {
        let id = self.info().id.clone();
        let plan = dto::plan_of(s);
        *self.view.write().unwrap_or_else(|e| e.into_inner()) =
            Arc::new(dto::info_of(id, s, plan.clone()));
        let event = |reason| {
            Arc::new(PlanEvent {
                map_version: s.map_version(),
                reason,
                plan: plan.clone(),
            })
        };
        if let Some(r) = reason {
            self.events.send_replace(event(Some(r.into())));
        } else if silent_change {
            self.events.send_if_modified(|e| {
                *e = event(e.reason);
                false
            });
        }
    }
}

/// A token bucket: `rate` tokens per second, holding at most `burst`.
#[derive(Debug)]
pub(super) struct TokenBucket {
    tokens: f64,
    burst: f64,
    rate: f64,
    last: Instant,
}

impl TokenBucket {
    fn new(rate: f64) -> Self {
        let burst = rate.max(1.0);
        Self {
            tokens: burst,
            burst,
            rate,
            last: Instant::now(),
        }
    }

    /// Takes a token if one is there.
    pub(super) fn try_take(&mut self) -> bool {
        let now = Instant::now();
        let dt = now.duration_since(self.last).as_secs_f64();
        self.last = now;
        self.tokens = (self.tokens + dt * self.rate).min(self.burst);
        if self.tokens >= 1.0 {
            self.tokens -= 1.0;
            true
        } else {
            false
        }
    }
}

/// The sessions of this process.
pub struct SessionStore {
    inner: Mutex<Inner>,
    limits: SessionLimits,
}

fn not_found(id: &str) -> ApiError {
    ApiError::new(
        ErrorCode::NotFound,
        format!("no session {id} (it may have expired after its idle TTL; create a new one)"),
    )
}

fn too_many(detail: String) -> ApiError {
    ApiError::new(ErrorCode::TooManySessions, detail)
}

/// A session bigger than the whole memory budget: 413, not a 503 to retry.
fn never_fits(bytes: u64, max_bytes: u64) -> ApiError {
    ApiError::new(
        ErrorCode::MapTooLarge,
        format!(
            "a session on this map needs about {bytes} bytes, more than the sessions' whole \
             memory budget (max_session_bytes = {max_bytes}); send a smaller or coarser map"
        ),
    )
}

impl SessionStore {
    /// A store admitting sessions under `limits`.
    pub fn new(limits: SessionLimits) -> Self {
        Self {
            inner: Mutex::new(Inner::default()),
            limits,
        }
    }

    fn lock(&self) -> MutexGuard<'_, Inner> {
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn sweep(&self, inner: &mut Inner) {
        let ttl = self.limits.ttl;
        inner.entries.retain(|_, e| e.last_used.elapsed() < ttl);
    }

    /// Checks the limits for one more session of `owner` taking `bytes`.
    fn check(&self, inner: &Inner, owner: &Owner, bytes: u64) -> Result<(), ApiError> {
        let l = &self.limits;
        if inner.len() >= l.max_sessions {
            return Err(too_many(format!(
                "the service holds its maximum of {} sessions; delete one or retry later",
                l.max_sessions
            )));
        }
        if owner.is_some() && inner.count_of(owner) >= l.max_per_key {
            return Err(too_many(format!(
                "this API key holds its maximum of {} sessions (max_sessions_per_key); delete \
                 one or retry later",
                l.max_per_key
            )));
        }
        if bytes > l.max_bytes {
            return Err(never_fits(bytes, l.max_bytes));
        }
        let total = inner.bytes().saturating_add(bytes);
        if total > l.max_bytes {
            return Err(too_many(format!(
                "a session on this map needs about {bytes} bytes and the sessions' memory budget \
                 (max_session_bytes = {}) has {} left; delete a session, use a smaller map, or \
                 retry later",
                l.max_bytes,
                l.max_bytes.saturating_sub(inner.bytes())
            )));
        }
        Ok(())
    }

    /// Admits a create of `owner` expected to take `bytes` (from the map's
    /// declared size; 0 when unknown until decoded), before it plans.
    ///
    /// # Errors
    /// `TOO_MANY_SESSIONS` at the session limit, the key's quota or the
    /// memory budget (after removing expired sessions); `MAP_TOO_LARGE`
    /// when `bytes` exceed the whole budget (no retry would help).
    pub fn admit(&self, owner: Owner, bytes: u64) -> Result<Admission<'_>, ApiError> {
        let mut inner = self.lock();
        self.sweep(&mut inner);
        self.check(&inner, &owner, bytes)?;
        let ticket = inner.next_ticket;
        inner.next_ticket += 1;
        inner.pending.insert(ticket, Pending { owner, bytes });
        Ok(Admission {
            store: self,
            ticket,
            owner,
        })
    }

    /// Adds an admitted session and returns its new (random, v4) id; its
    /// real footprint is checked against the memory budget again.
    ///
    /// # Errors
    /// `TOO_MANY_SESSIONS` when the real footprint does not fit.
    pub fn insert(&self, admission: Admission<'_>, session: AnySession) -> Result<Uuid, ApiError> {
        let bytes = session.footprint_bytes();
        let mut inner = self.lock();
        inner.pending.remove(&admission.ticket);
        let owner = admission.owner;
        // The place is given back here (under the lock), not by the drop.
        std::mem::forget(admission);
        self.sweep(&mut inner);
        let l = &self.limits;
        let others = inner.bytes();
        if bytes > l.max_bytes {
            return Err(never_fits(bytes, l.max_bytes));
        }
        if others.saturating_add(bytes) > l.max_bytes {
            return Err(too_many(format!(
                "this session needs {bytes} bytes and the sessions' memory budget \
                 (max_session_bytes = {}) has {} left; delete a session, use a smaller map, or \
                 retry later",
                l.max_bytes,
                l.max_bytes.saturating_sub(others)
            )));
        }
        let id = Uuid::new_v4();
        let plan = dto::plan_of(&session);
        let first = PlanEvent {
            map_version: session.map_version(),
            reason: None,
            plan: plan.clone(),
        };
        let (events, _) = watch::channel(Arc::new(first));
        let view = dto::info_of(id.to_string(), &session, plan);
        inner.entries.insert(
            id,
            Entry {
                owner,
                last_used: Instant::now(),
                bytes,
                handle: SessionHandle {
                    session: Arc::new(Mutex::new(session)),
                    events: Arc::new(events),
                    view: Arc::new(RwLock::new(Arc::new(view))),
                    rate: Arc::new(Mutex::new(TokenBucket::new(l.max_update_rate))),
                    improving: Arc::new(AtomicBool::new(false)),
                    improve_cancel: Arc::new(AtomicBool::new(false)),
                },
            },
        );
        Ok(id)
    }

    /// The footprint of all sessions held and being created, bytes.
    pub fn bytes(&self) -> u64 {
        self.lock().bytes()
    }

    /// The session `id` if it exists, has not expired and belongs to
    /// `owner`; touching it restarts its idle TTL.
    ///
    /// # Errors
    /// `NOT_FOUND` otherwise.
    pub fn get(&self, id: &str, owner: &Owner) -> Result<SessionHandle, ApiError> {
        let uuid = Uuid::parse_str(id).map_err(|_| not_found(id))?;
        let mut inner = self.lock();
        self.sweep(&mut inner);
        match inner.entries.get_mut(&uuid) {
            Some(e) if &e.owner == owner => {
                e.last_used = Instant::now();
                Ok(e.handle.clone())
            }
            _ => Err(not_found(id)),
        }
    }

    /// Removes the session `id` of `owner`.
    ///
    /// # Errors
    /// `NOT_FOUND` as for [`SessionStore::get`].
    pub fn remove(&self, id: &str, owner: &Owner) -> Result<(), ApiError> {
        let uuid = Uuid::parse_str(id).map_err(|_| not_found(id))?;
        let mut inner = self.lock();
        self.sweep(&mut inner);
        match inner.entries.get(&uuid) {
            Some(e) if &e.owner == owner => {
                inner.entries.remove(&uuid);
                Ok(())
            }
            _ => Err(not_found(id)),
        }
    }

    /// Sessions held now (expired ones included until the next sweep).
    pub fn len(&self) -> usize {
        self.lock().entries.len()
    }

    /// Whether no session is held.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::request::PlanRequest;
    use crate::api::session::Update;
    use crate::engine::PlanContext;
    use crate::session::UpdateLimits;
    use serde_json::json;

    fn session() -> AnySession {
        let req: PlanRequest = serde_json::from_value(json!({
            "map": {"format": "grid", "size": [20, 10], "resolution": 1.0, "cells": vec![0; 200]},
            "start": [1.5, 5.5], "goal": [18.5, 5.5], "planner": "rrt_star",
            "params": {"seed": 3, "max_time_ms": 20}
        }))
        .unwrap();
        AnySession::open(&req, None, &PlanContext::default()).unwrap()
    }

    fn limits(max_sessions: usize, max_per_key: usize, max_bytes: u64) -> SessionLimits {
        SessionLimits {
            max_sessions,
            max_per_key,
            max_bytes,
            ttl: Duration::from_secs(60),
            max_update_rate: 100.0,
        }
    }

    /// Places are taken at admission (before planning) and given back when
    /// a create fails; a key's quota leaves room for other keys; the memory
    /// budget counts the sessions' footprints.
    #[test]
    fn admission_holds_places_for_creates_that_are_planning() {
        let store = SessionStore::new(limits(3, 2, u64::MAX));
        let (a, b) = (Some([1u8; 32]), Some([2u8; 32]));
        let first = store.admit(a, 0).unwrap();
        let second = store.admit(a, 0).unwrap();
        let e = store.admit(a, 0).err().unwrap();
        assert!(e.detail.contains("max_sessions_per_key"), "{}", e.detail);
        let other = store.admit(b, 0).unwrap();
        let e = store.admit(b, 0).err().unwrap();
        assert!(e.detail.contains("maximum of 3 sessions"), "{}", e.detail);
        drop(second); // its plan failed, or its client went away
        store.insert(first, session()).unwrap();
        store.insert(other, session()).unwrap();
        assert_eq!(store.len(), 2);
        assert!(store.admit(a, 0).is_ok(), "a's second place is free again");

        let one = session().footprint_bytes();
        assert_eq!(one, crate::session::footprint_bytes(200));
        let store = SessionStore::new(limits(10, 10, 2 * one + one / 2));
        store
            .insert(store.admit(None, one).unwrap(), session())
            .unwrap();
        store
            .insert(store.admit(None, 0).unwrap(), session())
            .unwrap();
        assert_eq!(store.bytes(), 2 * one);
        let e = store.admit(None, one).err().unwrap();
        assert_eq!(e.code, ErrorCode::TooManySessions);
        assert!(e.detail.contains("max_session_bytes"), "{}", e.detail);
        // Admitted with an estimate of 0 (an image map): the real footprint
        // is checked at insert.
        let e = store
            .insert(store.admit(None, 0).unwrap(), session())
            .err()
            .unwrap();
        assert!(e.detail.contains("max_session_bytes"), "{}", e.detail);
        assert_eq!(store.len(), 2);
        // A map bigger than the whole budget can never fit: 413, not 503.
        let e = store.admit(None, u64::MAX).err().unwrap();
        assert_eq!(e.code, ErrorCode::MapTooLarge);
        assert!(e.detail.contains("whole memory budget"), "{}", e.detail);
    }

    fn patch(x: usize, v: i8) -> Update {
        serde_json::from_value(
            json!({"type": "map_patch", "x": x, "y": 0, "width": 1, "height": 9, "data": vec![v; 9]}),
        )
        .unwrap()
    }

    #[tokio::test]
    async fn a_slow_watcher_gets_the_latest_plan_not_every_one() {
        let store = SessionStore::new(limits(10, 10, u64::MAX));
        let id = store
            .insert(store.admit(None, 0).unwrap(), session())
            .unwrap();
        let handle = store.get(&id.to_string(), &None).unwrap();
        let mut watcher = handle.events.subscribe();
        watcher.borrow_and_update();
        // Three re-plans while the watcher does not read.
        let limits = PlanContext::default();
        for (x, v) in [(10, 100), (10, 0), (12, 100)] {
            let mut s = handle.lock();
            let a = s
                .apply(&[patch(x, v)], &UpdateLimits::default(), &limits)
                .unwrap();
            handle.publish(&s, a.reason.or(Some(ReplanReason::Blocked)), false);
        }
        watcher.changed().await.unwrap();
        let seen = watcher.borrow_and_update().clone();
        assert_eq!(seen.map_version, 3, "the newest plan, not the first");
        assert!(!watcher.has_changed().unwrap(), "nothing else is queued");
        // A silent change (a trimmed or kept plan) is not pushed, but a
        // stream opened later starts from it; GET reflects it at once.
        let far = patch(0, 100);
        {
            let mut s = handle.lock();
            s.apply(&[far], &UpdateLimits::default(), &limits).unwrap();
            handle.publish(&s, None, true);
        }
        assert!(!watcher.has_changed().unwrap());
        assert_eq!(handle.events.subscribe().borrow().map_version, 4);
        assert_eq!(handle.info().map_version, 4);
    }

    #[test]
    fn the_token_bucket_admits_a_burst_then_the_rate() {
        let mut b = TokenBucket::new(2.0);
        assert!(b.try_take() && b.try_take());
        assert!(!b.try_take());
        b.last -= Duration::from_millis(600);
        assert!(b.try_take(), "1.2 tokens came back");
        assert!(!b.try_take());
    }
}
