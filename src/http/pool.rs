//! The planning worker pool: a fixed number of OS threads behind a bounded
//! queue. CPU-bound planning never runs on the async executor; when the queue
//! is full, [`WorkerPool::submit`] fails at once so the caller can answer
//! 503 instead of piling requests up. A panic in a job is caught and
//! reported to that job's caller only; the worker keeps serving.
//!
//! Admission is an explicit count: at most `size + queue` jobs are in the
//! pool (running or waiting) at any time. The channel is sized so that an
//! admitted job always fits, so a free worker never causes a rejection (a
//! rendezvous channel would reject while an idle worker is between two
//! `recv` calls).

use std::panic::AssertUnwindSafe;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{sync_channel, SyncSender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use tokio::sync::oneshot;

type Job = Box<dyn FnOnce() + Send + 'static>;

/// Gauges the pool keeps up to date.
#[derive(Debug, Default)]
pub struct PoolGauges {
    /// Jobs waiting for a worker.
    pub queued: AtomicUsize,
    /// Jobs running.
    pub running: AtomicUsize,
    /// Jobs admitted and not finished (queued + running, counted from
    /// `submit` until the job's result is sent).
    pub admitted: AtomicUsize,
}

/// The queue is full.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Overloaded;

/// A job panicked; the message, if it was a string.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JobPanicked(pub String);

/// Bounded pool of planning threads.
pub struct WorkerPool {
    sender: Mutex<Option<SyncSender<Job>>>,
    workers: Mutex<Vec<JoinHandle<()>>>,
    gauges: Arc<PoolGauges>,
    size: usize,
    /// Most jobs admitted at once: workers + queue slots.
    capacity: usize,
}

impl std::fmt::Debug for WorkerPool {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WorkerPool")
            .field("size", &self.size)
            .finish()
    }
}

impl WorkerPool {
    /// Starts `size` workers (at least 1) with room for `queue` waiting jobs.
    pub fn new(size: usize, queue: usize) -> Self {
        let size = size.max(1);
        let capacity = size.saturating_add(queue);
        // Room for every admitted job, so `try_send` fails only on shutdown.
        let (tx, rx) = sync_channel::<Job>(capacity);
        let rx = Arc::new(Mutex::new(rx));
        let gauges = Arc::new(PoolGauges::default());
        let workers = (0..size)
            .map(|i| {
                let rx = rx.clone();
                std::thread::Builder::new()
                    .name(format!("planner-{i}"))
                    .spawn(move || loop {
                        // Hold the lock only while taking a job.
                        let job = match rx.lock() {
                            Ok(guard) => guard.recv(),
                            Err(_) => return,
                        };
                        match job {
                            Ok(job) => job(),
                            Err(_) => return, // the pool was shut down
                        }
                    })
                    .expect("spawning a planner thread at start-up")
            })
            .collect();
        Self {
            sender: Mutex::new(Some(tx)),
            workers: Mutex::new(workers),
            gauges,
            size,
            capacity,
        }
    }

    /// Number of worker threads.
    pub fn size(&self) -> usize {
        self.size
    }

    /// Queue depth and running jobs.
    pub fn gauges(&self) -> &PoolGauges {
        &self.gauges
    }

    /// Whether the pool accepts jobs.
    pub fn is_up(&self) -> bool {
        self.sender.lock().map(|s| s.is_some()).unwrap_or(false)
    }

    /// Queues `f`; the receiver yields its result, or the panic message.
    ///
    /// # Errors
    /// [`Overloaded`] when the queue is full or the pool is shut down.
    pub fn submit<F, R>(
        &self,
        f: F,
    ) -> Result<oneshot::Receiver<Result<R, JobPanicked>>, Overloaded>
    where
        F: FnOnce() -> R + Send + 'static,
        R: Send + 'static,
    {
        let mut all = self.submit_all(vec![f])?;
        all.pop().ok_or(Overloaded)
    }

    /// Queues every job of `jobs`, or none: [`Overloaded`] unless the pool
    /// has that many free places (a batch counts like as many plans).
    ///
    /// # Errors
    /// [`Overloaded`] when the places are not free or the pool is shut down.
    pub fn submit_all<F, R>(
        &self,
        jobs: Vec<F>,
    ) -> Result<Vec<oneshot::Receiver<Result<R, JobPanicked>>>, Overloaded>
    where
        F: FnOnce() -> R + Send + 'static,
        R: Send + 'static,
    {
        let guard = self.sender.lock().map_err(|_| Overloaded)?;
        let Some(sender) = guard.as_ref() else {
            return Err(Overloaded);
        };
        let (capacity, n) = (self.capacity, jobs.len());
        self.gauges
            .admitted
            .fetch_update(Ordering::AcqRel, Ordering::Acquire, |a| {
                (a + n <= capacity).then_some(a + n)
            })
            .map_err(|_| Overloaded)?;
        let mut out = Vec::with_capacity(n);
        for f in jobs {
            let (job, rx) = self.wrap(f);
            self.gauges.queued.fetch_add(1, Ordering::Relaxed);
            // The channel has room for every admitted job: only a shut-down
            // pool refuses, and then the job's receiver reports it gone.
            if sender.try_send(job).is_err() {
                self.gauges.queued.fetch_sub(1, Ordering::Relaxed);
                self.gauges.admitted.fetch_sub(1, Ordering::AcqRel);
            }
            out.push(rx);
        }
        Ok(out)
    }

