//! A background inference thread for one [`super::LearnedSampler`]: the
//! sampler submits the model's inputs and keeps planning; the thread runs
//! the sampler graph and sends the mixture back.
//!
//! Replies come in submission order, each with its request's id, so a
//! sampler that gave up on a request (its branch became a dead end) skips
//! the stale reply when it arrives. The thread ends when the worker is
//! dropped (the request channel closes), after the call in progress.

use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::Arc;
use std::time::{Duration, Instant};

use super::model::{Features, LearnedModel, Mixture};
use super::LearnedError;

/// The inputs of one sampler-graph call (see [`LearnedModel::sample_params`]).
#[derive(Debug, Clone)]
pub(crate) struct Request {
    pub id: u64,
    pub tokens: Vec<f32>,
    pub mask: Vec<f32>,
    pub start: Vec<f32>,
    pub goal: Vec<f32>,
}

/// The answer to request `id`, and how long the graph ran.
#[derive(Debug)]
pub(crate) struct Reply {
    pub id: u64,
    pub result: Result<Mixture, LearnedError>,
    pub elapsed: Duration,
}

/// The sampler's end of the thread.
pub(crate) struct InferenceWorker {
    requests: Sender<Request>,
    replies: Receiver<Reply>,
}

impl InferenceWorker {
    /// Starts the thread.
    ///
    /// # Errors
    /// [`LearnedError::Inference`] when the thread cannot be spawned.
    pub fn spawn(model: Arc<LearnedModel>, features: Arc<Features>) -> Result<Self, LearnedError> {
        let (requests, inbox) = channel::<Request>();
        let (outbox, replies) = channel::<Reply>();
        std::thread::Builder::new()
            .name("rrtformer-inference".into())
            .spawn(move || {
                for r in inbox {
                    let t = Instant::now();
                    let result =
                        model.sample_params(&features, &r.tokens, &r.mask, &r.start, &r.goal);
                    let reply = Reply {
                        id: r.id,
                        result,
                        elapsed: t.elapsed(),
                    };
                    if outbox.send(reply).is_err() {
                        break; // the sampler is gone
                    }
                }
            })
            .map_err(|e| {
                LearnedError::Inference(format!("cannot start the inference thread: {e}"))
            })?;
        Ok(Self { requests, replies })
    }

    /// Queues a request; false when the thread has stopped.
    pub fn submit(&self, request: Request) -> bool {
        self.requests.send(request).is_ok()
    }

    /// Waits for the reply to request `id`, skipping older ones; `None` when
    /// the thread has stopped.
    pub fn wait_for(&self, id: u64) -> Option<Reply> {
        loop {
            let reply = self.replies.recv().ok()?;
            if reply.id == id {
                return Some(reply);
            }
        }
    }
}
