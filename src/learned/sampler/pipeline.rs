//! Concurrent inference for [`LearnedSampler`]: requests to its inference
//! thread, and taking a reply once its lag has passed (see
//! [`super::LearnedSamplerConfig::inference_lag`]).

use std::time::Instant;

use super::LearnedSampler;
use crate::learned::worker::{FeatureSource, InferenceWorker, Request};
use crate::planning::{PlannerRng, SampleContext};

/// What [`LearnedSampler::take_pending`] found.
pub(super) enum Take {
    /// No usable request: submit one.
    Nothing,
    /// A request is on its way; draw uniform meanwhile.
    Waiting,
    /// Its prediction is installed.
    Ready,
}

/// A request on the inference thread (dropped, and its reply skipped,
/// when the draws it would continue fail).
pub(super) struct Pending {
    pub(super) id: u64,
    /// The node whose branch it was computed for.
    pub(super) node: u32,
    pub(super) anchor: Vec<f64>,
    pub(super) requested_at: u64,
    /// Iterations until its prediction is used: `inference_lag`,
    /// [`FIRST_REPLY_LAGS`] times that for the first request of a map whose
    /// encoder runs on the thread first.
    pub(super) lag: u64,
}

/// The first request of a map whose encoder (and, in 2D, cost-to-go guide)
/// runs on the inference thread before the call is used after this many
/// lags: that reply costs the encoder and the call, and a planner that
/// reaches the reply's iteration before the thread does waits for it,
/// while uniform samples meanwhile cost it nothing. Measured (13 families,
/// 60 scenes, three runs each, learned ÷ uniform first-solution time): 2×
/// gave a geometric mean of 0.931 and a worst family of 1.157 (`gaps3d`,
/// the slower 3D encoder), 3× 0.919 and 1.069, 4× 0.927 and 1.077; 3×
/// costs `large2d` (0.617 → 0.694), where the model's early samples pay
/// most. See docs/benchmarks.md, "The first reply".
pub(super) const FIRST_REPLY_LAGS: u64 = 3;

impl<const D: usize> LearnedSampler<D> {
    /// Submits a request to the inference thread (started on first use):
    /// for `node`'s branch, or, with `continuation`, for the branch
    /// continued by the waypoints of the trajectory being followed.
    pub(super) fn request(&mut self, node: u32, continuation: bool, ctx: &SampleContext<'_, D>) {
        let mut tail: Vec<[f64; D]> = Vec::new();
        if continuation {
            let Some(p) = &self.prediction else { return };
            let m = &p.mixture;
            for t in 0..m.horizon {
                let at = m.at(p.component, t);
                let mut w = [0.0; D];
                for a in 0..D {
                    w[a] = p.anchor[a] + m.means[at + a] as f64;
                }
                tail.push(w);
            }
        }
        let from = if continuation {
            self.prediction.as_ref().map_or(node, |p| p.node)
        } else {
            node
        };
        let (tokens, mask, anchor) = self.inputs(from, &tail, ctx);
        let (start, goal) = self.start_goal(ctx);
        let mut lag = self.config.inference_lag;
        if self.worker.is_none() {
            if matches!(self.features, Some(FeatureSource::Deferred(_))) {
                // Saturating: the lag is the client's number (up to u64::MAX).
                lag = lag.saturating_mul(FIRST_REPLY_LAGS);
            }
            let Some(features) = self.features.take() else {
                self.stats.last_error = Some("the inference thread stopped".into());
                return;
            };
            match InferenceWorker::spawn(self.model.clone(), features) {
                Ok(w) => self.worker = Some(w),
                Err(e) => {
                    self.stats.last_error = Some(e.to_string());
                    return;
                }
            }
        }
        self.next_request += 1;
        let id = self.next_request;
        let sent = self.worker.as_ref().is_some_and(|w| {
            w.submit(Request {
                id,
                tokens,
                mask,
                start,
                goal,
            })
        });
        if !sent {
            self.stats.last_error = Some("the inference thread stopped".into());
            return;
        }
        self.stats.inference_calls += 1;
        self.in_flight = Some(Pending {
            id,
            node,
            anchor,
            requested_at: ctx.iteration,
            lag,
        });
    }

    /// The pending request's prediction, once `inference_lag` iterations
    /// have passed since it was submitted (waiting for the thread then if
    /// it is not done: iteration counts, not timing, decide, so a seed
    /// gives the same plan every run).
    pub(super) fn take_pending(
        &mut self,
        ctx: &SampleContext<'_, D>,
        rng: &mut PlannerRng,
    ) -> Take {
        let Some(p) = &self.in_flight else {
            return Take::Nothing;
        };
        if ctx.iteration < p.requested_at.saturating_add(p.lag) {
            return Take::Waiting;
        }
        let Some(p) = self.in_flight.take() else {
            return Take::Nothing;
        };
        let t = Instant::now();
        let reply = self.worker.as_ref().and_then(|w| w.wait_for(p.id));
        self.stats.inference_wait += t.elapsed();
        let Some(reply) = reply else {
            self.stats.last_error = Some("the inference thread stopped".into());
            return Take::Nothing;
        };
        self.stats.inference_time += reply.elapsed;
        if let Some(encoder) = reply.encoder {
            self.stats.encoder_calls += 1;
            self.stats.encoder_time += encoder;
        }
        if let Some(guide) = reply.guide {
            // The whole field replaces the partial one of the first draw.
            if self.guide.is_none() || self.partial_guide {
                self.set_guide(guide);
                self.partial_guide = false;
            }
        }
        match reply
            .result
            .and_then(|m| self.install(p.node, p.anchor, m, rng))
        {
            Ok(()) => Take::Ready,
            Err(e) => {
                self.stats.last_error = Some(e.to_string());
                Take::Nothing
            }
        }
    }
}
