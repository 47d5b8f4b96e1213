//! A background inference thread for one [`super::LearnedSampler`]: the
//! sampler submits the model's inputs and keeps planning; the thread runs
//! the sampler graph and sends the mixture back.
//!
//! The map's encoder features can be computed on the thread too
//! ([`FeatureSource::Deferred`]), before its first call: the planner then
//! never waits for the encoder at the hand-over to the model, only, if
//! at all, for the first prediction.
//!
//! Replies come in submission order, each with its request's id, so a
//! sampler that gave up on a request (its branch became a dead end) skips
//! the stale reply when it arrives. The thread ends when the worker is
//! dropped (the request channel closes), after the call in progress.

use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use super::guide::Guide;
use super::model::{Features, LearnedModel, Mixture};
use super::registry::Encoded;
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
    /// How long the encoder ran on this thread, on the first reply after it
    /// did ([`FeatureSource::Deferred`]).
    pub encoder: Option<Duration>,
    /// The guide computed with the features on this thread (a guided
    /// model's), on the same reply.
    pub guide: Option<Arc<Guide>>,
}

/// Computes a map's features (the guide and the encoder, and storing them
/// in a cache).
pub(crate) type EncodeFeatures = Box<dyn FnOnce() -> Result<Encoded, LearnedError> + Send>;

/// Where the thread's encoder features come from.
pub(crate) enum FeatureSource {
    /// Already computed (or cached).
    Ready(Arc<Features>),
    /// Computed on the thread before its first call.
    Deferred(EncodeFeatures),
}

/// The sampler's end of the thread.
pub(crate) struct InferenceWorker {
    requests: Sender<Request>,
    replies: Receiver<Reply>,
}

/// One sampler's use of an inference thread: its features, its requests
/// and where the replies go.
struct Job {
    model: Arc<LearnedModel>,
    features: FeatureSource,
    inbox: Receiver<Request>,
    outbox: Sender<Reply>,
}

/// Idle inference threads, each waiting for its next [`Job`]. Threads live
/// on after a job: a thread's first model call is about three times
/// slower than the next ones (ONNX Runtime's and the allocator's per-thread
/// state, cold caches), and a plan makes only a handful of calls, so a
/// fresh thread per plan paid that start-up on most of them.
static IDLE: Mutex<Vec<Sender<Job>>> = Mutex::new(Vec::new());

/// Idle threads kept for later plans; a thread finishing a job beyond this
/// many ends instead.
const MAX_IDLE_THREADS: usize = 16;

impl InferenceWorker {
    /// Hands the sampler an inference thread: an idle one, or a new one.
    ///
    /// # Errors
    /// [`LearnedError::Inference`] when no thread can be spawned.
    pub fn spawn(model: Arc<LearnedModel>, features: FeatureSource) -> Result<Self, LearnedError> {
        let (requests, inbox) = channel::<Request>();
        let (outbox, replies) = channel::<Reply>();
        let mut job = Job {
            model,
            features,
            inbox,
            outbox,
        };
        loop {
            let idle = IDLE.lock().unwrap_or_else(|e| e.into_inner()).pop();
            let Some(thread) = idle else { break };
            match thread.send(job) {
                Ok(()) => return Ok(Self { requests, replies }),
                Err(returned) => job = returned.0, // that thread has ended
            }
        }
        let (to_thread, jobs) = channel::<Job>();
        to_thread
            .send(job)
            .map_err(|_| LearnedError::Inference("cannot start the inference thread".into()))?;
        std::thread::Builder::new()
            .name("rrtformer-inference".into())
            .spawn(move || {
                for job in &jobs {
                    serve(job);
                    let mut idle = IDLE.lock().unwrap_or_else(|e| e.into_inner());
                    if idle.len() >= MAX_IDLE_THREADS {
                        break;
                    }
                    idle.push(to_thread.clone());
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
    /// The encoder time and guide of a skipped reply move to the one
    /// returned.
    pub fn wait_for(&self, id: u64) -> Option<Reply> {
        let (mut encoder, mut guide) = (None, None);
        loop {
            let mut reply = self.replies.recv().ok()?;
            encoder = encoder.or(reply.encoder.take());
            guide = guide.or(reply.guide.take());
            if reply.id == id {
                reply.encoder = encoder;
                reply.guide = guide;
                return Some(reply);
            }
        }
    }
}

/// Runs one sampler's job: its features first (when deferred), then its
/// requests in order, until the sampler drops its end.
fn serve(job: Job) {
    let Job {
        model,
        features,
        inbox,
        outbox,
    } = job;
    let (features, mut encoder, mut guide) = match features {
        FeatureSource::Ready(f) => (Ok(f), None, None),
        FeatureSource::Deferred(encode) => {
            let t = Instant::now();
            match encode() {
                Ok((f, g)) => (Ok(f), Some(t.elapsed()), g),
                Err(e) => (Err(e), Some(t.elapsed()), None),
            }
        }
    };
    // An encoder failure answers every request (the sampler reports the
    // first and the plan fails as the model's).
    let features = features.map_err(|e| format!("encoder failed: {e}"));
    for r in inbox {
        let t = Instant::now();
        let result = match &features {
            Ok(f) => model.sample_params(f, &r.tokens, &r.mask, &r.start, &r.goal),
            Err(e) => Err(LearnedError::Inference(e.clone())),
        };
        let reply = Reply {
            id: r.id,
            result,
            elapsed: t.elapsed(),
            encoder: encoder.take(),
            guide: guide.take(),
        };
        if outbox.send(reply).is_err() {
            return; // the sampler is gone
        }
    }
}
