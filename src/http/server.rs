//! Serving: [`serve`] binds, runs until the shutdown future resolves, then
//! stops accepting, lets in-flight requests finish within the grace period,
//! and drains the worker pool. `rrtformer serve` calls it directly; the
//! `sim` command's in-process server and the tests run it on a task through
//! [`start`], which hands back the bound address and a [`Running::stop`].
//!
//! Nothing here prints or picks an exit code: errors are [`ServeError`]s
//! and the binary decides what to say.

use std::future::Future;
use std::net::SocketAddr;
use std::sync::atomic::Ordering;
use std::time::Duration;

use axum::serve::ListenerExt;
use tokio::net::TcpListener;
use tokio::sync::oneshot;
use tokio::task::JoinHandle;

use super::{app, AppState};

/// Why [`serve`] failed.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// The configured address could not be bound.
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        /// The configured address.
        addr: SocketAddr,
        /// The cause.
        source: std::io::Error,
    },
    /// Accepting or serving connections failed.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The shutdown grace period ended with requests still in flight; they
    /// were abandoned (their plans' cancel flags are raised when the runtime
    /// drops them), so the process should exit with an error.
    #[error(
        "the shutdown grace period ({grace_ms} ms) ended with requests still in flight \
         ({running} plans running, {queued} queued); they were abandoned"
    )]
    GraceExpired {
        /// The configured grace period.
        grace_ms: u64,
        /// Plans running on workers at that moment.
        running: usize,
        /// Plans waiting for a worker at that moment.
        queued: usize,
    },
    /// The task running [`serve`] panicked or was cancelled ([`start`]).
    #[error("the server task failed: {0}")]
    Task(String),
}

/// Binds `state.config.addr`, tells `on_listening` the bound address (the
/// port the system chose for port 0) and serves `state` until `shutdown`
/// resolves; then finishes in-flight requests within
/// `state.config.shutdown_grace_ms` and drains the worker pool.
///
/// # Errors
/// [`ServeError::Bind`] when the address cannot be bound,
/// [`ServeError::Io`] from the listener, [`ServeError::GraceExpired`] when
/// requests were still open at the end of the grace period.
pub async fn serve(
    state: AppState,
    shutdown: impl Future<Output = ()> + Send + 'static,
    on_listening: impl FnOnce(SocketAddr) + Send,
) -> Result<(), ServeError> {
    let addr = state.config.addr;
    let listener = TcpListener::bind(addr)
        .await
        .map_err(|source| ServeError::Bind { addr, source })?;
    let local = listener.local_addr().unwrap_or(addr);
    tracing::info!(
        addr = %local,
        workers = state.pool.size(),
        queue = state.config.queue_capacity,
        auth = !state.config.api_keys.is_empty(),
        "rrtformer listening"
    );
    on_listening(local);
    run(listener, state, shutdown).await
}

async fn run(
    listener: TcpListener,
    state: AppState,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> Result<(), ServeError> {
    let grace = Duration::from_millis(state.config.shutdown_grace_ms);
    let (started_tx, started_rx) = oneshot::channel::<()>();
    let flag = state.shutdown.clone();
    let signal = async move {
        shutdown.await;
        flag.begin();
        tracing::info!("shutdown requested: finishing in-flight requests");
        let _ = started_tx.send(());
    };
    // No Nagle delay: a stream's `ack` and the `plan` right after it are two
    // small writes, and Nagle would hold the second until the client's
    // delayed ACK of the first (tens of ms of re-plan latency).
    let listener = listener.tap_io(|tcp| {
        if let Err(e) = tcp.set_nodelay(true) {
            tracing::debug!(error = %e, "could not set TCP_NODELAY");
        }
    });
    let server = axum::serve(listener, app(state.clone())).with_graceful_shutdown(signal);
    let deadline = async move {
        if started_rx.await.is_ok() {
            tokio::time::sleep(grace).await;
        } else {
            std::future::pending::<()>().await;
        }
    };
    tokio::select! {
        result = server => result?,
        () = deadline => {
            let gauges = state.pool.gauges();
            let (running, queued) = (
                gauges.running.load(Ordering::Relaxed),
                gauges.queued.load(Ordering::Relaxed),
            );
            tracing::warn!(
                grace_ms = grace.as_millis() as u64,
                running,
                queued,
                "grace period over; exiting with requests still open"
            );
            // Do not wait for the open requests' plans (running or queued,
            // each up to `max_time_ms`): that could outlast the grace period
            // many times over. Their handlers are dropped with the runtime,
            // which raises their cancel flags.
            state.pool.close();
            tracing::info!("stopped");
            return Err(ServeError::GraceExpired {
                grace_ms: state.config.shutdown_grace_ms,
                running,
                queued,
            });
        }
    }
    // Upgraded connections are not the server's any more: give the open
    // streams a moment to send their 1001 close frames.
    let streams_deadline = tokio::time::Instant::now() + STREAM_CLOSE_WAIT;
    while state.shutdown.open_streams() > 0 && tokio::time::Instant::now() < streams_deadline {
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    let pool = state.pool.clone();
    let _ = tokio::task::spawn_blocking(move || pool.shutdown()).await;
    tracing::info!("stopped");
    Ok(())
}

/// How long a finished server waits for open streams to close.
const STREAM_CLOSE_WAIT: Duration = Duration::from_secs(1);

/// A service that [`start`] runs on a task.
#[derive(Debug)]
pub struct Running {
    addr: SocketAddr,
    stop: oneshot::Sender<()>,
    task: JoinHandle<Result<(), ServeError>>,
}

impl Running {
    /// The bound address.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// Begins the graceful shutdown and waits for [`serve`] to return.
    ///
    /// # Errors
    /// As [`serve`]; [`ServeError::Task`] when its task panicked.
    pub async fn stop(self) -> Result<(), ServeError> {
        let _ = self.stop.send(());
        self.task
            .await
            .unwrap_or_else(|e| Err(ServeError::Task(e.to_string())))
    }
}

/// Runs [`serve`] on a task of the current runtime and returns once it is
/// listening. Dropping the [`Running`] leaves the service running until the
/// runtime ends; only [`Running::stop`] shuts it down.
///
/// # Errors
/// The [`ServeError`] that ended `serve` before it listened (a bind error).
pub async fn start(state: AppState) -> Result<Running, ServeError> {
    let (stop, stop_rx) = oneshot::channel::<()>();
    let (bound_tx, bound_rx) = oneshot::channel::<SocketAddr>();
    let shutdown = async move {
        if stop_rx.await.is_err() {
            // The handle was dropped without `stop`: keep serving.
            std::future::pending::<()>().await;
        }
    };
    let task = tokio::spawn(serve(state, shutdown, move |addr| {
        let _ = bound_tx.send(addr);
    }));
    match bound_rx.await {
        Ok(addr) => Ok(Running { addr, stop, task }),
        // `serve` returned (or panicked) before it listened.
        Err(_) => Err(match task.await {
            Ok(Err(e)) => e,
            Ok(Ok(())) => ServeError::Task("stopped before listening".into()),
            Err(e) => ServeError::Task(e.to_string()),
        }),
    }
}

/// The multi-threaded async runtime of the `serve` and `sim` commands.
///
/// # Errors
/// The I/O error of the runtime's construction.
pub fn runtime() -> std::io::Result<tokio::runtime::Runtime> {
    tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
}

/// Resolves on SIGINT (Ctrl-C) or SIGTERM.
pub async fn shutdown_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        () = ctrl_c => {},
        () = term => {},
    }
}