    /// `f` as a job that answers on the receiver and frees its place.
    fn wrap<F, R>(&self, f: F) -> (Job, oneshot::Receiver<Result<R, JobPanicked>>)
    where
        F: FnOnce() -> R + Send + 'static,
        R: Send + 'static,
    {
        let (tx, rx) = oneshot::channel();
        let gauges = self.gauges.clone();
        let span = tracing::Span::current();
        let job: Job = Box::new(move || {
            gauges.queued.fetch_sub(1, Ordering::Relaxed);
            gauges.running.fetch_add(1, Ordering::Relaxed);
            let _entered = span.enter();
            let result = std::panic::catch_unwind(AssertUnwindSafe(f)).map_err(|payload| {
                let msg = payload
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| payload.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "non-string panic".into());
                JobPanicked(msg)
            });
            gauges.running.fetch_sub(1, Ordering::Relaxed);
            // Free the slot before answering, so a caller that sends its
            // next job on receiving this result is not turned away.
            gauges.admitted.fetch_sub(1, Ordering::AcqRel);
            let _ = tx.send(result);
        });
        (job, rx)
    }

    /// Stops accepting jobs without waiting for anything: queued and running
    /// jobs still finish on the (now detached) workers.
    pub fn close(&self) {
        if let Ok(mut s) = self.sender.lock() {
            s.take();
        }
    }

    /// Stops accepting jobs, lets queued and running ones finish, and joins
    /// the workers.
    pub fn shutdown(&self) {
        self.close();
        let handles = self
            .workers
            .lock()
            .map(|mut w| std::mem::take(&mut *w))
            .unwrap_or_default();
        for h in handles {
            let _ = h.join();
        }
    }
}

impl Drop for WorkerPool {
    fn drop(&mut self) {
        self.shutdown();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicBool;
    use std::time::Duration;

    #[tokio::test]
    async fn runs_jobs_rejects_when_full_and_survives_panics() {
        let pool = WorkerPool::new(1, 1);
        let gate = Arc::new(AtomicBool::new(false));
        let g = gate.clone();
        // Occupy the worker, then fill the one queue slot.
        let first = pool
            .submit(move || {
                while !g.load(Ordering::Relaxed) {
                    std::thread::sleep(Duration::from_millis(1));
                }
                1
            })
            .unwrap();
        while pool.gauges().running.load(Ordering::Relaxed) == 0 {
            tokio::time::sleep(Duration::from_millis(1)).await;
        }
        let second = pool.submit(|| 2).unwrap();
        assert_eq!(pool.submit(|| 3).unwrap_err(), Overloaded);
        gate.store(true, Ordering::Relaxed);
        assert_eq!(first.await.unwrap(), Ok(1));
        assert_eq!(second.await.unwrap(), Ok(2));
        let boom = pool.submit(|| -> i32 { panic!("injected") }).unwrap();
        assert_eq!(boom.await.unwrap(), Err(JobPanicked("injected".into())));
        assert_eq!(pool.submit(|| 4).unwrap().await.unwrap(), Ok(4));
        pool.shutdown();
        assert!(!pool.is_up());
        assert_eq!(pool.submit(|| 5).unwrap_err(), Overloaded);
    }

    #[tokio::test]
    async fn without_a_queue_every_idle_worker_is_used() {
        // Right after start-up (workers not yet waiting in `recv`), and with
        // no queue, as many jobs as workers are admitted; one more is not.
        let pool = WorkerPool::new(2, 0);
        let gate = Arc::new(AtomicBool::new(false));
        let blocked = |g: Arc<AtomicBool>| {
            move || {
                while !g.load(Ordering::Relaxed) {
                    std::thread::sleep(Duration::from_millis(1));
                }
            }
        };
        let a = pool.submit(blocked(gate.clone())).unwrap();
        let b = pool.submit(blocked(gate.clone())).unwrap();
        assert_eq!(pool.submit(|| ()).unwrap_err(), Overloaded);
        gate.store(true, Ordering::Relaxed);
        a.await.unwrap().unwrap();
        b.await.unwrap().unwrap();
        // A finished job's slot is free by the time its result arrives.
        for i in 0..100 {
            assert_eq!(pool.submit(move || i).unwrap().await.unwrap(), Ok(i));
        }
        assert_eq!(pool.gauges().admitted.load(Ordering::Relaxed), 0);
    }
}
