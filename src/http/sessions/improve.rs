//! The improvement scheduler: after a re-plan, anytime RRT* continues from
//! the session's tree on a spare planning worker, and a cheaper path is
//! pushed to the streams with `reason: improved`.

use std::sync::atomic::Ordering;

use super::store::SessionHandle;
use crate::http::AppState;
use crate::session::ReplanReason;

/// Starts an improvement of a session's new plan (anytime RRT* from its
/// tree for another `replan_time_ms`) when a worker can be spared: at most
/// one per session, and only while another worker stays free for updates,
/// so improvements never queue in front of them. A better path is pushed
/// with `reason: improved`.
pub(super) fn spawn_improvement(state: &AppState, handle: SessionHandle) {
    let spare = state.pool.size().saturating_sub(1).max(1);
    if state.pool.gauges().admitted.load(Ordering::SeqCst) >= spare
        || handle.improving.swap(true, Ordering::SeqCst)
    {
        return;
    }
    let state = state.clone();
    tokio::spawn(async move {
        let limits = state.execution_limits(Some(handle.improve_cancel.clone()), None);
        let h = handle.clone();
        let _ = state
            .on_worker(move || {
                h.improve_cancel.store(false, Ordering::SeqCst);
                let job = h.lock().improvement();
                // The session is not locked while the job runs.
                if let Some(done) = job.and_then(|j| j.run(&limits)) {
                    let mut s = h.lock();
                    if s.finish_improvement(done) {
                        h.publish(&s, Some(ReplanReason::Improved), false);
                    }
                }
                Ok(())
            })
            .await;
        handle.improving.store(false, Ordering::SeqCst);
    });
}
